"""The IDAKLU engine: SUNDIALS IDA with the KLU sparse solver (``pybammsolvers``), on the
components traced into CasADi functions.

The equations are the components' (:mod:`hbrake.model.components`: the machines' eqs 2.33–2.50
and the §3.2–§3.3 controllers, the batteries' eqs 2.51–2.53, the shaft's eq. 2.50),
traced once per drive structure with the drive's numbers and the crossing levels as the
solver's inputs ``p`` (:mod:`hbrake.model.tree`), so that one solver object serves every
segment of one structure. The ODE ``y' = f(t, y)`` is handed to IDA in its residual form
``f − y'`` (the extension forms it from ``rhs_alg = f`` and the identity mass matrix):

* ``rhs_alg(t, y, p)`` = f; ``jac_times_cjmass(t, y, p, cj)`` = ∂f/∂y − cj I (sparse);
  ``jac_action(t, y, p, v)`` = (∂f/∂y) v; ``mass_action(v)`` = v;
* ``events(t, y, p)``: :data:`MAX_CROSSINGS` crossing slots ``s·y − level`` (``s`` a
  one-hot selector, an unused slot ``0·y + 1``) and the drive's domain margin less its
  level (0, or :data:`ZERO_START` below it for a margin that starts at zero). IDA has no
  root direction: it stops at the first zero of any event, right only while every event
  starts non-negative and fires falling, as hbrake's do (:func:`solve` asserts it); and it
  reports an event that is zero at the start as fired there (measured: plug at SOC 100 %,
  where the charge margin starts at 0 and grows), hence the margin's level.

For the post-processing's peak searches, :func:`outputs` gives the drive's outputs
(:func:`hbrake.solve.traced.outputs_block`, the same traced equations) on generated C, by
blocks of times.

The functions are generated as C, compiled by the system C compiler (:data:`CFLAGS`: no
``-march=native``, no fused multiply-adds, so that results depend on the CPU no more than
they must) and cached on disk by a hash of the generated code (``HBRAKE_CACHE_DIR/idaklu/``,
default ``~/.cache/hbrake/idaklu/``); without a C compiler CasADi's virtual machine
evaluates them. This is the only module that touches ``pybammsolvers``, whose Python API is
internal to PyBaMM: its calling convention is PyBaMM's ``IDAKLUSolver.set_up`` for the
pinned version, checked by :func:`check_versions`.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import os
import shutil
import subprocess
import tempfile
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hbrake.errors import ParameterError
from hbrake.model import tree
from hbrake.model.drive import Drive
from hbrake.solve import traced

PINS = {"pybammsolvers": "0.14.1", "casadi": "3.8.1"}
"""The exact versions the calling convention was written for (pybammsolvers is built against
this casadi; pyproject.toml and requirements.lock pin both)."""
MAX_CROSSINGS = 3
"""Crossing slots of a solver (unused slots never fire): one solver serves every phase."""
CFLAGS = ("-O2", "-ffp-contract=off", "-fPIC", "-shared")
"""Flags of the generated C's compilation (portable code: no ``-march=native``)."""
CACHE_DIR = Path(os.environ.get("HBRAKE_CACHE_DIR") or Path.home() / ".cache" / "hbrake") / "idaklu"
"""Compiled functions, one shared library per generated source (``HBRAKE_CACHE_DIR`` sets the
parent folder; unset or empty: ``~/.cache/hbrake``)."""
ZERO_START = 1e-12
"""How far below zero the domain event fires when the domain margin starts at exactly zero
(a full battery): IDA would report it fired at the start; the margin is relative, so this is
far inside :data:`hbrake.solve.simulate.BOUNDARY`, where the accepted steps' check counts a state as
outside."""
ROOT_RETURN = 2
"""IDA's flag of a solve that stopped at an event (negative: a failure)."""
OPTIONS: dict[str, Any] = {
    "print_stats": False,
    "jacobian": "sparse",
    "preconditioner": "BBDP",
    "precon_half_bandwidth": 5,
    "precon_half_bandwidth_keep": 5,
    "num_threads": 1,
    "num_solvers": 1,
    "linear_solver": "SUNLinSol_KLU",
    "linsol_max_iterations": 5,
    "epsilon_linear_tolerance": 0.05,
    "increment_factor": 1.0,
    "linear_solution_scaling": True,
    "silence_sundials_errors": True,
    "max_order_bdf": 5,
    "max_num_steps": 100000,
    "dt_init": 0.0,
    "dt_min": 0.0,
    "dt_max": 0.0,
    "max_error_test_failures": 10,
    "max_nonlinear_iterations": 40,
    "max_convergence_failures": 100,
    "nonlinear_convergence_coefficient": 0.33,
    "suppress_algebraic_error": False,
    "hermite_interpolation": True,
    "hermite_reduction_factor": 1.0,
    "nonlinear_convergence_coefficient_ic": 0.0033,
    "max_num_steps_ic": 50,
    "max_num_jacobians_ic": 40,
    "max_num_iterations_ic": 100,
    "max_linesearch_backtracks_ic": 5,
    "linesearch_off_ic": False,
    "init_all_y_ic": False,
    "calc_ic": False,
    "newton_step_tol": 1e-4,
    "newton_mode": "auto",
    "num_steps_no_progress": 0,
    "t_no_progress": 0.0,
}
"""The solver options, every key PyBaMM's ``IDAKLUSolver`` passes (the extension reads them one
by one). ``calc_ic`` off: an ODE's consistent ``y'`` is ``f(y)``, given; sundials' messages
silenced (a failure is reported by hbrake, with its physical cause)."""


def check_versions() -> None:
    """Raise ``RuntimeError`` unless the installed pybammsolvers and casadi are :data:`PINS`
    and the extension shares this casadi (functions are passed to it by pointer)."""

    # deferred: the compiled engine's library is imported on first use, never on import
    from pybammsolvers import idaklu

    found = {name: importlib.metadata.version(name) for name in PINS}
    if found != PINS:
        raise RuntimeError(f"the IDAKLU engine needs {PINS}, found {found}")
    if not idaklu.shares_python_casadi:
        raise RuntimeError("pybammsolvers' extension does not link the Python package's casadi")


def compiler() -> str | None:
    """The system C compiler (``CC``, else ``cc``), or ``None``: CasADi's virtual machine then
    evaluates the functions.

    Returns
    -------
    str or None
        The compiler's path.
    """
    return shutil.which(os.environ.get("CC", "cc"))


@dataclass
class Solver:
    """One IDA solver group of a drive structure and what :func:`solve` needs with it."""

    group: Any
    rates: Any
    """``rates(t, y, p)``, callable from Python (the start's ``y'``)."""
    events: Any
    """``events(t, y, p)``, callable from Python (which event fired)."""
    size: int
    n_leaves: int
    compiled: bool
    """Generated C (else CasADi's virtual machine)."""
    keep: tuple
    """The functions the solver points to (kept alive with it)."""
    lock: threading.Lock = field(default_factory=threading.Lock)
    """One solve at a time (the solver group holds its integrator's state)."""


def _expressions(structure: Any, n_leaves: int) -> tuple[dict, int, int]:
    """The functions' (arguments, expression) by name, the number of states and of inputs."""
    # deferred: casadi is imported on first use, never on import (the layers' contract)
    import casadi as ca

    p = ca.SX.sym("p", n_leaves)
    drive: Drive = tree.unflatten(structure, [p[i] for i in range(n_leaves)])
    n = drive.layout.size
    sel = ca.SX.sym("sel", n, MAX_CROSSINGS)
    levels = ca.SX.sym("levels", MAX_CROSSINGS)
    margin_level = ca.SX.sym("margin_level")
    P = ca.vertcat(p, ca.vec(sel), levels, margin_level)
    t, y, cj, v = ca.SX.sym("t"), ca.SX.sym("y", n), ca.SX.sym("cj"), ca.SX.sym("v", n)
    ys = [y[i] for i in range(n)]
    f = drive.evaluate(t, ys, outputs=False)[0]
    J = ca.jacobian(f, y)
    crossings = [ca.dot(sel[:, k], y) - levels[k] for k in range(MAX_CROSSINGS)]
    events = ca.vertcat(*crossings, drive.domain_margin(t, ys) - margin_level)
    return (
        {
            "rhs_alg": ([t, y, P], f),
            "jac_times_cjmass": ([t, y, P, cj], J - cj * ca.SX.eye(n)),
            "jac_action": ([t, y, P, v], ca.mtimes(J, v)),
            "mass_action": ([v], v),
            "events": ([t, y, P], events),
        },
        n,
        int(P.numel()),
    )


def _compiled(functions: dict) -> dict | None:
    """The functions as generated C in a shared library (cached by the source's hash), or
    ``None`` without a C compiler."""
    # deferred: casadi is imported on first use, never on import (the layers' contract)
    import casadi as ca

    cc = compiler()
    if cc is None:
        return None
    with tempfile.TemporaryDirectory() as tmp:
        gen = ca.CodeGenerator("hbrake_idaklu.c", {"with_header": False})
        for fn in functions.values():
            gen.add(fn)
        gen.generate(tmp + os.sep)
        source = Path(tmp, "hbrake_idaklu.c").read_bytes()
        key = hashlib.sha256(source + " ".join(CFLAGS).encode()).hexdigest()[:16]
        lib = CACHE_DIR / f"{key}.so"
        if not lib.is_file():
            try:
                CACHE_DIR.mkdir(parents=True, exist_ok=True)
                if not os.access(CACHE_DIR, os.W_OK):
                    raise PermissionError(13, "not writable")
            except OSError as exc:  # the environment's folder: bad input, not a bug
                raise ParameterError(
                    f"HBRAKE_CACHE_DIR: cannot make the compile cache {CACHE_DIR} ({exc.strerror or exc}): "
                    "give a folder it may create or write"
                ) from None
            part = CACHE_DIR / f".{key}.{os.getpid()}.so"
            subprocess.run([cc, *CFLAGS, str(Path(tmp, "hbrake_idaklu.c")), "-o", str(part)], check=True)
            part.replace(lib)  # atomic: a concurrent build writes the same file
    return {name: ca.external(name, str(lib)) for name in functions}


@functools.lru_cache(maxsize=32)
def solver(structure: Any, n_leaves: int, rtol: float, atol: tuple[float, ...]) -> Solver:
    """The IDA solver of a drive structure (cached per structure and tolerances).

    Parameters
    ----------
    structure : object
        A drive's structure from :func:`hbrake.model.tree.flatten`.
    n_leaves : int
        The number of its leaves.
    rtol : float
        Relative tolerance.
    atol : tuple of float
        Absolute tolerance of each state.

    Returns
    -------
    Solver
        The solver group and the functions it uses.
    """
    # deferred: casadi is imported on first use, never on import (the layers' contract)
    import casadi as ca
    from pybammsolvers import idaklu

    check_versions()
    exprs, n, n_inputs = _expressions(structure, n_leaves)
    vm = {name: ca.Function(name, args, [out]) for name, (args, out) in exprs.items()}
    fns = _compiled(vm) or vm
    empty = {name: ca.Function(name, [], []) for name in ("sens", "alg_res", "alg_jac", "upsampling")}
    keep = tuple(fns.values()) + tuple(empty.values())

    def ptr(fn):
        return idaklu.shared_function(int(fn.this))

    sp = vm["jac_times_cjmass"].sparsity_out(0)
    group = idaklu.create_casadi_solver_group(
        number_of_states=n,
        number_of_parameters=0,
        rhs_alg=ptr(fns["rhs_alg"]),
        jac_times_cjmass=ptr(fns["jac_times_cjmass"]),
        jac_times_cjmass_colptrs=np.array(sp.colind(), np.int64),
        jac_times_cjmass_rowvals=np.array(sp.row(), np.int64),
        jac_times_cjmass_nnz=sp.nnz(),
        jac_bandwidth_lower=sp.bw_lower(),
        jac_bandwidth_upper=sp.bw_upper(),
        jac_action=ptr(fns["jac_action"]),
        mass_action=ptr(fns["mass_action"]),
        sens=ptr(empty["sens"]),
        events=ptr(fns["events"]),
        number_of_events=MAX_CROSSINGS + 1,
        rhs_alg_id=np.ones(n),
        atol=np.asarray(atol, float),
        rtol=rtol,
        inputs=n_inputs,
        var_fcns=[],
        dvar_dy_fcns=[],
        dvar_dp_fcns=[],
        options=dict(OPTIONS),
        alg_res=ptr(empty["alg_res"]),
        alg_jac=ptr(empty["alg_jac"]),
        upsampling_fcn=ptr(empty["upsampling"]),
    )
    return Solver(group, vm["rhs_alg"], vm["events"], n, n_leaves, fns is not vm, keep)


@functools.lru_cache(maxsize=32)
def _outputs_function(structure: Any, n_leaves: int) -> tuple[Any, tuple[str, ...]]:
    """:func:`hbrake.solve.traced.outputs_block` as generated C (``None`` without a C compiler)
    and its outputs' names."""
    block, names = traced.outputs_block(structure, n_leaves)
    fns = _compiled({"outputs_block": block})
    return (None if fns is None else fns["outputs_block"]), names


def outputs(flat: tuple) -> traced.Outputs | None:
    """The drive's outputs on generated C (:class:`hbrake.solve.traced.Outputs`), or ``None``
    without a C compiler (CasADi's virtual machine is slower than NumPy there).

    Parameters
    ----------
    flat : tuple
        :func:`hbrake.model.tree.flatten` of the drive.

    Returns
    -------
    hbrake.solve.traced.Outputs or None
        The evaluator at the drive's numbers.
    """
    leaves, structure = flat
    function, names = _outputs_function(structure, len(leaves))
    return None if function is None else traced.Outputs(function, names, np.asarray(leaves, float))


@dataclass
class Solution:
    """What :func:`solve` returns: the accepted steps and the outcome."""

    t: np.ndarray
    y: np.ndarray
    """States (states × steps)."""
    yp: np.ndarray
    """Their derivatives (states × steps): with ``y`` the cubic Hermite dense output."""
    fired: int | None
    """The event that stopped the solve (its index; the last is the domain margin)."""
    flag: int
    """IDA's return flag (< 0: a failure)."""
    message: str
    steps: int
    flat: tuple
    """:func:`hbrake.model.tree.flatten` of the drive."""


def solve(drive: Drive, y0: np.ndarray, t0: float, t1: float, crossings, rtol: float) -> Solution:
    """Integrate ``drive`` from ``(t0, y0)`` to ``t1`` or the first event.

    Parameters
    ----------
    drive : hbrake.model.drive.Drive
        The drive.
    y0 : numpy.ndarray
        The start state.
    t0, t1 : float
        The interval (s).
    crossings : sequence
        ``(name, state index, level)`` of each terminal crossing (falling through the level).
    rtol : float
        Relative tolerance.

    Returns
    -------
    Solution
        The steps, the event that fired and IDA's flag.
    """
    # deferred: the compiled engine's library is imported on first use, never on import
    from pybammsolvers import idaklu

    if len(crossings) > MAX_CROSSINGS:
        raise ValueError(f"at most {MAX_CROSSINGS} crossings a segment")
    leaves, structure = flat = tree.flatten(drive)
    s = solver(structure, len(leaves), rtol, tuple(drive.atol))
    sel = np.zeros((s.size, MAX_CROSSINGS))
    levels = np.full(MAX_CROSSINGS, -1.0)  # an unused slot: 0 - (-1) = 1, never zero
    for k, (_, index, level) in enumerate(crossings):
        sel[index, k], levels[k] = 1.0, level
    p = np.concatenate([leaves, sel.ravel(order="F"), levels, [0.0]])
    y0 = np.asarray(y0, float)
    # Through CasADi's function buffer (~1 µs a call; a call on NumPy arrays converts them to
    # CasADi matrices, ~0.2 ms).
    events = traced.Evaluator(s.events, p)
    g0 = events(t0, y0).ravel()
    # IDA stops at any zero: an event is right only if it starts non-negative and fires
    # falling; one that starts at zero would fire at once (a crossing at its level does not
    # reach here: the phase ends without a segment).
    assert (g0 >= 0.0).all(), f"an event starts negative: {g0}"
    if g0[-1] == 0.0:
        p[-1] = -ZERO_START
        events = traced.Evaluator(s.events, p)
    yp0 = traced.Evaluator(s.rates, p)(t0, y0).ravel()
    with s.lock:
        sol = s.group.solve(np.array([t0, t1]), np.array([]), y0[None], yp0[None], p[None])[0]
    t = np.asarray(sol.t)
    y = np.asarray(sol.y).reshape(t.size, s.size).T
    yp = np.asarray(sol.yp).reshape(t.size, s.size).T
    fired = None
    if sol.flag == ROOT_RETURN:
        g = events(t[-1], y[:, -1]).ravel()
        fired = int(np.argmin(np.abs(g)))
    message = "" if sol.flag >= 0 else idaklu.sundials_error_message(sol.flag)
    return Solution(t, y, yp, fired, int(sol.flag), message, int(t.size), flat)
