"""Replication status of the thesis's claims (hbrake.analysis.thesis.claim_rules)."""

from dataclasses import replace
from pathlib import Path

import pytest

from hbrake.analysis.thesis import (
    CLAIMS,
    ENERGY_RULE,
    STATUSES,
    claims,
    companion_runs,
    negative_slip,
    status,
)
from hbrake.scenarios import SCENARIOS, run

RETURNS = "Regenerative braking returns energy (SOC rises)"
PLUGGING = "Plugging draws energy from the battery (none is regenerated)"
HYBRID_NET = "Hybrid braking still regenerates on net (SOC rises), less than regeneration alone"
SLIP = "Regenerative braking runs at negative slip"


@pytest.fixture(scope="module")
def results():
    """The three scenarios and the claims' companion runs."""
    return companion_runs({s: run(s) for s in SCENARIOS})


@pytest.fixture(scope="module")
def table(results):
    return claims(results)


def _with(results, scenario, **metrics):
    """The runs with some metrics of one scenario replaced (the frames unchanged)."""
    r = results[scenario]
    return {**results, scenario: replace(r, metrics={**r.metrics, **metrics})}


def _status(results, claim):
    return claims(results).set_index("claim").status[claim]


def test_every_claim_has_a_status_evidence_and_rule(table):
    assert len(table) == len(CLAIMS) and table.key.is_unique
    assert set(table.status) <= set(STATUSES)
    assert table.evidence.str.len().min() > 10
    assert table.rule.str.len().min() > 10
    energy = table[table.claim.isin([RETURNS, PLUGGING, HYBRID_NET])]
    assert energy.rule.str.startswith(ENERGY_RULE).all()


def test_default_statuses(table, results):
    st = dict(zip(table.claim, table.status, strict=True))
    # These follow from the physics tests in test_scenarios.py.
    assert st[PLUGGING] == "full"
    assert st["Hybrid braking shortens the stop compared with regeneration alone"] == "full"
    assert st["Hybrid braking reduces the peak battery charge current"] == "full"
    # Net energy decides: at the hard default demand the battery loses energy over the stop,
    # although it is charged for a while.
    E = results["regen"].metrics["energy_to_battery_j"]
    assert results["regen"].metrics["p_batt_peak_charge_w"] < 0.0
    assert st[RETURNS] == ("full" if E > 0.0 else "not reproduced")


def test_a_status_is_partial_only_when_the_parts_split():
    assert status([("a", True)]) == "full" and status([("a", False)]) == "not reproduced"
    assert status([("a", True), ("b", False)]) == status([("a", False), ("b", True)]) == "partial"
    assert status([("a", True), ("b", True)]) == "full"
    assert status([("a", False), ("b", False)]) == "not reproduced"
    with pytest.raises(ValueError):
        status([])


@pytest.mark.parametrize("energy", [-5780.0, -1.0, -1e-6])
def test_net_negative_energy_never_returns_energy(results, energy):
    """However hard the battery is charged at an instant, a net loss is not 'returns energy'."""
    r = _with(results, "regen", energy_to_battery_j=energy, p_batt_peak_charge_w=-5e5)
    assert _status(r, RETURNS) == "not reproduced"
    assert _status(_with(results, "regen", energy_to_battery_j=1.0), RETURNS) == "full"


def test_plugging_that_gains_energy_is_not_reproduced(results):
    assert _status(_with(results, "plug", energy_to_battery_j=10.0), PLUGGING) == "not reproduced"


@pytest.mark.parametrize(
    "e_hybrid, e_regen, expected",
    [
        (1000.0, 2000.0, "full"),  # regenerates on net, less than regeneration alone
        (3000.0, 2000.0, "partial"),  # regenerates on net, but more than regeneration alone
        (-36000.0, -5780.0, "not reproduced"),  # no net regeneration: less of one cannot hold
        (-100.0, 2000.0, "not reproduced"),
    ],
)
def test_hybrid_net_regeneration(results, e_hybrid, e_regen, expected):
    r = _with(_with(results, "hybrid", energy_to_battery_j=e_hybrid), "regen", energy_to_battery_j=e_regen)
    assert _status(r, HYBRID_NET) == expected


def test_negative_slip_states_the_share_it_leaves_out(results, table):
    neg, left_out = negative_slip(results["regen"])
    f, m = results["regen"].frame, results["regen"].metrics
    brk = f[(f.time_s > m["t_brake_s"]) & (f.time_s < m["t_stop_s"])]
    at_rest = (brk.omega_e_main_rad_s.abs() <= 0.01).mean()  # the field at rest: slip undefined
    assert left_out == pytest.approx(at_rest, abs=1e-12) and 0.0 < left_out < 1.0
    evidence = table.set_index("claim").evidence[SLIP]
    assert f"left out: {100 * left_out:.1f} % of the stop" in evidence
    assert f"slip < 0 in {100 * neg:.1f} %" in evidence


def test_every_claim_quotes_the_thesis_verbatim(table):
    """A claim's quote is the thesis's words (fragments joined by " … ")."""
    thesis_txt = Path(__file__).resolve().parents[3] / "shared" / "thesis" / "thesis.txt"
    if not thesis_txt.is_file():
        pytest.skip("the thesis text is not beside the checkout")
    text = " ".join(thesis_txt.read_text(encoding="utf-8").split())
    for c in CLAIMS:
        for fragment in c.quote.split(" … "):
            assert " ".join(fragment.split()) in text, (c.key, fragment)


def test_companion_runs_differ_from_their_scenario_only_by_their_inputs(results):
    from hbrake.analysis.thesis import COMPANIONS, companion_inputs

    for name, (scenario, _) in COMPANIONS.items():
        base = results[scenario].parameters
        extra = {k: v for k, v in companion_inputs(name, base).items() if base.get(k) != v}
        assert extra and {k: results[name].parameters[k] for k in extra} == extra
        assert {k: v for k, v in results[name].parameters.items() if k not in extra} == {
            k: v for k, v in base.items() if k not in extra
        }


@pytest.mark.slow
def test_store_writes_every_stored_sweep_with_its_manifest(tmp_path):
    """``hbrake robustness`` (``robustness.store``) on a tiny budget writes the three Morris, the
    three Sobol' sweeps and the claims table, each with its manifest, into one folder (a
    variable reassigned in its loop once made it write the second into the first's path)."""
    from hbrake.analysis import robustness, sweep

    robustness.store(tmp_path, n=2, contrary_n=1, workers=0, sobol_n=2, engine="scipy", morris_r=2)
    names = [f"{d}_{s}.parquet" for d in ("morris", "sobol") for s in ("plug", "regen", "hybrid")]
    for name in [*names, "claims_plausible.parquet"]:
        path = tmp_path / name
        assert path.is_file() and sweep.manifest_path(path).is_file(), name
    assert sorted(p.name for p in tmp_path.iterdir() if p.is_dir()) == []
