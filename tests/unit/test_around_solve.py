"""The Python around the solve (:mod:`hbrake.scenarios`): the plug start state's warm bracket
and the segments' drives evaluated together give what the cold bracket and drive-by-drive
evaluation give; a run read for its metrics makes no frame (no pandas), and the frame made
when first read is the result's columns."""

from __future__ import annotations

import numpy as np
import pytest

from hbrake import scenarios
from hbrake.model import tree
from hbrake.scenarios import output, phases
from hbrake.solve.simulate import simulate


@pytest.mark.parametrize("overrides", [None, {"plug.load_pu": "0"}, {"plug.load_pu": "1.5"}])
def test_plug_start_state_warm_bracket_equals_cold(overrides, monkeypatch):
    v = scenarios.resolve("plug", overrides)
    drive = scenarios.build("plug", v)
    warm = scenarios.plug_initial_state(drive, v["plug.soc0"] / 100.0)
    monkeypatch.setattr(phases, "_warm_root", lambda *a: None)
    cold = scenarios.plug_initial_state(drive, v["plug.soc0"] / 100.0)
    np.testing.assert_allclose(warm, cold, rtol=1e-12, atol=0.0)


def test_warm_root_refuses_a_bracket_without_its_root():
    def f(w):
        return 370.0 - w

    assert phases._warm_root(f, 369.0, 0.5, 377.0) is None
    assert phases._warm_root(f, 369.9, 0.5, 377.0) == pytest.approx(370.0, abs=1e-12)


@pytest.mark.parametrize("scenario", ["hybrid", "plug"])
def test_segments_evaluated_together_equal_one_by_one(scenario):
    v = scenarios.resolve(scenario)
    drive = scenarios.build(scenario, v)
    key = "plug" if scenario == "plug" else "foc"
    start = scenarios.plug_initial_state if scenario == "plug" else scenarios.foc_initial_state
    y0 = start(drive, v[f"{key}.soc0"] / 100.0)
    segs = simulate(drive, y0, *scenarios.plan(scenario, drive, v), 1e-6, "scipy")
    assert len({id(s.drive) for s in segs}) > 1  # several drives: evaluated as one
    pieces = [(s, np.linspace(s.t[0], s.t[-1], 7)) for s in segs]
    ys, out = output._evaluate(pieces)
    for k in out:
        alone = [np.broadcast_to(s.drive.evaluate(t, s.dense(t))[1][k], t.shape) for s, t in pieces]
        np.testing.assert_array_equal(out[k], np.concatenate(alone), err_msg=k)
    for (s, t), y in zip(pieces, ys, strict=True):
        np.testing.assert_array_equal(y, s.dense(t))


@pytest.mark.parametrize("engine", ["scipy", "idaklu"])
def test_the_engines_flattening_serves_the_post_processing(engine, monkeypatch):
    v = scenarios.resolve("hybrid")
    drive = scenarios.build("hybrid", v)
    y0 = scenarios.foc_initial_state(drive, v["foc.soc0"] / 100.0)
    segs = simulate(drive, y0, *scenarios.plan("hybrid", drive, v), 1e-6, engine)
    for s in segs:
        if s.evaluations:  # integrated (an instant segment has no engine's flattening)
            assert s.flat is not None
            leaves, structure = tree.flatten(s.drive)
            assert s.flat[0] == leaves and s.flat[1] == structure
    calls = []
    monkeypatch.setattr(tree, "flatten", lambda d: calls.append(d) or (_ for _ in ()).throw(AssertionError))
    output._evaluate([(s, np.linspace(s.t[0], s.t[-1], 5)) for s in segs if s.flat is not None])
    assert not calls


NO_PANDAS = """
import sys
from hbrake.scenarios import run
res = run("plug", engine="idaklu")
print("pandas" in sys.modules)
res.frame
print("pandas" in sys.modules)
from hbrake.analysis import _sweep_task, sweep
_sweep_task._worker_name()
print("distributed" in sys.modules)
"""


def test_a_run_read_for_its_metrics_imports_neither_pandas_nor_distributed(tmp_path):
    # The frame is made when first read (then pandas is imported); a task outside a Dask
    # worker names its worker without importing distributed.
    import subprocess
    import sys

    out = subprocess.run(
        [sys.executable, "-c", NO_PANDAS], capture_output=True, text=True, check=True, cwd=tmp_path
    )
    assert out.stdout.split() == ["False", "True", "False"]


@pytest.mark.parametrize("scenario", ["plug", "hybrid"])
def test_frame_is_the_columns(scenario):
    import pandas as pd

    res = scenarios.run(scenario, engine="idaklu")
    frame = res.frame
    assert res.frame is frame  # made once
    assert list(frame.columns) == list(res.columns)
    for name, column in res.columns.items():
        np.testing.assert_array_equal(frame[name].to_numpy(), column)
    assert frame.index.equals(pd.RangeIndex(len(res.columns["time_s"])))


@pytest.mark.parametrize("repeat", [False, True])
def test_idaklu_segment_keeps_one_point_per_time(repeat, monkeypatch):
    from hbrake.solve import idaklu
    from hbrake.solve import simulate as sim

    v = scenarios.resolve("plug")
    drive = scenarios.build("plug", v)
    y0 = scenarios.plug_initial_state(drive, v["plug.soc0"] / 100.0)
    phase = scenarios.plan("plug", drive, v)[0][0]
    solved, original = [], idaklu.solve

    def solve(*args):
        sol = original(*args)
        if repeat:  # a time reported twice (IDA at a stop): one point is kept
            sol.t, sol.y, sol.yp = (np.insert(a, 1, a[..., 1], axis=-1) for a in (sol.t, sol.y, sol.yp))
        solved.append(sol)
        return sol

    monkeypatch.setattr(sim.idaklu, "solve", solve)
    seg = sim._idaklu_segment(phase, drive, y0, 0.0, 0.05, [], 2e-7)
    assert (np.diff(seg.t) > 0.0).all() and seg.y.shape == (solved[0].y.shape[0], seg.t.size)
    assert np.shares_memory(seg.y, solved[0].y) is not repeat  # a copy only where a time repeats
