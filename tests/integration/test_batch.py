"""The batched compiled path (:func:`hbrake.fast.run_batch`) and the compiled free acceleration.

A batch member runs the same ``run()`` as the unbatched compiled path; only its segments are
solved in one vmapped call. Vectorised arithmetic rounds differently, so a member's adaptive
steps can differ from the unbatched ones by a few accepted steps: its metrics then agree with
the unbatched compiled path to the solver's tolerance, not to the last digit (measured on
regen at rtol 1e-8: peak currents within 5e-5; at rtol 1e-6 on plug, below). Members that
are the same parameter set give the same metrics exactly, and every member stays within
0.1 % of the reference path.
"""

import math
import re

import numpy as np
import pytest
from conftest import message_parts, same_message

from hbrake import fast, metrics
from hbrake._validate import ParameterError
from hbrake.display import agreement
from hbrake.machine import simulate_fixed_supply, thesis_table_iii
from hbrake.scenarios import run
from hbrake.simulate import DEFAULT_RTOL

RESULTS = metrics.result_names()
MEMBERS = [None, {"plug.R_ext": "6"}, {"plug.load_pu": "0.5"}, None]
UNBATCHED = 1e-5
"""Batched against unbatched compiled metrics (relative; see the module docstring)."""
REFERENCE = 1e-3
"""Batched against the reference (scipy) metrics: the compiled path's 0.1 %."""


def _worst(a: dict, b: dict) -> tuple[float, str]:
    worst = (0.0, "")
    for k in RESULTS:
        va, vb = a.get(k), b.get(k)
        if va is None or vb is None or not (math.isfinite(va) and math.isfinite(vb)):
            assert (va is None or not math.isfinite(va)) == (vb is None or not math.isfinite(vb)), k
            continue
        scale = max(abs(va), abs(vb))
        if scale > 1e-9:
            worst = max(worst, (abs(va - vb) / scale, k))
    return worst


@pytest.fixture(scope="module")
def batch():
    return fast.run_batch("plug", MEMBERS, rtol=1e-6, chunk=4)


@pytest.mark.parametrize("n", range(len(MEMBERS)))
def test_member_equals_unbatched_and_reference(batch, n):
    res = batch[n]
    assert not isinstance(res, Exception), res
    compiled = run("plug", MEMBERS[n], engine="diffrax", rtol=1e-6)
    reference = run("plug", MEMBERS[n])
    assert _worst(res.metrics, compiled.metrics)[0] <= UNBATCHED, _worst(res.metrics, compiled.metrics)
    assert _worst(res.metrics, reference.metrics)[0] <= REFERENCE, _worst(res.metrics, reference.metrics)
    assert list(res.frame.columns) == list(compiled.frame.columns)
    assert abs(len(res.frame) - len(compiled.frame)) <= 1  # the stop time to solver tolerance
    assert res.metrics["ledger_residual"] <= 1e-6


def test_same_member_same_metrics(batch):
    assert batch[0].metrics == batch[3].metrics


def test_bad_member_is_returned_not_raised():
    out = fast.run_batch("plug", [None, {"plug.R_ext": "-1"}, None, None], chunk=4)
    assert isinstance(out[1], ParameterError)
    assert not isinstance(out[0], Exception) and out[0].metrics == out[3].metrics


def test_members_of_another_structure_refused():
    with pytest.raises(ValueError, match="structure"):
        fast.run_batch("plug", [None, {"plug.coupling": "thesis"}, None, None], chunk=4)


def test_compiled_free_acceleration_equals_reference():
    p = thesis_table_iii()
    target = 0.95 * p.omega_b
    sol = simulate_fixed_supply(p, 220.0, 0.0, p.omega_b, 1.0, rtol=1e-10, atol=1e-10)
    k = int(np.argmax(sol.y[4] >= target))
    ts = np.linspace(sol.t[k - 1], sol.t[k], 20001)
    t_ref = float(ts[np.argmax(sol.sol(ts)[4] >= target)])
    t95, steps = fast.free_acceleration_time(p, 220.0, 0.95)
    assert steps > 0
    assert abs(t95 - t_ref) <= 5e-4 * t_ref  # the 0.05 %


def test_auto_solver_follows_the_physics():
    from hbrake.scenarios import build, resolve

    assert fast.solver_for(build("plug", resolve("plug")), fast.AUTO) == "tsit5"
    assert fast.solver_for(build("regen", resolve("regen")), fast.AUTO) == "rodas5p"
    res = run("plug", engine="diffrax", rtol=1e-6, solver=fast.AUTO)
    assert _worst(res.metrics, run("plug").metrics)[0] <= REFERENCE


@pytest.mark.parametrize("scenario, key", [("plug", "plug.soc0"), ("regen", "foc.soc0")])
def test_full_battery_runs_on_the_compiled_path(scenario, key):
    # At SOC 100 % the battery's domain margin starts at zero and grows while motoring: no
    # crossing (events fire falling through zero only, as on the reference path).
    res = run(scenario, {key: "100"}, engine="diffrax", rtol=1e-6)
    assert _worst(res.metrics, run(scenario, {key: "100"}).metrics)[0] <= REFERENCE
    assert res.metrics["ledger_residual"] <= 1e-6


def test_compiled_failure_names_the_reference_cause():
    # An empty pack under a high power demand: the compiled step turns non-finite; the reference
    # path from the segment's start names the physical cause, the same as the reference engine's.
    from hbrake._validate import SimulationError

    bad = {"foc.soc0": "1", "foc.P_max": "200000", "foc.T_max": "1000"}
    with pytest.raises(SimulationError) as ref:
        run("regen", bad)
    with pytest.raises(SimulationError) as comp:
        run("regen", bad, engine="diffrax")
    assert same_message(str(comp.value), str(ref.value), agreement(DEFAULT_RTOL["scipy"]))
    words, _ = message_parts(str(comp.value))
    assert "at t = # s: battery #: the power demand exceeds" in words
    # The first accepted step outside the domain: its time depends on the steps taken.
    t = float(re.search(r"at t = (\S+) s", str(comp.value)).group(1))
    assert t == pytest.approx(1.495, rel=1e-4)


def test_step_buffer_grows_until_it_suffices_or_reaches_the_limit():
    budgets: list[int] = []

    def attempt(max_steps: int) -> int:
        budgets.append(max_steps)
        return max_steps

    enough = fast.GROWTH * fast.MAX_STEPS
    assert fast._growing(attempt, lambda m: m < enough) == enough
    assert budgets == [fast.MAX_STEPS, enough]
    budgets.clear()
    assert fast._growing(attempt, lambda m: True) == fast.MAX_STEPS_LIMIT  # then it stops growing
    assert budgets == [fast.MAX_STEPS * fast.GROWTH**k for k in range(4)]


@pytest.mark.slow
def test_a_small_step_buffer_gives_the_same_run(monkeypatch, batch):
    """With a step buffer far too small, the single and the batched solves grow it and end where
    they end with the default one."""
    base = run("plug", None, engine="diffrax", rtol=1e-6).metrics
    monkeypatch.setattr(fast, "MAX_STEPS", 64)
    small = run("plug", None, engine="diffrax", rtol=1e-6).metrics
    assert small == pytest.approx(base, rel=1e-9, nan_ok=True)
    members = fast.run_batch("plug", [None, {"plug.R_ext": "6"}], rtol=1e-6, chunk=4)
    assert members[0].metrics == pytest.approx(batch[0].metrics, rel=UNBATCHED, nan_ok=True)
