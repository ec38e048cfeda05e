"""The three braking scenarios (thesis §3.2, §3.3, §4) and their results.

``run(name, overrides)`` resolves the scenario's inputs (thesis-stated inputs and the
assumption register, overridable as ``SECTION.KEY``), builds the drive, integrates it
segment by segment (the brake command, the command's kinks, the auxiliary motor's
engagement and the supply cut at standstill are segment boundaries or solver events,
never thresholds on samples), and returns a :class:`Result`.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.optimize import brentq

from hbrake import assumptions
from hbrake._validate import ParameterError
from hbrake.battery import BatteryModel, it_from_soc, thesis_pack_aux, thesis_pack_main
from hbrake.control import CurrentRegulatorGains, SpeedController, i_ds_command
from hbrake.drive import (IDX, N_STATES, DriveSystem, FocDrive, Mode, PlugDrive, Segment,
                          SimulationError, SpeedCommand, integrate)
from hbrake.machine import DqModel, thesis_table_ii, thesis_table_iii
from hbrake.vehicle import kinetic_energy, thesis_table_i, vehicle_speed

SCENARIOS = ("plug", "regen", "hybrid")
SECTIONS = {"plug": ("plug", "machine_aux"),
            "regen": ("foc", "machine_main"),
            "hybrid": ("foc", "hybrid", "machine_main", "machine_aux")}
FIELD_AT_REST = 0.01
"""|omega_e| (rad/s) below which the field counts as standing still (slip undefined)."""
T_LIMIT = 60.0
"""Longest braking simulated (s); a drive that has not stopped by then is an error."""
DT_OUT = {"plug": (1e-4, 1e-4), "regen": (2e-3, 1e-3), "hybrid": (2e-3, 5e-4)}
"""Spacing of the uniform output grid (s) before and after the brake command: at least 30
samples per period of the fastest oscillation seen (the plugged machine's 60 Hz stator
transient in hybrid; 120 Hz and more in plug)."""


def entries(scenario: str) -> dict:
    """Every input of ``scenario`` that ``--set`` can override, keyed ``SECTION.KEY``."""
    if scenario not in SCENARIOS:
        raise ParameterError(f"unknown scenario {scenario!r}: allowed {', '.join(SCENARIOS)}")
    out = {}
    for source in (assumptions.thesis_inputs(), assumptions.register()):
        out.update({k: e for k, e in source.items() if e.section in SECTIONS[scenario]})
    return dict(sorted(out.items()))


def resolve(scenario: str, overrides: dict | None = None) -> dict:
    """Values of every input, with ``overrides`` (``{"SECTION.KEY": value}``) checked and applied."""
    ent = entries(scenario)
    values = {k: e.value for k, e in ent.items()}
    for key, text in (overrides or {}).items():
        if key not in ent:
            raise ParameterError(f"unknown parameter {key!r} for scenario {scenario} "
                                 f"(allowed: {', '.join(ent)})")
        values[key] = ent[key].parse(text)
    return values


@dataclass
class Result:
    """Outcome of one scenario: time series, the inputs used, metrics."""

    scenario: str
    frame: pd.DataFrame
    """Time series; column names carry their units."""
    parameters: dict
    """Resolved inputs, ``SECTION.KEY -> value``."""
    metrics: dict
    """Scalar results (see :func:`metrics`)."""

    def to_json(self) -> str:
        """The metrics as one JSON object (NaN becomes null)."""
        clean = {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                 for k, v in self.metrics.items()}
        return json.dumps(clean, sort_keys=True)


# --- building the drives ------------------------------------------------------------

def _aux_machine(v: dict, R_ext: float):
    return dataclasses.replace(thesis_table_iii(), J=v["machine_aux.J"]).with_external_rotor_resistance(R_ext)


def _foc_drive(v: dict, J_total: float):
    m = dataclasses.replace(thesis_table_ii(), J=v["machine_main.J"])
    lam_rated = m.L_m / m.L_s * m.V_phase_peak / m.omega_b
    return FocDrive(
        machine=m,
        speed=SpeedController.from_bandwidth(J_total, v["foc.speed_bandwidth"],
                                             v["foc.T_max"], v["foc.P_max"]),
        regulator=CurrentRegulatorGains.from_pole_placement(m.L_T, v["foc.f_1"]),
        lambda_dr_star=v["foc.flux_pu"] * lam_rated,
        command=SpeedCommand(v["foc.omega_m_cmd"], v["foc.t_ramp"], v["foc.t_brake"],
                             v["foc.decel_cmd"]),
        omega_e_guard=v["foc.omega_e_guard"] == "on")


def build(scenario: str, v: dict) -> DriveSystem:
    """The :class:`DriveSystem` of ``scenario`` for resolved inputs ``v``."""
    if scenario == "plug":
        m = _aux_machine(v, 0.0)  # R_ext is switched in at the brake command (_simulate)
        return DriveSystem(battery_1=thesis_pack_aux(),
                           aux=PlugDrive(m, v["plug.voltage_ratio"], 1.0),
                           load_torque=v["plug.load_pu"] * m.T_b, coupling=v["plug.coupling"],
                           vehicle=None)
    veh = thesis_table_i()
    J_main = v["machine_main.J"]
    if scenario == "regen":
        return DriveSystem(battery_1=thesis_pack_main(), main=_foc_drive(v, J_main + veh.J_shaft),
                           vehicle=veh, coupling=v["foc.coupling"])
    aux_m = _aux_machine(v, v["hybrid.R_ext"] * v["hybrid.R_ext_referred"])
    main = _foc_drive(v, J_main + aux_m.J + veh.J_shaft)
    pack_main, pack_aux = thesis_pack_main(), thesis_pack_aux()
    separate = v["hybrid.aux_supply"] == "pack"
    aux = PlugDrive(aux_m, v["hybrid.voltage_ratio"],
                    1.0 if separate else pack_aux.V_nom / pack_main.V_nom, separate)
    return DriveSystem(battery_1=pack_main, main=main, aux=aux,
                       battery_2=pack_aux if separate else None, vehicle=veh,
                       coupling=v["foc.coupling"])


# --- initial states ---------------------------------------------------------------

def plug_initial_state(sys: DriveSystem, soc0: float) -> np.ndarray:
    """Loaded steady state of the plug scenario: T_e = T_L at omega_e = +omega_b.

    The battery current is settled (i* = i); the fixed point between the battery voltage
    and the machine's current converges in a few iterations (contraction: R i << V).
    """
    p = sys.aux.machine
    m = DqModel(p)
    b = BatteryModel(sys.battery_1)
    it = it_from_soc(sys.battery_1, soc0)
    k = sys.aux.voltage_ratio * sys.aux.supply_ratio
    w_b = p.omega_b

    def torque_at(w_r, v_qs):
        F = m.steady_state(v_qs, 0.0, w_b, w_r)
        i = m.currents(*F)
        return m.torque(F[0], F[1], i[0], i[1]), F, i

    V = sys.battery_1.V_nom
    for _ in range(100):
        v_qs = k * V

        def f(w, v_qs=v_qs):
            return torque_at(w, v_qs)[0] - sys.load_torque

        # Motoring branch between synchronous speed and the pull-out slip (s <= 0.5 here).
        if f(0.5 * w_b) < 0.0:
            raise SimulationError(
                f"at t = 0 s: no loaded steady state: the machine cannot carry "
                f"{sys.load_torque:.6g} N m at v_qs = {v_qs:.6g} V (battery {V:.6g} V)")
        w_r = brentq(f, 0.5 * w_b, w_b, xtol=1e-13)
        _, F, i = torque_at(w_r, v_qs)
        i_new = 1.5 * k * i[0] if sys.coupling == "power" else i[0]
        V_new = b.voltage(i_new, i_new, it)
        if abs(V_new - V) < 1e-12 * V:
            break
        V = V_new
    else:
        raise SimulationError("plug initial steady state did not converge")
    y = np.zeros(N_STATES)
    y[4:8] = F
    y[IDX["omega_r"]] = w_r
    y[IDX["i_star_1"]], y[IDX["it_1"]] = i_new, it
    return y


def foc_initial_state(sys: DriveSystem, soc0: float) -> np.ndarray:
    """Standstill with the rotor flux established (i_ds = i_ds*, i_qs = 0)."""
    d = sys.main
    p = d.machine
    i_ds = i_ds_command(d.lambda_dr_star, p.L_m)
    y = np.zeros(N_STATES)
    y[IDX["F_ds_m"]] = (p.X_ls + p.X_m) * i_ds
    y[IDX["F_dr_m"]] = p.X_m * i_ds
    # Integrator holding v_ds = R_s i_ds in steady state (v = K_r x / tau_r).
    y[IDX["x_d"]] = p.R_s * i_ds * d.regulator.tau_r / d.regulator.K_r
    P = 1.5 * p.R_s * i_ds ** 2
    y[IDX["i_star_1"]] = P / sys.battery_1.V_nom
    y[IDX["it_1"]] = it_from_soc(sys.battery_1, soc0)
    if sys.battery_2 is not None:
        y[IDX["it_2"]] = it_from_soc(sys.battery_2, soc0)
    return y


# --- integration plan ---------------------------------------------------------------

def _speed_falls_through(omega_r_level: float):
    """Terminal event: the rotor (electrical) speed falls through ``omega_r_level``."""
    def event(t, y):
        return y[IDX["omega_r"]] - omega_r_level

    event.terminal, event.direction = True, -1
    return event


def _simulate(scenario: str, sys: DriveSystem, v: dict, rtol: float):
    """Integrate to standstill; returns (segments, t_brake, t_stop, counter)."""
    counter = {"rhs": 0}
    if scenario == "plug":
        t_brake = v["plug.t_brake"]
        y = plug_initial_state(sys, v["plug.soc0"] / 100.0)
        w_b = sys.aux.machine.omega_b
        s1 = integrate(sys, Mode(True, w_b, counter), y, 0.0, t_brake, rtol=rtol)
        # The external rotor resistance is inserted with the plugging (flux linkages, the
        # states, are continuous through the switch).
        braking = dataclasses.replace(sys, aux=dataclasses.replace(
            sys.aux, machine=sys.aux.machine.with_external_rotor_resistance(v["plug.R_ext"])))
        s2 = integrate(braking, Mode(True, -w_b, counter), s1.sol.y[:, -1], t_brake,
                       t_brake + T_LIMIT, events=[_speed_falls_through(0.0)], rtol=rtol)
        segs = [s1, s2]
    else:
        t_brake = v["foc.t_brake"]
        y = foc_initial_state(sys, v["foc.soc0"] / 100.0)
        cmd = sys.main.command
        bounds = sorted({b for b in cmd.breakpoints if 0.0 < b} | {t_brake})
        bounds.append(t_brake + T_LIMIT)
        aux_on = False
        # "When the speed of the vehicle is nearly zero the supply to the machine is cut off"
        # (§4.3): at foc.omega_stop; a mechanical device holds the vehicle after that.
        stop_event = _speed_falls_through(v["foc.omega_stop"] * sys.pole_pairs)
        frac = v.get("hybrid.engage_fraction", 1.0)
        w_aux = -sys.aux.machine.omega_b if sys.aux is not None else 0.0
        segs, t = [], 0.0
        engage_level = None
        while True:
            t_next = next(b for b in bounds if b > t)
            braking = t >= t_brake
            if braking and sys.aux is not None and not aux_on and engage_level is None:
                w_brake = y[IDX["omega_r"]]
                if frac >= 1.0:
                    aux_on = True
                else:
                    engage_level = frac * w_brake
            events = [stop_event] if braking else []
            if engage_level is not None and not aux_on:
                events.append(_speed_falls_through(engage_level))
            seg = integrate(sys, Mode(aux_on, w_aux, counter), y, t, t_next, events=events,
                            rtol=rtol)
            segs.append(seg)
            y = seg.sol.y[:, -1]
            t = seg.sol.t[-1]
            if seg.sol.status == 1:
                if seg.sol.t_events[0].size:
                    break
                aux_on = True
                continue
            if t >= bounds[-1]:
                raise SimulationError(f"no standstill by t = {t:.6g} s "
                                      f"(omega_r = {y[IDX['omega_r']]:.6g} rad/s)")
    last = segs[-1].sol
    if last.status != 1 or not last.t_events[0].size:
        raise SimulationError(f"no standstill by t = {last.t[-1]:.6g} s "
                              f"(omega_r = {last.y[IDX['omega_r'], -1]:.6g} rad/s)")
    return segs, t_brake, float(last.t_events[0][0]), counter


# --- sampling -------------------------------------------------------------------------

def _sample(sys: DriveSystem, segs: list[Segment], dts: tuple[float, float], t_brake: float):
    """Sample states and outputs on a uniform grid plus each segment's end points."""
    rows_t, rows_y, rows_o, rows_aux = [], [], [], []
    for seg in segs:
        s = seg.sol
        t0, t1 = s.t[0], s.t[-1]
        dt = dts[0] if t1 <= t_brake else dts[1]
        grid = np.arange(math.ceil(t0 / dt) * dt, t1, dt)
        t = np.union1d(grid[(grid > t0) & (grid < t1)], [t0, t1])
        Y = s.sol(t)
        for k, tk in enumerate(t):
            out = {}
            seg.evaluate(float(tk), Y[:, k].tolist(), out)
            rows_t.append(tk)
            rows_y.append(Y[:, k])
            rows_o.append(out)
            rows_aux.append(seg.mode.aux_on)
    return np.array(rows_t), np.array(rows_y), pd.DataFrame(rows_o), np.array(rows_aux)


def _frame(sys: DriveSystem, t, Y, O, aux_on, t_stop, t_after):
    """The result's time series, with the hold after the supply cut appended."""
    pp = sys.pole_pairs
    w_r = Y[:, IDX["omega_r"]]
    w_m = w_r / pp
    veh = sys.vehicle

    def slip(w_e):
        # Not defined while the field stands still (|omega_e| <= FIELD_AT_REST: DC braking
        # on the omega_e >= 0 bound, where omega_e is zero up to the current loop's lag).
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(np.abs(w_e) > FIELD_AT_REST, (w_e - w_r) / w_e, np.nan)

    b1 = sys.battery_1
    df = pd.DataFrame({
        "time_s": t,
        "omega_r_elec_rad_s": w_r,
        "omega_m_rad_s": w_m,
        "omega_cmd_rad_s": O["omega_cmd"].to_numpy() if sys.main is not None else np.nan,
        "vehicle_speed_m_s": (np.array([vehicle_speed(veh, w) for w in w_m])
                              if veh is not None else np.nan),
        "T_e_main_Nm": O["T_e_main"].to_numpy() if sys.main is not None else np.nan,
        "T_e_aux_Nm": O["T_e_aux"].to_numpy() if sys.aux is not None else np.nan,
        "T_e_total_Nm": (O["T_e_main"] + O["T_e_aux"]).to_numpy(),
        "omega_e_main_rad_s": O["omega_e_main"].to_numpy() if sys.main is not None else np.nan,
        "omega_e_aux_rad_s": np.where(aux_on, O["omega_e_aux"], np.nan) if sys.aux is not None else np.nan,
        "v_batt_V": O["v_batt_1"].to_numpy(),
        "i_batt_A": O["i_batt_1"].to_numpy(),
        "p_batt_W": (O["v_batt_1"] * O["i_batt_1"]).to_numpy(),
        "soc_pct": 100.0 * (1.0 - Y[:, IDX["it_1"]] / b1.Q),
        "slip_main": slip(O["omega_e_main"].to_numpy()) if sys.main is not None else np.nan,
        "slip_aux": (np.where(aux_on, slip(O["omega_e_aux"].to_numpy()), np.nan)
                     if sys.aux is not None else np.nan),
        "i_qs_main_A": O["i_qs_main"].to_numpy() if sys.main is not None else np.nan,
        "i_ds_main_A": O["i_ds_main"].to_numpy() if sys.main is not None else np.nan,
        "i_qs_aux_A": O["i_qs_aux"].to_numpy() if sys.aux is not None else np.nan,
        "v_qs_main_V": O["v_qs_main"].to_numpy() if sys.main is not None else np.nan,
        "v_ds_main_V": O["v_ds_main"].to_numpy() if sys.main is not None else np.nan,
        "p_in_main_W": O["P_in_main"].to_numpy() if sys.main is not None else np.nan,
        "p_in_aux_W": O["P_in_aux"].to_numpy() if sys.aux is not None else np.nan,
    })
    if sys.battery_2 is not None:
        df["v_batt2_V"] = O["v_batt_2"].to_numpy()
        df["i_batt2_A"] = O["i_batt_2"].to_numpy()
        df["soc2_pct"] = 100.0 * (1.0 - Y[:, IDX["it_2"]] / sys.battery_2.Q)
    if t_after > 0.0:
        df = pd.concat([df, _hold(sys, Y[-1], t_stop, t_after, df.columns)], ignore_index=True)
    return df


def _hold(sys: DriveSystem, y_stop, t_stop: float, t_after: float, columns):
    """After the supply cut: standstill, no current; the batteries' i* relaxes."""
    t = np.linspace(t_stop, t_stop + t_after, 51)[1:]
    df = pd.DataFrame(0.0, index=range(t.size), columns=columns)
    df["time_s"] = t
    for col in ("omega_cmd_rad_s", "omega_e_main_rad_s", "omega_e_aux_rad_s", "slip_main",
                "slip_aux", "v_qs_main_V", "v_ds_main_V"):
        df[col] = np.nan
    for n, (bp, vcol, icol, scol) in enumerate(((sys.battery_1, "v_batt_V", "i_batt_A", "soc_pct"),
                                                (sys.battery_2, "v_batt2_V", "i_batt2_A", "soc2_pct"))):
        if bp is None:
            continue
        b = BatteryModel(bp)
        i_star0, it = y_stop[IDX[f"i_star_{n + 1}"]], y_stop[IDX[f"it_{n + 1}"]]
        i_star = i_star0 * np.exp(-(t - t_stop) / bp.tau)
        df[vcol] = [b.voltage(0.0, s, it) for s in i_star]
        df[icol] = 0.0
        df[scol] = 100.0 * (1.0 - it / bp.Q)
    if sys.main is None:
        for col in ("T_e_main_Nm", "i_qs_main_A", "i_ds_main_A", "p_in_main_W"):
            df[col] = np.nan
    if sys.aux is None:
        for col in ("T_e_aux_Nm", "i_qs_aux_A", "p_in_aux_W"):
            df[col] = np.nan
    if sys.vehicle is None:
        df["vehicle_speed_m_s"] = np.nan
    return df


# --- metrics ----------------------------------------------------------------------

def _state_at(segs: list[Segment], t: float) -> np.ndarray:
    """State at ``t`` from the last segment whose span contains it (left limit at a switch)."""
    for seg in segs:
        if seg.sol.t[0] <= t <= seg.sol.t[-1]:
            return seg.sol.sol(t) if t < seg.sol.t[-1] else seg.sol.y[:, -1]
    raise ValueError(f"t = {t} outside the simulation")


def _energies(sys: DriveSystem, y) -> dict:
    """Stored energies (J) of a state: kinetic, magnetic of each machine."""
    w_m = y[IDX["omega_r"]] / sys.pole_pairs
    if sys.vehicle is not None:
        ke = kinetic_energy(sys.vehicle, sys.J_motors, w_m)
    else:
        ke = 0.5 * sys.J_motors * w_m * w_m
    mag_m = DqModel(sys.main.machine).magnetic_energy(*y[0:4]) if sys.main else 0.0
    mag_a = DqModel(sys.aux.machine).magnetic_energy(*y[4:8]) if sys.aux else 0.0
    return {"kinetic": ke, "mag_main": mag_m, "mag_aux": mag_a}


def ledger(sys: DriveSystem, y0, y1) -> dict:
    """Energy ledger between two states (J) and its relative residual.

    Machine side: input energy = Δ kinetic + Δ magnetic + copper losses + drive-line loss
    + load work. Converter side (``power`` coupling): battery terminal energy = machine
    input energy. The residual is the larger imbalance over the sum of the magnitudes of
    the terms.
    """
    e0, e1 = _energies(sys, y0), _energies(sys, y1)
    d = {n: y1[IDX[n]] - y0[IDX[n]] for n in ("E_in_m", "E_in_a", "E_cu_m", "E_cu_a", "E_dl",
                                               "E_load", "E_batt_1", "E_batt_2")}
    source = d["E_in_m"] + d["E_in_a"]
    terms = [e1[k] - e0[k] for k in e0] + [d[k] for k in ("E_cu_m", "E_cu_a", "E_dl", "E_load")]
    r_machine = source - sum(terms)
    battery = d["E_batt_1"] + d["E_batt_2"]
    r_conv = battery - source if sys.coupling == "power" else 0.0
    scale = abs(d["E_in_m"]) + abs(d["E_in_a"]) + sum(abs(x) for x in terms)
    return {"battery_terminal_j": battery, "machine_input_j": source,
            "coupling_mismatch_j": battery - source,
            "residual": max(abs(r_machine), abs(r_conv)) / scale}


def metrics(scenario: str, sys: DriveSystem, segs, df: pd.DataFrame, t_brake: float,
            t_stop: float, counter: dict) -> dict:
    """Scalar results of a run (names are the JSON keys; units in the suffix)."""
    y0 = segs[0].sol.y[:, 0]
    yb = _state_at(segs, t_brake)
    ys = segs[-1].sol.y[:, -1]
    brk = df[(df.time_s >= t_brake) & (df.time_s <= t_stop)]
    before = df[df.time_s < t_brake]
    eb, es = _energies(sys, yb), _energies(sys, ys)
    led = ledger(sys, y0, ys)
    E_batt = lambda y: y[IDX["E_batt_1"]] + y[IDX["E_batt_2"]]
    braking_machine = "aux" if scenario == "plug" else "main"
    bm = sys.aux.machine if scenario == "plug" else sys.main.machine
    i_dis = float(max(brk.i_batt_A.max(), 0.0))
    out = {
        "t_brake_s": t_brake,
        "t_stop_s": t_stop,
        "braking_duration_s": t_stop - t_brake,
        # Shaft angle turned while braking, through the drive line (Table I for the plug
        # scenario, which has no vehicle: the distance the vehicle would cover).
        "stopping_distance_m": vehicle_speed(sys.vehicle or thesis_table_i(),
                                             ys[IDX["theta_m"]] - yb[IDX["theta_m"]]),
        "torque_peak_braking_nm": float(brk.T_e_total_Nm.min()),
        "torque_peak_braking_main_nm": float(brk.T_e_main_Nm.min()) if sys.main else math.nan,
        "torque_peak_braking_aux_nm": float(brk.T_e_aux_Nm.min()) if sys.aux else math.nan,
        "i_batt_peak_charge_a": float(min(brk.i_batt_A.min(), 0.0)),
        "i_batt_peak_discharge_a": i_dis,
        "i_rated_ratio": i_dis / bm.I_b,
        "p_batt_peak_charge_w": float(min(brk.p_batt_W.min(), 0.0)),
        "v_batt_min_v": float(df.v_batt_V.min()),
        "v_batt_max_v": float(df.v_batt_V.max()),
        "v_batt_min_braking_v": float(brk.v_batt_V.min()),
        "v_batt_max_braking_v": float(brk.v_batt_V.max()),
        "v_batt_before_brake_v": float(before.v_batt_V.iloc[-1]),
        "v_batt_end_v": float(df.v_batt_V.iloc[-1]),
        "soc_initial_pct": float(df.soc_pct.iloc[0]),
        "soc_start_pct": 100.0 * (1.0 - yb[IDX["it_1"]] / sys.battery_1.Q),
        "soc_end_pct": float(df.soc_pct.iloc[-1]),
        "soc_change_pct": float(df.soc_pct.iloc[-1]) - 100.0 * (1.0 - yb[IDX["it_1"]] / sys.battery_1.Q),
        "slip_initial": float(before[f"slip_{braking_machine}"].iloc[-1]),
        "energy_to_battery_j": -(E_batt(ys) - E_batt(yb)),
        "energy_loss_main_j": ((ys[IDX["E_cu_m"]] - yb[IDX["E_cu_m"]] + es["mag_main"])
                               if sys.main else 0.0),
        "energy_loss_aux_j": ((ys[IDX["E_cu_a"]] - yb[IDX["E_cu_a"]] + es["mag_aux"])
                              if sys.aux else 0.0),
        "energy_kinetic_at_brake_j": eb["kinetic"],
        "energy_drive_line_j": ys[IDX["E_dl"]] - yb[IDX["E_dl"]],
        "energy_load_j": ys[IDX["E_load"]] - yb[IDX["E_load"]],
        "energy_coupling_mismatch_j": led["coupling_mismatch_j"],
        "energy_coupling_mismatch_braking_j": ledger(sys, yb, ys)["coupling_mismatch_j"],
        "ledger_residual": led["residual"],
        "rhs_evaluations": counter["rhs"],
    }
    return {k: (float(v) if not isinstance(v, int) else v) for k, v in out.items()}


def run(scenario: str, overrides: dict | None = None, *, rtol: float = 1e-8) -> Result:
    """Run ``scenario`` (``plug``, ``regen`` or ``hybrid``) with ``overrides`` applied."""
    v = resolve(scenario, overrides)
    sys = build(scenario, v)
    segs, t_brake, t_stop, counter = _simulate(scenario, sys, v, rtol)
    t, Y, O, aux_on = _sample(sys, segs, DT_OUT[scenario], t_brake)
    t_after = v["plug.t_end"] - t_stop if scenario == "plug" else v["foc.t_after"]
    df = _frame(sys, t, Y, O, aux_on, t_stop, max(t_after, 0.0))
    return Result(scenario, df, v, metrics(scenario, sys, segs, df, t_brake, t_stop, counter))
