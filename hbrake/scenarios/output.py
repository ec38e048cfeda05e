"""A run's output: the sampled table, the peaks located on the solution and the energy ledger.

The segments of a run are sampled on a uniform grid (:data:`hbrake.scenarios.definitions.DT_OUT`),
the extremes the metrics read are located on the dense output (:class:`Peaks`), and the
energy ledger balances the stored, dissipated and exchanged energies (thesis eqs 2.51–2.53
for the battery).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from hbrake.model import tree
from hbrake.model.drive import Drive
from hbrake.model.vehicle import vehicle_speed
from hbrake.scenarios.definitions import FIELD_AT_REST
from hbrake.solve.simulate import Segment

if TYPE_CHECKING:
    import pandas as pd


# --- sampling -------------------------------------------------------------------------

SIGNALS = {
    "T_e_main_Nm": lambda o: o["T_e_main"],
    "T_e_aux_Nm": lambda o: o["T_e_aux"],
    "T_e_total_Nm": lambda o: o["T_e_main"] + o["T_e_aux"],
    "v_batt_V": lambda o: o["v_batt_1"],
    "i_batt_A": lambda o: o["i_batt_1"],
    "p_batt_W": lambda o: o["v_batt_1"] * o["i_batt_1"],
    "i_s_main_A": lambda o: (o["i_qs_main"] ** 2 + o["i_ds_main"] ** 2) ** 0.5,
    "i_s_aux_A": lambda o: (o["i_qs_aux"] ** 2 + o["i_ds_aux"] ** 2) ** 0.5,
}
"""Output-table columns that are functions of the drive's outputs, and whose extremes the
metrics locate on the solution (:class:`Peaks`), not on the output grid."""


def _together(drives: list[Drive], sizes: list[int], flat: dict[int, tuple] | None = None) -> Drive | None:
    """One drive whose numbers are arrays over the times of several drives of one structure
    (``sizes`` times each, in order; a number the drives share stays a number), or ``None``
    where their structures differ.

    NumPy then evaluates every drive's times in one pass of the equations, with the same
    values as drive by drive (the operations are elementwise).

    Parameters
    ----------
    drives : list of hbrake.model.drive.Drive
        The drives.
    sizes : list of int
        How many times each is evaluated at.
    flat : dict, optional
        :func:`hbrake.model.tree.flatten` of drives already flattened, by ``id`` (filled here; the
        caller keeps the drives alive while it holds it).

    Returns
    -------
    hbrake.model.drive.Drive or None
        The drive over all the times.
    """
    if all(d is drives[0] for d in drives):
        return drives[0]
    flat = {} if flat is None else flat
    for d in drives:
        if id(d) not in flat:
            flat[id(d)] = tree.flatten(d)
    parts = [flat[id(d)] for d in drives]
    structure = parts[0][1]
    if any(f[1] != structure for f in parts[1:]):
        return None
    leaves = np.array([f[0] for f in parts], float)  # drives × leaves
    counts = np.asarray(sizes)
    varies = (leaves != leaves[0]).any(axis=0)
    numbers = [np.repeat(leaves[:, j], counts) if varies[j] else leaves[0, j] for j in range(leaves.shape[1])]
    return tree.unflatten(structure, numbers)


def _evaluate(
    pieces: list[tuple[Segment, np.ndarray]], flat: dict[int, tuple] | None = None
) -> tuple[list[np.ndarray], dict[str, np.ndarray]]:
    """The states at the times of each ``(segment, times)`` piece (from its dense output) and
    the drive's outputs at all of them, concatenated in order (one evaluation of the drive
    where the segments' drives share a structure, else one per piece).

    Parameters
    ----------
    pieces : list of tuple
        ``(segment, times within it)``.
    flat : dict, optional
        The drives already flattened (:func:`_together`; a segment's own
        :attr:`~hbrake.solve.simulate.Segment.flat` is added).

    Returns
    -------
    tuple
        The states of each piece (states × its times) and the outputs (each an array over
        all the times).
    """
    ys = [seg.dense(t) for seg, t in pieces]
    sizes = [t.size for _, t in pieces]
    flat = {} if flat is None else flat
    for seg, _ in pieces:  # the engine flattened it already
        if seg.flat is not None:
            flat.setdefault(id(seg.drive), seg.flat)
    drive = _together([seg.drive for seg, _ in pieces], sizes, flat)
    if drive is not None:  # one evaluation: its outputs as they are (a number broadcast, no copy)
        t_all = np.concatenate([t for _, t in pieces])
        out = drive.evaluate(t_all, np.concatenate(ys, axis=1), rates=False)[1]
        return ys, {k: np.broadcast_to(v, t_all.shape) for k, v in out.items()}
    outs = [seg.drive.evaluate(t, Y, rates=False)[1] for (seg, t), Y in zip(pieces, ys, strict=True)]
    out = {
        k: np.concatenate([np.broadcast_to(o[k], (n,)) for o, n in zip(outs, sizes, strict=True)])
        for k in outs[0]
    }
    return ys, out


def _sample(segs: list[Segment], dts: tuple[float, float], t_brake: float):
    """States and outputs on a uniform grid plus each segment's end points."""
    pieces, on, which = [], [], []
    n_before = 0
    for n_seg, seg in enumerate(segs):
        t0, t1 = seg.t[0], seg.t[-1]
        dt = dts[0] if t1 <= t_brake else dts[1]
        grid = np.arange(math.ceil(t0 / dt) * dt, t1, dt)
        t = np.union1d(grid[(grid > t0) & (grid < t1)], [t0, t1])
        pieces.append((seg, t))
        on.append(np.full(t.size, seg.drive.aux is not None and seg.drive.aux.on > 0.0))
        which.append(np.full(t.size, n_seg))
        n_before += 0 if seg.phase.braking else t.size
    ys, sig = _evaluate(pieces)
    return (
        np.concatenate([t for _, t in pieces]),
        np.concatenate(ys, axis=1),
        sig,
        np.concatenate(on),
        n_before,
        np.concatenate(which),
    )


def _columns(drive: Drive, t, Y, sig, aux_on, t_stop, t_after) -> dict[str, np.ndarray]:
    """The result's time series by column, with the hold after the supply cut appended."""
    shaft = drive.part_state("shaft", Y)
    w_r = shaft.omega_r
    w_m = w_r / drive.pole_pairs
    veh = drive.vehicle
    has_main, has_aux = drive.main is not None, drive.aux is not None
    nan = np.full(t.size, np.nan)

    def slip(w_e):
        # Not defined while the field stands still (|omega_e| <= FIELD_AT_REST: DC braking
        # on the omega_e >= 0 bound, where omega_e is zero up to the current loop's lag).
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(np.abs(w_e) > FIELD_AT_REST, (w_e - w_r) / w_e, np.nan)

    def col(name, present):
        return sig[name] if present else nan

    b1 = drive.battery_1.model
    cols = {
        "time_s": t,
        "omega_r_elec_rad_s": w_r,
        "omega_m_rad_s": w_m,
        "omega_cmd_rad_s": col("omega_cmd", has_main),
        "vehicle_speed_m_s": vehicle_speed(veh, w_m) if veh is not None else nan,
        "T_e_main_Nm": SIGNALS["T_e_main_Nm"](sig) if has_main else nan,
        "T_e_aux_Nm": SIGNALS["T_e_aux_Nm"](sig) if has_aux else nan,
        "T_e_total_Nm": SIGNALS["T_e_total_Nm"](sig),
        "omega_e_main_rad_s": col("omega_e_main", has_main),
        "omega_e_aux_rad_s": np.where(aux_on, sig["omega_e_aux"], np.nan) if has_aux else nan,
        "v_batt_V": SIGNALS["v_batt_V"](sig),
        "i_batt_A": SIGNALS["i_batt_A"](sig),
        "p_batt_W": SIGNALS["p_batt_W"](sig),
        "soc_pct": 100.0 * (1.0 - drive.part_state("battery_1", Y).it / b1.Q),
        "slip_main": slip(sig["omega_e_main"]) if has_main else nan,
        "slip_aux": np.where(aux_on, slip(sig["omega_e_aux"]), np.nan) if has_aux else nan,
        "i_qs_main_A": col("i_qs_main", has_main),
        "i_ds_main_A": col("i_ds_main", has_main),
        "i_qs_aux_A": col("i_qs_aux", has_aux),
        "i_ds_aux_A": col("i_ds_aux", has_aux),
        "i_s_main_A": SIGNALS["i_s_main_A"](sig) if has_main else nan,
        "i_s_aux_A": SIGNALS["i_s_aux_A"](sig) if has_aux else nan,
        "v_qs_main_V": col("v_qs_main", has_main),
        "v_ds_main_V": col("v_ds_main", has_main),
        "p_in_main_W": col("P_in_main", has_main),
        "p_in_aux_W": col("P_in_aux", has_aux),
        "lambda_dr_main_Wb": col("lambda_dr_main", has_main),
        "p_mech_brake_W": sig["P_mech"],
    }
    if drive.battery_2 is not None:
        cols["v_batt2_V"] = sig["v_batt_2"]
        cols["i_batt2_A"] = sig["i_batt_2"]
        cols["soc2_pct"] = 100.0 * (1.0 - drive.part_state("battery_2", Y).it / drive.battery_2.model.Q)
    cols = {k: np.broadcast_to(np.asarray(v, float), t.shape) for k, v in cols.items()}
    if t_after > 0.0:
        hold = _hold(drive, Y[:, -1], t_stop, t_after, cols)
        cols = {k: np.concatenate([v, hold[k]]) for k, v in cols.items()}
    return cols


def _frame(columns: dict[str, np.ndarray]) -> pd.DataFrame:
    """The columns (float arrays of one length) as a frame, stored as one block (one copy,
    not one per column).

    Parameters
    ----------
    columns : dict
        Column name to array.

    Returns
    -------
    pandas.DataFrame
        The frame, its index the row positions.
    """
    # deferred: pandas adds ~0.4 s to an import (benchmarks/imports.py); only the tables need it
    import pandas as pd

    block = np.vstack([np.asarray(v, float) for v in columns.values()])
    return pd.DataFrame(block.T, columns=list(columns), copy=False)


def _hold(drive: Drive, y_stop, t_stop: float, t_after: float, columns) -> dict[str, np.ndarray]:
    """After the supply cut: standstill, no current (every column 0 unless set); the
    batteries' i* relaxes (the ``columns`` of the time series)."""
    t = np.linspace(t_stop, t_stop + t_after, 51)[1:]
    nan = np.full(t.size, np.nan)
    df = dict.fromkeys(columns, np.zeros(t.size))
    df["time_s"] = t
    for col in (
        "omega_cmd_rad_s",
        "omega_e_main_rad_s",
        "omega_e_aux_rad_s",
        "slip_main",
        "slip_aux",
        "v_qs_main_V",
        "v_ds_main_V",
        "lambda_dr_main_Wb",
    ):
        df[col] = nan
    for n, (vcol, scol) in ((1, ("v_batt_V", "soc_pct")), (2, ("v_batt2_V", "soc2_pct"))):
        battery = getattr(drive, f"battery_{n}")
        if battery is None:
            continue
        b = battery.model
        x = drive.part_state(f"battery_{n}", y_stop)
        i_star = x.i_star * np.exp(-(t - t_stop) * b.inv_tau)
        # i* relaxes toward 0 without changing sign: V is monotone in it, its ends bound it (checked)
        for end in (i_star[0], i_star[-1]):
            b.voltage(0.0, float(end), x.it)
        df[vcol] = np.broadcast_to(np.asarray(b.terminal_voltage(0.0, i_star, x.it), float), t.shape)
        df[scol] = np.full(t.size, 100.0 * (1.0 - x.it / b.Q))
    if drive.main is None:
        for col in ("T_e_main_Nm", "i_qs_main_A", "i_ds_main_A", "i_s_main_A", "p_in_main_W"):
            df[col] = nan
    if drive.aux is None:
        for col in ("T_e_aux_Nm", "i_qs_aux_A", "i_ds_aux_A", "i_s_aux_A", "p_in_aux_W"):
            df[col] = nan
    if drive.vehicle is None:
        df["vehicle_speed_m_s"] = nan
    return df


REFINE_POINTS = 128
"""Samples of each level of the peak search (a power of two: the searches of a level sample
together a power of two times, one compiled size of the dense-output evaluation each on the
compiled path)."""
REFINE_XATOL = 1e-9
"""Width (s) of the bracket at which the peak search stops."""
REFINE_LEVELS = 6
"""Bound on the levels of the peak search (each shrinks the bracket ~64 times)."""
REFINE_GAIN = 1e-9
"""Relative gain below which the peak search stops: the gain of the level just run, or that
predicted for the next one from the last two (``gain² / previous gain``: at a smooth extreme
each level gains ~64² times less than the one before, at a kink ~64 times less), an order
below the reference path's ``rtol``."""


Search = tuple[Segment, str, float, float, float]
"""``(segment, column, sign, lo, hi)``: the least value of ``sign`` × the column on
``[lo, hi]`` is sought."""


def _grid_min(seg: Segment, column: str, sign: float, lo: float, hi: float) -> float:
    """Least value of ``sign`` × the column on ``[lo, hi]`` (``_grid_mins`` of one search)."""
    return _grid_mins([(seg, column, sign, lo, hi)])[0]


def _samples(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """``np.linspace(lo[n], hi[n], REFINE_POINTS)`` of each bracket as a row, in one pass (the
    same values: ``k·step + lo``, the last ``hi``; a bracket whose step underflows to zero is
    left to ``np.linspace``'s own rule).

    Parameters
    ----------
    lo, hi : numpy.ndarray
        The brackets' ends.

    Returns
    -------
    numpy.ndarray
        The samples (brackets × :data:`REFINE_POINTS`).
    """
    step = (hi - lo) / (REFINE_POINTS - 1)
    if (step == 0.0).any():
        return np.array([np.linspace(a, b, REFINE_POINTS) for a, b in zip(lo, hi, strict=True)]).reshape(
            lo.size, REFINE_POINTS
        )
    t = np.arange(REFINE_POINTS, dtype=float) * step[:, None] + lo[:, None]
    t[:, -1] = hi
    return t


def _grid_mins(searches: list[Search], start: list[float] | None = None) -> list[float]:
    """Least value of each search: its bracket is sampled at :data:`REFINE_POINTS` times, then
    narrowed to the neighbours of the least sample, until it is :data:`REFINE_XATOL` wide or
    a level gains, or the next is predicted to gain, less than :data:`REFINE_GAIN` (the value's
    error falls with the square of the width at a smooth extreme; the least sample seen is kept,
    so a peak at an end of the bracket is found too). ``start``: each search's value before the
    first level (the output grid's extreme, whose gain the first level's is measured against;
    default none, ``inf``).

    The searches run level by level together: at each level, one dense-output evaluation per
    segment and one drive evaluation for all segments of one structure (:func:`_evaluate`;
    on the compiled engine the outputs on generated C, :func:`_compiled_outputs`) serve
    every search (each search samples the same times and gets the same values as on its
    own).
    """
    best = [math.inf] * len(searches) if start is None else list(start)
    gains: list[float] = [math.nan] * len(searches)
    brackets = [(lo, hi) for *_, lo, hi in searches]
    active = list(range(len(searches)))
    flat: dict[int, tuple] = {}
    for _ in range(REFINE_LEVELS):
        if not active:  # every search ended (or there was none)
            break
        by_segment: dict[int, list[int]] = {}
        for i in active:
            by_segment.setdefault(id(searches[i][0]), []).append(i)
        order = [i for group in by_segment.values() for i in group]
        ts = _samples(np.array([brackets[i][0] for i in order]), np.array([brackets[i][1] for i in order]))
        rows = {i: n for n, i in enumerate(order)}
        pieces = [(searches[g[0]][0], ts[rows[g[0]] : rows[g[-1]] + 1].ravel()) for g in by_segment.values()]
        out = _compiled_outputs(pieces) or _evaluate(pieces, flat)[1]
        values = np.empty(ts.shape)  # sign × the search's column, a row per search
        for c in {searches[i][1] for i in order}:
            column = np.broadcast_to(np.asarray(SIGNALS[c](out), float), (ts.size,)).reshape(ts.shape)
            at = [n for n, i in enumerate(order) if searches[i][1] == c]
            values[at] = column[at]
        values *= np.array([searches[i][2] for i in order])[:, None]
        nan = np.isnan(values)
        least = np.argmin(np.where(nan, np.inf, values), axis=1)  # np.nanargmin's, row by row
        still = []
        for n, i in enumerate(order):
            if nan[n].all():
                continue
            t, j = ts[n], int(least[n])
            gain, best[i] = max(best[i] - float(values[n, j]), 0.0), min(best[i], float(values[n, j]))
            lo, hi = t[max(j - 1, 0)], t[min(j + 1, t.size - 1)]
            brackets[i] = (lo, hi)
            enough = REFINE_GAIN * abs(best[i])
            prev, gains[i] = gains[i], gain
            predicted = gain * gain / prev if prev > 0.0 and math.isfinite(prev) else math.inf
            if not (hi - lo <= REFINE_XATOL or gain <= enough or predicted <= enough):
                still.append(i)
        active = sorted(still)
        if not active:
            break
    return best


def _compiled_outputs(pieces: list[tuple[Segment, np.ndarray]]) -> dict[str, np.ndarray] | None:
    """The drive's outputs at the times of each ``(segment, times)`` piece, concatenated in
    order, on the compiled engine's generated C (one call per :data:`OUTPUT_BLOCK
    <hbrake.solve.traced.OUTPUT_BLOCK>` times of a segment, where NumPy pays a fixed cost of
    ~0.2–0.5 ms an evaluation), or ``None`` where a segment has none (:func:`_evaluate`).

    Parameters
    ----------
    pieces : list of tuple
        ``(segment, times within it)``.

    Returns
    -------
    dict or None
        The outputs (each an array over all the times).
    """
    if not pieces or any(seg.outputs is None for seg, _ in pieces):
        return None
    outs = [seg.outputs(t, seg.dense(t)) for seg, t in pieces]  # type: ignore[misc]
    return {k: np.concatenate([o[k] for o in outs]) for k in outs[0]}


class Peaks:
    """``peaks(column, kind, rows)``: the ``min`` or ``max`` of a :data:`SIGNALS` column over
    the rows ``rows`` (a slice of the result's columns), located on the solution.

    The grid's extreme brackets the true one between its neighbouring samples of the same
    segment; a vectorised search on the segment's dense output (``_grid_mins``) finds it
    there. Until :meth:`locate` is called, a call returns the grid's extreme and records the
    search it needs; :meth:`locate` runs the recorded searches together, and from then on a
    call returns the located value (a search not recorded runs on its own).
    """

    def __init__(self, segs: list[Segment], which: np.ndarray, columns: dict[str, np.ndarray]):
        self.segs, self.which, self.columns = segs, which, columns
        self.t_all = columns["time_s"]
        self.recorded: dict[tuple, None] = {}
        self.grid: dict[tuple, tuple[float, tuple | None]] = {}
        """``_bracket`` of each question asked (column, kind, rows)."""
        self.located: dict[tuple, float] | None = None

    def _bracket(self, column: str, kind: str, at_rows: slice) -> tuple[float, tuple | None]:
        """The grid's extreme and the search around it ``(segment number, column, sign, lo,
        hi)``, or ``None`` where there is nothing to search (``at_rows``: rows of
        :attr:`columns`)."""
        values = np.asarray(self.columns[column][at_rows], float)
        if not len(values) or np.isnan(values).all():
            return math.nan, None
        at = int(np.nanargmin(values) if kind == "min" else np.nanargmax(values))
        positions = np.arange(self.t_all.size)[at_rows]
        k, best, which, t_all = int(positions[at]), float(values[at]), self.which, self.t_all
        n_seg = which[k] if k < which.size else -1
        if n_seg < 0:
            return best, None
        seg, sign = self.segs[n_seg], 1.0 if kind == "min" else -1.0
        times = t_all[at_rows]
        lo_t, hi_t = times.min(), times.max()
        lo = max(t_all[k - 1] if k > 0 and which[k - 1] == n_seg else t_all[k], lo_t, seg.t[0])
        hi = min(t_all[k + 1] if k + 1 < which.size and which[k + 1] == n_seg else t_all[k], hi_t, seg.t[-1])
        if not hi > lo:
            return best, None
        return best, (int(n_seg), column, sign, float(lo), float(hi))

    def __call__(self, column: str, kind: str, rows: slice) -> float:
        asked = (column, kind, rows.start, rows.stop)
        if asked not in self.grid:  # the metrics' second pass asks the same again
            self.grid[asked] = self._bracket(column, kind, rows)
        best, key = self.grid[asked]
        if key is None:
            return best
        if self.located is None:
            self.recorded[key] = None
            return best
        if key not in self.located:
            self.located[key] = _grid_mins([self._search(key)])[0]
        sign = key[2]
        return min(sign * best, self.located[key]) * sign

    def _search(self, key: tuple) -> Search:
        return (self.segs[key[0]], *key[1:])

    def locate(self) -> None:
        """Run every recorded search (together)."""
        keys = list(self.recorded)
        grid = {key: key[2] * best for best, key in self.grid.values() if key is not None}
        found = _grid_mins([self._search(k) for k in keys], [grid[k] for k in keys])
        self.located = dict(zip(keys, found, strict=True))


# --- the energy ledger -------------------------------------------------------------


def state_at(segs: list[Segment], t: float) -> np.ndarray:
    """State at ``t`` from the first segment whose span contains it (left limit at a switch).

    Parameters
    ----------
    segs : list of hbrake.solve.simulate.Segment
        The run's segments, in time order.
    t : float
        Time (s), within the run.

    Returns
    -------
    numpy.ndarray
        The state vector.
    """
    for seg in segs:
        if seg.t[0] <= t <= seg.t[-1]:
            return seg.dense(np.array([t]))[:, 0] if t < seg.t[-1] else seg.y[:, -1]
    raise ValueError(f"t = {t} outside the simulation")


def ledger(drive: Drive, y0, y1) -> dict:
    """Energy ledger between two states (J) and its relative residual.

    Machine side: input energy = Δ kinetic + Δ magnetic + copper losses + drive-line loss
    + load work. Converter side (``power`` coupling): battery terminal energy = machine
    input energy. The residual is the larger imbalance over the sum of the magnitudes of
    the terms.

    Parameters
    ----------
    drive : hbrake.model.drive.Drive
        The drive whose layout the states follow (the braking phase's).
    y0, y1 : array_like
        State vectors at the start and the end.

    Returns
    -------
    dict
        ``battery_terminal_j``, ``machine_input_j``, ``coupling_mismatch_j`` (J) and ``residual`` (–).
    """
    e0, e1 = drive.stored_energies(y0), drive.stored_energies(y1)
    L0, L1 = drive.part_state("ledger", y0), drive.part_state("ledger", y1)
    d = {n: getattr(L1, n) - getattr(L0, n) for n in L0._fields}
    source = d["E_in_main"] + d["E_in_aux"]
    terms = [e1[k] - e0[k] for k in e0] + [
        d[k] for k in ("E_cu_main", "E_cu_aux", "E_dl", "E_load", "E_mech")
    ]
    r_machine = source - sum(terms)
    battery = d["E_batt_1"] + d["E_batt_2"]
    r_conv = battery - source if drive.battery_1.coupling.name == "power" else 0.0
    scale = abs(d["E_in_main"]) + abs(d["E_in_aux"]) + sum(abs(x) for x in terms)
    return {
        "battery_terminal_j": float(battery),
        "machine_input_j": float(source),
        "coupling_mismatch_j": float(battery - source),
        # No energy moved (a braking phase of no duration): nothing to balance.
        "residual": float(max(abs(r_machine), abs(r_conv)) / scale) if scale > 0.0 else 0.0,
    }


def takeover_state(segs: list[Segment]) -> tuple[float, np.ndarray] | None:
    """Time and state at which the reserve brake took over (``None``: it did not).

    Parameters
    ----------
    segs : list of hbrake.solve.simulate.Segment
        The run's segments, in time order.

    Returns
    -------
    tuple or None
        ``(t s, state vector)`` at the first segment without the main motor's supply.
    """
    seg = next((s for s in segs if s.drive.main_on == 0.0), None)
    return None if seg is None else (float(seg.t[0]), seg.y[:, 0])
