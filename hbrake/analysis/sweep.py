"""Sweeps: a scenario run over a design of its plausible inputs, on Dask distributed.

``run(scenario, design, n, seed, ...)`` draws the sample table up front from ``(design, n,
seed, factors)`` (:mod:`hbrake.analysis._sweep_design`: the designs, the mapping from the unit cube
onto numeric and discrete inputs), cuts it into chunks of ``chunk`` consecutive samples (by
default :func:`chunk_size` of the sample count: independent of the number of workers, so
that the table, its ``chunk`` column included, is too) and runs each chunk as one task:

* ``workers=0``: in this process, for debugging;
* ``workers=K`` (default: one per core): a :class:`distributed.LocalCluster` of ``K``
  single-threaded worker processes, closed at the end;
* ``scheduler="tcp://HOST:PORT"``: an existing cluster (``dask scheduler`` / ``dask worker``,
  README).

Every sample becomes one row: its index and chunk, the inputs varied, ``status`` (``ok`` or
``failed``) with the one-line ``cause`` of a failure, every braking metric of
:data:`hbrake.scenarios.metrics.REGISTRY` (NaN where it does not apply or the sample failed), the
sample's wall time and the worker that ran it. Rows are ordered by sample, so the input,
status and metric columns are the same whatever the engine and the number of workers.

A worker lost mid-sweep costs only the chunk it was running: the scheduler gives that task
to another worker (up to ``distributed.scheduler.allowed-failures`` times, then its samples
are rows ``failed`` with the cause). With ``out``, each finished chunk is written to a
journal folder beside the output (``OUT.journal/``); Ctrl-C (:class:`Interrupted`) keeps the
journal, writes the rows done and a manifest saying ``partial``; ``resume=True`` runs only
the chunks missing from the journal. The table is written atomically (a temporary file
renamed), with the manifest ``OUT.manifest.json`` beside it: hbrake version (``version``;
``hbrake`` too, its old name, for one release), git commit, the
design, seed, factors and their ranges, the ``--set`` inputs, engine, dates and
``complete`` or ``partial``.

Analyses: :func:`morris` and :func:`sobol` (from :mod:`hbrake.analysis._sweep_design`) return tidy
tables; :func:`load` reads a stored sweep with its manifest.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.metadata
import json
import logging
import math
import os
import shutil
import signal
import sys
import tempfile
import threading
import time
import uuid
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import IO, Any

import numpy as np
import pandas as pd

from hbrake import _provenance, scenarios
from hbrake._validate import file_mode
from hbrake.analysis import _sweep_task
from hbrake.analysis._sweep_design import DESIGNS, Factor, factors, morris, sample_table, size, sobol
from hbrake.analysis._sweep_task import STATUS_FAILED, STATUS_OK, _one_line, run_chunk
from hbrake.errors import DataFileError, ParameterError
from hbrake.scenarios import metrics
from hbrake.solve.simulate import DEFAULT_RTOL, ENGINES

__all__ = [
    "DESIGNS",
    "CHUNK",
    "chunk_size",
    "Interrupted",
    "Progress",
    "run",
    "load",
    "read_json",
    "morris",
    "sobol",
    "factors",
    "manifest_path",
]

CHUNK = 8
"""Most samples per task (the chunks do not depend on the number of workers)."""
MIN_TASKS = 48
"""Fewest tasks a sweep of at least this many samples is cut into (a sweep of fewer runs one
sample a task). Why: the last task ends the sweep, so on two workers the other worker may wait
up to a task at the end; at 48 tasks that is at most 1/24 of a worker's share, and a hybrid
sample takes 50–270 ms on the scipy engine (measured), so a small sweep runs one sample a task.
A task costs ~1 ms of Dask's time between tasks (``benchmarks/sweep.py``: the task stream's
gap). The former 8 tasks (24 hybrid samples in chunks of 3) left 0.3–0.7 s of the two workers'
time idle at the end (measured, summed over the workers)."""


def chunk_size(samples: int) -> int:
    """Samples per task of a sweep of ``samples``: :data:`CHUNK`, or fewer so that there are
    at least ``MIN_TASKS`` tasks (a function of the sample count only).

    Parameters
    ----------
    samples : int
        The sweep's sample count.

    Returns
    -------
    int
        ``min(CHUNK, max(1, ceil(samples / MIN_TASKS)))``.
    """
    return min(CHUNK, max(1, math.ceil(samples / MIN_TASKS)))


FORMATS = (".parquet", ".csv")


class Interrupted(KeyboardInterrupt):
    """Ctrl-C during a sweep: the rows done are kept (journal, partial table and manifest)."""

    def __init__(self, done: int, total: int, journal: Path | None):
        super().__init__(done, total, journal)
        self.done, self.total, self.journal = done, total, journal

    def __str__(self) -> str:
        kept = f"; kept in {self.journal} (complete it with --resume)" if self.journal else ""
        return f"{self.done} of {self.total} samples done{kept}"


def metric_names() -> list[str]:
    """The metric columns: every braking metric of the registry."""
    return [m.name for m in metrics.REGISTRY if m.fn is not None]


def manifest_path(out: Path) -> Path:
    """``OUT.manifest.json`` beside ``OUT`` (its suffix replaced)."""
    return out.with_suffix(".manifest.json")


def journal_path(out: Path) -> Path:
    """The journal folder ``OUT.journal`` beside ``OUT``."""
    return out.with_name(out.name + ".journal")


# --- one task ---------------------------------------------------------------------------


def _frame(records: list[dict], table: pd.DataFrame, fs: tuple[Factor, ...], chunk: int) -> pd.DataFrame:
    """Rows of ``records`` in the sweep's column order and types (inputs from ``table``)."""
    rows = sorted(records, key=lambda r: r["sample"])
    k = np.array([r["sample"] for r in rows], dtype=np.int64)
    cols: dict[str, Any] = {"sample": k, "chunk": k // chunk}
    for f in fs:
        cols[f.name] = table[f.name].to_numpy()[k]
    cols["status"] = np.array([str(r["status"]) for r in rows], dtype=object)
    cols["cause"] = np.array([c if isinstance(c := r.get("cause"), str) else "" for r in rows], dtype=object)
    for name in [*metric_names(), "wall_s"]:
        cols[name] = np.array([_number(r.get(name)) for r in rows], dtype=np.float64)
    cols["worker"] = np.array([str(r["worker"]) for r in rows], dtype=object)
    out = pd.DataFrame(cols)
    for f in fs:
        out[f.name] = out[f.name].astype("str" if f.levels else "float64")
    for c in ("status", "cause", "worker"):
        out[c] = out[c].astype("str")
    return out


def _number(x: Any) -> float:
    """A metric's value as a float, NaN for a missing or non-numeric one."""
    return float(x) if isinstance(x, int | float | np.number) else math.nan


# --- the specification, journal and manifest --------------------------------------------


def _spec(scenario, design, n, seed, fs, fixed, engine, rtol, chunk, space="register") -> dict:
    """What determines the table (a resumed sweep must match it)."""
    return {
        "scenario": scenario,
        "space": space,
        "design": design,
        "n": n,
        "seed": seed,
        "factors": [f.describe() for f in fs],
        "fixed": fixed,
        "engine": engine,
        "rtol": rtol,
        "chunk": chunk,
    }


def _atomic(path: Path, fill: Callable[[Path], None]) -> None:
    """``fill(tmp)`` writes a temporary file in ``path``'s folder, renamed onto ``path``."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    os.close(fd)
    try:
        fill(Path(tmp))
        os.chmod(tmp, file_mode(path))
        os.replace(tmp, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)


def write_json(path: Path, doc: dict) -> None:
    """Write ``doc`` to ``path`` as indented JSON, atomically (a temporary file renamed onto it).

    Parameters
    ----------
    path : pathlib.Path
        The file (its folder exists).
    doc : dict
        A JSON object without NaN or infinities.
    """

    def fill(tmp: Path) -> None:
        tmp.write_text(json.dumps(doc, indent=1, allow_nan=False) + "\n", encoding="utf-8")

    _atomic(path, fill)


def write_table(frame: pd.DataFrame, path: Path) -> None:
    """The table as Parquet (pyarrow) or CSV, by ``path``'s suffix, written atomically."""

    def fill(tmp: Path) -> None:
        if path.suffix == ".csv":
            frame.to_csv(tmp, index=False)
        else:
            frame.to_parquet(tmp, index=False, engine="pyarrow")

    _atomic(path, fill)


def read_table(path: Path) -> pd.DataFrame:
    """A table written by :func:`write_table`."""
    if path.suffix == ".csv":
        return pd.read_csv(path, keep_default_na=False, na_values=[""])
    return pd.read_parquet(path, engine="pyarrow")


def _check_out(out: Path) -> None:
    where = f"--out '{out}'"
    if out.suffix not in FORMATS:
        raise ParameterError(f"{where}: the name must end in {' or '.join(FORMATS)}")
    if out.is_dir():
        raise ParameterError(f"{where}: is a directory (give a file name)")
    if not out.parent.is_dir():
        raise ParameterError(f"{where}: folder '{out.parent}' does not exist (create it first)")
    if not os.access(out.parent, os.W_OK):
        raise ParameterError(f"{where}: cannot write in folder '{out.parent}'")


class _Journal:
    """The chunk files of a sweep in progress (``OUT.journal/chunk-NNNNNN.json``: a task's rows as
    it returned them, JSON with NaN, each float's shortest repr, so read back exactly).

    Why JSON and not a table: a chunk's file is written by this process while the workers run
    on the same cores; framing a chunk and writing it as Parquet took 11–19 ms a chunk, JSON
    well under 1 ms (measured)."""

    def __init__(self, folder: Path, spec: dict, resume: bool):
        self.folder, self.new = folder, not resume
        spec_file = folder / "spec.json"
        if resume:
            if not spec_file.is_file():
                raise ParameterError(f"--resume: no journal of an unfinished sweep at '{folder}'")
            old = json.loads(spec_file.read_text(encoding="utf-8"))
            for key in spec:
                if old.get(key) != spec[key]:
                    raise ParameterError(
                        f"--resume: {key} = {old.get(key)!r} in the journal '{folder}', "
                        f"{spec[key]!r} now: give the same sweep"
                    )
        else:
            if folder.exists():
                raise ParameterError(
                    f"an unfinished sweep's journal exists at '{folder}': add --resume to complete it, "
                    f"or delete it"
                )
            folder.mkdir()
            write_json(spec_file, spec)

    def file(self, chunk: int) -> Path:
        return self.folder / f"chunk-{chunk:06d}.json"

    def done(self) -> dict[int, list[dict]]:
        out = {}
        for path in sorted(self.folder.glob("chunk-*.json")):
            out[int(path.stem.split("-")[1])] = json.loads(path.read_text(encoding="utf-8"))
        return out

    def write(self, chunk: int, records: list[dict]) -> None:
        def fill(tmp: Path) -> None:
            tmp.write_text(json.dumps(records, default=_json_number), encoding="utf-8")

        _atomic(self.file(chunk), fill)

    def remove(self) -> None:
        shutil.rmtree(self.folder, ignore_errors=True)


def _json_number(x: Any) -> Any:
    """A NumPy scalar of a row as its Python value (JSON's ``default``)."""
    if isinstance(x, np.generic):
        return x.item()
    raise TypeError(f"{type(x).__name__} in a sweep's row is not JSON")


# --- progress ---------------------------------------------------------------------------


class Progress:
    """Progress on ``stream``: a bar with rate and ETA on a terminal, plain lines otherwise."""

    def __init__(self, stream: IO[str] | None = None, tty: bool | None = None):
        self.stream = stream if stream is not None else sys.stderr
        self.tty = self.stream.isatty() if tty is None else tty
        self.total, self.start, self.last, self.first, self.shown, self.step = (
            0,
            time.monotonic(),
            -math.inf,
            0,
            0,
            1,
        )

    def begin(self, total: int, done: int) -> None:
        """The sweep's size; samples already done (a resumed sweep) are not counted in the rate."""
        self.total, self.first, self.shown = total, done, done
        self.step = max(1, total // 20)
        self.start = time.monotonic()

    def __call__(self, done: int, failed: int) -> None:
        now = time.monotonic()
        final = done >= self.total
        if self.tty:
            if not final and now - self.last < 0.1:
                return
        elif not final and done - self.shown < self.step and now - self.last < 10.0:
            return
        self.last, self.shown = now, done
        elapsed = now - self.start
        rate = (done - self.first) / elapsed if elapsed > 0 else 0.0
        eta = (self.total - done) / rate if rate > 0 else math.nan
        eta_text = "--" if not math.isfinite(eta) else f"{eta:.0f} s"
        pct = 100.0 * done / self.total if self.total else 100.0
        text = f"{done}/{self.total} samples ({pct:.0f} %), {failed} failed, {rate:.3g}/s, ETA {eta_text}"
        with contextlib.suppress(OSError, ValueError):
            if self.tty:
                width = 30
                fill = int(width * done / self.total) if self.total else width
                self.stream.write(f"\r[{'#' * fill}{'.' * (width - fill)}] {text}" + ("\n" if final else ""))
            else:
                self.stream.write(f"hbrake sweep: {text}\n")
            self.stream.flush()


# --- the engines ------------------------------------------------------------------------


def _serial(tasks: list[tuple[int, tuple]], done: Callable[[int, list[dict]], None]) -> None:
    for c, args in tasks:
        done(c, run_chunk(*args))


def _lost(args: tuple, exc: BaseException) -> list[dict]:
    """Rows ``failed`` for a task that raised on the cluster (e.g. its workers kept dying)."""
    cause = _one_line(exc)
    return [
        {"sample": k, "status": STATUS_FAILED, "cause": cause, "wall_s": math.nan, "worker": ""}
        for k, _ in args[1]
    ]


@contextlib.contextmanager
def _workers_ignore_ctrl_c():
    """SIGINT ignored while the local workers start: they inherit the disposition (through
    ``exec``, from whichever thread of this process starts them), so Ctrl-C at a terminal, which
    signals the whole process group, reaches only this process, which then closes the cluster,
    and the workers do not each print a traceback. A Ctrl-C during the start itself (0.4–0.9 s
    measured) is lost: blocking the signal instead would defer it, but the workers are started
    by the cluster's event-loop thread, whose mask this thread cannot set."""

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


CLUSTER_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.worker.memory.monitor-interval": "1s",
}
"""Dask configuration of the local cluster (its scheduler and nannies, in this process, and
its workers), for CPU-bound tasks that hold little data, on a machine the sweep fills:

* the workers' statistical profiler (on by default: it samples the task thread's stack every
  10 ms, for the dashboard) is off: measured on 160 hybrid samples on 2 workers, the time a
  sample takes fell from 1.265 to 1.182 s (serial: 1.120 s);
* Dask's ``MALLOC_TRIM_THRESHOLD_=65536`` (glibc returns freed memory to the system at once,
  for workers that hold data) is not set: a compiled hybrid sample (on JAX, since removed) on
  2 warm pinned workers took 113.5 ms with it, 107 ms without (a plain pinned process: 97 ms
  without, 108 ms with it); the scipy path is not changed by it;
* the event loops' tick (20 ms by default; it measures how long a loop was blocked), the
  system monitor (500 ms) and the memory monitor (100 ms) run less often: an idle 2-worker
  cluster took 3.65 % of a core in this process and 1.8 % in each worker, now 1.0 % and
  0.4 % (measured over 20 s), time the tasks get back; the memory limit is then checked
  every second."""


def local_cluster(workers: int):
    """The sweep's ``LocalCluster``: ``workers`` single-threaded worker processes,
    spawned (a clean interpreter: a fork would copy the locks this process's threads hold,
    dask/distributed#3555), started with Ctrl-C ignored (:func:`_workers_ignore_ctrl_c`), without
    the workers' statistical profiler (:data:`CLUSTER_CONFIG`), each pinned to a CPU
    (:func:`hbrake.analysis._sweep_task.dask_setup`, the preload: the workers import that module,
    not this one with pandas)."""
    # deferred: dask adds ~0.2 s to an import (benchmarks/imports.py); only a cluster run needs it
    import dask
    from distributed import LocalCluster

    cluster = None
    config = {**CLUSTER_CONFIG, "distributed.worker.multiprocessing-method": "spawn"}
    try:
        with _workers_ignore_ctrl_c(), dask.config.set(config):
            cluster = LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=":0",  # any free port: the default 8787 may be taken
                silence_logs=logging.ERROR,  # not the workers' warnings when Ctrl-C stops them mid-task
                preload=[_sweep_task.__name__],  # dask_setup: each worker pinned to a CPU
            )
    except BaseException:  # e.g. Ctrl-C just after the start: the workers are not left behind
        if cluster is not None:
            cluster.close()
        raise
    return cluster


def _dask(
    tasks: list[tuple[int, tuple]],
    done: Callable[[int, list[dict]], None],
    workers: int,
    scheduler: str | None,
    token: str,
) -> None:
    # deferred: distributed adds ~0.5 s to an import (benchmarks/imports.py); only a cluster run needs it
    from distributed import Client, as_completed

    cluster = client = None
    try:  # the cluster is closed whatever happens once it exists (a Ctrl-C during its start too)
        if scheduler is not None:
            try:
                client = Client(scheduler, timeout="20s")
            except (OSError, TimeoutError, ValueError) as exc:
                raise ParameterError(f"--scheduler {scheduler!r}: cannot connect: {_one_line(exc)}") from None
        else:
            cluster = local_cluster(workers)
            client = Client(cluster)
        args_of, pending = {}, as_completed()
        for c, args in tasks:
            fut = client.submit(run_chunk, *args, key=f"hbrake-sweep-{token}-{c:06d}", pure=False)
            pending.add(fut)
            args_of[fut.key] = (c, args)
        for fut in pending:
            c, args = args_of[fut.key]
            try:
                records = fut.result()
            except Exception as exc:  # KilledWorker after repeated losses, or a worker without hbrake
                records = _lost(args, exc)
            done(c, records)
            fut.release()
    finally:  # closing the client releases its futures: the scheduler forgets the tasks left
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()


# --- the sweep --------------------------------------------------------------------------


def _fixed(scenario: str, sets: dict | None) -> dict:
    ent = scenarios.entries(scenario)
    out = {}
    for key, text in (sets or {}).items():
        if key not in ent:
            raise ParameterError(f"--set {key}: unknown input for scenario {scenario} (see hbrake params)")
        out[key] = ent[key].parse(text)
    return out


def run(
    scenario: str,
    design: str = "lhs",
    n: int = 64,
    seed: int = 0,
    *,
    vary: Iterable[str] | None = None,
    sets: dict | None = None,
    out: str | Path | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    engine: str = "scipy",
    rtol: float | None = None,
    chunk: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    space: str = "register",
) -> pd.DataFrame:
    """Run a sweep; returns its table (module docstring), with ``attrs["sweep"]`` the spec.

    Parameters
    ----------
    scenario : str
        ``plug``, ``regen`` or ``hybrid``.
    design : str
        One of :data:`hbrake.analysis._sweep_design.DESIGNS`.
    n : int
        The design's size (:mod:`hbrake.analysis._sweep_design`: trajectories, base samples, samples
        or levels per axis).
    seed : int
        Seed of the design.
    vary : iterable of str, optional
        ``KEY``, ``KEY=LOW:HIGH`` or ``KEY=A,B`` (:func:`factors`); default every register
        input the scenario uses that is not marked ``sweep = false``.
    sets : dict, optional
        ``{SECTION.KEY: value}`` applied to every sample (checked against the range).
    out : str or pathlib.Path, optional
        ``.parquet`` or ``.csv``; with it the journal, the manifest and ``resume``.
    workers : int, optional
        0 in this process; K worker processes of a LocalCluster (default: one per core).
    scheduler : str, optional
        Address of an existing Dask scheduler (not with ``workers``).
    resume : bool
        Complete the partial sweep whose journal is beside ``out``.
    engine, rtol
        Passed to :func:`hbrake.scenarios.run <hbrake.scenarios.runner.run>` (``rtol`` default: the engine's
        :data:`~hbrake.solve.simulate.DEFAULT_RTOL`).
    chunk : int, optional
        Samples per task (default :func:`chunk_size` of the sample count; recorded in the
        manifest and the journal, so that ``resume`` cuts the same chunks).
    progress : callable, optional
        ``progress(done, failed)`` after each chunk (:class:`Progress`).
    space : str
        ``register`` (default: the allowed ranges) or ``plausible`` (each entry's plausible
        range or choices; :data:`hbrake.analysis._sweep_design.SPACES`).

    Returns
    -------
    pandas.DataFrame

    Raises
    ------
    hbrake.errors.ParameterError
        Bad input (one line).
    Interrupted
        Ctrl-C; the rows done are kept when ``out`` is given.
    """
    _check_run(engine, workers, scheduler, chunk, seed, resume and out is None)
    rtol = DEFAULT_RTOL[engine] if rtol is None else rtol
    fixed = _fixed(scenario, sets)
    fs = factors(scenario, list(vary or []), fixed, space)
    count = size(design, n, fs)
    chunk = chunk_size(count) if chunk is None else chunk
    spec = _spec(scenario, design, n, seed, fs, fixed, engine, rtol, chunk, space)
    out_path = Path(out) if out is not None else None
    if out_path is not None:
        _check_out(out_path)
    table = sample_table(design, n, seed, fs)
    total = len(table)
    journal = _Journal(journal_path(out_path), spec, resume) if out_path is not None else None
    started = _provenance.now()
    chunks = {} if journal is None else journal.done()
    tasks = _tasks(table, fs, chunk, set(chunks), (scenario, fixed, engine, rtol))
    counts = {"done": sum(len(r) for r in chunks.values())}
    counts["failed"] = sum(r["status"] != STATUS_OK for rows in chunks.values() for r in rows)
    if isinstance(progress, Progress):
        progress.begin(total, counts["done"])

    def done(c: int, records: list[dict]) -> None:
        # The rows are framed once, at the end (a frame a task cost this process ~6 ms of the
        # cores the workers run on, measured); the journal keeps them as they came.
        if journal is not None:
            journal.write(c, records)
        chunks[c] = records
        counts["done"] += len(records)
        counts["failed"] += sum(r["status"] != STATUS_OK for r in records)
        if progress is not None:
            progress(counts["done"], counts["failed"])

    token = hashlib.sha256(json.dumps(spec, sort_keys=True).encode()).hexdigest()[:12] + uuid.uuid4().hex[:8]
    if workers is None and scheduler is None:
        workers = os.cpu_count() or 1
    engine_text = (
        f"scheduler {scheduler}" if scheduler else ("serial" if workers == 0 else f"local {workers}")
    )
    try:
        if tasks and workers == 0:
            _serial(tasks, done)
        elif tasks:
            _dask(tasks, done, workers or 0, scheduler, token)
    except ParameterError:
        # Refused before any sample ran (a scheduler that cannot be reached): no journal left.
        if journal is not None and journal.new and not journal.done():
            journal.remove()
        raise
    except KeyboardInterrupt:
        result = _assemble(chunks, table, fs, chunk, spec)
        if out_path is not None:
            _finish(result, out_path, spec, "partial", started, engine_text, total)
        raise Interrupted(len(result), total, journal.folder if journal else None) from None
    result = _assemble(chunks, table, fs, chunk, spec)
    if out_path is not None:
        _finish(result, out_path, spec, "complete", started, engine_text, total)
        assert journal is not None
        journal.remove()
    return result


def _check_run(engine: str, workers, scheduler, chunk, seed, resume_without_out: bool) -> None:
    """The checks of :func:`run`'s arguments that need no register (one line each)."""
    if engine not in ENGINES:
        raise ParameterError(f"--engine {engine!r}: allowed {', '.join(ENGINES)}")
    if workers is not None and scheduler is not None:
        raise ParameterError("--workers and --scheduler: give one of them")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 0):
        raise ParameterError(f"--workers {workers}: must be 0 (in this process) or a number of workers")
    if chunk is not None and (isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1):
        raise ParameterError(f"chunk = {chunk!r}: must be a positive integer")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ParameterError(f"--seed {seed}: must be a non-negative integer")
    if resume_without_out:
        raise ParameterError("--resume needs --out (the journal is beside it)")


def _tasks(table: pd.DataFrame, fs: tuple[Factor, ...], chunk: int, done: set[int], common: tuple) -> list:
    """The chunks not in ``done``, each ``(c, (scenario, samples, fixed, engine, rtol))``."""
    scenario, fixed, engine, rtol = common
    tasks = []
    for c in range(math.ceil(len(table) / chunk)):
        if c in done:
            continue
        rows = table.iloc[c * chunk : (c + 1) * chunk]
        samples = [(int(k), {f.name: _plain(rows.at[k, f.name]) for f in fs}) for k in rows.index]
        tasks.append((c, (scenario, samples, fixed, engine, rtol)))
    return tasks


def _plain(x: Any) -> float | str:
    return x if isinstance(x, str) else float(x)


def _assemble(chunks: dict, table, fs, chunk: int, spec: dict) -> pd.DataFrame:
    """The table of the chunks done (each a task's rows, from a worker or the journal)."""
    result = _frame([r for c in sorted(chunks) for r in chunks[c]], table, fs, chunk)
    result.attrs["sweep"] = spec
    return result


def manifest(
    frame: pd.DataFrame,
    spec: dict,
    status: str,
    started: str,
    engine_text: str,
    total: int,
    fmt: str,
    outputs: Path | None = None,
) -> dict:
    """The manifest of a sweep written to a file (in the folder ``outputs``, whose changes do not
    make the checkout dirty)."""

    versions = {}
    for dist in ("dask", "distributed", "SALib", "scipy", "numpy", "pandas", "pyarrow"):
        with contextlib.suppress(importlib.metadata.PackageNotFoundError):
            versions[dist] = importlib.metadata.version(dist)
    return {
        **_provenance.version_fields(),
        "git": _provenance.git_commit(outputs),
        "status": status,
        "samples": total,
        "done": len(frame),
        "failed": int((frame.status != STATUS_OK).sum()),
        "started": started,
        "finished": _provenance.now(),
        "run_on": engine_text,
        "format": fmt,
        "columns": list(frame.columns),
        "metrics": metric_names(),
        "python": sys.version.split()[0],
        "packages": versions,
        **spec,
    }


def _finish(frame, out: Path, spec, status, started, engine_text, total) -> None:
    write_table(frame, out)
    doc = manifest(frame, spec, status, started, engine_text, total, out.suffix.lstrip("."), out.parent)
    write_json(manifest_path(out), doc)


def read_json(path: Path) -> dict:
    """A JSON object hbrake wrote (a sweep manifest, the calibration's summary), with its
    ``version``: a file written before that key has only ``hbrake``, the same value under the
    key's old name (:func:`hbrake._provenance.version_fields`), and is read as if it had both."""
    doc = json.loads(path.read_text(encoding="utf-8"))
    if "version" not in doc and "hbrake" in doc:
        doc = {"version": doc["hbrake"], **doc}
    return doc


def load(path: str | Path) -> pd.DataFrame:
    """A stored sweep table with its manifest as ``attrs["sweep"]`` (and ``attrs["manifest"]``,
    read by :func:`read_json`); a missing table or manifest is a
    :class:`~hbrake.errors.DataFileError` naming it."""
    path = Path(path)
    for need in (path, manifest_path(path)):
        if not need.is_file():
            raise DataFileError(f"{need}: file not found (a stored sweep: its table and its manifest)")
    frame = read_table(path)
    doc = read_json(manifest_path(path))
    keys = ("scenario", "design", "n", "seed", "factors", "fixed", "engine", "rtol", "chunk")
    frame.attrs["sweep"] = {k: doc[k] for k in keys}
    frame.attrs["sweep"]["space"] = doc.get("space", "register")
    frame.attrs["manifest"] = doc
    for f in doc["factors"]:
        frame[f["name"]] = frame[f["name"]].astype("str" if f["levels"] else "float64")
    for c in ("status", "cause", "worker"):  # an empty CSV cell is read as missing
        frame[c] = pd.Series(["" if pd.isna(v) else str(v) for v in frame[c]], dtype="str")
    return frame
