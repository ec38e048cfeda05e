"""The one plotting module of the book: a fixed style and thesis-value markers.

Every chapter draws with these helpers, so that all figures look alike and the values
the thesis *states* about its figures (the only "digitised figures" there are, see
``data/``) are drawn the same way everywhere: black, dashed or hollow, and labelled
``"thesis Fig. 3.2: 0.34 s"``. Simulated curves use the fixed colour cycle; the series
of the braking chapters have fixed colours and labels (:data:`SERIES`: ``H`` hybrid,
``R`` regenerative only, ``P`` plugging only, ``C`` command).

Deterministic output: no dates, no random ids (``svg.hashsalt`` is fixed), the same
rcParams on every call of :func:`style`.
"""

from __future__ import annotations

import math
import re

import matplotlib as mpl
import numpy as np
import matplotlib.pyplot as plt

# Okabe & Ito (2008) colour-blind-safe palette, in a fixed order.
COLOURS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442",
           "#000000")
"""The colour cycle of every figure."""

THESIS_COLOUR = "#000000"
"""Colour of the thesis-value markers (simulated curves never use pure black first)."""

SERIES = {
    "H": {"label": "hybrid (plug + regen)", "color": COLOURS[0], "linestyle": "-"},
    "R": {"label": "regenerative only", "color": COLOURS[1], "linestyle": "-"},
    "P": {"label": "plugging only", "color": COLOURS[2], "linestyle": "-"},
    "C": {"label": "command", "color": "#555555", "linestyle": ":"},
}
"""Fixed line styles of the braking series: hybrid, regenerative, plugging, command."""

_RC = {
    "figure.figsize": (7.0, 4.0),
    "figure.dpi": 100,
    "savefig.dpi": 150,
    "figure.constrained_layout.use": True,
    "font.size": 10.0,
    "axes.titlesize": 11.0,
    "axes.labelsize": 10.0,
    "legend.fontsize": 9.0,
    "xtick.labelsize": 9.0,
    "ytick.labelsize": 9.0,
    "axes.grid": True,
    "grid.alpha": 0.35,
    "grid.linestyle": "-",
    "grid.linewidth": 0.6,
    "axes.prop_cycle": mpl.cycler(color=list(COLOURS)),
    "lines.linewidth": 1.6,
    "legend.frameon": True,
    "legend.framealpha": 0.85,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "svg.hashsalt": "hbrake",
    "svg.fonttype": "none",
}


def style() -> None:
    """Set the book's rcParams (idempotent; call once per notebook, or let
    :func:`new_figure` call it)."""
    mpl.rcParams.update(_RC)


def new_figure(nrows: int = 1, ncols: int = 1, sharex: bool = True, **kwargs):
    """A styled figure and its axes, ``plt.subplots``-like: ``(fig, ax)`` for one axes,
    ``(fig, array of axes)`` otherwise. The height grows with ``nrows``."""
    style()
    w, h = _RC["figure.figsize"]
    kwargs.setdefault("figsize", (w if ncols == 1 else min(w * ncols * 0.75, 12.0),
                                  h if nrows == 1 else 0.62 * h * nrows + 0.6))
    return plt.subplots(nrows, ncols, sharex=sharex, squeeze=True, **kwargs)


_UNIT = re.compile(r"[\(\[][^\)\]]+[\)\]]\s*$")


def label_axes(ax, xlabel: str, ylabel: str) -> None:
    """Label both axes; each label must end with its unit in parentheses or brackets,
    e.g. ``"time t (s)"``, ``"speed (rad/s)"``, ``"slip s (–)"`` for a pure number."""
    for which, text in (("xlabel", xlabel), ("ylabel", ylabel)):
        if not isinstance(text, str) or not _UNIT.search(text):
            raise ValueError(f"{which} = {text!r} has no unit: end it with '(unit)', "
                             f"e.g. 'time t (s)', or '(–)' for a pure number")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)


def _fmt(value) -> str:
    if isinstance(value, (tuple, list)):
        return "–".join(_fmt(v) for v in value)
    return f"{value:g}"


def thesis_label(value, figure=None, unit: str | None = None) -> str:
    """``"thesis Fig. 3.2: 0.34 s"`` (``"thesis: …"`` without a figure number)."""
    where = f"thesis Fig. {figure}" if figure not in (None, "") else "thesis"
    u = f" {unit}" if unit else ""
    return f"{where}: {_fmt(value)}{u}"


def mark_thesis(ax, value, *, at=None, kind: str = "level", label: str | None = None,
                figure=None, unit: str | None = None, color: str = THESIS_COLOUR):
    """Draw a value the thesis states on ``ax`` and return the artist.

    ``kind``:

    * ``"level"`` — a horizontal dashed line at ``value``, or a shaded band when
      ``value`` is a ``(low, high)`` pair (an "about" reading);
    * ``"time"`` — a vertical dashed line at ``x = value`` (a crossing or event time);
    * ``"point"`` — a hollow marker at ``(at, value)``; ``at`` may also be a
      ``(low, high)`` pair, drawn as a horizontal error bar.

    The label defaults to :func:`thesis_label` (``figure`` and ``unit`` fill it in).
    """
    if label is None:
        label = thesis_label(value, figure, unit)
    if kind == "level":
        if isinstance(value, (tuple, list)):
            lo, hi = value
            return ax.axhspan(lo, hi, color=color, alpha=0.12, lw=0, label=label)
        return ax.axhline(value, color=color, ls="--", lw=1.1, label=label)
    if kind == "time":
        if isinstance(value, (tuple, list)):
            lo, hi = value
            return ax.axvspan(lo, hi, color=color, alpha=0.12, lw=0, label=label)
        return ax.axvline(value, color=color, ls="--", lw=1.1, label=label)
    if kind == "point":
        if at is None:
            raise ValueError("mark_thesis(kind='point') needs at= (the x coordinate)")
        if isinstance(at, (tuple, list)):
            lo, hi = at
            x = 0.5 * (lo + hi)
            return ax.errorbar([x], [value], xerr=[[x - lo], [hi - x]], fmt="o", mfc="none",
                               mec=color, ecolor=color, ms=8, mew=1.5, capsize=3, label=label)
        (art,) = ax.plot([at], [value], "o", mfc="none", mec=color, ms=8, mew=1.5,
                         label=label)
        return art
    raise ValueError(f"kind = {kind!r} is not allowed: one of 'level', 'time', 'point'")


def _rows(rows):
    if hasattr(rows, "to_dict"):  # a DataFrame (or a Series: one row)
        if hasattr(rows, "columns"):
            return rows.to_dict("records")
        return [rows.to_dict()]
    return [dict(r) for r in rows]


def thesis_markers(ax, rows) -> list:
    """Draw rows of the thesis-values table (columns ``figure``, ``value``, ``unit``,
    ``reading``): a time (a ``crossing_time`` reading, or any value in seconds) is a
    vertical line, any other value a horizontal line, labelled
    ``"thesis Fig. <figure>: <value> <unit>"``. Rows that are not a level on the axis —
    ``change``, ``ratio`` and ``lower_bound`` readings — and rows without a value (NaN)
    are skipped. Returns the artists."""
    out = []
    for r in _rows(rows):
        v = float(r["value"])
        if math.isnan(v) or r.get("reading") in ("change", "ratio", "lower_bound"):
            continue
        kind = "time" if r.get("reading") == "crossing_time" or r.get("unit") == "s" else "level"
        out.append(mark_thesis(ax, v, kind=kind, figure=r.get("figure"), unit=r.get("unit")))
    return out


def series(key: str, **overrides) -> dict:
    """Line keywords of a braking series (``"H"``, ``"R"``, ``"P"``, ``"C"``), e.g.
    ``ax.plot(t, w, **series("H"))``."""
    try:
        kw = dict(SERIES[key])
    except KeyError:
        raise ValueError(f"series {key!r} is not allowed: one of {', '.join(SERIES)}") from None
    kw.update(overrides)
    return kw


# --- figures of the chapters -------------------------------------------------------------
# One function per figure: it draws our curves and the thesis-stated values and returns the
# figure (and what the chapter states about it). The chapters display and close the figure.


def plot_pack_discharge(cell, packs, c_rate: float = 1.0):
    """Appendix 3: the packs' discharge curves scaled back to one cell, over the cell's.

    Parameters
    ----------
    cell : hbrake.battery.BatteryParameters
        The cell of §2.4.
    packs : sequence of hbrake.battery.BatteryParameters
        The packs scaled from it (main pack dashed, auxiliary pack dotted).
    c_rate : float, optional
        Discharge current in units of the capacity per hour (default 1C), the same for all.

    Returns
    -------
    fig : matplotlib.figure.Figure
    worst : float
        Largest voltage difference per cell (V) between a scaled pack curve and the cell's,
        below 95 % of the cell's capacity (away from the final collapse).
    """
    from hbrake.battery import discharge_curve

    fig, ax = new_figure()
    d_cell = discharge_curve(cell, c_rate * cell.Q, n=400)
    ax.plot(d_cell["capacity_Ah"], d_cell["voltage_V"], lw=4, alpha=0.35,
            label=f"cell, {c_rate:g}C")
    worst = 0.0
    for b, ls in zip(packs, ("--", ":")):
        d = discharge_curve(b, c_rate * b.Q, n=400)
        it_cell = d["capacity_Ah"] / b.N_parallel
        v_cell = d["voltage_V"] / b.N_series
        ax.plot(it_cell, v_cell, ls, label=f"{b.name}, {c_rate:g}C, scaled to one cell")
        ref = np.interp(it_cell, d_cell["capacity_Ah"], d_cell["voltage_V"])
        inner = it_cell < 0.95 * cell.Q
        worst = max(worst, float(np.max(np.abs(v_cell[inner] - ref[inner]))))
    ax.set_ylim(2.0, 3.8)
    label_axes(ax, "extracted charge per cell it/N_p (Ah)", "voltage per cell V/N_s (V)")
    ax.set_title("Packs scaled by A3.1–A3.5 discharge like the cell")
    ax.legend(loc="lower left")
    return fig, worst


def plot_torque_slip(s_grid, curves: dict, machines: dict):
    """Fig. 2.10: torque against slip, exact circuit, dq steady state and eq. 2.20.

    Parameters
    ----------
    s_grid : numpy.ndarray
        The slips.
    curves : dict
        Machine key to ``(T_eq220, T_exact, T_dq)`` on ``s_grid``
        (:func:`hbrake.study_models.torque_slip`).
    machines : dict
        Machine key to parameters, in the order of the panels (their ``name`` is the title).

    Returns
    -------
    matplotlib.figure.Figure
        One panel per machine, each with three curves (the dq model as hollow markers on
        every 25th slip).
    """
    fig, axes = new_figure(1, len(machines), sharex=True)
    for ax, (key, p) in zip(np.atleast_1d(axes), machines.items()):
        T_eq220, T_exact, T_dq = curves[key]
        ax.plot(s_grid, T_exact, label="exact circuit")
        ax.plot(s_grid[::25], T_dq[::25], "o", ms=4, mfc="none", label="dq model, steady state")
        ax.plot(s_grid, T_eq220, "--", label="eq. 2.20 (no $X_m$)")
        for x in (0.0, 1.0):
            ax.axvline(x, color="0.5", lw=0.8)
        ax.axhline(0.0, color="0.5", lw=0.8)
        ax.set_title(p.name)
        label_axes(ax, "slip s (–)", "torque $T_e$ (N·m)")
        top = ax.get_ylim()[1]
        for x, text in ((-0.5, "generating"), (0.5, "motoring"), (1.5, "braking")):
            ax.text(x, top, text, ha="center", va="top", fontsize=8, color="0.35")
    np.atleast_1d(axes)[0].legend(loc="lower right")
    return fig


def plot_free_acceleration(fa, p, tv):
    """Figs 2.16–2.17: rotor speed against time, torque against speed, with the thesis values.

    Parameters
    ----------
    fa : hbrake.study_models.FreeAcceleration
        The runs (``t_grid``, ``runs``, ``cases``).
    p : hbrake.machine.InductionMachineParameters
        The auxiliary motor (for the steady-state curves of the exact circuit).
    tv : pandas.DataFrame
        ``thesis_values()`` indexed by id (rows ``fa_*``).

    Returns
    -------
    matplotlib.figure.Figure
        Left: one speed curve per case and the thesis's RMF speed and time; right: per case
        the dynamic and the steady-state torque and the thesis's point of Fig. 2.17.
    """
    from hbrake.machine import exact_circuit

    fig, axes = new_figure(1, 2, sharex=False)
    ax = axes[0]
    for key, (w_r, _) in fa.runs.items():
        ax.plot(fa.t_grid, w_r, label=f"$v_{{qs}}$ = {fa.cases[key]:.1f} V ({key})")
    thesis_markers(ax, tv.loc[["fa_omega_rmf", "fa_t_rated_speed"]])
    label_axes(ax, "time t (s)", r"rotor speed $\omega_r$ (rad/s, electrical)")
    ax.set_title("Fig. 2.16: rotor speed and RMF speed")
    ax.legend(loc="lower right")
    ax = axes[1]
    w_ss = np.linspace(0.0, p.omega_b * (1 - 1e-4), 400)
    for n, (key, (w_r, T_e)) in enumerate(fa.runs.items()):
        colour = COLOURS[n]
        ax.plot(w_r, T_e, color=colour, label=f"dq model, {fa.cases[key]:.1f} V")
        V1 = fa.cases[key] / math.sqrt(2.0)          # phase rms of the amplitude-invariant v_qs
        T_ss = [exact_circuit(p, V1, 1.0 - w / p.omega_b)[0] for w in w_ss]
        ax.plot(w_ss, T_ss, "--", color=colour, lw=1.0,
                label=f"steady state, {fa.cases[key]:.1f} V")
    T0, w0 = tv.loc["fa_torque_at_sync", "value"], tv.loc["fa_speed_at_zero_torque", "value"]
    mark_thesis(ax, T0, at=w0, kind="point", figure="2.17",
                label=f"thesis Fig. 2.17: {T0:g} N·m at {w0:g} rad/s")
    label_axes(ax, r"rotor speed $\omega_r$ (rad/s, electrical)", "torque $T_e$ (N·m)")
    ax.set_title("Fig. 2.17: torque against speed")
    ax.legend(loc="lower center", fontsize=8)
    return fig


def plot_cell_discharge(cell, rates=(0.5, 1.0, 2.0)):
    """Discharge curves of the cell at constant current (eq. 2.52), one per C-rate.

    Parameters
    ----------
    cell : hbrake.battery.BatteryParameters
    rates : sequence of float
        C-rates.

    Returns
    -------
    matplotlib.figure.Figure
        One curve per rate and the nominal voltage as a dashed level.
    """
    from hbrake.battery import discharge_curve

    fig, ax = new_figure()
    for c in rates:
        d = discharge_curve(cell, c * cell.Q, n=400)
        ax.plot(d["capacity_Ah"], d["voltage_V"], label=f"{c:g}C ({c * cell.Q:.2f} A)")
    mark_thesis(ax, cell.V_nom, kind="level", label=f"nominal voltage {cell.V_nom:g} V (§2.4)")
    ax.set_ylim(2.0, 3.8)
    label_axes(ax, "extracted charge it (Ah)", "cell voltage (V)")
    ax.set_title(f"Discharge of the {cell.V_nom:g}-V {cell.Q:g}-Ah cell, eq. 2.52")
    ax.legend(loc="lower left")
    return fig
