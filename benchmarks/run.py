"""Benchmark the routes through the same components: wall time, work, compile time, accuracy.

For each scenario: the reference path (scipy LSODA on the float right-hand side, rtol 1e-8)
and the compiled path (diffrax, JAX) with each solver at rtol 1e-6: best of 5 wall time of
the whole ``run()`` (output table included), right-hand-side evaluations or solver steps, the
first call (compilation, or a disk-cache hit when the cache is warm), the ratio against the
reference measured in the same run, and the largest metric change against the reference
and at half the tolerance (converged when ≤ 0.1 %).

Run with ``make benchmark`` or ``.venv/bin/python benchmarks/run.py``. Prints; asserts nothing.
"""

from __future__ import annotations

import math
import time

from hbrake import metrics
from hbrake.scenarios import SCENARIOS, run

ROUTES = (("scipy", "lsoda", 1e-8), ("diffrax", "kvaerno5", 1e-6), ("diffrax", "tsit5", 1e-6))
"""(engine, solver, rtol) of each route measured."""
RESULTS = tuple(m.name for m in metrics.REGISTRY if m.fn is not None and m.kind == "result")


def _timed(scenario: str, engine: str, solver: str, rtol: float):
    t0 = time.perf_counter()
    res = run(scenario, rtol=rtol, engine=engine, solver=solver)
    return time.perf_counter() - t0, res


def max_change(a: dict, b: dict) -> tuple[float, str]:
    """Largest relative difference of the result metrics (and its name)."""
    worst, name = 0.0, ""
    for k in RESULTS:
        if k not in a or k not in b:
            continue
        va, vb = a[k], b[k]
        if not (math.isfinite(va) and math.isfinite(vb)):
            continue
        scale = max(abs(va), abs(vb))
        if scale > 1e-9 and abs(va - vb) / scale > worst:
            worst, name = abs(va - vb) / scale, k
    return worst, name


def main() -> None:
    print(
        f"{'scenario':8s} {'route':18s} {'rtol':>6s} {'first (s)':>10s} {'best of 5 (s)':>14s} "
        f"{'vs ref':>7s} {'work':>8s} {'vs ref, max metric':>19s} {'at rtol/2':>10s}"
    )
    for s in SCENARIOS:
        ref_time, ref = math.inf, None
        for engine, solver, rtol in ROUTES:
            first, res = _timed(s, engine, solver, rtol)
            best = min(_timed(s, engine, solver, rtol)[0] for _ in range(5))
            if engine == "scipy":
                ref_time, ref = best, res
            assert ref is not None
            half = run(s, rtol=rtol / 2, engine=engine, solver=solver)
            d_ref, _ = max_change(res.metrics, ref.metrics)
            d_half, _ = max_change(res.metrics, half.metrics)
            print(
                f"{s:8s} {engine + ' ' + solver:18s} {rtol:6.0e} {first:10.3f} {best:14.3f} "
                f"{best / ref_time:7.2f} {res.metrics['rhs_evaluations']:8d} "
                f"{100 * d_ref:18.4f}% {100 * d_half:9.4f}%"
            )
    print("work: right-hand-side evaluations (scipy) or accepted steps (diffrax)")


if __name__ == "__main__":
    main()
