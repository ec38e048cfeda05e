"""``hbrake envelope SCENARIO``: the worst, best and default results over one input
(:func:`hbrake.analysis.sensitivity.envelope <hbrake.analysis.sensitivity.scans.envelope>`).
"""

from __future__ import annotations

from hbrake._provenance import version_fields
from hbrake.cli._common import EXIT_OK, _dumps, _overrides, _print, _shown, metric_text
from hbrake.display import EXACT
from hbrake.errors import ParameterError
from hbrake.scenarios import entries

ENVELOPE_DEFAULT = {"plug": "plug.switch_angle_deg"}
"""The input ``hbrake envelope`` varies by default."""


def _cmd_envelope(args) -> int:
    # deferred: the analysis layer (pandas, scipy: ~0.4 s, benchmarks/imports.py), this command only
    from hbrake.analysis._sweep_design import PERIODIC
    from hbrake.analysis.sensitivity import envelope

    key = ENVELOPE_DEFAULT.get(args.scenario) if args.over is None else args.over
    if key is None:
        raise ParameterError(f"--over: no default input to vary for {args.scenario}; name one")
    overrides = _overrides(args.scenario, args.set)
    entry = entries(args.scenario).get(key)
    if entry is None or entry.choices:
        raise ParameterError(f"--over {key!r}: not a numeric input of {args.scenario} (see hbrake params)")
    if not 2 <= args.n <= 361:
        raise ParameterError(f"--n {args.n}: allowed 2 to 361 values")
    if key in PERIODIC:  # one period, without its repeated end
        values = [entry.low + (entry.high - entry.low) * k / args.n for k in range(args.n)]
    else:
        values = [entry.low + (entry.high - entry.low) * k / (args.n - 1) for k in range(args.n)]
    table, summary = envelope(args.scenario, key, values, overrides)
    if args.json:
        doc = {
            **version_fields(),
            "scenario": args.scenario,
            "over": key,
            "values": values,
            "runs": table.to_dict(orient="records"),
            "failed": [{"value": x, "cause": cause} for x, cause in table.attrs["failed"].items()],
            "default_failed": table.attrs["default_failed"],
            "envelope": summary.to_dict(orient="index"),
        }
        _print(_dumps(doc))
    else:
        _print(_envelope_text(summary, key))
        failed = table.attrs["failed"]
        if failed:
            _print(f"over the {len(values) - len(failed)} of {len(values)} runs that completed; failed:")
            _print("\n".join(f"  {key} = {x:g}: {cause}" for x, cause in failed.items()))
        if table.attrs["default_failed"] is not None:
            _print(f"the default run (null above) failed: {table.attrs['default_failed']}")
    return EXIT_OK


def _envelope_text(summary, key: str) -> str:
    """The envelope's summary as text: each metric at its display precision, the input's values
    as given (they are inputs)."""
    # deferred: pandas adds ~0.4 s to an import (benchmarks/imports.py); only the tables need it
    import pandas as pd

    given = _shown(EXACT)
    rows = [
        {c: given(v) if c.endswith(f"at {key}") else metric_text(str(metric), v) for c, v in row.items()}
        for metric, row in summary.iterrows()
    ]
    return pd.DataFrame(rows, index=summary.index).to_string()
