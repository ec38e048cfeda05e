"""Drop the per-cell execution timestamps that ``jupyter execute`` writes, and merge the
stream outputs that the kernel happened to split.

Usage: ``python book/_ext/strip_execution_metadata.py [--provenance FILE] NOTEBOOK...``
(``make notebooks`` runs it after re-executing). The stored notebooks then differ only
where outputs do.

A ``print(x)`` is two writes to ``sys.stdout`` (``x``, then ``"\\n"``), and ipykernel
sends what it has buffered whenever its I/O thread flushes (every 0.2 s, and before each
display), so one run may store a cell's text as one stream output and the next as two
(``"...text"`` and ``"\\n"``). nbval merges streams before comparing, so the test passes
either way, but ``git diff`` shows the split. Consecutive stream outputs of the same name
are merged here (a display between two prints still separates them, as on screen).

With ``--provenance FILE`` (the JSON that ``provenance.py snapshot``
printed before the execution) each notebook also records which hbrake version, git
commit and lock file executed it, in its metadata (see ``provenance.py``). With ``--ledgers
DIR`` (``make notebooks``: ``book/_ext/execute.py``'s ledgers) each notebook also stores its
display ledger in ``metadata.hbrake.display``: every number it shows, as ``[key, raw value,
text shown, rounding step, bound]`` in the order shown (:mod:`hbrake.display`).
"""

import json
import pathlib
import sys

import nbformat

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import provenance  # noqa: E402 - book/_ext is not a package


def strip(nb) -> None:
    """Remove every cell's ``execution`` metadata (timestamps) and merge split streams."""
    for cell in nb.cells:
        cell.metadata.pop("execution", None)
        if cell.cell_type == "code":
            cell.outputs = merge_streams(cell.outputs)


def merge_streams(outputs: list) -> list:
    """``outputs`` with each run of consecutive same-name stream outputs merged into one."""
    merged: list = []
    for out in outputs:
        prev = merged[-1] if merged else None
        if (
            out.get("output_type") == "stream"
            and prev is not None
            and prev.get("output_type") == "stream"
            and prev.get("name") == out.get("name")
        ):
            prev["text"] = prev["text"] + out["text"]
        else:
            merged.append(out)
    return merged


def ledger(path: pathlib.Path) -> list:
    """A display ledger (JSON lines) as the rows stored in a notebook's metadata."""
    rows = [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines() if line]
    return [[r["key"], r["raw"], r["shown"], r["step"], r["bound"]] for r in rows]


def main(argv: list[str]) -> None:
    prov, ledgers = None, None
    while argv[:1] in (["--provenance"], ["--ledgers"]):
        if argv[0] == "--provenance":
            prov = json.loads(pathlib.Path(argv[1]).read_text(encoding="utf-8"))
        else:
            ledgers = pathlib.Path(argv[1])
        argv = argv[2:]
    for path in argv:
        nb = nbformat.read(path, as_version=4)
        strip(nb)
        if prov is not None:
            provenance.record(nb, prov)
        if ledgers is not None:
            led = ledgers / f"{pathlib.Path(path).stem}.jsonl"
            nb.metadata.setdefault("hbrake", {})["display"] = ledger(led) if led.exists() else []
        nbformat.write(nb, path)


if __name__ == "__main__":
    main(sys.argv[1:])
