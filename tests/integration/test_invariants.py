"""The invariant suite: physics every scenario and every variant must satisfy.

Each variant of ``conftest.VARIANTS`` (the three scenarios, both battery couplings, each
setting of the regenerative bound ``foc.regen_bound``, the auxiliary motor's own pack, a
late engagement) and the compiled engine (``engine="idaklu"``) on the three scenarios runs
every check:

* the energy ledger closes (relative residual ≤ 1e-6);
* after the brake the speed falls monotonically to the supply cut and never goes below 0;
* SOC stays within 0–100 % and equals coulomb counting of the battery current;
* the battery voltage stays within its model's limits 0 ≤ V ≤ 2 E_0;
* under ``foc.regen_bound = power`` the main motor's input power is ≤ 0 while it brakes,
  and after the reserve brake took over it carries no current;
* no NaN in any output column that applies to the scenario (slip is undefined while the
  field stands still, the auxiliary frame speed while it is disconnected: those excepted);
* with the inverter voltage limit on, ``|v_dq| <= V_batt/sqrt(3)`` of the main motor.
"""

import numpy as np
import pytest
from conftest import VARIANTS, scenario_of, simulated

from hbrake.scenarios import build, metrics, resolve, run

LEDGER = 1e-6
DEFAULT_PROFILE = (
    "regen",
    "hybrid",
    "regen_thesis_coupling",
    "hybrid_thesis_coupling",
    "regen@idaklu",
    "hybrid@idaklu",
)
"""Cases in which the drive follows the speed command up to the brake: braking starts there."""
CASES = sorted(VARIANTS) + [
    "plug@idaklu",
    "regen@idaklu",
    "hybrid@idaklu",
    "regen_bound_power@idaklu",
    "hybrid_bound_power@idaklu",
]
POWER_BOUND = [c for c in CASES if VARIANTS.get(c.split("@")[0], {}).get("foc.regen_bound") == "power"]
"""Cases with ``foc.regen_bound = power``: the main motor's input power stays ≤ 0 while it brakes."""
P_IN_TOL = 1.0
"""Largest input power (W) of the main motor that counts as not positive under the power bound:
the bound is a steady-state one, the current loop's lag and the changing leakage energy move
the power by a few watts near the break-even speed (measured ≤ -7 W at rtol 1e-8)."""
result = simulated


def _braking(res):
    m, df = res.metrics, res.frame
    return df[(df.time_s > m["t_brake_s"]) & (df.time_s <= m["t_stop_s"])]


def _scenario(case: str) -> str:
    return scenario_of(case.split("@")[0])


@pytest.mark.parametrize("case", CASES)
def test_ledger_closes(case):
    assert result(case).metrics["ledger_residual"] <= LEDGER


@pytest.mark.parametrize("case", CASES)
def test_speed_falls_monotonically_to_the_cut(case):
    res = result(case)
    brk = _braking(res)
    w = brk.omega_m_rad_s.to_numpy()
    rising = np.diff(w) > 1e-6  # solver accuracy: rtol 1e-8 of ~150 rad/s
    if _scenario(case) == "plug":
        # Plugging: the torque's first pulsations (Fig. 3.3) swing positive for a few ms, so
        # the speed may rise there, and only there, by a hair.
        T = brk.T_e_aux_Nm.to_numpy()
        assert np.all(np.maximum(T[:-1], T[1:])[rising] > 0.0)
        assert np.max(w) <= w[0] + 0.1
    else:
        # Braking begins when the falling command meets the speed: at the brake command when
        # the drive followed the command up to it; later when it could not (a heavier vehicle
        # seen at the shaft: the speed loop still accelerates toward the command).
        T = brk.T_e_total_Nm.to_numpy()
        start = int(np.argmax(T < 0.0))
        assert not rising[start:].any()
        if case in DEFAULT_PROFILE:
            assert brk.time_s.iloc[start] - res.metrics["t_brake_s"] <= 0.01
    w_cut = 0.0 if _scenario(case) == "plug" else res.parameters["foc.omega_stop"]
    assert w[-1] == pytest.approx(w_cut, abs=1e-6)
    assert (res.frame.omega_m_rad_s >= -1e-6).all()


@pytest.mark.parametrize("case", CASES)
def test_soc_in_range_and_equal_to_coulomb_counting(case):
    res = result(case)
    df = res.frame[res.frame.time_s <= res.metrics["t_stop_s"]]  # the supply is cut after
    Q = build(_scenario(case), resolve(_scenario(case), VARIANTS.get(case))).battery_1.model.Q
    assert ((df.soc_pct >= 0.0) & (df.soc_pct <= 100.0)).all()
    counted = df.soc_pct.iloc[0] - 100.0 / (3600.0 * Q) * np.concatenate(
        [
            [0.0],
            np.cumsum(
                np.diff(df.time_s)
                * 0.5
                * (df.i_batt_A.iloc[1:].to_numpy() + df.i_batt_A.iloc[:-1].to_numpy())
            ),
        ]
    )
    # The trapezoid rule on the output grid against the integrated state: the difference is
    # the quadrature error of the grid, a small fraction of the SOC change.
    change = df.soc_pct.max() - df.soc_pct.min()
    assert np.max(np.abs(counted - df.soc_pct)) <= 1e-3 * change


@pytest.mark.parametrize("case", CASES)
def test_battery_voltage_within_limits(case):
    res = result(case)
    drive = build(_scenario(case), resolve(_scenario(case), VARIANTS.get(case)))
    V_max = drive.battery_1.model.V_max
    assert ((res.frame.v_batt_V >= 0.0) & (res.frame.v_batt_V <= V_max)).all()


UNDEFINED = ("slip_main", "slip_aux", "omega_e_aux_rad_s")
"""Columns that may be NaN by definition (field at rest, machine disconnected)."""


@pytest.mark.parametrize("case", CASES)
def test_no_nan_in_outputs(case):
    res = result(case)
    scenario = _scenario(case)
    brk = res.frame[res.frame.time_s <= res.metrics["t_stop_s"]]
    absent = {"plug": ("main", "cmd", "vehicle"), "regen": ("aux",), "hybrid": ()}[scenario]
    for col in brk.columns:
        if col in UNDEFINED or any(a in col for a in absent):
            continue
        assert not brk[col].isna().any(), (case, col)
    missing = {m.name for m in metrics.REGISTRY if m.absent}  # NaN where they do not apply
    assert not any(
        np.isnan(v)
        for k, v in res.metrics.items()
        if isinstance(v, float) and k not in missing and not any(a in k for a in absent)
    )


VOLTAGE_LIMITED = [c for c in CASES if VARIANTS.get(c, {}).get("foc.voltage_limit") == "on"]


@pytest.mark.parametrize("case", VOLTAGE_LIMITED)
def test_voltage_within_the_inverter_limit(case):
    # The limit is applied in the right-hand side at the terminal voltage of that instant, so
    # it holds at every point of the solution; the output grid and the segment ends sample it.
    df = result(case).frame
    df = df[df.time_s <= result(case).metrics["t_stop_s"]]
    v_dq = np.hypot(df.v_qs_main_V, df.v_ds_main_V).to_numpy()
    limit = df.v_batt_V.to_numpy() / np.sqrt(3.0)
    assert np.all(v_dq <= limit * (1.0 + 1e-9))
    assert np.max(v_dq / limit) > 1.0 - 1e-6  # and the limit is reached (it binds)


@pytest.mark.parametrize("case", CASES)
def test_one_row_per_time(case):
    t = result(case).frame.time_s.to_numpy()
    assert np.all(np.diff(t) > 0.0)


def test_peaks_are_located_on_the_solution(monkeypatch):
    # On a 20-times finer output grid the sampled peak approaches the located one, which the
    # default grid misses (the regen charge current: -49.65 A on 1 ms, -50.02 A located).
    from hbrake import scenarios

    coarse = result("regen").metrics
    monkeypatch.setitem(scenarios.DT_OUT, "regen", (2e-3, 5e-5))
    fine = run("regen")
    brk = fine.frame[(fine.frame.time_s >= coarse["t_brake_s"]) & (fine.frame.time_s <= coarse["t_stop_s"])]
    for column, metric in (("i_batt_A", "i_batt_peak_charge_a"), ("T_e_total_Nm", "torque_peak_braking_nm")):
        assert coarse[metric] <= brk[column].min() <= coarse[metric] + 1e-3 * abs(coarse[metric])
    assert fine.metrics["i_batt_peak_charge_a"] == pytest.approx(coarse["i_batt_peak_charge_a"], rel=1e-6)


@pytest.mark.parametrize("case", POWER_BOUND)
def test_power_bound_keeps_the_input_power_negative(case):
    from hbrake.model.control import break_even_speed, power_coefficients

    res = result(case)
    m = res.metrics
    brk = _braking(res)
    drive = build(_scenario(case), resolve(_scenario(case), VARIANTS[case.split("@")[0]]))
    main, p = drive.main, drive.main.machine
    args = (main.P, p.R_s, p.R_r, main.L_r, main.L_m)
    # the takeover is at the break-even speed of the rotor flux reference
    w_be = break_even_speed(main.lambda_dr_star, *args)
    assert m["omega_m_takeover_rad_s"] == pytest.approx(res.parameters["brake.takeover_pu"] * w_be, rel=1e-6)
    t_take = brk.time_s[brk.omega_m_rad_s <= m["omega_m_takeover_rad_s"] + 1e-9].iloc[0]
    electric = brk[brk.time_s < t_take]
    # While the main motor brakes with at least the smaller root of P_in = 0 (product of the
    # roots c/a over the larger one), the bound keeps P_in <= 0. Below that torque (the few ms
    # the speed loop needs to reverse the torque at the brake) no bound could.
    a, c = power_coefficients(main.lambda_dr_star, *args)
    w = electric.omega_m_rad_s.to_numpy()
    T_low = 2.0 * c / (w + np.sqrt(np.maximum(w * w - 4.0 * a * c, 0.0)))
    band = electric[-electric.T_e_main_Nm.to_numpy() >= T_low]
    assert len(band) >= 0.99 * len(electric), (len(band), len(electric))
    assert band.p_in_main_W.max() <= P_IN_TOL, band.p_in_main_W.max()
    after = brk[brk.time_s > t_take]
    assert (after.p_in_main_W == 0.0).all() and (after.T_e_main_Nm == 0.0).all()
    assert m["energy_mech_brake_j"] > 0.0


@pytest.mark.parametrize("engine", ["idaklu"])
@pytest.mark.parametrize("variant", ["regen_bound_power", "hybrid_bound_power"])
def test_compiled_path_runs_the_power_bound(variant, engine):
    # the compiled engine against the reference: the same stop, energies and takeover
    ref, comp = result(variant).metrics, result(f"{variant}@{engine}").metrics
    for k in ("braking_duration_s", "energy_to_battery_j", "energy_mech_brake_j", "omega_m_takeover_rad_s"):
        assert comp[k] == pytest.approx(ref[k], rel=1e-3), (k, ref[k], comp[k])


RESULTS = metrics.result_names()
COMPILED = 1e-3
"""The compiled path's metrics against the reference's (relative): 0.1 %."""


@pytest.mark.slow
@pytest.mark.parametrize("engine", ["idaklu"])
@pytest.mark.parametrize("variant", sorted(VARIANTS))
def test_compiled_path_agrees_on_every_variant(variant, engine):
    ref, comp = result(variant).metrics, result(f"{variant}@{engine}").metrics
    assert comp["ledger_residual"] <= LEDGER and ref["ledger_residual"] <= LEDGER
    for k in RESULTS:
        a, b = ref[k], comp[k]
        if np.isnan(a) or np.isnan(b):
            assert np.isnan(a) and np.isnan(b), (k, a, b)
        elif max(abs(a), abs(b)) > 1e-9:
            assert abs(a - b) <= COMPILED * max(abs(a), abs(b)), (k, a, b)
