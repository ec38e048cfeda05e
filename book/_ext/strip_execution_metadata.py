"""Drop the per-cell execution timestamps that ``jupyter execute`` writes.

Usage: ``python book/_ext/strip_execution_metadata.py NOTEBOOK...`` (``make notebooks``
runs it after re-executing). The stored notebooks then differ only where outputs do.
"""

import sys

import nbformat


def main(paths: list[str]) -> None:
    for path in paths:
        nb = nbformat.read(path, as_version=4)
        for cell in nb.cells:
            cell.metadata.pop("execution", None)
        nbformat.write(nb, path)


if __name__ == "__main__":
    main(sys.argv[1:])
