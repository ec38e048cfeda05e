"""Command line: ``hbrake run|params|compare|plot|envelope|sweep|robustness|calibrate|design-sweep|pareto``
(also ``python -m hbrake``).

``hbrake --help`` describes each scenario with an example; ``hbrake --version`` prints the
version (the installed package's metadata, or ``pyproject.toml`` in a checkout that is not
installed).

Exit status and messages (never a traceback):

* **0** — a result.
* **1** — the simulation cannot complete for a physical reason
  (:class:`~hbrake.errors.SimulationError`): one line ``hbrake: simulation failed: ...`` with the cause,
  the time and the state.
* **2** — bad input: an option, a ``--set`` value (every one given is checked, also one
  overridden by a later ``--set`` of the same key), a data file (``data/*.toml``), or an
  output that cannot be written. One line naming the option or file, the key, the value
  and the rule.
* **1** also for an *internal error*: any other exception is a bug in hbrake. It is
  reported as one line ``hbrake: internal error (a bug, please report it): TYPE: message``
  rather than as a traceback, so that a script sees a failure and a user sees what failed;
  set ``HBRAKE_TRACEBACK=1`` to get the full traceback.
* **130** — interrupted (Ctrl-C), one line (``sweep``: how many samples are kept, and where).

Output:

* ``--csv PATH`` is checked before simulating: not empty, not a directory, named ``*.csv``
  (unless it is a device or a FIFO), its folder must
  exist and be writable (a temporary file is created there at once). The CSV is written to
  that temporary file and renamed onto ``PATH`` only when complete, so a failed run or a full
  disk never leaves a partial file under ``PATH``. An existing non-regular file (a device
  such as ``/dev/null``, a FIFO) is written directly.
* ``--csv -`` writes the CSV to standard output; it cannot be combined with ``--json``
  (the two would mix on standard output): refused with status 2.
* ``compare --csv PATH`` follows the same rules; ``plot SCENARIO --out FILE`` too (checked
  before simulating, written to a temporary file and renamed), except that the figure
  cannot go to standard output and the file name must end in a format matplotlib writes
  (``.svg``, ``.png``, ``.pdf``, ...).
* ``run`` prints a line ``# SCENARIO: engine E, solver S, rtol R``, then the metrics, one
  per line. ``run --json`` prints one JSON object (:func:`~hbrake.cli.run.run_document`): the hbrake
  version, the scenario, the engine, its solver and tolerance, the resolved inputs and
  their units, the ``--set`` overrides, the metrics and, from
  :data:`hbrake.scenarios.metrics.REGISTRY`, each metric's unit and meaning. ``compare --json``
  prints the comparison table as rows (:func:`~hbrake.cli.compare.compare_document`). Every row of ``compare``
  (text, JSON, CSV) carries its kind (simulation input, model identity, substantive) and the
  rule of its verdict; JSON and CSV also the reason for the kind. The counts printed count
  the substantive rows, then all rows. ``params`` prints aligned columns (input, value, unit,
  kind, allowed; each as wide as its longest cell) with the source, reason and sweep
  treatment on lines below; ``params --json`` one object (:func:`~hbrake.cli.params.params_document`).
* Every JSON object hbrake writes (``run``, ``compare``, ``envelope``, ``params``, the sweep
  manifests, the robustness and calibration records) begins with ``version``, hbrake's
  version; ``hbrake``, the same value under the old key, stays for one release
  (:func:`~hbrake._provenance.version_fields`).
* A missing value (NaN, or an infinity) is ``null`` in JSON and also printed ``null`` in the
  text output of ``run`` and ``compare``; in CSV it is an empty cell.
* A write error (a full disk, ``> /dev/full``) is one line and status 2.
* A closed pipe (``hbrake run plug --csv - | head -1``) ends quietly with status 141
  (128 + SIGPIPE, what the shell reports for any program stopped by a closed pipe): the
  reader chose to stop, so nothing is printed.
"""

from __future__ import annotations

import argparse
import sys
import textwrap

from hbrake._provenance import version
from hbrake.cli import pareto, sweeps
from hbrake.cli._common import (
    EXIT_FAILED,
    EXIT_INTERRUPT,
    EXIT_PIPE,
    EXIT_USAGE,
    SCENARIO_HELP,
    _fail,
    _internal,
    _Parser,
    _quiet_stdout,
    _scenario_arg,
    _set_arg,
    _variant_arg,
)
from hbrake.cli.compare import _cmd_compare
from hbrake.cli.envelope import _cmd_envelope
from hbrake.cli.params import _cmd_params
from hbrake.cli.plot import _cmd_plot
from hbrake.cli.run import _cmd_run
from hbrake.cli.sweep import _sweep_parser
from hbrake.errors import DataFileError, OutputError, ParameterError, SimulationError
from hbrake.plotting.specs import PLOTS
from hbrake.scenarios import SCENARIOS
from hbrake.solve.simulate import DEFAULT_RTOL, ENGINES


class _Version(argparse.Action):
    """``--version``: print hbrake's version and exit (read only when asked: finding the
    installed distribution's metadata costs a start-up ~50 ms)."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, help=None):
        help = "show program's version number and exit"
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        print(f"hbrake {version()}")
        parser.exit()


def _scenarios_text() -> str:
    """Each scenario, what it simulates (wrapped) and an example command, for the help texts."""
    lines = ["scenarios:"]
    for name, (what, example) in SCENARIO_HELP.items():
        lines.append(textwrap.fill(what, 88, initial_indent=f"  {name:7s} ", subsequent_indent=" " * 10))
        lines.append(f"{'':10s}e.g. {example}")
    return "\n".join(lines)


def _epilog() -> str:
    lines = [_scenarios_text()]
    lines += [
        "",
        "examples:",
        "  hbrake run plug                      # the metrics, one per line",
        "  hbrake run regen --json              # version, inputs, metrics and units as JSON",
        "  hbrake run hybrid --set hybrid.aux_supply=pack --csv hybrid.csv",
        "  hbrake run regen --variant realisable  # the inverter's voltage limit on (field weakening)",
        "  hbrake params regen                  # every input --set can change, and why",
        "  hbrake params regen --json           # the same as JSON (value, unit, ranges, sweep)",
        "  hbrake compare --csv compare.csv     # every thesis value vs ours",
        "  hbrake plot plug --quantity torque --out plug_torque.png",
        "  hbrake sweep plug --design lhs --n 64 --seed 1 --out plug.parquet",
        "",
        "exit status: 0 a result, 1 the simulation failed (or an internal error), 2 bad input",
    ]
    return "\n".join(lines)


def _run_parser(sub, scen: str) -> None:
    """``hbrake run``: one scenario's metrics or time series."""
    raw = argparse.RawDescriptionHelpFormatter
    r = sub.add_parser(
        "run",
        help="run one scenario and print its metrics",
        description="Run one scenario and print its metrics (or write its time series).",
        epilog=scen,
        formatter_class=raw,
    )
    _scenario_arg(r)
    _set_arg(r)
    _variant_arg(r)
    r.add_argument(
        "--csv", metavar="PATH", help="write the time series as CSV ('-' = stdout, not with --json)"
    )
    r.add_argument(
        "--json",
        action="store_true",
        help="print one JSON object: version, scenario, resolved inputs, metrics and their units",
    )
    r.add_argument(
        "--engine",
        choices=ENGINES,
        default="scipy",
        help=f"scipy (the reference, default; rtol {DEFAULT_RTOL['scipy']:g}) or idaklu (compiled: "
        f"SUNDIALS IDA on generated C, rtol {DEFAULT_RTOL['idaklu']:g}; compiled once per drive "
        "structure, cached on disk)",
    )
    r.set_defaults(func=_cmd_run)


def _params_parser(sub, scen: str) -> None:
    """``hbrake params``: the inputs ``--set`` can override."""
    raw = argparse.RawDescriptionHelpFormatter
    q = sub.add_parser(
        "params",
        help="list the inputs --set can override, with their reasons",
        description="List every input of a scenario: value, unit, kind, allowed range, source and reason.",
        epilog=scen + "\n\nexamples:\n  hbrake params hybrid\n  hbrake params regen --json",
        formatter_class=raw,
    )
    _scenario_arg(q)
    _variant_arg(q)
    q.add_argument(
        "--json",
        action="store_true",
        help="print one JSON object: per input its value, unit, kind, allowed and plausible "
        "ranges, source, reason and sweep treatment",
    )
    q.set_defaults(func=_cmd_params)


def _compare_parser(sub, scen: str) -> None:
    """``hbrake compare``: every scenario against the thesis's values."""
    raw = argparse.RawDescriptionHelpFormatter
    c = sub.add_parser(
        "compare",
        help="run every scenario and print thesis vs ours",
        description="Run every scenario and compare each value the thesis states with ours.",
        epilog="examples:\n  hbrake compare\n  hbrake compare --json\n  hbrake compare --csv compare.csv",
        formatter_class=raw,
    )
    c.add_argument("--csv", metavar="PATH", help="write the table as CSV ('-' = stdout, not with --json)")
    c.add_argument("--json", action="store_true", help="print the table as one JSON object (rows, verdicts)")
    c.set_defaults(func=_cmd_compare)


def _plot_parser(sub, scen: str) -> None:
    """``hbrake plot``: a scenario's standard figure."""
    raw = argparse.RawDescriptionHelpFormatter
    g = sub.add_parser(
        "plot",
        help="draw a scenario's standard figure into a file",
        description=(
            "Run one scenario and draw one quantity against time, with the values the thesis states "
            "about the matching figure as labelled markers. The format follows the file name's suffix."
        ),
        epilog=scen
        + "\n\nquantities (thesis figure for plug / regen / hybrid):\n"
        + "\n".join(
            f"  {k:8s} Fig. {' / '.join(v.figure[s] or '-' for s in SCENARIOS)}" for k, v in PLOTS.items()
        )
        + "\n\nexample: hbrake plot regen --quantity soc --out regen_soc.svg",
        formatter_class=raw,
    )
    _scenario_arg(g)
    _set_arg(g)
    g.add_argument("--out", required=True, metavar="FILE", help="the figure file (.svg, .png, .pdf, ...)")
    g.add_argument(
        "--quantity",
        choices=tuple(PLOTS),
        default="speed",
        help="what to draw against time (default: speed, the first figure of each scenario)",
    )
    g.set_defaults(func=_cmd_plot)


def _envelope_parser(sub, scen: str) -> None:
    """``hbrake envelope``: a scenario over the values of one input."""
    raw = argparse.RawDescriptionHelpFormatter
    e = sub.add_parser(
        "envelope",
        help="run a scenario over the values of one input and print worst, best and default",
        description=(
            "Run one scenario over N evenly spaced values of one input (default for plug: the "
            "supply phase angle of the phase swap, plug.switch_angle_deg, over its 180-degree "
            "period) and print, for the peak torque, peak stator current, peak battery current "
            "and braking time, the worst and best values, where they occur, and the default."
        ),
        epilog=scen + "\n\nexamples:\n  hbrake envelope plug\n  hbrake envelope plug --n 13 --json"
        "\n  hbrake envelope regen --over foc.decel_cmd --n 5",
        formatter_class=raw,
    )
    _scenario_arg(e)
    _set_arg(e)
    e.add_argument("--over", metavar="SECTION.KEY", help="the input to vary (see hbrake params)")
    e.add_argument("--n", type=int, default=36, help="number of values (default 36: every 5 degrees)")
    e.add_argument("--json", action="store_true", help="print the runs and the envelope as one JSON object")
    e.set_defaults(func=_cmd_envelope)


def parser() -> argparse.ArgumentParser:
    """The argument parser."""

    raw = argparse.RawDescriptionHelpFormatter
    p = _Parser(
        prog="hbrake",
        description="Plug, regenerative and hybrid braking of an EV (Mahapatra 2015), replicated.",
        epilog=_epilog(),
        formatter_class=raw,
    )
    p.add_argument("--version", action=_Version)
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser, metavar="COMMAND")
    scen = _scenarios_text()
    _run_parser(sub, scen)
    _params_parser(sub, scen)
    _compare_parser(sub, scen)
    _plot_parser(sub, scen)
    _envelope_parser(sub, scen)
    _sweep_parser(sub, scen)
    sweeps.add_parsers(sub)
    pareto.add_parser(sub)
    return p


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


if __name__ == "__main__":
    sys.exit(main())
