"""Measure how far every number the book shows moves between floating-point environments.

Usage: ``python book/_ext/spread.py --out data/spread/notebooks.json [--update] NOTEBOOK...``
(``make spread``; ``--update`` keeps the other notebooks' entries of an existing file)

Executes copies of the notebooks (``execute.py``, the stored ones stay) in each environment of
:data:`ENVIRONMENTS` on top of the caller's, and compares their display ledgers
(:mod:`hbrake.display`) entry by entry with the ledger stored in each notebook's metadata (made
by ``make notebooks`` in the caller's environment). Writes, per notebook, the ledger's keys and
each entry's spread: the largest difference of its raw value between the stored run and any
other environment. ``tests/integration/test_display.py`` reads it: no shown number may lie
within its spread of a rounding boundary.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile

import nbformat

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "tests"))

from fpenv import other  # noqa: E402
from strip_execution_metadata import ledger  # noqa: E402


def environments() -> dict[str, dict[str, str | None]]:
    """Name -> variables set on top of the caller's environment (``None``: unset): ``make
    test``'s, a third OpenBLAS core type, and OpenBLAS's own choice for this CPU where the
    caller names a core type."""
    test_env: dict[str, str | None] = dict(other())
    third = "Sandybridge" if test_env["OPENBLAS_CORETYPE"] != "Sandybridge" else "Prescott"
    out = {"make test (tests/fpenv.py)": test_env, f"OPENBLAS_CORETYPE={third}": {"OPENBLAS_CORETYPE": third}}
    if os.environ.get("OPENBLAS_CORETYPE"):
        out["OPENBLAS_CORETYPE unset (this CPU's own kernels)"] = {"OPENBLAS_CORETYPE": None}
    return out


def _with(extra: dict[str, str | None]) -> dict[str, str]:
    """The caller's environment with ``extra`` set (``None``: removed)."""
    env = {k: v for k, v in os.environ.items() if not (k in extra and extra[k] is None)}
    return env | {k: v for k, v in extra.items() if v is not None}


def stored(path: pathlib.Path) -> list:
    """The display ledger stored in a notebook's metadata."""
    return nbformat.read(path, as_version=4).metadata.get("hbrake", {}).get("display", [])


def main(argv: list[str]) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=pathlib.Path, required=True)
    ap.add_argument("--update", action="store_true", help="keep the other notebooks of --out")
    ap.add_argument("notebooks", nargs="+", type=pathlib.Path)
    a = ap.parse_args(argv)
    base = {nb.stem: stored(nb) for nb in a.notebooks}
    spread = {name: [0.0] * len(rows) for name, rows in base.items()}
    for env_name, extra in environments().items():
        print(f"executing the notebooks in {env_name} ...", flush=True)
        with tempfile.TemporaryDirectory() as tmp:
            led, out = pathlib.Path(tmp, "ledgers"), pathlib.Path(tmp, "out")
            cmd = [sys.executable, str(HERE / "execute.py"), "--ledgers", str(led), "--out", str(out)]
            subprocess.run(cmd + [str(nb) for nb in a.notebooks], env=_with(extra), check=True)
            for nb in a.notebooks:
                rows, mine = base[nb.stem], ledger(led / f"{nb.stem}.jsonl")
                if [r[0] for r in rows] != [r[0] for r in mine]:
                    sys.exit(f"{nb}: the ledger's keys differ in {env_name}: re-run make notebooks first")
                for k, (r, m) in enumerate(zip(rows, mine, strict=True)):
                    spread[nb.stem][k] = max(spread[nb.stem][k], abs(float(r[1]) - float(m[1])))
    measured = {n: {"keys": [r[0] for r in base[n]], "spread": spread[n]} for n in base}
    kept = json.loads(a.out.read_text(encoding="utf-8"))["notebooks"] if a.update and a.out.exists() else {}
    doc = {"environments": environments(), "notebooks": dict(sorted((kept | measured).items()))}
    a.out.parent.mkdir(parents=True, exist_ok=True)
    a.out.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main(sys.argv[1:])
