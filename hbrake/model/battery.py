"""Li-ion battery, thesis §2.4 (eqs 2.51–2.53) and pack scaling, Appendix 3 (A3.1–A3.5).

The model is the Shepherd-type Li-ion model of MATLAB/SimPowerSystems (Tremblay &
Dessaint 2009), which the thesis uses.

Conventions (settled once, used everywhere):

* Current ``i`` in A, positive = discharge (the battery delivers current); ``it`` is the
  extracted charge in **Ah**, ``d(it)/dt = i/3600`` with time in s.
* ``i*`` (``i_star``) is the current through a first-order filter with the battery
  response time ``tau``: ``di*/dt = (i − i*)/tau`` (A).
* Branch selection as in SimPowerSystems: discharge (eq. 2.52) when ``i* > 0``, charge
  (eq. 2.51) otherwise. The two branches agree at ``i* = 0``, so the voltage is
  continuous in ``i*``.
* ``SOC = 1 − it/Q`` (eq. 2.53).

Discharge, eq. 2.52::

    V = E_0 − R i − K Q/(Q − it) (it + i*) + A exp(−B it)

Charge, eq. 2.51 in its corrected form::

    V = E_0 − R i − K Q/(it + 0.1 Q) i* − K Q/(Q − it) it + A exp(−B it)

Erratum: the thesis prints the charge polarisation resistance as ``K Q/(it − 0.1 Q)``,
which is singular at ``it = 0.1 Q`` (SOC = 90 %) and changes sign above it. Tremblay &
Dessaint 2009 (eq. 2 there) and the SimPowerSystems documentation have ``it + 0.1 Q``; the
model uses that form.

Limits of the model (§2.4): ``0 ≤ V ≤ 2 E_0`` and ``0 ≤ it ≤ Q``. The discharge term is
singular at ``it = Q``, so the state domain is ``0 ≤ it < Q``. Leaving either range raises
:class:`~hbrake.errors.BatteryDomainError` (a message with the state, its value and the allowed range)
instead of returning NaN or inf.

Pack scaling, Appendix 3: a pack of rating ``(V_nom, Q)`` built from the cell
``(V_nom1, Q1)`` is ``N_s = V_nom/V_nom1`` cells in series and ``N_p = Q/Q1`` in parallel;
then ``E_0`` and ``A`` scale with ``N_s`` (A3.1, A3.4), ``R`` and ``K`` with ``N_s/N_p``
(A3.2, A3.3), ``B`` with ``1/N_p`` (A3.5), and ``tau`` is unchanged. With these, the pack
voltage equals ``N_s`` times the cell voltage at the cell current ``i/N_p``, charge
``it/N_p`` and filtered current ``i*/N_p``, in both branches. For the thesis packs
``N_s`` = 139.39… (460 V) and 66.67 (220 V) and ``N_p`` = 43.48 and 2.826 are not
integers: Appendix 3 treats the arrangement as continuous, and so does this module.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from hbrake._validate import (
    DATA_DIR,
    MAX_SAMPLES,
    build,
    file_key,
    instance,
    integer,
    number,
    positive,
    read_table,
    read_toml,
    text,
)
from hbrake.errors import BatteryDomainError, DataFileError, ParameterError
from hbrake.model import assumptions
from hbrake.xp import namespace

if TYPE_CHECKING:
    import pandas as pd

CELL_FILE = DATA_DIR / "cell_li_ion_3v3_2ah3.toml"
PACKS_FILE = DATA_DIR / "packs.toml"


@dataclass(frozen=True)
class BatteryParameters:
    """Parameters of the Li-ion battery model (§2.4) of a cell or a pack (Appendix 3)."""

    E_0: float
    """Battery constant voltage (V)."""
    R: float
    """Internal resistance (Ω)."""
    K: float
    """Polarisation constant (V/Ah), also the polarisation resistance coefficient (Ω)."""
    A: float
    """Exponential zone amplitude (V)."""
    B: float
    """Exponential zone time constant inverse (1/Ah)."""
    Q: float
    """Rated (maximum) capacity (Ah)."""
    V_nom: float
    """Nominal voltage (V); used by the Appendix 3 scaling."""
    tau: float
    """Battery response time: time constant of the current filter giving ``i*`` (s)."""
    name: str = ""
    """Label used in tables and plots."""
    cell: BatteryParameters | None = None
    """The cell a pack is built from (:meth:`from_cell`); ``None`` for a cell."""

    def __post_init__(self):
        for field, unit in (
            ("E_0", "V"),
            ("R", "Ω"),
            ("K", "V/Ah"),
            ("A", "V"),
            ("B", "1/Ah"),
            ("Q", "Ah"),
            ("V_nom", "V"),
            ("tau", "s"),
        ):
            object.__setattr__(self, field, positive(field, getattr(self, field), unit))
        text("name", self.name)
        if self.cell is not None:
            instance("cell", self.cell, BatteryParameters)

    @classmethod
    def from_toml(cls, path: Path, name: str = "") -> BatteryParameters:
        """Load a cell (``[values]``: E_0, R, K, A, B, Q, V_nom, tau) from ``path``.

        Any bad key or value raises :class:`DataFileError <hbrake.errors.DataFileError>` naming the file.

        Parameters
        ----------
        path : pathlib.Path
            A TOML file with a ``[values]`` table (e.g. ``data/cell_li_ion_3v3_2ah3.toml``).
        name : str, optional
            A label for tables and plots.

        Returns
        -------
        BatteryParameters
            The validated cell.
        """
        return build(cls, read_table(path), f"{path}", skip=("cell",), extra={"name": text("name", name)})

    @classmethod
    def from_cell(cls, cell: BatteryParameters, V_nom: float, Q: float, name: str = "") -> BatteryParameters:
        """The pack of rating ``(V_nom, Q)`` built from ``cell``, eqs A3.1–A3.5.

        ``N_s = V_nom/cell.V_nom`` in series, ``N_p = Q/cell.Q`` in parallel (real numbers,
        as in Appendix 3); ``tau`` is the cell's.

        Parameters
        ----------
        cell : BatteryParameters
            The cell.
        V_nom : float
            The pack's nominal voltage (V), > 0.
        Q : float
            The pack's capacity (Ah), > 0.
        name : str, optional
            A label for tables and plots.

        Returns
        -------
        BatteryParameters
            The pack, with ``cell`` set.
        """
        instance("cell", cell, BatteryParameters)
        V_nom = positive("V_nom", V_nom, "V")
        Q = positive("Q", Q, "Ah")
        text("name", name)
        n_s = V_nom / cell.V_nom  # V_batt(2)/V_batt(1)
        n_p = Q / cell.Q  # Q(2)/Q(1)
        return cls(
            E_0=cell.E_0 * n_s,  # A3.1
            R=cell.R * n_s / n_p,  # A3.2
            K=cell.K * n_s / n_p,  # A3.3
            A=cell.A * n_s,  # A3.4
            B=cell.B / n_p,  # A3.5
            Q=Q,
            V_nom=V_nom,
            tau=cell.tau,
            name=name,
            cell=cell,
        )

    @property
    def N_series(self) -> float:
        """Cells in series ``V_nom/V_nom,cell`` (1 for a cell; not an integer for the thesis packs)."""
        return 1.0 if self.cell is None else self.V_nom / self.cell.V_nom

    @property
    def N_parallel(self) -> float:
        """Cells in parallel ``Q/Q_cell`` (1 for a cell; not an integer for the thesis packs)."""
        return 1.0 if self.cell is None else self.Q / self.cell.Q

    @property
    def it_max(self) -> float:
        """Largest extracted charge ``Q`` (Ah); the model domain is ``0 ≤ it < it_max``."""
        return self.Q

    @property
    def V_max(self) -> float:
        """Largest terminal voltage of the model, ``2 E_0`` (V)."""
        return 2.0 * self.E_0


def thesis_cell() -> BatteryParameters:
    """The 3.3-V, 2.3-Ah Li-ion cell of §2.4.

    Returns
    -------
    BatteryParameters
        Read from ``data/cell_li_ion_3v3_2ah3.toml``.
    """
    return BatteryParameters.from_toml(CELL_FILE, "3.3-V 2.3-Ah Li-ion cell")


PACK_V_NOM_MAX = 1500.0
"""Largest pack rating accepted from ``packs.toml`` (V): the 1500-V DC limit of low-voltage
equipment (IEC 60038), above every traction pack; a typo such as 1e6 V is refused."""
PACK_Q_MAX = 1000.0
"""Largest pack capacity accepted from ``packs.toml`` (Ah)."""


def _pack_rating(section: str, path: Path | None = None) -> tuple[float, float]:
    """``(V_nom, Q)`` of table ``[section]`` of ``packs.toml`` (or ``path``)."""
    path = PACKS_FILE if path is None else path
    raw = read_toml(path)
    unknown = sorted(set(raw) - {"main", "aux"})
    if unknown:
        raise DataFileError(f"{path}: unknown top-level key {unknown[0]!r} (allowed: [main], [aux])")
    table = raw.get(section)
    source = f"{path}: [{section}]"
    if not isinstance(table, dict):
        raise DataFileError(f"{path}: missing table [{section}]")
    unknown = sorted(set(table) - {"V_nom", "Q"})
    if unknown:
        raise DataFileError(f"{source} unknown key {unknown[0]!r} (allowed: V_nom, Q)")
    for key in ("V_nom", "Q"):
        if key not in table:
            raise DataFileError(f"{source} missing key {key!r}")
    try:
        return (
            number("V_nom", table["V_nom"], 0.0, PACK_V_NOM_MAX, low_open=True, unit="V"),
            number("Q", table["Q"], 0.0, PACK_Q_MAX, low_open=True, unit="Ah"),
        )
    except ParameterError as exc:
        raise DataFileError(f"{source} {exc}") from None


def thesis_pack_main() -> BatteryParameters:
    """The 460-V, 100-Ah pack of the 50-hp main motor, scaled from the cell (Appendix 3).

    Returns
    -------
    BatteryParameters
        The rating ``[main]`` of ``data/packs.toml`` scaled from :func:`thesis_cell`.
    """
    V_nom, Q = _pack_rating("main")
    return BatteryParameters.from_cell(thesis_cell(), V_nom, Q, "460-V 100-Ah main pack")


def thesis_pack_aux() -> BatteryParameters:
    """The 220-V, 6.5-Ah pack of the 3-hp auxiliary motor, scaled from the cell (Appendix 3).

    Returns
    -------
    BatteryParameters
        The rating ``[aux]`` of ``data/packs.toml`` scaled from :func:`thesis_cell`.
    """
    V_nom, Q = _pack_rating("aux")
    return BatteryParameters.from_cell(thesis_cell(), V_nom, Q, "220-V 6.5-Ah auxiliary pack")


@dataclass(frozen=True)
class CurrentLimits:
    """A pack's current limits (A, magnitudes): ``N_p`` cells in parallel times the cell's rating."""

    charge: float
    """Largest charge current (A, magnitude; the model's current is then negative)."""
    discharge: float
    """Largest continuous discharge current (A)."""


def current_limits(pack: str) -> CurrentLimits:
    """The charge and discharge current limits of ``pack`` (Appendix 3's packs).

    The cell rating is a register assumption (``battery.cell_charge_C``,
    ``battery.cell_discharge_C``: C-rates of the 3.3 V / 2.3 Ah cell of §2.4, from its maker's
    published guideline; the thesis states none), so a limit is
    ``N_p × C-rate × Q_cell = C-rate × Q_pack``, with ``N_p = Q/Q_cell`` cells in parallel
    (eqs A3.1–A3.5's scaling).

    Parameters
    ----------
    pack : str
        ``main`` (460 V, 100 Ah) or ``aux`` (220 V, 6.5 Ah).

    Returns
    -------
    CurrentLimits
        In A (magnitudes).
    """
    packs = {"main": thesis_pack_main, "aux": thesis_pack_aux}
    if pack not in packs:
        raise ParameterError(f"pack = {pack!r} is not one of {', '.join(packs)}")
    key = (pack, file_key(CELL_FILE), file_key(PACKS_FILE))
    if key not in _LIMITS:  # the packs' scaling, once per process and data files (a metric reads it)
        p = packs[pack]()
        q_cell = thesis_cell().Q
        per_cell_charge = assumptions.number_value("battery.cell_charge_C") * q_cell
        per_cell_discharge = assumptions.number_value("battery.cell_discharge_C") * q_cell
        _LIMITS[key] = CurrentLimits(p.N_parallel * per_cell_charge, p.N_parallel * per_cell_discharge)
    return _LIMITS[key]


_LIMITS: dict[tuple, CurrentLimits] = {}
""":func:`current_limits` by pack and the data files it read (their path, modification time, size)."""


# --- model, eqs 2.51–2.53 -----------------------------------------------------------


class BatteryModel:
    """Eqs 2.51–2.53 with the coefficients precomputed.

    States: ``i_star`` (A) and ``it`` (Ah); input: the current ``i`` (A, + = discharge).
    """

    __slots__ = ("p", "E_0", "R", "A", "B", "Q", "KQ", "Q_10", "inv_tau", "V_max")

    def __init__(self, p: BatteryParameters):
        self.p = p
        self.E_0, self.R, self.A, self.B, self.Q = p.E_0, p.R, p.A, p.B, p.Q
        self.KQ = p.K * p.Q
        self.Q_10 = 0.1 * p.Q
        self.inv_tau = 1.0 / p.tau
        self.V_max = 2.0 * p.E_0

    def terminal_voltage(self, i, i_star, it):
        """Terminal voltage (V) without domain checks: the model equation itself.

        Eq. 2.52 (discharge) where ``i_star > 0``, corrected eq. 2.51 (charge) elsewhere;
        any array namespace (:mod:`hbrake.xp`). The simulation checks the domain on
        accepted steps (:mod:`hbrake.solve.simulate`), never inside a right-hand side.

        Parameters
        ----------
        i : float or array_like
            Battery current (A, + = discharge).
        i_star : float or array_like
            Filtered current i* (A).
        it : float or array_like
            Extracted charge (Ah).

        Returns
        -------
        float or array_like
            V (V), in the namespace of the arguments.
        """
        xp = namespace(i, i_star, it)
        Q, KQ = self.Q, self.KQ
        common = self.E_0 - self.R * i + self.A * xp.exp(-self.B * it)
        discharge = common - KQ / (Q - it) * (it + i_star)
        charge = common - KQ / (it + self.Q_10) * i_star - KQ / (Q - it) * it
        return xp.where(i_star > 0.0, discharge, charge)

    def check(self, V: float, i: float, i_star: float, it: float) -> None:
        """Raise :class:`~hbrake.errors.BatteryDomainError` unless ``0 ≤ it < Q`` and ``0 ≤ V ≤ 2 E_0``.

        Parameters
        ----------
        V : float
            Terminal voltage (V).
        i : float
            Battery current (A, + = discharge), for the message.
        i_star : float
            Filtered current i* (A), for the message.
        it : float
            Extracted charge (Ah).

        Raises
        ------
        hbrake.errors.BatteryDomainError
            Outside the domain.
        """
        Q = self.Q
        if not 0.0 <= it < Q:
            raise BatteryDomainError(
                f"battery it = {it:.6g} Ah is outside [0, {Q:g}) Ah (SOC {100.0 * (1.0 - it / Q):.6g} %)",
                "it",
                it,
                0.0,
                Q,
            )
        if not 0.0 <= V <= self.V_max:
            raise BatteryDomainError(
                f"battery voltage V = {V:.6g} V is outside [0, {self.V_max:g}] V "
                f"(i = {i:.6g} A, i* = {i_star:.6g} A, it = {it:.6g} Ah, "
                f"SOC {100.0 * (1.0 - it / Q):.6g} %)",
                "V",
                V,
                0.0,
                self.V_max,
            )

    def voltage(self, i: float, i_star: float, it: float) -> float:
        """Terminal voltage (V) of :meth:`terminal_voltage`, checked, as a float.

        Raises :class:`~hbrake.errors.BatteryDomainError` unless ``0 ≤ it < Q`` and ``0 ≤ V ≤ 2 E_0``.

        Parameters
        ----------
        i : float
            Battery current (A, + = discharge).
        i_star : float
            Filtered current i* (A).
        it : float
            Extracted charge (Ah).

        Returns
        -------
        float
            V (V).
        """
        if not 0.0 <= it < self.Q:
            self.check(0.0, i, i_star, it)
        v = float(self.terminal_voltage(i, i_star, it))
        self.check(v, i, i_star, it)
        return v

    def derivatives(self, i, i_star):
        """``(di*/dt in A/s, d(it)/dt in Ah/s)`` = ``((i − i*)/tau, i/3600)``.

        Parameters
        ----------
        i : float or array_like
            Battery current (A, + = discharge).
        i_star : float or array_like
            Filtered current i* (A).

        Returns
        -------
        tuple
            di*/dt (A/s) and d(it)/dt (Ah/s).
        """
        return (i - i_star) * self.inv_tau, i / 3600.0


def soc(p: BatteryParameters, it: float) -> float:
    """State of charge ``1 − it/Q`` (eq. 2.53), a fraction; ``it`` a finite number (Ah).

    Parameters
    ----------
    p : BatteryParameters
        The cell or pack.
    it : float
        Extracted charge (Ah).

    Returns
    -------
    float
        SOC (fraction, 1 = full).
    """
    instance("p", p, BatteryParameters)
    return 1.0 - number("it", it, unit="Ah") / p.Q


def it_from_soc(p: BatteryParameters, soc: float) -> float:
    """Extracted charge ``(1 − SOC) Q`` (Ah) for ``soc`` in [0, 1].

    Parameters
    ----------
    p : BatteryParameters
        The cell or pack.
    soc : float
        State of charge (fraction), in [0, 1].

    Returns
    -------
    float
        it (Ah).
    """
    instance("p", p, BatteryParameters)
    soc = number("soc", soc, 0.0, 1.0)
    return (1.0 - soc) * p.Q


def discharge_curve(p: BatteryParameters, current: float, n: int = 200) -> pd.DataFrame:
    """Constant-current discharge from full charge (``it = 0``), eq. 2.52.

    The filtered current is taken as settled, ``i* = i = current``: the curve of the
    SimPowerSystems/Tremblay datasheet fits, not the first ``tau`` seconds of a step.
    Returns ``n`` points, columns ``capacity_Ah`` (``it``) and ``voltage_V``, from
    ``it = 0`` to the capacity where the voltage reaches 0 (the discharge voltage goes
    to −∞ as ``it → Q``, so it always reaches 0 before ``it = Q``; the last point is
    that root, within 1e-12 Ah, with its voltage set to 0). ``current`` is finite and
    > 0; ``n`` is an integer in [2, 1e6] (bounded memory).

    Parameters
    ----------
    p : BatteryParameters
        The cell or pack.
    current : float
        Discharge current (A), > 0.
    n : int, optional
        Number of points, in [2, 1e6].

    Returns
    -------
    pandas.DataFrame
        Columns ``capacity_Ah`` and ``voltage_V``, ``n`` rows.
    """
    # deferred: pandas adds ~0.4 s to an import (benchmarks/imports.py); only the tables need it
    import pandas as pd
    from scipy.optimize import brentq

    instance("p", p, BatteryParameters)
    current = positive("current", current, "A")
    n = integer("n", n, 2, MAX_SAMPLES)
    m = BatteryModel(p)

    def v(it):
        return p.E_0 - p.R * current - m.KQ / (p.Q - it) * (it + current) + p.A * np.exp(-p.B * it)

    v0 = v(0.0)
    if not 0.0 < v0 <= m.V_max:
        raise ParameterError(
            f"current = {current!r} A gives a full-charge voltage {v0:.6g} V outside "
            f"(0, {m.V_max:g}] V: no discharge curve"
        )
    it_top = p.Q * (1.0 - 1e-12)
    if not v(it_top) < 0.0:
        raise ParameterError(
            f"current = {current!r} A: the voltage of {p.name or 'this battery'} stays above 0 "
            f"up to it = Q (K = {p.K:g} too small for the model): no discharge curve"
        )
    it_end = brentq(v, 0.0, it_top, xtol=1e-12, rtol=4 * np.finfo(float).eps)
    it = np.linspace(0.0, it_end, n)
    volts = v(it)
    volts[-1] = 0.0
    return pd.DataFrame({"capacity_Ah": it, "voltage_V": volts})
