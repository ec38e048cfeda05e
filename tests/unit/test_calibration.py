"""The calibration against the thesis (:mod:`hbrake.calibration`): its pieces on synthetic
tables, and the stored calibration against the code (slow)."""

import math

import numpy as np
import pandas as pd
import pytest

from hbrake import calibration as C
from hbrake import robustness
from hbrake._sweep_design import Factor
from hbrake.display import agreement

STORED = robustness.SWEEPS_DIR / C.FILE


def _table() -> pd.DataFrame:
    return pd.DataFrame(
        {
            "scenario": ["plug", "plug", "regen", "plug"],
            "metric": ["t_stop_s", "torque_peak_braking_nm", "soc_end_pct - soc_start_pct", "t_stop_s"],
        },
        index=["a", "b", "c", "d"],
    )


def test_narrowing_is_one_for_an_uninformative_input_and_small_for_a_pinned_one():
    jac = np.zeros((3, 2))
    assert C.narrowing(jac) == pytest.approx([1.0, 1.0])
    jac[:, 0] = [50.0, 0.0, 0.0]  # a change of the whole range moves one row by 50 tolerances
    n = C.narrowing(jac)
    assert n[0] < 0.1 and n[1] == pytest.approx(1.0)


def test_excess_is_zero_inside_the_tolerance():
    assert C.excess(np.array([-0.5, 1.0, -3.0, 2.5])) == pytest.approx([0.0, 0.0, 2.0, 1.5])


def test_candidate_pairs_are_of_one_scenario_and_never_reproduced_together():
    points = pd.DataFrame(
        {
            "status": ["ok", "ok", "ok", "failed"],
            "a": [0.5, 3.0, 0.2, 0.0],  # within at 0 and 2
            "b": [4.0, 0.9, 5.0, 0.0],  # within at 1 only: never with a (the failed point does not count)
            "c": [9.0, 0.1, 9.0, 0.0],  # regen: never with a either, but another scenario
            "d": [0.1, 7.0, 7.0, 0.0],  # within with a at 0
        }
    )
    assert C.candidate_pairs(points, _table()) == [("a", "b"), ("b", "d")]
    assert C.reachable(points, ["a", "b", "c", "d"]).to_dict() == {"a": 2, "b": 1, "c": 1, "d": 1}


def test_calibration_factors_take_the_influential_inputs_of_each_rows_scenario():
    def mt(rows):
        return pd.DataFrame(rows, columns=["metric", "input", "mu_star"])

    morris = {
        "plug": mt([("t_stop_s", "machine_aux.J", 1.0), ("t_stop_s", "plug.voltage_ratio", 0.05)]),
        "regen": mt([("soc_end_pct", "foc.flux_pu", 2.0), ("soc_start_pct", "foc.t_ramp", 0.5)]),
        "hybrid": mt([("t_stop_s", "machine_main.J", 1.0)]),  # no row of the table reads hybrid
    }
    names = [f.name for f in C.calibration_factors(_table(), morris)]
    assert names == ["foc.flux_pu", "foc.t_ramp", "machine_aux.J"]


def test_option_sets_are_the_product_of_the_choices():
    fs = (Factor("x", "-", levels=("a", "b")), Factor("y", "-", levels=("p", "q", "r")))
    sets = C.option_sets(fs)
    assert len(sets) == 6 and {"x": "b", "y": "r"} in sets


def test_a_failing_point_is_far_and_recorded():
    table = robustness.compared_rows(robustness.thesis.compare({}))
    ev = C.Evaluator(table[table["scenario"] == "plug"].head(3))
    r = ev.residuals({"plug.voltage_ratio": 5.0}, "bad")  # outside the register's range
    assert (r == C.FAILED).all()
    assert ev.log[-1]["status"] == "failed" and "voltage_ratio" in ev.log[-1]["cause"]


@pytest.mark.slow
@pytest.mark.skipif(not STORED.is_file(), reason="no stored calibration (make sweeps)")
def test_stored_calibration_resimulates():
    """The calibrated point, re-run: every residual as stored; the fit did not worsen the fit rows."""
    summary, points = C.load()
    # The residuals are those of the solvers that computed them (make sweeps after a change).
    assert summary["solvers"] == C.solvers(summary["engine"])
    runs = {s: robustness.scenarios.run(s) for s in robustness.SCENARIO_ORDER}
    pb_table = robustness.compared_rows(robustness.compare_runs(runs))
    ev = C.Evaluator(pb_table, summary["rtol"], summary["engine"])
    r = ev.residuals(summary["best"]["point"])
    rel = agreement(summary["rtol"])  # residuals are O(1) ratios: the same bound absolute
    for k, v in summary["residuals_best"].items():
        assert r[k] == pytest.approx(v, rel=rel, abs=rel), k
    assert summary["fit_rms"]["calibrated"] <= summary["fit_rms"]["defaults"]
    assert math.isclose(summary["n_points"], len(points))
    assert set(summary["fit_rows"]).isdisjoint(summary["judge_rows"])
