"""Glue for the book's prose: every number in the text comes from the computation.

``gl(name, x)`` stores a float rounded to a fixed number of significant digits, so that a
re-executed notebook reproduces its stored output exactly (nbval compares it) and the
``{glue:text}`` role of MyST-NB can format it (a plain ``float``, never ``np.float64``).
"""

from __future__ import annotations


def rounded(x: float, sig: int = 6) -> float:
    """``x`` as a plain float rounded to ``sig`` significant digits."""
    return float(f"{float(x):.{sig}g}")


def gl(name: str, x: float, sig: int = 6) -> None:
    """Glue ``x`` (rounded to ``sig`` significant digits) as ``name``, without displaying it."""
    from myst_nb import glue

    glue(name, rounded(x, sig), display=False)


def key(name: str) -> str:
    """A register name ``SECTION.KEY`` as part of a glue name (``SECTION_KEY``)."""
    return name.replace(".", "_")
