"""``hbrake robustness`` and ``hbrake calibrate``: the stored sweeps of the robustness chapter
(``make sweeps`` runs both, into ``data/sweeps``); ``hbrake design-sweep``: the design chapter's
(``make design-sweeps``, :func:`hbrake.analysis.design.store`).

``hbrake robustness`` runs :func:`hbrake.analysis.robustness.store
<hbrake.analysis.robustness.stored.store>` (Morris per scenario,
Sobol' on the influential inputs, the claims table over the plausible space);
``hbrake calibrate`` runs :func:`hbrake.analysis.calibration.store <hbrake.analysis.calibration.fit.store>`
on them. A trial
calibration into /tmp with a tiny budget: ``hbrake calibrate --out /tmp/cal --sweeps
data/sweeps --workers 0 --max-nfev 1 --max-nfev-pair 1 --keep-options 0 --engine scipy``.

Into the checkout's own ``data/sweeps`` (the default) each command writes only from a clean
checkout, as the make targets do (``_stored_guard``): the stored results record the commit
that made them.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from hbrake import _provenance
from hbrake._validate import SWEEPS_DIR
from hbrake.cli._common import EXIT_OK
from hbrake.errors import ParameterError
from hbrake.solve.simulate import ENGINES


def _given(args: argparse.Namespace, names: tuple[str, ...], least: dict[str, int]) -> dict:
    """The options given (the others keep the analysis function's defaults), each checked
    against its least value (status 2, one line)."""
    given = {k: getattr(args, k) for k in names if getattr(args, k) is not None}
    for name, low in least.items():
        if name in given and given[name] < low:
            raise ParameterError(f"--{name.replace('_', '-')} {given[name]}: must be at least {low}")
    return given


def _stored_guard(out: Path) -> None:
    """Refuse (status 2, one line) to write the checkout's stored results
    (:data:`~hbrake._validate.SWEEPS_DIR`) from a checkout with uncommitted changes to tracked
    files outside that folder."""
    if Path(out).resolve() != SWEEPS_DIR.resolve():
        return
    if _provenance.git_commit(outputs=SWEEPS_DIR)["dirty"]:
        raise ParameterError(
            f"--out {out}: the checkout has uncommitted changes (git status) and the stored results "
            "record the commit that made them; commit first, or write elsewhere with --out"
        )


def _cmd_robustness(args: argparse.Namespace) -> int:
    _stored_guard(args.out)
    names = ("n", "contrary_n", "workers", "seed", "sobol_n", "engine", "morris_r")
    given = _given(args, names, {"n": 1, "contrary_n": 1, "workers": 0, "sobol_n": 1, "morris_r": 1})
    from hbrake.analysis import robustness  # deferred: SALib, pandas, scipy (~1 s), this command only

    robustness.store(args.out, **given)
    return EXIT_OK


def _cmd_calibrate(args: argparse.Namespace) -> int:
    _stored_guard(args.out)
    budget_names = ("max_nfev", "max_nfev_pair", "keep_options")
    least = {"max_nfev": 1, "max_nfev_pair": 1, "keep_options": 0, "workers": 0}
    given = _given(args, ("workers", "engine", *budget_names), least)
    from hbrake.analysis import calibration  # deferred: SALib, pandas, scipy (~1 s), this command only

    budget = calibration.Budget(**{k: given.pop(k) for k in budget_names if k in given})
    calibration.store(args.out, args.sweeps, budget=budget, **given)
    return EXIT_OK


def _cmd_design_sweep(args: argparse.Namespace) -> int:
    _stored_guard(args.out)
    given = _given(args, ("n", "workers"), {"n": 1, "workers": 0})
    from hbrake.analysis import design  # deferred: SALib, pandas, scipy (~1 s), this command only

    frame = design.store(args.out, **given)
    failed = int((frame.status != "ok").sum())
    print(f"design {design.SCENARIO}: {len(frame)} samples, {failed} failed: {args.out / design.FILE}")
    return EXIT_OK


class _AnalysisDefaults(argparse.HelpFormatter):
    """Help that states an option's default as the analysis function's signature has it (read
    when the help is printed: the analyses import SALib and pandas, ~1 s). An option carries
    ``analysis = (module, function, parameter, text for None)``."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        where = getattr(action, "analysis", None)
        if where is None:
            return super()._get_help_string(action) or ""
        import importlib  # deferred with the analyses: only a printed help reads them
        import inspect

        module, function, name, none = where
        value = inspect.signature(getattr(importlib.import_module(module), function)).parameters[name].default
        return f"{text} (default: {none if value is None else value})"


def _option(parser, flag: str, help: str, analysis: tuple[str, str, str] | tuple[str, str, str, str]) -> None:
    """``--flag`` (an int, or the engine), its default ``analysis`` = (module, function, parameter[, text
    for None]) shown by :class:`_AnalysisDefaults`."""
    kind = {"choices": ENGINES} if flag == "--engine" else {"type": int}
    action = parser.add_argument(flag, help=help, **kind)
    action.analysis = (*analysis, "None")[:4]


def add_parsers(sub) -> None:
    """The ``robustness`` and ``calibrate`` subcommands.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The parser's subcommands.

    Returns
    -------
    None
    """
    rob = ("hbrake.analysis.robustness", "store")
    cal = ("hbrake.analysis.calibration", "store")
    budget = ("hbrake.analysis.calibration", "Budget")
    des = ("hbrake.analysis.design", "store")
    r = sub.add_parser(
        "robustness",
        help="the stored sweeps of the robustness chapter (make sweeps)",
        description="Morris per scenario, Sobol' on the influential inputs, the claims table over the "
        "plausible space (hbrake.analysis.robustness.store), with manifests.",
        formatter_class=_AnalysisDefaults,
    )
    r.add_argument("--out", type=Path, default=SWEEPS_DIR, help="where it writes (default: %(default)s)")
    _option(r, "--n", "samples of the plausible space (claims)", (*rob, "n"))
    _option(r, "--contrary-n", "samples per contrary choice and per side space", (*rob, "contrary_n"))
    _option(r, "--workers", "local worker processes", (*rob, "workers"))
    _option(r, "--seed", "the designs' seed", (*rob, "seed"))
    _option(r, "--sobol-n", "Saltelli base samples per scenario", (*rob, "sobol_n"))
    _option(r, "--engine", "the engine", (*rob, "engine"))
    every = "hbrake.analysis.robustness.MORRIS_R, per scenario"
    _option(r, "--morris-r", "Morris trajectories", (*rob, "morris_r", every))
    r.set_defaults(func=_cmd_robustness)
    c = sub.add_parser(
        "calibrate",
        help="the stored calibration on the stored sweeps (make sweeps)",
        description="The inputs that bring our values closest to the thesis's, fitted on the stored "
        "sweeps (hbrake.analysis.calibration.store). A trial run into /tmp with a tiny budget: --out "
        "/tmp/cal --sweeps data/sweeps --workers 0 --max-nfev 1 --max-nfev-pair 1 --keep-options 0 "
        "--engine scipy.",
        formatter_class=_AnalysisDefaults,
    )
    c.add_argument("--out", type=Path, default=SWEEPS_DIR, help="where it writes (default: %(default)s)")
    c.add_argument(
        "--sweeps",
        type=Path,
        default=None,
        help="the stored Morris and claims sweeps it reads (default: --out)",
    )
    _option(c, "--workers", "local worker processes, 0: in this process", (*cal, "workers"))
    _option(c, "--engine", "the engine", (*cal, "engine"))
    _option(c, "--max-nfev", "iterations of a fit", (*budget, "max_nfev"))
    _option(c, "--max-nfev-pair", "iterations of a pair's fit", (*budget, "max_nfev_pair"))
    _option(c, "--keep-options", "option sets fitted besides the defaults'", (*budget, "keep_options"))
    c.set_defaults(func=_cmd_calibrate)
    d = sub.add_parser(
        "design-sweep",
        help="the stored sweep of the design chapter (make design-sweeps)",
        description="The hybrid over its design inputs (hbrake.analysis.design.store: Sobol' samples on "
        "the compiled engine), with its manifest.",
        formatter_class=_AnalysisDefaults,
    )
    d.add_argument("--out", type=Path, default=SWEEPS_DIR, help="where it writes (default: %(default)s)")
    _option(d, "--n", "samples, a power of 2", (*des, "n"))
    _option(d, "--workers", "local worker processes, 0: in this process", (*des, "workers", "one per core"))
    d.set_defaults(func=_cmd_design_sweep)
