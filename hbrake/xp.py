"""The array namespace of the model equations: plain floats, NumPy, or JAX.

Every equation of the package is written once, with ``xp = namespace(*args)`` for the
few operations that are not plain arithmetic (``where``, ``clip``, ``minimum``,
``maximum``, ``abs``, ``exp``, ``sqrt``, ``tanh``, ``stack``). The same code then runs on

* plain Python floats (:data:`FLOATS`, the ``math`` module: the fastest right-hand side
  for scipy's integrators, several times faster than NumPy scalars),
* NumPy arrays (the output grid evaluated at once, the book's checks),
* JAX arrays and tracers (the compiled path, :mod:`hbrake.fast`).

Piecewise laws are written with ``where``/``clip``, never with ``if`` on a value.
"""

from __future__ import annotations

import math
from types import ModuleType, SimpleNamespace
from typing import Any

import numpy as np


def _where(cond, a, b):
    return a if cond else b


def _clip(x, low, high):
    return min(max(x, low), high)


FLOATS = SimpleNamespace(
    where=_where,
    clip=_clip,
    minimum=min,
    maximum=max,
    abs=abs,
    exp=math.exp,
    sqrt=math.sqrt,
    tanh=math.tanh,
    inf=math.inf,
    stack=list,
)
"""The namespace for plain floats (``where`` evaluates both branches, as the others do)."""


def namespace(*xs: object) -> Any:
    """``jax.numpy`` if any of ``xs`` is a JAX array or tracer, ``numpy`` if any is a NumPy
    array (or NumPy scalar), else :data:`FLOATS`.

    Parameters
    ----------
    *xs : object
        The arguments of the equation to be evaluated.

    Returns
    -------
    types.ModuleType or types.SimpleNamespace
        A namespace with the array functions the equations use (``where``, ``clip``, ...).
    """
    found: ModuleType | SimpleNamespace = FLOATS
    for x in xs:
        t = type(x)
        if t is float or t is int or t is bool:
            continue
        if traced(x):
            import jax.numpy as jnp

            return jnp
        found = np
    return found


def traced(x: object) -> bool:
    """True for a JAX array or tracer (whose value may be unknown).

    Parameters
    ----------
    x : object

    Returns
    -------
    bool
    """
    return type(x).__module__.startswith("jax")
