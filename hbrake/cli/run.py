"""``hbrake run SCENARIO``: one scenario's metrics as text, JSON or CSV (:func:`run_document`)."""

from __future__ import annotations

from hbrake import scenarios
from hbrake._provenance import version_fields
from hbrake.cli._common import (
    EXIT_OK,
    _dumps,
    _no_csv_with_json,
    _Output,
    _overrides,
    _print,
    _settings,
    metric_text,
)
from hbrake.scenarios import entries, resolve
from hbrake.scenarios.metrics import BY_NAME
from hbrake.scenarios.variants import overrides as variant_overrides


def run_document(res, overrides: dict | None = None, engine: str = "scipy", variant: str = "thesis") -> dict:
    """The JSON object of ``hbrake run --json``.

    Keys: ``version`` (and ``hbrake``, :func:`~hbrake._provenance.version_fields`),
    ``scenario``, ``engine``, ``rtol`` and ``solver`` (the engine's default tolerance and its
    solver), ``variant`` (the name of :data:`hbrake.scenarios.variants.VARIANTS` the run starts from,
    ``thesis`` by default),
    ``inputs`` (every resolved input, ``SECTION.KEY -> value``), ``input_units``, ``overrides``
    (the variant's and the ``--set`` values as parsed), ``metrics`` (NaN as ``null``) and
    ``units`` (per metric, from :data:`hbrake.scenarios.metrics.REGISTRY`: ``unit``, ``meaning`` and
    ``sign``, the sign convention or ``""``).
    """

    ent = entries(res.scenario)
    units = {}
    for name in res.metrics:
        m = BY_NAME.get(name)
        units[name] = {"unit": m.unit, "meaning": m.meaning, "sign": m.sign} if m else None
    return {
        **version_fields(),
        "scenario": res.scenario,
        **_settings(res, engine),
        "variant": variant,
        "inputs": dict(res.parameters),
        "input_units": {k: ent[k].unit for k in res.parameters if k in ent},
        "overrides": {k: res.parameters[k] for k in overrides or {}},
        "metrics": dict(res.metrics),
        "units": units,
    }


def _changed(res, variant: str) -> str:
    """``, changed by --set: KEY, ...``: the variant's own inputs that the run (``res``, its
    ``--set`` on top of the variant) took at another value."""
    own = resolve(res.scenario, variant_overrides(variant, res.scenario))
    keys = [k for k in variant_overrides(variant, res.scenario) if res.parameters[k] != own[k]]
    return f", changed by --set: {', '.join(keys)}" if keys else ""


def _cmd_run(args) -> int:
    _no_csv_with_json(args)
    overrides = _overrides(args.scenario, args.set, args.variant)
    target = _Output.open("--csv", args.csv) if args.csv is not None else None
    try:
        res = scenarios.run(args.scenario, overrides, engine=args.engine)
        if target is not None:
            target.write_frame(res.frame)
    finally:
        if target is not None:
            target.discard()
    if args.json:
        _print(_dumps(run_document(res, overrides, args.engine, args.variant)))
    elif args.csv != "-":
        settings = _settings(res, args.engine)
        width = max(map(len, res.metrics))
        named = "" if args.variant == "thesis" else f" (variant {args.variant}{_changed(res, args.variant)})"
        _print(
            "# {}{}: engine {engine}, solver {solver}, rtol {rtol:g}".format(args.scenario, named, **settings)
        )
        rtol = settings["rtol"]
        _print("\n".join(f"{k:{width}s} {metric_text(k, v, rtol)}" for k, v in res.metrics.items()))
    return EXIT_OK
