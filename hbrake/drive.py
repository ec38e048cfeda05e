"""The braking drive: machines, shaft, battery and controls in one ODE (thesis §3.2, §3.3, §4).

One right-hand side serves the three scenarios:

* plug (§3.2): the auxiliary machine alone, voltage-oriented (``v_qs = k_v V_batt``,
  ``v_ds = 0``), constant load torque, frame speed ``+omega_b`` before and ``-omega_b``
  after the brake command;
* regen (§3.3): the main machine under field-oriented control on the vehicle;
* hybrid (§4): both on one shaft, the auxiliary machine plugged once engaged.

The main machine is simulated in the rotor-flux frame: ``omega_e = omega_r + (R_r L_m/L_r)
i_qs / lambda_dr`` written on the states (ideal flux estimation, eqs 3.5–3.6), plus a
first-order term ``K_ALIGN F_qr / F_dr`` that holds ``lambda_qr = 0`` (eq. 3.3) against
integration drift. The auxiliary machine has its own frame at ``±omega_b``; the machines
share only the shaft (``omega_r``, same pole number) and the battery.

Battery coupling (``coupling``): ``power`` — ideal inverters, the battery current is
``sum 3/2 (v_qs i_qs + v_ds i_ds) / V_batt`` (solved with the battery's ``V = V_0 − R i``
as a quadratic); ``thesis`` — ``i = sum i_qs`` as printed (§3.2.1, §3.3.1), the auxiliary
machine's i_qs added as it is, without the step-down ratio (the thesis sums the currents).

The inverter is ideal and has no voltage limit (the thesis bypasses it): the regulator's
|v_dq| is not bounded by the battery voltage.

State vector (fixed layout; unused parts stay zero): see ``IDX``. The last entries
integrate the energy ledger: machine input energies, copper losses, drive-line loss,
load work, battery terminal energies and the shaft angle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from scipy.integrate import solve_ivp

from hbrake.battery import BatteryModel, BatteryParameters
from hbrake.control import (CurrentRegulatorGains, SpeedController, i_ds_command,
                            i_qs_command, regenerative_torque_limit, regulator_voltages)
from hbrake.machine import DqModel, InductionMachineParameters
from hbrake.vehicle import VehicleParameters, shaft_dynamics_with_load

K_ALIGN = 200.0
"""Gain (1/s) pulling lambda_qr of the main machine back to zero (field orientation)."""

NAMES = ("F_qs_m", "F_ds_m", "F_qr_m", "F_dr_m", "F_qs_a", "F_ds_a", "F_qr_a", "F_dr_a",
         "omega_r", "x_w", "x_q", "x_d", "i_star_1", "it_1", "i_star_2", "it_2",
         "E_in_m", "E_in_a", "E_cu_m", "E_cu_a", "E_dl", "E_load", "E_batt_1", "E_batt_2",
         "theta_m")
IDX = {n: k for k, n in enumerate(NAMES)}
N_STATES = len(NAMES)

OUTPUTS = ("T_e_main", "T_e_aux", "omega_e_main", "omega_e_aux", "v_batt_1", "i_batt_1",
           "v_batt_2", "i_batt_2", "i_qs_main", "i_ds_main", "i_qs_aux", "i_ds_aux",
           "v_qs_main", "v_ds_main", "v_qs_aux", "T_star", "omega_cmd", "P_in_main", "P_in_aux")


class SimulationError(RuntimeError):
    """The integration failed; the message says at which time and state."""


@dataclass(frozen=True)
class SpeedCommand:
    """Trapezoidal speed command (mechanical rad/s): ramp up, hold, ramp down at the brake."""

    peak: float
    """Peak command (rad/s)."""
    t_ramp: float
    """Duration of the ramp from 0 to ``peak`` (s)."""
    t_brake: float
    """Brake command time (s)."""
    decel: float
    """Deceleration of the command after ``t_brake`` (rad/s²)."""

    def __call__(self, t: float) -> float:
        if t >= self.t_brake:
            return max(0.0, self.value_at_brake - self.decel * (t - self.t_brake))
        return self.peak * min(t / self.t_ramp, 1.0)

    @cached_property
    def value_at_brake(self) -> float:
        """Command at the brake instant (rad/s)."""
        return self.peak * min(self.t_brake / self.t_ramp, 1.0)

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """Times where the command has a kink (s)."""
        return (min(self.t_ramp, self.t_brake), self.t_brake,
                self.t_brake + self.value_at_brake / self.decel)


@dataclass(frozen=True)
class FocDrive:
    """The main machine with its field-oriented controller."""

    machine: InductionMachineParameters
    speed: SpeedController
    regulator: CurrentRegulatorGains
    lambda_dr_star: float
    """Rotor flux reference (Wb)."""
    command: SpeedCommand
    omega_e_guard: bool = True
    """Limit the braking torque so that omega_e stays >= 0 (§3.3.1)."""


@dataclass(frozen=True)
class PlugDrive:
    """The auxiliary machine under voltage-oriented control (plugging by omega_e -> -omega_e)."""

    machine: InductionMachineParameters
    voltage_ratio: float
    """v_qs = voltage_ratio · supply voltage."""
    supply_ratio: float
    """Supply voltage / battery voltage (the step-down ratio; 1 on its own pack)."""
    separate_pack: bool = False
    """True: fed by battery 2; False: by battery 1 (through the step-down)."""


@dataclass(frozen=True)
class DriveSystem:
    """Everything one simulation needs."""

    battery_1: BatteryParameters
    main: FocDrive | None = None
    aux: PlugDrive | None = None
    battery_2: BatteryParameters | None = None
    vehicle: VehicleParameters | None = None
    load_torque: float = 0.0
    """Constant load torque (N·m) when there is no vehicle (plug scenario)."""
    coupling: str = "power"
    """``power`` or ``thesis``."""

    @property
    def J_motors(self) -> float:
        """Rotor inertias on the shaft (kg·m²)."""
        return sum(d.machine.J for d in (self.main, self.aux) if d is not None)

    @property
    def pole_pairs(self) -> float:
        """P/2 of the machines (they share omega_r, so equal pole numbers)."""
        ps = {d.machine.P for d in (self.main, self.aux) if d is not None}
        if len(ps) != 1:
            raise ValueError("the machines on one shaft must have the same number of poles")
        return ps.pop() / 2.0


@dataclass
class Mode:
    """Switch state of one integration segment."""

    aux_on: bool = False
    aux_omega_e: float = 0.0
    count: dict = field(default_factory=lambda: {"rhs": 0})


def _solve_battery(b: BatteryModel, P: float, c: float, i_star: float, it: float,
                   coupling: str, i_thesis: float):
    """Battery voltage and current for machine power ``P`` (W) plus a current ``c`` (A)
    that scales with the battery voltage (the plugged machine's share)."""
    V_0 = b.voltage(0.0, i_star, it)
    if coupling == "thesis":
        i = i_thesis
    else:
        bq = V_0 - b.R * c
        disc = bq * bq - 4.0 * b.R * P
        if disc < 0.0:
            raise ValueError(f"battery cannot deliver {P:.6g} W (open-circuit {V_0:.6g} V, "
                             f"R = {b.R:g} ohm)")
        i = P / (0.5 * (bq + math.sqrt(disc))) + c
    # V = V_0 - R i exactly (the model is affine in i); check the terminal-voltage limit.
    V = V_0 - b.R * i
    if not 0.0 <= V <= b.V_max:
        b.voltage(i, i_star, it)  # raises BatteryDomainError with the full message
    return V, i


def make_rhs(sys: DriveSystem, mode: Mode):
    """Right-hand side ``f(t, y)`` and output function ``g(t, y)`` for one segment."""
    b1 = BatteryModel(sys.battery_1)
    b2 = BatteryModel(sys.battery_2) if sys.battery_2 is not None else None
    veh = sys.vehicle
    J_mot = sys.J_motors
    pp = sys.pole_pairs
    T_L_const = sys.load_torque
    coupling = sys.coupling

    main = sys.main
    if main is not None:
        mm = DqModel(main.machine)
        pm = main.machine
        w_b_m, a_r_m = pm.omega_b, mm.a_r
        L_T, L_r, L_m, P_m = pm.L_T, pm.L_r, pm.L_m, pm.P
        i_ds_ref = i_ds_command(main.lambda_dr_star, L_m)
        spd, reg, cmd = main.speed, main.regulator, main.command
        guard, R_r_m = main.omega_e_guard, pm.R_r
    aux = sys.aux
    if aux is not None:
        ma = DqModel(aux.machine)
        k_aux = aux.voltage_ratio * aux.supply_ratio

    def evaluate(t, y, out=None):
        """Derivatives; with a dict ``out``, also fill the outputs (zero where absent)."""
        w_r = y[8]
        w_m = w_r / pp
        dy = [0.0] * N_STATES
        if out is not None:
            out.update(dict.fromkeys(OUTPUTS, 0.0))
        T_e = 0.0
        P_main = 0.0
        i_th = 0.0
        # --- main machine, FOC (eqs 3.3-3.14, derived forms) -----------------------
        if main is not None:
            F_qs, F_ds, F_qr, F_dr = y[0], y[1], y[2], y[3]
            F_m = mm.mutual(F_qs, F_ds, F_qr, F_dr)
            F_qm = F_m[0]
            i_qs, i_ds, i_qr, i_dr = mm.currents(F_qs, F_ds, F_qr, F_dr, F_m)
            w_e = w_r + (-a_r_m * (F_qr - F_qm) + K_ALIGN * F_qr) / F_dr
            w_cmd = cmd(t)
            lam_dr = F_dr / w_b_m
            brake_lim = (regenerative_torque_limit(lam_dr, w_r, P_m, R_r_m) if guard
                         else math.inf)
            T_star, dy[9] = spd.output(w_cmd, w_m, y[9], brake_lim)
            i_qs_ref = i_qs_command(T_star, lam_dr, P_m, L_r, L_m)
            e_q, e_d = i_qs_ref - i_qs, i_ds_ref - i_ds
            v_qs, v_ds = regulator_voltages(reg, L_T, e_q, e_d, y[10], y[11], i_qs, i_ds, w_e)
            dy[10], dy[11] = e_q, e_d
            dy[0], dy[1], dy[2], dy[3] = mm.flux_derivatives(F_qs, F_ds, F_qr, F_dr,
                                                             v_qs, v_ds, w_e, w_r, F_m=F_m)
            T_main = mm.torque(F_qs, F_ds, i_qs, i_ds)
            T_e += T_main
            P_main = 1.5 * (v_qs * i_qs + v_ds * i_ds)
            i_th += i_qs
            dy[16] = P_main
            dy[18] = mm.copper_loss(i_qs, i_ds, i_qr, i_dr)
            if out is not None:
                out.update(T_e_main=T_main, omega_e_main=w_e, i_qs_main=i_qs, i_ds_main=i_ds,
                           v_qs_main=v_qs, v_ds_main=v_ds, T_star=T_star, omega_cmd=w_cmd,
                           P_in_main=P_main)
        # --- auxiliary machine, VOC plugging (§3.2) --------------------------------
        c = 0.0
        if aux is not None:
            F_qs, F_ds, F_qr, F_dr = y[4], y[5], y[6], y[7]
            F_ma = ma.mutual(F_qs, F_ds, F_qr, F_dr)
            i_qs, i_ds, i_qr, i_dr = ma.currents(F_qs, F_ds, F_qr, F_dr, F_ma)
            T_aux = ma.torque(F_qs, F_ds, i_qs, i_ds)
            T_e += T_aux
            if out is not None:
                out.update(T_e_aux=T_aux, i_qs_aux=i_qs, i_ds_aux=i_ds)
            dy[19] = ma.copper_loss(i_qs, i_ds, i_qr, i_dr)
        # --- batteries ------------------------------------------------------------
        if aux is not None and mode.aux_on and aux.separate_pack:
            V2, i2 = _solve_battery(b2, 0.0, 1.5 * aux.voltage_ratio * i_qs, y[14], y[15],
                                    coupling, i_qs)
            v_aux = aux.voltage_ratio * V2
            dy[14], dy[15] = b2.derivatives(i2, y[14])
            dy[23] = V2 * i2
            if out is not None:
                out.update(v_batt_2=V2, i_batt_2=i2)
        elif aux is not None and mode.aux_on:
            c = 1.5 * k_aux * i_qs
            i_th += i_qs
        V1, i1 = _solve_battery(b1, P_main, c, y[12], y[13], coupling, i_th)
        dy[12], dy[13] = b1.derivatives(i1, y[12])
        dy[22] = V1 * i1
        if out is not None:
            out.update(v_batt_1=V1, i_batt_1=i1)
        if b2 is not None and not (aux is not None and mode.aux_on):
            V2 = b2.voltage(0.0, y[14], y[15])
            dy[14] = -y[14] * b2.inv_tau
            if out is not None:
                out["v_batt_2"] = V2
        if aux is not None and mode.aux_on:  # off: disconnected and unexcited, F stays 0
            if not aux.separate_pack:
                v_aux = k_aux * V1
            P_aux = 1.5 * v_aux * i_qs
            dy[4], dy[5], dy[6], dy[7] = ma.flux_derivatives(
                F_qs, F_ds, F_qr, F_dr, v_aux, 0.0, mode.aux_omega_e, w_r, F_m=F_ma)
            dy[17] = P_aux
            if out is not None:
                out.update(omega_e_aux=mode.aux_omega_e, v_qs_aux=v_aux, P_in_aux=P_aux)
        # --- shaft ---------------------------------------------------------------
        if veh is not None:
            a, dy[20], dy[21] = shaft_dynamics_with_load(veh, J_mot, T_e, w_m)
        else:
            a = (T_e - T_L_const) / J_mot
            dy[21] = T_L_const * w_m
        dy[8] = pp * a
        dy[24] = w_m
        return dy

    def rhs(t, y):
        mode.count["rhs"] += 1
        try:
            # Plain floats: several times faster than NumPy scalars in this arithmetic.
            return evaluate(float(t), y.tolist())
        except (ArithmeticError, ValueError) as exc:
            raise SimulationError(f"at t = {t:.6g} s ({_state_text(y)}): {exc}") from exc

    return rhs, evaluate


def _state_text(y) -> str:
    return ", ".join(f"{n} = {y[k]:.6g}" for k, n in enumerate(NAMES)
                     if n in ("omega_r", "F_dr_m", "F_qs_a", "it_1", "i_star_1") )


@dataclass
class Segment:
    """One integrated piece: its mode and scipy's solution."""

    mode: Mode
    sol: object
    evaluate: object


def integrate(sys: DriveSystem, mode: Mode, y0, t0: float, t1: float, events=(),
              rtol: float = 1e-8, method: str = "LSODA") -> Segment:
    """Integrate one segment with dense output; events are scipy event functions."""
    rhs, evaluate = make_rhs(sys, mode)
    atol = np.full(N_STATES, 1e-6)
    atol[IDX["x_q"]] = atol[IDX["x_d"]] = 1e-9
    atol[IDX["it_1"]] = atol[IDX["it_2"]] = 1e-10
    atol[IDX["theta_m"]] = 1e-8
    sol = solve_ivp(rhs, (t0, t1), np.asarray(y0, float), method=method, rtol=rtol,
                    atol=atol, dense_output=True, events=list(events) or None)
    if sol.status == -1:
        y = sol.y[:, -1]
        raise SimulationError(f"solver failed at t = {sol.t[-1]:.6g} s ({_state_text(y)}): "
                              f"{sol.message}")
    return Segment(mode, sol, evaluate)
