"""The compiled path: the components' equations traced by JAX (float64, CPU).

The components (:mod:`hbrake.components`) and the drive (:mod:`hbrake.drive`) are
frozen dataclasses of numbers; here they are registered as JAX pytrees (their numbers are
leaves, so a new parameter value does not recompile; the few discrete settings listed in
each class's ``STATIC`` are part of the compiled structure), and the right-hand side is
compiled once per structure of drive. Compilations are cached on disk
(:data:`CACHE_DIR`), so a new process does not compile again.
"""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

from hbrake import components as c
from hbrake.battery import BatteryModel
from hbrake.control import CurrentRegulatorGains, SpeedCommand, SpeedController
from hbrake.drive import Drive
from hbrake.machine import DqModel

jax.config.update("jax_enable_x64", True)
jax.config.update("jax_platforms", "cpu")

CACHE_DIR = Path(os.environ.get("HBRAKE_CACHE_DIR",
                                Path.home() / ".cache" / "hbrake" / "jax"))
"""JAX's persistent compilation cache (``HBRAKE_CACHE_DIR`` overrides it)."""
jax.config.update("jax_compilation_cache_dir", str(CACHE_DIR))
jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)


def _register_slots(cls, fields: tuple[str, ...]) -> None:
    """A ``__slots__`` class of numbers as a pytree (``p``, the source parameters, dropped)."""

    def flatten(obj):
        return tuple(getattr(obj, f) for f in fields), None

    def unflatten(_, leaves):
        obj = object.__new__(cls)
        for f, v in zip(fields, leaves, strict=True):
            setattr(obj, f, v)
        obj.p = None
        return obj

    jax.tree_util.register_pytree_node(cls, flatten, unflatten)


def _register_dataclass(cls) -> None:
    static = tuple(getattr(cls, "STATIC", ()))
    names = [f.name for f in dataclasses.fields(cls)]
    jax.tree_util.register_dataclass(cls, data_fields=[n for n in names if n not in static],
                                     meta_fields=[n for n in names if n in static])


_register_slots(DqModel, ("w_b", "X_ml", "X_ls", "X_lr", "a_s", "a_r", "k_T", "pole_pairs",
                          "R_s", "R_r"))
_register_slots(BatteryModel, ("E_0", "R", "A", "B", "Q", "KQ", "Q_10", "inv_tau", "V_max"))
for _cls in (SpeedController, CurrentRegulatorGains, SpeedCommand, c.FocMachine,
             c.PluggedMachine, c.Battery, c.VehicleShaft, c.LoadShaft, c.Ledger,
             c.PowerCoupling, c.ThesisCoupling, Drive):
    _register_dataclass(_cls)


def device(drive: Drive) -> Drive:
    """``drive`` with its numbers as float64 JAX arrays (cheap to pass to compiled code)."""
    return jax.tree_util.tree_map(lambda x: jnp.asarray(x, jnp.float64), drive)


@jax.jit
def _rates(t, y, drive: Drive):
    return drive.evaluate(t, y)[0]


def numpy_rhs(drive: Drive):
    """``f(t, y) -> ndarray``: the compiled right-hand side of ``drive`` for scipy."""
    d = device(drive)

    def f(t, y):
        return np.asarray(_rates(t, y, d))

    return f
