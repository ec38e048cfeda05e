"""Benchmark ``hbrake sweep``: the same hybrid LHS sweep in this process and on 2 Dask workers.

Prints, for each engine, the wall time of :func:`hbrake.sweep.run` (the cluster's start and
close included), the sum of the samples' own wall times, the speedup of 2 workers over the
serial run, and the overhead per task:

* serial: ``(wall − Σ sample) / tasks`` (building the table, the progress, the journal);
* 2 workers: ``(2 · wall − Σ sample) / tasks``: the time the two workers are not simulating,
  per task (cluster start and close, scheduling, transfer, the tail when one worker is idle);
  then without the cluster's start and close (measured on their own, the same
  :func:`hbrake.sweep.local_cluster`) and without the tail (the busier worker's extra
  simulating time, during which the other has no task left), both paid once a sweep: what
  remains is Dask's cost per task (scheduling, transfer, the journal).

The per-sample time on the workers against the serial one says how much the two processes
slow each other down on this machine (shared caches and memory bandwidth, the scheduler and
the nannies on the same two cores), the part of a shortfall in speedup that is not Dask's
per-task cost.

The two tables are checked identical (inputs, status and metrics). Run with
``.venv/bin/python benchmarks/sweep.py [--n N] [--scenario S] [--seed S] [--engine E]
[--options O]`` (default 1,000 hybrid samples on the scipy engine over every input;
``--engine diffrax``: each task's samples of one drive structure solved together on the
compiled path; ``--options defaults``: the choice inputs held at their defaults, so that
every sample has the same structure and the compiled path compiles once). Prints; asserts
nothing but the identity of the tables.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

import pandas as pd

from hbrake import sweep


def _measure(label: str, **kw) -> tuple[pd.DataFrame, float]:
    print(f"{label}:", file=sys.stderr)
    start = time.perf_counter()
    frame = sweep.run(**kw, progress=sweep.Progress(sys.stderr))
    return frame, time.perf_counter() - start


def _cluster_lifecycle(workers: int) -> float:
    """Seconds to start and close the sweep's local cluster (best of 2)."""
    best = math.inf
    for _ in range(2):
        start = time.perf_counter()
        sweep.local_cluster(workers).close()
        best = min(best, time.perf_counter() - start)
    return best


def _tail(frame: pd.DataFrame) -> float:
    """The busier worker's simulating time beyond the other's (s)."""
    per = frame.groupby("worker")["wall_s"].sum()
    return float(per.max() - per.min())


def main() -> None:
    """Run the benchmark and print its table."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=1000, help="samples (default 1000)")
    p.add_argument("--scenario", default="hybrid")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--engine", default="scipy", choices=("scipy", "diffrax"), help="scipy (default) or diffrax (batched)"
    )
    p.add_argument(
        "--options",
        default="varied",
        choices=("varied", "defaults"),
        help="varied (default: every input, the choices too) or defaults (the choices held at their "
        "defaults: one drive structure, one compilation on the compiled path)",
    )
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
    tasks = math.ceil(args.n / sweep.CHUNK)
    print(
        f"hbrake sweep benchmark: {args.scenario}, lhs, {args.n} samples, {args.engine} engine, "
        f"options {args.options}, "
        f"{tasks} tasks of {sweep.CHUNK}, "
        f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f}"
    )
    serial, t_serial = _measure("serial", workers=0, **common)
    dask2, t_dask = _measure("2 workers", workers=2, **common)
    t_cluster = _cluster_lifecycle(2)
    same = serial.drop(columns=["wall_s", "worker"]).equals(dask2.drop(columns=["wall_s", "worker"]))
    rows = []
    for label, frame, wall, k in (("serial", serial, t_serial, 1), ("2 workers", dask2, t_dask, 2)):
        busy = float(frame.wall_s.sum())
        rows.append(
            {
                "engine": label,
                "wall_s": wall,
                "sum_samples_s": busy,
                "per_sample_ms": 1e3 * busy / len(frame),
                "overhead_per_task_ms": 1e3 * (k * wall - busy) / tasks,
                "per_task_dask_ms": 1e3 * (k * (wall - t_cluster) - busy - _tail(frame)) / tasks
                if k > 1
                else None,
                "failed": int((frame.status != "ok").sum()),
            }
        )
    table = pd.DataFrame(rows).set_index("engine")
    print(table.to_string(float_format=lambda x: f"{x:.4g}"))
    print(f"speedup (serial wall / 2-worker wall): {t_serial / t_dask:.3g}x")
    print(f"local cluster start + close: {t_cluster:.2f} s; tail: {_tail(dask2):.2f} s")
    slow = rows[1]["per_sample_ms"] / rows[0]["per_sample_ms"]
    print(f"per-sample time on the workers / serial: {slow:.3f}")
    print(f"tables identical (inputs, status, metrics): {same}")
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
