"""Induction machine, thesis §2.3: eqs 2.19–2.50, Tables II–III.

Conventions (settled once, used everywhere):

* Transform: amplitude-invariant (the 2/3 of eq. 2.22), so a balanced set of phase
  peak ``V`` becomes ``v_qs = V, v_ds = 0`` in the synchronous frame, and power and
  torque carry the factor 3/2 (eqs 2.31–2.32).
* States are the thesis's flux linkages per second ``F = omega_b * psi`` (volts),
  eqs 2.33–2.36, and the rotor *electrical* speed ``omega_r = P/2 * omega_m``.
* ``omega_e`` (speed of the reference frame = of the rotating field) is an input, so
  plugging is ``omega_e -> -omega_e`` (§3.2).
* Motor convention: positive torque motors, positive power flows into the machine.

:class:`SaturableDqModel` (the option ``machine_aux.saturation = on``) replaces the constant
magnetising inductance by a per-unit :class:`MagnetisingCurve`; its derivation is in
:mod:`hbrake.derivations_saturation`.

The printed eqs 2.41, 2.43 use ``F_qm`` where ``F_dm`` is meant, and eqs 2.48–2.49 put a
minus sign on the rotor voltage; the model uses the derived forms (see the errata page).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hbrake import assumptions
from hbrake._validate import (
    DATA_DIR,
    ParameterError,
    SimulationError,
    build,
    finite_result,
    instance,
    integer,
    number,
    positive,
    read_table,
    text,
)

SQRT3 = math.sqrt(3.0)


@dataclass(frozen=True)
class InductionMachineParameters:
    """Parameters of a three-phase squirrel-cage induction machine (Tables II–III).

    Reactances are at the base frequency ``f_b``; rotor quantities are referred to the
    stator.
    """

    V_ll_rms: float
    """Rated line-line rms voltage (V)."""
    P: int
    """Number of poles (even integer, 2 to 1000)."""
    R_s: float
    """Stator resistance (Ω)."""
    R_r: float
    """Rotor resistance referred to the stator (Ω), including any external resistance."""
    X_ls: float
    """Stator leakage reactance at ``f_b`` (Ω)."""
    X_lr: float
    """Rotor leakage reactance at ``f_b`` (Ω)."""
    X_m: float
    """Magnetising reactance at ``f_b`` (Ω)."""
    f_b: float
    """Base (rated) frequency (Hz)."""
    T_b: float
    """Base torque (N·m)."""
    I_b: float
    """Base current, abc (A)."""
    J: float
    """Rotor moment of inertia (kg·m²); not in the thesis: an assumption."""
    name: str = ""
    """Label used in tables and plots."""

    def __post_init__(self):
        # Finite positive numbers (a string such as '220' is refused), stored as floats.
        for field, unit in (
            ("V_ll_rms", "V"),
            ("R_s", "Ω"),
            ("R_r", "Ω"),
            ("X_ls", "Ω"),
            ("X_lr", "Ω"),
            ("X_m", "Ω"),
            ("f_b", "Hz"),
            ("T_b", "N m"),
            ("I_b", "A"),
            ("J", "kg m^2"),
        ):
            object.__setattr__(self, field, positive(field, getattr(self, field), unit))
        object.__setattr__(self, "P", integer("P", self.P, 2, 1000, even=True))
        text("name", self.name)

    @classmethod
    def from_toml(cls, path: Path, J: float, name: str = "") -> InductionMachineParameters:
        """Load a machine table (``[values]``) from ``path``; ``J`` comes from the register.

        Any bad key or value raises :class:`~hbrake._validate.DataFileError` naming the file.

        Parameters
        ----------
        path : pathlib.Path
            A TOML file with a ``[values]`` table (e.g. ``data/table_ii_50hp.toml``).
        J : float
            Rotor inertia (kg·m²), > 0.
        name : str, optional
            A label for messages.

        Returns
        -------
        InductionMachineParameters
            The validated parameters.
        """
        J = positive("J", J, "kg m^2")
        values = read_table(path)
        return build(cls, values, f"{path}", extra={"J": J, "name": text("name", name)})

    def with_external_rotor_resistance(self, R_ext: float) -> InductionMachineParameters:
        """The same machine with ``R_ext`` (Ω, referred to the stator) in series with the rotor.

        Parameters
        ----------
        R_ext : float
            External rotor resistance (Ω, referred to the stator), ≥ 0.

        Returns
        -------
        InductionMachineParameters
            A copy with ``R_r + R_ext``.
        """
        R_ext = number("R_ext", R_ext, 0.0, unit="Ω")
        return dataclasses.replace(self, R_r=self.R_r + R_ext)

    @property
    def omega_b(self) -> float:
        """Base electrical angular frequency 2π f_b (rad/s)."""
        return 2.0 * math.pi * self.f_b

    @property
    def L_ls(self) -> float:
        """Stator leakage inductance X_ls/ω_b (H)."""
        return self.X_ls / self.omega_b

    @property
    def L_lr(self) -> float:
        """Rotor leakage inductance X_lr/ω_b (H)."""
        return self.X_lr / self.omega_b

    @property
    def L_m(self) -> float:
        """Magnetising inductance X_m/ω_b (H)."""
        return self.X_m / self.omega_b

    @property
    def L_s(self) -> float:
        """Stator self inductance L_ls + L_m (H)."""
        return self.L_ls + self.L_m

    @property
    def L_r(self) -> float:
        """Rotor self inductance L_lr + L_m (H)."""
        return self.L_lr + self.L_m

    @property
    def X_ml(self) -> float:
        """Parallel reactance of eq. 2.39: 1/X_ml = 1/X_m + 1/X_ls + 1/X_lr (Ω)."""
        return 1.0 / (1.0 / self.X_m + 1.0 / self.X_ls + 1.0 / self.X_lr)

    @property
    def L_T(self) -> float:
        """Transient (Thevenin) inductance (L_s L_r − L_m²)/L_r, eq. A4.18 (H)."""
        return (self.L_s * self.L_r - self.L_m**2) / self.L_r

    @property
    def L_T_approx(self) -> float:
        """The thesis's approximation L_ls + L_lr, eq. A4.23 (H)."""
        return self.L_ls + self.L_lr

    @property
    def tau_r(self) -> float:
        """Rotor time constant L_r/R_r (s)."""
        return self.L_r / self.R_r

    @property
    def V_phase_peak(self) -> float:
        """Phase peak voltage √2 V_ll_rms/√3 (V): the rated v_qs of the amplitude-invariant frame."""
        return math.sqrt(2.0) * self.V_ll_rms / SQRT3

    @property
    def omega_sync_mech(self) -> float:
        """Synchronous (base) mechanical speed 2 ω_b / P (rad/s)."""
        return 2.0 * self.omega_b / self.P


def thesis_table_ii() -> InductionMachineParameters:
    """The 50-hp main traction motor (Table II), J from the register.

    Returns
    -------
    InductionMachineParameters
        ``data/table_ii_50hp.toml`` with ``machine_main.J``.
    """
    return main_machine("table_ii")


MAIN_MACHINES = {"table_ii": "table_ii_50hp.toml", "krause_50hp": "krause_50hp.toml"}
"""The main motor's parameter sets (register ``machine_main.parameters``): choice -> data file."""


def main_machine(parameters: str = "table_ii") -> InductionMachineParameters:
    """The 50-hp main motor of parameter set ``parameters`` (:data:`MAIN_MACHINES`), J from the register.

    Parameters
    ----------
    parameters : str
        ``table_ii`` (Table II as printed, the default) or ``krause_50hp`` (Krause, Wasynczuk &
        Sudhoff 2002, the thesis's reference [12]; ``data/krause_50hp.toml``).

    Returns
    -------
    InductionMachineParameters
    """
    if parameters not in MAIN_MACHINES:
        raise ParameterError(
            f"machine_main.parameters = {parameters!r} is not one of {', '.join(MAIN_MACHINES)}"
        )
    return InductionMachineParameters.from_toml(
        DATA_DIR / MAIN_MACHINES[parameters], assumptions.number_value("machine_main.J"), "50-hp main motor"
    )


def thesis_table_iii() -> InductionMachineParameters:
    """The 3-hp auxiliary motor (Table III), J from the register.

    Returns
    -------
    InductionMachineParameters
        ``data/table_iii_3hp.toml`` with ``machine_aux.J``.
    """
    return InductionMachineParameters.from_toml(
        DATA_DIR / "table_iii_3hp.toml", assumptions.number_value("machine_aux.J"), "3-hp auxiliary motor"
    )


# --- transforms, eqs 2.21–2.24 -------------------------------------------------------


def K_s(theta: float) -> np.ndarray:
    """Amplitude-invariant abc → qd0 transform of eq. 2.22 for a frame at angle ``theta``.

    Rows are (q, d, 0); ``theta = 0`` is the stationary frame (the thesis's αβ0).

    Parameters
    ----------
    theta : float
        Frame angle θ (rad).

    Returns
    -------
    numpy.ndarray
        The 3 × 3 matrix.
    """
    a = 2.0 * math.pi / 3.0
    return (2.0 / 3.0) * np.array(
        [
            [math.cos(theta), math.cos(theta - a), math.cos(theta + a)],
            [math.sin(theta), math.sin(theta - a), math.sin(theta + a)],
            [0.5, 0.5, 0.5],
        ]
    )


def K_s_inv(theta: float) -> np.ndarray:
    """Inverse transform qd0 → abc, eq. 2.23.

    Parameters
    ----------
    theta : float
        Frame angle θ (rad).

    Returns
    -------
    numpy.ndarray
        The 3 × 3 matrix, the inverse of :func:`K_s`.
    """
    a = 2.0 * math.pi / 3.0
    return np.array(
        [
            [math.cos(theta), math.sin(theta), 1.0],
            [math.cos(theta - a), math.sin(theta - a), 1.0],
            [math.cos(theta + a), math.sin(theta + a), 1.0],
        ]
    )


def rotation(theta: float) -> np.ndarray:
    """Stationary qd → frame at ``theta`` (the rotation of eq. 2.24, in q-d row order).

    Parameters
    ----------
    theta : float
        Frame angle θ (rad).

    Returns
    -------
    numpy.ndarray
        The 2 × 2 rotation matrix.
    """
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


def frame_change(theta_from: float, theta_to: float) -> np.ndarray:
    """The 2 × 2 map of (q, d) quantities from a frame at ``theta_from`` to one at ``theta_to``.

    ``K_s(theta_to) K_s(theta_from)⁻¹`` restricted to (q, d): the phase quantities are the
    same, only the frame moves (a rotation by ``theta_to − theta_from``).

    Parameters
    ----------
    theta_from, theta_to : float
        Frame angles (rad).

    Returns
    -------
    numpy.ndarray
        The matrix M with ``(f_q, f_d)_to = M (f_q, f_d)_from``.
    """
    return (K_s(theta_to) @ K_s_inv(theta_from))[:2, :2]


def abc_to_qd0(f_abc, theta: float) -> np.ndarray:
    """``K_s(theta) @ f_abc``; ``f_abc`` may be (3,) or (3, n).

    Parameters
    ----------
    f_abc : array_like
        Phase quantities, shape (3,) or (3, n).
    theta : float
        Frame angle θ (rad).

    Returns
    -------
    numpy.ndarray
        The (q, d, 0) quantities, the shape of ``f_abc``.
    """
    return K_s(theta) @ np.asarray(f_abc, dtype=float)


def qd0_to_abc(f_qd0, theta: float) -> np.ndarray:
    """``K_s_inv(theta) @ f_qd0``.

    Parameters
    ----------
    f_qd0 : array_like
        (q, d, 0) quantities, shape (3,) or (3, n).
    theta : float
        Frame angle θ (rad).

    Returns
    -------
    numpy.ndarray
        The phase quantities, the shape of ``f_qd0``.
    """
    return K_s_inv(theta) @ np.asarray(f_qd0, dtype=float)


def power_qd0(v_qd0, i_qd0) -> float:
    """Instantaneous power 3/2 (v_q i_q + v_d i_d) + 3 v_0 i_0 (W).

    Parameters
    ----------
    v_qd0, i_qd0 : array_like
        (q, d, 0) voltages (V) and currents (A).

    Returns
    -------
    float
        The power (W).
    """
    v, i = np.asarray(v_qd0, float), np.asarray(i_qd0, float)
    return 1.5 * (v[0] * i[0] + v[1] * i[1]) + 3.0 * v[2] * i[2]


# --- dq flux-linkage state model, eqs 2.33–2.50 ---------------------------------------


class DqModel:
    """Eqs 2.33–2.50 with the coefficients precomputed (plain floats: fast right-hand sides).

    ``F = (F_qs, F_ds, F_qr, F_dr)`` in volts (flux linkage per second).
    """

    __slots__ = ("p", "w_b", "X_ml", "X_ls", "X_lr", "a_s", "a_r", "k_T", "pole_pairs", "R_s", "R_r")

    def __init__(self, p: InductionMachineParameters):
        self.p = p
        self.w_b = p.omega_b
        self.X_ml, self.X_ls, self.X_lr = p.X_ml, p.X_ls, p.X_lr
        self.R_s, self.R_r = p.R_s, p.R_r
        self.a_s = p.omega_b * p.R_s / p.X_ls
        self.a_r = p.omega_b * p.R_r / p.X_lr
        self.pole_pairs = p.P / 2.0
        self.k_T = 1.5 * self.pole_pairs / p.omega_b  # eq. 2.31 with psi = F / omega_b

    def with_machine(self, p: InductionMachineParameters) -> DqModel:
        """The same model form on the machine ``p`` (e.g. with an external rotor resistance).

        Parameters
        ----------
        p : InductionMachineParameters
            The machine.

        Returns
        -------
        DqModel
            A new model.
        """
        return DqModel(p)

    def mutual(self, F_qs, F_ds, F_qr, F_dr):
        """Magnetising flux linkages per second (F_qm, F_dm), eqs 2.37–2.38.

        Parameters
        ----------
        F_qs, F_ds, F_qr, F_dr : float or array_like
            Flux linkages per second (V), eqs 2.33–2.36.

        Returns
        -------
        tuple
            ``(F_qm, F_dm)`` (V).
        """
        return (
            self.X_ml * (F_qs / self.X_ls + F_qr / self.X_lr),
            self.X_ml * (F_ds / self.X_ls + F_dr / self.X_lr),
        )

    def currents(self, F_qs, F_ds, F_qr, F_dr, F_m=None):
        """(i_qs, i_ds, i_qr, i_dr) from flux linkages, eqs 2.40–2.43 (corrected: F_dm on d).

        ``F_m = (F_qm, F_dm)`` may be passed when already computed.

        Parameters
        ----------
        F_qs, F_ds, F_qr, F_dr : float or array_like
            Flux linkages per second (V), eqs 2.33–2.36.
        F_m : tuple, optional
            ``(F_qm, F_dm)`` (V), :meth:`mutual` of the same states.

        Returns
        -------
        tuple
            ``(i_qs, i_ds, i_qr, i_dr)`` (A).
        """
        F_qm, F_dm = self.mutual(F_qs, F_ds, F_qr, F_dr) if F_m is None else F_m
        return (
            (F_qs - F_qm) / self.X_ls,
            (F_ds - F_dm) / self.X_ls,
            (F_qr - F_qm) / self.X_lr,
            (F_dr - F_dm) / self.X_lr,
        )

    def flux_derivatives(
        self, F_qs, F_ds, F_qr, F_dr, v_qs, v_ds, omega_e, omega_r, v_qr=0.0, v_dr=0.0, F_m=None
    ):
        """dF/dt of eqs 2.46–2.49 (derived signs) in a frame rotating at ``omega_e``.

        ``F_m = (F_qm, F_dm)`` may be passed when already computed.

        Parameters
        ----------
        F_qs, F_ds, F_qr, F_dr : float or array_like
            Flux linkages per second (V), eqs 2.33–2.36.
        v_qs, v_ds : float or array_like
            Stator dq voltages (V).
        omega_e : float or array_like
            Frame speed (electrical rad/s).
        omega_r : float or array_like
            Rotor speed (electrical rad/s).
        v_qr, v_dr : float or array_like, optional
            Rotor dq voltages (V), referred to the stator.
        F_m : tuple, optional
            ``(F_qm, F_dm)`` (V), :meth:`mutual` of the same states.

        Returns
        -------
        tuple
            ``(dF_qs/dt, dF_ds/dt, dF_qr/dt, dF_dr/dt)`` (V/s).
        """
        F_qm, F_dm = self.mutual(F_qs, F_ds, F_qr, F_dr) if F_m is None else F_m
        w_b, w_sl = self.w_b, omega_e - omega_r
        return (
            w_b * v_qs - omega_e * F_ds - self.a_s * (F_qs - F_qm),
            w_b * v_ds + omega_e * F_qs - self.a_s * (F_ds - F_dm),
            w_b * v_qr - w_sl * F_dr - self.a_r * (F_qr - F_qm),
            w_b * v_dr + w_sl * F_qr - self.a_r * (F_dr - F_dm),
        )

    def torque(self, F_qs, F_ds, i_qs, i_ds):
        """Electromagnetic torque 3/2 · P/2 · (ψ_ds i_qs − ψ_qs i_ds) (N·m).

        Parameters
        ----------
        F_qs, F_ds : float or array_like
            Stator flux linkages per second (V).
        i_qs, i_ds : float or array_like
            Stator dq currents (A).

        Returns
        -------
        float or array_like
            T_e (N·m).
        """
        return self.k_T * (F_ds * i_qs - F_qs * i_ds)

    def torque_eq_2_32(self, i_qs, i_ds, i_qr, i_dr):
        """Eq. 2.32: 3/2 · P/2 · L_m (i_qs i_dr − i_ds i_qr) (N·m).

        Parameters
        ----------
        i_qs, i_ds, i_qr, i_dr : float or array_like
            Stator and rotor dq currents (A).

        Returns
        -------
        float or array_like
            T_e (N·m).
        """
        return 1.5 * self.pole_pairs * self.p.L_m * (i_qs * i_dr - i_ds * i_qr)

    def torque_eq_2_31(self, F_qs, F_ds, F_qr, F_dr):
        """Eq. 2.31: 3/2 · P/2 · (ψ_m × i_r) = 3/2 · P/2 · (ψ_qm i_dr − ψ_dm i_qr) (N·m).

        Parameters
        ----------
        F_qs, F_ds, F_qr, F_dr : float or array_like
            Flux linkages per second (V), eqs 2.33–2.36.

        Returns
        -------
        float or array_like
            T_e (N·m).
        """
        F_qm, F_dm = self.mutual(F_qs, F_ds, F_qr, F_dr)
        _, _, i_qr, i_dr = self.currents(F_qs, F_ds, F_qr, F_dr)
        return self.k_T * (F_qm * i_dr - F_dm * i_qr)

    def copper_loss(self, i_qs, i_ds, i_qr, i_dr):
        """Stator + rotor copper loss 3/2 (R_s ``|i_s|²`` + R_r ``|i_r|²``) (W).

        Parameters
        ----------
        i_qs, i_ds, i_qr, i_dr : float or array_like
            Stator and rotor dq currents (A).

        Returns
        -------
        float or array_like
            The loss (W).
        """
        return 1.5 * (self.R_s * (i_qs * i_qs + i_ds * i_ds) + self.R_r * (i_qr * i_qr + i_dr * i_dr))

    def magnetic_energy(self, F_qs, F_ds, F_qr, F_dr):
        """Stored magnetic energy 3/2 · ½ Σ ψ i (J).

        Parameters
        ----------
        F_qs, F_ds, F_qr, F_dr : float or array_like
            Flux linkages per second (V), eqs 2.33–2.36.

        Returns
        -------
        float or array_like
            The energy (J).
        """
        i_qs, i_ds, i_qr, i_dr = self.currents(F_qs, F_ds, F_qr, F_dr)
        return 0.75 / self.w_b * (F_qs * i_qs + F_ds * i_ds + F_qr * i_qr + F_dr * i_dr)

    def speed_derivative(self, T_e, T_L, J):
        """dω_r/dt of eq. 2.50 (electrical rad/s²).

        Parameters
        ----------
        T_e : float or array_like
            Electromagnetic torque (N·m).
        T_L : float or array_like
            Load torque (N·m).
        J : float
            Inertia (kg·m²).

        Returns
        -------
        float or array_like
            dω_r/dt (electrical rad/s²).
        """
        return self.pole_pairs / J * (T_e - T_L)

    def state_matrix(self, omega_e: float, omega_r: float):
        """(A, B) with dF/dt = A F + B [v_qs, v_ds] at fixed speeds (eq. 2.44).

        Parameters
        ----------
        omega_e : float
            Frame speed (electrical rad/s).
        omega_r : float
            Rotor speed (electrical rad/s).

        Returns
        -------
        tuple of numpy.ndarray
            A (4 × 4, 1/s) and B (4 × 2, rad/s).
        """
        w_b, X_ml, a_s, a_r = self.w_b, self.X_ml, self.a_s, self.a_r
        ks, kr = X_ml / self.X_ls, X_ml / self.X_lr
        w_sl = omega_e - omega_r
        A = np.array(
            [
                [-a_s * (1 - ks), -omega_e, a_s * kr, 0.0],
                [omega_e, -a_s * (1 - ks), 0.0, a_s * kr],
                [a_r * ks, 0.0, -a_r * (1 - kr), -w_sl],
                [0.0, a_r * ks, w_sl, -a_r * (1 - kr)],
            ]
        )
        B = np.array([[w_b, 0.0], [0.0, w_b], [0.0, 0.0], [0.0, 0.0]])
        return A, B

    def steady_state(self, v_qs: float, v_ds: float, omega_e: float, omega_r: float) -> np.ndarray:
        """Flux linkages (F_qs, F_ds, F_qr, F_dr) at steady state for constant inputs.

        The inputs must be finite numbers; a singular system or a non-finite solution raises
        :class:`~hbrake.ParameterError`.

        Parameters
        ----------
        v_qs, v_ds : float
            Stator dq voltages (V).
        omega_e : float
            Frame speed (electrical rad/s).
        omega_r : float
            Rotor speed (electrical rad/s).

        Returns
        -------
        numpy.ndarray
            ``(F_qs, F_ds, F_qr, F_dr)`` (V).
        """
        v_qs, v_ds = number("v_qs", v_qs, unit="V"), number("v_ds", v_ds, unit="V")
        omega_e = number("omega_e", omega_e, unit="rad/s")
        omega_r = number("omega_r", omega_r, unit="rad/s")
        A, B = self.state_matrix(omega_e, omega_r)
        what = f"v_qs = {v_qs!r}, v_ds = {v_ds!r}, omega_e = {omega_e!r}, omega_r = {omega_r!r}"
        try:
            with np.errstate(all="ignore"):  # an overflow shows as a non-finite result
                return finite_result(what, lambda: np.linalg.solve(A, -B @ np.array([v_qs, v_ds])))
        except np.linalg.LinAlgError as exc:
            raise ParameterError(f"{what}: no steady state ({exc})") from None


# --- main-flux saturation (the machine_aux.saturation option) -------------------------

NEWTON_STEPS = 6
"""Newton steps of :func:`saturation_factor` (a fixed count, no test on the state)."""
NEWTON_RESIDUAL = 1e-13
"""Bound on ``|x + κ x^(b+1) − 1|`` after :data:`NEWTON_STEPS` steps, for every κ ≥ 0 and
the register's range of ``b`` (2 to 12; checked by tests/unit/test_saturation_model.py)."""


def saturation_factor(kappa, b):
    """The root ``x ∈ (0, 1]`` of ``x + κ x^(b+1) = 1`` by :data:`NEWTON_STEPS` Newton steps.

    ``x`` is the ratio of the saturated to the unsaturated magnetising flux at the same
    flux linkages (see :class:`SaturableDqModel`). The start ``(1 + κ)^(−1/(b+1))`` lies
    above the root (``h(x0) ≥ 0``) and ``h`` is increasing and convex on ``x > 0``, so the
    iterates fall monotonically onto the root and stay positive; every operation is smooth
    in ``κ ≥ 0`` (also at ``κ = 0``, where ``x = 1``), for floats, NumPy and CasADi alike.

    Parameters
    ----------
    kappa : float or numpy.ndarray
        ``κ ≥ 0``.
    b : float
        Exponent of the magnetising curve (≥ 2).

    Returns
    -------
    float or numpy.ndarray
        ``x``, with ``|x + κ x^(b+1) − 1| ≤`` :data:`NEWTON_RESIDUAL`.
    """
    x = (1.0 + kappa) ** (-1.0 / (b + 1.0))
    for _ in range(NEWTON_STEPS):
        xb = x**b
        x = x - (x + kappa * xb * x - 1.0) / (1.0 + (b + 1.0) * kappa * xb)
    return x


@dataclass(frozen=True)
class MagnetisingCurve:
    """Per-unit magnetising curve ``i_m(ψ_m) = ψ_m / L_m · (1 + a |ψ_m / ψ_base|^b)``.

    ``L_m = X_m/ω_b`` (Table III) is the unsaturated inductance (the slope at ψ_m = 0);
    ``ψ_base = V_phase_peak/ω_b`` is the rated flux linkage of the amplitude-invariant frame
    (1 pu). ``a = 0`` is the linear machine.
    """

    a: float
    """Extra magnetising current at 1 pu flux, relative to the linear value (-)."""
    b: float
    """Exponent (-), ≥ 2 so that the curve is twice differentiable at zero flux."""

    def __post_init__(self):
        object.__setattr__(self, "a", number("a", self.a, 0.0))
        object.__setattr__(self, "b", number("b", self.b, 2.0, 12.0))

    def current_pu(self, psi_pu):
        """Magnetising current ``i_m L_m / ψ_base`` at the per-unit flux ``psi_pu`` (NumPy).

        Parameters
        ----------
        psi_pu : array_like
            Magnetising flux linkage (pu of ψ_base).

        Returns
        -------
        numpy.ndarray
            The current (pu), the shape of ``psi_pu``.
        """
        psi = np.asarray(psi_pu, float)
        return psi * (1.0 + self.a * np.abs(psi) ** self.b)


class SaturableDqModel(DqModel):
    """:class:`DqModel` with a saturable magnetising inductance (a :class:`MagnetisingCurve`).

    With ``λ_s = L_ls i_s + ψ_m``, ``λ_r = L_lr i_r + ψ_m``, ``i_m = i_s + i_r`` and an
    isotropic curve (``ψ_m`` parallel to ``i_m``), ``ψ_m`` is parallel to ``S = λ_s/L_ls +
    λ_r/L_lr`` and its magnitude ``m`` solves ``m (1/L_ls + 1/L_lr) + i_m(m) = |S|``
    (derived in :func:`hbrake.derivations_saturation.scalar_equation`). Dividing by ``|S|``:
    ``ψ_m = x · L_ml S``, with the linear model's ``L_ml S`` (eqs 2.37–2.39) and ``x`` the root
    of ``x + κ x^(b+1) = 1``, ``κ = a (X_ml/X_m) (|F_m,lin|/F_base)^b``
    (:func:`saturation_factor`). Currents, flux derivatives and the torque ``3/2 · P/2 ·
    (ψ_ds i_qs − ψ_qs i_ds)`` keep their forms; the stored energy is ``∫ i dψ``
    (:meth:`magnetic_energy`).
    """

    __slots__ = ("a", "b", "F_base", "k_sat", "X_m")

    def __init__(self, p: InductionMachineParameters, curve: MagnetisingCurve):
        super().__init__(p)
        self.a, self.b = curve.a, curve.b
        self.F_base = p.V_phase_peak  # omega_b * psi_base
        self.X_m = p.X_m
        self.k_sat = curve.a * p.X_ml / p.X_m

    @property
    def curve(self) -> MagnetisingCurve:
        """The magnetising curve."""
        return MagnetisingCurve(self.a, self.b)

    def with_machine(self, p: InductionMachineParameters) -> SaturableDqModel:
        """The same curve on the machine ``p`` (e.g. with an external rotor resistance).

        Parameters
        ----------
        p : InductionMachineParameters
            The machine.

        Returns
        -------
        SaturableDqModel
            A new model.
        """
        return SaturableDqModel(p, self.curve)

    def mutual(self, F_qs, F_ds, F_qr, F_dr):
        """Magnetising flux linkages per second (F_qm, F_dm) on the saturable curve.

        Parameters
        ----------
        F_qs, F_ds, F_qr, F_dr : float or array_like
            Flux linkages per second (V), eqs 2.33–2.36.

        Returns
        -------
        tuple
            ``(F_qm, F_dm)`` (V).
        """
        F_qm, F_dm = DqModel.mutual(self, F_qs, F_ds, F_qr, F_dr)
        u2 = (F_qm * F_qm + F_dm * F_dm) / (self.F_base * self.F_base)
        x = saturation_factor(self.k_sat * u2 ** (0.5 * self.b), self.b)
        return x * F_qm, x * F_dm

    def magnetising_energy(self, F_qm, F_dm):
        """``3/2 ∫_0^m i_m(μ) dμ`` of the magnetising branch (J), ``m = |ψ_m|``.

        Parameters
        ----------
        F_qm, F_dm : float or array_like
            Magnetising flux linkages per second (V).

        Returns
        -------
        float or array_like
            The energy (J).
        """
        m2 = F_qm * F_qm + F_dm * F_dm
        u = (m2 / (self.F_base * self.F_base)) ** (0.5 * self.b)
        return 1.5 / (self.w_b * self.X_m) * m2 * (0.5 + self.a * u / (self.b + 2.0))

    def magnetic_energy(self, F_qs, F_ds, F_qr, F_dr):
        """Stored magnetic energy 3/2 (½ L_ls ``|i_s|²`` + ½ L_lr ``|i_r|²`` + ∫ i_m dψ_m) (J).

        Parameters
        ----------
        F_qs, F_ds, F_qr, F_dr : float or array_like
            Flux linkages per second (V), eqs 2.33–2.36.

        Returns
        -------
        float or array_like
            The energy (J).
        """
        F_m = self.mutual(F_qs, F_ds, F_qr, F_dr)
        i_qs, i_ds, i_qr, i_dr = self.currents(F_qs, F_ds, F_qr, F_dr, F_m)
        leak = self.X_ls * (i_qs * i_qs + i_ds * i_ds) + self.X_lr * (i_qr * i_qr + i_dr * i_dr)
        return 0.75 / self.w_b * leak + self.magnetising_energy(*F_m)

    def torque_eq_2_32(self, i_qs, i_ds, i_qr, i_dr):
        """Not defined with saturation (eq. 2.32 has a constant L_m): use ``torque()``.

        Parameters
        ----------
        i_qs, i_ds, i_qr, i_dr : float or array_like
            Stator and rotor dq currents (A).

        Raises
        ------
        NotImplementedError
            Always.
        """
        raise NotImplementedError("eq. 2.32 assumes a linear L_m; use torque()")

    def steady_state(self, v_qs: float, v_ds: float, omega_e: float, omega_r: float) -> np.ndarray:
        """Flux linkages at steady state for constant inputs, on the saturable curve.

        At a steady state ``|ψ_m|`` is constant, so the machine is the linear one with the
        secant inductance ``L_m / (1 + a u^b)`` at ``u = |ψ_m|/ψ_base``; ``u`` is the root of
        ``u = |ψ_m(u)|/ψ_base`` (Brent's method: the right side falls with ``u``).

        Parameters
        ----------
        v_qs, v_ds : float
            Stator dq voltages (V).
        omega_e : float
            Frame speed (electrical rad/s).
        omega_r : float
            Rotor speed (electrical rad/s).

        Returns
        -------
        numpy.ndarray
            ``(F_qs, F_ds, F_qr, F_dr)`` (V).
        """
        from scipy.optimize import brentq

        def secant(u):
            return DqModel(dataclasses.replace(self.p, X_m=self.X_m / (1.0 + self.a * u**self.b)))

        def gap(u):
            m = secant(u)
            return math.hypot(*m.mutual(*m.steady_state(v_qs, v_ds, omega_e, omega_r))) / self.F_base - u

        hi = gap(0.0)
        if hi == 0.0:
            return secant(0.0).steady_state(v_qs, v_ds, omega_e, omega_r)
        for _ in range(60):  # the saturated flux is below the unsaturated one: ends at once
            if gap(hi) <= 0.0:
                break
            hi *= 2.0
        u = brentq(gap, 0.0, hi, xtol=1e-15, rtol=1e-14)
        return secant(u).steady_state(v_qs, v_ds, omega_e, omega_r)


def dq_model(p: InductionMachineParameters, curve: MagnetisingCurve | None = None) -> DqModel:
    """The dq model of ``p``: linear, or saturable on ``curve``.

    Parameters
    ----------
    p : InductionMachineParameters
        The machine.
    curve : MagnetisingCurve, optional
        The magnetising curve (``None``: linear).

    Returns
    -------
    DqModel
        A :class:`DqModel` or a :class:`SaturableDqModel`.
    """
    return DqModel(p) if curve is None else SaturableDqModel(p, curve)


# --- steady-state equivalent circuits, eqs 2.19–2.20 ---------------------------------


def _slip_check(s: float) -> float:
    s = number("s", s)
    if s == 0.0:
        raise ParameterError("s = 0 is out of range: slip must be non-zero (no torque at s = 0)")
    return s


def _circuit_inputs(p, V1, s):
    instance("p", p, InductionMachineParameters)
    return number("V1", V1, 0.0, unit="V"), _slip_check(s)


def torque_approx_circuit(p: InductionMachineParameters, V1: float, s: float) -> float:
    """Eq. 2.20: approximate-circuit torque (N·m) for phase rms voltage ``V1`` at rated frequency.

    ``V1 ≥ 0`` and ``s ≠ 0`` finite; a result that overflows raises :class:`~hbrake.ParameterError`.

    Parameters
    ----------
    p : InductionMachineParameters
        The machine.
    V1 : float
        Phase rms voltage (V), ≥ 0.
    s : float
        Slip (–), non-zero.

    Returns
    -------
    float
        The torque (N·m).
    """
    V1, s = _circuit_inputs(p, V1, s)
    w_s = p.omega_sync_mech
    return finite_result(
        f"V1 = {V1!r}, s = {s!r}",
        lambda: 3.0 / w_s * V1**2 / ((p.R_s + p.R_r / s) ** 2 + (p.X_ls + p.X_lr) ** 2) * p.R_r / s,
    )


def power_approx_circuit(p: InductionMachineParameters, V1: float, s: float) -> float:
    """Eq. 2.19: approximate-circuit mechanical power (W).

    Parameters
    ----------
    p : InductionMachineParameters
        The machine.
    V1 : float
        Phase rms voltage (V), ≥ 0.
    s : float
        Slip (–), non-zero.

    Returns
    -------
    float
        The mechanical power (W).
    """
    V1, s = _circuit_inputs(p, V1, s)
    return finite_result(
        f"V1 = {V1!r}, s = {s!r}",
        lambda: 3.0 * V1**2 / ((p.R_s + p.R_r / s) ** 2 + (p.X_ls + p.X_lr) ** 2) * p.R_r * (1 - s) / s,
    )


def exact_circuit(p: InductionMachineParameters, V1: float, s: float, f: float | None = None):
    """Exact per-phase circuit (magnetising branch at its place).

    ``V1`` is the phase rms voltage at frequency ``f`` (default ``f_b``, finite and > 0:
    at ``f = 0`` the synchronous speed and the torque are undefined); returns
    ``(torque N·m, stator current phasor A rms, rotor current phasor A rms)``.

    Parameters
    ----------
    p : InductionMachineParameters
        The machine.
    V1 : float
        Phase rms voltage (V), ≥ 0.
    s : float
        Slip (–), non-zero.
    f : float, optional
        Supply frequency (Hz), > 0; default ``f_b``.

    Returns
    -------
    tuple
        Torque (N·m), stator and rotor current phasors (complex, A rms).
    """
    V1, s = _circuit_inputs(p, V1, s)
    f = p.f_b if f is None else positive("f", f, "Hz")

    def compute():
        k = f / p.f_b
        Z_r = p.R_r / s + 1j * k * p.X_lr
        Z_m = 1j * k * p.X_m
        Z = p.R_s + 1j * k * p.X_ls + Z_m * Z_r / (Z_m + Z_r)
        I_s = V1 / Z
        I_r = I_s * Z_m / (Z_m + Z_r)
        w_s = 2.0 * (2.0 * math.pi * f) / p.P
        return 3.0 * abs(I_r) ** 2 * p.R_r / s / w_s, I_s, I_r

    return finite_result(f"V1 = {V1!r}, s = {s!r}, f = {f!r}", compute)


# --- direct simulation at a fixed supply (free acceleration, locked rotor) -------------


def fixed_supply_rates(m: DqModel, v_qs, v_ds, omega_e, T_L, J, F_qs, F_ds, F_qr, F_dr, omega_r):
    """Rates of eqs 2.46–2.50 at a fixed supply: ``(dF/dt, domega_r/dt, P_in, p_cu)``.

    Parameters
    ----------
    m : DqModel
        The machine.
    v_qs, v_ds, omega_e : float
        The dq voltages (V) and the frame speed (rad/s).
    T_L, J : float
        Load torque (N·m) and inertia (kg·m²).
    F_qs, F_ds, F_qr, F_dr, omega_r
        The states: flux linkages per second (V) and rotor electrical speed (rad/s).

    Returns
    -------
    tuple
        The four flux rates, the speed rate, the input power 3/2 (v_qs i_qs + v_ds i_ds) and
        the copper losses (W); any array namespace (plain arithmetic).
    """
    F_m = m.mutual(F_qs, F_ds, F_qr, F_dr)
    i_qs, i_ds, i_qr, i_dr = m.currents(F_qs, F_ds, F_qr, F_dr, F_m)
    dF = m.flux_derivatives(F_qs, F_ds, F_qr, F_dr, v_qs, v_ds, omega_e, omega_r, F_m=F_m)
    dw = m.speed_derivative(m.torque(F_qs, F_ds, i_qs, i_ds), T_L, J)
    return dF, dw, 1.5 * (v_qs * i_qs + v_ds * i_ds), m.copper_loss(i_qs, i_ds, i_qr, i_dr)


def simulate_fixed_supply(
    p: InductionMachineParameters,
    v_qs: float,
    v_ds: float,
    omega_e: float,
    t_end: float,
    *,
    T_L: float = 0.0,
    locked_omega_r: float | None = None,
    y0=None,
    rtol: float = 1e-9,
    atol: float = 1e-9,
    max_step: float = np.inf,
):
    """Integrate eqs 2.46–2.50 at constant dq voltages and frame speed.

    With ``locked_omega_r`` the rotor is held at that electrical speed. The state is
    ``(F_qs, F_ds, F_qr, F_dr, omega_r, E_in, E_cu)``: the last two integrate the electrical
    input energy 3/2 (v_qs i_qs + v_ds i_ds) and the copper losses (J), for the energy check.
    Returns scipy's ``OdeResult`` (dense output on).

    Parameters
    ----------
    p : InductionMachineParameters
        The machine.
    v_qs, v_ds : float
        Stator dq voltages (V).
    omega_e : float
        Frame speed (electrical rad/s).
    t_end : float
        End time (s), in (0, 3600].
    T_L : float, optional
        Load torque (N·m).
    locked_omega_r : float, optional
        Hold the rotor at this electrical speed (rad/s).
    y0 : array_like, optional
        Initial state (7 values); default zero fluxes and energies at ``locked_omega_r`` or 0.
    rtol, atol : float, optional
        Tolerances of scipy's DOP853.
    max_step : float, optional
        Largest step (s).

    Returns
    -------
    scipy.integrate.OdeResult
        The solution, dense output on; a failure raises :class:`~hbrake.drive.SimulationError`.
    """
    t_end = number("t_end", t_end, 0.0, 3600.0, low_open=True, unit="s")
    from scipy.integrate import solve_ivp

    m = DqModel(p)
    J = p.J

    def rhs(t, y):
        F_qs, F_ds, F_qr, F_dr, w_r, _, _ = y
        if locked_omega_r is not None:
            w_r = locked_omega_r
        dF, dw, P_in, p_cu = fixed_supply_rates(m, v_qs, v_ds, omega_e, T_L, J, F_qs, F_ds, F_qr, F_dr, w_r)
        return (*dF, 0.0 if locked_omega_r is not None else dw, P_in, p_cu)

    if y0 is None:
        y0 = (0.0, 0.0, 0.0, 0.0, locked_omega_r or 0.0, 0.0, 0.0)
    sol = solve_ivp(
        rhs, (0.0, t_end), y0, method="DOP853", rtol=rtol, atol=atol, dense_output=True, max_step=max_step
    )
    if not sol.success:
        raise SimulationError(
            f"dq model integration failed at t = {sol.t[-1]:.6g} s, state {sol.y[:, -1]}: {sol.message}"
        )
    return sol
