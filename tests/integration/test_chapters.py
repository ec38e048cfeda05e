"""The model checks of the chapters (moved from the notebooks' asserts): ch2 models, ch3
plug and regenerative braking, ch4 hybrid braking, app3 pack scaling."""

import math

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from hbrake import derivations_models as dm  # noqa: E402
from hbrake import plotting  # noqa: E402
from hbrake import study_braking as sb  # noqa: E402
from hbrake import study_models as sm  # noqa: E402
from hbrake.battery import thesis_cell, thesis_pack_aux, thesis_pack_main  # noqa: E402
from hbrake.book_values import braking_window  # noqa: E402
from hbrake.machine import thesis_table_ii, thesis_table_iii  # noqa: E402
from hbrake.scenarios import run  # noqa: E402
from hbrake.thesis import free_acceleration_metrics, thesis_values  # noqa: E402


@pytest.fixture(scope="module")
def tvi():
    return thesis_values().set_index("id")


# --- chapter 2 ------------------------------------------------------------------------------
def test_dq_steady_state_is_the_exact_circuit():
    p3, p50 = thesis_table_iii(), thesis_table_ii()
    values, curves, _ = sm.torque_slip_values({"aux": p3, "main": p50})
    for _, T_exact, T_dq in curves.values():
        assert np.max(np.abs(T_dq - T_exact)) < 1e-9 * np.max(np.abs(T_exact))
    # eq. 2.20 overestimates the breakdown torque of both machines
    assert values["aux_bd_err_pct"] > 0 and values["main_bd_err_pct"] > 0


def test_package_equals_the_derived_dq_model():
    p3, p50 = thesis_table_iii(), thesis_table_ii()
    dm.check_package_transforms()
    dm.check_dq_model((p3, p50), n_points=20)
    dm.check_package_torque((p3, p50), n=20)
    right, printed = dm.locked_rotor_i_ds(p3)
    assert abs(printed) > 2 * abs(right)  # the printed eq. 2.41 is a different machine


def test_free_acceleration_uses_the_package_metric(tvi):
    fa = sm.free_acceleration(thesis_table_iii(), tvi)
    t99 = free_acceleration_metrics(t_end=1.0, v_qs=fa.cases["thesis"])["t_rated_speed_s"]
    assert fa.values["fa_thesis_t99"] == pytest.approx(t99, rel=1e-3)
    for key in fa.cases:
        assert fa.values[f"fa_{key}_t95"] < fa.values[f"fa_{key}_t99"]
        assert fa.values[f"fa_{key}_w_end"][0] == pytest.approx(fa.values["w_rmf"], rel=1e-4)
    # a larger inertia than the register's is needed for the thesis's 0.5 s reading
    assert fa.values["fa_rated_J_need"] > thesis_table_iii().J


def test_corrected_charge_branch_raises_the_voltage(tvi):
    pol = sm.polarisation_values(thesis_pack_main(), tvi.loc["regen_soc_start", "value"] / 100)
    assert pol["V_chg"] > pol["V_rest"]
    assert pol["pol_printed"] < 0 < pol["pol_corrected"]


def test_packs_discharge_like_the_cell():
    cell, main, aux = thesis_cell(), thesis_pack_main(), thesis_pack_aux()
    fig, worst = plotting.plot_pack_discharge(cell, (main, aux))
    plt.close(fig)
    assert worst < 1e-3  # interpolation error only


# --- chapter 3: plug braking ----------------------------------------------------------------
@pytest.fixture(scope="module")
def plug(tvi):
    runs = (run("plug"), run("plug", {"plug.coupling": "thesis"}), run("plug", {"plug.R_ext": 8.0}))
    values, ctx = sb.plug_study(*runs, tvi)
    return runs, values, ctx


def test_plug_braking_energy_and_external_resistance(plug):
    (P0, PT, PR), _, ctx = plug
    mP, mT, mR = P0.metrics, PT.metrics, PR.metrics
    (TmP, TmR), (rippleP, rippleR) = ctx.T_mean_stop, ctx.ripple
    assert mR["slip_initial"] == mP["slip_initial"]
    assert mR["energy_kinetic_at_brake_j"] == mP["energy_kinetic_at_brake_j"]
    assert mR["torque_peak_braking_nm"] > 0.8 * mP["torque_peak_braking_nm"]
    assert mR["i_batt_peak_discharge_a"] < 0.5 * mP["i_batt_peak_discharge_a"]
    assert mR["i_batt_peak_charge_a"] == 0.0
    assert rippleR > 3 * rippleP and abs(TmR) < abs(TmP) and mR["t_stop_s"] > mP["t_stop_s"]
    # plugging draws battery energy and dissipates it, with the kinetic energy, in the machine
    assert mP["energy_to_battery_j"] < 0
    assert mP["energy_loss_aux_j"] > mP["energy_kinetic_at_brake_j"]
    # the power coupling closes the ledger; the thesis coupling does not
    assert abs(mP["energy_coupling_mismatch_j"]) < 1e-6 * mP["energy_loss_aux_j"]
    assert mT["energy_coupling_mismatch_j"] < -0.1 * mT["energy_loss_aux_j"]
    for r in (P0, PT, PR):
        assert r.metrics["ledger_residual"] < 1e-8


# --- chapter 3: regenerative braking --------------------------------------------------------
@pytest.fixture(scope="module")
def regen(tvi):
    R0 = run("regen")
    RT = run("regen", {"foc.coupling": "thesis"})
    RS = run("regen", {"foc.decel_cmd": 40})
    RG = run("regen", {"foc.omega_e_guard": "off"})
    dur_ws = {w: run("regen", {"foc.omega_stop": w}).metrics["braking_duration_s"] for w in sb.WS}
    values, ctx = sb.regen_study(R0, RT, RS, RG, tvi, dur_ws)
    return (R0, RT, RS, RG), dur_ws, values, ctx


def test_regen_duration_and_guard(regen, tvi):
    (R0, RT, _, RG), dur_ws, values, c = regen
    m0, mg = R0.metrics, RG.metrics
    lb = tvi.loc["regen_braking_duration_lb", "value"]
    assert m0["braking_duration_s"] > lb > mg["braking_duration_s"]
    assert dur_ws[0.1] > m0["braking_duration_s"] > dur_ws[2.0] > lb > dur_ws[5.0] > dur_ws[10.0]
    assert abs(m0["t_stop_s"] - RT.metrics["t_stop_s"]) < 1e-6  # coupling: no mechanics
    lhs = m0["energy_kinetic_at_brake_j"] - m0["energy_to_battery_j"]
    rhs = m0["energy_loss_main_j"] + m0["energy_drive_line_j"] + m0["energy_load_j"]
    assert abs(lhs - rhs) < 1e-3 * lhs
    assert abs(c.t_guard_pred / (m0["t_stop_s"] - c.t0) - 1.0) < 0.03  # eq. ch3-guard-decay


def test_regen_field_at_rest_and_plugging(regen):
    (R0, _, _, RG), _, values, c = regen
    brk, brkG, t0 = c.brk, c.brkG, c.t0
    assert (brk.omega_e_main_rad_s < brk.omega_r_elec_rad_s).all()
    assert (brk[brk.omega_e_main_rad_s > sb.WE_REST].slip_main < 0.0).all()
    assert brk.omega_e_main_rad_s.min() > -sb.WE_REST
    assert len(c.at_rest) == len(brk[brk.time_s >= t0])
    assert abs(c.we_neg.time_s.iloc[0] - t0) <= 2e-3 and (c.we_neg.slip_main > 1.0).all()
    assert len(c.we_neg) == len(brkG[brkG.time_s >= c.we_neg.time_s.iloc[0]])
    f, fg = R0.frame, RG.frame
    assert np.allclose(
        f.omega_m_rad_s[f.time_s < t0 - 2e-3].to_numpy(),
        fg.omega_m_rad_s[fg.time_s < t0 - 2e-3].to_numpy(),
        rtol=0.0,
        atol=1e-6,
    )
    assert abs(c.at_rest.omega_r_elec_rad_s.iloc[0] / -values["w_sl_lim"] - 1.0) < 0.01
    assert abs(c.at_rest.omega_m_rad_s.iloc[0] / c.w_m_guard - 1.0) < 0.01
    assert c.sl_dev < sb.SL_TOL


def test_regen_torque_on_its_limits(regen):
    (R0, _, _, RG), _, _, c = regen
    m0 = R0.metrics
    brk = c.brk
    on = brk.time_s >= m0["t_brake_s"] + 0.6
    dev = np.max(np.abs(brk.T_e_main_Nm[on] + np.minimum(c.T_tab, c.T_reg)[on.to_numpy()]))
    assert dev < 0.05
    lateG = c.brkG[c.brkG.time_s >= m0["t_brake_s"] + 0.6]
    assert np.max(np.abs(lateG.T_e_main_Nm + R0.parameters["foc.T_max"])) < 0.05


def test_regen_battery_voltage_rises_and_energy(regen):
    (R0, RT, RS, RG), _, _, c = regen
    m0, mt, ms, mg = R0.metrics, RT.metrics, RS.metrics, RG.metrics
    for res in (R0, RT, RS):
        f, m = res.frame, res.metrics
        after = f[(f.time_s > m["t_brake_s"]) & (f.time_s <= m["t_brake_s"] + 0.1)]
        assert after.v_batt_V.max() > m["v_batt_before_brake_v"] and (f.v_batt_V > 0).all()
    assert abs(c.after.omega_m_rad_s.iloc[0] / c.w_be - 1.0) < 0.02
    assert abs(c.Eb0 - m0["energy_to_battery_j"]) < 2e-3 * abs(m0["energy_to_battery_j"])
    assert abs(c.Eb0 - c.Em0) < 1e-9 * abs(c.Em0)  # power coupling: battery = machine
    created = c.EbT - c.EmT
    assert abs(mt["energy_coupling_mismatch_braking_j"] + created) < 2e-3 * abs(created)
    assert mt["energy_coupling_mismatch_j"] - mt["energy_coupling_mismatch_braking_j"] > 0.0
    assert abs(c.E_in_g / c.E_cus_g - 1.0) < sb.CUS_TOL
    assert c.E_to_batt_plugG < c.E_to_batt_g < 0.0
    assert mg["energy_to_battery_j"] < m0["energy_to_battery_j"] < 0.0
    assert m0["energy_loss_main_j"] > m0["energy_kinetic_at_brake_j"]
    assert ms["energy_to_battery_j"] > 0.0
    assert c.v_t0 < m0["v_batt_max_braking_v"] and c.brk.v_batt_V.iloc[-1] > c.v_t0
    assert len(braking_window(R0.frame, m0)) == len(c.brk)


# --- chapter 4 --------------------------------------------------------------------------------
def test_hybrid_chapter_checks():
    from hbrake.study_hybrid import HybridStudy

    study = HybridStudy()
    study.run_all()
    assert len(study.checks) > 40
    assert not study.failed(), study.failed()
    assert study.values["H_t_stop"] < study.values["R_t_stop"]
    assert math.isfinite(study.values["H_T_peak"])
