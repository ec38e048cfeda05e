"""Benchmark the three scenarios: wall time (best of 5), RHS evaluations, and whether the
reported metrics are converged (halving the tolerance changes none by more than 0.1 %).

Run with ``make benchmark`` or ``.venv/bin/python benchmarks/run.py``. Prints; asserts nothing.
"""

from __future__ import annotations

import math
import time

from hbrake.scenarios import SCENARIOS, run

TARGET_S = {"plug": 0.1, "regen": 0.3, "hybrid": 0.5}
RTOL = 1e-8
SKIP = {
    "rhs_evaluations",
    "ledger_residual",
    "energy_coupling_mismatch_j",
    "energy_coupling_mismatch_braking_j",
}
"""Not results: solver statistics, and quantities that are zero up to round-off."""


def best_of(n: int, scenario: str):
    best, res = math.inf, None
    for _ in range(n):
        t0 = time.perf_counter()
        res = run(scenario, rtol=RTOL)
        best = min(best, time.perf_counter() - t0)
    return best, res


def max_change(a: dict, b: dict):
    worst, name = 0.0, ""
    for k, va in a.items():
        vb = b[k]
        if k in SKIP or not (math.isfinite(va) and math.isfinite(vb)):
            continue
        scale = max(abs(va), abs(vb))
        if scale < 1e-9:
            continue
        rel = abs(va - vb) / scale
        if rel > worst:
            worst, name = rel, k
    return worst, name


def main() -> None:
    print(
        f"{'scenario':8s} {'best of 5 (s)':>14s} {'target (s)':>10s} {'RHS evals':>10s} "
        f"{'max metric change, rtol/2':>27s}  (metric)"
    )
    for s in SCENARIOS:
        t, res = best_of(5, s)
        fine = run(s, rtol=RTOL / 2)
        worst, name = max_change(res.metrics, fine.metrics)
        print(
            f"{s:8s} {t:14.3f} {TARGET_S[s]:10.2f} {res.metrics['rhs_evaluations']:10d} "
            f"{100 * worst:26.4f}%  ({name})"
        )


if __name__ == "__main__":
    main()
