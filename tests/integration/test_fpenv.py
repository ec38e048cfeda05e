"""The other floating-point environment of ``make test`` (``tests/fpenv.py``) really is another one:
a metric moves between it and the caller's, and a caller's own core type is never reused."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import fpenv

RUN = "import json; from hbrake.scenarios import run; print(json.dumps(run('regen').metrics))"


def _metrics(env: dict[str, str]) -> dict:
    out = subprocess.run([sys.executable, "-c", RUN], env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def test_make_test_runs_in_the_other_environment():
    """Under ``fpenv.py exec`` (as make test runs the tests) this process has the other environment."""
    if fpenv.CALLER_ENV not in os.environ:
        return  # run by hand: nothing to check here; the next test still compares the two
    expected = fpenv.other(fpenv.caller())
    assert {k: os.environ.get(k) for k in expected} == expected


def test_a_metric_moves_between_the_caller_and_the_other_environment():
    caller = fpenv.caller()
    mine, theirs = _metrics(caller), _metrics(caller | fpenv.other(caller))
    moved = [k for k, v in mine.items() if v != theirs[k] and v == v]
    assert moved, "the other environment gives bit-identical metrics: it is no check"


def test_a_caller_core_type_is_never_reused():
    for core in ("Prescott", "prescott", "Sandybridge", "Haswell", ""):
        assert fpenv.other({"OPENBLAS_CORETYPE": core})["OPENBLAS_CORETYPE"].lower() != core.lower()


def _kernels() -> list[str]:
    """OpenBLAS core types this CPU can run (SkylakeX's kernels need AVX-512)."""
    from numpy._core._multiarray_umath import __cpu_features__ as cpu

    return ["Prescott", "Sandybridge", "Haswell"] + (["SkylakeX"] if cpu.get("AVX512F") else [])


def test_a_domain_failure_names_its_cause_on_every_blas_kernel():
    """An empty pack under the acceleration's demand: on some kernels the traced domain margin
    stops being finite ~1e-6 before the NumPy margin's zero; the cause is named on every one
    (found by make test's other environment: Sandybridge and SkylakeX gave an internal error)."""
    cmd = [sys.executable, "-m", "hbrake", "run", "regen", "--set", "foc.soc0=1"]
    for core in _kernels():
        env = fpenv.caller() | {"OPENBLAS_CORETYPE": core}
        done = subprocess.run(cmd, env=env, capture_output=True, text=True)
        assert done.returncode == 1, (core, done.stderr)
        assert "battery 1: the power demand exceeds what it can deliver" in done.stderr, (core, done.stderr)
