"""The values the thesis reports, and the comparison of ours with them.

The figure images of the thesis are not available, so the "digitised figures" are the
numbers its prose states about Figs 2.16–2.17 (§2.3.2), 3.2–3.6 (§3.2.2), 3.13–3.19
(§3.3.3) and 4.2–4.7 (§4.3). They live in ``data/thesis_values.csv``, one row per
stated value, with the verbatim quote. Columns:

``id``, ``figure``, ``section``, ``scenario``, ``quantity``, ``value``, ``unit``
    what the thesis states, in the unit of the metric it is compared with
    (−50 kW is stored as −50000 W, 2 percent slip as 0.02).
``reading``
    the kind of reading, one of :data:`READINGS`: ``peak`` (an extreme of a transient,
    maximum or minimum), ``final``, ``initial``, ``crossing_time`` (time of an event),
    ``level`` (a plateau or an input), ``approximate`` (the thesis hedges: "around",
    "about"), ``ratio``, ``change`` (a difference of two stated values, e.g. an SOC
    change; the quote cites both numbers) and ``lower_bound`` ("more than 3 s").
``metric``
    the name of our computed value (:data:`SCENARIO_METRICS` or
    :data:`FREE_ACCELERATION_METRICS`), or a difference of two of them
    (``soc_end_pct - soc_start_pct``), or empty when none of ours corresponds.
``tolerance``
    optional relative tolerance overriding :data:`TOLERANCE` where the printed
    precision of the thesis's number is coarser than the default (e.g. an SOC change
    of 0.03 points from two values printed to 0.01 %).
``quote``
    the thesis's words, verbatim; several fragments are joined by ``" … "``.
``note``
    how an ambiguous statement was encoded.
``kind``, ``kind_reason``
    what a match would show, one of :data:`KINDS`, and why: ``simulation input`` (a value
    our runs apply, such as a brake command time or an initial SOC: reading it back checks
    the wiring, not the model), ``model identity`` (a value any induction-machine model
    reproduces, such as zero torque at synchronous speed) or ``substantive`` (an outcome
    of the model and its inputs). The counts the book quotes count substantive rows.
``group``
    rows that are one value (:func:`groups`): they measure the same instant (``plug_t_stop``
    and ``plug_t_v_restore``), or one is another less an input (``plug_braking_duration`` is
    ``plug_t_stop`` less the brake command; an SOC change is the end level less the starting
    SOC the scenario applies), or repeats it (``regen_torque_peak_4_3``). Empty: the row is a
    group of its own. A group has at least two rows, of one scenario and one kind, and its
    name is no other row's id. The counts count groups; the calibration keeps a group on one
    side of its fit/judge split.

Absolute SOC levels carry no metric: the scenarios take their initial SOC from these
very values (``data/scenario_thesis.toml``), so comparing levels would be circular; the
SOC *change* rows carry the comparison. Likewise a value the thesis states as a rise or a
dip ("increases to 518 V", "dropped to 200 V") is compared as a change from the level
before (rows ``plug_v_batt_drop`` and ``hyb_v_batt_rise``), not as a level: a level band
around a level that hardly moves says nothing about the movement.
"""

from __future__ import annotations

import math
import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from hbrake._validate import DATA_DIR, check_range
from hbrake.display import Number as N
from hbrake.errors import ParameterError
from hbrake.model.dq import DqModel
from hbrake.model.machine import thesis_table_iii
from hbrake.scenarios import metrics as metric_registry
from hbrake.solve.fixed_supply import simulate_fixed_supply

THESIS_VALUES_CSV = DATA_DIR / "thesis_values.csv"

COLUMNS = (
    "id",
    "figure",
    "section",
    "scenario",
    "quantity",
    "value",
    "unit",
    "reading",
    "metric",
    "tolerance",
    "quote",
    "note",
    "kind",
    "kind_reason",
    "group",
)
"""Columns of ``data/thesis_values.csv``, in order."""

REQUIRED = (
    "id",
    "figure",
    "section",
    "scenario",
    "quantity",
    "value",
    "unit",
    "reading",
    "quote",
    "kind",
    "kind_reason",
)
"""Columns that must not be empty in any row."""

#: The scenarios the thesis values are stated for (``scenario`` column).
SCENARIOS = ("free_acceleration", "plug", "regen", "hybrid")

#: The kinds of reading of a thesis value (``reading`` column).
READINGS = (
    "peak",
    "final",
    "initial",
    "crossing_time",
    "level",
    "approximate",
    "ratio",
    "change",
    "lower_bound",
)

#: What a thesis row's match shows (``kind`` column); only ``substantive`` rows are counted.
KINDS = ("simulation input", "model identity", "substantive")
SUBSTANTIVE = "substantive"

SCENARIO_METRICS = metric_registry.names("braking")
"""Metric names of a braking scenario's ``metrics`` dict (from :mod:`hbrake.scenarios.metrics`)."""

FREE_ACCELERATION_METRICS = metric_registry.names("free_acceleration")
"""Metric names returned by :func:`free_acceleration_metrics` (from :mod:`hbrake.scenarios.metrics`)."""

METRICS = SCENARIO_METRICS + FREE_ACCELERATION_METRICS

# Tolerance policy: the relative band |ours/thesis − 1| within which a value counts as
# reproduced. 5 % for values the thesis states plainly (it reads them off its own plots
# and prints 2–3 significant figures); 10 % where it hedges ("around", "about") and for
# ratios, which it states only as a rounded "around N times". A row's `tolerance` column
# widens this where the printed precision is coarser (half a unit of the last printed
# digit over the value; for a change, the ±0.01 point of two values printed to 0.01 %).
# `lower_bound` rows are reproduced when ours exceeds the bound, so have no band.
#: Relative tolerance of the comparison for each kind of reading.
TOLERANCE = {
    "peak": 0.05,
    "level": 0.05,
    "final": 0.05,
    "initial": 0.05,
    "crossing_time": 0.05,
    "change": 0.05,
    "approximate": 0.10,
    "ratio": 0.10,
    "lower_bound": 0.0,
}

# Where the thesis value is 0 a ratio is undefined: ours is reproduced within this
# absolute band (per unit). 0.1 N m is under 1 % of the 3-hp machine's base torque
# (11.9 N m, Table III); the others are well below the resolution of the thesis's plots.
#: Absolute tolerance, by unit, for thesis values of zero.
ZERO_ATOL = {"N m": 0.1, "rad/s": 0.5, "V": 1.0, "A": 0.5, "W": 50.0, "s": 0.01, "%": 0.005, "-": 0.005}

# "Qualitative": the claim's sign/direction holds but not within tolerance, defined as
# same sign and within a factor of 2 (0.5 <= ours/thesis <= 2).
QUALITATIVE_FACTOR = 2.0

VERDICTS = ("reproduced", "qualitative", "not reproduced", "not compared")
"""The verdicts of a compared thesis value (:func:`compare`)."""

_GROUP = re.compile(r"^[a-z][a-z0-9_]*$")

_EXPR = re.compile(r"^\s*([A-Za-z_]\w*)\s*(?:([-+])\s*([A-Za-z_]\w*)\s*)?$")


def parse_metric(expr: str) -> tuple[str, ...]:
    """Split a metric expression into ``(name,)`` or ``(name_a, op, name_b)``.

    Raise :class:`ParameterError <hbrake.errors.ParameterError>` for any other form or an unknown name.

    Parameters
    ----------
    expr : str
        A metric name of :mod:`hbrake.scenarios.metrics`, or two joined by ``/`` or ``-``
        (``metric`` column of ``data/thesis_values.csv``).

    Returns
    -------
    tuple of str
        ``(name,)`` or ``(name_a, op, name_b)``.
    """
    m = _EXPR.match(expr)
    if not m:
        raise ParameterError(f"metric {expr!r} is not a metric name or 'name_a - name_b'")
    a, op, b = m.groups()
    names = (a,) if op is None else (a, b)
    for n in names:
        if n not in METRICS:
            raise ParameterError(f"metric {n!r} is unknown (allowed: {', '.join(METRICS)})")
    return (a,) if op is None else (a, op, b)


def evaluate_metric(expr: str, metrics: dict) -> float:
    """Value of a metric expression from a ``metrics`` dict; NaN if a name is missing.

    Parameters
    ----------
    expr : str
        A metric expression (:func:`parse_metric`).
    metrics : dict
        Metric name to value, e.g. :attr:`hbrake.scenarios.Result.metrics
        <hbrake.scenarios.runner.Result.metrics>`.

    Returns
    -------
    float
    """
    parts = parse_metric(expr)

    def get(name):
        x = metrics.get(name, math.nan)
        return math.nan if x is None else float(x)

    if len(parts) == 1:
        return get(parts[0])
    a, op, b = parts
    return get(a) - get(b) if op == "-" else get(a) + get(b)


def thesis_values(path: Path | str | None = None) -> pd.DataFrame:
    """Load and validate ``data/thesis_values.csv`` (or ``path``).

    ``value`` and ``tolerance`` are floats (``tolerance`` NaN when empty); all other
    columns are strings. A malformed file raises :class:`ParameterError <hbrake.errors.ParameterError>`
    naming the
    file, the row ``id`` and the column.

    Parameters
    ----------
    path : pathlib.Path or str, optional
        The file; ``data/thesis_values.csv`` by default.

    Returns
    -------
    pandas.DataFrame
        One row per thesis value, the columns :data:`COLUMNS`.
    """
    path = Path(path) if path is not None else THESIS_VALUES_CSV
    try:
        df = pd.read_csv(path, dtype=str, keep_default_na=False, encoding="utf-8")
    except FileNotFoundError:
        raise ParameterError(f"{path}: file not found") from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise ParameterError(f"{path}: not a valid CSV file: {exc}") from None
    missing = [c for c in COLUMNS if c not in df.columns]
    if missing:
        raise ParameterError(f"{path}: missing column {missing[0]!r} (columns: {', '.join(COLUMNS)})")
    unknown = [c for c in df.columns if c not in COLUMNS]
    if unknown:
        raise ParameterError(f"{path}: unknown column {unknown[0]!r} (columns: {', '.join(COLUMNS)})")
    df = df[list(COLUMNS)].apply(lambda s: s.str.strip())

    values, tolerances = [], []
    for n, row in df.iterrows():
        where = f"{path}: row {n + 2} (id {row['id']!r})"
        for col in REQUIRED:
            if row[col] == "":
                raise ParameterError(f"{where}, column {col!r}: empty")
        if row["scenario"] not in SCENARIOS:
            raise ParameterError(
                f"{where}, column 'scenario': {row['scenario']!r} not one of {', '.join(SCENARIOS)}"
            )
        if row["kind"] not in KINDS:
            raise ParameterError(f"{where}, column 'kind': {row['kind']!r} not one of {', '.join(KINDS)}")
        if row["reading"] not in READINGS:
            raise ParameterError(
                f"{where}, column 'reading': {row['reading']!r} not one of {', '.join(READINGS)}"
            )
        try:
            x = check_range("value", row["value"], unit=row["unit"])
            if not math.isfinite(x):
                raise ParameterError(f"value = {row['value']!r} is not finite")
            values.append(x)
        except ParameterError as exc:
            raise ParameterError(f"{where}, column 'value': {exc}") from None
        try:
            tolerances.append(
                math.nan if row["tolerance"] == "" else check_range("tolerance", row["tolerance"], 0.0, 1.0)
            )
        except ParameterError as exc:
            raise ParameterError(f"{where}, column 'tolerance': {exc}") from None
        if row["metric"]:
            try:
                parse_metric(row["metric"])
            except ParameterError as exc:
                raise ParameterError(f"{where}, column 'metric': {exc}") from None
            if values[-1] == 0.0 and row["reading"] != "lower_bound" and row["unit"] not in ZERO_ATOL:
                raise ParameterError(
                    f"{where}, column 'unit': {row['unit']!r} has no absolute "
                    f"tolerance for a zero value (ZERO_ATOL)"
                )
    dup = df["id"][df["id"].duplicated()]
    if len(dup):
        raise ParameterError(f"{path}: column 'id': duplicate id {dup.iloc[0]!r}")
    _check_groups(df, path)
    df["value"] = np.array(values, dtype=float)
    df["tolerance"] = np.array(tolerances, dtype=float)
    return df


def _check_groups(df: pd.DataFrame, path: Path) -> None:
    """The ``group`` column's rules (module docstring); a violation names the row and the rule."""
    ids = set(df["id"])
    for n, row in df.iterrows():
        g = row["group"]
        if not g:
            continue
        where = f"{path}: row {n + 2} (id {row['id']!r}), column 'group': {g!r}"
        members = df[df["group"] == g]
        if not _GROUP.match(g):
            raise ParameterError(f"{where} is not a lower-case name (letters, digits, '_')")
        if len(members) < 2:
            raise ParameterError(f"{where} has one row: leave it empty for a row of its own")
        for col in ("scenario", "kind"):
            first = members.iloc[0]
            if row[col] != first[col]:
                raise ParameterError(
                    f"{where} joins {col} {row[col]!r} to {first['id']!r}'s {first[col]!r}: "
                    f"a group has one {col}"
                )
        if g in ids and g not in set(members["id"]):
            raise ParameterError(f"{where} is the id of a row outside the group")


def group_of(values: pd.DataFrame) -> pd.Series:
    """Each row's group: its ``group`` column, or its own id where that is empty.

    Parameters
    ----------
    values : pandas.DataFrame
        :func:`thesis_values` or :func:`compare` (columns ``id`` and ``group``).

    Returns
    -------
    pandas.Series
        The group name of every row, on ``values``' index.
    """
    return values["group"].where(values["group"] != "", values["id"])


#: Order of the verdicts from worst to best: a group takes its worst compared member's.
_WORST_FIRST = ("not reproduced", "qualitative", "reproduced")


def groups(comparison: pd.DataFrame) -> pd.DataFrame:
    """One row per group of a :func:`compare` table (or a subset of it, e.g. :func:`substantive`).

    A group is one value: it is ``reproduced`` only if every compared member is, and takes the
    worst verdict of its compared members (``not compared`` when none is).

    Parameters
    ----------
    comparison : pandas.DataFrame
        A :func:`compare` table or a subset of its rows.

    Returns
    -------
    pandas.DataFrame
        ``group``, ``scenario``, ``kind``, ``members`` (ids joined by ``", "``), ``n_rows``,
        ``n_compared`` (members with a verdict) and ``verdict``, sorted by group.
    """
    out = []
    for g, rows in comparison.groupby(group_of(comparison), sort=True):
        seen = [v for v in rows["verdict"] if v != "not compared"]
        verdict = min(seen, key=_WORST_FIRST.index) if seen else "not compared"
        out.append(
            {
                "group": g,
                "scenario": rows["scenario"].iloc[0],
                "kind": rows["kind"].iloc[0],
                "members": ", ".join(rows["id"]),
                "n_rows": len(rows),
                "n_compared": len(seen),
                "verdict": verdict,
            }
        )
    cols = ["group", "scenario", "kind", "members", "n_rows", "n_compared", "verdict"]
    return pd.DataFrame(out, columns=cols)


def free_acceleration_metrics(t_end: float = 1.0, v_qs: float = 220.0, J: float | None = None) -> dict:
    """Free acceleration of the 3-hp machine (Table III) from rest, no load (§2.3.2).

    The thesis applies 220 V to the q axis and 0 V to the d axis in the synchronous
    frame at the rated frequency (377 rad/s), friction and windage neglected; we do the
    same (``v_qs = 220.0``, not the 179.6 V phase peak of a 220-V-rms line supply, which
    is what the amplitude-invariant transform would give). J is the register's
    ``machine_aux.J`` unless given (a sample of the robustness chapter gives its own).

    Returns ``omega_rmf_rad_s`` (the frame / RMF speed), ``t_rated_speed_s`` (first time
    the rotor reaches 99 % of the RMF speed: "attains the rated speed" read as 99 %,
    since the approach is asymptotic), ``omega_r_final_rad_s`` and ``torque_at_sync_nm``
    (both at ``t_end``, by which the rotor has settled at synchronous speed).

    Parameters
    ----------
    t_end : float, optional
        End of the run (s).
    v_qs : float, optional
        q-axis voltage (V).
    J : float, optional
        Inertia of the 3-hp machine (kg m^2); the register's ``machine_aux.J`` by default.

    Returns
    -------
    dict
        The four metrics above, by name.
    """

    # deferred: scipy.optimize adds ~0.4 s to an import (benchmarks/imports.py); only this search needs it
    from scipy.optimize import brentq

    p = thesis_table_iii()
    if J is not None:
        p = replace(p, J=check_range("J", J, 0.0, math.inf, low_open=True, unit="kg m^2"))
    t_end = check_range("t_end", t_end, 0.0, 60.0, low_open=True, unit="s")
    w_e = p.omega_b
    sol = simulate_fixed_supply(p, float(v_qs), 0.0, w_e, t_end)
    target = 0.99 * w_e  # "attains the rated speed": 99 % of the RMF speed
    t = np.linspace(0.0, t_end, 2001)
    w = sol.sol(t)[4]
    k = int(np.argmax(w >= target))
    if w[k] < target:
        t_rated = math.nan
    elif k == 0:
        t_rated = 0.0
    else:
        t_rated = brentq(lambda s: sol.sol(s)[4] - target, t[k - 1], t[k], xtol=1e-9)
    y = sol.y[:, -1]
    m = DqModel(p)
    F_qs, F_ds, F_qr, F_dr, w_r, _, _ = y
    i_qs, i_ds, _, _ = m.currents(F_qs, F_ds, F_qr, F_dr)
    return {
        "omega_rmf_rad_s": float(w_e),
        "t_rated_speed_s": float(t_rated),
        "omega_r_final_rad_s": float(w_r),
        "torque_at_sync_nm": float(m.torque(F_qs, F_ds, i_qs, i_ds)),
    }


def _verdict(reading: str, thesis: float, ours: float, tol: float, unit: str) -> tuple[float, str]:
    """(ratio, verdict) for one row."""
    if math.isnan(ours):
        return math.nan, "not compared"
    if thesis == 0.0:
        atol = ZERO_ATOL.get(unit, 0.0)
        return math.nan, "reproduced" if abs(ours) <= atol else "not reproduced"
    ratio = ours / thesis
    ok = ours > thesis if reading == "lower_bound" else abs(ratio - 1.0) <= tol
    if ok:
        return ratio, "reproduced"
    if 1.0 / QUALITATIVE_FACTOR <= ratio <= QUALITATIVE_FACTOR:
        return ratio, "qualitative"
    return ratio, "not reproduced"


def verdict_is_decided(reading: str, thesis: float, ours: float, tol: float, unit: str, rel: float) -> bool:
    """Whether a row's verdict stays the same when ``ours`` moves by ``rel`` relative either way
    (its deciding margin exceeds ``rel``: a stored verdict that may be compared exactly).

    Parameters
    ----------
    reading, thesis, tol, unit
        The row's reading, thesis value, tolerance and unit (``data/thesis_values.csv``).
    ours : float
        Our value.
    rel : float
        The relative agreement to expect (:func:`hbrake.display.agreement`).

    Returns
    -------
    bool
    """
    verdicts = {_verdict(reading, thesis, ours * f, tol, unit)[1] for f in (1.0 - rel, 1.0, 1.0 + rel)}
    return len(verdicts) == 1


def rule(reading: str, thesis: float, tol: float, unit: str, metric: str) -> str:
    """The verdict rule of one row, as :func:`compare` applies it, in words.

    Parameters
    ----------
    reading : str
        One of :data:`READINGS`.
    thesis : float
        The thesis's value.
    tol : float
        The row's relative tolerance.
    unit : str
        The row's unit (for the absolute band of a zero value, :data:`ZERO_ATOL`).
    metric : str
        The row's metric expression; empty when none of ours corresponds.

    Returns
    -------
    str
    """
    if not metric:
        return "not compared (the row's note in data/thesis_values.csv says why)"
    q = f"qualitative if ratio in [{1 / QUALITATIVE_FACTOR:g}, {QUALITATIVE_FACTOR:g}]"
    if thesis == 0.0:
        text = f"|ours| <= {ZERO_ATOL.get(unit, 0.0):g} {unit}"
    elif reading == "lower_bound":
        text = f"ours > thesis, {q}"
    else:
        text = f"|ours/thesis - 1| <= {N(100 * tol):.3g} %, {q}"
    return f"change {metric}: {text}" if reading == "change" else text


def compare(metrics_by_scenario: dict[str, dict], values: pd.DataFrame | None = None) -> pd.DataFrame:
    """Compare our metrics with every thesis row.

    ``metrics_by_scenario`` maps a scenario name (:data:`SCENARIOS`) to its ``metrics``
    dict (for ``free_acceleration``: :func:`free_acceleration_metrics`). A row without a
    metric, or whose metric is missing or NaN, is ``not compared``; otherwise the verdict
    is ``reproduced`` within the row's tolerance (a ``lower_bound`` row: ours exceeds the
    bound; a zero thesis value: within :data:`ZERO_ATOL`), ``qualitative`` when ours has
    the same sign and is within a factor of 2, ``not reproduced`` otherwise. ``ratio`` is
    ours/thesis, NaN where the thesis value is 0 or there is no metric. ``rule`` states the
    row's rule (:func:`rule`); ``kind``, ``kind_reason`` and ``group`` come from the data file.

    Parameters
    ----------
    metrics_by_scenario : dict
        Scenario name to metrics dict, as above.
    values : pandas.DataFrame, optional
        The thesis values; :func:`thesis_values` by default.

    Returns
    -------
    pandas.DataFrame
        ``values`` with our value, ``ratio``, ``verdict`` and ``rule`` added, one row per
        thesis value.
    """
    df = thesis_values() if values is None else values
    out = []
    for _, r in df.iterrows():
        tol = r["tolerance"] if not math.isnan(r["tolerance"]) else TOLERANCE[r["reading"]]
        if r["metric"]:
            ours = evaluate_metric(r["metric"], metrics_by_scenario.get(r["scenario"], {}))
        else:
            ours = math.nan
        ratio, verdict = _verdict(r["reading"], float(r["value"]), ours, tol, r["unit"])
        out.append(
            {
                "id": r["id"],
                "figure": r["figure"],
                "section": r["section"],
                "scenario": r["scenario"],
                "quantity": r["quantity"],
                "thesis": float(r["value"]),
                "unit": r["unit"],
                "reading": r["reading"],
                "metric": r["metric"],
                "ours": ours,
                "ratio": ratio,
                "tolerance": tol,
                "verdict": verdict,
                "kind": r["kind"],
                "kind_reason": r["kind_reason"],
                "group": r["group"],
                "rule": rule(r["reading"], float(r["value"]), tol, r["unit"], r["metric"]),
            }
        )
    return pd.DataFrame(out)


def substantive(comparison: pd.DataFrame) -> pd.DataFrame:
    """The substantive rows of a comparison (:func:`compare`): the rows the counts count."""
    return comparison[comparison["kind"] == SUBSTANTIVE]
