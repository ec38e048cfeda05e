"""Replication status of the thesis's claims (hbrake.thesis.claims)."""

import pytest

from hbrake.scenarios import SCENARIOS, run
from hbrake.thesis import STATUSES, claims


@pytest.fixture(scope="module")
def table():
    return claims({s: run(s) for s in SCENARIOS})


def test_every_claim_has_a_status_and_evidence(table):
    assert len(table) == 8
    assert set(table.status) <= set(STATUSES)
    assert table.evidence.str.len().min() > 10


def test_default_statuses(table):
    status = dict(zip(table.claim, table.status, strict=True))
    # These follow from the physics tests in test_scenarios.py.
    assert status["Plugging draws energy from the battery (none is regenerated)"] == "full"
    assert status["Hybrid braking shortens the stop compared with regeneration alone"] == "full"
    assert status["Hybrid braking reduces the peak battery charge current"] == "full"
    # Net regeneration at the hard default demand is not reproduced with the power coupling.
    assert status["Regenerative braking returns energy (SOC rises)"] != "full"
