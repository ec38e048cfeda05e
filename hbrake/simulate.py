"""Scenarios as data: a list of phases run by one generic loop.

A :class:`Phase` says what switches when it begins (a function of the drive), which named
events end it (:class:`Crossing`: a state falls through a level) and which phase follows
each event (``None``: the run is complete). Phases are integrated in segments between the
kinks of the inputs (the speed command's corners), so that no solver step straddles a
kink; events keep their exact crossing times.

Domain limits are checked on accepted steps only (a trial state that the step-size
control rejects never fails a run): the battery's charge and terminal voltage (§2.4) and
whether it can deliver the demanded power. An accepted state outside them, or a solver
that gives up, ends the run with :class:`~hbrake.drive.SimulationError`, naming the time.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from hbrake.battery import BatteryDomainError
from hbrake.drive import Drive, SimulationError

MAX_SEGMENTS = 64
"""Bound on the segments of one run (phases × kinks): the loop always ends."""


@dataclass(frozen=True)
class Crossing:
    """Terminal event: the state ``state`` (``part.name``) falls through ``level``.

    ``level`` is a number, or a function of the state at the start of the phase.
    """

    name: str
    state: str
    level: float | Callable[[np.ndarray], float]


@dataclass(frozen=True)
class Phase:
    """One stage of a scenario."""

    name: str
    t_end: float
    """Latest end (s); reaching it fires the event ``t_end``."""
    then: Mapping[str, str | None]
    """Next phase for each event name (``None``: done). An event not listed is an error."""
    ends: tuple[Crossing, ...] = ()
    switch: Callable[[Drive], Drive] | None = None
    """What changes when the phase begins."""


@dataclass(frozen=True)
class Segment:
    """One integrated piece: its phase, drive, accepted steps and dense output."""

    phase: str
    drive: Drive
    t: np.ndarray
    """Accepted step times (s)."""
    y: np.ndarray
    """States at the accepted steps (states × steps)."""
    dense: Callable[[np.ndarray], np.ndarray]
    """States at any times within the segment (states × times)."""
    fired: str | None
    """The event that ended the segment (``None``: it reached its end time)."""
    evaluations: int


def _scipy_segment(phase: str, drive: Drive, y0, t0: float, t1: float,
                   crossings: Sequence[tuple[str, int, float]], rtol: float) -> Segment:
    from hbrake.fast import numpy_rhs

    def event(k, level):
        def g(t, y):
            return y[k] - level

        g.terminal, g.direction = True, -1  # type: ignore[attr-defined]
        return g

    events = [event(k, level) for _, k, level in crossings]
    sol = solve_ivp(numpy_rhs(drive), (t0, t1), np.asarray(y0, float), method="LSODA",
                    rtol=rtol, atol=drive.atol, dense_output=True, events=events or None)
    check_domain(drive, sol.t, sol.y)
    if sol.status == -1:
        raise SimulationError(f"solver failed at t = {sol.t[-1]:.6g} s ({state_text(drive, sol.y[:, -1])}): "
                              f"{sol.message}")
    fired = None
    if sol.status == 1:
        fired = next(name for (name, _, _), te in zip(crossings, sol.t_events, strict=True)
                     if te.size)
    return Segment(phase, drive, sol.t, sol.y, sol.sol, fired, int(sol.nfev))


def state_text(drive: Drive, y) -> str:
    """A few key states for an error message."""
    names = ("shaft.omega_r", "main.F_dr", "aux.F_qs", "battery_1.it", "battery_1.i_star")
    lay = drive.layout
    return ", ".join(f"{n} = {y[lay.index(n)]:.6g}" for n in names if n in lay.names)


def check_domain(drive: Drive, t: np.ndarray, y: np.ndarray) -> None:
    """Raise :class:`SimulationError` at the first accepted step outside the §2.4 limits."""
    _, out = drive.evaluate(t, y)
    for n in (1, 2):
        battery = getattr(drive, f"battery_{n}")
        if battery is None:
            continue
        b = battery.model
        s = drive.part_state(f"battery_{n}", y)
        V, i, margin = out[f"v_batt_{n}"], out[f"i_batt_{n}"], out[f"margin_{n}"]
        bad = np.flatnonzero((margin < 0.0) | (s.it < 0.0) | (s.it >= b.Q) | (V < 0.0)
                             | (V > b.V_max))
        if not bad.size:
            continue
        k = bad[0]
        where = f"at t = {t[k]:.6g} s ({state_text(drive, y[:, k])})"
        if margin[k] < 0.0:
            raise SimulationError(
                f"{where}: battery {n} cannot deliver {out['P_in_main'][k]:.6g} W "
                f"(R = {b.R:g} ohm): the demand exceeds V_0²/(4R)")
        try:
            b.check(float(V[k]), float(i[k]), float(s.i_star[k]), float(s.it[k]))
        except BatteryDomainError as exc:
            raise SimulationError(f"{where}: {exc}") from None


def simulate(drive: Drive, y0, phases: Sequence[Phase], kinks: Sequence[float],
             rtol: float) -> list[Segment]:
    """Run ``phases`` from ``y0`` at t = 0; returns the segments, the last ended by ``None``."""
    by_name = {p.name: p for p in phases}
    phase, entering = phases[0], True
    t, y = 0.0, np.asarray(y0, float)
    segments: list[Segment] = []
    for _ in range(MAX_SEGMENTS):
        if entering:
            if phase.switch is not None:
                drive = phase.switch(drive)
            lay = drive.layout
            crossings = [(c.name, lay.index(c.state),
                          float(c.level(y)) if callable(c.level) else float(c.level))
                         for c in phase.ends]
        t_next = min([k for k in kinks if t < k < phase.t_end] + [phase.t_end])
        seg = _scipy_segment(phase.name, drive, y, t, t_next, crossings, rtol)
        segments.append(seg)
        t, y = float(seg.t[-1]), seg.y[:, -1]
        fired = seg.fired or ("t_end" if t >= phase.t_end else None)
        if fired is None:
            entering = False
            continue
        if fired not in phase.then:
            k = drive.layout.index("shaft.omega_r")
            raise SimulationError(f"no standstill by t = {t:.6g} s (omega_r = {y[k]:.6g} rad/s)")
        if phase.then[fired] is None:
            return segments
        phase, entering = by_name[phase.then[fired]], True
    raise SimulationError(f"more than {MAX_SEGMENTS} segments by t = {t:.6g} s")
