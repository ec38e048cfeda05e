"""A scenario run: inputs resolved, drive built, phases integrated, output sampled, metrics.

``run(name, overrides)`` resolves the scenario's inputs, builds the drive, integrates it
segment by segment (the brake command, the command's kinks, the auxiliary motor's
engagement and the supply cut at standstill are segment boundaries or solver events,
never thresholds on samples), and returns a :class:`Result`.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from hbrake._validate import number
from hbrake.errors import ParameterError
from hbrake.scenarios import metrics
from hbrake.scenarios.definitions import DT_OUT, build, resolve
from hbrake.scenarios.output import Peaks, _columns, _frame, _sample, ledger, state_at, takeover_state
from hbrake.scenarios.phases import foc_initial_state, plan, plug_initial_state
from hbrake.solve.simulate import DEFAULT_RTOL, ENGINES, simulate

if TYPE_CHECKING:
    import pandas as pd


@dataclass
class Result:
    """Outcome of one scenario: time series, the inputs used, metrics."""

    scenario: str
    columns: dict[str, np.ndarray]
    """Time series by column (float arrays of one length); the names carry their units."""
    parameters: dict
    """Resolved inputs, ``SECTION.KEY -> value``."""
    metrics: dict
    """Scalar results (see :func:`metrics`)."""

    @cached_property
    def frame(self) -> pd.DataFrame:
        """The time series as a frame (:attr:`columns`; made when first read: a run of which
        only the metrics are read, as a sweep's, imports no pandas and makes no frame).

        Returns
        -------
        pandas.DataFrame
            One row per time; column names carry their units.
        """
        return _frame(self.columns)

    def to_json(self) -> str:
        """The metrics as one JSON object (NaN becomes null).

        Returns
        -------
        str
            Sorted keys, the metrics' units in their names.
        """
        clean = {
            k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in self.metrics.items()
        }
        return json.dumps(clean, sort_keys=True)


def solver_name(scenario: str, engine: str, parameters: dict | None = None) -> str:
    """The solver a run of ``scenario`` uses: ``lsoda`` on ``scipy``, ``ida`` on ``idaklu``
    (``scenario`` and ``parameters``, the resolved inputs, do not change it).

    Parameters
    ----------
    scenario : str
        ``plug``, ``regen`` or ``hybrid``.
    engine : str
        One of :data:`hbrake.solve.simulate.ENGINES`.
    parameters : dict, optional
        The resolved inputs.

    Returns
    -------
    str
        The solver's name.
    """
    return "ida" if engine == "idaklu" else "lsoda"


def run(
    scenario: str,
    overrides: dict | None = None,
    *,
    rtol: float | None = None,
    engine: str = "scipy",
) -> Result:
    """Run ``scenario`` (``plug``, ``regen`` or ``hybrid``) with ``overrides`` applied.

    ``engine``: ``scipy`` (LSODA, the reference) or ``idaklu`` (SUNDIALS IDA on generated C,
    the compiled engine); ``rtol``: relative tolerance, in (0, 1e-3] (default: the engine's
    :data:`~hbrake.solve.simulate.DEFAULT_RTOL`).

    Parameters
    ----------
    scenario : str
        ``plug``, ``regen`` or ``hybrid``.
    overrides : dict, optional
        ``SECTION.KEY -> value`` (:func:`~hbrake.scenarios.definitions.resolve`).
    rtol : float, optional
        Relative tolerance, in (0, 1e-3].
    engine : str, optional
        One of :data:`hbrake.solve.simulate.ENGINES`.

    Returns
    -------
    Result
        The time series, the resolved inputs and the metrics (:data:`hbrake.scenarios.metrics.REGISTRY`).
    """
    if engine not in ENGINES:
        raise ParameterError(f"engine = {engine!r} is not allowed: one of {', '.join(ENGINES)}")
    rtol = number("rtol", DEFAULT_RTOL[engine] if rtol is None else rtol, 0.0, 1e-3, low_open=True)
    v = resolve(scenario, overrides)
    drive = build(scenario, v)
    prefix = "plug" if scenario == "plug" else "foc"
    soc0 = v[f"{prefix}.soc0"] / 100.0
    y0 = plug_initial_state(drive, soc0) if scenario == "plug" else foc_initial_state(drive, soc0)
    phases, kinks = plan(scenario, drive, v)
    segs = simulate(drive, y0, phases, kinks, rtol, engine)
    t_brake, t_stop = v[f"{prefix}.t_brake"], float(segs[-1].t[-1])
    t, Y, sig, aux_on, n_before, which = _sample(segs, DT_OUT[scenario], t_brake)
    t_after = v["plug.t_end"] - t_stop if scenario == "plug" else v["foc.t_after"]
    braking_drive = segs[-1].drive
    cols = _columns(braking_drive, t, Y, sig, aux_on, t_stop, max(t_after, 0.0))
    before = {k: v[:n_before] for k, v in cols.items()}  # with its left limit at the brake
    # One row per time: at a segment boundary the later segment's (the right limit) stays
    # (the times are sorted, equal ones adjacent).
    times = cols["time_s"]
    keep = np.append(times[1:] != times[:-1], True)
    which = np.concatenate([which, np.full(times.size - which.size, -1)])[keep]
    kept = {k: v[keep] for k, v in cols.items()}
    yb, ys = state_at(segs, t_brake), segs[-1].y[:, -1]
    peaks = Peaks(segs, which, kept)
    view = metrics.RunView(
        scenario,
        braking_drive,
        kept,
        y0,
        yb,
        ys,
        t_brake,
        t_stop,
        sum(s.evaluations for s in segs),
        ledger(braking_drive, y0, ys),
        ledger(braking_drive, yb, ys),
        before,
        peaks,
        takeover_state(segs),
    )
    return Result(scenario, kept, v, metrics.compute_located(view, peaks.locate))
