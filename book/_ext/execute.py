"""Execute notebooks with the display ledger on, two at a time.

Usage: ``python book/_ext/execute.py --ledgers DIR [--out DIR] NOTEBOOK...``

Each notebook runs in its own kernel in its folder (``jupyter-execute``), with
``HBRAKE_DISPLAY_LEDGER=DIR/<name>.jsonl`` (:mod:`hbrake.display`): every number it shows is
recorded with its raw value. Without ``--out`` the notebooks are executed in place (``make
notebooks``, which then stores each ledger in its notebook's metadata); with ``--out`` the
executed copies go there and the stored notebooks stay untouched (``make spread``, which
compares the ledgers of another floating-point environment with the stored ones).
"""

from __future__ import annotations

import argparse
import os
import pathlib
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

JOBS = 2
"""Notebooks executed at once (the machines have two cores)."""


def _execute(nb: pathlib.Path, ledgers: pathlib.Path, out: pathlib.Path | None) -> tuple[str, int, str]:
    ledger = ledgers / f"{nb.stem}.jsonl"
    ledger.unlink(missing_ok=True)
    env = os.environ | {"HBRAKE_DISPLAY_LEDGER": str(ledger.resolve())}
    exe = pathlib.Path(sys.executable).with_name("jupyter-execute")
    args = [str(exe), nb.name]
    args += ["--inplace"] if out is None else [f"--output={(out / nb.name).resolve()}"]
    done = subprocess.run(args, cwd=nb.parent, env=env, capture_output=True, text=True)
    return nb.name, done.returncode, done.stderr


def main(argv: list[str]) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ledgers", type=pathlib.Path, required=True)
    ap.add_argument("--out", type=pathlib.Path)
    ap.add_argument("notebooks", nargs="+", type=pathlib.Path)
    a = ap.parse_args(argv)
    a.ledgers.mkdir(parents=True, exist_ok=True)
    if a.out:
        a.out.mkdir(parents=True, exist_ok=True)
    # The longest notebooks first, so that the two queues end together.
    order = sorted(a.notebooks, key=lambda p: -p.stat().st_size)
    failed = []
    with ThreadPoolExecutor(JOBS) as pool:
        for name, rc, err in pool.map(lambda nb: _execute(nb, a.ledgers, a.out), order):
            print(f"executed {name}" if rc == 0 else f"FAILED {name}:\n{err[-3000:]}", flush=True)
            if rc:
                failed.append(name)
    if failed:
        sys.exit(f"{len(failed)} notebook(s) failed: {', '.join(failed)}")


if __name__ == "__main__":
    main(sys.argv[1:])
