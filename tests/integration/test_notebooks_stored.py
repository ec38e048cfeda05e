"""The stored notebooks are executed, clean and deterministic (nbval re-executes them)."""

from pathlib import Path

import nbformat
import pytest

BOOK = Path(__file__).resolve().parents[2] / "book"
NOTEBOOKS = sorted(BOOK.glob("*.ipynb"))


def test_there_are_notebooks():
    assert len(NOTEBOOKS) >= 8


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_stored_executed_without_timestamps(path):
    nb = nbformat.read(path, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code, "a chapter notebook computes something"
    for c in code:
        assert c.execution_count is not None, f"cell {c.get('id')} not executed"
        assert "execution" not in c.metadata, "run book/_ext/strip_execution_metadata.py"
        assert not [o for o in c.outputs if o.output_type == "error"]
