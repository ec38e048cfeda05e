"""Pareto fronts of a sweep: the rows no other row beats in every objective (issue 25, point 5).

An *objective* is a braking metric of :data:`hbrake.scenarios.metrics.REGISTRY` with a direction, ``min``
or ``max`` (``NAME:min``). Signs are the registry's: a charge current is negative, so a smaller
peak charge current in magnitude is ``i_batt_peak_charge_a:max``; the net energy to the battery
is positive when it is charged, so more of it is ``energy_to_battery_j:max``.

Row ``a`` *dominates* row ``b`` when ``a`` is at least as good in every objective and better in
one; the *front* is the set of rows no row dominates (:func:`non_dominated`; equal rows are both
on it). Before the front is taken, :func:`front` leaves out, and counts:

* the rows whose run failed (``status`` not ``ok``);
* the rows that lock the braked wheels on the chosen road (``wheel_lock_dry`` or
  ``wheel_lock_wet`` is 1: :mod:`hbrake.model.tyre`); such a design does not brake as computed;
* the rows where an objective is missing (NaN, e.g. a metric that does not apply).

``hbrake pareto SCENARIO --from SWEEP --objectives ...`` (:mod:`hbrake.cli.pareto`) and the design
chapter (``book/design.ipynb``) call :func:`front`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from hbrake.errors import ParameterError
from hbrake.model.tyre import NO_ROAD
from hbrake.model.tyre import ROADS as TYRE_ROADS
from hbrake.scenarios import metrics

SENSES = ("min", "max")
ROADS = (*TYRE_ROADS, NO_ROAD)
"""The road whose wheel-lock flag leaves rows out (``none``: no row is left out for it)."""
BLOCK = 512
"""Rows compared at once in :func:`non_dominated` (bounded memory: ``BLOCK × n × k`` booleans)."""


@dataclass(frozen=True)
class Objective:
    """One objective: a metric and the direction in which it is better."""

    name: str
    sense: str

    @property
    def sign(self) -> float:
        """+1 for ``min``, -1 for ``max``: ``sign × value`` is minimised."""
        return 1.0 if self.sense == "min" else -1.0

    def __str__(self) -> str:
        return f"{self.name}:{self.sense}"


def parse_objectives(text: str) -> tuple[Objective, ...]:
    """``NAME:min,NAME:max,…`` as objectives, each a braking metric of the registry.

    Parameters
    ----------
    text : str
        Comma-separated ``NAME:SENSE`` pairs, ``SENSE`` ``min`` or ``max``.

    Returns
    -------
    tuple of Objective

    Raises
    ------
    hbrake.errors.ParameterError
        An unknown metric, a direction other than min/max, a metric named twice, or none (one line).
    """
    out: list[Objective] = []
    for part in [p.strip() for p in text.split(",")]:
        name, sep, sense = part.partition(":")
        where = f"--objectives {text!r}"
        if not sep or not name:
            raise ParameterError(f"{where}: {part!r} is not NAME:min or NAME:max")
        m = metrics.BY_NAME.get(name)
        if m is None or m.fn is None:
            known = "a braking metric of hbrake.scenarios.metrics"
            raise ParameterError(f"{where}: unknown metric {name!r} ({known})")
        if sense not in SENSES:
            raise ParameterError(f"{where}: direction {sense!r} of {name}: allowed min, max")
        if name in [o.name for o in out]:
            raise ParameterError(f"{where}: {name} is named twice")
        out.append(Objective(name, sense))
    return tuple(out)


def non_dominated(values: np.ndarray) -> np.ndarray:
    """Which rows of ``values`` (rows × objectives, every objective minimised) no row dominates.

    Parameters
    ----------
    values : numpy.ndarray
        Finite values, shape ``(n, k)``.

    Returns
    -------
    numpy.ndarray
        Boolean mask of length ``n``: True on the front.
    """
    v = np.asarray(values, float)
    if v.ndim != 2:
        raise ValueError("values must be a 2-D array (rows x objectives)")
    n = len(v)
    keep = np.ones(n, bool)
    for start in range(0, n, BLOCK):
        b = v[start : start + BLOCK]  # the rows tested here, against every row
        le = np.all(v[None, :, :] <= b[:, None, :], axis=2)
        lt = np.any(v[None, :, :] < b[:, None, :], axis=2)
        keep[start : start + BLOCK] = ~np.any(le & lt, axis=1)
    return keep


def dominators(values: np.ndarray, point: np.ndarray) -> np.ndarray:
    """Which rows of ``values`` dominate ``point`` (every objective minimised).

    Parameters
    ----------
    values : numpy.ndarray
        Shape ``(n, k)``.
    point : numpy.ndarray
        Shape ``(k,)``.

    Returns
    -------
    numpy.ndarray
        Boolean mask of length ``n``.
    """
    v, p = np.asarray(values, float), np.asarray(point, float)
    return np.asarray(np.all(v <= p, axis=1) & np.any(v < p, axis=1))


def minimised(frame: pd.DataFrame, objectives: tuple[Objective, ...]) -> np.ndarray:
    """The objectives' columns of ``frame`` turned into minimised values (``sign × value``)."""
    return np.column_stack([o.sign * frame[o.name].to_numpy(float) for o in objectives])


@dataclass
class Front:
    """The non-dominated rows of a table and what was left out before it was taken."""

    rows: pd.DataFrame
    """The front's rows (the table's columns; its index kept)."""
    objectives: tuple[Objective, ...]
    total: int
    """Rows of the table (after ``where``)."""
    failed: int
    locked: int
    """Rows left out because they lock the wheels on :attr:`road`."""
    missing: int
    """Rows left out because an objective is NaN."""
    road: str
    candidates: pd.DataFrame = field(repr=False, default_factory=pd.DataFrame)
    """The rows the front was taken over (neither failed, locking nor missing)."""

    def counts(self) -> dict[str, int | str]:
        """The counts as a JSON-ready mapping."""
        return {
            "rows": self.total,
            "failed": self.failed,
            "wheel_lock": self.locked,
            "road": self.road,
            "missing_objective": self.missing,
            "candidates": len(self.candidates),
            "front": len(self.rows),
        }


def lock_column(road: str) -> str | None:
    """The wheel-lock metric of ``road`` (``None`` for ``none``)."""
    if road not in ROADS:
        raise ParameterError(f"--road {road!r}: allowed {', '.join(ROADS)}")
    return None if road == "none" else f"wheel_lock_{road}"


def _where(frame: pd.DataFrame, where: dict[str, str] | None) -> pd.DataFrame:
    for key, value in (where or {}).items():
        if key not in frame.columns:
            raise ParameterError(f"--where {key}={value}: {key!r} is not a column of the sweep")
        col = frame[key]
        if col.dtype == object or pd.api.types.is_string_dtype(col):
            levels = sorted(set(col.astype(str)))
            if value not in levels:
                raise ParameterError(f"--where {key}={value}: allowed {', '.join(levels)}")
            frame = frame[col.astype(str) == value]
        else:
            try:
                x = float(value)
            except ValueError:
                raise ParameterError(f"--where {key}={value}: {key} is numeric, {value!r} is not") from None
            held = col.to_numpy(float) == x
            if not held.any():
                raise ParameterError(
                    f"--where {key}={value}: no row has {key} = {value} (a continuous input is sampled, "
                    "not set: equality selects a choice or a value the sweep holds)"
                )
            frame = frame[held]
    return frame


def front(
    frame: pd.DataFrame,
    objectives: tuple[Objective, ...] | str,
    scenario: str | None = None,
    road: str = "dry",
    where: dict[str, str] | None = None,
) -> Front:
    """The front of a sweep table (module docstring).

    Parameters
    ----------
    frame : pandas.DataFrame
        A sweep table (:func:`hbrake.analysis.sweep.run` or :func:`hbrake.analysis.sweep.load`).
    objectives : tuple of Objective or str
        The objectives, or their text (:func:`parse_objectives`).
    scenario : str, optional
        The scenario the sweep must be of (its ``attrs["sweep"]["scenario"]``).
    road : str
        ``dry`` (default), ``wet`` or ``none``: the wheel-lock flag that leaves rows out.
    where : dict, optional
        ``{column: value}``: keep only these rows first (e.g. one machine choice).

    Returns
    -------
    Front

    Raises
    ------
    hbrake.errors.ParameterError
        A sweep of another scenario, an objective or flag the table has no column for (one line).
    """
    objs = parse_objectives(objectives) if isinstance(objectives, str) else tuple(objectives)
    if not objs:
        raise ParameterError("--objectives: name at least one NAME:min or NAME:max")
    spec = frame.attrs.get("sweep", {})
    if scenario is not None and spec.get("scenario") != scenario:
        raise ParameterError(f"the sweep is of scenario {spec.get('scenario')!r}, not {scenario!r}")
    lock = lock_column(road)
    for name in [o.name for o in objs] + ([lock] if lock else []) + ["status"]:
        if name not in frame.columns:
            raise ParameterError(f"the sweep has no column {name!r} (made before the metric existed?)")
    table = _where(frame, where)
    ok = table["status"] == "ok"
    locked = ok & (table[lock].to_numpy(float) == 1.0) if lock else ok & False
    values = minimised(table, objs)
    finite = np.isfinite(values).all(axis=1)
    cand_mask = ok.to_numpy() & ~np.asarray(locked) & finite
    cand = table[cand_mask]
    on = non_dominated(values[cand_mask]) if len(cand) else np.zeros(0, bool)
    return Front(
        rows=cand[on],
        objectives=objs,
        total=len(table),
        failed=int((~ok).sum()),
        locked=int(np.asarray(locked).sum()),
        missing=int((ok.to_numpy() & ~np.asarray(locked) & ~finite).sum()),
        road=road,
        candidates=cand,
    )
