"""Parameter validation and TOML loading shared by every parameter set.

Every error is one line naming the parameter, the value and the rule, so the CLI can
print it as it is. Errors found in a data file are :class:`~hbrake.errors.DataFileError` (a
:class:`~hbrake.errors.ParameterError`) and start with the file's path.

Two kinds of check:

* :func:`number`, :func:`positive`, :func:`integer` — the Python API: the value must
  already be a real number (``int``, ``float``, NumPy real; not ``bool``, not a string,
  not ``None``). A string such as ``'220'`` is refused, never parsed, so a constructor
  stores floats. Numbers must be finite unless ``allow_inf=True``; NaN is always refused.
* :func:`check_range` — text input (the command line, CSV cells): a string is parsed as a
  number first, then checked as :func:`number` does.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import importlib.resources
import math
import numbers
import os
import tomllib
from pathlib import Path

import numpy as np

from hbrake.errors import DataFileError, ParameterError


def _data_dir() -> Path:
    """The data files: ``hbrake/data`` inside an installed package, else the checkout's ``data/``.

    The wheel ships the repository's top-level ``data/`` as ``hbrake/data`` (``package-dir``
    in ``pyproject.toml``), found with :mod:`importlib.resources`. A checkout (an editable
    install, or ``hbrake`` on ``sys.path``) has no ``hbrake/data``; there the files are read
    from ``data/`` beside the package. Only one of the two exists for a given copy of the
    package, so there is one source of truth either way.
    """
    shipped = importlib.resources.files("hbrake").joinpath("data")
    if isinstance(shipped, Path) and shipped.is_dir():
        return shipped.resolve()
    return Path(__file__).resolve().parent.parent / "data"


DATA_DIR = _data_dir()
"""Folder of the data files (``_data_dir``)."""
SWEEPS_DIR = DATA_DIR / "sweeps"
"""Folder of the stored sweeps (the robustness chapter's, the calibration's and the design
chapter's tables with their manifests)."""

MAX_SAMPLES = 1_000_000
"""Largest number of points a helper builds (bounded memory)."""


def show(value) -> str:
    """``repr`` for messages: plain for NumPy scalars, one line, at most 60 characters."""
    if isinstance(value, numbers.Real) and type(value) not in (bool, int, float):
        with contextlib.suppress(TypeError, ValueError, OverflowError):
            value = int(value) if isinstance(value, numbers.Integral) else float(value)
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _kind(value) -> str:
    if isinstance(value, str):
        return "a string"
    if value is None:
        return "None"
    return f"a {type(value).__name__}"


def _range_text(low, high, low_open, high_open, allow_inf, unit) -> str:
    lo = "(" if low_open or (low == -math.inf and not allow_inf) else "["
    hi = ")" if high_open or (high == math.inf and not allow_inf) else "]"
    u = f" {unit}" if unit else ""
    return f"{lo}{low:g}, {high:g}{hi}{u}"


def _in_range(name, value, x, low, high, low_open, high_open, unit, allow_inf) -> float:
    below = x <= low if low_open else x < low
    above = x >= high if high_open else x > high
    if math.isnan(x) or below or above or (math.isinf(x) and not allow_inf):
        rule = _range_text(low, high, low_open, high_open, allow_inf, unit)
        raise ParameterError(f"{name} = {show(value)} is out of range: allowed {rule}")
    return x


def parse_float(text: str) -> float:
    """``float(text)`` without Python's digit separators: ``'5_0'`` is not a number (``float``
    reads it as 50). Raises ``ValueError``."""
    if "_" in text:
        raise ValueError(f"digit separators in {text!r}")
    return float(text)


def number(
    name: str,
    value,
    low: float = -math.inf,
    high: float = math.inf,
    *,
    low_open: bool = False,
    high_open: bool = False,
    unit: str = "",
    allow_inf: bool = False,
) -> float:
    """``value`` as a float, or :class:`~hbrake.errors.ParameterError` naming ``name``, the value and the
    rule.

    ``value`` must be a real number (not ``bool``, not a string: ``'220'`` is refused),
    not NaN, finite unless ``allow_inf``, and inside ``[low, high]`` (ends open with
    ``low_open``/``high_open``).
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name} = {show(value)} is not a number ({_kind(value)})")
    try:
        x = float(value)
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(f"{name} = {show(value)} is not a number representable as a float") from None
    return _in_range(name, value, x, low, high, low_open, high_open, unit, allow_inf)


def check_range(
    name: str,
    value,
    low: float = -math.inf,
    high: float = math.inf,
    *,
    low_open: bool = False,
    high_open: bool = False,
    unit: str = "",
    allow_inf: bool = False,
) -> float:
    """As :func:`number`, but a string (command line, CSV cell) is parsed as a number first."""
    if isinstance(value, str):
        try:
            x = parse_float(value)
        except ValueError:
            raise ParameterError(f"{name} = {show(value)} is not a number") from None
        return _in_range(name, value, x, low, high, low_open, high_open, unit, allow_inf)
    return number(
        name, value, low, high, low_open=low_open, high_open=high_open, unit=unit, allow_inf=allow_inf
    )


def positive(name: str, value, unit: str = "", *, allow_inf: bool = False) -> float:
    """:func:`number` with ``value > 0``."""
    return number(name, value, 0.0, low_open=True, unit=unit, allow_inf=allow_inf)


def integer(name: str, value, low: int, high: int, *, even: bool = False) -> int:
    """``value`` as an int in ``[low, high]`` (an integral float such as ``4.0`` is accepted)."""
    rule = f"{'even ' if even else ''}integers in [{low}, {high}]"
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name} = {show(value)} is not a number ({_kind(value)}): allowed {rule}")
    if not isinstance(value, numbers.Integral):
        try:
            x = float(value)
        except (TypeError, ValueError, OverflowError):
            x = math.nan
        if not x.is_integer():
            raise ParameterError(f"{name} = {show(value)} is out of range: allowed {rule}")
        value = x
    n = int(value)
    if not low <= n <= high or (even and n % 2):
        raise ParameterError(f"{name} = {show(value)} is out of range: allowed {rule}")
    return n


def text(name: str, value) -> str:
    """``value`` if it is a string, else :class:`~hbrake.errors.ParameterError`."""
    if not isinstance(value, str):
        raise ParameterError(f"{name} = {show(value)} is not a string ({_kind(value)})")
    return value


def instance(name: str, value, cls):
    """``value`` if it is a ``cls``, else :class:`~hbrake.errors.ParameterError`."""
    if not isinstance(value, cls):
        raise ParameterError(f"{name} = {show(value)} is not a {cls.__name__}")
    return value


def finite_result(what: str, compute):
    """``compute()``, refusing an overflow, a division by zero or a non-finite result.

    ``what`` names the inputs in the message (``"V1 = 1e+200, s = 0.5"``).
    """
    try:
        out = compute()
    except (OverflowError, ZeroDivisionError, FloatingPointError) as exc:
        raise ParameterError(f"{what}: no finite result ({exc})") from None
    if not all(_finite(v) for v in (out if isinstance(out, tuple) else (out,))):
        raise ParameterError(f"{what}: no finite result (inputs too large or too small)")
    return out


def _finite(v) -> bool:
    if isinstance(v, complex):
        return math.isfinite(v.real) and math.isfinite(v.imag)
    if hasattr(v, "dtype"):  # NumPy array or scalar
        return bool(np.isfinite(v).all())
    return math.isfinite(v)


# --- data files -------------------------------------------------------------------------


def file_mode(path: Path) -> int:
    """Permission bits for a file written onto ``path``: the existing file's, else what a new
    file gets under the process's umask (a temporary file is created 0600)."""
    try:
        return os.stat(path).st_mode & 0o7777
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


_TOML_READ: dict[tuple[str, int, int], dict] = {}
"""What each data file gave, by (path, modification time, size)."""


def file_key(path: Path) -> tuple[str, int, int]:
    """``(path, modification time, size)`` of a data file: what a cache of what it gave is keyed by
    (a file changed since is read again); a missing file raises as :func:`read_toml` does.

    Parameters
    ----------
    path : pathlib.Path
        The file.

    Returns
    -------
    tuple
        Its path (text), modification time (ns) and size (bytes).
    """
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise DataFileError(f"{path}: file not found") from None
    except OSError as exc:
        raise DataFileError(f"{path}: cannot read: {exc.strerror or exc}") from None
    return str(path), st.st_mtime_ns, st.st_size


def read_toml(path: Path) -> dict:
    """Read a TOML file; any failure (missing, unreadable, invalid TOML) names the file.

    A file read before and unchanged since (the same modification time and size) is not
    parsed again: a copy of what it gave is returned.
    """
    try:
        key = file_key(path)
        if key not in _TOML_READ:
            with open(path, "rb") as fh:
                _TOML_READ[key] = tomllib.load(fh)
        return copy.deepcopy(_TOML_READ[key])
    except FileNotFoundError:
        raise DataFileError(f"{path}: file not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise DataFileError(f"{path}: invalid TOML: {exc}") from None
    except UnicodeDecodeError as exc:
        raise DataFileError(f"{path}: invalid TOML: not UTF-8 ({exc.reason})") from None
    except OSError as exc:
        raise DataFileError(f"{path}: cannot read: {exc.strerror or exc}") from None


def read_table(path: Path, table: str = "values", top: tuple[str, ...] = ("source",)) -> dict:
    """The table ``[table]`` of the TOML file ``path``.

    Besides that table the file may only hold the string keys ``top`` (a ``source`` line);
    a stray top-level key or a missing table names the file.
    """
    raw = read_toml(path)
    values = raw.get(table)
    if not isinstance(values, dict):
        raise DataFileError(f"{path}: missing table [{table}]")
    for key, val in raw.items():
        if key == table:
            continue
        if key not in top:
            raise DataFileError(
                f"{path}: unknown top-level key {key!r} (allowed: [{table}], {', '.join(top)})"
            )
        if not isinstance(val, str):
            raise DataFileError(f"{path}: {key} = {show(val)} is not a string ({_kind(val)})")
    return values


def build(cls, values: dict, source: str, skip: tuple[str, ...] = (), extra: dict | None = None):
    """Build the frozen dataclass ``cls`` from ``values`` (and the keyword arguments ``extra``).

    A missing or unknown key, or a value the constructor refuses, raises
    :class:`~hbrake.errors.DataFileError` naming ``source`` (usually the TOML file) and the key.
    Fields listed in ``skip`` are not expected in ``values`` (they have defaults or come
    from elsewhere, ``extra``).
    """
    extra = extra or {}
    skip = tuple(skip) + tuple(extra)
    fields = [f.name for f in dataclasses.fields(cls) if f.init and f.name not in skip]
    required = [
        f.name
        for f in dataclasses.fields(cls)
        if f.init
        and f.name not in skip
        and f.default is dataclasses.MISSING
        and f.default_factory is dataclasses.MISSING
    ]
    unknown = sorted(set(values) - set(fields))
    if unknown:
        raise DataFileError(f"{source}: unknown key {unknown[0]!r} (allowed: {', '.join(fields)})")
    missing = [k for k in required if k not in values]
    if missing:
        raise DataFileError(f"{source}: missing key {missing[0]!r}")
    try:
        return cls(**values, **extra)
    except ParameterError as exc:
        raise DataFileError(f"{source}: {exc}") from None
