"""Command line: ``hbrake run|params|compare`` (also ``python -m hbrake``).

Exit status and messages (never a traceback):

* **0** — a result.
* **1** — the simulation cannot complete for a physical reason (:class:`SimulationError`):
  one line ``hbrake: simulation failed: ...`` with the cause, the time and the state.
* **2** — bad input: an option, a ``--set`` value (every one given is checked, also one
  overridden by a later ``--set`` of the same key), a data file (``data/*.toml``), or an
  output that cannot be written. One line naming the option or file, the key, the value
  and the rule.
* **1** also for an *internal error*: any other exception is a bug in hbrake. It is
  reported as one line ``hbrake: internal error (a bug, please report it): TYPE: message``
  rather than as a traceback, so that a script sees a failure and a user sees what failed;
  set ``HBRAKE_TRACEBACK=1`` to get the full traceback.
* **130** — interrupted (Ctrl-C), one line.

Output:

* ``--csv PATH`` is checked before simulating: not empty, not a directory, its folder must
  exist and be writable (a temporary file is created there at once). The CSV is written to
  that temporary file and renamed onto ``PATH`` only when complete, so a failed run or a full
  disk never leaves a partial file under ``PATH``. An existing non-regular file (a device
  such as ``/dev/null``, a FIFO) is written directly.
* ``--csv -`` writes the CSV to standard output; it cannot be combined with ``--json``
  (the two would mix on standard output): refused with status 2.
* A write error (a full disk, ``> /dev/full``) is one line and status 2.
* A closed pipe (``hbrake run plug --csv - | head -1``) ends quietly with status 141
  (128 + SIGPIPE, what the shell reports for any program stopped by a closed pipe): the
  reader chose to stop, so nothing is printed.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

from hbrake._validate import DataFileError, ParameterError
from hbrake.drive import SimulationError
from hbrake.scenarios import SCENARIOS, entries, resolve, run

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_PIPE, EXIT_INTERRUPT = 0, 1, 2, 141, 130


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, status 2, no usage dump
        self.exit(EXIT_USAGE, f"hbrake: error: {_one_line(message)}\n")


class OutputError(Exception):
    """An output cannot be written (checked before simulating, or a write failed)."""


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


def _overrides(scenario: str, pairs: list[str]) -> dict:
    """``{SECTION.KEY: text}``; every pair is checked, also one that a later pair overrides."""
    out = {}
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


@dataclass
class _CsvTarget:
    """Where ``--csv`` goes: standard output, a special file, or a temporary file to rename."""

    path: Path | None = None
    tmp: Path | None = None
    fh: TextIO | None = None

    @classmethod
    def open(cls, text: str) -> _CsvTarget:
        opt = f"--csv {text!r}"
        if text == "-":
            return cls()
        if not text.strip():
            raise OutputError(f"{opt}: empty path (give a file name, or '-' for standard output)")
        path = Path(text)
        if path.is_dir():
            raise OutputError(f"{opt}: is a directory (give a file name)")
        folder = path.parent
        if not folder.is_dir():
            raise OutputError(f"{opt}: folder '{folder}' does not exist (create it first)")
        if path.exists() and not path.is_file():  # a device or a FIFO: write it directly
            try:  # non-blocking open: a FIFO without a reader fails at once instead of hanging
                fd = os.open(path, os.O_WRONLY | getattr(os, "O_NONBLOCK", 0))
                os.set_blocking(fd, True)
                fh = os.fdopen(fd, "w", encoding="utf-8", newline="")
            except OSError as exc:
                raise OutputError(f"{opt}: cannot open for writing: {exc.strerror or exc}") from None
            return cls(path=path, fh=fh)
        if path.exists() and not os.access(path, os.W_OK):
            raise OutputError(f"{opt}: no permission to overwrite the file")
        try:
            fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=folder)
        except OSError as exc:
            raise OutputError(f"{opt}: cannot write in folder '{folder}': {exc.strerror or exc}") from None
        return cls(path=path, tmp=Path(tmp), fh=os.fdopen(fd, "w", encoding="utf-8", newline=""))

    def write(self, frame) -> None:
        """Write ``frame`` and, for a regular file, rename the complete file onto the path."""
        if self.path is None or self.fh is None:
            _stdout(lambda: frame.to_csv(sys.stdout, index=False, float_format="%.9g"))
            return
        opt = f"--csv '{self.path}'"
        fh = self.fh
        try:
            frame.to_csv(fh, index=False, float_format="%.9g")
            fh.flush()
            if self.tmp is not None:
                os.fsync(fh.fileno())
            fh.close()
            if self.tmp is not None:
                try:
                    mode = os.stat(self.path).st_mode & 0o7777
                except FileNotFoundError:
                    umask = os.umask(0)
                    os.umask(umask)
                    mode = 0o666 & ~umask
                os.chmod(self.tmp, mode)
                os.replace(self.tmp, self.path)
                self.tmp = None
        except OSError as exc:
            raise OutputError(f"{opt}: write failed: {exc.strerror or exc}") from None
        finally:
            self.discard()

    def discard(self) -> None:
        """Close and remove the temporary file, if any (a failed or abandoned run)."""
        if self.fh is not None and not self.fh.closed:
            with contextlib.suppress(OSError):
                self.fh.close()
        if self.tmp is not None:
            with contextlib.suppress(OSError):
                self.tmp.unlink()
            self.tmp = None


def _cmd_run(args) -> int:
    if args.csv == "-" and args.json:
        raise ParameterError(
            "--csv - and --json both write to standard output: give --csv a file name, or drop --json"
        )
    overrides = _overrides(args.scenario, args.set)
    target = _CsvTarget.open(args.csv) if args.csv is not None else None
    try:
        res = run(args.scenario, overrides)
        if target is not None:
            target.write(res.frame)
    finally:
        if target is not None:
            target.discard()
    if args.json:
        _print(res.to_json())
    elif args.csv != "-":
        _print(
            "\n".join(
                f"{k:32s} {v:.6g}" if isinstance(v, float) else f"{k:32s} {v}" for k, v in res.metrics.items()
            )
        )
    return EXIT_OK


def _cmd_params(args) -> int:
    _print(
        "\n".join(
            f"{name:28s} {e.value!s:>10} {e.unit:10s} {e.kind:10s} allowed {e.allowed:24s} {e.source}"
            for name, e in entries(args.scenario).items()
        )
    )
    return EXIT_OK


def _cmd_compare(args) -> int:
    from hbrake.thesis import compare, free_acceleration_metrics

    metrics = {s: run(s).metrics for s in SCENARIOS}
    metrics["free_acceleration"] = free_acceleration_metrics()
    table = compare(metrics)[["id", "figure", "thesis", "ours", "unit", "ratio", "verdict"]]
    counts = table.verdict.value_counts()
    _print(
        table.to_string(index=False, float_format=lambda x: f"{x:.4g}")
        + "\n"
        + ", ".join(f"{n} {v}" for v, n in counts.items())
    )
    return EXIT_OK


def parser() -> argparse.ArgumentParser:
    """The argument parser."""
    p = _Parser(
        prog="hbrake",
        description="Plug, regenerative and hybrid braking of an EV (Mahapatra 2015), replicated.",
    )
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    r = sub.add_parser("run", help="run one scenario")
    r.add_argument("scenario", choices=SCENARIOS)
    r.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="SECTION.KEY=VALUE",
        help="override an input (see `hbrake params SCENARIO`)",
    )
    r.add_argument(
        "--csv", metavar="PATH", help="write the time series as CSV ('-' = stdout, not with --json)"
    )
    r.add_argument("--json", action="store_true", help="print the metrics as one JSON object")
    r.set_defaults(func=_cmd_run)
    q = sub.add_parser("params", help="list the inputs --set can override")
    q.add_argument("scenario", choices=SCENARIOS)
    q.set_defaults(func=_cmd_params)
    c = sub.add_parser("compare", help="run every scenario and print thesis vs ours")
    c.set_defaults(func=_cmd_compare)
    return p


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


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit status (see the module docstring)."""
    try:
        args = parser().parse_args(argv)
        return args.func(args)
    except SystemExit as exc:  # argparse: --help, or a usage error already printed
        return exc.code if isinstance(exc.code, int) else EXIT_USAGE
    except BrokenPipeError:
        _quiet_stdout()
        return EXIT_PIPE
    except KeyboardInterrupt:
        return _fail(EXIT_INTERRUPT, "interrupted")
    except DataFileError as exc:
        return _fail(EXIT_USAGE, f"error in a data file: {exc}")
    except ParameterError as exc:
        return _fail(EXIT_USAGE, f"error: {exc}")
    except OutputError as exc:
        return _fail(EXIT_USAGE, f"error: {exc}")
    except SimulationError as exc:
        return _fail(EXIT_FAILED, f"simulation failed: {exc}")
    except Exception as exc:
        return _internal(exc)


def _internal(exc: BaseException) -> int:
    if os.environ.get("HBRAKE_TRACEBACK"):
        import traceback

        traceback.print_exception(exc)
    return _fail(EXIT_FAILED, f"internal error (a bug, please report it): {type(exc).__name__}: {exc}")


if __name__ == "__main__":
    sys.exit(main())
