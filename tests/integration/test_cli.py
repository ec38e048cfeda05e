"""The command line's output behaviour and exit codes (issue 8, point 1).

Every failure is exit 2 (bad input or an output that cannot be written), 1 (a physical
failure, or an internal error) with exactly one line on stderr and never a traceback; a
closed pipe ends quietly.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from hbrake import assumptions, cli
from hbrake._validate import DATA_DIR
from hbrake.drive import SimulationError

HBRAKE = [sys.executable, "-m", "hbrake"]


def _run(*args: str, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([*HBRAKE, *args], capture_output=True, text=True, timeout=120, **kw)


def _one_line(err: str) -> str:
    assert "Traceback" not in err
    assert err.count("\n") == 1 and err.endswith("\n"), err
    return err


def _no_leftovers(folder: Path) -> None:
    assert not [p.name for p in folder.iterdir() if p.name.endswith(".part")]


# --- refused before simulating ---------------------------------------------------------


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--csv", ""], "--csv '': empty path"),
        (["--csv", "   "], "empty path"),
        (["--csv", "-", "--json"], "--csv - and --json both write to standard output"),
        (["--set", "plug.R_ext=abc", "--set", "plug.R_ext=5"], "--set 'plug.R_ext=abc': plug.R_ext = 'abc'"),
        (["--set", "plug.R_ext=5", "--set", "plug.R_ext=nan"], "plug.R_ext = nan is out of range"),
        (["--set", "plug.R_ext=-1", "--set", "plug.R_ext=5"], "plug.R_ext = -1.0 is out of range"),
        (["--set", "noequals"], "expected SECTION.KEY=VALUE"),
        (["--csv"], "expected one argument"),
    ],
)
def test_bad_input_refused_in_one_line(args, needle):
    out = _run("run", "plug", *args)
    assert out.returncode == 2
    assert needle in _one_line(out.stderr)
    assert out.stdout == ""


def test_csv_directory_refused(tmp_path):
    out = _run("run", "plug", "--csv", str(tmp_path))
    assert out.returncode == 2
    assert f"--csv '{tmp_path}': is a directory" in _one_line(out.stderr)


def test_csv_missing_folder_refused(tmp_path):
    target = tmp_path / "nope" / "plug.csv"
    out = _run("run", "plug", "--csv", str(target))
    assert out.returncode == 2
    assert f"folder '{tmp_path / 'nope'}' does not exist" in _one_line(out.stderr)
    assert not target.parent.exists()


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0, reason="root ignores permissions")
def test_csv_no_permission_refused(tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o500)
    try:
        out = _run("run", "plug", "--csv", str(folder / "plug.csv"))
    finally:
        folder.chmod(0o700)
    assert out.returncode == 2
    assert "cannot write in folder" in _one_line(out.stderr)
    assert list(folder.iterdir()) == []


def test_csv_no_permission_refused_in_process(monkeypatch, tmp_path, capsys):
    """The same as root: the temporary file cannot be created (EACCES)."""

    def denied(*a, **k):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(cli.tempfile, "mkstemp", denied)
    assert cli.main(["run", "plug", "--csv", str(tmp_path / "plug.csv")]) == 2
    err = _one_line(capsys.readouterr().err)
    assert f"--csv '{tmp_path / 'plug.csv'}': cannot write in folder '{tmp_path}': Permission denied" in err


def test_csv_refused_before_simulating(monkeypatch, tmp_path, capsys):
    def must_not_run(*a, **k):
        raise AssertionError("simulated before checking the output")

    monkeypatch.setattr(cli, "run", must_not_run)
    assert cli.main(["run", "plug", "--csv", str(tmp_path / "x" / "y.csv")]) == 2
    assert "does not exist" in _one_line(capsys.readouterr().err)


# --- write errors, pipes -------------------------------------------------------------


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
def test_csv_full_disk_one_line():
    out = _run("run", "plug", "--csv", "/dev/full")
    assert out.returncode == 2
    assert "--csv '/dev/full': write failed: No space left on device" in _one_line(out.stderr)


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
@pytest.mark.parametrize("args", [["run", "plug", "--json"], ["params", "plug"]])
def test_stdout_full_disk_one_line(args):
    with open("/dev/full", "w") as full:
        out = subprocess.run([*HBRAKE, *args], stdout=full, stderr=subprocess.PIPE, text=True, timeout=120)
    assert out.returncode == 2
    assert "cannot write to standard output: No space left on device" in _one_line(out.stderr)


def test_closed_pipe_ends_quietly():
    proc = subprocess.Popen(
        [*HBRAKE, "run", "plug", "--csv", "-"], stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    assert proc.stdout is not None and proc.stderr is not None
    header = proc.stdout.readline()
    proc.stdout.close()  # the reader goes away, as `| head -1` does
    err = proc.stderr.read()
    proc.stderr.close()
    assert proc.wait(timeout=120) == cli.EXIT_PIPE
    assert header.startswith(b"time_s,")
    assert err == b""


# --- the file: complete or absent ----------------------------------------------------


def test_csv_written_complete_without_leftovers(tmp_path):
    target = tmp_path / "plug.csv"
    out = _run("run", "plug", "--json", "--csv", str(target))
    assert out.returncode == 0, out.stderr
    assert out.stderr == ""
    json.loads(out.stdout)
    lines = target.read_text().splitlines()
    assert lines[0].startswith("time_s,") and len(lines) > 100
    _no_leftovers(tmp_path)
    umask = os.umask(0)
    os.umask(umask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~umask


def test_csv_failed_run_leaves_no_file(monkeypatch, tmp_path, capsys):
    """A run that fails after the output was opened: no file, no temporary file, old file kept."""
    target = tmp_path / "plug.csv"

    def failing(*a, **k):
        assert [p for p in tmp_path.iterdir() if p.name.endswith(".part")]  # already opened
        raise SimulationError("at t = 0.2 s: battery voltage left its domain (simulated)")

    monkeypatch.setattr(cli, "run", failing)
    assert cli.main(["run", "plug", "--csv", str(target)]) == 1
    assert "simulation failed: at t = 0.2 s" in _one_line(capsys.readouterr().err)
    assert not target.exists()
    _no_leftovers(tmp_path)
    target.write_text("previous result\n")
    assert cli.main(["run", "plug", "--csv", str(target)]) == 1
    assert target.read_text() == "previous result\n"
    _no_leftovers(tmp_path)


def test_csv_failed_write_leaves_no_file(monkeypatch, tmp_path, capsys):
    """A write that fails half-way (a full disk) leaves neither the file nor the temporary."""
    import pandas as pd

    target = tmp_path / "plug.csv"

    class Result:
        frame = pd.DataFrame({"a": [1.0, 2.0]})
        metrics = {"x": 1.0}

    def half_write(self, fh, **k):
        fh.write("a\n1\n")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(cli, "run", lambda *a, **k: Result())
    monkeypatch.setattr(pd.DataFrame, "to_csv", half_write)
    assert cli.main(["run", "plug", "--csv", str(target)]) == 2
    assert "write failed: No space left on device" in _one_line(capsys.readouterr().err)
    assert not target.exists()
    _no_leftovers(tmp_path)


# --- exit codes of the other failures ---------------------------------------------------


def test_internal_error_is_one_line_exit_1(monkeypatch, capsys):
    def bug(*a, **k):
        raise KeyError("omega_r\nsecond line")

    monkeypatch.setattr(cli, "run", bug)
    assert cli.main(["run", "plug"]) == 1
    err = _one_line(capsys.readouterr().err)
    assert err.startswith("hbrake: internal error (a bug, please report it): KeyError:")


def test_data_file_error_is_exit_2_naming_the_file(monkeypatch, tmp_path, capsys):
    bad = tmp_path / "assumptions.toml"
    bad.write_text((DATA_DIR / "assumptions.toml").read_text().replace("value = 1.662", 'value = "1.662"'))
    monkeypatch.setattr(assumptions, "REGISTER", bad)
    assumptions.register.cache_clear()
    try:
        assert cli.main(["params", "regen"]) == 2
    finally:
        monkeypatch.undo()
        assumptions.register.cache_clear()
    err = _one_line(capsys.readouterr().err)
    assert err.startswith(f"hbrake: error in a data file: {bad}: [machine_main.J] value = '1.662'")


def test_simulation_failure_exit_1(monkeypatch, capsys):
    def fails(*a, **k):
        raise SimulationError("at t = 1.8 s (it_1 = 99.2): battery cannot deliver 75 kW")

    monkeypatch.setattr(cli, "run", fails)
    assert cli.main(["run", "regen", "--json"]) == 1
    assert "simulation failed: at t = 1.8 s" in _one_line(capsys.readouterr().err)
