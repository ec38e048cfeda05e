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

from hbrake import _provenance, cli, scenarios
from hbrake._validate import DATA_DIR
from hbrake.cli import _common as cli_common
from hbrake.cli import compare as cli_compare
from hbrake.cli import sweep as cli_sweep
from hbrake.errors import SimulationError
from hbrake.model import assumptions
from hbrake.plotting import braking, specs
from hbrake.scenarios.metrics import REGISTRY
from hbrake.solve.simulate import DEFAULT_RTOL

HBRAKE = [sys.executable, "-m", "hbrake"]
BY_NAME_KIND = {m.name: m.kind for m in REGISTRY}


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
        (["--csv", "series.txt"], "--csv 'series.txt': the name must end in .csv"),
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

    monkeypatch.setattr(cli_common.tempfile, "mkstemp", denied)
    assert cli.main(["run", "plug", "--csv", str(tmp_path / "plug.csv")]) == 2
    err = _one_line(capsys.readouterr().err)
    assert f"--csv '{tmp_path / 'plug.csv'}': cannot write in folder '{tmp_path}': Permission denied" in err


def test_csv_refused_before_simulating(monkeypatch, tmp_path, capsys):
    def must_not_run(*a, **k):
        raise AssertionError("simulated before checking the output")

    monkeypatch.setattr(scenarios, "run", must_not_run)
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
    assert proc.wait(timeout=120) == cli_common.EXIT_PIPE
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

    monkeypatch.setattr(scenarios, "run", failing)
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

    monkeypatch.setattr(scenarios, "run", lambda *a, **k: Result())
    monkeypatch.setattr(pd.DataFrame, "to_csv", half_write)
    assert cli.main(["run", "plug", "--csv", str(target)]) == 2
    assert "write failed: No space left on device" in _one_line(capsys.readouterr().err)
    assert not target.exists()
    _no_leftovers(tmp_path)


# --- exit codes of the other failures ---------------------------------------------------


def test_internal_error_is_one_line_exit_1(monkeypatch, capsys):
    def bug(*a, **k):
        raise KeyError("omega_r\nsecond line")

    monkeypatch.setattr(scenarios, "run", bug)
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

    monkeypatch.setattr(scenarios, "run", fails)
    assert cli.main(["run", "regen", "--json"]) == 1
    assert "simulation failed: at t = 1.8 s" in _one_line(capsys.readouterr().err)


# --- help, JSON document, params, missing values (issue 11) -----------------------------


def test_help_describes_every_scenario_with_an_example(capsys):
    for argv in (["--help"], ["run", "--help"], ["plot", "--help"]):
        assert cli.main(argv) == 0
        out = capsys.readouterr().out
        for name, (what, example) in cli_common.SCENARIO_HELP.items():
            assert f"  {name} " in out and f"e.g. {example}" in out
            assert " ".join(what.split()[:4]) in " ".join(out.split())
    assert cli.main(["--help"]) == 0
    out = capsys.readouterr().out
    for command in ("run", "params", "compare", "plot"):
        assert f"  hbrake {command} " in out  # an example of every command


@pytest.mark.parametrize("scenario", list(cli_common.SCENARIO_HELP))
def test_help_examples_parse(scenario):
    """Every example command in the help is a valid command line."""
    argv = cli_common.SCENARIO_HELP[scenario][1].split()[1:]
    args = cli.parser().parse_args(argv)
    assert args.scenario == scenario


def test_run_json_is_one_object_with_inputs_units_and_version(capsys):
    from hbrake.scenarios import resolve
    from hbrake.scenarios.metrics import BY_NAME, names

    assert cli.main(["run", "plug", "--set", "plug.R_ext=4", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    keys = ["version", "hbrake", "scenario", "engine", "rtol", "solver", "variant", "inputs", "input_units"]
    assert list(doc) == [*keys, "overrides", "metrics", "units"]
    assert doc["version"] == doc["hbrake"] == _provenance.version()
    assert doc["scenario"] == "plug" and doc["engine"] == "scipy"
    assert doc["rtol"] == 1e-8 and doc["solver"] == "lsoda"
    assert doc["inputs"] == resolve("plug", {"plug.R_ext": "4"})
    assert doc["overrides"] == {"plug.R_ext": 4.0}
    assert set(doc["input_units"]) == set(doc["inputs"]) and doc["input_units"]["plug.R_ext"] == "ohm"
    assert set(names()) <= set(doc["metrics"]) and set(doc["units"]) == set(doc["metrics"])
    for name, u in doc["units"].items():
        m = BY_NAME[name]
        assert u == {"unit": m.unit, "meaning": m.meaning, "sign": m.sign}


@pytest.mark.slow
def test_run_on_the_compiled_engine_agrees_with_the_reference():
    """``hbrake run plug --engine idaklu --json`` in a fresh process: within 0.1 % of scipy."""
    docs = {}
    for engine in ("scipy", "idaklu"):
        out = _run("run", "plug", "--engine", engine, "--json")
        assert out.returncode == 0, out.stderr
        docs[engine] = json.loads(out.stdout)
    assert docs["idaklu"]["engine"] == "idaklu"
    assert (docs["idaklu"]["rtol"], docs["idaklu"]["solver"]) == (DEFAULT_RTOL["idaklu"], "ida")
    for k, v in docs["scipy"]["metrics"].items():
        w = docs["idaklu"]["metrics"][k]
        if v is not None and BY_NAME_KIND.get(k) == "result":
            assert w == pytest.approx(v, rel=1e-3, abs=1e-6), k


def test_text_output_names_the_engine_solver_and_tolerance(capsys):
    assert cli.main(["run", "regen"]) == 0
    first, *rows = capsys.readouterr().out.splitlines()
    assert first == "# regen: engine scipy, solver lsoda, rtol 1e-08"
    assert rows and all(not r.startswith("#") for r in rows)


def test_missing_values_print_null_in_text_as_in_json(capsys):
    assert cli.main(["run", "plug", "--json"]) == 0
    metrics = json.loads(capsys.readouterr().out)["metrics"]
    missing = {k for k, v in metrics.items() if v is None}
    assert missing  # plug: the main motor does not brake, no stopping distance of the vehicle
    assert cli.main(["run", "plug"]) == 0
    text = capsys.readouterr().out
    printed = dict(line.split(None, 1) for line in text.splitlines() if not line.startswith("#"))
    assert {k for k, v in printed.items() if v == "null"} == missing
    assert not [v for v in printed.values() if v.strip().lower() in ("nan", "inf", "-inf", "none")]


def test_json_has_no_nan_token(monkeypatch, capsys):
    from hbrake.scenarios import run as real_run

    def with_inf(*a, **k):
        res = real_run(*a, **k)
        res.metrics["t_stop_s"] = float("inf")
        res.metrics["t_brake_s"] = float("nan")
        return res

    monkeypatch.setattr(scenarios, "run", with_inf)
    assert cli.main(["run", "plug", "--json"]) == 0
    raw = capsys.readouterr().out
    assert "NaN" not in raw and "Infinity" not in raw
    doc = json.loads(raw)
    assert doc["metrics"]["t_stop_s"] is None and doc["metrics"]["t_brake_s"] is None
    assert cli.main(["run", "plug"]) == 0
    lines = dict(line.split(None, 1) for line in capsys.readouterr().out.splitlines())
    assert lines["t_stop_s"] == lines["t_brake_s"] == "null"


def test_params_shows_the_reason(capsys):
    from hbrake.scenarios import entries

    assert cli.main(["params", "hybrid"]) == 0
    out = capsys.readouterr().out
    for name, e in entries("hybrid").items():
        assert name in out
        assert f"reason: {' '.join(e.reason.split())}" in out
        assert f"sweep: {cli_sweep.sweep_text(e)}" in out
    assert "sweep: not varied (output window, sweep = false)" in out  # foc.t_after
    assert "beside it (contrary): none" in out  # foc.regen_bound = none contradicts §3.3.1


@pytest.mark.parametrize("scenario", ["plug", "hybrid"])
def test_params_text_columns_never_collide(scenario, capsys):
    """Issue 24: each column as wide as its longest cell and two spaces apart, so a long unit
    (``pu of the break-even speed``) or choice list does not run into the next column; the
    source, reason and sweep treatment follow on their own lines."""
    from hbrake.scenarios import entries

    assert cli.main(["params", scenario]) == 0
    header, *lines = capsys.readouterr().out.splitlines()
    assert header.split() == ["input", "value", "unit", "kind", "allowed"]
    rows = [line for line in lines if not line.startswith("    ")]
    ent = entries(scenario)
    assert len(rows) == len(ent) and len(lines) == 4 * len(ent)
    v_end = header.index("value") + len("value")  # the value column is right-aligned
    starts = [header.index(c) for c in ("unit", "kind", "allowed")]
    for line, (name, e) in zip(rows, ent.items(), strict=True):
        assert line[len(name) : len(name) + 2] == "  " and line[:v_end].split() == [name, str(e.value)], line
        assert [line[s - 2 : s] for s in starts] == ["  "] * 3, line
        assert (
            line[starts[0] : starts[1]].rstrip() == e.unit and line[starts[1] : starts[2]].rstrip() == e.kind
        )
        assert line[starts[2] :] == e.allowed, line
    below = [line.split(":", 1)[0].strip() for line in lines if line.startswith("    ")]
    assert below == ["source", "reason", "sweep"] * len(ent)


def test_params_json_every_input(capsys):
    """Issue 24: ``params --json``: per input its value, unit, kind, allowed and plausible
    ranges, source, reason and sweep treatment."""
    from hbrake.scenarios import entries

    assert cli.main(["params", "hybrid", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert (
        list(doc) == ["version", "hbrake", "scenario", "variant", "inputs"]
        and doc["version"] == _provenance.version()
    )
    assert doc["variant"] == "thesis"
    ent = entries("hybrid")
    assert list(doc["inputs"]) == list(ent)
    keys = ["value", "unit", "kind", "allowed", "plausible", "source", "reason", "sweep"]
    for name, e in ent.items():
        d = doc["inputs"][name]
        assert list(d) == keys, name
        assert (d["value"], d["unit"], d["kind"], d["source"], d["reason"]) == (
            e.value,
            e.unit,
            e.kind,
            e.source,
            e.reason,
        )
        if e.choices:
            assert d["allowed"] == {"choices": list(e.choices)}
            assert d["plausible"]["choices"] == list(e.plausible_choices)
        else:
            assert d["allowed"] == {"low": e.low, "high": e.high}
            assert (d["plausible"]["low"], d["plausible"]["high"]) == e.plausible_range
        assert d["plausible"]["reason"] == e.plausible_reason
        assert d["sweep"] == cli_sweep.sweep_treatment(e) and d["sweep"]["text"] == cli_sweep.sweep_text(e)
    sweep = {name: d["sweep"] for name, d in doc["inputs"].items()}
    assert sweep["foc.t_after"]["held"] == "window" and not sweep["foc.t_after"]["varied"]
    assert sweep["foc.T_max"]["held"] == "thesis" and not sweep["foc.T_max"]["varied"]
    assert sweep["foc.decel_cmd"] == {**sweep["foc.decel_cmd"], "varied": True, "held": None}
    assert "none" in sweep["foc.regen_bound"]["contrary"]
    assert sweep["foc.coupling"]["plausible_single"]


# --- JSON conventions: a version key in every JSON hbrake writes (issue 24) ---------------


def test_every_cli_json_names_the_version(compare_table, capsys):
    """``run``, ``compare``, ``envelope`` and ``params`` open with ``version``; the old key
    ``hbrake`` stays one release beside it."""
    documents = {}
    for argv in (
        ["run", "plug", "--json"],
        ["envelope", "plug", "--n", "2", "--json"],
        ["params", "plug", "--json"],
    ):
        assert cli.main(argv) == 0
        documents[argv[0]] = json.loads(capsys.readouterr().out)
    documents["compare"] = json.loads(cli_common._dumps(cli_compare.compare_document(compare_table)))
    for command, doc in documents.items():
        assert list(doc)[:2] == ["version", "hbrake"], command
        assert doc["version"] == doc["hbrake"] == _provenance.version(), command


def test_sweep_robustness_and_calibration_records_name_the_version(monkeypatch, tmp_path):
    """The sweep manifest, the claims sweep's manifest and the calibration's summary (``make
    sweeps``) open with ``version``, and read back with it."""
    import pandas as pd

    from hbrake.analysis import calibration, robustness, sweep

    frame = pd.DataFrame({"status": ["ok", "failed"], "x": [1.0, 2.0]})
    doc = sweep.manifest(frame, {}, "complete", "t0", "serial", 2, "parquet")
    assert list(doc)[:2] == ["version", "hbrake"] and doc["version"] == doc["hbrake"] == _provenance.version()

    monkeypatch.setattr(robustness.claims.scenarios, "run", lambda s: None)
    monkeypatch.setattr(robustness.claims.thesis, "claims", lambda results: pd.DataFrame({"claim": ["c"]}))
    robustness.write_claims(frame, tmp_path, {"seed": 1}, "t0")
    stored = json.loads(sweep.manifest_path(tmp_path / robustness.CLAIMS_FILE).read_text())
    assert list(stored)[:2] == ["version", "hbrake"] and stored["version"] == _provenance.version()
    assert robustness.load_claims(tmp_path).attrs["manifest"]["version"] == _provenance.version()

    summary = {"factors": [{"name": "a", "periodic": False}], "options": ["o"]}
    points = pd.DataFrame({"o": ["x"], "a": [1.0]})
    monkeypatch.setattr(calibration.fit, "calibrate", lambda *a, **k: (dict(summary), points))
    calibration.store(tmp_path)
    stored = json.loads((tmp_path / calibration.FILE).read_text())
    assert list(stored)[:2] == ["version", "hbrake"] and stored["version"] == _provenance.version()
    assert calibration.load(tmp_path)[0]["version"] == _provenance.version()


def test_stored_files_with_the_old_key_read_with_a_version(tmp_path):
    """The stored sweeps and calibration (``data/sweeps``) were written with ``hbrake`` only;
    their readers give them a ``version`` (until ``make sweeps`` re-makes them)."""
    from hbrake.analysis import calibration, robustness, sweep

    old = {"hbrake": "0.0.9", "git": {"commit": "abc"}}
    (tmp_path / "old.json").write_text(json.dumps(old))
    assert sweep.read_json(tmp_path / "old.json") == {"version": "0.0.9", **old}
    new = {"version": "0.2.0", "git": {"commit": "abc"}}
    (tmp_path / "new.json").write_text(json.dumps(new))
    assert sweep.read_json(tmp_path / "new.json") == new

    folder = robustness.SWEEPS_DIR
    for name in ("morris_plug", "sobol_regen"):
        manifest = sweep.load(folder / f"{name}.parquet").attrs["manifest"]
        assert manifest["version"] == manifest.get("hbrake", manifest["version"]), name
    manifest = robustness.load_claims().attrs["manifest"]
    assert manifest["version"] == manifest.get("hbrake", manifest["version"])
    summary = calibration.load()[0]
    assert summary["version"] == summary.get("hbrake", summary["version"])


# --- compare --json | --csv -------------------------------------------------------------


@pytest.fixture(scope="module")
def compare_table():
    return cli_compare._compare_table()


def test_compare_json_rows_and_verdicts(monkeypatch, compare_table, capsys):
    from hbrake.analysis.thesis import thesis_values

    monkeypatch.setattr(cli_compare, "_compare_table", lambda: compare_table)
    assert cli.main(["compare", "--json"]) == 0
    raw = capsys.readouterr().out
    assert "NaN" not in raw
    doc = json.loads(raw)
    assert (
        doc["version"] == doc["hbrake"] == _provenance.version()
        and doc["columns"] == cli_compare.COMPARE_COLUMNS
    )
    assert [r["id"] for r in doc["rows"]] == list(thesis_values().id)
    assert sum(doc["verdicts"].values()) == len(doc["rows"])
    assert doc["verdicts"]["reproduced"] == sum(r["verdict"] == "reproduced" for r in doc["rows"])
    assert any(r["ratio"] is None for r in doc["rows"])  # "not compared" rows have no ratio
    # every row carries its kind, the reason for it and its rule; the data file decides the kind
    tv = thesis_values().set_index("id")
    for r in doc["rows"]:
        assert r["kind"] == tv.kind[r["id"]] and r["kind_reason"] == tv.kind_reason[r["id"]]
        assert r["rule"]
    sub = [r for r in doc["rows"] if r["kind"] == "substantive"]
    assert sum(doc["verdicts_substantive"].values()) == len(sub) < len(doc["rows"])
    assert doc["verdicts_substantive"].get("reproduced", 0) == sum(r["verdict"] == "reproduced" for r in sub)


def test_compare_text_prints_missing_as_null(monkeypatch, compare_table, capsys):
    monkeypatch.setattr(cli_compare, "_compare_table", lambda: compare_table)
    assert cli.main(["compare"]) == 0
    out = capsys.readouterr().out
    assert "null" in out and "NaN" not in out and "nan" not in out


def test_compare_text_shows_each_value_at_its_metrics_precision(monkeypatch, compare_table, capsys):
    """``ours`` at the metric's display precision: the round-off torque at synchronous speed as
    the registry's bound, not its last bits; a row without a metric at 4 digits."""
    from hbrake.scenarios import metrics

    monkeypatch.setattr(cli_compare, "_compare_table", lambda: compare_table)
    assert cli.main(["compare"]) == 0
    rows = {line.split()[0]: line for line in capsys.readouterr().out.splitlines()[1:]}
    bound = metrics.precision("torque_at_sync_nm").bound
    at_sync = compare_table.set_index("id").ours["fa_torque_at_sync"]
    assert abs(at_sync) < bound and f"< {bound:g}" in rows["fa_torque_at_sync"]
    assert f"{at_sync:.4g}" not in rows["fa_torque_at_sync"]


def test_compare_text_prints_kind_and_rule_of_every_row(monkeypatch, compare_table, capsys):
    from hbrake.analysis.thesis import substantive

    monkeypatch.setattr(cli_compare, "_compare_table", lambda: compare_table)
    assert cli.main(["compare"]) == 0
    lines = capsys.readouterr().out.splitlines()
    rows = {line.split()[0]: line for line in lines[1 : 1 + len(compare_table)]}
    for _, r in compare_table.iterrows():
        assert r["kind"] in rows[r["id"]] and rows[r["id"]].endswith(r["rule"])
    n_sub = len(substantive(compare_table))
    assert lines[-2].startswith(f"substantive rows ({n_sub}): ")
    assert lines[-1].startswith(f"all rows ({len(compare_table)}): ")


def test_compare_csv_file_and_stdout(monkeypatch, compare_table, tmp_path, capsys):
    import pandas as pd

    monkeypatch.setattr(cli_compare, "_compare_table", lambda: compare_table)
    target = tmp_path / "compare.csv"
    assert cli.main(["compare", "--csv", str(target), "--json"]) == 0
    json.loads(capsys.readouterr().out)
    back = pd.read_csv(target, dtype={"figure": str})
    assert list(back.columns) == cli_compare.COMPARE_COLUMNS and len(back) == len(compare_table)
    _no_leftovers(tmp_path)
    assert cli.main(["compare", "--csv", "-"]) == 0
    out = capsys.readouterr().out
    assert (
        out.splitlines()[0] == ",".join(cli_compare.COMPARE_COLUMNS)
        and len(out.splitlines()) == len(back) + 1
    )


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--csv", "-", "--json"], "--csv - and --json both write to standard output"),
        (["--csv", ""], "--csv '': empty path"),
        (["--csv", "/nonexistent-folder/c.csv"], "folder '/nonexistent-folder' does not exist"),
    ],
)
def test_compare_output_refused_before_running(monkeypatch, capsys, args, needle):
    def must_not_run():
        raise AssertionError("ran before checking the output")

    monkeypatch.setattr(cli_compare, "_compare_table", must_not_run)
    assert cli.main(["compare", *args]) == 2
    assert needle in _one_line(capsys.readouterr().err)


# --- plot ---------------------------------------------------------------------------------


def test_plot_writes_the_figure(tmp_path, capsys):
    svg, png = tmp_path / "plug.svg", tmp_path / "plug_torque.png"
    assert cli.main(["plot", "plug", "--out", str(svg)]) == 0
    assert cli.main(["plot", "plug", "--quantity", "torque", "--set", "plug.R_ext=4", "--out", str(png)]) == 0
    assert capsys.readouterr() == ("", "")
    text = svg.read_text()
    assert text.lstrip().startswith("<?xml") and "</svg>" in text
    assert "Fig. 3.2" in text and "thesis" in text  # the matching thesis figure's markers
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    _no_leftovers(tmp_path)


@pytest.mark.parametrize("quantity", list(specs.PLOTS))
def test_plot_every_quantity_draws(quantity, monkeypatch):
    """Each quantity's column exists and its labels pass the plotting checks (one run, no file)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    res = _plug_result()
    fig = braking.draw(res, quantity)
    (ax,) = fig.axes
    assert ax.lines and ax.get_title().startswith(f"hbrake plug: {quantity}")
    plt.close(fig)


_PLUG = {}


def _plug_result():
    if not _PLUG:
        from hbrake.scenarios import run

        _PLUG["res"] = run("plug")
    return _PLUG["res"]


@pytest.mark.parametrize(
    "out, needle",
    [
        ("plug.txt", "'.txt' is not a figure format"),
        ("plug", "no suffix is not a figure format"),
        ("-", "cannot write to standard output"),
        ("", "empty path"),
        ("nope/plug.svg", "folder 'nope' does not exist"),
    ],
)
def test_plot_output_refused_before_simulating(monkeypatch, tmp_path, capsys, out, needle):
    def must_not_run(*a, **k):
        raise AssertionError("simulated before checking the output")

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(scenarios, "run", must_not_run)
    assert cli.main(["plot", "plug", "--out", out]) == 2
    assert needle in _one_line(capsys.readouterr().err)
    assert list(tmp_path.iterdir()) == []


def test_plot_failed_run_leaves_no_file(monkeypatch, tmp_path, capsys):
    target = tmp_path / "plug.svg"
    target.write_text("previous figure\n")

    def failing(*a, **k):
        raise SimulationError("at t = 0.2 s: battery voltage left its domain (simulated)")

    monkeypatch.setattr(scenarios, "run", failing)
    assert cli.main(["plot", "plug", "--out", str(target)]) == 1
    assert "simulation failed" in _one_line(capsys.readouterr().err)
    assert target.read_text() == "previous figure\n"
    _no_leftovers(tmp_path)


def test_plot_bad_set_and_quantity_refused(capsys):
    assert cli.main(["plot", "plug", "--set", "plug.R_ext=-1", "--out", "x.svg"]) == 2
    assert "plug.R_ext = -1.0 is out of range" in _one_line(capsys.readouterr().err)
    assert cli.main(["plot", "plug", "--quantity", "slip", "--out", "x.svg"]) == 2
    assert "invalid choice: 'slip'" in _one_line(capsys.readouterr().err)


# --- named variants (issue 22, point 7) ----------------------------------------------------


def test_unknown_variant_is_exit_2_in_one_line():
    out = _run("run", "regen", "--variant", "nope")
    assert out.returncode == 2
    assert "--variant 'nope': not one of thesis, realisable" in _one_line(out.stderr)


def test_variant_applies_its_overrides_and_set_goes_on_top(capsys):
    from hbrake.scenarios import resolve
    from hbrake.scenarios.variants import overrides

    assert cli.main(["run", "regen", "--variant", "realisable", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["variant"] == "realisable"
    assert doc["inputs"] == resolve("regen", overrides("realisable", "regen"))
    assert doc["inputs"]["foc.voltage_limit"] == "on" and doc["overrides"] == {"foc.voltage_limit": "on"}
    assert (
        cli.main(["run", "regen", "--variant", "realisable", "--set", "foc.voltage_limit=off", "--json"]) == 0
    )
    doc = json.loads(capsys.readouterr().out)
    assert doc["variant"] == "realisable" and doc["inputs"] == resolve("regen")


def test_variant_named_in_the_text_header(capsys):
    assert cli.main(["run", "plug", "--variant", "realisable"]) == 0
    assert capsys.readouterr().out.startswith("# plug (variant realisable): engine scipy")
    argv = ["run", "regen", "--variant", "realisable", "--set", "foc.voltage_limit=off"]
    assert cli.main(argv) == 0  # the variant's own input set otherwise: the header says so
    assert capsys.readouterr().out.startswith(
        "# regen (variant realisable, changed by --set: foc.voltage_limit): engine scipy"
    )
    assert cli.main([*argv[:-1], "foc.voltage_limit=on"]) == 0  # the same value: not a change
    assert capsys.readouterr().out.startswith("# regen (variant realisable): engine scipy")


def test_params_shows_the_variants_values(capsys):
    assert cli.main(["params", "regen", "--variant", "realisable", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["variant"] == "realisable" and doc["inputs"]["foc.voltage_limit"]["value"] == "on"
    assert cli.main(["params", "regen", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["inputs"]["foc.voltage_limit"]["value"] == "off"
    assert cli.main(["params", "regen", "--variant", "nope"]) == 2


def test_sweep_starts_from_the_variant(tmp_path, capsys):
    out = tmp_path / "s.csv"
    args = ["sweep", "regen", "--design", "lhs", "--n", "2", "--seed", "1", "--vary", "foc.decel_cmd"]
    assert cli.main([*args, "--variant", "realisable", "--out", str(out), "--workers", "0"]) == 0
    manifest = json.loads((tmp_path / "s.manifest.json").read_text())
    assert manifest["fixed"] == {"foc.voltage_limit": "on"}


# --- the stored sweeps' commands ------------------------------------------------------------


@pytest.mark.parametrize("command", ["robustness", "calibrate", "design-sweep"])
def test_stored_sweeps_are_written_only_from_a_clean_checkout(monkeypatch, capsys, command):
    """Into the checkout's ``data/sweeps`` (their default ``--out``) the commands refuse a dirty
    checkout with status 2 and one line, before anything runs; a clean one is not refused."""
    from hbrake import _provenance
    from hbrake.cli import sweeps

    stored = sorted(p.stat().st_mtime_ns for p in sweeps.SWEEPS_DIR.iterdir())
    monkeypatch.setattr(_provenance, "git_commit", lambda **_: {"commit": "0" * 40, "dirty": True})
    assert cli.main([command]) == 2
    err = capsys.readouterr().err
    assert "uncommitted changes" in err and err.count("\n") == 1
    assert sorted(p.stat().st_mtime_ns for p in sweeps.SWEEPS_DIR.iterdir()) == stored
    monkeypatch.setattr(_provenance, "git_commit", lambda **_: {"commit": "0" * 40, "dirty": False})
    sweeps._stored_guard(sweeps.SWEEPS_DIR)  # no exception


@pytest.mark.parametrize("command", ["robustness", "calibrate", "design-sweep"])
def test_stored_sweep_help_states_the_analysis_defaults(command, capsys):
    """Each option's default in the help is the analysis function's (its signature), not a
    placeholder: the number a reader gets without the option."""
    import inspect

    from hbrake.analysis import calibration, design, robustness

    assert cli.main([command, "--help"]) == 0
    help_text = " ".join(capsys.readouterr().out.split()).split(" options: ", 1)[1]
    assert "analysis function's" not in help_text
    functions = {
        "robustness": [robustness.store],
        "calibrate": [calibration.store, calibration.Budget],
        "design-sweep": [design.store],
    }[command]
    stated = 0
    for fn in functions:
        for name, p in inspect.signature(fn).parameters.items():
            flag = f"--{name.replace('_', '-')}"
            if f"{flag} " in help_text and p.default is not None and not isinstance(p.default, Path):
                own = help_text.split(f"{flag} ", 1)[1].split(" --", 1)[0]
                assert f"(default: {p.default})" in own, (flag, own)
                stated += 1
    assert stated >= 1


def test_envelope_reports_the_runs_that_failed_and_the_envelope_of_the_others(monkeypatch, capsys):
    """A value whose run fails for a physical reason is named with its cause; the envelope is
    that of the runs that completed (exit 0); where none completes, exit 1 in one line."""
    from hbrake.analysis.sensitivity import scans

    real = scans.scenarios.run

    def run(scenario, overrides=None, **kw):
        if float((overrides or {}).get("plug.switch_angle_deg", 0.0)) == 90.0:
            raise SimulationError("simulation failed: at t = 0.2 s (a test's cause)")
        return real(scenario, overrides, **kw)

    monkeypatch.setattr(scans.scenarios, "run", run)
    assert cli.main(["envelope", "plug", "--n", "2", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["failed"] == [{"value": 90.0, "cause": "simulation failed: at t = 0.2 s (a test's cause)"}]
    assert doc["runs"][1]["torque_peak_braking_nm"] is None
    assert doc["envelope"]["torque_peak_braking_nm"]["worst"] == doc["runs"][0]["torque_peak_braking_nm"]
    assert cli.main(["envelope", "plug", "--n", "2"]) == 0
    out = capsys.readouterr().out
    assert "over the 1 of 2 runs that completed; failed:" in out
    assert "plug.switch_angle_deg = 90: simulation failed: at t = 0.2 s" in out

    def default_fails(scenario, overrides=None, **kw):
        if "plug.switch_angle_deg" not in (overrides or {}):
            raise SimulationError("simulation failed: at t = 0 s (the default's cause)")
        return real(scenario, overrides, **kw)

    monkeypatch.setattr(scans.scenarios, "run", default_fails)
    assert cli.main(["envelope", "plug", "--n", "2", "--json"]) == 0  # the envelope stands
    doc = json.loads(capsys.readouterr().out)
    assert doc["default_failed"] == "simulation failed: at t = 0 s (the default's cause)"
    assert doc["envelope"]["torque_peak_braking_nm"]["default"] is None and doc["failed"] == []
    assert cli.main(["envelope", "plug", "--n", "2"]) == 0
    assert "the default run (null above) failed: simulation failed" in capsys.readouterr().out
    monkeypatch.setattr(scans.scenarios, "run", lambda *a, **k: run("plug", {"plug.switch_angle_deg": "90"}))
    assert cli.main(["envelope", "plug", "--n", "2"]) == 1
    assert "plug.switch_angle_deg = 0: simulation failed" in _one_line(capsys.readouterr().err)


@pytest.mark.parametrize("where", ["file", "missing_parent"])
def test_a_compile_cache_that_cannot_be_made_is_exit_2_in_one_line(tmp_path, where):
    """``HBRAKE_CACHE_DIR`` naming a file, or a folder that cannot be made, is bad input (exit 2,
    one line naming the variable), not an internal error."""
    target = tmp_path / "a_file"
    target.write_text("")
    cache = target if where == "file" else target / "below" / "it"
    out = _run("run", "plug", "--engine", "idaklu", env={**os.environ, "HBRAKE_CACHE_DIR": str(cache)})
    assert out.returncode == 2
    assert "HBRAKE_CACHE_DIR: cannot make the compile cache" in _one_line(out.stderr)


def test_a_missing_stored_sweep_is_exit_2_in_one_line(tmp_path):
    out = _run(
        "calibrate", "--out", str(tmp_path / "cal"), "--sweeps", str(tmp_path / "none"), "--workers", "0"
    )
    assert out.returncode == 2
    assert "morris_plug.parquet: file not found" in _one_line(out.stderr)


def test_envelope_over_an_empty_key_is_refused(capsys):
    """``--over ''`` names no input: refused (exit 2), not the default input run instead."""
    assert cli.main(["envelope", "plug", "--over", ""]) == 2
    assert "--over '': not a numeric input of plug" in capsys.readouterr().err
