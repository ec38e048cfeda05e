"""How a computed number is shown: at the precision its computation supports, through one formatter.

A result of the reference path (LSODA at rtol 1e-8) moves between machines in its last bits:
OpenBLAS picks its kernels by CPU and LSODA calls BLAS, and peaks, events and differences of
nearly equal numbers amplify that (a peak torque −371.32178 on one CPU is −371.32120 on
another). Every number the book, its glue records and the command line's text show goes
through :func:`text` or :func:`value` with a :class:`Precision`: the metric's
(:attr:`hbrake.scenarios.metrics.Metric.display`), or :data:`DERIVED` for the glued numbers that are no
metric, or :data:`EXACT` for what is not computed by a solver (thesis values, inputs, sympy
results, counts). The precisions are chosen from the spread measured across floating-point
environments (``benchmarks/spread.py``, stored in ``data/spread/``) with a margin, and stated on
the book's metrics page. Round-off quantities (ledger residuals, coupling mismatches) are shown
as a bound, never as a value. JSON, CSV and the stored sweep tables keep full precision.

With ``HBRAKE_DISPLAY_LEDGER`` set to a file, every formatted number is appended to it as one
JSON line (its key, the raw value, the text shown and the rounding step): ``make notebooks``
records a ledger per notebook (stored in its metadata), from which the tests check that every
stored number came through here and that none lies within the measured spread of a rounding
boundary.
"""

from __future__ import annotations

import json
import math
import os
import re
from dataclasses import dataclass

LEDGER_ENV = "HBRAKE_DISPLAY_LEDGER"
"""Environment variable naming the ledger file (JSON lines); unset: no ledger."""


@dataclass(frozen=True)
class Precision:
    """The precision a number is shown at."""

    sig: int = 4
    """Significant digits (0: exact, shown as computed, e.g. a thesis value or a count)."""
    resolution: float = 0.0
    """Absolute resolution (0: none): no digit below it is shown, for values near zero and
    differences of nearly equal numbers, whose relative spread is large."""
    bound: float = 0.0
    """> 0: a round-off quantity, shown as ``< bound`` while its magnitude is below it."""

    def step(self, x: float) -> float:
        """The rounding step at ``x`` (0: exact).

        Parameters
        ----------
        x : float

        Returns
        -------
        float
            The larger of the significant-digit step and the resolution.
        """
        if self.sig == 0 and self.resolution == 0.0:
            return 0.0
        sig_step = 0.0
        if self.sig and x != 0.0:
            sig_step = 10.0 ** (math.floor(math.log10(abs(x))) - self.sig + 1)
        return max(sig_step, self.resolution)


EXACT = Precision(sig=0)
"""Not computed by a solver: a thesis value, an input, a sympy result, a count."""
DERIVED = Precision(sig=4)
"""A glued number that is no metric (a ratio, a share, a value read off a curve)."""
ROUND_OFF = Precision(sig=1, bound=1e-6)
"""A round-off quantity (relative energy residual): only its bound is shown."""


def _decimals(step: float) -> int:
    """Decimals of a resolution ``step`` (a power of ten: 0.1 -> 1)."""
    return max(0, -math.floor(math.log10(step) + 1e-9))


def _round(x: float, p: Precision) -> tuple[float, float]:
    step = p.step(x)
    if step == 0.0:
        return x, 0.0
    if p.resolution and step == p.resolution:
        return round(x, _decimals(step)) + 0.0, step
    return float(f"{x:.{p.sig}g}") + 0.0, step


def _record(key: str, x: float, shown: str, step: float, p: Precision) -> None:
    path = os.environ.get(LEDGER_ENV)
    if not path:
        return
    entry = {"key": key, "raw": x, "shown": shown, "step": step, "bound": p.bound}
    with open(path, "a", encoding="utf-8") as fh:
        fh.write(json.dumps(entry) + "\n")


def _sig_text(x: float, sig: int) -> str:
    """``sig`` significant digits: positional for 1e-3 <= |x| < 1e6 (trailing zeros kept: 5.80 at
    3 digits, not 5.8), else in exponent form."""
    if x == 0.0:
        return "0"
    if 1e-3 <= abs(x) < 1e6:
        # Python's correctly rounded fixed-point format at the decimals that give ``sig`` digits
        # (NumPy's format_float_positional dropped a trailing zero of some values: 0.0198 at 4)
        return f"{x:.{max(sig - 1 - math.floor(math.log10(abs(x))), 0)}f}"
    return f"{x:.{sig - 1}e}"


def _text(x: float, p: Precision) -> tuple[str, float]:
    if not math.isfinite(x):
        return ("null" if math.isnan(x) else f"{x}"), 0.0
    if p.bound and abs(x) < p.bound:
        return f"< {p.bound:g}", 0.0
    r, step = _round(x, p)
    if step == 0.0:
        return f"{int(x)}" if x == int(x) and abs(x) < 1e16 else repr(x), 0.0
    if p.resolution and step == p.resolution:
        return f"{r:.{_decimals(step)}f}", step
    return _sig_text(r, p.sig), step


def text(x: float, p: Precision = DERIVED, key: str = "") -> str:
    """``x`` as text at precision ``p``.

    Parameters
    ----------
    x : float
        The value (NaN: ``null``).
    p : Precision, optional
        Its precision (default :data:`DERIVED`).
    key : str, optional
        What it is (a metric or glue name), for the ledger.

    Returns
    -------
    str
        ``x`` rounded to ``p`` (``< bound`` for a round-off quantity below its bound).
    """
    shown, step = _text(float(x), p)
    _record(key, float(x), shown, step, p)
    return shown


def value(x: float, p: Precision = DERIVED, key: str = "") -> float:
    """``x`` rounded to precision ``p``, as a plain float (for a glue record).

    Parameters
    ----------
    x : float
    p : Precision, optional
        Its precision (default :data:`DERIVED`); a round-off quantity is rounded to its bound's
        order: glue its :func:`text` instead.
    key : str, optional
        What it is, for the ledger.

    Returns
    -------
    float
    """
    x = float(x)
    r, step = _round(x, p) if math.isfinite(x) else (x, 0.0)
    _record(key, x, repr(r), step, p)
    return r


_SPEC = re.compile(r"^(?P<head>[^.]*)\.(?P<digits>\d+)(?P<kind>[fge%])$")


def formatted(x: float, spec: str, key: str = "") -> str:
    """``format(x, spec)`` through the formatter: the call site's precision, recorded in the ledger
    with its rounding step (so that the tests check it against the measured spread).

    Parameters
    ----------
    x : float
    spec : str
        A format specification with a precision: ``.Nf``, ``.Ng``, ``.Ne`` or ``.N%`` (with an
        optional width, sign or alignment before it).
    key : str, optional
        What it is, for the ledger.

    Returns
    -------
    str
    """
    x = float(x)
    m = _SPEC.match(spec)
    if m is None:
        raise ValueError(f"format {spec!r}: give a precision (.Nf, .Ng, .Ne or .N%)")
    n, kind = int(m["digits"]), m["kind"]
    shown = format(x + 0.0, spec)
    if shown.lstrip().startswith("-") and float(shown.strip().rstrip("%")) == 0.0:  # no "-0.0"
        shown = shown.replace("-", "+" if "+" in spec else (" " if shown[0] == " " else ""), 1)
    step = 0.0
    if math.isfinite(x) and x != 0.0:
        mag = math.floor(math.log10(abs(x)))
        step = {
            "f": 10.0**-n,
            "%": 10.0 ** (-n - 2),
            "g": 10.0 ** (mag - max(n, 1) + 1),
            "e": 10.0 ** (mag - n),
        }[kind]
    _record(key, x, shown.strip(), step, EXACT)
    return shown


class Number(float):
    """A float whose f-string format goes through :func:`formatted`: ``f"{Number(x):.3f}"``."""

    def __format__(self, spec: str) -> str:
        return formatted(float(self), spec) if spec else text(float(self))


def margin(raw: float, step: float, spread: float) -> float:
    """How far ``raw`` lies from a rounding boundary, in units of the measured ``spread``.

    Parameters
    ----------
    raw : float
        The unrounded value.
    step : float
        Its rounding step (0: exact, infinitely far).
    spread : float
        The measured spread of the value across floating-point environments (absolute).

    Returns
    -------
    float
        Distance to the nearest boundary (k + ½) · step over the spread (inf where exact or
        where the spread is zero).
    """
    if step == 0.0:
        return math.inf
    distance = abs(raw / step - math.floor(raw / step) - 0.5) * step
    return math.inf if spread == 0.0 else distance / spread


AGREEMENT = 1e3
"""A result computed at relative tolerance ``rtol`` reproduces on another machine (another
BLAS kernel or SIMD dispatch) within ``AGREEMENT * rtol`` relative: the largest spreads
measured over every variant in five floating-point environments are 2.7e-6 at the reference's
rtol 1e-8 (a slip, a difference; 6e-7 for the other results) and 7e-14 at the compiled
engine's 2e-7 (``data/spread/metrics_*.csv``). The one tolerance tests use to compare a
result with a stored or reference value."""


AGREEMENT_FLOOR = 10.0
"""The absolute floor of that agreement, as a fraction ``AGREEMENT_FLOOR * rtol`` of the largest
magnitude of the same unit in the run: a value near zero that is a difference of integrated
states (an energy to the battery of a few joules in a stop of 80 kJ) carries their error."""


def agreement_floor(rtol: float) -> float:
    """The absolute floor of :func:`agreement`, relative to the run's scale of the unit.

    Parameters
    ----------
    rtol : float

    Returns
    -------
    float
        ``AGREEMENT_FLOOR * rtol``.
    """
    return AGREEMENT_FLOOR * rtol


def agreement(rtol: float) -> float:
    """The relative agreement to expect of a result recomputed elsewhere at tolerance ``rtol``.

    Parameters
    ----------
    rtol : float
        The solver's relative tolerance.

    Returns
    -------
    float
        ``AGREEMENT * rtol``.
    """
    return AGREEMENT * rtol


def frame(table, spec: str = "", p: Precision = DERIVED):
    """A table with every float cell as text through the formatter (other cells unchanged).

    Parameters
    ----------
    table : pandas.DataFrame
    spec : str, optional
        A format specification with a precision (``.2f``, ``.4g``: :func:`formatted`), the
        same for every float cell; empty: :func:`text` at ``p``.
    p : Precision, optional
        The precision where ``spec`` is empty (default :data:`DERIVED`).

    Returns
    -------
    pandas.DataFrame
    """

    def cell(x):
        if isinstance(x, float):
            return formatted(x, spec) if spec else text(x, p)
        return x

    return table.map(cell)


def exact(x: object, key: str = "") -> str:
    """``x`` as text, marked exact in the ledger: not computed by a solver (a thesis value, an
    input, a decimal rounding of a data value, a sympy result).

    Parameters
    ----------
    x : object
    key : str, optional

    Returns
    -------
    str
    """
    shown = str(x)
    try:
        raw = float(shown)
    except ValueError:
        raw = math.nan
    _record(key, raw, shown, 0.0, EXACT)
    return shown
