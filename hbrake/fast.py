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
import threading
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import jax
import numpy as np

from hbrake import components as c
from hbrake.control import CurrentRegulatorGains, SpeedCommand, SpeedController
from hbrake.drive import Drive
from hbrake.machine import DqModel, fixed_supply_rates
from hbrake.simulate import DEFAULT_RTOL
from hbrake.tree import SLOTS

XLA_FLAG = "--xla_cpu_use_fusion_emitters=false"
"""XLA's CPU code generation for fusions, the older emitters (unless ``XLA_FLAGS`` already
sets it; XLA reads it when JAX starts its CPU backend, at the first computation, so it must
be set before that). Measured on the hybrid solve (Rodas5P): the compilation 8.8 → 2.9 s,
Tsit5's 6.2 → 2.0 s, a run ~5 % slower (131.5 → 138.7 ms)."""
if "xla_cpu_use_fusion_emitters" not in os.environ.get("XLA_FLAGS", ""):
    os.environ["XLA_FLAGS"] = f"{os.environ.get('XLA_FLAGS', '')} {XLA_FLAG}".strip()
jax.config.update("jax_enable_x64", True)
jax.config.update("jax_platforms", "cpu")

CACHE_DIR = Path(os.environ.get("HBRAKE_CACHE_DIR", Path.home() / ".cache" / "hbrake")) / "jax"
"""JAX's persistent compilation cache, the ``jax`` folder of ``HBRAKE_CACHE_DIR`` (default
``~/.cache/hbrake``; the IDAKLU engine's is ``idaklu`` beside it)."""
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


for _cls, _fields in SLOTS.items():
    _register_slots(_cls, _fields)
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


# --- the compiled integration (diffrax) ----------------------------------------------

import diffrax  # noqa: E402
import optimistix as optx  # noqa: E402

from hbrake._rodas import Rodas5P  # noqa: E402

MAX_CROSSINGS = 3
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
CONTROLLERS = {"": (0.0, 1.0), "pid": (0.3, 0.3)}
"""``(pcoeff, icoeff)`` of the step-size control, by the suffix of a solver's name
(``"kvaerno5-pid"``): diffrax's default I control, and the PID gains diffrax suggests for
stiff problems. Measured with Kvaerno5 (diffrax's default Newton settings) at rtol 1e-6
(benchmarks/run.py): PID takes 1,962 accepted steps on hybrid against 3,249 (regen 602
against 963), but on regen halving the tolerance then moves the peak battery current by
0.54 % (I control: 0.03 %), so it fails the issue's convergence rule and is not the
default."""
ROOT_TOL = 1e-12
"""Tolerance of the Newton root finder that locates the events (s, on the event time)."""


@jax.jit
def _rates(t, y, drive):
    """The drive's rates, jitted on its own: a solver traces the right-hand side at every
    stage, the Newton iteration and the Jacobian; as a jitted function it is traced once
    per structure and reused (XLA inlines it in the compiled solve). This cuts the tracing
    that a process does before it finds the compiled solve in the disk cache."""
    return drive.evaluate(t, y, outputs=False)[0]


@jax.jit
def _margin(t, y, drive):
    """:meth:`~hbrake.drive.Drive.domain_margin`, jitted for the same reason as :func:`_rates`."""
    return drive.domain_margin(t, y)


def _rates_term(t, y, drive):
    return _rates(t, y, drive)


def _solve(drive: Drive, y0, t0, t1, index, levels, rtol, atol, name: str, max_steps: int):
    kind, _, control = name.partition("-")
    solver = SOLVERS[kind]()
    pcoeff, icoeff = CONTROLLERS[control]

    def crossing(k):
        def cond(t, y, args, **kwargs):
            return y[index[k]] - levels[k]

        return cond

    def domain(t, y, args, **kwargs):
        return _margin(t, y, args)

    # Falling through zero only, as the reference path's events (direction −1): a margin that
    # starts at zero (a full battery, it = 0) and grows is no crossing.
    event = diffrax.Event(
        [crossing(k) for k in range(MAX_CROSSINGS)] + [domain],
        root_finder=optx.Newton(rtol=ROOT_TOL, atol=ROOT_TOL),
        direction=False,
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
        stepsize_controller=diffrax.PIDController(rtol=rtol, atol=atol, pcoeff=pcoeff, icoeff=icoeff),
        event=event,
        max_steps=max_steps,
        throw=False,
    )


KAPPA = 0.3
"""Early-convergence tolerance of the implicit solvers' Newton (chord) iteration
(:class:`diffrax.VeryChord`; diffrax's default is 1e-2). Measured on hybrid at rtol 1e-6
(benchmarks/run.py): with 1e-2 a third of the Kvaerno5 step attempts are rejected because
the iteration is judged not to converge (2,219 accepted and 853 rejected steps on the
plugged segment), with 0.3 1,302 and 361, and the CPU time of that segment falls from 266
to 187 ms; every metric stays within 0.01 % of the stored baseline and moves ≤ 0.07 % at
half the tolerance."""


def _implicit(cls, kappa: float = KAPPA):
    def make():
        return cls(root_finder=diffrax.with_stepsize_controller_tols(diffrax.VeryChord)(kappa=kappa))

    return make


SOLVERS = {
    "tsit5": diffrax.Tsit5,
    "dopri5": diffrax.Dopri5,
    "dopri8": diffrax.Dopri8,
    "bosh3": diffrax.Bosh3,
    "kvaerno3": _implicit(diffrax.Kvaerno3),
    "kvaerno4": _implicit(diffrax.Kvaerno4),
    "kvaerno5": _implicit(diffrax.Kvaerno5),
    "kvaerno5_default": diffrax.Kvaerno5,
    "rodas5p": Rodas5P,
}
"""The diffrax solvers the benchmark measures (explicit: Tsit5, Dopri5, Dopri8, Bosh3;
implicit with an autodiff Jacobian: Kvaerno3, Kvaerno4, Kvaerno5 with :data:`KAPPA`, and
Kvaerno5 with diffrax's default Newton settings; linearly implicit: Rodas5P, written here
against diffrax's solver interface since no diffrax release has a Rosenbrock method, see
:mod:`hbrake._rodas`)."""


@jax.jit(static_argnames=("solver", "max_steps"))
def solve_segment(drive, y0, t0, t1, index, levels, rtol, atol, solver="rodas5p", max_steps=MAX_STEPS):
    """One segment: the diffrax solution from ``t0`` to ``t1`` or the first event.

    ``solver``: a name of :data:`SOLVERS`, optionally with a :data:`CONTROLLERS` suffix.
    """
    return _solve(drive, y0, t0, t1, index, levels, rtol, atol, solver, max_steps)


@jax.jit(static_argnames=("solver", "max_steps"))
def solve_batch(drive, y0, t0, t1, index, levels, rtol, atol, solver="rodas5p", max_steps=MAX_STEPS):
    """:func:`solve_segment` for a batch: every argument but ``rtol`` has a leading member
    axis (``drive``: a pytree of stacked numbers); each member ends at its own event."""

    def one(d, y, a, b, i, lv, tol):
        return _solve(d, y, a, b, i, lv, rtol, tol, solver, max_steps)

    return jax.vmap(one)(drive, y0, t0, t1, index, levels, atol)


AUTO = "auto"
"""Solver name that chooses by the drive's physics (:func:`solver_for`)."""


def solver_for(drive: Drive, solver: str) -> str:
    """``solver``, or for :data:`AUTO`: Rodas5P (linearly implicit) when the drive has the FOC
    main machine, whose synchronous current regulator puts poles near π f₁/5 (an explicit
    method is then stability-bound: Tsit5 took 19,513 steps on regen against Kvaerno5's 577),
    and Tsit5 otherwise (the plug drive at rtol 1e-6: 197 steps in 33 ms of CPU time against
    1,588 in 152 ms for Kvaerno5 with diffrax's default Newton settings, metrics within
    0.0002 % of the reference). Rodas5P against Kvaerno5 (:data:`KAPPA`), same process, one
    core, rtol 1e-6: hybrid 2,326 against 2,949 step attempts (a Rodas5P step ~50 µs, one
    Jacobian and one factorisation; a Kvaerno5 step ~120 µs, a Newton iteration at each
    stage), 134.5 against 284.5 ms a run; regen 52.9 against 96.7 ms (benchmarks/run.py
    --quick, idle machine); every metric within 0.001 % of the reference."""
    if solver != AUTO:
        return solver
    return "rodas5p" if drive.main is not None else "tsit5"


_MAX_STEPS_REACHED = int(diffrax.RESULTS.max_steps_reached._value)  # type: ignore[attr-defined]


def _slots(crossings) -> list:
    return list(crossings) + [("", 0, -np.inf)] * (MAX_CROSSINGS - len(crossings))


def segment(drive: Drive, y0, t0: float, t1: float, crossings, rtol: float, solver: str):
    """``(t_end, y_end, dense, fired, steps, result)`` of one segment on the compiled path.

    ``crossings`` are ``(name, state index, level)``; ``fired`` is the name of the event that
    ended it, ``"domain"`` for the domain margin, or ``None``.
    """
    batch = getattr(_local, "batch", None)
    if batch is not None:
        reply = batch.ask(_local.member, (drive, y0, t0, t1, list(crossings)))
        if isinstance(reply, BaseException):
            raise reply
        return reply
    solver = solver_for(drive, solver)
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

    def attempt(max_steps: int):
        sol = solve_segment(*args, solver=solver, max_steps=max_steps)
        # One transfer of what the caller reads (each read of a device array is a sync).
        return sol, jax.device_get(
            (sol.result._value, sol.ts[-1], sol.ys[-1], sol.event_mask, sol.stats["num_steps"])
        )

    sol, (code, t_end, y_end, mask, steps) = _growing(attempt, lambda out: out[1][0] == _MAX_STEPS_REACHED)
    fired = _fired(slots, mask)
    return (float(t_end), np.asarray(y_end), lambda ts: _dense(sol, ts), fired, int(steps), sol.result)


def _growing(attempt: Callable[[int], Any], exhausted: Callable[[Any], bool]) -> Any:
    """``attempt(max_steps)``, again with :data:`GROWTH` times the step buffer while
    ``exhausted`` says the buffer ran out, up to :data:`MAX_STEPS_LIMIT`."""
    max_steps = MAX_STEPS
    while True:
        out = attempt(max_steps)
        if not exhausted(out) or max_steps >= MAX_STEPS_LIMIT:
            return out
        max_steps *= GROWTH


def _fired(slots: list, mask) -> str | None:
    """The name of the event whose ``mask`` entry is set (the domain margin last), or ``None``."""
    if mask is None:
        return None
    names = [n for n, _, _ in slots] + ["domain"]
    return next((n for n, hit in zip(names, mask, strict=True) if hit), None)


def _bucket(n: int) -> int:
    """Padded length of an output grid (a power of two ≥ 16): one compilation per bucket."""
    return max(16, 1 << max(n - 1, 0).bit_length())


def _dense(sol, ts, member=None) -> np.ndarray:
    """States × times from a segment's dense output (``member`` of a batched solution)."""
    ts = np.atleast_1d(np.asarray(ts, np.float64))
    padded = np.full(_bucket(ts.size), ts[-1] if ts.size else 0.0)
    padded[: ts.size] = ts
    # Only the interpolation crosses into compiled code: fewer leaves, a cheaper call (the
    # peak refinement of the metrics evaluates single points).
    if member is None:
        return np.asarray(dense_states(sol.interpolation, padded))[:, : ts.size]
    return np.asarray(dense_member(sol.interpolation, member, padded))[:, : ts.size]


@jax.jit
def dense_states(interpolation, ts):
    """States at the times ``ts`` (states × times) from a segment's dense output
    (``solution.interpolation``)."""
    return jax.vmap(interpolation.evaluate)(ts).T


@jax.jit
def dense_member(interpolation, member, ts):
    """:func:`dense_states` of member ``member`` of a batched solution."""
    one = jax.tree_util.tree_map(lambda x: x[member], interpolation)
    return jax.vmap(one.evaluate)(ts).T


# --- many parameter sets of one scenario at once -----------------------------------------

BATCH_CHUNK = 50
"""Members solved together by :func:`run_batch` (the dense-output buffers of a chunk are
held at once: Kvaerno5 keeps ~2 KB a step of the 14-state hybrid drive, so 50 members ×
4,096 steps ≈ 0.4 GB); a shorter last chunk is padded, so one compilation serves all."""

_local = threading.local()
"""``_local.batch``: the :class:`_Batch` that the current thread's segments go to."""


def _stack(trees):
    return jax.tree_util.tree_map(lambda *xs: np.stack([np.float64(x) for x in xs]), *trees)


class _Batch:
    """Lockstep of ``size`` members, each running :func:`hbrake.scenarios.run` in its own
    thread: a member's :func:`segment` call waits until every member still running has
    asked for its next segment (or finished); the coordinator then solves them all in one
    :func:`solve_batch` call and hands each its own slice of the solution."""

    def __init__(self, size: int, rtol: float, solver: str):
        self.size, self.rtol, self.solver = size, rtol, solver
        self.cond = threading.Condition()
        self.requests: dict[int, tuple] = {}
        self.replies: dict[int, Any] = {}
        self.finished: set[int] = set()

    def ask(self, member: int, request: tuple):
        with self.cond:
            self.requests[member] = request
            self.cond.notify_all()
            while member not in self.replies:
                self.cond.wait()
            return self.replies.pop(member)

    def finish(self, member: int) -> None:
        with self.cond:
            self.finished.add(member)
            self.cond.notify_all()

    def coordinate(self) -> None:
        """Solve rounds until every member has finished."""
        while True:
            with self.cond:
                while len(self.requests) + len(self.finished) < self.size:
                    self.cond.wait()
                if len(self.finished) == self.size:
                    return
                requests, self.requests = self.requests, {}
            replies = self._solve(requests)
            with self.cond:
                self.replies.update(replies)
                self.cond.notify_all()

    def _solve(self, requests: dict[int, tuple]) -> dict[int, tuple]:
        # Members that have finished repeat the first request with zero length.
        drive0, y00, t00, _, cr0 = next(iter(requests.values()))
        solver = solver_for(drive0, self.solver)
        pad = (drive0, y00, t00, t00, cr0)
        rows = [requests.get(i, pad) for i in range(self.size)]
        treedef = jax.tree_util.tree_structure(device(drive0))
        if any(jax.tree_util.tree_structure(device(r[0])) != treedef for r in rows):  # type: ignore[operator]
            raise ValueError("run_batch: the members' drives differ in structure; batch them separately")
        slots = [_slots(r[4]) for r in rows]
        batch = (
            _stack([r[0] for r in rows]),
            np.stack([np.asarray(r[1], np.float64) for r in rows]),
            np.array([r[2] for r in rows], np.float64),
            np.array([r[3] for r in rows], np.float64),
            np.array([[k for _, k, _ in s] for s in slots]),
            np.array([[lv for _, _, lv in s] for s in slots], np.float64),
            np.float64(self.rtol),
            np.stack([r[0].atol for r in rows]),
        )
        sol = _growing(
            lambda max_steps: solve_batch(*batch, solver=solver, max_steps=max_steps),
            lambda sol: bool((np.asarray(sol.result._value) == _MAX_STEPS_REACHED).any()),
        )
        ts, ys = np.asarray(sol.ts[:, -1]), np.asarray(sol.ys[:, -1])
        masks = np.asarray(sol.event_mask).T if sol.event_mask is not None else None
        steps = np.asarray(sol.stats["num_steps"])
        replies = {}
        for i in requests:
            result = jax.tree_util.tree_map(lambda x, i=i: x[i], sol.result)
            fired = _fired(slots[i], None if masks is None else masks[i])
            replies[i] = (float(ts[i]), ys[i], lambda t, i=i: _dense(sol, t, i), fired, int(steps[i]), result)
        return replies


def run_batch(
    scenario: str,
    overrides: Sequence[dict | None],
    *,
    rtol: float = DEFAULT_RTOL["diffrax"],
    solver: str = AUTO,
    chunk: int = BATCH_CHUNK,
) -> list:
    """:func:`hbrake.scenarios.run` on the compiled path for many parameter sets at once.

    Each entry of ``overrides`` is one member (``{"SECTION.KEY": value}`` or ``None``).
    Every member runs ``run(scenario, overrides, engine="diffrax")`` itself (the same
    phases loop, output table and metrics); only its segments are solved together: each
    round of segments is one vmapped :func:`solve_batch` of up to ``chunk`` members, in
    which every member ends at its own event. Returns, per member, its
    :class:`~hbrake.scenarios.Result` or the exception that ended it (a
    :class:`~hbrake.drive.SimulationError`, or a ``ParameterError`` for a bad input).
    Members must share the drive's structure (the discrete settings, such as the coupling
    or a separate auxiliary pack): otherwise ``ValueError``.
    """
    from hbrake._validate import number

    rtol = number("rtol", rtol, 0.0, 1e-3, low_open=True)
    out: list = []
    for start in range(0, len(overrides), chunk):
        out.extend(_run_chunk(scenario, list(overrides[start : start + chunk]), rtol, solver, chunk))
    return out


def _run_chunk(scenario: str, overrides: list, rtol: float, solver: str, size: int) -> list:
    from hbrake.scenarios import run

    n = len(overrides)
    batch = _Batch(size, rtol, solver)
    # The padding of a short chunk counts as finished: its slots solve zero-length segments.
    batch.finished.update(range(n, size))
    results: list = [None] * n

    def member(i: int) -> None:
        _local.batch, _local.member = batch, i
        try:
            results[i] = run(scenario, overrides[i], rtol=rtol, engine="diffrax", solver=solver)
        except Exception as exc:  # noqa: BLE001 - returned to the caller, per member
            results[i] = exc
        finally:
            batch.finish(i)

    threads = [threading.Thread(target=member, args=(i,), daemon=True) for i in range(n)]
    for th in threads:
        th.start()
    try:
        batch.coordinate()
    except BaseException as exc:
        # Release the waiting members with the error, then re-raise it.
        with batch.cond:
            batch.replies.update({i: exc for i in range(size)})
            batch.cond.notify_all()
        raise
    for th in threads:
        th.join()
    return results


# --- free acceleration (§2.3.2) on the compiled path -------------------------------------


def _free_rates(t, y, args):
    m, v_qs, v_ds, omega_e, J = args
    F_qs, F_ds, F_qr, F_dr, w_r = y
    dF, dw, _, _ = fixed_supply_rates(m, v_qs, v_ds, omega_e, 0.0, J, F_qs, F_ds, F_qr, F_dr, w_r)
    return jax.numpy.stack([*dF, dw])


@jax.jit(static_argnames=("solver",))
def _free_acceleration(m, v_qs, v_ds, omega_e, J, level, t_end, rtol, solver="tsit5"):
    def reached(t, y, args, **kwargs):
        *_, w_r = y
        return w_r - level

    return diffrax.diffeqsolve(
        diffrax.ODETerm(_free_rates),
        SOLVERS[solver](),
        0.0,
        t_end,
        None,
        jax.numpy.zeros(5),
        args=(m, v_qs, v_ds, omega_e, J),
        saveat=diffrax.SaveAt(t1=True),
        stepsize_controller=diffrax.PIDController(rtol=rtol, atol=rtol),
        event=diffrax.Event(reached, root_finder=optx.Newton(rtol=ROOT_TOL, atol=ROOT_TOL)),
        max_steps=MAX_STEPS,
        throw=False,
    )


def free_acceleration_time(
    p, v_qs: float, fraction: float, *, t_end: float = 1.0, rtol: float = 1e-6, solver: str = "tsit5"
) -> tuple[float, int]:
    """``(t, steps)``: first time the unloaded machine ``p`` (from rest, ``v_qs`` on the q
    axis in the synchronous frame at ``omega_b``) reaches ``fraction`` of the frame speed.

    The same equations as :func:`hbrake.machine.simulate_fixed_supply` (the
    :class:`~hbrake.machine.DqModel` methods), compiled, with the crossing located by the
    solver's event. ``nan`` if it is not reached by ``t_end``.
    """
    m = DqModel(p)
    sol = _free_acceleration(
        jax.tree_util.tree_map(np.float64, m),
        np.float64(v_qs),
        np.float64(0.0),
        np.float64(m.w_b),
        np.float64(p.J),
        np.float64(fraction * m.w_b),
        np.float64(t_end),
        np.float64(rtol),
        solver=solver,
    )
    hit = sol.event_mask is not None and bool(np.asarray(sol.event_mask))
    return (float(sol.ts[-1]) if hit else float("nan")), int(sol.stats["num_steps"])
