"""The peak search of the metrics (:func:`hbrake.scenarios.output._grid_min`) on known signals.

A stand-in segment whose drive returns one state as the torque: the search on the dense
output must find the extreme of a smooth signal to far better than the metrics' 1e-6, a peak
at an end of the bracket, and agree with scipy's bounded scalar search that it replaced.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from hbrake.scenarios.output import REFINE_POINTS, _grid_min, _grid_mins, _samples
from hbrake.solve.simulate import Segment


@dataclass(frozen=True)
class _Drive:
    """Outputs whose ``T_e_total_Nm`` column (:data:`hbrake.scenarios.output.SIGNALS`) is state 0 (a
    dataclass without numbers: the segments' drives share one structure, as a run's do)."""

    def evaluate(self, t, Y, rates=True):
        return None, {"T_e_main": Y[0], "T_e_aux": np.zeros_like(Y[0])}


def _segment(f) -> Segment:
    return Segment(
        None, _Drive(), np.array([0.0, 1.0]), np.zeros((1, 2)), lambda t: f(np.asarray(t))[None, :], None, 0
    )  # type: ignore[arg-type]


T_PEAK = 0.4003217


def _oscillation(t):
    """A 60 Hz oscillation decaying at the plugged machine's rate, its trough at T_PEAK."""
    return -500.0 * np.exp(-2340.0 * (t - T_PEAK) ** 2) * np.cos(2 * math.pi * 60.0 * (t - T_PEAK))


@pytest.mark.parametrize("lo, hi", [(0.3999, 0.4009), (T_PEAK - 1e-4, T_PEAK + 3e-4), (0.40032, 0.4004)])
def test_smooth_trough_found(lo, hi):
    found = _grid_min(_segment(_oscillation), "T_e_total_Nm", 1.0, lo, hi)
    assert found == pytest.approx(-500.0, rel=1e-12)
    # The maximum of the same bracket is at one of its ends (the trough is inside).
    top = -_grid_min(_segment(_oscillation), "T_e_total_Nm", -1.0, lo, hi)
    assert top == pytest.approx(max(_oscillation(np.array([lo, hi]))), rel=1e-12)


def test_monotone_bracket_gives_its_end():
    found = _grid_min(_segment(lambda t: 3.0 * t), "T_e_total_Nm", 1.0, 0.2, 0.3)
    assert found == pytest.approx(0.6, rel=1e-15)


def test_agrees_with_bounded_search():
    def f(t):
        return 1e3 * np.sin(2 * math.pi * 120.0 * t) + 40.0 * t

    lo, hi = 0.0061, 0.0065  # the trough near 3/4 of the period, inside
    ref = minimize_scalar(
        lambda s: float(f(np.array([s]))[0]), bounds=(lo, hi), method="bounded", options={"xatol": 1e-12}
    )
    found = _grid_min(_segment(f), "T_e_total_Nm", 1.0, lo, hi)
    assert found <= ref.fun + 1e-9 * abs(ref.fun)
    assert found == pytest.approx(ref.fun, rel=1e-10)


def test_nan_signal_gives_inf():
    assert _grid_min(_segment(lambda t: np.full(t.shape, np.nan)), "T_e_total_Nm", 1.0, 0.0, 1.0) == math.inf


def test_searches_together_equal_each_alone():
    # Several searches over two segments, run level by level together: each gives exactly what
    # it gives on its own (the same sample times, the same values).
    a, b = _segment(_oscillation), _segment(lambda t: 1e3 * np.sin(2 * math.pi * 120.0 * t) + 40.0 * t)
    searches = [
        (a, "T_e_total_Nm", 1.0, 0.3999, 0.4009),
        (b, "T_e_total_Nm", 1.0, 0.0061, 0.0065),
        (a, "T_e_total_Nm", -1.0, 0.3999, 0.4009),
        (b, "T_e_total_Nm", -1.0, 0.001, 0.003),
        (a, "T_e_total_Nm", 1.0, 0.2, 0.3),
    ]
    assert _grid_mins(searches) == [_grid_min(*s) for s in searches]


@dataclass(frozen=True)
class _TwoColumns:
    """Outputs whose ``T_e_main_Nm`` is state 0 and ``T_e_aux_Nm`` its cube less a slope."""

    def evaluate(self, t, Y, rates=True):
        return None, {"T_e_main": Y[0], "T_e_aux": Y[0] ** 3 - 0.1 * t}


def test_searches_of_several_columns_together_equal_each_alone():
    seg = Segment(
        None,  # type: ignore[arg-type]
        _TwoColumns(),  # type: ignore[arg-type]
        np.array([0.0, 1.0]),
        np.zeros((1, 2)),
        lambda t: _oscillation(np.asarray(t))[None, :] / 500.0,
        None,
        0,
    )
    searches = [
        (seg, "T_e_main_Nm", 1.0, 0.3999, 0.4009),
        (seg, "T_e_aux_Nm", 1.0, 0.3999, 0.4009),
        (seg, "T_e_aux_Nm", -1.0, 0.39, 0.41),
        (seg, "T_e_main_Nm", -1.0, 0.2, 0.3),
    ]
    assert _grid_mins(searches) == [_grid_min(*s) for s in searches]
    assert len(set(_grid_mins(searches))) == len(searches)


def test_samples_are_linspaces():
    rng = np.random.default_rng(1)
    lo = rng.uniform(0.0, 10.0, 500)
    hi = lo + 10.0 ** rng.uniform(-10.0, 0.0, 500)
    for a, b in ((lo, hi), (np.append(lo, 5e-324), np.append(hi, 5e-324))):  # the last: a zero step
        expected = np.array([np.linspace(x, y, REFINE_POINTS) for x, y in zip(a, b, strict=True)])
        np.testing.assert_array_equal(_samples(a, b), expected)


def test_from_the_grid_a_smooth_trough_takes_two_levels_to_the_gain_bound(monkeypatch):
    """Started from the output grid's value, the search at a smooth extreme stops after two
    levels (the second's gain, squared over the first's, predicts the third's below
    REFINE_GAIN), with the value within REFINE_GAIN of the true trough."""
    from hbrake.scenarios import output

    levels = []
    samples = output._samples
    monkeypatch.setattr(output, "_samples", lambda lo, hi: levels.append(lo.size) or samples(lo, hi))
    lo, hi = T_PEAK - 5e-4, T_PEAK + 5e-4  # two steps of a 0.5 ms grid, the trough inside
    grid = float(_oscillation(np.array([T_PEAK - 3e-4]))[0])
    found = _grid_mins([(_segment(_oscillation), "T_e_total_Nm", 1.0, lo, hi)], [grid])[0]
    assert len(levels) == 2
    assert abs(found + 500.0) <= output.REFINE_GAIN * 500.0
    # From no start value the first level's gain is unbounded: a third level runs.
    levels.clear()
    alone = _grid_min(_segment(_oscillation), "T_e_total_Nm", 1.0, lo, hi)
    assert len(levels) >= 3 and alone <= found
