"""``hbrake sweep`` and :func:`hbrake.analysis.sweep.run`: engines, files, interruption, lost workers.

The plug scenario (tens of ms per run) with small designs keeps this file inside its CI
budget (two minutes on a loaded 2-core machine). Tests that start Dask clusters are slow
(they run in ``make test``): a LocalCluster, and an external ``dask scheduler`` with
``dask worker`` processes started here on 127.0.0.1.
"""

import json
import math
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from hbrake import cli
from hbrake.analysis import _sweep_task, sweep
from hbrake.errors import ParameterError
from hbrake.scenarios import metrics

ROOT = Path(__file__).resolve().parents[2]
DASK = Path(sys.executable).with_name("dask")
SPEC = ("plug", "lhs", 24, 3)
"""The sweep compared across engines: 24 samples, one a chunk (:func:`hbrake.analysis.sweep.chunk_size`)."""
AT_A_TERMINAL = [
    sys.executable,
    "-c",
    "import signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler); "
    "from hbrake.cli import main; sys.exit(main(sys.argv[1:]))",
]
"""``hbrake`` with Python's own Ctrl-C handler, as at a terminal, even when this test runs where
SIGINT is ignored (a background job of a shell without job control passes SIG_IGN on)."""
RESULTS = metrics.result_names()
SAME = lambda f: f.drop(columns=["wall_s", "worker"])  # noqa: E731  (what must not depend on the engine)


def _env() -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return env


@pytest.fixture(scope="module")
def serial():
    return sweep.run(*SPEC, workers=0)


def test_serial_table(serial):
    names = [f.name for f in sweep.factors("plug")]
    assert list(serial.columns) == [
        "sample",
        "chunk",
        *names,
        "status",
        "cause",
        *sweep.metric_names(),
        "wall_s",
        "worker",
    ]
    assert list(serial["sample"]) == list(range(24)) and list(serial["chunk"]) == list(range(24))
    assert (serial.status == "ok").all() and (serial.cause == "").all() and (serial.worker == "local").all()
    assert (serial.wall_s > 0).all()
    assert serial["ledger_residual"].max() <= 1e-6  # every sample a physical run
    assert serial["braking_duration_s"].nunique() == 24  # the inputs reach the runs
    table = sweep.sample_table("lhs", 24, 3, sweep.factors("plug"))
    pd.testing.assert_frame_equal(serial[names], table.reset_index(drop=True))


def test_chunk_size_from_the_sample_count_only(serial):
    # At least MIN_TASKS tasks (one sample a task below), at most CHUNK samples a task.
    sizes = (1, 7, 24, 48, 49, 96, 97, 336, 337, 384, 385, 1000)
    assert [sweep.chunk_size(n) for n in sizes] == [1, 1, 1, 1, 2, 2, 3, 7, 8, 8, 8, 8]
    assert serial.attrs["sweep"]["chunk"] == 1


def test_failed_sample_is_a_row_with_its_cause():
    out = sweep.run("plug", "grid", 3, 0, vary=["plug.soc0=1:100"], workers=0)
    assert list(out["plug.soc0"]) == [1.0, 50.5, 100.0]
    assert list(out.status) == ["failed", "ok", "ok"]
    assert out.cause[0].startswith("SimulationError: at t = 0 s: no loaded steady state")
    assert "\n" not in out.cause[0] and out.drop(columns=["cause"]).loc[0, sweep.metric_names()].isna().all()


@pytest.mark.slow
def test_compiled_engine_same_table_whatever_the_workers(serial):
    kw = {"engine": "idaklu"}
    alone, two = sweep.run(*SPEC, workers=0, **kw), sweep.run(*SPEC, workers=2, **kw)
    pd.testing.assert_frame_equal(SAME(two), SAME(alone), check_exact=True)
    for name in RESULTS:
        ref = pytest.approx(serial[name].to_numpy(), rel=1e-3, abs=1e-9, nan_ok=True)
        assert alone[name].to_numpy() == ref, name


def test_the_journal_keeps_a_tasks_rows_exactly(tmp_path):
    # A chunk's rows as JSON (NaN, NumPy scalars, the shortest repr of each float): read back equal.
    rows = [
        {"sample": 5, "status": "ok", "cause": "", "a": 1 / 3, "b": np.float64(2.2250738585072014e-308)},
        {"sample": 6, "status": "failed", "cause": "E: x", "a": math.nan, "b": np.int64(7), "c": None},
    ]
    journal = sweep._Journal(tmp_path / "j.journal", {"n": 2}, resume=False)
    journal.write(3, rows)
    back = sweep._Journal(tmp_path / "j.journal", {"n": 2}, resume=True).done()
    assert list(back) == [3] and [list(r) for r in back[3]] == [list(r) for r in rows]
    for got, row in zip(back[3], rows, strict=True):
        for key, value in row.items():
            same = got[key] == value or (
                isinstance(value, float) and math.isnan(value) and math.isnan(got[key])
            )
            assert same and type(got[key]) is type(
                value.item() if isinstance(value, np.generic) else value
            ), key


def test_refused_scheduler_leaves_no_journal(tmp_path):
    out = tmp_path / "z.parquet"
    with pytest.raises(ParameterError, match="--scheduler 'nonsense'"):
        sweep.run("plug", "lhs", 8, 1, out=out, scheduler="nonsense")
    assert not sweep.journal_path(out).exists() and not out.exists()


def test_output_files_get_the_umask_mode(tmp_path, serial):
    umask = os.umask(0)
    os.umask(umask)
    out = tmp_path / "m.parquet"
    sweep.run("plug", "grid", 2, 0, vary=["plug.soc0=50:60"], workers=0, out=out)
    for path in (out, sweep.manifest_path(out)):
        assert path.stat().st_mode & 0o777 == 0o666 & ~umask, path


def test_files_manifest_and_load(tmp_path, serial, capsys):
    out = tmp_path / "s.csv"
    args = [
        "sweep",
        "plug",
        "--design",
        "lhs",
        "--n",
        "24",
        "--seed",
        "3",
        "--out",
        str(out),
        "--workers",
        "0",
    ]
    assert cli.main(args) == 0
    res = capsys.readouterr()
    assert res.out.strip() == f"24 samples, 0 failed: {out} (manifest {tmp_path / 's.manifest.json'})"
    assert res.err.splitlines()[-1].startswith("hbrake sweep: 24/24 samples (100 %), 0 failed")
    doc = json.loads((tmp_path / "s.manifest.json").read_text())
    assert doc["status"] == "complete" and doc["done"] == doc["samples"] == 24
    assert (doc["design"], doc["n"], doc["seed"], doc["engine"]) == ("lhs", 24, 3, "scipy")
    assert [f["name"] for f in doc["factors"]] == [f.name for f in sweep.factors("plug")]
    assert doc["factors"][0]["low"] == 0.05 and doc["git"]["commit"] and doc["hbrake"]
    assert not (tmp_path / "s.csv.journal").exists()
    pd.testing.assert_frame_equal(SAME(sweep.load(out)), SAME(serial), check_exact=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.csv", "s.manifest.json"]


def test_morris_of_a_sweep(tmp_path):
    out = tmp_path / "m.parquet"
    sweep.run("plug", "morris", 2, 1, vary=["plug.R_ext", "plug.coupling"], out=out, workers=0)
    tidy = sweep.morris(sweep.load(out), ["braking_duration_s", "i_batt_peak_discharge_a"])
    assert set(tidy.input) == {"plug.R_ext", "plug.coupling"} and (tidy.trajectories == 2).all()
    assert (tidy.mu_star >= 0).all() and tidy.mu_star.gt(0).any()


@pytest.mark.parametrize(
    "args, message",
    [
        (["--n", "0"], "hbrake: error: --n 0: must be a positive integer"),
        (
            ["--vary", "machine_aux.J=0.01:0.1"],
            "is outside the register range of machine_aux.J: allowed [0.05, 0.15]",
        ),
        (
            ["--vary", "foc.decel_cmd"],
            "--vary 'foc.decel_cmd': unknown input 'foc.decel_cmd' for scenario plug",
        ),
        (["--set", "plug.nope=1"], "--set 'plug.nope=1': unknown parameter 'plug.nope'"),
        (["--n", "6", "--design", "saltelli"], "--n 6: the saltelli design needs a power of 2"),
        (["--workers", "-1"], "--workers -1: must be 0"),
        (["--resume"], "--resume: no journal of an unfinished sweep"),
    ],
)
def test_bad_input_exit_2_one_line(tmp_path, capsys, args, message):
    base = [
        "sweep",
        "plug",
        "--design",
        "lhs",
        "--n",
        "8",
        "--seed",
        "0",
        "--out",
        str(tmp_path / "x.parquet"),
    ]
    assert cli.main([*base, *args]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and message in err, err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("workers", ["0", pytest.param("2", marks=pytest.mark.slow)])
def test_ctrl_c_keeps_the_journal_and_resume_completes(tmp_path, capsys, serial, workers):
    """Ctrl-C at a terminal signals the process group: with a LocalCluster its workers too."""
    out = tmp_path / "r.parquet"
    journal = tmp_path / "r.parquet.journal"
    cmd = [sys.executable, "-m", "hbrake", "sweep", "plug", "--design", "lhs", "--n", "24", "--seed", "3"]
    proc = subprocess.Popen(
        [*AT_A_TERMINAL, *cmd[3:], "--out", str(out), "--workers", workers],
        env=_env(),
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    deadline = time.monotonic() + 120
    while not list(journal.glob("chunk-*.json")) and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    lines = err.splitlines()
    assert lines[-1].startswith("hbrake: interrupted: ") and "--resume" in lines[-1]
    assert all(line.startswith("hbrake sweep: ") for line in lines[:-1]), err  # no worker's traceback
    doc = json.loads((tmp_path / "r.manifest.json").read_text())
    partial = pd.read_parquet(out)
    assert doc["status"] == "partial" and sweep.chunk_size(24) <= doc["done"] == len(partial) < 24
    # the chunks done: with workers, any of them (not necessarily the first), each as run serially
    done = serial[serial["sample"].isin(partial["sample"])].reset_index(drop=True)
    pd.testing.assert_frame_equal(
        SAME(partial.sort_values("sample").reset_index(drop=True)), SAME(done), check_exact=True
    )
    # The journal states the sweep: another one is refused, the same one completed.
    other = [*cmd[3:7], "--n", "16", "--seed", "3", "--out", str(out), "--workers", "0", "--resume"]
    assert cli.main(other) == 2
    assert "--resume: n = 24 in the journal" in capsys.readouterr().err
    assert cli.main([*cmd[3:], "--out", str(out), "--workers", "0", "--resume"]) == 0
    assert json.loads((tmp_path / "r.manifest.json").read_text())["status"] == "complete"
    pd.testing.assert_frame_equal(SAME(pd.read_parquet(out)), SAME(serial), check_exact=True)
    assert not journal.exists()


# --- on Dask clusters ---------------------------------------------------------------------


def _port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _worker(address: str, name: str) -> subprocess.Popen:
    return subprocess.Popen(
        [str(DASK), "worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard", "--name", name],
        env=_env(),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )


def _stop(procs, timeout: float = 3.0) -> None:
    for p in procs:
        if p.poll() is None:
            p.terminate()
    for p in procs:
        try:
            p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


@pytest.fixture(scope="module")
def external():
    """A scheduler and two single-threaded workers on 127.0.0.1, and a client to watch them."""
    from distributed import Client

    address = f"tcp://127.0.0.1:{_port()}"
    host, port = address.removeprefix("tcp://").split(":")
    procs = [
        subprocess.Popen(
            [str(DASK), "scheduler", "--host", host, "--port", port, "--dashboard-address", ":0"],
            env=_env(),
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    ]
    try:
        procs += [_worker(address, "w1"), _worker(address, "w2")]
        client = Client(address, timeout="60s")
        try:
            client.wait_for_workers(2, timeout=120)
            yield address, client
        finally:
            client.close()
    finally:
        _stop(procs[1:] + procs[:1])  # the workers, then the scheduler


@pytest.mark.slow
def test_same_table_serial_local_cluster_and_external_scheduler(serial, external):
    local = sweep.run(*SPEC, workers=2)
    remote = sweep.run(*SPEC, scheduler=external[0])
    for other in (local, remote):
        pd.testing.assert_frame_equal(SAME(other), SAME(serial), check_exact=True)
    assert set(local.worker) <= {"0", "1"} and set(remote.worker) <= {"w1", "w2"}


@pytest.mark.slow
def test_chunks_of_the_rule_and_the_table_the_same_on_0_1_and_2_workers():
    # 50 samples: chunks of 2 (MIN_TASKS), whatever the workers, and so is the whole table.
    tables = [sweep.run("plug", "lhs", 50, 5, workers=k) for k in (0, 1, 2)]
    assert list(tables[0]["chunk"]) == [k // 2 for k in range(50)]
    for other in tables[1:]:
        assert other.attrs["sweep"] == tables[0].attrs["sweep"]
        pd.testing.assert_frame_equal(SAME(other), SAME(tables[0]), check_exact=True)
    assert set(tables[1].worker) == {"0"} and set(tables[2].worker) == {"0", "1"}


@pytest.mark.slow
def test_killed_worker_costs_only_its_samples(serial, external):
    """A third worker is killed (SIGKILL) while it runs a task: that task is run again elsewhere."""
    address, client = external
    victim = _worker(address, "victim")
    try:
        client.wait_for_workers(3, timeout=120)
        box: dict = {}
        thread = threading.Thread(
            target=lambda: box.update(out=sweep.run(*SPEC, scheduler=address, chunk=2)), daemon=True
        )
        thread.start()
        deadline, killed = time.monotonic() + 120, False
        while not killed and thread.is_alive() and time.monotonic() < deadline:
            info = client.scheduler_info()["workers"]
            busy = client.processing()
            for addr, w in info.items():
                if w.get("name") == "victim" and busy.get(addr):
                    victim.kill()
                    killed = True
            time.sleep(0.01)
        thread.join(timeout=240)
        assert killed and not thread.is_alive()
    finally:
        _stop([victim])
    out = box["out"]
    pd.testing.assert_frame_equal(
        SAME(out).drop(columns="chunk"), SAME(serial).drop(columns="chunk"), check_exact=True
    )
    assert (out.status == "ok").all() and set(out.worker) <= {"w1", "w2", "victim"}


def _dies(*args):
    """A task that kills the worker running it, every time."""
    os._exit(1)


@pytest.mark.slow
def test_a_task_that_keeps_killing_its_workers_gives_failed_rows(monkeypatch, tmp_path):
    """After Dask's allowed failures the task's samples are rows ``failed`` with the cause; the
    sweep completes (they are not lost, nor the sweep)."""
    monkeypatch.setattr(sweep, "run_chunk", _dies)
    # One task of the 8 samples (each task costs Dask's allowed failures in worker restarts).
    out = sweep.run("plug", "lhs", 8, 3, workers=1, out=tmp_path / "d.parquet", chunk=8)
    assert len(out) == 8 and (out.status == "failed").all()
    assert out.cause.str.contains("KilledWorker").all(), out.cause.iloc[0]
    doc = json.loads((tmp_path / "d.manifest.json").read_text())
    assert doc["status"] == "complete" and doc["failed"] == 8


AT_CLOSE = """
import atexit, multiprocessing, sys
from hbrake.analysis import _sweep_task


class Torn:
    def __del__(self):
        print("torn down", flush=True)


def close(hook):
    global kept
    kept = Torn()
    atexit.register(print, "exit function", flush=True)
    if hook:
        _sweep_task.dask_teardown(None)
    print("closed", flush=True)


if __name__ == "__main__":
    child = multiprocessing.get_context("spawn").Process(target=close, args=(sys.argv[1] == "child",))
    child.start()
    child.join()
    print("exit status", child.exitcode, flush=True)
    if sys.argv[1] == "parent":  # a process started by nobody: its exit is left as it is
        close(True)
"""
"""A child process (spawned, as a local worker is) with an exit function and an object that the
interpreter's teardown deletes; ``parent``: the same in the starting process."""


@pytest.mark.parametrize(
    "where, expected",
    [
        ("none", ["closed", "exit function", "torn down", "exit status 0"]),
        ("child", ["closed", "exit function", "exit status 0"]),
        (
            "parent",
            ["closed", "exit function", "torn down", "exit status 0", "closed", "exit function", "torn down"],
        ),
    ],
)
def test_a_closed_worker_runs_its_exit_functions_and_skips_the_teardown(tmp_path, where, expected):
    # dask_teardown (the preload's hook at a local worker's close), in a worker process: the exit
    # functions registered before run, the standard streams are flushed, the interpreter's
    # teardown (0.15-0.26 s measured) is skipped; exit status 0. In a process no one started:
    # nothing changes.
    script = tmp_path / "at_close.py"
    script.write_text(AT_CLOSE, encoding="utf-8")
    done = subprocess.run(
        [sys.executable, str(script), where], env=_env(), capture_output=True, text=True, timeout=60
    )
    assert (done.returncode, done.stdout.splitlines()) == (0, expected), done.stderr


def _cpus_of_threads(dask_worker) -> tuple:
    """The worker's name, the CPU sets of its threads and of a thread started now."""
    box: dict = {}
    later = threading.Thread(target=lambda: box.update(cpus=os.sched_getaffinity(0)))
    later.start()
    later.join()
    threads = {frozenset(os.sched_getaffinity(int(t))) for t in os.listdir("/proc/self/task")}
    return dask_worker.name, threads, box["cpus"]


def _tick_ms(dask_worker=None, dask_scheduler=None) -> float:
    return float((dask_worker or dask_scheduler).periodic_callbacks["tick"].callback_time)


def _probe() -> object:
    return getattr(sys.modules.get("hbrake.analysis._sweep_task"), "_fork_probe", None)


def _imported() -> dict:
    return {m: m in sys.modules for m in ("hbrake.analysis._sweep_task", "hbrake.analysis.sweep", "pandas")}


def test_local_workers_ignore_ctrl_c_run_without_the_profiler_or_malloc_trim_and_are_pinned(monkeypatch):
    import cloudpickle
    import dask
    from distributed import Client

    before = signal.getsignal(signal.SIGINT)
    cpus = sorted(os.sched_getaffinity(0))
    token = object().__repr__()
    monkeypatch.setattr(_sweep_task, "_fork_probe", token, raising=False)  # a forked worker would see it
    # The probes go by value: imported by name in a worker, this module would import pandas there.
    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    cluster = sweep.local_cluster(2)
    try:
        with Client(cluster) as client:
            probes = client.run(_probe)
            imported = client.run(_imported)
            flags = client.run(lambda: dask.config.get("distributed.worker.profile.enabled"))
            ignored = client.run(lambda: signal.getsignal(signal.SIGINT) == signal.SIG_IGN)
            trim = client.run(lambda: os.environ.get("MALLOC_TRIM_THRESHOLD_"))
            ticks = {*client.run(_tick_ms).values(), client.run_on_scheduler(_tick_ms)}
            pinned = list(client.run(_cpus_of_threads).values())
        assert set(probes.values()) == {None}  # spawned: a clean interpreter
        # the preload is the task's module, without pandas (0.31 s of each worker's start)
        no_pandas = {"hbrake.analysis._sweep_task": True, "hbrake.analysis.sweep": False, "pandas": False}
        assert list(imported.values()) == [no_pandas, no_pandas]
        assert set(flags.values()) == {False} and set(ignored.values()) == {True}
        assert set(trim.values()) == {os.environ.get("MALLOC_TRIM_THRESHOLD_")}  # Dask's 65536 not set
        assert ticks == {1000.0}  # the scheduler's and the workers' event-loop tick: every second
        assert sorted(name for name, _, _ in pinned) == [0, 1]
        for name, threads, later in pinned:  # every thread, and those started later, on one CPU
            assert threads == {frozenset({cpus[name % len(cpus)]})} and later == {cpus[name % len(cpus)]}
    finally:
        cluster.close()
        cloudpickle.unregister_pickle_by_value(sys.modules[__name__])
    assert signal.getsignal(signal.SIGINT) is before  # this process: restored
    assert sorted(os.sched_getaffinity(0)) == cpus  # and not pinned
