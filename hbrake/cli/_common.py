"""The command line's shared pieces: exit statuses, one-line messages, outputs written safely.

See :mod:`hbrake.cli` for the exit statuses and the output rules.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import sys
import tempfile
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from hbrake import display
from hbrake._validate import file_mode
from hbrake.errors import DataFileError, OutputError, ParameterError
from hbrake.scenarios import SCENARIOS, metrics, resolve, solver_name
from hbrake.scenarios.variants import REASONS
from hbrake.scenarios.variants import overrides as variant_overrides
from hbrake.solve.simulate import DEFAULT_RTOL

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_PIPE, EXIT_INTERRUPT = 0, 1, 2, 141, 130


SCENARIO_HELP = {
    "plug": (
        "plug braking of the 3-hp auxiliary motor alone: at the brake command its supply's phase "
        "sequence is reversed (the RMF turns backwards) until the rotor stands still, where the "
        "supply is cut (thesis §3.2, Figs 3.2-3.6)",
        "hbrake run plug --set plug.R_ext=4",
    ),
    "regen": (
        "regenerative braking of the 50-hp main motor under field-oriented control: the vehicle is "
        "accelerated, then braked with a negative torque command; whether the pack gains energy over "
        "the stop depends on the inputs (thesis §3.3, Figs 3.13-3.19)",
        "hbrake run regen --json",
    ),
    "hybrid": (
        "hybrid braking, both motors on one shaft: the main motor regenerates while the auxiliary "
        "motor plugs (thesis §4, Figs 4.2-4.7)",
        "hbrake plot hybrid --quantity torque --out hybrid_torque.svg",
    ),
}
"""Per scenario: what it simulates, and an example command."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, status 2, no usage dump
        self.exit(EXIT_USAGE, f"hbrake: error: {_one_line(message)}\n")


def _one_line(text: object) -> str:
    return " ".join(str(text).split())


def _stdout(write) -> None:
    """Run ``write()`` (which writes to standard output) and flush; a write error is an
    :class:`OutputError`, a closed pipe stays a :class:`BrokenPipeError`."""
    try:
        write()
        sys.stdout.flush()
    except BrokenPipeError:
        raise
    except OSError as exc:
        _quiet_stdout()
        raise OutputError(f"cannot write to standard output: {exc.strerror or exc}") from None


def _print(text: str) -> None:
    _stdout(lambda: print(text))


def _finite(value: Any) -> Any:
    """``value`` for JSON: NaN and infinities become ``None`` (``null``), NumPy scalars plain."""
    if isinstance(value, dict):
        return {str(k): _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):  # a NumPy scalar
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _dumps(document: dict) -> str:
    return json.dumps(_finite(document), allow_nan=False)


def metric_text(name: str, value: Any, rtol: float | None = None) -> str:
    """A metric in text output, at its display precision for a run at ``rtol`` (default: the
    reference path's; :func:`hbrake.scenarios.metrics.precision`); a missing value (NaN, an infinity,
    None) prints ``null``, as in JSON."""

    value = _finite(value)
    if value is None:
        return "null"
    return metrics.text(name, value, rtol)


def _shown(p) -> Any:
    """A table column's formatter at precision ``p`` (``null`` for a missing value)."""

    return lambda x: "null" if _finite(x) is None else display.text(x, p)


def _overrides(scenario: str, pairs: list[str], variant: str = "thesis") -> dict:
    """``{SECTION.KEY: text}``: the overrides of ``variant`` (:data:`hbrake.scenarios.variants.VARIANTS`),
    then the ``--set`` pairs on top; every pair is checked, also one that a later pair overrides."""

    out = dict(variant_overrides(variant, scenario))
    for pair in pairs:
        key, sep, value = pair.partition("=")
        key, value = key.strip(), value.strip()
        if not sep or not key:
            raise ParameterError(f"--set {pair!r}: expected SECTION.KEY=VALUE")
        try:
            resolve(scenario, {key: value})
        except DataFileError:
            raise
        except ParameterError as exc:
            raise ParameterError(f"--set {pair!r}: {exc}") from None
        out[key] = value
    return out


def _fdopen(fd: int, binary: bool) -> IO[Any]:
    return os.fdopen(fd, "wb") if binary else os.fdopen(fd, "w", encoding="utf-8", newline="")


@dataclass
class _Output:
    """Where an output file goes: standard output, a special file, or a temporary file to rename.

    ``option`` names the command-line option in messages (``--csv``, ``--out``).
    """

    option: str
    path: Path | None = None
    tmp: Path | None = None
    fh: IO[Any] | None = None

    @classmethod
    def open(cls, option: str, text: str, *, binary: bool = False, stdout_ok: bool = True) -> _Output:
        opt = f"{option} {text!r}"
        if text == "-" and stdout_ok:
            return cls(option)
        if not text.strip():
            hint = ", or '-' for standard output" if stdout_ok else ""
            raise OutputError(f"{opt}: empty path (give a file name{hint})")
        if text == "-":
            raise OutputError(f"{opt}: cannot write to standard output (give a file name)")
        path = Path(text)
        if path.is_dir():
            raise OutputError(f"{opt}: is a directory (give a file name)")
        if option == "--csv" and path.suffix.lower() != ".csv" and not (path.exists() and not path.is_file()):
            raise OutputError(f"{opt}: the name must end in .csv (or give '-' for standard output)")
        folder = path.parent
        if not folder.is_dir():
            raise OutputError(f"{opt}: folder '{folder}' does not exist (create it first)")
        if path.exists() and not path.is_file():  # a device or a FIFO: write it directly
            try:  # non-blocking open: a FIFO without a reader fails at once instead of hanging
                fd = os.open(path, os.O_WRONLY | getattr(os, "O_NONBLOCK", 0))
                os.set_blocking(fd, True)
                fh = _fdopen(fd, binary)
            except OSError as exc:
                raise OutputError(f"{opt}: cannot open for writing: {exc.strerror or exc}") from None
            return cls(option, path=path, fh=fh)
        if path.exists() and not os.access(path, os.W_OK):
            raise OutputError(f"{opt}: no permission to overwrite the file")
        try:
            fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=folder)
        except OSError as exc:
            raise OutputError(f"{opt}: cannot write in folder '{folder}': {exc.strerror or exc}") from None
        return cls(option, path=path, tmp=Path(tmp), fh=_fdopen(fd, binary))

    def write(self, fill: Callable[[IO[Any]], None]) -> None:
        """``fill(fh)`` writes the content; for a regular file, rename the complete file onto the path."""
        if self.path is None or self.fh is None:
            _stdout(lambda: fill(sys.stdout))
            return
        opt = f"{self.option} '{self.path}'"
        fh = self.fh
        try:
            fill(fh)
            fh.flush()
            if self.tmp is not None:
                os.fsync(fh.fileno())
            fh.close()
            if self.tmp is not None:
                os.chmod(self.tmp, file_mode(self.path))
                os.replace(self.tmp, self.path)
                self.tmp = None
        except OSError as exc:
            raise OutputError(f"{opt}: write failed: {exc.strerror or exc}") from None
        finally:
            self.discard()

    def write_frame(self, frame) -> None:
        """A DataFrame as CSV (a missing value is an empty cell)."""
        self.write(lambda fh: frame.to_csv(fh, index=False, float_format="%.9g"))

    def discard(self) -> None:
        """Close and remove the temporary file, if any (a failed or abandoned run)."""
        if self.fh is not None and not self.fh.closed:
            with contextlib.suppress(OSError):
                self.fh.close()
        if self.tmp is not None:
            with contextlib.suppress(OSError):
                self.tmp.unlink()
            self.tmp = None


def _no_csv_with_json(args) -> None:
    if args.csv == "-" and args.json:
        raise ParameterError(
            "--csv - and --json both write to standard output: give --csv a file name, or drop --json"
        )


def _settings(res, engine: str) -> dict:
    """``engine``, ``rtol`` (the engine's default) and ``solver`` of a run."""
    return {
        "engine": engine,
        "rtol": DEFAULT_RTOL[engine],
        "solver": solver_name(res.scenario, engine, res.parameters),
    }


def _quiet_stdout() -> None:
    """Point standard output at /dev/null so the interpreter's final flush cannot fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):
        pass


def _fail(status: int, message: str) -> int:
    with contextlib.suppress(OSError):
        print(f"hbrake: {_one_line(message)}", file=sys.stderr)
    return status


def _internal(exc: BaseException) -> int:
    if os.environ.get("HBRAKE_TRACEBACK"):
        traceback.print_exception(exc)
    return _fail(EXIT_FAILED, f"internal error (a bug, please report it): {type(exc).__name__}: {exc}")


def _scenario_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "scenario",
        choices=SCENARIOS,
        metavar="SCENARIO",
        help="one of: " + "; ".join(f"{k} ({v[0].split(':')[0]})" for k, v in SCENARIO_HELP.items()),
    )


def _set_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="SECTION.KEY=VALUE",
        help="override an input (see `hbrake params SCENARIO`); may be repeated",
    )


def _variant_arg(p: argparse.ArgumentParser) -> None:

    p.add_argument(
        "--variant",
        default="thesis",
        metavar="NAME",
        help="start from a named variant; --set applies on top: "
        + "; ".join(f"{k} ({v})" for k, v in REASONS.items()),
    )
