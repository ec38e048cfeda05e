"""Benchmark the routes through the same components: wall time, work, compile time, accuracy.

For each scenario: the reference path (scipy LSODA on the traced right-hand side, rtol 1e-8)
and the compiled engine (IDAKLU: SUNDIALS IDA on generated C, rtol 2e-7): best of 5 wall
time of the whole ``run()`` (output table included), right-hand-side evaluations (scipy) or
accepted steps (IDAKLU), the first call in this process (compilation, or a disk-cache hit
when the cache is warm), the ratio against the reference measured in the same run, and the
largest metric change against the reference, against the stored baseline
(tests/fixtures/metrics_baseline.json) and at half the tolerance (converged when ≤ 0.1 %).
First the reference path against the code before the components (commit 70a3f97, unpacked
from git into a temporary folder): the whole ``run()`` at rtol 1e-8 of each scenario, best of
5 wall and CPU time, both measured by the same script in fresh processes, alternately, in this
run. Then the free acceleration of the 3-hp machine to 95 % speed (scipy's DOP853, the route
of :func:`hbrake.thesis.free_acceleration_metrics`), a sweep task's chunks of hybrid runs
with different inputs on the compiled engine (:func:`hbrake.sweep.run_chunk`: each sample on
its own), and the start-up of a fresh process.

The whole benchmark runs on one core (``sched_setaffinity``). Run with ``make benchmark`` or
``.venv/bin/python benchmarks/run.py [--quick | --reference]`` (``--quick``: 100 hybrid runs
in the sweep's chunks; ``--reference``: the reference path against 70a3f97 only).
``HBRAKE_BATCH`` sets the number of those runs (default 1,000). Prints; asserts nothing.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

if hasattr(os, "sched_setaffinity"):
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})

from hbrake import metrics, sweep  # noqa: E402
from hbrake.scenarios import SCENARIOS, run  # noqa: E402
from hbrake.simulate import DEFAULT_RTOL  # noqa: E402

QUICK = "--quick" in sys.argv
ROUTES = (
    ("scipy", "lsoda", DEFAULT_RTOL["scipy"]),
    ("idaklu", "ida", DEFAULT_RTOL["idaklu"]),
)
"""(engine, solver, rtol) of each route measured, each engine at its default tolerance
(``ida``: SUNDIALS IDA on generated C)."""
RESULTS = metrics.result_names()
BASELINE = json.loads(
    (Path(__file__).parents[1] / "tests" / "fixtures" / "metrics_baseline.json").read_text()
)
ROOT = Path(__file__).parents[1]


def _timed(scenario: str, engine: str, rtol: float, overrides=None):
    t0, c0 = time.perf_counter(), time.process_time()
    res = run(scenario, overrides, rtol=rtol, engine=engine)
    return time.perf_counter() - t0, res, time.process_time() - c0


def max_change(a: dict, b: dict) -> tuple[float, str]:
    """Largest relative difference of the result metrics (and its name)."""
    worst, name = 0.0, ""
    for k in RESULTS:
        if k not in a or k not in b:
            continue
        va, vb = a[k], b[k]
        if va is None or vb is None or not (math.isfinite(va) and math.isfinite(vb)):
            continue
        scale = max(abs(va), abs(vb))
        if scale > 1e-9 and abs(va - vb) / scale > worst:
            worst, name = abs(va - vb) / scale, k
    return worst, name


def routes() -> None:
    print(
        f"{'scenario':8s} {'route':25s} {'rtol':>6s} {'first (s)':>10s} {'best of 5 (ms)':>15s} "
        f"{'cpu (ms)':>9s} {'vs ref':>7s} {'work':>7s} {'max vs ref':>11s} {'vs stored':>10s} "
        f"{'at rtol/2':>10s}"
    )
    for s in SCENARIOS:
        ref_time, ref = math.inf, None
        for engine, solver, rtol in ROUTES:
            first, res, _ = _timed(s, engine, rtol)
            repeats = [_timed(s, engine, rtol) for _ in range(5)]
            best, cpu = min(r[0] for r in repeats), min(r[2] for r in repeats)
            if engine == "scipy":
                ref_time, ref = best, res
            assert ref is not None
            half = run(s, rtol=rtol / 2, engine=engine)
            d_ref, n_ref = max_change(res.metrics, ref.metrics)
            d_base, _ = max_change(res.metrics, BASELINE[s]["metrics"])
            d_half, n_half = max_change(res.metrics, half.metrics)
            worst = n_half if d_half > 1e-3 else ""
            print(
                f"{s:8s} {engine + ' ' + solver:25s} {rtol:6.0e} {first:10.3f} {1e3 * best:15.1f} "
                f"{1e3 * cpu:9.1f} "
                f"{best / ref_time:7.3f} {res.metrics['rhs_evaluations']:7d} "
                f"{100 * d_ref:10.4f}% {100 * d_base:9.4f}% {100 * d_half:9.4f}% {worst}",
                flush=True,
            )
    print(
        "work: right-hand-side evaluations (scipy) or accepted steps (idaklu); cpu: best of 5 "
        "process CPU time (less sensitive than the wall time to other load on a shared machine)"
    )


FREE_ACCELERATION_V = (220.0, 220.0 * math.sqrt(2.0 / 3.0))
"""q-axis voltages of the free acceleration: §2.3.2's 220 V, and 179.6 V (220 V line-line rms
as a phase peak, rated flux), the speed issue's case (t95 = 0.334 s)."""


def free_acceleration() -> None:
    from scipy.optimize import brentq

    from hbrake.machine import simulate_fixed_supply, thesis_table_iii

    p = thesis_table_iii()
    target = 0.95 * p.omega_b

    def scipy_t95(v, rtol):
        sol = simulate_fixed_supply(p, v, 0.0, p.omega_b, 1.0, rtol=rtol, atol=rtol)
        k = int(np.argmax(sol.y[4] >= target))
        return brentq(lambda s: sol.sol(s)[4] - target, sol.t[k - 1], sol.t[k], xtol=1e-13), sol.nfev

    for v in FREE_ACCELERATION_V:
        truth, _ = scipy_t95(v, 1e-11)
        print(f"\nfree acceleration, 3 hp, v_qs {v:.1f} V, t95 (truth: DOP853 at rtol 1e-11) = {truth:.6f} s")
        times = []
        for _ in range(5):
            t0 = time.perf_counter()
            t95, nfev = scipy_t95(v, 1e-6)
            times.append(time.perf_counter() - t0)
        ref = min(times)
        print(
            f"  scipy DOP853 rtol 1e-6     best of 5 {1e3 * ref:8.3f} ms  {nfev:5d} evals  "
            f"t95 error {100 * abs(t95 - truth) / truth:.5f} %"
        )
    from hbrake.thesis import free_acceleration_metrics

    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        free_acceleration_metrics()
        times.append(time.perf_counter() - t0)
    print(
        f"  hbrake.thesis.free_acceleration_metrics() (the book's route) best of 5 {1e3 * min(times):.1f} ms"
    )


def batch() -> None:
    """Hybrid runs with four inputs varied, in a sweep's chunks on the compiled engine (each
    sample on its own, :func:`hbrake.sweep.run_chunk`); three of them checked against the
    reference."""
    n = int(os.environ.get("HBRAKE_BATCH", 100 if QUICK else 1000))
    rng = np.random.default_rng(12)
    members = [
        {
            "foc.decel_cmd": 150.0 * rng.uniform(0.8, 1.2),
            "hybrid.R_ext": 8.0 * rng.uniform(0.8, 1.2),
            "machine_main.J": 1.662 * rng.uniform(0.9, 1.1),
            "foc.soc0": rng.uniform(90.0, 99.9),
        }
        for _ in range(n)
    ]
    samples = list(enumerate(members))
    chunk, rtol = sweep.chunk_size(n), DEFAULT_RTOL["idaklu"]
    t0 = time.perf_counter()
    rows = []
    for start in range(0, n, chunk):
        rows += sweep.run_chunk("hybrid", samples[start : start + chunk], {}, "idaklu", rtol)
    wall = time.perf_counter() - t0
    failed = sum(r["status"] != sweep.STATUS_OK for r in rows)
    check = [0, n // 2, n - 1]
    d_ref = max(
        max_change(rows[k], run("hybrid", {k2: repr(v) for k2, v in members[k].items()}).metrics)[0]
        for k in check
    )
    print(
        f"\nsweep chunks: {n} hybrid runs, 4 inputs varied, chunks of {chunk}, idaklu, one core: "
        f"{wall:.1f} s ({1e3 * wall / n:.1f} ms a run); {failed} failed; members {check}: max "
        f"metric change vs reference {100 * d_ref:.4f} %; load average {os.getloadavg()[0]:.2f}"
    )


def startup() -> None:
    print("\nfresh process, the CLI (wall of the process, a warm disk cache):")
    for engine in ("scipy", "idaklu"):
        cli = [sys.executable, "-m", "hbrake", "run", "hybrid", "--json", "--engine", engine]
        subprocess.run(cli, capture_output=True, check=True, cwd=ROOT)  # a warm disk cache
        walls = []
        for _ in range(5):
            t0 = time.perf_counter()
            subprocess.run(cli, capture_output=True, check=True, cwd=ROOT)
            walls.append(time.perf_counter() - t0)
        print(f"  hbrake run hybrid --engine {engine:6s} (the CLI), median of 5 {sorted(walls)[2]:6.2f} s")


OLD_COMMIT = "70a3f97"
"""The last commit before the components (the reference path's speed to beat, issue 21)."""
TIMING = """
import sys, time
from hbrake.scenarios import run
for s in sys.argv[1:]:
    run(s, rtol=1e-8)
    walls, cpus = [], []
    for _ in range(5):
        t0, c0 = time.perf_counter(), time.process_time()
        run(s, rtol=1e-8)
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    print(s, min(walls), min(cpus))
"""
"""Best of 5 of the whole ``run()`` at rtol 1e-8, per scenario (the same text for both codes)."""


def _best_of(root: Path) -> dict[str, tuple[float, float]]:
    env = dict(os.environ, PYTHONPATH=str(root))
    cmd = [sys.executable, "-c", TIMING, *SCENARIOS]
    out = subprocess.run(cmd, env=env, cwd=root, capture_output=True, text=True, check=True).stdout
    return {s: (float(w), float(c)) for s, w, c in (line.split() for line in out.splitlines())}


def reference_against_old(rounds: int = 2) -> None:
    """The reference path here against :data:`OLD_COMMIT`'s, ``rounds`` alternate measurements each."""
    print(
        f"reference path (scipy LSODA, rtol 1e-8), whole run(), best of 5 in fresh processes, "
        f"{rounds} alternate rounds; load average {os.getloadavg()[0]:.2f}"
    )
    with tempfile.TemporaryDirectory() as tmp:
        old = Path(tmp)
        archive = subprocess.run(["git", "archive", OLD_COMMIT], cwd=ROOT, capture_output=True, check=True)
        subprocess.run(["tar", "-x", "-C", str(old)], input=archive.stdout, check=True)
        best: dict[str, dict[str, tuple[float, float]]] = {"old": {}, "new": {}}
        for _ in range(rounds):
            for label, root in (("old", old), ("new", ROOT)):
                for s, (w, c) in _best_of(root).items():
                    prev = best[label].get(s, (math.inf, math.inf))
                    best[label][s] = (min(prev[0], w), min(prev[1], c))
    head = f"{'scenario':8s} {OLD_COMMIT + ' (ms)':>14s} {'now (ms)':>10s} {'speed-up':>9s}"
    print(f"{head} {'cpu speed-up':>13s}")
    for s in SCENARIOS:
        (wo, co), (wn, cn) = best["old"][s], best["new"][s]
        print(f"{s:8s} {1e3 * wo:14.1f} {1e3 * wn:10.1f} {wo / wn:8.2f}x {co / cn:12.2f}x")
    print(f"load average at the end: {os.getloadavg()[0]:.2f}\n", flush=True)


def main() -> None:
    reference_against_old()
    if "--reference" in sys.argv:
        return
    routes()
    free_acceleration()
    batch()
    startup()


if __name__ == "__main__":
    main()
