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
commit and lock file executed it, in its metadata (see ``provenance.py``).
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


def main(argv: list[str]) -> None:
    prov = None
    if argv[:1] == ["--provenance"]:
        prov = json.loads(pathlib.Path(argv[1]).read_text(encoding="utf-8"))
        argv = argv[2:]
    for path in argv:
        nb = nbformat.read(path, as_version=4)
        strip(nb)
        if prov is not None:
            provenance.record(nb, prov)
        nbformat.write(nb, path)


if __name__ == "__main__":
    main(sys.argv[1:])
