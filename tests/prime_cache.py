"""Compile the compiled path's solves once, before the test workers start (``make test``).

Each pytest-xdist worker is its own process; without this, both would compile the same solves
at the same time. Compiling the default scenarios (single and batched) here fills JAX's
persistent compilation cache (``hbrake.fast.CACHE_DIR``), from which the workers then load them.
Run it in the environment the tests run in (XLA's flags are part of the cache key).
"""

from __future__ import annotations

import time

from hbrake import fast
from hbrake.scenarios import SCENARIOS, run


def main() -> None:
    start = time.perf_counter()
    for scenario in SCENARIOS:
        run(scenario, engine="diffrax")
        fast.run_batch(scenario, [None, None])
    print(f"compiled path primed in {time.perf_counter() - start:.0f} s (cache {fast.CACHE_DIR})")


if __name__ == "__main__":
    main()
