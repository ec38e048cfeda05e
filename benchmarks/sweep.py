"""Benchmark ``hbrake sweep``: the same hybrid LHS sweep in this process, on 1 and on 2 Dask workers.

The serial run (:func:`hbrake.analysis.sweep.run` with ``workers=0``) has this process pinned to
one core, as each local worker is. The pin is lifted, then the 1-worker run (issue 21's baseline:
"24 hybrid samples take 45.9 s on one local worker and 33.8 s on two") and the 2-worker run, each
on the sweep's own local cluster (:func:`hbrake.analysis.sweep.local_cluster`: pinned workers,
:func:`hbrake.analysis._sweep_task.dask_setup`), started here so that Dask's task stream can be
recorded, and :func:`hbrake.analysis.sweep.run` submitting to it (``scheduler=``); its wall time
is the cluster's start + the sweep + the close.

Prints, per run: wall time, the sum of the samples' own wall times (``wall_s``: all of a
task's work, the imports and tracing of a worker's first task included), the time a sample
takes; the speedups (serial wall / 2-worker wall, 1-worker wall / 2-worker wall); and, from the
task stream, Dask's overhead per task, measured, not inferred:

* ``gap``: on each worker, the time between the end of one task and the start of its next
  (scheduling, sending the result, receiving the next task) plus the stream's non-compute
  actions (transfer, deserialisation), summed over the workers, per task;
* ``in task, not in a sample``: a task's compute time that is not in its samples' wall
  times (the call into ``run_chunk``, the rows);
* ``lead`` and ``tail``: once a sweep, the time before a worker's first task (the client's
  connection, the submission) and after its last (the other worker still running).

The per-sample time on the workers against the serial one says how much the two processes
slow each other down on this machine (shared caches and memory bandwidth, the scheduler and
the client on the same two cores) and how much each worker's first task costs (every worker
traces the equations and, on the compiled engine, loads the compiled functions once).

``--rounds R`` runs the 1-worker and the 2-worker sweep alternately R times and prints the
median of their ratios (this machine's speed moves by up to ±25 % from one ten seconds to the
next, measured: the same 8 pinned hybrid samples took 0.97–1.62 s); ``--no-serial`` leaves the
serial run out (the issue's workload, ``--n 384``: one worker ~46 s, as the issue's 45.9 s
baseline). Each cluster run also prints its time outside the samples (wall less the samples'
wall times per worker: the start, the close, Dask's time and the tail), the fixed cost F that
the speedup ``(F + W) / (F + W / 2)`` is bounded by, and the speedup at the same work: the
2-worker wall less half the difference between the two runs' sums of samples (what the
speedup would be had the machine run both at one speed; it also hides what two workers
running together really cost, and the second worker's first-task imports).

The tables are checked identical (inputs, status and metrics). Run with
``.venv/bin/python benchmarks/sweep.py [--n N] [--scenario S] [--seed S] [--engine E]
[--options O] [--chunk C] [--rounds R] [--no-serial]`` (default 1,000 hybrid samples on the
scipy engine over every input; ``--engine idaklu``: the compiled engine, each sample on its own
as on scipy; ``--options defaults``: the choice inputs held at their defaults, so that every
sample has the same drive structure and the compiled engine compiles once; ``--chunk``: samples
per task, default :func:`hbrake.analysis.sweep.chunk_size`). Prints; asserts nothing but the
identity of the tables.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from statistics import median
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import pandas as pd

# Nothing else at the top: each spawned worker runs this script's top level again (as
# ``__mp_main__``), so an import here would be one more import in every worker's start (pandas:
# 0.31 s), which the ``hbrake sweep`` command's workers do not pay; hbrake, pandas and distributed
# are imported in the functions.


def _serial(**kw) -> tuple[pd.DataFrame, float]:
    """The serial run with this process pinned to one core (lifted afterwards)."""
    from hbrake.analysis import sweep

    cpus = os.sched_getaffinity(0)
    os.sched_setaffinity(0, {min(cpus)})
    print("serial (one core):", file=sys.stderr)
    try:
        start = time.perf_counter()
        frame = sweep.run(workers=0, progress=sweep.Progress(sys.stderr), **kw)
        return frame, time.perf_counter() - start
    finally:
        os.sched_setaffinity(0, cpus)


def _on_cluster(workers: int, **kw) -> tuple[pd.DataFrame, dict, list[dict]]:
    """The sweep on a local cluster started here; its phases' times and the task stream."""
    from distributed import Client, get_task_stream

    from hbrake.analysis import sweep

    print(f"{workers} workers:", file=sys.stderr)
    t0 = time.perf_counter()
    cluster = sweep.local_cluster(workers)
    client = Client(cluster)
    t1 = time.perf_counter()
    with get_task_stream(client) as stream:
        w0 = time.time()
        frame = sweep.run(scheduler=cluster.scheduler_address, progress=sweep.Progress(sys.stderr), **kw)
        w1 = time.time()
    t2 = time.perf_counter()
    client.close()
    cluster.close()
    t3 = time.perf_counter()
    times = {"start": t1 - t0, "sweep": t2 - t1, "close": t3 - t2, "wall": t3 - t0, "w0": w0, "w1": w1}
    return frame, times, stream.data


def _stream(data: list[dict], w0: float, w1: float) -> dict:
    """Dask's overhead per worker, summed (s), from the task stream."""
    per: dict[str, list] = {}
    other = 0.0
    for task in data:
        for s in task["startstops"]:
            if s["action"] == "compute":
                per.setdefault(task["worker"], []).append((s["start"], s["stop"]))
            else:
                other += s["stop"] - s["start"]
    gap = lead = tail = compute = 0.0
    for spans in per.values():
        spans.sort()
        gap += sum(b[0] - a[1] for a, b in zip(spans, spans[1:], strict=False))
        lead += spans[0][0] - w0
        tail += w1 - spans[-1][1]
        compute += sum(b - a for a, b in spans)
    return {"gap": gap + other, "lead": lead, "tail": tail, "compute": compute, "tasks": len(data)}


def main() -> None:
    """Run the benchmark and print its table."""
    import pandas as pd

    from hbrake.analysis import sweep
    from hbrake.solve.simulate import ENGINES

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=1000, help="samples (default 1000)")
    p.add_argument("--scenario", default="hybrid")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--engine", default="scipy", choices=ENGINES, help="scipy (default) or idaklu (compiled)")
    p.add_argument(
        "--options",
        default="varied",
        choices=("varied", "defaults"),
        help="varied (default: every input, the choices too) or defaults (the choices held at their "
        "defaults: one drive structure, one compilation on the compiled engine)",
    )
    p.add_argument("--chunk", type=int, default=None, help="samples per task (default: sweep.chunk_size)")
    p.add_argument(
        "--rounds", type=int, default=1, help="the 1-worker and 2-worker runs, alternately, this many times"
    )
    p.add_argument("--no-serial", action="store_true", help="without the serial run")
    args = p.parse_args()
    common = {
        "scenario": args.scenario,
        "design": "lhs",
        "n": args.n,
        "seed": args.seed,
        "engine": args.engine,
    }
    if args.options == "defaults":
        common["vary"] = [f.name for f in sweep.factors(args.scenario) if not f.levels]
    chunk = sweep.chunk_size(args.n) if args.chunk is None else args.chunk
    common["chunk"] = chunk
    tasks = math.ceil(args.n / chunk)
    print(
        f"hbrake sweep benchmark: {args.scenario}, lhs, {args.n} samples, {args.engine} engine, "
        f"options {args.options}, {tasks} tasks of {chunk}, "
        f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}"
    )
    if args.no_serial:  # this process's first sweep imports what drawing a design needs: not timed
        sweep.run(**{**common, "n": 2, "chunk": 1}, workers=0)
    serial, t_serial = (None, math.nan) if args.no_serial else _serial(**common)
    pairs = []
    for _ in range(max(1, args.rounds)):
        pairs.append((_on_cluster(1, **common), _on_cluster(2, **common)))
    (dask1, times1, _), (dask2, times, data) = pairs[-1]
    st = _stream(data, times["w0"], times["w1"])
    same = all(
        pairs[0][0][0].drop(columns=["wall_s", "worker"]).equals(f.drop(columns=["wall_s", "worker"]))
        for f in [*([serial] if serial is not None else []), *(r[0] for pair in pairs for r in pair)]
    )
    runs = [("1 worker", dask1, times1["wall"]), ("2 workers", dask2, times["wall"])]
    if serial is not None:
        runs.insert(0, ("serial", serial, t_serial))
    rows = [
        {"run": name, "wall_s": wall, "sum_samples_s": f.wall_s.sum(), "per_sample_ms": 1e3 * f.wall_s.mean()}
        for name, f, wall in runs
    ]
    if len(pairs) > 1:
        print(f"last of {len(pairs)} rounds:")
    print(pd.DataFrame(rows).set_index("run").to_string(float_format=lambda x: f"{x:.4g}"))
    if serial is not None:
        print(f"speedup (serial wall / 2-worker wall): {t_serial / times['wall']:.3f}x")
    ratios = [one[1]["wall"] / two[1]["wall"] for one, two in pairs]
    listed = ", ".join(f"{r:.3f}" for r in ratios)
    each = f"; median of {len(ratios)} rounds: {listed}" if len(ratios) > 1 else ""
    print(f"speedup (1-worker wall / 2-worker wall, both clusters started here{each}): {median(ratios):.3f}x")
    extra = [(two[0].wall_s.sum() - one[0].wall_s.sum()) / 2 for one, two in pairs]
    same_work = [one[1]["wall"] / (two[1]["wall"] - x) for (one, two), x in zip(pairs, extra, strict=True)]
    print(
        "speedup at the same work (the 2-worker wall less half the difference of the samples' sums: "
        f"this machine's speed moves between the runs): {median(same_work):.3f}x"
    )
    for label, t, f in (("1 worker", times1, dask1), ("2 workers", times, dask2)):
        print(
            f"{label}: cluster start {t['start']:.2f} s, sweep {t['sweep']:.2f} s, close {t['close']:.2f} s; "
            f"outside the samples {t['wall'] - f.wall_s.sum() / int(label[0]):.2f} s"
        )
    print(
        f"Dask's overhead per task (task stream, {st['tasks']} tasks): gap {1e3 * st['gap'] / tasks:.2f} ms; "
        f"in task, not in a sample {1e3 * (st['compute'] - dask2.wall_s.sum()) / tasks:.2f} ms"
    )
    print(f"once a sweep, summed over the workers: lead {st['lead']:.2f} s, tail {st['tail']:.2f} s")
    if serial is not None:
        outside = t_serial - serial.wall_s.sum()
        print(f"serial: time outside the samples {1e3 * outside / tasks:.2f} ms a task")
        print(f"per-sample time on the workers / serial: {dask2.wall_s.mean() / serial.wall_s.mean():.3f}")
    print(f"per-sample time on 2 workers / on 1: {dask2.wall_s.mean() / dask1.wall_s.mean():.3f}")
    print(f"tables identical (inputs, status, metrics): {same}")
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
