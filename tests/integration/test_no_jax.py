"""Neither engine imports JAX (removed with the former compiled path, diffrax/Rodas5P): a
reference run and an IDAKLU run in a fresh process leave no ``jax``, ``jaxlib``, ``diffrax``
or ``equinox`` in ``sys.modules``."""

import json
import subprocess
import sys

import pytest

GONE = ("jax", "jaxlib", "diffrax", "equinox", "lineax", "optimistix")
"""Top-level packages no run may import."""
CODE = """
import json, sys
from hbrake.scenarios import run
run({scenario!r}, engine={engine!r})
print(json.dumps(sorted({{m.split('.')[0] for m in sys.modules}})))
"""


@pytest.mark.parametrize("engine, scenario", [("scipy", "plug"), ("idaklu", "hybrid")])
def test_a_run_imports_no_jax(engine, scenario):
    code = CODE.format(scenario=scenario, engine=engine)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    loaded = set(json.loads(done.stdout.splitlines()[-1]))
    assert "hbrake" in loaded and (engine != "idaklu" or "pybammsolvers" in loaded)
    assert not loaded & set(GONE), sorted(loaded & set(GONE))
