"""The design study (:mod:`hbrake.analysis.design`): ``hbrake pareto``'s exit codes and outputs, the stored
design sweep's fronts (no front row dominated by any stored row) and its re-simulation."""

import json
import math

import numpy as np
import pytest

from hbrake import cli, scenarios
from hbrake.analysis import design, sweep
from hbrake.display import agreement, agreement_floor
from hbrake.scenarios import metrics

STORED = design.SWEEPS_DIR / design.FILE
OBJ = "stopping_distance_m:min,energy_to_battery_j:max"


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """A small design sweep of the hybrid (8 samples, in this process), with its manifest."""
    out = tmp_path_factory.mktemp("design") / "small.parquet"
    vary = [v for v in design.VARY if not v.startswith("machine_main")]
    sweep.run("hybrid", "sobol-seq", 8, 1, vary=vary, out=out, workers=0, engine="idaklu")
    return out


def test_pareto_prints_writes_and_counts(small, tmp_path, capsys):
    assert cli.main(["pareto", "hybrid", "--from", str(small), "--objectives", OBJ, "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    frame = sweep.load(small)
    c = doc["counts"]
    assert c["rows"] == len(frame) == c["failed"] + c["wheel_lock"] + c["missing_objective"] + c["candidates"]
    assert c["wheel_lock"] == int((frame.wheel_lock_dry == 1.0).sum())
    assert doc["objectives"] == OBJ.split(",") and len(doc["rows"]) == c["front"]
    keep = ["--road", "none"]  # most of these designs lock the wheels on a dry road
    assert cli.main(["pareto", "hybrid", "--from", str(small), "--objectives", OBJ, "--json", *keep]) == 0
    c = json.loads(capsys.readouterr().out)["counts"]
    assert c["wheel_lock"] == 0 and c["front"] >= 1
    out = tmp_path / "front.csv"
    args = ["pareto", "hybrid", "--from", str(small), "--objectives", OBJ, "--out", str(out), *keep]
    assert cli.main(args) == 0
    assert len(out.read_text().splitlines()) == c["front"] + 1
    assert cli.main(["pareto", "hybrid", "--from", str(small), "--objectives", OBJ]) == 0
    printed = capsys.readouterr().out
    assert "rows on the front of" in printed
    rtol = frame.attrs["sweep"]["rtol"]
    assert f"objectives shown at the precision of the sweep's tolerance (rtol {rtol:g})" in printed


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["regen", "--objectives", OBJ], "the sweep is of scenario 'hybrid', not 'regen'"),
        (["hybrid", "--objectives", "stopping_distance_m:least"], "allowed min, max"),
        (["hybrid", "--objectives", "stopping_time_s:min"], "unknown metric 'stopping_time_s'"),
        (["hybrid", "--objectives", OBJ, "--where", "hybrid.R_ext=abc"], "is numeric"),
        (["hybrid", "--objectives", OBJ, "--where", "status=bad"], "--where status=bad: allowed "),
        (["hybrid", "--objectives", OBJ, "--where", "foc.T_max=400"], "no row has foc.T_max = 400"),
        (["hybrid", "--objectives", OBJ, "--out", "front.txt"], "must end in .csv or .json"),
    ],
)
def test_pareto_bad_input_exit_2_one_line(small, capsys, args, message):
    scenario, *rest = args
    assert cli.main(["pareto", scenario, "--from", str(small), *rest]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


def test_pareto_missing_sweep_exit_2(tmp_path, capsys):
    assert cli.main(["pareto", "hybrid", "--from", str(tmp_path / "none.parquet"), "--objectives", OBJ]) == 2
    assert "no such file" in capsys.readouterr().err


# --- the stored design sweep ------------------------------------------------------------------

needs_stored = pytest.mark.skipif(not STORED.is_file(), reason="no stored design sweep (make design-sweeps)")


@needs_stored
def test_no_stored_front_row_is_dominated_by_a_stored_row():
    """Every front row, per main-motor choice, against every stored row of that choice that is ok,
    keeps the wheels rolling and has the objectives (a plain loop, not the vectorised front)."""
    frame = design.load()
    for machine, fr in design.fronts(frame).items():
        rows = frame[
            (frame[design.MACHINE] == machine) & (frame.status == "ok") & (frame.wheel_lock_dry == 0.0)
        ]
        rows = rows.dropna(subset=[o.name for o in fr.objectives])
        assert len(fr.rows) >= 1 and len(rows) == len(fr.candidates)
        others = [[o.sign * r[o.name] for o in fr.objectives] for _, r in rows.iterrows()]
        for _, row in fr.rows.iterrows():
            x = [o.sign * row[o.name] for o in fr.objectives]
            beaten = [w for w in others if all(a <= b for a, b in zip(w, x, strict=True)) and w != x]
            assert not beaten, (machine, row["sample"], beaten[:1])


@needs_stored
def test_stored_design_rows_resimulate():
    """Two stored rows (fixed seed) re-run on the manifest's engine and tolerance: every metric of
    the manifest within the agreement of that tolerance (the solver's work not compared)."""
    frame = design.load()
    doc = frame.attrs["manifest"]
    names = [f["name"] for f in doc["factors"]]
    ok = frame.index[frame.status == "ok"]
    rel, floor = agreement(doc["rtol"]), agreement_floor(doc["rtol"])
    for i in np.random.default_rng(25).choice(ok, 2, replace=False):
        row = frame.loc[i]
        m = scenarios.run(
            "hybrid", {k: row[k] for k in names} | doc["fixed"], rtol=doc["rtol"], engine=doc["engine"]
        )
        for col in doc["metrics"]:
            if col in ("rhs_evaluations", "ledger_residual"):
                continue
            old, new = float(row[col]), float(m.metrics[col])
            if math.isnan(old) or math.isnan(new):
                assert math.isnan(old) and math.isnan(new), (i, col)
                continue
            unit = metrics.BY_NAME[col].unit
            scale = max(abs(float(row[c])) for c in doc["metrics"] if metrics.BY_NAME[c].unit == unit)
            assert math.isclose(new, old, rel_tol=rel, abs_tol=floor * scale), (i, col, old, new)


@needs_stored
def test_stored_sweep_is_the_design_of_the_module():
    doc = design.load().attrs["manifest"]
    assert (doc["scenario"], doc["design"], doc["seed"], doc["engine"]) == (
        design.SCENARIO,
        design.DESIGN,
        design.SEED,
        design.ENGINE,
    )
    assert [f["name"] for f in doc["factors"]] == list(design.INPUTS) and doc["status"] == "complete"
