"""The worker's side of a sweep (:mod:`hbrake.analysis.sweep`): one task, and the local workers'
preload hooks, in a module that imports neither pandas nor the designs.

A local worker process imports this module as its preload (:func:`dask_setup`) and runs
:func:`run_chunk` (pickled by reference to this module), so that what it imports is what a
sample needs: ``distributed``, :mod:`hbrake.scenarios` and, on its first sample, the engine's
numbers (scipy, casadi). Measured (one core, load 0.1): ``import hbrake.analysis.sweep`` takes
0.39 s in a fresh process, 0.31 s of it pandas, which no sample uses; each worker paid it in
the cluster's start.

Each sample runs :func:`hbrake.scenarios.run <hbrake.scenarios.runner.run>` on its own (the
scenario's equations are cited there); a sample's exception becomes its row's one-line cause.
"""

from __future__ import annotations

import atexit
import contextlib
import multiprocessing
import os
import sys
import time

from hbrake import scenarios

STATUS_OK, STATUS_FAILED = "ok", "failed"
LOCAL = "local"
"""The ``worker`` of a sample run in this process (``workers=0``)."""


def _one_line(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {' '.join(str(exc).split())}"


def _worker_name() -> str:
    """The Dask worker running this task, or :data:`LOCAL` (a worker process has imported
    ``distributed``; this process, not having, is no worker and needs no import of it, ~0.3 s)."""
    if "distributed" not in sys.modules:
        return LOCAL
    try:
        # deferred: distributed adds ~0.5 s to an import (benchmarks/imports.py); only a cluster run needs it
        from distributed import get_worker

        w = get_worker()
    except (ImportError, ValueError):
        return LOCAL
    return str(w.name) if w.name is not None else str(w.address)


def run_chunk(
    scenario: str, samples: list[tuple[int, dict]], fixed: dict, engine: str, rtol: float
) -> list[dict]:
    """Run the samples of one chunk; every exception of a sample becomes a ``failed`` row.

    Parameters
    ----------
    scenario : str
        ``plug``, ``regen`` or ``hybrid``.
    samples : list of tuple
        Each sample's index (int) and its inputs (dict ``{SECTION.KEY: value}``).
    fixed : dict
        The ``--set`` inputs, applied to every sample.
    engine : str
        Passed to :func:`hbrake.scenarios.run <hbrake.scenarios.runner.run>`, with ``rtol``: each sample
        runs on its own, so
        that a row does not depend on the chunk it is in.
    rtol : float
        The engine's relative tolerance.

    Returns
    -------
    list of dict
        Per sample: ``sample``, ``status``, ``cause``, the metrics, ``wall_s``, ``worker``.
    """
    worker = _worker_name()
    out = []
    for k, inputs in samples:
        start = time.perf_counter()
        row = _row(_run_one(scenario, {**fixed, **inputs}, rtol, engine))
        out.append({"sample": k, **row, "wall_s": time.perf_counter() - start, "worker": worker})
    return out


def _row(result) -> dict:
    """The status, cause and metrics of one sample's result or exception."""
    if isinstance(result, BaseException):
        return {"status": STATUS_FAILED, "cause": _one_line(result)}
    return {"status": STATUS_OK, "cause": "", **result.metrics}


def _run_one(scenario: str, inputs: dict, rtol: float, engine: str):
    """``run()`` of one sample, or the exception that ended it (a failed sample is a row with
    its cause, never a lost sweep)."""
    try:
        return scenarios.run(scenario, inputs, rtol=rtol, engine=engine)
    except Exception as exc:  # noqa: BLE001 - returned, becomes the row's cause
        return exc


# --- the local workers' preload ---------------------------------------------------------


def dask_setup(worker) -> None:
    """Dask's preload hook, run by each local worker process as it starts
    (``preload=["hbrake.analysis._sweep_task"]`` in ``hbrake.analysis.sweep.local_cluster``):
    the process, all its threads, is pinned to one CPU, ``name``
    modulo the CPUs it may use (Linux; elsewhere, or for a worker not named by a number,
    nothing). Why: measured with the compiled engine of the time (JAX, whose CPU client sized
    its thread pool by the CPUs the process may use; removed since), two unpinned worker
    processes on 2 cores took 157 ms a hybrid sample, one pinned worker 97 ms (80 samples). The
    scipy path is not changed by it (1.20 s a sample pinned or not, measured); IDAKLU runs one
    thread (``num_threads`` 1) and was not measured unpinned.

    Parameters
    ----------
    worker : distributed.Worker
        The worker starting.
    """
    cpus = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_setaffinity") else []
    if not cpus or not isinstance(worker.name, int):
        return
    cpu = {cpus[worker.name % len(cpus)]}
    for tid in os.listdir("/proc/self/task"):
        with contextlib.suppress(OSError):  # a thread that ended meanwhile
            os.sched_setaffinity(int(tid), cpu)


_EXITING: list[bool] = []
"""Set once ``_exit_at_once`` has begun (it runs the other exit functions itself)."""


def dask_teardown(worker) -> None:
    """Dask's preload hook at a local worker's close: the worker process, once its exit
    functions have run, ends without tearing the interpreter down (``_exit_at_once``).

    Why: the teardown of an interpreter that has imported ``distributed``, hbrake, scipy and
    casadi takes 0.15–0.26 s (measured, one core), which every sweep on local workers waited
    for in the cluster's close.

    Only in a process started by another (a nanny's worker process): a worker run in the
    calling process (``processes=False``) leaves that process's exit as it is.

    Parameters
    ----------
    worker : distributed.Worker
        The worker closing.
    """
    if multiprocessing.parent_process() is not None:
        atexit.register(_exit_at_once)


def _exit_at_once() -> None:
    """An exit function: the exit functions registered before it (logging's flush among them),
    then the standard streams flushed, then ``os._exit(0)`` (the worker closed: Dask's nanny,
    closing it, reads no exit status). Only the interpreter's teardown is skipped: the
    worker's work, its results and its close are done by then (the process's non-daemon
    threads and multiprocessing's finalizers have been joined before any exit function)."""
    if _EXITING:
        return
    _EXITING.append(True)
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):  # a closed or broken stream: nothing to flush
            stream.flush()
    os._exit(0)
