"""The other floating-point environment: where ``make test`` re-executes the book and the stored results.

The stored outputs are made by ``make notebooks`` and ``make sweeps`` in the caller's
environment. ``make test`` checks them in a different one, so that nothing shown or tested
depends on the last bits of one CPU:

* another OpenBLAS core type (``OPENBLAS_CORETYPE``: LSODA's linear algebra calls BLAS, whose
  kernels OpenBLAS picks by CPU): Prescott, or Sandybridge when the caller already runs Prescott;
* numpy's SIMD dispatch limited to the baseline (``NPY_DISABLE_CPU_FEATURES``: the dispatched
  targets from X86_V3 up that this CPU has);

``python tests/fpenv.py`` prints the assignments (``KEY=VALUE`` a line); ``python tests/fpenv.py
exec -- CMD ...`` runs ``CMD`` in the other environment, with the caller's values of the same
variables kept in ``HBRAKE_CALLER_ENV`` (JSON; a variable the caller did not set is ``null``), so
that a test can compare the two (``tests/integration/test_fpenv.py``). :func:`other` returns
the assignments as a dict.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

CORE_TYPES = ("Prescott", "Sandybridge")
"""OpenBLAS core types the check runs under: the first that differs from the caller's."""
NUMPY_TARGETS = ("X86_V3", "X86_V4", "AVX512_ICL", "AVX512_SPR")
"""numpy's dispatched x86 targets above its baseline (numpy 2.x), disabled where the CPU has them."""
CALLER_ENV = "HBRAKE_CALLER_ENV"
"""Set by ``exec``: the caller's values of the variables it changed (JSON)."""


def _numpy_targets() -> list[str]:
    """The targets of :data:`NUMPY_TARGETS` this numpy dispatches and this CPU has (asked of a
    fresh interpreter, so that the caller's own setting does not hide them)."""
    code = (
        "from numpy._core._multiarray_umath import __cpu_features__ as f, __cpu_dispatch__ as d;"
        f"print(' '.join(t for t in {NUMPY_TARGETS!r} if t in d and f.get(t)))"
    )
    env = {k: v for k, v in os.environ.items() if k != "NPY_DISABLE_CPU_FEATURES"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    return out.stdout.split()


def other(environ: dict[str, str] | None = None) -> dict[str, str]:
    """The assignments of the other environment, given the caller's.

    Parameters
    ----------
    environ : dict, optional
        The caller's environment (default ``os.environ``).

    Returns
    -------
    dict of str to str
        ``OPENBLAS_CORETYPE`` and (where the CPU has a dispatched target)
        ``NPY_DISABLE_CPU_FEATURES``.
    """
    environ = dict(os.environ if environ is None else environ)
    caller = environ.get("OPENBLAS_CORETYPE", "").lower()
    core = next(c for c in CORE_TYPES if c.lower() != caller)
    out = {"OPENBLAS_CORETYPE": core}
    targets = _numpy_targets()
    if targets:
        out["NPY_DISABLE_CPU_FEATURES"] = " ".join(targets)
    return out


def caller(environ: dict[str, str] | None = None) -> dict[str, str]:
    """The caller's environment as it was before ``exec`` changed it (itself where not under ``exec``).

    Parameters
    ----------
    environ : dict, optional
        This process's environment (default ``os.environ``).

    Returns
    -------
    dict of str to str
    """
    environ = dict(os.environ if environ is None else environ)
    saved = json.loads(environ.pop(CALLER_ENV, "{}"))
    for key, val in saved.items():
        if val is None:
            environ.pop(key, None)
        else:
            environ[key] = val
    return environ


def main(argv: list[str]) -> None:
    """Print the assignments, or ``exec -- CMD ...`` in the other environment."""
    change = other()
    if not argv:
        for key, val in change.items():
            print(f"{key}={val}")
        return
    if argv[0] != "exec" or len(argv) < 3 or argv[1] != "--":
        sys.exit("usage: fpenv.py [exec -- CMD ...]")
    env = os.environ | change | {CALLER_ENV: json.dumps({k: os.environ.get(k) for k in change})}
    print("other floating-point environment: " + ", ".join(f"{k}={v}" for k, v in change.items()), flush=True)
    os.execvpe(argv[2], argv[2:], env)


if __name__ == "__main__":
    main(sys.argv[1:])
