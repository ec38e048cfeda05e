"""Parameter validation and TOML loading shared by every parameter set.

Every error names the parameter and the allowed range in one line, so the CLI
can print it as it is.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from pathlib import Path

DATA_DIR = Path(__file__).resolve().parent.parent / "data"


class ParameterError(ValueError):
    """A parameter is missing, unknown, not a number or outside its range."""


def check_range(name: str, value: float, low: float = -math.inf, high: float = math.inf,
                *, low_open: bool = False, high_open: bool = False, unit: str = "") -> float:
    """Return ``value`` as a float or raise :class:`ParameterError` naming ``name``."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} = {value!r} is not a number") from None
    below = x <= low if low_open else x < low
    above = x >= high if high_open else x > high
    if math.isnan(x) or below or above:
        lo = "(" if low_open else "["
        hi = ")" if high_open else "]"
        u = f" {unit}" if unit else ""
        raise ParameterError(f"{name} = {value!r} is out of range: allowed {lo}{low:g}, {high:g}{hi}{u}")
    return x


def positive(name: str, value: float, unit: str = "") -> float:
    """Check ``value > 0``."""
    return check_range(name, value, 0.0, low_open=True, unit=unit)


def read_toml(path: Path) -> dict:
    """Read a TOML file; a syntax error names the file."""
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise ParameterError(f"{path}: file not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{path}: {exc}") from None


def build(cls, values: dict, source: str, skip: tuple[str, ...] = ()):
    """Build the frozen dataclass ``cls`` from ``values``.

    A missing or unknown key raises :class:`ParameterError` naming ``source``
    (usually the TOML file and table) and the key. Fields listed in ``skip``
    are not expected in ``values`` (they have defaults or come from elsewhere).
    """
    fields = [f.name for f in dataclasses.fields(cls) if f.init and f.name not in skip]
    required = [f.name for f in dataclasses.fields(cls)
                if f.init and f.name not in skip
                and f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING]
    unknown = sorted(set(values) - set(fields))
    if unknown:
        raise ParameterError(f"{source}: unknown key {unknown[0]!r} (allowed: {', '.join(fields)})")
    missing = [k for k in required if k not in values]
    if missing:
        raise ParameterError(f"{source}: missing key {missing[0]!r}")
    return cls(**values)
