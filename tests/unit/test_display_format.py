"""The one formatter (:mod:`hbrake.display`): rounding steps, bounds, resolutions, the ledger."""

from __future__ import annotations

import json
import math

import pytest

from hbrake import display
from hbrake.display import DERIVED, EXACT, Number, Precision, formatted, margin, text, value
from hbrake.scenarios import metrics


def test_significant_digits_and_their_step():
    assert text(-371.32178) == "-371.3" and text(-371.32120) == "-371.3"
    assert text(5.80283, Precision(sig=3)) == "5.80" and text(0.1) == "0.1000" and text(-36266.5) == "-36270"
    assert value(68.27454903951788) == 68.27
    assert DERIVED.step(-371.3) == pytest.approx(0.1) and DERIVED.step(0.02517) == pytest.approx(1e-5)


def test_round_off_is_shown_as_its_bound_and_a_large_value_as_a_value():
    assert metrics.text("ledger_residual", 2.2e-7) == "< 1e-06"
    assert metrics.text("energy_coupling_mismatch_j", 1.4e-10) == "< 1"
    assert metrics.text("energy_coupling_mismatch_j", -1234.5678) == "-1235"


def test_a_resolution_shows_round_off_near_zero_as_zero():
    p = Precision(sig=3, resolution=0.1)
    assert text(2.2e-7, p) == "0.0" and text(4.7451, p) == "4.7" and value(-3e-6, p) == 0.0


def test_exact_values_are_shown_as_given():
    assert text(220.0, EXACT) == "220" and text(0.725, EXACT) == "0.725" and EXACT.step(0.725) == 0.0


def test_call_site_formats_never_show_negative_zero_and_keep_their_sign():
    assert f"{Number(-0.0001):.1f}" == "0.0" and f"{Number(-0.0001):+.1f}" == "+0.0"
    assert f"{Number(-0.3):.1f}" == "-0.3" and f"{Number(12.345):8.2f}" == "   12.35"
    with pytest.raises(ValueError, match="precision"):
        formatted(1.0, "g")


def test_margin_counts_spreads_to_the_nearest_rounding_boundary():
    assert margin(1.23, 0.1, 0.01) == pytest.approx(2.0)  # 1.25 is 0.02 away
    assert margin(1.2499, 0.1, 0.001) == pytest.approx(0.1)
    assert margin(5.0, 0.0, 1.0) == math.inf and margin(1.23, 0.1, 0.0) == math.inf


def test_metric_precision_is_coarser_at_a_looser_tolerance():
    assert metrics.precision("v_batt_min_v").sig == 6
    assert metrics.precision("v_batt_min_v", 1e-6).sig == metrics.LOOSE_SIG


def test_the_ledger_records_raw_value_text_and_step(tmp_path, monkeypatch):
    ledger = tmp_path / "ledger.jsonl"
    monkeypatch.setenv(display.LEDGER_ENV, str(ledger))
    text(-371.32178, DERIVED, "torque")
    formatted(0.123456, ".3f", "share")
    rows = [json.loads(line) for line in ledger.read_text().splitlines()]
    assert [(r["key"], r["raw"], r["shown"]) for r in rows] == [
        ("torque", -371.32178, "-371.3"),
        ("share", 0.123456, "0.123"),
    ]
    assert rows[0]["step"] == pytest.approx(0.1) and rows[1]["step"] == pytest.approx(1e-3)


def test_agreement_is_derived_from_the_tolerance():
    assert display.agreement(1e-8) == pytest.approx(1e-5) and display.agreement(1e-6) == pytest.approx(1e-3)
    assert display.agreement_floor(1e-8) == pytest.approx(1e-7)


@pytest.mark.parametrize(
    ("x", "sig", "shown"),
    [
        (0.0198, 4, "0.01980"),
        (0.011, 4, "0.01100"),
        (0.58, 4, "0.5800"),
        (0.0058, 4, "0.005800"),
        (0.0201, 4, "0.02010"),
        (1.0, 4, "1.000"),
        (123.0, 4, "123.0"),
        (5.8, 3, "5.80"),
        (1000.0, 4, "1000"),
    ],
)
def test_significant_digits_keep_their_trailing_zeros(x, sig, shown):
    """A value shown at ``sig`` significant digits has ``sig`` digits, its trailing zeros too
    (NumPy's format_float_positional dropped them for some values: 0.0198 at 4 read '0.0198')."""
    assert text(x, Precision(sig=sig)) == shown
