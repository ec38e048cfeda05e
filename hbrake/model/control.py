"""Field-oriented control of the main motor, thesis §3.3: eqs 3.3–3.24 and Appendix 4.

* Speed loop (Fig. 3.10): PI with back-calculation anti-windup and the torque limit
  ``min(T_max, P_max/|omega_m|)`` of the traction characteristic (eq. 2.15).
* Torque and flux to current commands: eqs 3.7 and 3.8.
* Synchronous (voltage-source) current regulator, eqs 3.9–3.10 in their *derived* form:
  the decoupling terms are ``+omega_e L_T i_ds`` on q and ``-omega_e L_T i_qs`` on d
  (the print has ``-omega_e L_r i_ds`` and ``-omega_e L_r i_qs``), so that with the
  stator model A4.19–A4.20 the closed loop is eq. 3.14 with L_T (not L_r) in eq. 3.15.
* Gains by pole placement, eqs 3.16–3.24: a double pole at ``-s_1``, ``s_1 = pi f_1 / 5``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from hbrake._validate import finite_result, number, positive
from hbrake.errors import ParameterError
from hbrake.xp import namespace


@dataclass(frozen=True)
class CurrentRegulatorGains:
    """Gains of the synchronous current regulator (eqs 3.22–3.24).

    The plain constructor does not check its fields: the book builds it with sympy symbols
    to derive the closed loop. :meth:`from_pole_placement` checks its inputs.
    """

    K_r: float
    """Regulator gain (Ω)."""
    tau_r: float
    """Regulator (integral) time constant (s)."""
    s_1: float
    """Magnitude of the double closed-loop pole (rad/s)."""

    @classmethod
    def from_pole_placement(cls, L_T: float, f_1: float) -> CurrentRegulatorGains:
        """Eqs 3.22–3.24: ``s_1 = pi f_1 / 5``, ``K_r = 2 L_T s_1``, ``tau_r = 2 / s_1``.

        ``L_T`` and ``f_1`` must be finite positive numbers (:class:`ParameterError
        <hbrake.errors.ParameterError>` otherwise).

        Parameters
        ----------
        L_T : float
            Transient inductance L_T of eq. 3.15 (H), > 0.
        f_1 : float
            Switching frequency f_1 (Hz), > 0.

        Returns
        -------
        CurrentRegulatorGains
            K_r (Ω), tau_r (s) and s_1 (rad/s).
        """
        L_T = positive("L_T", L_T, "H")
        f_1 = positive("f_1", f_1, "Hz")
        s_1 = math.pi * f_1 / 5.0
        K_r, tau_r = finite_result(f"L_T = {L_T!r}, f_1 = {f_1!r}", lambda: (2.0 * L_T * s_1, 2.0 / s_1))
        if not (K_r > 0.0 and tau_r > 0.0):
            raise ParameterError(f"L_T = {L_T!r}, f_1 = {f_1!r}: the gains underflow to 0")
        return cls(K_r=K_r, tau_r=tau_r, s_1=s_1)


W_UNLIMITED = 1e30
"""Base speed (rad/s) standing for "no power limit" (``P_max = inf``): beyond any speed."""


@dataclass(frozen=True)
class SpeedController:
    """Anti-windup PI speed controller (Fig. 3.10) on mechanical speed.

    Every field is a finite number (stored as a float): ``K_p > 0``, ``K_i ≥ 0``,
    ``K_aw ≥ 0``, ``T_max > 0``; ``P_max > 0`` may be ``inf`` (no power limit).
    """

    K_p: float
    """Proportional gain (N·m·s/rad)."""
    K_i: float
    """Integral gain (N·m/rad)."""
    K_aw: float
    """Back-calculation anti-windup gain (1/s)."""
    T_max: float
    """Torque limit (N·m)."""
    P_max: float
    """Power limit (W): ``|T*| <= P_max/|omega_m|`` above the base speed; ``inf``: no limit."""
    power_limit_braking: bool = True
    """Whether ``P_max`` also bounds the braking torque (else only ``T_max`` does)."""

    STATIC: ClassVar = ("power_limit_braking",)

    def __post_init__(self):
        for field, low, low_open, unit in (
            ("K_p", 0.0, True, "N m s/rad"),
            ("K_i", 0.0, False, "N m/rad"),
            ("K_aw", 0.0, False, "1/s"),
            ("T_max", 0.0, True, "N m"),
        ):
            object.__setattr__(
                self, field, number(field, getattr(self, field), low, low_open=low_open, unit=unit)
            )
        object.__setattr__(self, "P_max", positive("P_max", self.P_max, "W", allow_inf=True))

    @classmethod
    def from_bandwidth(
        cls, J: float, bandwidth: float, T_max: float, P_max: float, power_limit_braking: bool = True
    ) -> SpeedController:
        """Critically damped pole placement on ``J dω/dt = T``: K_p = 2 w J, K_i = w² J, K_aw = K_i/K_p.

        ``J``, ``bandwidth`` and ``T_max`` must be finite positive numbers, ``P_max`` positive
        (``inf``: no power limit); :class:`ParameterError <hbrake.errors.ParameterError>` otherwise.

        Parameters
        ----------
        J : float
            Inertia at the shaft (kg·m²), > 0.
        bandwidth : float
            The double pole w (rad/s), > 0.
        T_max : float
            Torque limit (N·m), > 0.
        P_max : float
            Power limit (W), > 0 or ``inf``.
        power_limit_braking : bool, optional
            Whether ``P_max`` also bounds the braking torque.

        Returns
        -------
        SpeedController
            The controller.
        """
        J = positive("J", J, "kg m^2")
        bandwidth = positive("bandwidth", bandwidth, "rad/s")
        T_max = positive("T_max", T_max, "N m")
        P_max = positive("P_max", P_max, "W", allow_inf=True)
        K_p, K_i = finite_result(
            f"J = {J!r}, bandwidth = {bandwidth!r}", lambda: (2.0 * bandwidth * J, bandwidth * bandwidth * J)
        )
        if not K_p > 0.0:
            raise ParameterError(f"J = {J!r}, bandwidth = {bandwidth!r}: the gains underflow to 0")
        return cls(
            K_p=K_p,
            K_i=K_i,
            K_aw=K_i / K_p,
            T_max=T_max,
            P_max=P_max,
            power_limit_braking=power_limit_braking,
        )

    def torque_limit(self, omega_m):
        """``min(T_max, P_max/|omega_m|)`` (N·m), eq. 2.15; ``P_max = inf`` gives ``T_max``.

        Written so that no branch divides by a vanishing number (the compiled path
        differentiates it): the speed is floored at the base speed ``P_max/T_max``.

        Parameters
        ----------
        omega_m : float or array_like
            Mechanical shaft speed (rad/s).

        Returns
        -------
        float or array_like
            The limit (N·m), > 0.
        """
        xp = namespace(omega_m)
        P = xp.minimum(self.P_max, W_UNLIMITED * self.T_max)
        return xp.minimum(self.T_max, P / xp.maximum(xp.abs(omega_m), P / self.T_max))

    def output(self, omega_cmd, omega_m, x_w, brake_limit=math.inf):
        """(T*, dx_w/dt): limited torque command and the integrator derivative.

        ``brake_limit`` (N·m, ≥ 0) further bounds the braking torque (see
        :func:`regenerative_torque_limit`). The anti-windup is back-calculation:
        ``dx_w/dt = K_i e + K_aw (T* − T_u)``, smooth in the state.

        Parameters
        ----------
        omega_cmd : float or array_like
            Speed command (mechanical rad/s).
        omega_m : float or array_like
            Shaft speed (mechanical rad/s).
        x_w : float or array_like
            Integrator state (N·m).
        brake_limit : float or array_like, optional
            Bound on the braking torque (N·m), ≥ 0.

        Returns
        -------
        tuple
            T* (N·m) and dx_w/dt (N·m/s).
        """
        xp = namespace(omega_cmd, omega_m, x_w, brake_limit)
        e = omega_cmd - omega_m
        T_u = self.K_p * e + x_w
        lim = self.torque_limit(omega_m)
        lim_brake = lim if self.power_limit_braking else self.T_max
        T = xp.clip(T_u, -xp.minimum(lim_brake, brake_limit), lim)
        return T, self.K_i * e + self.K_aw * (T - T_u)


def regenerative_torque_limit(lambda_dr, omega_r, P: float, R_r: float):
    """Largest braking torque that keeps omega_e >= 0 (§3.3.1), in N·m.

    Under rotor-flux orientation the slip frequency is
    ``omega_e - omega_r = (4 R_r / (3 P)) T_e / lambda_dr**2`` (from eqs 3.3, 3.7 and
    ``d lambda_qr/dt = 0``), so ``omega_e >= 0`` while braking means
    ``|T_e| <= 3/2 · P/2 · lambda_dr**2 · omega_r / R_r``: the thesis's condition
    "ensuring that the direction of omega_e is not negative" for regeneration.

    Parameters
    ----------
    lambda_dr : float or array_like
        Rotor flux linkage λ_dr (Wb).
    omega_r : float or array_like
        Rotor speed (electrical rad/s).
    P : float
        Number of poles.
    R_r : float
        Rotor resistance (Ω), > 0.

    Returns
    -------
    float or array_like
        The bound (N·m), ≥ 0.
    """
    if type(R_r) is float and not R_r > 0.0:
        positive("R_r", R_r, "ohm")
    xp = namespace(lambda_dr, omega_r)
    return 0.75 * P * lambda_dr * lambda_dr * xp.maximum(omega_r, 0.0) / R_r


REGEN_BOUNDS = ("none", "omega_e", "power")
"""Settings of ``foc.regen_bound``: no bound, the omega_e >= 0 bound of §3.3.1
(:func:`regenerative_torque_limit`, the default), the input-power bound
(:func:`power_torque_limit`)."""


D_FLOOR = 1e-18
"""Floor (rad²/s²) of the discriminant in :func:`power_torque_limit` (moves the bound by
less than 1e-9 rad/s / 2a)."""


def power_coefficients(lambda_dr, P: float, R_s: float, R_r: float, L_r: float, L_m: float):
    """``(a, c)`` of the steady input power ``P_in = a T_e² + omega_m T_e + c`` (W).

    Under rotor-flux orientation (eqs 3.3, 3.7, 3.8, ``i_dr = 0``, ``i_qr = −L_m/L_r i_qs``)
    the copper losses are ``3/2 R_s (i_qs² + i_ds²) + 3/2 R_r i_qr²``:
    ``a = 8 (R_s L_r²/L_m² + R_r) / (3 P² lambda_dr²)`` (the torque's share) and
    ``c = 3/2 R_s lambda_dr²/L_m²`` (the flux current's stator loss). Derived in
    :func:`hbrake.chapters.derivations_braking.power_bound`.

    Parameters
    ----------
    lambda_dr : float
        Rotor flux linkage (Wb).
    P : float
        Poles.
    R_s, R_r : float
        Stator and rotor resistances (Ω).
    L_r, L_m : float
        Rotor and magnetising inductances (H).

    Returns
    -------
    tuple of float
        ``a`` (W/(N·m)²) and ``c`` (W).
    """
    lam2 = lambda_dr * lambda_dr
    a = 8.0 * (R_s * L_r * L_r / (L_m * L_m) + R_r) / (3.0 * P * P * lam2)
    return a, 1.5 * R_s * lam2 / (L_m * L_m)


def power_torque_limit(lambda_dr, omega_m, P: float, R_s: float, R_r: float, L_r: float, L_m: float):
    """Largest braking torque (N·m, ≥ 0) whose steady input power is not positive.

    ``P_in = a T_e² + omega_m T_e + c ≤ 0`` (``a``, ``c``: ``power_coefficients``) holds between the
    roots of the quadratic; the braking torque is bounded by the larger magnitude,
    ``(omega_m + sqrt(omega_m² − 4 a c)) / (2 a)``. Below the break-even speed
    (:func:`break_even_speed`) there is no such torque: the bound is then held at its value
    at break-even, ``omega_m / (2 a)`` (continuous), and the scenario hands the stop to the
    reserve brake there (:mod:`hbrake.scenarios`). Derived in
    :func:`hbrake.chapters.derivations_braking.power_bound`.

    Parameters
    ----------
    lambda_dr : float or array_like
        Rotor flux linkage λ_dr (Wb), > 0.
    omega_m : float or array_like
        Shaft speed (mechanical rad/s).
    P : float
        Number of poles.
    R_s, R_r : float
        Stator and rotor resistance (Ω).
    L_r, L_m : float
        Rotor and magnetising inductance (H).

    Returns
    -------
    float or array_like
        The bound (N·m), ≥ 0.
    """
    xp = namespace(lambda_dr, omega_m)
    a, c = power_coefficients(lambda_dr, P, R_s, R_r, L_r, L_m)
    w = xp.maximum(omega_m, 0.0)
    # The discriminant floored at D_FLOOR, not 0 (and the floor's root taken off again): the
    # square root's slope stays finite, so the compiled path's Jacobian has no inf·0 below the
    # break-even speed, and the bound there is exactly omega_m / (2 a).
    root = xp.sqrt(xp.maximum(w * w - 4.0 * a * c, D_FLOOR)) - math.sqrt(D_FLOOR)
    return (w + root) / (2.0 * a)


def break_even_speed(lambda_dr, P: float, R_s: float, R_r: float, L_r: float, L_m: float):
    """Shaft speed (mechanical rad/s) below which no braking torque keeps ``P_in ≤ 0``: ``2 sqrt(a c)``.

    Parameters
    ----------
    lambda_dr : float or array_like
        Rotor flux linkage λ_dr (Wb), > 0.
    P : float
        Number of poles.
    R_s, R_r : float
        Stator and rotor resistance (Ω).
    L_r, L_m : float
        Rotor and magnetising inductance (H).

    Returns
    -------
    float or array_like
        The speed (mechanical rad/s).
    """
    xp = namespace(lambda_dr)
    a, c = power_coefficients(lambda_dr, P, R_s, R_r, L_r, L_m)
    return 2.0 * xp.sqrt(a * c)


def i_qs_command(T_e_star, lambda_dr, P: float, L_r: float, L_m: float):
    """Eq. 3.7: i_qs* = 4/(3P) · L_r/L_m · T_e*/λ_dr (A); ``lambda_dr`` ≠ 0.

    Parameters
    ----------
    T_e_star : float or array_like
        Torque command T_e* (N·m).
    lambda_dr : float or array_like
        Rotor flux linkage λ_dr (Wb), non-zero.
    P : float
        Number of poles.
    L_r, L_m : float
        Rotor and magnetising inductance (H).

    Returns
    -------
    float or array_like
        i_qs* (A).
    """
    if type(lambda_dr) is float and lambda_dr == 0.0:
        raise ParameterError("lambda_dr = 0.0 is out of range: the rotor flux must be non-zero")
    return 4.0 / (3.0 * P) * L_r / L_m * T_e_star / lambda_dr


def i_ds_command(lambda_dr_star: float, L_m: float) -> float:
    """Eq. 3.8: i_ds* = λ_dr*/L_m (A).

    Parameters
    ----------
    lambda_dr_star : float
        Rotor flux command λ_dr* (Wb).
    L_m : float
        Magnetising inductance (H).

    Returns
    -------
    float
        i_ds* (A).
    """
    return lambda_dr_star / L_m


def regulator_voltages(
    g: CurrentRegulatorGains,
    L_T: float,
    e_q: float,
    e_d: float,
    x_q: float,
    x_d: float,
    i_qs: float,
    i_ds: float,
    omega_e: float,
):
    """Derived eqs 3.9–3.10: PI on the current errors plus decoupling (V).

    ``x_q``, ``x_d`` are the integrals of the errors ``e_q``, ``e_d`` (A·s).

    Parameters
    ----------
    g : CurrentRegulatorGains
        The regulator's gains.
    L_T : float
        Transient inductance (H).
    e_q, e_d : float
        Current errors i* − i (A).
    x_q, x_d : float
        Integrals of the errors (A·s).
    i_qs, i_ds : float
        Stator dq currents (A).
    omega_e : float
        Frame speed (electrical rad/s).

    Returns
    -------
    tuple
        v_qs*, v_ds* (V).
    """
    k = g.K_r / g.tau_r
    return (g.K_r * e_q + k * x_q + omega_e * L_T * i_ds, g.K_r * e_d + k * x_d - omega_e * L_T * i_qs)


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

    def __post_init__(self):
        for field, unit in (("peak", "rad/s"), ("t_brake", "s")):
            object.__setattr__(self, field, number(field, getattr(self, field), 0.0, unit=unit))
        for field, unit in (("t_ramp", "s"), ("decel", "rad/s^2")):
            object.__setattr__(self, field, positive(field, getattr(self, field), unit))

    def __call__(self, t):
        """The command at ``t`` (rad/s)."""
        xp = namespace(t, self.peak, self.t_brake)
        at_brake = self.peak * xp.minimum(self.t_brake / self.t_ramp, 1.0)
        braking = xp.maximum(0.0, at_brake - self.decel * (t - self.t_brake))
        return xp.where(t >= self.t_brake, braking, self.peak * xp.minimum(t / self.t_ramp, 1.0))

    @property
    def value_at_brake(self) -> float:
        """Command at the brake instant (rad/s)."""
        return self.peak * min(self.t_brake / self.t_ramp, 1.0)

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """Times where the command has a kink (s): end of the ramp, brake, zero command."""
        return (min(self.t_ramp, self.t_brake), self.t_brake, self.t_brake + self.value_at_brake / self.decel)


# --- the inverter voltage limit (issue 9, point 2; foc.voltage_limit) -----------------------

SVPWM_LINEAR = 1.0 / math.sqrt(3.0)
"""Phase-peak voltage per DC-link volt in the linear range of space-vector PWM: with the
amplitude-invariant transform (eq. 2.22) ``|v_dq|`` is the phase peak, at most ``V_dc/sqrt(3)``."""


def voltage_limit(V_dc):
    """Largest ``|v_dq|`` (V) an SVPWM inverter on ``V_dc`` gives in its linear range.

    Parameters
    ----------
    V_dc : float or array_like
        DC-link voltage (V).

    Returns
    -------
    float or array_like
        The limit (V, phase peak).
    """
    return SVPWM_LINEAR * V_dc


def limit_dq_voltage(v_qs_star, v_ds_star, V_lim):
    """``(v_qs, v_ds)`` within the circle ``|v_dq| <= V_lim``, the d axis first (V).

    ``v_ds = clip(v_ds*, ±V_lim)`` keeps the flux regulated; the q axis gets what remains,
    ``|v_qs| <= sqrt(V_lim² − v_ds²)``. Exact (piecewise) saturation: continuous, with kinks
    where a bound engages. The square root's argument is floored at ``1e-12 V_lim²`` (it is
    ≥ 0 by construction) so that its derivative stays finite for the compiled Jacobian;
    the floor lets ``|v_dq|`` exceed ``V_lim`` by at most 5e-13 of it.

    Parameters
    ----------
    v_qs_star, v_ds_star : float or array_like
        Voltage commands (V).
    V_lim : float or array_like
        The limit (V), > 0.

    Returns
    -------
    tuple
        v_qs, v_ds (V).
    """
    xp = namespace(v_qs_star, v_ds_star, V_lim)
    v_ds = xp.clip(v_ds_star, -V_lim, V_lim)
    v_q_max = xp.sqrt(xp.maximum(V_lim * V_lim - v_ds * v_ds, 1e-12 * V_lim * V_lim))
    return xp.clip(v_qs_star, -v_q_max, v_q_max), v_ds


def regulator_anti_windup(g: CurrentRegulatorGains, e_q, e_d, v_qs, v_ds, v_qs_star, v_ds_star):
    """Back-calculation anti-windup of the synchronous current regulator: ``(dx_q/dt, dx_d/dt)``.

    The integral path ``(K_r/tau_r) x`` is pulled towards the applied voltage with the
    tracking time ``tau_r``: ``dx/dt = e + (v − v*)/K_r`` (A). Without saturation ``v = v*``
    and it is the plain integral of the error (eqs 3.9–3.10); smooth in the state.

    Parameters
    ----------
    g : CurrentRegulatorGains
        The regulator's gains.
    e_q, e_d : float or array_like
        Current errors (A).
    v_qs, v_ds : float or array_like
        Applied voltages (V).
    v_qs_star, v_ds_star : float or array_like
        Commanded voltages (V).

    Returns
    -------
    tuple
        dx_q/dt, dx_d/dt (A).
    """
    return e_q + (v_qs - v_qs_star) / g.K_r, e_d + (v_ds - v_ds_star) / g.K_r


def steady_state_voltage(omega_e, lambda_dr, i_qs, R_s: float, L_s: float, L_m: float, L_T: float):
    """Steady-state ``(v_qs, v_ds)`` (V) under rotor-flux orientation (``lambda_qr = 0``).

    ``lambda_qs = L_T i_qs``, ``lambda_ds = (L_s/L_m) lambda_dr`` (``i_dr = 0``), so
    ``v_qs = R_s i_qs + omega_e (L_s/L_m) lambda_dr`` and
    ``v_ds = R_s lambda_dr/L_m − omega_e L_T i_qs`` (derived in :mod:`hbrake.chapters.derivations_voltage`).

    Parameters
    ----------
    omega_e : float or array_like
        Frame speed (electrical rad/s).
    lambda_dr : float or array_like
        Rotor flux linkage (Wb).
    i_qs : float or array_like
        Stator q current (A).
    R_s : float
        Stator resistance (Ω).
    L_s, L_m, L_T : float
        Stator, magnetising and transient inductance (H).

    Returns
    -------
    tuple
        v_qs, v_ds (V).
    """
    return R_s * i_qs + omega_e * L_s / L_m * lambda_dr, R_s * lambda_dr / L_m - omega_e * L_T * i_qs


def base_speed(V_lim: float, lambda_dr: float, i_qs: float, R_s, L_s, L_m, L_T, L_r, R_r) -> float:
    """Rotor electrical speed (rad/s) at which the steady state of :func:`steady_state_voltage`
    at flux ``lambda_dr`` and current ``i_qs`` reaches ``|v_dq| = V_lim``.

    ``|v_dq|² = V_lim²`` is a quadratic in ``omega_e``; its larger root, less the slip
    frequency ``R_r L_m i_qs/(L_r lambda_dr)``. :class:`ParameterError <hbrake.errors.ParameterError>` when
    the
    limit is below the resistive drop (no speed reaches it).

    Parameters
    ----------
    V_lim : float
        Voltage limit (V, phase peak).
    lambda_dr : float
        Rotor flux linkage (Wb).
    i_qs : float
        Stator q current (A).
    R_s, R_r : float
        Stator and rotor resistance (Ω).
    L_s, L_m, L_T, L_r : float
        Stator, magnetising, transient and rotor inductance (H).

    Returns
    -------
    float
        The speed (electrical rad/s).
    """
    a, b = L_s / L_m * lambda_dr, L_T * i_qs
    c_q, c_d = R_s * i_qs, R_s * lambda_dr / L_m
    A, B, C = a * a + b * b, 2.0 * (c_q * a - c_d * b), c_q * c_q + c_d * c_d - V_lim * V_lim
    disc = B * B - 4.0 * A * C
    if not (disc >= 0.0 and C < 0.0):
        raise ParameterError(f"V_lim = {V_lim!r} V is below the resistive drop at i_qs = {i_qs!r} A")
    w_e = (-B + math.sqrt(disc)) / (2.0 * A)
    return w_e - R_r * L_m * i_qs / (L_r * lambda_dr)


def field_weakening_flux(lambda_rated, omega_base, omega_r):
    """Rotor flux reference (Wb): ``lambda_rated`` up to ``omega_base``, then
    ``lambda_rated omega_base/|omega_r|`` (the back-EMF ``omega lambda`` held constant).

    Parameters
    ----------
    lambda_rated : float or array_like
        Rated rotor flux (Wb).
    omega_base : float or array_like
        Base speed (electrical rad/s), > 0.
    omega_r : float or array_like
        Rotor speed (electrical rad/s).

    Returns
    -------
    float or array_like
        λ_dr* (Wb).
    """
    xp = namespace(lambda_rated, omega_base, omega_r)
    return lambda_rated * omega_base / xp.maximum(xp.abs(omega_r), omega_base)


def field_weakening_base_speed(p, lambda_rated: float, V_dc: float) -> float:
    """``omega_base`` of :func:`field_weakening_flux` (rotor electrical rad/s): the speed at
    which the steady state at ``lambda_rated`` and Table II's rated torque ``T_b`` needs
    the SVPWM limit of ``V_dc`` (the pack's nominal voltage), :func:`base_speed`.

    ``p`` is the machine (:class:`~hbrake.model.machine.InductionMachineParameters`).

    Parameters
    ----------
    p : hbrake.model.machine.InductionMachineParameters
        The machine.
    lambda_rated : float
        Rated rotor flux (Wb).
    V_dc : float
        DC-link voltage (V).

    Returns
    -------
    float
        omega_base (electrical rad/s).
    """
    i_qs = i_qs_command(p.T_b, lambda_rated, float(p.P), p.L_r, p.L_m)
    return base_speed(voltage_limit(V_dc), lambda_rated, i_qs, p.R_s, p.L_s, p.L_m, p.L_T, p.L_r, p.R_r)
