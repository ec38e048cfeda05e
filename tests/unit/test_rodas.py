"""The Rodas5P solver (:mod:`hbrake._rodas`): its orders, measured on a stiff, nonlinear,
non-autonomous problem with fixed steps against a converged reference, and its result
against Kvaerno5 with adaptive steps and events."""

import diffrax
import jax
import jax.numpy as jnp
import numpy as np
import optimistix as optx
import pytest

from hbrake import fast  # noqa: F401  (float64 on the CPU)
from hbrake._rodas import T_B, T_B_HAT, Rodas5P

STIFF = 20.0
"""Rate of the fast decay of the test problem (1/s)."""


def _f(t, y, args):
    return jnp.stack([-STIFF * (y[0] - jnp.cos(t)) + y[1] * y[0], -(y[1] ** 2) + jnp.sin(3.0 * t)])


Y0 = jnp.array([1.0, 0.5])


def _reference(t1: float, ts=None):
    saveat = diffrax.SaveAt(ts=ts) if ts is not None else diffrax.SaveAt(t1=True)
    controller = diffrax.PIDController(rtol=1e-13, atol=1e-13)
    sol = diffrax.diffeqsolve(
        diffrax.ODETerm(_f),
        diffrax.Tsit5(),
        0.0,
        t1,
        1e-5,
        Y0,
        stepsize_controller=controller,
        saveat=saveat,
        max_steps=200_000,
    )
    return np.asarray(sol.ys)


def _fixed(n: int):
    return diffrax.diffeqsolve(
        diffrax.ODETerm(_f),
        Rodas5P(),
        0.0,
        1.0,
        1.0 / n,
        Y0,
        saveat=diffrax.SaveAt(t1=True, dense=True),
        max_steps=1000,
    )


def _order(errors: list[float]) -> float:
    return float(np.log2(errors[-2] / errors[-1]))


def test_weights_are_consistent():
    # The weights of the solution and of the embedded solution sum to one on y' = 1 (u = Γ k).
    step = Rodas5P().step(
        diffrax.ODETerm(lambda t, y, a: jnp.ones(1)), 0.0, 0.5, jnp.zeros(1), None, None, False
    )
    assert float(step[0][0]) == pytest.approx(0.5, rel=1e-14)
    assert float(step[1][0]) == pytest.approx(0.0, abs=1e-14)
    assert not np.allclose(T_B, T_B_HAT)


def test_global_error_falls_with_the_fifth_power_of_the_step():
    ref = _reference(1.0)[-1]
    errors = [float(np.max(np.abs(np.asarray(_fixed(n).ys[-1]) - ref))) for n in (20, 40, 80, 160)]
    assert 4.6 <= _order(errors) <= 5.6, errors


def test_embedded_solution_is_of_order_four():
    # One step of length h from y0: the embedded solution's local error falls as h^5.
    errors = []
    for n in (40, 80, 160):
        y1, err, *_ = Rodas5P().step(diffrax.ODETerm(_f), 0.0, 1.0 / n, Y0, None, None, False)
        errors.append(float(np.max(np.abs(np.asarray(y1 - err) - _reference(1.0 / n)[-1]))))
    assert 4.5 <= _order(errors) <= 5.6, errors


def test_dense_output_is_of_order_four_or_better():
    ts = np.linspace(0.0, 1.0, 101)
    ref = _reference(1.0, ts)
    errors = []
    for n in (20, 40, 80):
        sol = _fixed(n)
        errors.append(float(np.max(np.abs(np.asarray(jax.vmap(sol.evaluate)(ts)) - ref))))
    assert _order(errors) >= 3.8, errors


def test_adaptive_solve_with_an_event_agrees_with_kvaerno5():
    def cond(t, y, args, **kwargs):
        return y[1] - 0.3

    def solve(solver):
        return diffrax.diffeqsolve(
            diffrax.ODETerm(_f),
            solver,
            0.0,
            5.0,
            None,
            Y0,
            stepsize_controller=diffrax.PIDController(rtol=1e-9, atol=1e-9),
            event=diffrax.Event(cond, root_finder=optx.Newton(rtol=1e-12, atol=1e-12)),
            max_steps=10_000,
        )

    ours, theirs = solve(Rodas5P()), solve(diffrax.Kvaerno5())
    assert bool(ours.event_mask) and bool(theirs.event_mask)
    assert float(ours.ts[-1]) == pytest.approx(float(theirs.ts[-1]), rel=1e-7)
    np.testing.assert_allclose(np.asarray(ours.ys[-1]), np.asarray(theirs.ys[-1]), rtol=1e-7)
