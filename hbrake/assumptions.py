"""The assumption register (``data/assumptions.toml``): values the thesis does not give.

Each entry has a value, unit, plausible range, source and reason. The book renders
the register as a table and the sensitivity study sweeps each entry over its range.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

from hbrake._validate import DATA_DIR, ParameterError, check_range, read_toml

REGISTER = DATA_DIR / "assumptions.toml"


@dataclass(frozen=True)
class Assumption:
    """One register entry."""

    section: str
    """Parameter group, e.g. ``plug`` or ``machine_aux``."""
    key: str
    """Parameter name inside the group."""
    value: float
    """Default value, in ``unit``."""
    unit: str
    """Unit of ``value``, ``low`` and ``high``."""
    low: float
    """Lower end of the plausible (and allowed) range."""
    high: float
    """Upper end of the plausible (and allowed) range."""
    source: str
    """Where the value comes from."""
    reason: str
    """Why this value."""

    def __post_init__(self):
        name = f"{self.section}.{self.key}"
        if not self.low <= self.high:
            raise ParameterError(f"{REGISTER.name}: {name}: low > high")
        check_range(name, self.value, self.low, self.high, unit=self.unit)

    @property
    def name(self) -> str:
        """``SECTION.KEY``."""
        return f"{self.section}.{self.key}"


@cache
def register() -> dict[str, Assumption]:
    """All entries, keyed ``SECTION.KEY``, in file order."""
    raw = read_toml(REGISTER)
    out = {}
    for section, table in raw.items():
        for key, entry in table.items():
            where = f"{REGISTER}: [{section}.{key}]"
            fields = ("value", "unit", "low", "high", "source", "reason")
            missing = [f for f in fields if f not in entry]
            if missing:
                raise ParameterError(f"{where}: missing key {missing[0]!r}")
            unknown = sorted(set(entry) - set(fields))
            if unknown:
                raise ParameterError(f"{where}: unknown key {unknown[0]!r}")
            a = Assumption(section, key, **{f: entry[f] for f in fields})
            out[a.name] = a
    return out


def value(name: str) -> float:
    """Default value of register entry ``SECTION.KEY``."""
    try:
        return register()[name].value
    except KeyError:
        raise ParameterError(f"{REGISTER.name}: no assumption named {name!r}") from None
