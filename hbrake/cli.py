"""Command line: ``hbrake run|params|compare`` (also ``python -m hbrake``).

Bad input (unknown scenario or key, a value out of range or not a number) prints one
line on stderr naming it and the allowed range and exits with status 2; a solver
failure prints the simulated time reached and exits with status 1.
"""

from __future__ import annotations

import argparse
import sys

from hbrake._validate import ParameterError
from hbrake.drive import SimulationError
from hbrake.scenarios import SCENARIOS, entries, run


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, status 2, no usage dump
        self.exit(2, f"hbrake: error: {message}\n")


def _overrides(pairs: list[str]) -> dict:
    out = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key:
            raise ParameterError(f"--set {pair!r}: expected SECTION.KEY=VALUE")
        out[key.strip()] = value.strip()
    return out


def _cmd_run(args) -> int:
    res = run(args.scenario, _overrides(args.set))
    if args.csv == "-":
        res.frame.to_csv(sys.stdout, index=False, float_format="%.9g")
    elif args.csv:
        res.frame.to_csv(args.csv, index=False, float_format="%.9g")
    if args.json:
        print(res.to_json())
    elif args.csv != "-":
        for k, v in res.metrics.items():
            print(f"{k:32s} {v:.6g}" if isinstance(v, float) else f"{k:32s} {v}")
    return 0


def _cmd_params(args) -> int:
    for name, e in entries(args.scenario).items():
        print(f"{name:28s} {e.value!s:>10} {e.unit:10s} {e.kind:10s} allowed {e.allowed:24s} {e.source}")
    return 0


def _cmd_compare(args) -> int:
    from hbrake.thesis import compare, free_acceleration_metrics

    metrics = {s: run(s).metrics for s in SCENARIOS}
    metrics["free_acceleration"] = free_acceleration_metrics()
    table = compare(metrics)[["id", "figure", "thesis", "ours", "unit", "ratio", "verdict"]]
    print(table.to_string(index=False, float_format=lambda x: f"{x:.4g}"))
    counts = table.verdict.value_counts()
    print(", ".join(f"{n} {v}" for v, n in counts.items()))
    return 0


def parser() -> argparse.ArgumentParser:
    """The argument parser."""
    p = _Parser(prog="hbrake", description="Plug, regenerative and hybrid braking of an EV "
                "(Mahapatra 2015), replicated.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    r = sub.add_parser("run", help="run one scenario")
    r.add_argument("scenario", choices=SCENARIOS)
    r.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                   help="override an input (see `hbrake params SCENARIO`)")
    r.add_argument("--csv", metavar="PATH", help="write the time series as CSV ('-' = stdout)")
    r.add_argument("--json", action="store_true", help="print the metrics as one JSON object")
    r.set_defaults(func=_cmd_run)
    q = sub.add_parser("params", help="list the inputs --set can override")
    q.add_argument("scenario", choices=SCENARIOS)
    q.set_defaults(func=_cmd_params)
    c = sub.add_parser("compare", help="run every scenario and print thesis vs ours")
    c.set_defaults(func=_cmd_compare)
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit status."""
    args = parser().parse_args(argv)
    try:
        return args.func(args)
    except ParameterError as exc:
        print(f"hbrake: error: {exc}", file=sys.stderr)
        return 2
    except SimulationError as exc:
        print(f"hbrake: simulation failed: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
