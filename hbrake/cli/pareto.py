"""``hbrake pareto``: the non-dominated rows of a stored sweep (issue 25, point 5).

``hbrake pareto SCENARIO --from SWEEP --objectives NAME:min,NAME:max,…`` reads a sweep table
(:func:`hbrake.analysis.sweep.load`: the table and its manifest), takes its front
(:func:`hbrake.analysis.pareto.front`: failed rows and rows that lock the wheels on ``--road`` left out and
counted) and prints it as text, as one JSON object (``--json``), or writes it as CSV (``--csv``,
``-`` for standard output) or to ``--out`` (``.csv`` or ``.json`` by the suffix). A sweep of
another scenario, an unknown metric, a direction other than min/max, a missing file: exit 2 with
one line (:mod:`hbrake.cli`).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from hbrake._provenance import version_fields
from hbrake.cli._common import EXIT_OK, _dumps, _no_csv_with_json, _Output, _print, metric_text
from hbrake.display import Precision
from hbrake.display import text as shown_text
from hbrake.errors import ParameterError
from hbrake.model.tyre import NO_ROAD, ROADS
from hbrake.scenarios import SCENARIOS

OUT_SUFFIXES = (".csv", ".json")
INPUT_PRECISION_SIG = 4
"""Significant digits of a sampled input in the text output (the JSON and CSV keep every digit)."""


def _where(pairs: list[str]) -> dict[str, str]:
    out = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip():
            raise ParameterError(f"--where {pair!r}: expected COLUMN=VALUE")
        out[key.strip()] = value.strip()
    return out


def _load(path_text: str):
    # deferred: the analysis layer (pandas, scipy: ~0.4 s, benchmarks/imports.py), this command only
    from hbrake.analysis import sweep

    path = Path(path_text)
    if not path.is_file():
        raise ParameterError(f"--from '{path}': no such file")
    if not sweep.manifest_path(path).is_file():
        raise ParameterError(f"--from '{path}': no manifest beside it ({sweep.manifest_path(path).name})")
    try:
        return sweep.load(path)
    except (OSError, ValueError, KeyError) as exc:
        raise ParameterError(f"--from '{path}': not a sweep table ({type(exc).__name__}: {exc})") from None


def _columns(frame, objectives) -> list[str]:
    """The front's shown columns: sample, the sweep's inputs, the objectives."""
    inputs = [f["name"] for f in frame.attrs["sweep"]["factors"]]
    return ["sample", *inputs, *[o.name for o in objectives]]


def document(fr, frame, scenario: str, source: str) -> dict:
    """The JSON object of ``hbrake pareto --json``."""
    cols = _columns(frame, fr.objectives)
    return {
        **version_fields(),
        "scenario": scenario,
        "from": source,
        "objectives": [str(o) for o in fr.objectives],
        "counts": fr.counts(),
        "rows": fr.rows[cols].to_dict(orient="records"),
    }


def text(fr, frame) -> str:
    """The front as a text table (metrics at their display precision) and its counts."""
    cols = _columns(frame, fr.objectives)
    shown = fr.rows[cols].copy()
    for f in frame.attrs["sweep"]["factors"]:  # an input as sampled, at 4 significant digits
        if not f["levels"]:
            p = Precision(sig=INPUT_PRECISION_SIG)
            shown[f["name"]] = [shown_text(float(x), p, f["name"]) for x in shown[f["name"]]]
    for o in fr.objectives:
        shown[o.name] = [metric_text(o.name, x, frame.attrs["sweep"]["rtol"]) for x in shown[o.name]]
    table = shown.to_string(index=False) if len(shown) else "(no row)"
    c = fr.counts()
    lock = (
        "no wheel-lock flag applied"
        if fr.road == "none"
        else f"{c['wheel_lock']} locking the wheels on a {fr.road} road"
    )
    rtol = frame.attrs["sweep"]["rtol"]
    return (
        f"{table}\n{c['front']} rows on the front of {c['candidates']} "
        f"({', '.join(str(o) for o in fr.objectives)}); left out of {c['rows']}: {c['failed']} failed, "
        f"{lock}, {c['missing_objective']} missing an objective\n"
        f"objectives shown at the precision of the sweep's tolerance (rtol {rtol:g}): rows that read "
        "the same differ below it; the front is taken on the full values (--json, --csv)"
    )


def run(args) -> int:
    """The command (:func:`hbrake.cli.entry.main` calls it)."""
    _no_csv_with_json(args)
    if args.out is not None and Path(args.out).suffix not in OUT_SUFFIXES:
        raise ParameterError(f"--out {args.out!r}: the name must end in {' or '.join(OUT_SUFFIXES)}")
    # deferred: the analysis layer (pandas, scipy: ~0.4 s, benchmarks/imports.py), this command only
    from hbrake.analysis import pareto

    objectives = pareto.parse_objectives(args.objectives)
    frame = _load(args.source)
    fr = pareto.front(frame, objectives, args.scenario, args.road, _where(args.where))
    doc = document(fr, frame, args.scenario, args.source)
    cols = _columns(frame, objectives)
    for option, target in (("--csv", args.csv), ("--out", args.out)):
        if target is None:
            continue
        out = _Output.open(option, target)
        try:
            if option == "--out" and Path(target).suffix == ".json":
                body = json.dumps(json.loads(_dumps(doc)), indent=1) + "\n"

                def fill(fh, body=body) -> None:
                    fh.write(body)

                out.write(fill)
            else:
                out.write_frame(fr.rows[cols])
        finally:
            out.discard()
    if args.json:
        _print(_dumps(doc))
    elif args.csv != "-":
        _print(text(fr, frame))
    return EXIT_OK


def add_parser(sub) -> None:
    """Register ``hbrake pareto`` on the subcommands ``sub`` of :func:`hbrake.cli.entry.parser`."""
    p = sub.add_parser(
        "pareto",
        help="print or write the non-dominated rows of a stored sweep",
        description=(
            "Read a sweep table (with its manifest) and print its Pareto front over the objectives: the "
            "rows no other row beats in every objective. Failed rows, and rows that lock the braked "
            "wheels on --road, are left out and counted."
        ),
        epilog="objectives: NAME:min or NAME:max, a braking metric (signs as in the registry: a charge "
        "current is negative, so a smaller one is i_batt_peak_charge_a:max)\n\nexample:\n"
        "  hbrake pareto hybrid --from data/sweeps/design_hybrid.parquet --objectives "
        "stopping_distance_m:min,energy_to_battery_j:max --where machine_main.parameters=table_ii",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("scenario", choices=SCENARIOS, metavar="SCENARIO", help="the scenario the sweep is of")
    p.add_argument("--from", dest="source", required=True, metavar="SWEEP", help="the sweep table")
    p.add_argument("--objectives", required=True, metavar="NAME:min,NAME:max,...", help="the objectives")
    p.add_argument(
        "--road",
        choices=(*ROADS, NO_ROAD),
        default="dry",
        help="leave out the rows that lock the wheels on this road (default dry; none: keep them)",
    )
    p.add_argument(
        "--where",
        action="append",
        default=[],
        metavar="COLUMN=VALUE",
        help="keep only the rows with this value (e.g. machine_main.parameters=table_ii); may be repeated",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object: counts and the front's rows")
    p.add_argument(
        "--csv", metavar="PATH", help="write the front's rows as CSV ('-' = stdout, not with --json)"
    )
    p.add_argument(
        "--out", metavar="FILE", help="write the front to FILE.csv (rows) or FILE.json (the object)"
    )
    p.set_defaults(func=run)
