"""The stored sweeps of the robustness chapter (``make sweeps``, ``hbrake robustness``): Morris
per scenario, Sobol' on the influential inputs and the claims table over the plausible space,
under ``data/sweeps/`` with manifests (:func:`store`), and the claims table read back
(:func:`load_claims`).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import pandas as pd

from hbrake import _provenance
from hbrake.analysis import sweep, thesis
from hbrake.analysis.robustness.claims import (
    CLAIMS_FILE,
    HEADLINE,
    SCENARIO_ORDER,
    SIDE_SPACES,
    SWEEPS_DIR,
    claims_table,
    influential,
    side_factors,
    union_factors,
)
from hbrake.display import Number as N
from hbrake.scenarios import metrics
from hbrake.solve import simulate

# --- make sweeps --------------------------------------------------------------------------


def load_claims(folder: Path | None = None) -> pd.DataFrame:
    """The stored claims sweep with its manifest as ``attrs["manifest"]`` (read by
    :func:`hbrake.analysis.sweep.read_json`)."""

    path = (folder or SWEEPS_DIR) / CLAIMS_FILE
    frame = sweep.read_table(path)
    frame.attrs["manifest"] = sweep.read_json(sweep.manifest_path(path))
    return frame


def write_claims(frame: pd.DataFrame, folder: Path, spec: dict, started: str) -> None:
    """The claims table and its manifest (same keys as ``hbrake.analysis.sweep.manifest`` where they
    apply)."""

    path = folder / CLAIMS_FILE
    sweep.write_table(frame, path)
    doc = {
        **_provenance.version_fields(),
        "git": _provenance.git_commit(folder),
        "status": "complete",
        "samples": len(frame),
        "failed": int((frame["status"] != "ok").sum()),
        "started": started,
        "finished": _provenance.now(),
        "format": "parquet",
        "columns": list(frame.columns),
        "metrics": [
            f"{s}:{m}" for s in (*SCENARIO_ORDER, *thesis.COMPANIONS) for m in metrics.result_names()
        ],
        "claims": list(thesis.claim_keys()),
        "factors": [f.describe() for f in union_factors()],
        "side_spaces": {label: [f.describe() for f in side_factors(label)] for label in SIDE_SPACES},
        **spec,
    }
    sweep.write_json(sweep.manifest_path(path), doc)


MORRIS_R = {"plug": 20, "regen": 20, "hybrid": 20}
"""Morris trajectories per scenario (``make sweeps``)."""
ENGINE = "idaklu"
"""The engine of the stored sweeps: the compiled one, tested to agree with the reference within
0.1 % on every variant (``tests/integration/test_idaklu.py``), at its default tolerance."""


def store(
    out: Path = SWEEPS_DIR,
    *,
    n: int = 1100,
    contrary_n: int = 24,
    workers: int = 2,
    seed: int = 10,
    sobol_n: int = 256,
    engine: str = ENGINE,
    morris_r: int | None = None,
) -> None:
    """The stored sweeps of the robustness chapter (``make sweeps``, ``hbrake robustness``):
    Morris per scenario, Sobol' on the influential inputs, then the claims table.

    Parameters
    ----------
    out : pathlib.Path
        The folder written (``data/sweeps``).
    n : int
        Samples of the plausible space (claims).
    contrary_n : int
        Samples per contrary choice and per side space.
    workers : int
        Local worker processes.
    seed : int
        The designs' seed.
    sobol_n : int
        Saltelli base samples per scenario.
    engine : str
        One of :data:`hbrake.solve.simulate.ENGINES` (at its default tolerance).
    morris_r : int, optional
        Morris trajectories (default: :data:`MORRIS_R`).

    Returns
    -------
    None
        The files are written under ``out`` with their manifests.
    """
    out.mkdir(parents=True, exist_ok=True)
    rtol = simulate.DEFAULT_RTOL[engine]
    t0 = time.perf_counter()
    for s in SCENARIO_ORDER:
        path = out / f"morris_{s}.parquet"
        for p in (path, sweep.manifest_path(path)):
            p.unlink(missing_ok=True)
        sweep.run(
            s,
            "morris",
            morris_r or MORRIS_R[s],
            seed,
            out=path,
            workers=workers,
            engine=engine,
            rtol=rtol,
            space="plausible",
        )
        print(f"morris {s}: {N(time.perf_counter() - t0):.0f} s", file=sys.stderr)
    for s in SCENARIO_ORDER:
        mt = sweep.morris(sweep.load(out / f"morris_{s}.parquet"))
        keep = influential(mt, [m for m in HEADLINE if m in set(mt["metric"])])[:5]
        path = out / f"sobol_{s}.parquet"
        for p in (path, sweep.manifest_path(path)):
            p.unlink(missing_ok=True)
        sweep.run(
            s,
            "saltelli",
            sobol_n,
            seed,
            vary=keep,
            out=path,
            workers=workers,
            engine=engine,
            rtol=rtol,
            space="plausible",
        )
        print(f"sobol {s} on {keep}: {N(time.perf_counter() - t0):.0f} s", file=sys.stderr)
    started = _provenance.now()
    frame = claims_table(n, seed, contrary_n, workers=workers, engine=engine, rtol=rtol)
    spec = {
        "design": "lhs",
        "n": n,
        "contrary_n": contrary_n,
        "seed": seed,
        "engine": engine,
        "rtol": rtol,
    }
    write_claims(frame, out, spec, started)
    print(f"claims: {len(frame)} samples, {N(time.perf_counter() - t0):.0f} s", file=sys.stderr)
