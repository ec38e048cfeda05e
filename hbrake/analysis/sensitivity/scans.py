"""The checks and scans of the assumptions page (thesis §3.3, §4).

The conventions (the speed under which the omega_e >= 0 bound is below ``T_max``, the rotor
flux reference, the torque limit), the inverter's voltage demand, the page's findings, the
scan of the commanded deceleration ``foc.decel_cmd`` of the FOC runs with and without the
condition omega_e >= 0 (:func:`decel_scan`), and the envelope of a scenario over the values
of one input (:func:`envelope`). The ``*_values`` functions return the numbers the page's
prose quotes, keyed by their glue names.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from hbrake import scenarios
from hbrake.analysis import thesis
from hbrake.analysis.sensitivity.study import (
    DECELS,
    DUR,
    FOC,
    GUARD,
    GUARDS,
    OFF,
    ON,
    SPAN,
    Runs,
    braking,
    defaults,
    value,
)
from hbrake.display import Number as N
from hbrake.display import text
from hbrake.errors import SimulationError
from hbrake.model.battery import thesis_pack_aux, thesis_pack_main
from hbrake.model.components import K_ALIGN
from hbrake.model.control import regenerative_torque_limit
from hbrake.model.machine import thesis_table_ii
from hbrake.model.vehicle import V_EPS, thesis_table_i, vehicle_speed


def omega_x(params: Mapping[str, Any]) -> float:
    """Shaft speed (mechanical rad/s) under which the omega_e >= 0 bound is below ``T_max``.

    Parameters
    ----------
    params : mapping
        Resolved inputs of a FOC scenario (``foc.flux_pu``, ``foc.T_max``).

    Returns
    -------
    float
        From eq. ``assumptions-regen-torque-limit`` at the rotor-flux reference.
    """
    m50 = thesis_table_ii()
    lam = float(params["foc.flux_pu"]) * m50.L_m / m50.L_s * m50.V_phase_peak / m50.omega_b
    return float(params["foc.T_max"]) * m50.R_r / (0.75 * m50.P * lam**2) / (m50.P // 2)


def rotor_flux_reference(params: Mapping[str, Any]) -> float:
    """The main motor's rotor-flux reference lambda_dr* (V·s) of a FOC scenario."""
    m50 = thesis_table_ii()
    return float(params["foc.flux_pu"]) * m50.L_m / m50.L_s * m50.V_phase_peak / m50.omega_b


def torque_limit_check(params: Mapping[str, Any]) -> float:
    """``regenerative_torque_limit`` at :func:`omega_x` (equals ``foc.T_max``)."""
    m50 = thesis_table_ii()
    return regenerative_torque_limit(
        rotor_flux_reference(params), (m50.P // 2) * omega_x(params), m50.P, m50.R_r
    )


def convention_values(runs: Runs) -> dict[str, float]:
    """The numbers of the page's list of conventions, keyed by glue name.

    Parameters
    ----------
    runs : hbrake.analysis.sensitivity.study.Runs

    Returns
    -------
    dict
        Vehicle and machine constants (``conv_*``), SOC at t = 0 and at the brake command,
        the supply cut as a vehicle speed, omega_x and the smallest omega_e while braking with
        and without the guard, and the inverter-limit numbers (``inv_*``,
        :func:`inverter_values`).
    """
    veh, m50 = thesis_table_i(), thesis_table_ii()
    regen = scenarios.resolve("regen")
    out: dict[str, float] = {
        "conv_V_EPS": V_EPS,
        "conv_rho": veh.rho,
        "conv_s_x": veh.s_x,
        "conv_r_w": veh.r_w,
        "conv_r_eff": veh.r_eff,
        "conv_eta_dr": veh.eta_dr,
        "conv_K_ALIGN": K_ALIGN,
        "conv_T_b_main": m50.T_b,
        "conv_I_b_main": m50.I_b,
        "conv_T_max_pu": regen["foc.T_max"] / m50.T_b,
        "conv_T_max": regen["foc.T_max"],
    }
    res = {s: runs.result(s) for s in scenarios.SCENARIOS}
    for s, r in res.items():
        out[f"conv_{s}_soc0"] = r.parameters["plug.soc0" if s == "plug" else "foc.soc0"]
        out[f"conv_{s}_soc_brake"] = r.metrics["soc_start_pct"]
        out[f"conv_{s}_t_brake"] = r.metrics["t_brake_s"]
    fr = res["regen"].frame
    out["conv_i_ds0"] = float(fr.i_ds_main_A.iloc[0])
    out["conv_t_after"] = res["regen"].parameters["foc.t_after"]
    out["conv_t_end_plug"] = res["plug"].parameters["plug.t_end"]
    tv = thesis.thesis_values().set_index("id")
    out["conv_thesis_soc_regen"] = float(tv.loc["regen_soc_start", "value"])
    out["conv_thesis_soc_plug"] = float(tv.loc["plug_soc_start", "value"])
    out["conv_omega_stop_kmh"] = 3.6 * vehicle_speed(veh, regen["foc.omega_stop"])
    out["conv_w_x"] = omega_x(regen)
    off = runs.result("regen", {GUARD: OFF})
    out["conv_we_min_on"] = float(braking(res["regen"]).omega_e_main_rad_s.min())
    out["conv_we_min_off"] = float(braking(off).omega_e_main_rad_s.min())
    out.update(inverter_values(res["regen"]))
    return out


def inverter_values(result: scenarios.Result) -> dict[str, float]:
    """The voltage demand of a FOC run against an SVPWM inverter's ``V_batt/sqrt(3)``.

    Parameters
    ----------
    result : hbrake.scenarios.Result
        A FOC run (columns ``v_qs_main_V``, ``v_ds_main_V``, ``v_batt_V``).

    Returns
    -------
    dict
        ``inv_*``: the largest ``|v_dq|`` with its time, speed, battery voltage, limit and
        ratio; the first time and speed over the limit; the largest ratio after the brake
        command; the pack's nominal voltage and its SVPWM limit; Table II's peak phase
        voltage; sqrt(3), 1/sqrt(3) and the auxiliary pack's voltage per main-pack volt.
    """
    fr = result.frame
    v_dq = np.hypot(fr.v_qs_main_V, fr.v_ds_main_V)
    v_lim = fr.v_batt_V / math.sqrt(3.0)
    ratio = v_dq / v_lim
    k = int(np.nanargmax(v_dq.to_numpy()))
    over = fr[ratio > 1.0]
    t_b = result.metrics["t_brake_s"]
    V_nom = thesis_pack_main().V_nom
    return {
        "inv_vdq_max": float(v_dq.iloc[k]),
        "inv_t_max": float(fr.time_s.iloc[k]),
        "inv_w_max": float(fr.omega_m_rad_s.iloc[k]),
        "inv_vbatt_at_max": float(fr.v_batt_V.iloc[k]),
        "inv_lim_at_max": float(v_lim.iloc[k]),
        "inv_ratio_at_max": float(ratio.iloc[k]),
        "inv_t_over_first": float(over.time_s.iloc[0]),
        "inv_w_over_first": float(over.omega_m_rad_s.iloc[0]),
        "inv_ratio_max_braking": float(np.nanmax(ratio[fr.time_s > t_b])),
        "inv_V_nom": V_nom,
        "inv_V_nom_svpwm": V_nom / math.sqrt(3.0),
        "inv_V_phase_peak": thesis_table_ii().V_phase_peak,
        "inv_sqrt3": math.sqrt(3.0),
        "inv_inv_sqrt3": 1.0 / math.sqrt(3.0),
        "inv_aux_step": thesis_pack_aux().V_nom / V_nom,
    }


# --- what the large effects mean -----------------------------------------------------------


def thesis_value(i: str) -> float:
    """The thesis's value ``i`` (an id of ``thesis.thesis_values()``)."""
    return float(thesis.thesis_values().set_index("id").loc[i, "value"])


LATE = 0.1
"""A late engagement of the auxiliary motor (fraction of the brake speed)."""


def finding_values(runs: Runs) -> dict[str, float]:
    """The extra numbers the paragraphs on the large effects quote, keyed by glue name.

    Parameters
    ----------
    runs : hbrake.analysis.sensitivity.study.Runs

    Returns
    -------
    dict
        ``sens_*``: the command's own time at the low deceleration and the lag of
        regeneration behind it, the hybrid's gain in several settings, the late engagement,
        the auxiliary losses without the external resistance, the regenerative tail below
        ``foc.omega_stop`` and the energies without the guard; ``<s>_*_kJ``: energies of the
        printed coupling and of the default runs.
    """
    d = defaults(runs)
    val = lambda s, metric, name, tag: value(runs, s, metric, name, tag)  # noqa: E731
    out: dict[str, float] = {}
    fr = runs.result("regen").frame
    w_brake = float(np.interp(d["regen"]["t_brake_s"], fr.time_s, fr.omega_m_rad_s))
    t_cmd_low = w_brake / scenarios.entries("regen")["foc.decel_cmd"].low
    out["sens_w_brake"] = w_brake
    out["sens_t_cmd_low"] = t_cmd_low
    out["sens_regen_lag_low"] = val("regen", DUR, "foc.decel_cmd", "low") - t_cmd_low
    for tag in ("default", "low", "high"):
        dd = {s: d[s][DUR] if tag == "default" else val(s, DUR, "foc.decel_cmd", tag) for s in FOC}
        out[f"sens_gain_decel_{tag}"] = dd["regen"] - dd["hybrid"]
    for s in scenarios.SCENARIOS:
        m, _ = runs.metrics(s, {"plug.coupling" if s == "plug" else "foc.coupling": "thesis"})
        assert m is not None
        out[f"{s}_mismatch_thesis_kJ"] = -m["energy_coupling_mismatch_braking_j"] / 1e3
        out[f"{s}_ebatt_thesis_kJ"] = m["energy_to_battery_j"] / 1e3
        out[f"{s}_ekin_kJ"] = d[s]["energy_kinetic_at_brake_j"] / 1e3
        out[f"{s}_ebatt_default_kJ"] = d[s]["energy_to_battery_j"] / 1e3
    out["sens_flux_high_rise_pct_of_thesis"] = (
        100.0 * val("regen", "soc_change_pct", "foc.flux_pu", "high") / thesis_value("regen_soc_change")
    )
    m_late, msg = runs.metrics("hybrid", {"hybrid.engage_fraction": LATE})
    if m_late is None:
        raise RuntimeError(msg)
    never = val("hybrid", DUR, "hybrid.engage_fraction", "low")
    out["sens_late_frac_pct"] = 100.0 * LATE
    out["sens_late_dur"] = m_late[DUR]
    out["sens_late_T"] = m_late["torque_peak_braking_nm"]
    out["sens_late_gain"] = never - m_late[DUR]
    out["sens_full_gain"] = never - d["hybrid"][DUR]
    out["sens_late_pct"] = 100.0 * (never - m_late[DUR]) / (never - d["hybrid"][DUR])
    out["sens_rext0_loss_aux_kJ"] = val("hybrid", "energy_loss_aux_j", "hybrid.R_ext_referred", "low") / 1e3
    out["sens_loss_aux_default_kJ"] = d["hybrid"]["energy_loss_aux_j"] / 1e3
    for s in FOC:
        d0 = d[s][DUR]
        out[f"sens_{s}_tail_10_1"] = d0 - val(s, DUR, "foc.omega_stop", "high")
        out[f"sens_{s}_tail_1_01"] = val(s, DUR, "foc.omega_stop", "low") - d0
    for tag in ("low", "high"):
        out[f"sens_gain_stop_{tag}"] = val("regen", DUR, "foc.omega_stop", tag) - val(
            "hybrid", DUR, "foc.omega_stop", tag
        )
    out["sens_gain_default"] = d["regen"][DUR] - d["hybrid"][DUR]
    off = {s: runs.metrics(s, {GUARD: OFF})[0] for s in FOC}
    for s in FOC:
        out[f"sens_{s}_ebatt_off_kJ"] = off[s]["energy_to_battery_j"] / 1e3  # type: ignore[index]
    out["sens_gain_off"] = off["regen"][DUR] - off["hybrid"][DUR]  # type: ignore[index]
    return out


# --- the foc.decel_cmd scan ----------------------------------------------------------------


def t_through(result: scenarios.Result, w: float) -> float:
    """The instant a run's shaft speed falls through ``w`` (mechanical rad/s) after the brake.

    Parameters
    ----------
    result : hbrake.scenarios.Result
    w : float

    Returns
    -------
    float
        Linearly interpolated between the two samples around the crossing (s).
    """
    b = braking(result)
    i = int(np.flatnonzero(b.omega_m_rad_s.to_numpy() <= w)[0])
    seg = b.iloc[i - 1 : i + 1]
    return float(np.interp(w, seg.omega_m_rad_s[::-1], seg.time_s[::-1]))


def decel_scan(
    runs: Runs, w_x: float, decels: Sequence[float] = DECELS, guards: Sequence[str] = GUARDS
) -> pd.DataFrame:
    """Run the FOC scenarios over ``foc.decel_cmd`` with and without the guard.

    Parameters
    ----------
    runs : hbrake.analysis.sensitivity.study.Runs
    w_x : float
        Speed (mechanical rad/s) whose crossing time is recorded (:func:`omega_x`).
    decels : sequence of float
        Commanded decelerations (rad/s²).
    guards : sequence of str
        Settings of ``foc.regen_bound``.

    Returns
    -------
    pandas.DataFrame
        A row per guard, deceleration and scenario: braking duration, time through ``w_x``,
        peak torque, SOC change, energy to the battery, machine losses and kinetic energy at
        the brake (kJ).
    """
    runs.prefetch([(s, {"foc.decel_cmd": a, GUARD: g}) for g in guards for a in decels for s in FOC])
    rows = []
    for g in guards:
        for a in decels:
            for s in FOC:
                ov = {"foc.decel_cmd": a, GUARD: g}
                r = runs.result(s, ov)
                m = r.metrics
                rows.append(
                    {
                        "guard": g,
                        "decel_cmd": a,
                        "scenario": s,
                        "braking_duration_s": m["braking_duration_s"],
                        "t_x_s": t_through(r, w_x),
                        "torque_peak_braking_nm": m["torque_peak_braking_nm"],
                        "soc_change_pct": m["soc_change_pct"],
                        "energy_to_battery_kJ": m["energy_to_battery_j"] / 1e3,
                        "loss_main_kJ": m["energy_loss_main_j"] / 1e3,
                        "loss_aux_kJ": m["energy_loss_aux_j"] / 1e3,
                        "kinetic_at_brake_kJ": m["energy_kinetic_at_brake_j"] / 1e3,
                    }
                )
    return pd.DataFrame(rows)


def scan_wide(scan: pd.DataFrame) -> dict[str, pd.DataFrame]:
    """``{guard: table}`` indexed by deceleration, columns (quantity, scenario)."""
    return {
        str(g): scan[scan.guard == g].pivot(index="decel_cmd", columns="scenario")
        for g in dict.fromkeys(scan.guard)
    }


def hybrid_gain(scan: pd.DataFrame, column: str = DUR) -> dict[str, pd.Series]:
    """``{guard: regen - hybrid}`` of ``column`` per deceleration (``t_x_s``: above omega_x)."""
    return {g: w[column]["regen"] - w[column]["hybrid"] for g, w in scan_wide(scan).items()}


def scan_table(scan: pd.DataFrame) -> pd.DataFrame:
    """The scan as a table of text (4 decimals), indexed by (guard, deceleration)."""
    wide, shorter, shorter_x = scan_wide(scan), hybrid_gain(scan), hybrid_gain(scan, "t_x_s")
    table = pd.concat(
        {
            g: pd.DataFrame(
                {
                    "regen duration (s)": w["braking_duration_s"]["regen"],
                    "hybrid duration (s)": w["braking_duration_s"]["hybrid"],
                    "hybrid shorter by (s)": shorter[g],
                    "hybrid shorter above ω_x (s)": shorter_x[g],
                    "regen SOC change (%)": w["soc_change_pct"]["regen"],
                    "hybrid SOC change (%)": w["soc_change_pct"]["hybrid"],
                    "regen energy to battery (kJ)": w["energy_to_battery_kJ"]["regen"],
                    "hybrid energy to battery (kJ)": w["energy_to_battery_kJ"]["hybrid"],
                    "regen main-machine loss (kJ)": w["loss_main_kJ"]["regen"],
                    "hybrid main-machine loss (kJ)": w["loss_main_kJ"]["hybrid"],
                    "hybrid aux-machine loss (kJ)": w["loss_aux_kJ"]["hybrid"],
                }
            )
            for g, w in wide.items()
        },
        names=[GUARD, "foc.decel_cmd (rad/s²)"],
    )
    return table.map(lambda v: text(v, SPAN, "decel_table"))


def torque_limited_deceleration(result: scenarios.Result) -> tuple[float, float, float]:
    """The main motor's own deceleration while its torque sits at the controller's limit.

    Parameters
    ----------
    result : hbrake.scenarios.Result
        A FOC run; the limit is ``min(T_max, P_max/omega_m)``.

    Returns
    -------
    a : float
        Mean deceleration over the samples at the limit (rad/s²).
    w_from, w_to : float
        Speeds at the first and last sample at the limit (rad/s).
    """
    b = braking(result)
    p = result.parameters
    limit = np.minimum(p["foc.T_max"], p["foc.P_max"] / b.omega_m_rad_s.clip(lower=1e-9))
    at = b[b.T_e_main_Nm <= -0.999 * limit]
    w0, w1 = float(at.omega_m_rad_s.iloc[0]), float(at.omega_m_rad_s.iloc[-1])
    return (w0 - w1) / float(at.time_s.iloc[-1] - at.time_s.iloc[0]), w0, w1


def zero_crossing(xs: Sequence[float], e: pd.Series) -> float:
    """The one ``x`` where ``e`` changes sign from positive, linearly interpolated.

    Parameters
    ----------
    xs : sequence of float
        Abscissae of ``e`` (ascending).
    e : pandas.Series
        Values at ``xs``; positive at ``xs[0]``, exactly one sign change.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        If ``e`` does not start positive or changes sign other than once.
    """
    k_all = np.flatnonzero(np.diff(np.sign(e.to_numpy())) != 0)
    if len(k_all) != 1 or not e.iloc[0] > 0.0:
        raise ValueError("expected one sign change from positive")
    k = int(k_all[0])
    a0, a1, e0, e1 = xs[k], xs[k + 1], float(e.iloc[k]), float(e.iloc[k + 1])
    return a0 + (a1 - a0) * e0 / (e0 - e1)


def decel_values(runs: Runs, scan: pd.DataFrame, decels: Sequence[float] = DECELS) -> dict[str, float]:
    """The numbers the prose on the ``foc.decel_cmd`` scan quotes, keyed by glue name (``dec_*``).

    Parameters
    ----------
    runs : hbrake.analysis.sensitivity.study.Runs
    scan : pandas.DataFrame
        From :func:`decel_scan` over ``decels``.
    decels : sequence of float

    Returns
    -------
    dict
    """
    wide, shorter, shorter_x = scan_wide(scan), hybrid_gain(scan), hybrid_gain(scan, "t_x_s")
    a_main, w_from, w_to = torque_limited_deceleration(runs.result("regen"))
    follow = [a for a in decels if a < a_main]
    out: dict[str, float] = {
        "dec_a_main": a_main,
        "dec_at_w_from": w_from,
        "dec_at_w_to": w_to,
        "dec_follow_max": max(follow),
        "dec_on_shorter_min": float(shorter[ON].min()),
        "dec_on_shorter_max": float(shorter[ON].max()),
        "dec_on_x_ms": 1e3 * float(shorter_x[ON].loc[follow].abs().max()),
        "dec_off_follow_ms": 1e3 * float(shorter[OFF].loc[follow].abs().max()),
    }
    for g, w in wide.items():
        tag = "on" if g == ON else "off"  # glue names: with the omega_e >= 0 bound, without
        out[f"dec_a_zero_energy_{tag}"] = zero_crossing(decels, w["energy_to_battery_kJ"]["regen"])
    on = scan[scan.guard == ON]
    for a in (decels[0], 150.0):
        t = f"{N(a):.0f}"
        for s in FOC:
            row = on[(on.decel_cmd == a) & (on.scenario == s)].iloc[0]
            out[f"dec_{s}_{t}_dur"] = row.braking_duration_s
            out[f"dec_{s}_{t}_ebatt"] = row.energy_to_battery_kJ
            out[f"dec_{s}_{t}_loss_main"] = row.loss_main_kJ
            out[f"dec_{s}_{t}_loss_aux"] = row.loss_aux_kJ
            out[f"dec_{s}_{t}_ekin"] = row.kinetic_at_brake_kJ
            out[f"dec_{s}_{t}_dsoc"] = row.soc_change_pct
        out[f"dec_shorter_{t}"] = float(shorter[ON].loc[a])
        out[f"dec_shorter_{t}_pct"] = (
            100.0 * shorter[ON].loc[a] / wide[ON]["braking_duration_s"]["regen"].loc[a]
        )
    out["dec_shorter_off_150"] = float(shorter[OFF].loc[150.0])
    out["dec_shorter_x_150"] = float(shorter_x[ON].loc[150.0])
    out["dec_regen_off_150_eloss"] = -float(wide[OFF]["energy_to_battery_kJ"]["regen"].loc[150.0])
    out["dec_hyb_loss_aux_min"] = float(wide[ON]["loss_aux_kJ"]["hybrid"].min())
    out["dec_hyb_loss_aux_max"] = float(wide[ON]["loss_aux_kJ"]["hybrid"].max())
    out["dec_a_low"] = decels[0]
    out["dec_regen_150_eloss"] = -float(wide[ON]["energy_to_battery_kJ"]["regen"].loc[150.0])
    out["dec_regen_dsoc_pct_of_thesis"] = (
        100.0 * wide[ON]["soc_change_pct"]["regen"].max() / thesis_value("regen_soc_change")
    )
    return out


ENVELOPE_METRICS = {
    "torque_peak_braking_nm": "peak braking torque",
    "i_s_peak_braking_a": "peak stator current",
    "i_batt_peak_discharge_a": "peak battery current",
    "braking_duration_s": "braking time",
}
"""What the envelope over an input reports (metric -> short label): peak torque, peak stator
current, peak battery current and the braking time."""


def envelope(
    scenario: str, key: str, values, overrides: dict | None = None
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Results over the values of one input, and their envelope.

    Parameters
    ----------
    scenario : str
        ``plug``, ``regen`` or ``hybrid``.
    key : str
        The input varied (``SECTION.KEY``), e.g. ``plug.switch_angle_deg``.
    values : iterable of float
        Its values.
    overrides : dict, optional
        Other inputs (``SECTION.KEY -> text``).

    Returns
    -------
    tuple of pandas.DataFrame
        One row per value (the input and :data:`ENVELOPE_METRICS`; NaN where the run failed
        for a physical reason, its cause in ``table.attrs["failed"]``, value → message), and
        the envelope over the runs that completed: for each metric the ``worst`` (largest
        magnitude), ``best`` (smallest), the ``default`` (the input at its register value, or
        as ``overrides`` set it; NaN where that run failed, its cause in
        ``table.attrs["default_failed"]``, else ``None``) and the input values where worst and
        best occur.

    Raises
    ------
    hbrake.errors.SimulationError
        Where no value's run completed (the first value's cause).
    """
    base = dict(overrides or {})
    rows, failed = [], {}
    for x in values:
        try:
            m = scenarios.run(scenario, {**base, key: repr(float(x))}).metrics
        except SimulationError as exc:
            failed[float(x)] = str(exc)
            m = dict.fromkeys(ENVELOPE_METRICS, math.nan)
        rows.append({key: float(x), **{n: m[n] for n in ENVELOPE_METRICS}})
    if failed and len(failed) == len(rows):
        x, cause = next(iter(failed.items()))
        raise SimulationError(f"{key} = {x:g}: {cause}")
    table = pd.DataFrame(rows)
    table.attrs["failed"] = failed
    try:
        default = scenarios.run(scenario, base).metrics
        table.attrs["default_failed"] = None
    except SimulationError as exc:  # the envelope stands; its default column is NaN
        default = dict.fromkeys(ENVELOPE_METRICS, math.nan)
        table.attrs["default_failed"] = str(exc)
    summary = []
    for n in ENVELOPE_METRICS:
        size = table[n].abs()
        summary.append(
            {
                "metric": n,
                "worst": table[n][size.idxmax()],
                f"worst at {key}": table[key][size.idxmax()],
                "best": table[n][size.idxmin()],
                f"best at {key}": table[key][size.idxmin()],
                "default": default[n],
            }
        )
    return table, pd.DataFrame(summary).set_index("metric")
