"""Scenario inputs: the assumption register and the thesis-stated inputs.

``data/assumptions.toml`` is the register of every value the thesis does not give;
``data/scenario_thesis.toml`` holds the scenario inputs the thesis does state. Both
use one schema: value, unit, a range (``low``/``high``) or ``choices``, source, reason.
The range is both the plausible range of the sensitivity study and the allowed range
of ``hbrake run --set``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from pathlib import Path

from hbrake._validate import DATA_DIR, ParameterError, check_range, read_toml

REGISTER = DATA_DIR / "assumptions.toml"
THESIS_INPUTS = DATA_DIR / "scenario_thesis.toml"


@dataclass(frozen=True)
class Entry:
    """One scenario input."""

    section: str
    """Parameter group, e.g. ``plug`` or ``machine_aux``."""
    key: str
    """Parameter name inside the group."""
    value: float | str
    """Default value, in ``unit`` (a string for a choice)."""
    unit: str
    """Unit of ``value``."""
    source: str
    """Where the value comes from."""
    reason: str
    """Why this value."""
    low: float | None = None
    """Lower end of the plausible and allowed range (numeric entries)."""
    high: float | None = None
    """Upper end of the plausible and allowed range (numeric entries)."""
    choices: tuple[str, ...] = ()
    """Allowed values (choice entries)."""
    kind: str = "assumption"
    """``assumption`` (register) or ``thesis`` (stated in the thesis)."""

    def __post_init__(self):
        self.parse(self.value)

    @property
    def name(self) -> str:
        """``SECTION.KEY``."""
        return f"{self.section}.{self.key}"

    @property
    def allowed(self) -> str:
        """The allowed range or choices, for messages."""
        if self.choices:
            return "one of " + ", ".join(self.choices)
        return f"[{self.low:g}, {self.high:g}] {self.unit}"

    def parse(self, text) -> float | str:
        """Check a value (number, or string from the command line) against the range."""
        if self.choices:
            if text not in self.choices:
                raise ParameterError(f"{self.name} = {text!r} is not allowed: {self.allowed}")
            return text
        try:
            x = float(text)
        except (TypeError, ValueError):
            raise ParameterError(f"{self.name} = {text!r} is not a number (allowed {self.allowed})") from None
        return check_range(self.name, x, self.low, self.high, unit=self.unit)


def load_entries(path: Path, kind: str) -> dict[str, Entry]:
    """Entries of one file keyed ``SECTION.KEY``, in file order."""
    raw = read_toml(path)
    out = {}
    required = ("value", "unit", "source", "reason")
    optional = ("low", "high", "choices")
    for section, table in raw.items():
        for key, entry in table.items():
            where = f"{path}: [{section}.{key}]"
            missing = [f for f in required if f not in entry]
            if not missing and "choices" not in entry:
                missing = [f for f in ("low", "high") if f not in entry]
            if missing:
                raise ParameterError(f"{where}: missing key {missing[0]!r}")
            unknown = sorted(set(entry) - set(required) - set(optional))
            if unknown:
                raise ParameterError(f"{where}: unknown key {unknown[0]!r}")
            e = Entry(section, key, entry["value"], entry["unit"], entry["source"], entry["reason"],
                      entry.get("low"), entry.get("high"), tuple(entry.get("choices", ())), kind)
            out[e.name] = e
    return out


@cache
def register() -> dict[str, Entry]:
    """The assumption register."""
    return load_entries(REGISTER, "assumption")


@cache
def thesis_inputs() -> dict[str, Entry]:
    """Scenario inputs stated in the thesis."""
    return load_entries(THESIS_INPUTS, "thesis")


def value(name: str) -> float | str:
    """Default value of entry ``SECTION.KEY`` (register or thesis inputs)."""
    for entries in (register(), thesis_inputs()):
        if name in entries:
            return entries[name].value
    raise ParameterError(f"no scenario input named {name!r}")
