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
of :func:`hbrake.analysis.thesis.free_acceleration_metrics`), a sweep task's chunks of hybrid runs
with different inputs on the compiled engine (:func:`hbrake.analysis.sweep.run_chunk`: each sample on
its own), and the start-up of a fresh process.

Issue 21's targets: the ``idaklu`` engine's whole ``run()`` and the Python around its solve
(the run's time outside the SUNDIALS call; the result's frame, made when first read, timed
apart), best of 5 in each of 3 fresh processes a few seconds apart (the best), with generated C
(pinned and in an ordinary, unpinned process) and on CasADi's virtual machine (``CC`` naming no
compiler); a hybrid sweep of 1,000 samples on one core (``HBRAKE_SWEEP_RUNS``; 100 with
``--quick``), generated C and VM; the small sweep (``benchmarks/sweep.py --n 24 --rounds 3``: one
worker against two, the median of 3 alternated rounds, the cluster's start; and ``--n 384
--no-serial``, the issue's workload: one worker ~46 s, its 45.9 s baseline); the start-up of
fresh ``hbrake`` processes (median of 5).
At the end every target is printed beside its measured value.

The whole benchmark runs on one core (``sched_setaffinity``; the unpinned measurements in
child processes given every core). Run with ``make benchmark`` or
``.venv/bin/python benchmarks/run.py [--quick | --reference | --targets]`` (``--quick``: 100
hybrid runs in the sweep's chunks; ``--reference``: the reference path against 70a3f97 only;
``--targets``: that and the rows of issue 21's targets only). ``HBRAKE_BATCH`` sets the number
of the sweep-chunk runs (default 1,000). Prints; asserts nothing.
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

from hbrake.analysis import sweep  # noqa: E402
from hbrake.scenarios import (  # noqa: E402
    SCENARIOS,
    metrics,  # noqa: E402
    run,
)
from hbrake.solve.simulate import DEFAULT_RTOL  # noqa: E402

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

    from hbrake.model.machine import thesis_table_iii
    from hbrake.solve.fixed_supply import simulate_fixed_supply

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
    from hbrake.analysis.thesis import free_acceleration_metrics

    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        free_acceleration_metrics()
        times.append(time.perf_counter() - t0)
    print(
        "  hbrake.analysis.thesis.free_acceleration_metrics() (the book's route) "
        f"best of 5 {1e3 * min(times):.1f} ms"
    )


def batch() -> None:
    """Hybrid runs with four inputs varied, in a sweep's chunks on the compiled engine (each
    sample on its own, :func:`hbrake.analysis.sweep.run_chunk`); three of them checked against the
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


TARGETS: list[tuple[str, str, float, float]] = []
"""(row, unit, measured, target) of each of issue 21's targets, printed together at the end."""


def _target(row: str, unit: str, measured: float, target: float) -> None:
    TARGETS.append((row, unit, measured, target))


AROUND = """
import json, sys, time
from hbrake.solve import idaklu
from hbrake.scenarios import run

class Timed:
    # The solver group with its solve timed: what a run spends in SUNDIALS (C++).
    spent = 0.0
    def __init__(self, group):
        self.group = group
    def solve(self, *args):
        t0 = time.perf_counter()
        try:
            return self.group.solve(*args)
        finally:
            Timed.spent += time.perf_counter() - t0

made = idaklu.solver
def solver(*args):
    s = made(*args)
    if not isinstance(s.group, Timed):
        s.group = Timed(s.group)
    return s
idaklu.solver = solver
out = {}
for s in sys.argv[1:]:
    run(s, engine="idaklu").frame
    best, frame, cpu = None, 1.0, 1.0
    for _ in range(5):
        t0, c0, spent = time.perf_counter(), time.process_time(), Timed.spent
        res = run(s, engine="idaklu")
        wall, cpu = time.perf_counter() - t0, min(cpu, time.process_time() - c0)
        if best is None or wall < best[0]:
            best = (wall, Timed.spent - spent)
        t0 = time.perf_counter()
        res.frame
        frame = min(frame, time.perf_counter() - t0)
    out[s] = (*best, frame, cpu)
print(json.dumps(out))
"""
"""Best of 5 whole ``run()`` on ``idaklu`` per scenario and, in that run, the time inside the
SUNDIALS solve (the rest is the Python around the solve), and the best of 5 first reading of
the result's ``frame`` (made when first read, not in ``run()``) and of the run's process CPU
time, printed as JSON."""


def _unpin() -> None:
    """Every core for a child process (this one is pinned to one)."""
    os.sched_setaffinity(0, range(os.cpu_count() or 1))


def _around_in(env: dict, pinned: bool) -> dict:
    """:data:`AROUND` in a fresh process, pinned to this one's core or on every core."""
    out = subprocess.run(
        [sys.executable, "-c", AROUND, *SCENARIOS],
        env=env,
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
        preexec_fn=None if pinned else _unpin,
    ).stdout
    return json.loads(out)


AROUND_PROCESSES = 3
"""Fresh processes of :data:`AROUND` per mode, a few seconds apart: this machine's speed moves by
up to 1.7× for seconds at a time (the SUNDIALS solve alike), so that one process's best of 5
may fall in a slow phase; each scenario's row is the process with its least whole ``run()``."""


def _around_best(env: dict, pinned: bool) -> dict:
    """:func:`_around_in` in :data:`AROUND_PROCESSES` fresh processes, each scenario's best."""
    runs = []
    for k in range(AROUND_PROCESSES):
        if k:
            time.sleep(3.0)
        runs.append(_around_in(env, pinned))
    return {s: min((r[s] for r in runs), key=lambda v: v[0]) for s in SCENARIOS}


AROUND_TARGETS = {"plug": 10.0, "regen": 15.0, "hybrid": 30.0}
"""Issue 21's whole-``run()`` targets on the compiled engine with generated C, unpinned (ms)."""
AROUND_PYTHON = 5.0
"""Issue 21's target for the Python around the solve (ms a run)."""


def around() -> None:
    """Whole ``run()`` on ``idaklu`` and the Python around its solve: generated C and CasADi's
    virtual machine (no C compiler: ``CC`` names none), pinned and in an ordinary process."""
    print(
        f"\nidaklu, whole run(), best of 5 in each of {AROUND_PROCESSES} fresh processes (warm compile "
        f"cache; each scenario's best process): the solve (SUNDIALS) and the Python around it; load average "
        f"{os.getloadavg()[0]:.2f}"
    )
    print(
        f"{'scenario':8s} {'mode':22s} {'whole (ms)':>11s} {'solve (ms)':>11s} {'around (ms)':>12s} "
        f"{'.frame (ms)':>12s} {'cpu (ms)':>9s}"
    )
    modes = (
        ("generated C, unpinned", dict(os.environ), False),
        ("generated C, pinned", dict(os.environ), True),
        ("CasADi VM, unpinned", dict(os.environ, CC="/nonexistent/cc"), False),
    )
    for label, env, pinned in modes:
        res = _around_best(env, pinned)
        for s in SCENARIOS:
            wall, solve, frame, cpu = res[s]
            print(
                f"{s:8s} {label:22s} {1e3 * wall:11.1f} {1e3 * solve:11.1f} {1e3 * (wall - solve):12.1f} "
                f"{1e3 * frame:12.2f} {1e3 * cpu:9.1f}"
            )
            if label == "generated C, unpinned":
                _target(f"run {s} idaklu (C, unpinned, best of 5)", "ms", 1e3 * wall, AROUND_TARGETS[s])
                _target(f"run {s} idaklu: Python around the solve", "ms", 1e3 * (wall - solve), AROUND_PYTHON)
    print(f"load average at the end: {os.getloadavg()[0]:.2f}", flush=True)


SWEEP_RUNS = int(os.environ.get("HBRAKE_SWEEP_RUNS", 100 if QUICK else 1000))
"""Hybrid samples of the one-core sweep on ``idaklu`` (issue 21: 1,000 in ≤ 30 s)."""
SWEEP = """
import sys, time
from hbrake.analysis import sweep
fixed = [f.name for f in sweep.factors("hybrid") if not f.levels]
sweep.run("hybrid", "lhs", 4, 1, vary=fixed, workers=0, engine="idaklu")  # the imports, the compile
t0 = time.perf_counter()
frame = sweep.run("hybrid", "lhs", int(sys.argv[1]), 0, vary=fixed, workers=0, engine="idaklu")
print(time.perf_counter() - t0, int((frame.status != "ok").sum()))
"""
"""A hybrid LHS sweep in this process (``workers=0``) on ``idaklu``, its choice inputs at their
defaults (one drive structure: one compilation), after a warm-up sweep."""


def sweep_one_core() -> None:
    """:data:`SWEEP_RUNS` hybrid samples of a sweep on one core, generated C and CasADi's VM."""
    print(f"\nsweep of {SWEEP_RUNS} hybrid samples on idaklu, one core (choice inputs at their defaults):")
    for label, env in (
        ("generated C", dict(os.environ)),
        ("CasADi VM", dict(os.environ, CC="/nonexistent/cc")),
    ):
        out = subprocess.run(
            [sys.executable, "-c", SWEEP, str(SWEEP_RUNS)],
            env=env,
            cwd=ROOT,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.split()
        wall, failed = float(out[0]), int(out[1])
        print(
            f"  {label:12s} {wall:7.1f} s ({1e3 * wall / SWEEP_RUNS:.1f} ms a sample, {failed} failed)",
            flush=True,
        )
        if label == "generated C":
            _target(
                f"sweep: {SWEEP_RUNS} hybrid samples on idaklu, one core", "s", wall, 30.0 * SWEEP_RUNS / 1000
            )
    print(f"  load average at the end: {os.getloadavg()[0]:.2f}")


SMALL_SWEEP = (("24", "3"), ("384", "1"))
"""The small sweep's runs of ``benchmarks/sweep.py``: 24 hybrid samples (issue 21's target), the
1-worker and 2-worker runs alternated 3 times (median ratio: this machine's speed moves by up
to ±25 % within seconds), and the issue's own workload, 384 samples (one worker ~46 s, as the
45.9 s of the issue's baseline; without the serial run), once."""


def small_sweep() -> None:
    """Hybrid sweeps on the scipy engine, one worker against two (``benchmarks/sweep.py``): the
    :data:`SMALL_SWEEP` runs, each printed whole with its fixed cost (the time outside the samples)."""
    for n, rounds in SMALL_SWEEP:
        extra = [] if n == "24" else ["--no-serial"]
        args = ["--n", n, "--rounds", rounds, *extra]
        print(f"\nsmall sweep: benchmarks/sweep.py {' '.join(args)} (scipy engine), unpinned:", flush=True)
        out = subprocess.run(
            [sys.executable, str(ROOT / "benchmarks" / "sweep.py"), *args],
            cwd=ROOT,
            capture_output=True,
            text=True,
            check=True,
            preexec_fn=_unpin,
        ).stdout
        print("  " + out.strip().replace("\n", "\n  "), flush=True)
        for line in filter(str.strip, out.splitlines()):
            value = line.split()[-1]
            row = f"small sweep: {n} hybrid samples, 2 workers vs"
            if line.startswith("speedup (1-worker"):
                _target(f"{row} 1 (scipy)", "x", float(value[:-1]), 1.7)
            if line.startswith("speedup (serial") and n == "24":
                _target(f"{row} serial (scipy)", "x", float(value[:-1]), 1.7)
            if line.startswith("2 workers: cluster start") and n == "24":
                _target("small sweep: fixed cluster start", "s", float(line.split()[4]), 4.0)


STARTUP = (
    (("run", "plug"), 1.0),
    (("params", "plug"), 0.6),
    (("run", "hybrid", "--engine", "idaklu"), 1.5),
)
"""The CLI commands of issue 21's start-up targets and their targets (s, median of 5 fresh processes)."""


def startup_targets() -> None:
    """Wall time of fresh ``hbrake`` processes, median of 5 (after one that warms the disk caches)."""
    print(f"\nstart-up, fresh processes (unpinned), median of 5; load average {os.getloadavg()[0]:.2f}:")

    for args, target in STARTUP:
        cli = [sys.executable, "-m", "hbrake", *args]
        subprocess.run(cli, capture_output=True, check=True, cwd=ROOT, preexec_fn=_unpin)
        walls = []
        for _ in range(5):
            t0 = time.perf_counter()
            subprocess.run(cli, capture_output=True, check=True, cwd=ROOT, preexec_fn=_unpin)
            walls.append(time.perf_counter() - t0)
        median = sorted(walls)[2]
        print(f"  hbrake {' '.join(args):35s} {median:6.2f} s (all: {', '.join(f'{w:.2f}' for w in walls)})")
        _target(f"hbrake {' '.join(args)} (median of 5)", "s", median, target)


def targets() -> None:
    """Every target measured in this run beside its value."""
    print(f"\nissue 21's targets, as measured above (load average now {os.getloadavg()[0]:.2f}):")
    print(f"{'target':62s} {'measured':>10s} {'target':>8s}  met")
    for row, unit, measured, target in TARGETS:
        met = measured >= target if unit == "x" else measured <= target
        bound = "≥" if unit == "x" else "≤"
        print(f"{row:62s} {measured:8.2f} {unit:2s} {bound}{target:6.2f}  {'yes' if met else 'no'}")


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
        _target(f"reference path {s} vs {OLD_COMMIT} (speed-up, aim 2x)", "x", wo / wn, 1.0)
    print(f"load average at the end: {os.getloadavg()[0]:.2f}\n", flush=True)


def main() -> None:
    reference_against_old()
    if "--reference" in sys.argv:
        targets()
        return
    around()
    sweep_one_core()
    small_sweep()
    startup_targets()
    if "--targets" in sys.argv:
        targets()
        return
    routes()
    free_acceleration()
    batch()
    startup()
    targets()


if __name__ == "__main__":
    main()
