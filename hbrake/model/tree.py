"""The drive as a structure and a vector of numbers: what a traced function takes.

A drive (:class:`hbrake.model.drive.Drive`) is a tree of frozen dataclasses and a few
``__slots__`` classes of numbers (the dq model of eqs 2.33–2.50, the battery model of eqs
2.51–2.53). :func:`flatten` splits it into its *structure* — the classes, the discrete
settings listed in each class's ``STATIC`` and which parts are present — and its *leaves*,
the numbers, in a fixed order; :func:`unflatten` builds the same tree back from any leaves
(for instance symbols, to trace the equations once per structure).
"""

from __future__ import annotations

import dataclasses
from typing import Any

from hbrake.model.battery import BatteryModel
from hbrake.model.dq import DqModel, SaturableDqModel

_DQ_SLOTS = ("w_b", "X_ml", "X_ls", "X_lr", "a_s", "a_r", "k_T", "pole_pairs", "R_s", "R_r")
SLOTS: dict[type, tuple[str, ...]] = {
    DqModel: _DQ_SLOTS,
    SaturableDqModel: (*_DQ_SLOTS, "a", "b", "F_base", "k_sat", "X_m"),
    BatteryModel: ("E_0", "R", "A", "B", "Q", "KQ", "Q_10", "inv_tau", "V_max"),
}
"""The number attributes of each ``__slots__`` class of the equations (their source
parameters ``p`` are dropped: the equations do not read them)."""


_FIELDS: dict[type, tuple[tuple[str, ...], tuple[str, ...]] | None] = {}
""":func:`_fields` of each class met."""


def _fields(cls: type) -> tuple[tuple[str, ...], tuple[str, ...]] | None:
    """A dataclass's (leaf fields, static fields); ``None`` for a class that is not one."""
    if cls not in _FIELDS:
        if dataclasses.is_dataclass(cls):
            static = tuple(getattr(cls, "STATIC", ()))
            names = [f.name for f in dataclasses.fields(cls)]
            _FIELDS[cls] = tuple(n for n in names if n not in static), tuple(n for n in names if n in static)
        else:
            _FIELDS[cls] = None
    return _FIELDS[cls]


def flatten(obj: Any) -> tuple[list[float], Any]:
    """The leaves (numbers, in a fixed order) and the hashable structure of ``obj``.

    Parameters
    ----------
    obj : object
        A drive, one of its parts, a number or ``None``.

    Returns
    -------
    tuple
        The leaves and the structure (equal structures trace to the same functions).
    """
    leaves: list[float] = []
    return leaves, _flatten(obj, leaves)


def _flatten(obj: Any, leaves: list[float]) -> Any:
    if obj is None:
        return None
    cls = type(obj)
    if cls in SLOTS:
        leaves.extend(float(getattr(obj, n)) for n in SLOTS[cls])
        return (cls,)
    fields = _fields(cls)
    if fields is not None:
        data, meta = fields
        children = tuple(_flatten(getattr(obj, n), leaves) for n in data)
        return (cls, tuple(getattr(obj, n) for n in meta), children)
    leaves.append(float(obj))
    return 0


def unflatten(structure: Any, leaves: list) -> Any:
    """The tree of :func:`flatten`'s ``structure`` with ``leaves`` as its numbers.

    Objects are made without their constructors (their checks ran when the original was
    made, and symbols would not pass them).

    Parameters
    ----------
    structure : object
        A structure from :func:`flatten`.
    leaves : list
        As many leaves as the structure has, in its order (numbers or symbols).

    Returns
    -------
    object
        The rebuilt drive (or part).
    """
    it = iter(leaves)
    out = _unflatten(structure, it)
    if next(it, None) is not None:
        raise ValueError("more leaves than the structure holds")
    return out


def _unflatten(structure: Any, it) -> Any:
    if structure is None:
        return None
    if structure == 0:
        return next(it)
    cls = structure[0]
    obj = object.__new__(cls)
    if cls in SLOTS:
        for n in SLOTS[cls]:
            setattr(obj, n, next(it))
        obj.p = None
        return obj
    fields = _fields(cls)
    assert fields is not None
    data, meta = fields
    for n, child in zip(data, structure[2], strict=True):
        object.__setattr__(obj, n, _unflatten(child, it))
    for n, v in zip(meta, structure[1], strict=True):
        object.__setattr__(obj, n, v)
    return obj
