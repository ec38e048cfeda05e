"""The one registry of the scalar results: name, unit, meaning, sign convention, function.

The JSON output, the thesis comparison (:mod:`hbrake.analysis.thesis`), the tests and the book's
metrics table all read :data:`REGISTRY`; no other place lists metric names.

A braking metric is a function of a :class:`RunView` (the simulated run of one braking
scenario); the free-acceleration metrics (§2.3.2) come from
:func:`hbrake.analysis.thesis.free_acceleration_metrics
<hbrake.analysis.thesis.values.free_acceleration_metrics>` and are listed here with ``group =
"free_acceleration"``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from hbrake.display import EXACT, ROUND_OFF, Precision
from hbrake.display import text as display_text
from hbrake.model.battery import current_limits
from hbrake.model.tyre import adhesion_use, tyre_force
from hbrake.model.vehicle import vehicle_speed
from hbrake.solve.simulate import DEFAULT_RTOL, ENGINES

if TYPE_CHECKING:
    import pandas as pd

BATTERY_SIGN = "battery current and power: + discharge, − charge"
DISPLAY_MARGIN = 20.0
"""Least ratio of a metric's rounding step to its measured cross-environment spread (tested on
both engines, each at its default tolerance): a shown value then changes on another machine with
a probability of at most 2 / 20 (it must lie within the spread of a rounding boundary); the
reference path's metrics have ≥ 300 (``data/spread/``), and the book's shown numbers are
checked one by one (``tests/integration/test_display.py``)."""
LOOSE_SIG = 3
"""Significant digits at most of a run at a looser tolerance (the compiled engine at its 2e-7
agrees with the reference within 0.1 %, three digits)."""
VOLTAGE = Precision(sig=6)
"""Battery voltages: the rises while braking are a few volts on 460 V (spread ~1e-9 relative)."""
SOC = Precision(sig=7)
"""States of charge: the thesis's changes are hundredths of a point on ~99.9 % (spread ~3e-11)."""
SLIP = Precision(sig=3)
"""Slips (a difference, 1 − ω_r/ω_e: relative spread up to 2.7e-6; at 4 digits the hybrid's
0.0057555 lay within its spread of a rounding boundary)."""
SOC_CHANGE = Precision(sig=3)
"""SOC changes (hundredths of a point, a difference of two states of charge: spread up to 6e-7
relative; at 4 digits one value lay within its spread of a rounding boundary)."""
AT_ZERO = Precision(sig=4, bound=1e-6)
"""A torque that is zero in exact arithmetic (at synchronous speed): round-off, shown as a bound."""
MISMATCH = Precision(sig=4, bound=1.0)
"""Energy created by a coupling (J): round-off under power coupling (below 1 J), kJ under the thesis's."""


@dataclass(frozen=True)
class RunView:
    """What a metric may read of one braking run."""

    scenario: str
    drive: Any
    """The :class:`hbrake.model.drive.Drive` of the braking phase."""
    columns: dict[str, np.ndarray]
    """The time series by column (:attr:`~hbrake.scenarios.runner.Result.frame`'s columns, one row per
    time, the times increasing)."""
    y0: np.ndarray
    """State at t = 0."""
    y_brake: np.ndarray
    """State at the brake command."""
    y_stop: np.ndarray
    """State at the supply cut (standstill)."""
    t_brake: float
    t_stop: float
    evaluations: int
    """Right-hand-side evaluations of the solver."""
    ledger: dict
    """:func:`hbrake.scenarios.ledger <hbrake.scenarios.output.ledger>` from t = 0 to the stop."""
    ledger_braking: dict
    """The same from the brake to the stop."""
    sampled_before: dict[str, np.ndarray]
    """Samples of the phases before the brake command, up to its left limit (by column)."""
    extreme: Callable[[str, str, slice], float]
    """``extreme(column, "min"|"max", rows)``: a peak over the rows ``rows`` (of :attr:`columns`)
    located on the solution, not the grid."""
    takeover: tuple[float, np.ndarray] | None = None
    """Time and state at which the reserve brake took over from the main motor (``None``: it
    did not; only under ``foc.regen_bound = power``)."""

    @cached_property
    def braking(self) -> slice:
        """The rows from the brake to the stop (the times increase: a slice of rows)."""
        t = self.columns["time_s"]
        first, end = np.searchsorted(t, self.t_brake, "left"), np.searchsorted(t, self.t_stop, "right")
        return slice(int(first), int(end))

    @cached_property
    def every(self) -> slice:
        """Every row."""
        return slice(0, self.columns["time_s"].size)

    @cached_property
    def before(self) -> dict[str, np.ndarray]:
        """Samples before the brake, by column: those strictly before it, else (a brake at the
        very start) its left limit."""
        pre = self.sampled_before
        n = int(np.searchsorted(pre["time_s"], self.t_brake, "left"))
        return {k: c[:n] for k, c in pre.items()} if n else pre

    def state(self, y: np.ndarray, name: str) -> float:
        """The state ``part.name`` of ``y``.

        Parameters
        ----------
        y : numpy.ndarray
            A state vector of :attr:`drive`'s layout.
        name : str
            The state ``part.name``, e.g. ``"battery_1.it"``.

        Returns
        -------
        float
            Its value (the state's unit).
        """
        return float(y[self.drive.layout.index(name)])

    def change(self, name: str) -> float:
        """Change of the state ``part.name`` from the brake to the stop.

        Parameters
        ----------
        name : str
            The state ``part.name``, e.g. ``"ledger.E_batt_1"``.

        Returns
        -------
        float
            ``y_stop − y_brake`` of that state (the state's unit).
        """
        return self.state(self.y_stop, name) - self.state(self.y_brake, name)

    @property
    def braking_machine(self):
        """The machine that brakes alone or first: the auxiliary in plug, else the main."""
        return self.drive.aux if self.scenario == "plug" else self.drive.main

    @property
    def braking_key(self) -> str:
        """``aux`` or ``main``."""
        return "aux" if self.scenario == "plug" else "main"


@dataclass(frozen=True)
class Metric:
    """One scalar result."""

    name: str
    """JSON key (the unit is its suffix)."""
    unit: str
    meaning: str
    """One line."""
    sign: str = ""
    """Sign convention, where there is one."""
    fn: Callable[[RunView], float] | None = None
    """Value from a braking run (None: not a braking metric)."""
    group: str = "braking"
    """``braking`` or ``free_acceleration``."""
    kind: str = "result"
    """``result``, or ``numerics`` (round-off or solver statistics, not compared)."""
    applies: Callable[[RunView], bool] | None = None
    """Whether the metric applies to a run (None: always); where not, its value is NaN
    (``null`` in JSON) and :attr:`absent` says why."""
    absent: str = ""
    """Why the metric is missing where it does not apply."""
    display: Precision = Precision(sig=4)
    """The precision it is shown at (:mod:`hbrake.display`): its rounding step lies at least
    :data:`DISPLAY_MARGIN` times above the spread measured across floating-point environments
    (``data/spread/``; tested)."""


def _soc(v: RunView, y) -> float:
    return 100.0 * (1.0 - v.state(y, "battery_1.it") / v.drive.battery_1.model.Q)


def _energy_loss(v: RunView, part: str) -> float:
    m = getattr(v.drive, part)
    if m is None:
        return 0.0
    mag = v.drive.stored_energies(v.y_stop)[f"mag_{part}"]
    return v.change(f"ledger.E_cu_{part}") + float(mag)


def _e_batt(v: RunView, y) -> float:
    return v.state(y, "ledger.E_batt_1") + v.state(y, "ledger.E_batt_2")


def _peak_discharge(v: RunView) -> float:
    return max(v.extreme("i_batt_A", "max", v.braking), 0.0)


def _min_or_nan(v: RunView, part: str, column: str) -> float:
    return v.extreme(column, "min", v.braking) if getattr(v.drive, part) is not None else math.nan


TORQUE = "motor convention: + motoring, − braking"

NO_RESERVE = (
    "the reserve brake takes over only under foc.regen_bound = power, where the main motor can no "
    "longer brake with its input power <= 0; the other bounds (and plug, which has no vehicle) "
    "brake electrically to the stop"
)


def _has_vehicle(v: RunView) -> bool:
    return v.drive.vehicle is not None


NO_VEHICLE = "the plug scenario has no vehicle (a constant load on the shaft)"


def _braking_torque(v: RunView) -> float:
    """The most negative total electric torque while braking (N m), the tyres' largest load."""
    return v.extreme("T_e_total_Nm", "min", v.braking)


def _tyre_force(v: RunView) -> float:
    return tyre_force(v.drive.vehicle, _braking_torque(v))


def _adhesion_use(v: RunView, road: str) -> float:
    return adhesion_use(v.drive.vehicle, _braking_torque(v), road)


def _charge_rating(v: RunView) -> float:
    limit = current_limits("main" if _has_vehicle(v) else "aux").charge
    return -min(v.extreme("i_batt_A", "min", v.braking), 0.0) / limit


def _takeover_speed(v: RunView) -> float:
    assert v.takeover is not None
    return v.state(v.takeover[1], "shaft.omega_r") / v.drive.pole_pairs


def _has_reserve(v: RunView) -> bool:
    return v.takeover is not None


REGISTRY: tuple[Metric, ...] = (
    Metric("t_brake_s", "s", "brake command time", fn=lambda v: v.t_brake),
    Metric(
        "t_stop_s", "s", "supply cut at standstill (omega_m falls through omega_stop)", fn=lambda v: v.t_stop
    ),
    Metric(
        "braking_duration_s",
        "s",
        "time from the brake command to the stop",
        fn=lambda v: v.t_stop - v.t_brake,
    ),
    Metric(
        "stopping_distance_m",
        "m",
        "distance the vehicle covers while braking (shaft angle through the drive line)",
        fn=lambda v: vehicle_speed(v.drive.vehicle, v.change("shaft.theta_m")),
        applies=_has_vehicle,
        absent=NO_VEHICLE,
    ),
    Metric(
        "torque_peak_braking_nm",
        "N m",
        "most negative total torque while braking",
        TORQUE,
        fn=lambda v: v.extreme("T_e_total_Nm", "min", v.braking),
    ),
    Metric(
        "torque_peak_braking_main_nm",
        "N m",
        "most negative main-motor torque while braking",
        TORQUE,
        fn=lambda v: _min_or_nan(v, "main", "T_e_main_Nm"),
    ),
    Metric(
        "torque_peak_braking_aux_nm",
        "N m",
        "most negative auxiliary-motor torque while braking",
        TORQUE,
        fn=lambda v: _min_or_nan(v, "aux", "T_e_aux_Nm"),
    ),
    Metric(
        "i_s_peak_braking_a",
        "A",
        "largest stator current (phase peak, |i_qs + j i_ds|) of the braking machine while braking",
        fn=lambda v: v.extreme(f"i_s_{v.braking_key}_A", "max", v.braking),
    ),
    Metric(
        "i_batt_peak_charge_a",
        "A",
        "largest charging current while braking (≤ 0)",
        BATTERY_SIGN,
        fn=lambda v: min(v.extreme("i_batt_A", "min", v.braking), 0.0),
    ),
    Metric(
        "i_batt_peak_discharge_a",
        "A",
        "largest discharge current while braking (≥ 0)",
        BATTERY_SIGN,
        fn=_peak_discharge,
    ),
    Metric(
        "i_rated_ratio",
        "-",
        "peak discharge current / base current of the braking machine",
        fn=lambda v: _peak_discharge(v) / v.braking_machine.dq.p.I_b,
    ),
    Metric(
        "p_batt_peak_charge_w",
        "W",
        "largest charging power while braking (≤ 0)",
        BATTERY_SIGN,
        fn=lambda v: min(v.extreme("p_batt_W", "min", v.braking), 0.0),
    ),
    Metric(
        "v_batt_min_v",
        "V",
        "lowest battery voltage of the run",
        fn=lambda v: v.extreme("v_batt_V", "min", v.every),
        display=VOLTAGE,
    ),
    Metric(
        "v_batt_max_v",
        "V",
        "highest battery voltage of the run",
        fn=lambda v: v.extreme("v_batt_V", "max", v.every),
        display=VOLTAGE,
    ),
    Metric(
        "v_batt_min_braking_v",
        "V",
        "lowest battery voltage while braking",
        fn=lambda v: v.extreme("v_batt_V", "min", v.braking),
        display=VOLTAGE,
    ),
    Metric(
        "v_batt_max_braking_v",
        "V",
        "highest battery voltage while braking",
        fn=lambda v: v.extreme("v_batt_V", "max", v.braking),
        display=VOLTAGE,
    ),
    Metric(
        "v_batt_before_brake_v",
        "V",
        "battery voltage just before the brake",
        fn=lambda v: float(v.before["v_batt_V"][-1]),
        display=VOLTAGE,
    ),
    Metric(
        "v_batt_end_v",
        "V",
        "battery voltage at the end of the output window",
        fn=lambda v: float(v.columns["v_batt_V"][-1]),
        display=VOLTAGE,
    ),
    Metric(
        "soc_initial_pct",
        "%",
        "state of charge at t = 0",
        fn=lambda v: float(v.columns["soc_pct"][0]),
        display=SOC,
    ),
    Metric(
        "soc_start_pct", "%", "state of charge at the brake", fn=lambda v: _soc(v, v.y_brake), display=SOC
    ),
    Metric(
        "soc_end_pct",
        "%",
        "state of charge at the end",
        fn=lambda v: float(v.columns["soc_pct"][-1]),
        display=SOC,
    ),
    Metric(
        "soc_change_pct",
        "%",
        "SOC at the end minus SOC at the brake",
        "+ the battery gained charge",
        fn=lambda v: float(v.columns["soc_pct"][-1]) - _soc(v, v.y_brake),
        display=SOC_CHANGE,
    ),
    Metric(
        "slip_initial",
        "-",
        "slip of the braking machine just before the brake",
        fn=lambda v: float(v.before[f"slip_{v.braking_key}"][-1]),
        display=SLIP,
    ),
    Metric(
        "energy_to_battery_j",
        "J",
        "net energy into the battery terminals while braking",
        "+ the battery is charged",
        fn=lambda v: -(_e_batt(v, v.y_stop) - _e_batt(v, v.y_brake)),
    ),
    Metric(
        "energy_loss_main_j",
        "J",
        "main motor: copper losses while braking + magnetic energy left at the stop",
        fn=lambda v: _energy_loss(v, "main"),
    ),
    Metric(
        "energy_loss_aux_j",
        "J",
        "auxiliary motor: copper losses while braking + magnetic energy left at the stop",
        fn=lambda v: _energy_loss(v, "aux"),
    ),
    Metric(
        "omega_m_brake_rad_s",
        "rad/s",
        "shaft (mechanical) speed at the brake command: the speed the stop starts from",
        fn=lambda v: v.state(v.y_brake, "shaft.omega_r") / v.drive.pole_pairs,
    ),
    Metric(
        "i_batt_charge_rating",
        "-",
        "largest charging current while braking / the pack's charge limit "
        "(hbrake.model.battery.current_limits; the 460 V pack, the 220 V one in plug)",
        "+ a magnitude: above 1 the pack is charged beyond its rating",
        fn=_charge_rating,
    ),
    Metric(
        "tyre_force_peak_n",
        "N",
        "largest braking force at the tyres of the braked axle: the most negative total electric "
        "torque x g_dr eta_dr / r_w (hbrake.model.tyre)",
        "+ a magnitude",
        fn=_tyre_force,
        applies=_has_vehicle,
        absent=NO_VEHICLE,
    ),
    Metric(
        "adhesion_use_dry",
        "-",
        "tyre_force_peak_n / (mu_dry N_axle): share of a dry road's adhesion the braked axle uses",
        "above 1 the wheel locks",
        fn=lambda v: _adhesion_use(v, "dry"),
        applies=_has_vehicle,
        absent=NO_VEHICLE,
    ),
    Metric(
        "adhesion_use_wet",
        "-",
        "tyre_force_peak_n / (mu_wet N_axle): share of a wet road's adhesion the braked axle uses",
        "above 1 the wheel locks",
        fn=lambda v: _adhesion_use(v, "wet"),
        applies=_has_vehicle,
        absent=NO_VEHICLE,
    ),
    Metric(
        "wheel_lock_dry",
        "-",
        "1 if the electric brakes would lock the braked wheels on a dry road (adhesion_use_dry > 1), else 0",
        fn=lambda v: float(_adhesion_use(v, "dry") > 1.0),
        applies=_has_vehicle,
        absent=NO_VEHICLE,
        display=EXACT,
    ),
    Metric(
        "wheel_lock_wet",
        "-",
        "1 if the electric brakes would lock the braked wheels on a wet road (adhesion_use_wet > 1), else 0",
        fn=lambda v: float(_adhesion_use(v, "wet") > 1.0),
        applies=_has_vehicle,
        absent=NO_VEHICLE,
        display=EXACT,
    ),
    Metric(
        "energy_kinetic_at_brake_j",
        "J",
        "kinetic energy of rotors and vehicle at the brake",
        fn=lambda v: float(v.drive.stored_energies(v.y_brake)["kinetic"]),
    ),
    Metric("energy_drive_line_j", "J", "drive-line loss while braking", fn=lambda v: v.change("ledger.E_dl")),
    Metric(
        "energy_load_j",
        "J",
        "work against the road load (or the constant load) while braking",
        fn=lambda v: v.change("ledger.E_load"),
    ),
    Metric(
        "energy_mech_brake_j",
        "J",
        "energy the reserve (mechanical) brake dissipates while braking",
        fn=lambda v: v.change("ledger.E_mech"),
        applies=_has_reserve,
        absent=NO_RESERVE,
    ),
    Metric(
        "omega_m_takeover_rad_s",
        "rad/s",
        "shaft speed at which the reserve brake takes over from the main motor",
        fn=_takeover_speed,
        applies=_has_reserve,
        absent=NO_RESERVE,
    ),
    Metric(
        "energy_coupling_mismatch_j",
        "J",
        "battery terminal energy − machine input energy over the run (0 for power coupling)",
        fn=lambda v: v.ledger["coupling_mismatch_j"],
        kind="numerics",
        display=MISMATCH,
    ),
    Metric(
        "energy_coupling_mismatch_braking_j",
        "J",
        "the same while braking",
        fn=lambda v: v.ledger_braking["coupling_mismatch_j"],
        kind="numerics",
        display=MISMATCH,
    ),
    Metric(
        "ledger_residual",
        "-",
        "relative energy-balance residual of the run",
        fn=lambda v: v.ledger["residual"],
        kind="numerics",
        display=ROUND_OFF,
    ),
    Metric(
        "rhs_evaluations",
        "-",
        "solver work: right-hand-side evaluations (scipy) or accepted steps (idaklu)",
        fn=lambda v: v.evaluations,
        kind="numerics",
        display=EXACT,
    ),
    Metric(
        "t_rated_speed_s",
        "s",
        "free acceleration: first time at 99 % of the RMF speed",
        group="free_acceleration",
    ),
    Metric("omega_rmf_rad_s", "rad/s", "free acceleration: frame (RMF) speed", group="free_acceleration"),
    Metric(
        "torque_at_sync_nm",
        "N m",
        "free acceleration: torque at the end (synchronous speed)",
        TORQUE,
        group="free_acceleration",
        display=AT_ZERO,
    ),
    Metric(
        "omega_r_final_rad_s", "rad/s", "free acceleration: rotor speed at the end", group="free_acceleration"
    ),
)
"""Every scalar result of the package."""

BY_NAME = {m.name: m for m in REGISTRY}


def names(group: str = "braking") -> tuple[str, ...]:
    """Metric names of ``group`` (``braking`` or ``free_acceleration``).

    Parameters
    ----------
    group : str, optional
        ``braking`` or ``free_acceleration``.

    Returns
    -------
    tuple of str
        In registry order.
    """
    return tuple(m.name for m in REGISTRY if m.group == group)


def result_names() -> tuple[str, ...]:
    """Names of the braking metrics of kind ``result`` (those the paths and runs are compared
    on; not the ``numerics``).

    Returns
    -------
    tuple of str
        In registry order.
    """
    return tuple(m.name for m in REGISTRY if m.fn is not None and m.kind == "result")


def _value(m: Metric, view: RunView) -> float | int:
    """The metric ``m`` of the run (NaN where it does not apply)."""
    assert m.fn is not None
    value = m.fn(view) if m.applies is None or m.applies(view) else math.nan
    return value if isinstance(value, int) else float(value)


def compute_located(view: RunView, locate: Callable[[], None]) -> dict[str, float | int]:
    """Every braking metric of a run, its peaks located on the solution: a first pass
    computes every metric, noting those that read a peak (:attr:`RunView.extreme`, which
    returns the grid's extreme and records the search it needs until ``locate`` runs the
    recorded searches together); then those are computed again (the others read nothing
    that ``locate`` changes).

    Parameters
    ----------
    view : RunView
        The run (its ``extreme`` a :class:`hbrake.scenarios.output.Peaks`).
    locate : callable
        Runs the recorded searches (:meth:`hbrake.scenarios.output.Peaks.locate`).

    Returns
    -------
    dict
        Metric name to value (NaN where the metric does not apply), in registry order; units
        in :data:`REGISTRY`.
    """
    readers: set[str] = set()
    reading = [""]

    def noted(column: str, kind: str, rows: slice) -> float:
        readers.add(reading[0])
        return view.extreme(column, kind, rows)

    first = dataclasses.replace(view, extreme=noted)
    out: dict[str, float | int] = {}
    for m in REGISTRY:
        if m.fn is not None:
            reading[0] = m.name
            out[m.name] = _value(m, first)
    locate()
    for m in REGISTRY:
        if m.name in readers:
            out[m.name] = _value(m, view)
    return out


def precision_text(p: Precision) -> str:
    """A precision in words (the metrics page).

    Parameters
    ----------
    p : hbrake.display.Precision

    Returns
    -------
    str
    """
    if p == EXACT:
        return "exact"
    words = [f"{p.sig} significant digits"] if p.sig else []
    if p.resolution:
        words.append(f"to {p.resolution:g}")
    if p.bound:
        words.append(f"'< {p.bound:g}' below {p.bound:g}")
    return ", ".join(words)


def precision(name: str, rtol: float | None = None) -> Precision:
    """The display precision of the metric ``name`` in a run at tolerance ``rtol``: the registry's
    (chosen for the reference path's default tolerance), with at most :data:`LOOSE_SIG` digits
    when ``rtol`` is looser than that.

    Parameters
    ----------
    name : str
        A metric of :data:`REGISTRY`.
    rtol : float, optional
        The run's tolerance (default: the reference path's).

    Returns
    -------
    hbrake.display.Precision
    """

    p = BY_NAME[name].display
    if rtol is not None and rtol > DEFAULT_RTOL["scipy"] and p.sig > LOOSE_SIG:
        return dataclasses.replace(p, sig=LOOSE_SIG)
    return p


def text(name: str, x: float, rtol: float | None = None) -> str:
    """The metric ``name``'s value ``x`` as text at its display precision (:func:`precision`).

    Parameters
    ----------
    name : str
        A metric of :data:`REGISTRY`.
    x : float
    rtol : float, optional
        The run's tolerance (default: the reference path's).

    Returns
    -------
    str
    """
    return display_text(x, precision(name, rtol), name)


def precision_table(spread_dir) -> pd.DataFrame:
    """Each metric's display precision beside its measured cross-environment spread (the book's
    metrics page).

    Parameters
    ----------
    spread_dir : str or pathlib.Path
        The folder of ``metrics_<engine>.csv`` (``data/spread/``, made by ``benchmarks/spread.py``).

    Returns
    -------
    pandas.DataFrame
        Indexed by metric: ``shown at``, and per engine the largest relative spread over the
        invariant suite's variants and the variant where it was largest (as text).
    """

    # deferred: pandas adds ~0.4 s to an import (benchmarks/imports.py); only the tables need it
    import pandas as pd

    out = pd.DataFrame(
        {"shown at": {m.name: precision_text(m.display) for m in REGISTRY if m.fn is not None}}
    )

    for engine in ENGINES:
        path = Path(spread_dir) / f"metrics_{engine}.csv"
        if path.is_file():
            t = pd.read_csv(path, index_col="metric", keep_default_na=False)
            rel = pd.to_numeric(t.spread_rel)
            out[f"spread, {engine} (relative)"] = rel.map(
                lambda x: display_text(x, Precision(sig=2), "spread")
            )
            out[f"largest in ({engine})"] = t.worst
    return out.fillna("")


def table() -> pd.DataFrame:
    """The registry as a table (for the book).

    Returns
    -------
    pandas.DataFrame
        One row per metric: name, unit, meaning, sign, group, kind, when missing, precision shown.
    """
    # deferred: pandas adds ~0.4 s to an import (benchmarks/imports.py); only the tables need it
    import pandas as pd

    return pd.DataFrame(
        [
            {
                "metric": m.name,
                "unit": m.unit,
                "meaning": m.meaning,
                "sign": m.sign,
                "group": m.group,
                "kind": m.kind,
                "missing when": m.absent,
                "shown at": precision_text(m.display),
            }
            for m in REGISTRY
        ]
    )
