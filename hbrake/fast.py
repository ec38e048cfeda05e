"""The compiled path: the components' equations traced by JAX (float64, CPU).

The components (:mod:`hbrake.components`) and the drive (:mod:`hbrake.drive`) are
frozen dataclasses of numbers; here they are registered as JAX pytrees (their numbers are
leaves, so a new parameter value does not recompile; the few discrete settings listed in
each class's ``STATIC`` are part of the compiled structure), and the right-hand side is
compiled once per structure of drive. Compilations are cached on disk
(:data:`CACHE_DIR`), so a new process does not compile again.
"""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

from hbrake import components as c
from hbrake.battery import BatteryModel
from hbrake.control import CurrentRegulatorGains, SpeedCommand, SpeedController
from hbrake.drive import Drive
from hbrake.machine import DqModel

jax.config.update("jax_enable_x64", True)
jax.config.update("jax_platforms", "cpu")

CACHE_DIR = Path(os.environ.get("HBRAKE_CACHE_DIR", Path.home() / ".cache" / "hbrake" / "jax"))
"""JAX's persistent compilation cache (``HBRAKE_CACHE_DIR`` overrides it)."""
jax.config.update("jax_compilation_cache_dir", str(CACHE_DIR))
jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)


def _register_slots(cls, fields: tuple[str, ...]) -> None:
    """A ``__slots__`` class of numbers as a pytree (``p``, the source parameters, dropped)."""

    def flatten(obj):
        return tuple(getattr(obj, f) for f in fields), None

    def unflatten(_, leaves):
        obj = object.__new__(cls)
        for f, v in zip(fields, leaves, strict=True):
            setattr(obj, f, v)
        obj.p = None
        return obj

    jax.tree_util.register_pytree_node(cls, flatten, unflatten)


def _register_dataclass(cls) -> None:
    """A frozen dataclass as a pytree: fields in ``STATIC`` are structure, the rest leaves.

    Unflattening bypasses ``__init__``: the values were checked when the object was made,
    and inside a trace they are tracers, which the checks would refuse.
    """
    static = tuple(getattr(cls, "STATIC", ()))
    names = [f.name for f in dataclasses.fields(cls)]
    data = [n for n in names if n not in static]
    meta = [n for n in names if n in static]

    def flatten(obj):
        return [getattr(obj, n) for n in data], tuple(getattr(obj, n) for n in meta)

    def unflatten(aux, leaves):
        obj = object.__new__(cls)
        for n, v in zip(data, leaves, strict=True):
            object.__setattr__(obj, n, v)
        for n, v in zip(meta, aux, strict=True):
            object.__setattr__(obj, n, v)
        return obj

    jax.tree_util.register_pytree_node(cls, flatten, unflatten)


_register_slots(DqModel, ("w_b", "X_ml", "X_ls", "X_lr", "a_s", "a_r", "k_T", "pole_pairs", "R_s", "R_r"))
_register_slots(BatteryModel, ("E_0", "R", "A", "B", "Q", "KQ", "Q_10", "inv_tau", "V_max"))
for _cls in (
    SpeedController,
    CurrentRegulatorGains,
    SpeedCommand,
    c.FocMachine,
    c.PluggedMachine,
    c.Battery,
    c.VehicleShaft,
    c.LoadShaft,
    c.Ledger,
    c.PowerCoupling,
    c.ThesisCoupling,
    Drive,
):
    _register_dataclass(_cls)


def device(drive: Drive) -> Drive:
    """``drive`` with its numbers as float64 NumPy scalars: compiled code takes them as
    arguments without a retrace (``jnp.asarray`` per leaf costs ~50 µs a leaf)."""
    return jax.tree_util.tree_map(np.float64, drive)


@jax.jit
def _rates(t, y, drive: Drive):
    return drive.evaluate(t, y, outputs=False)[0]


@jax.jit
def _margin(t, y, drive: Drive):
    return drive.domain_margin(t, y)


def numpy_functions(drive: Drive):
    """``(f, g)``: the compiled right-hand side ``f(t, y) -> ndarray`` of ``drive`` and its
    domain margin ``g(t, y) -> float`` (:meth:`~hbrake.drive.Drive.domain_margin`), for scipy."""
    d = device(drive)

    def f(t, y):
        return np.asarray(_rates(t, y, d))

    def g(t, y):
        return float(_margin(t, y, d))

    return f, g


# --- the compiled integration (diffrax) ----------------------------------------------

import diffrax  # noqa: E402
import optimistix as optx  # noqa: E402

MAX_CROSSINGS = 2
"""Event slots of a compiled segment (unused slots never fire), so that one compilation
serves every phase of a drive."""
MAX_STEPS = 4096
"""Steps of the first attempt at a segment (the dense output's buffer has this many
entries: its size, not the steps taken, sets the cost of a step's write, measured 2.4×
faster per step on regen than 50,000). A segment that needs more is solved again with
:data:`GROWTH` times the buffer, up to :data:`MAX_STEPS_LIMIT`."""
GROWTH = 8
MAX_STEPS_LIMIT = 4096 * 8**3
"""Bound on the steps of one segment."""
PID = {"pcoeff": 0.3, "icoeff": 0.3}
"""PID step-size control (the I-only default: ``pcoeff = 0, icoeff = 1``). Measured on the
hybrid stop with Kvaerno5 at rtol 1e-6: 1,962 accepted steps against 3,249 (regen 620
against 963), every metric within 0.1 % of the reference (benchmarks/run.py)."""
ROOT_TOL = 1e-12
"""Tolerance of the Newton root finder that locates the events (s, on the event time)."""


def _rates_term(t, y, drive):
    return drive.evaluate(t, y, outputs=False)[0]


def _solve(drive: Drive, y0, t0, t1, index, levels, rtol, atol, solver, max_steps: int):
    def crossing(k):
        def cond(t, y, args, **kwargs):
            return y[index[k]] - levels[k]

        return cond

    def domain(t, y, args, **kwargs):
        return args.domain_margin(t, y)

    event = diffrax.Event(
        [crossing(k) for k in range(MAX_CROSSINGS)] + [domain],
        root_finder=optx.Newton(rtol=ROOT_TOL, atol=ROOT_TOL),
    )
    return diffrax.diffeqsolve(
        diffrax.ODETerm(_rates_term),
        solver,
        t0,
        t1,
        None,
        y0,
        args=drive,
        saveat=diffrax.SaveAt(t1=True, dense=True),
        stepsize_controller=diffrax.PIDController(rtol=rtol, atol=atol, **PID),
        event=event,
        max_steps=max_steps,
        throw=False,
    )


SOLVERS = {
    "tsit5": diffrax.Tsit5,
    "dopri5": diffrax.Dopri5,
    "dopri8": diffrax.Dopri8,
    "bosh3": diffrax.Bosh3,
    "kvaerno3": diffrax.Kvaerno3,
    "kvaerno4": diffrax.Kvaerno4,
    "kvaerno5": diffrax.Kvaerno5,
}
"""The diffrax solvers the benchmark measures (explicit: Tsit5, Dopri5, Dopri8, Bosh3;
implicit with an autodiff Jacobian: Kvaerno3, Kvaerno4, Kvaerno5)."""


@jax.jit(static_argnames=("solver", "max_steps"))
def solve_segment(drive, y0, t0, t1, index, levels, rtol, atol, solver="kvaerno5", max_steps=MAX_STEPS):
    """One segment: the diffrax solution from ``t0`` to ``t1`` or the first event."""
    return _solve(drive, y0, t0, t1, index, levels, rtol, atol, SOLVERS[solver](), max_steps)


@jax.jit(static_argnames=("solver", "max_steps"))
def solve_batch(drive, y0, t0, t1, index, levels, rtol, atol, solver="kvaerno5", max_steps=MAX_STEPS):
    """:func:`solve_segment` for a batch: every argument but ``rtol`` has a leading member
    axis (``drive``: a pytree of stacked numbers); each member ends at its own event."""

    def one(d, y, a, b, i, lv, tol):
        return _solve(d, y, a, b, i, lv, rtol, tol, SOLVERS[solver](), max_steps)

    return jax.vmap(one)(drive, y0, t0, t1, index, levels, atol)


def _slots(crossings) -> list:
    return list(crossings) + [("", 0, -np.inf)] * (MAX_CROSSINGS - len(crossings))


def _steps_exhausted(result) -> bool:
    return bool(result == diffrax.RESULTS.max_steps_reached)


def segment(drive: Drive, y0, t0: float, t1: float, crossings, rtol: float, solver: str):
    """``(t_end, y_end, dense, fired, steps, result)`` of one segment on the compiled path.

    ``crossings`` are ``(name, state index, level)``; ``fired`` is the name of the event that
    ended it, ``"domain"`` for the domain margin, or ``None``.
    """
    slots = _slots(crossings)
    args = (
        device(drive),
        np.asarray(y0, np.float64),
        np.float64(t0),
        np.float64(t1),
        np.array([k for _, k, _ in slots]),
        np.array([lv for _, _, lv in slots], np.float64),
        np.float64(rtol),
        drive.atol,
    )
    max_steps = MAX_STEPS
    while True:
        sol = solve_segment(*args, solver=solver, max_steps=max_steps)
        if not _steps_exhausted(sol.result) or max_steps >= MAX_STEPS_LIMIT:
            break
        max_steps *= GROWTH
    fired = None
    if sol.event_mask is not None:
        mask = [bool(m) for m in np.asarray(sol.event_mask)]
        names = [n for n, _, _ in slots] + ["domain"]
        fired = next((n for n, hit in zip(names, mask, strict=True) if hit), None)
    return (
        float(sol.ts[-1]),
        np.asarray(sol.ys[-1]),
        lambda ts: _dense(sol, ts),
        fired,
        int(sol.stats["num_steps"]),
        sol.result,
    )


def _bucket(n: int) -> int:
    """Padded length of an output grid (a power of two ≥ 16): one compilation per bucket."""
    return max(16, 1 << max(n - 1, 0).bit_length())


def _dense(sol, ts, member=None) -> np.ndarray:
    """States × times from a segment's dense output (``member`` of a batched solution)."""
    ts = np.atleast_1d(np.asarray(ts, np.float64))
    padded = np.full(_bucket(ts.size), ts[-1] if ts.size else 0.0)
    padded[: ts.size] = ts
    if member is None:
        return np.asarray(dense_states(sol, padded))[:, : ts.size]
    return np.asarray(dense_member(sol, member, padded))[:, : ts.size]


@jax.jit
def dense_states(sol, ts):
    """States at the times ``ts`` (states × times) from a segment's dense output."""
    return jax.vmap(sol.evaluate)(ts).T


@jax.jit
def dense_member(sol, member, ts):
    """:func:`dense_states` of member ``member`` of a batched solution."""
    one = jax.tree_util.tree_map(lambda x: x[member], sol)
    return jax.vmap(one.evaluate)(ts).T
