"""The array namespace of the model equations: NumPy, or JAX while a solver traces them.

Every equation of the package is written once, with ``xp = namespace(*args)`` for the
few functions that are not plain arithmetic (``where``, ``clip``, ``exp``, ``sqrt``,
``tanh``). The same code then runs on floats and NumPy arrays (the output grid, the
book's checks) and is traced by JAX for the compiled solver path (:mod:`hbrake.fast`).
Piecewise laws are written with ``where``/``clip``, never with ``if`` on a value.
"""

from __future__ import annotations

from types import ModuleType

import numpy as np


def namespace(*xs: object) -> ModuleType:
    """``jax.numpy`` if any of ``xs`` is a JAX array or tracer, else ``numpy``."""
    for x in xs:
        if type(x).__module__.startswith("jax"):
            import jax.numpy as jnp

            return jnp
    return np
