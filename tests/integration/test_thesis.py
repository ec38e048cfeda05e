"""Thesis values (data/thesis_values.csv) and the comparison with ours (hbrake.analysis.thesis)."""

import math
import re
import time
from pathlib import Path

import pandas as pd
import pytest

from hbrake import ParameterError
from hbrake.analysis.thesis import (
    COLUMNS,
    FREE_ACCELERATION_METRICS,
    KINDS,
    METRICS,
    READINGS,
    SCENARIOS,
    SUBSTANTIVE,
    THESIS_VALUES_CSV,
    TOLERANCE,
    compare,
    free_acceleration_metrics,
    parse_metric,
    rule,
    substantive,
    thesis_values,
)
from hbrake.model.battery import thesis_pack_main

THESIS_TXT = Path(__file__).resolve().parents[3] / "shared" / "thesis" / "thesis.txt"

# The figures for which the thesis prose states at least one number. Figs 3.14, 3.16,
# 3.17 and 3.18 are described in words only (negative slip, voltage "increases" and stays
# positive, current and power negative), so they have no row.
FIGURES_WITH_VALUES = {
    "2.16",
    "2.17",
    "3.2",
    "3.3",
    "3.4",
    "3.5",
    "3.6",
    "3.13",
    "3.15",
    "3.19",
    "4.2",
    "4.3",
    "4.4",
    "4.5",
    "4.6",
    "4.7",
}


@pytest.fixture(scope="module")
def values():
    return thesis_values()


@pytest.fixture(scope="module")
def free_acc():
    return free_acceleration_metrics()


# --- the data file -------------------------------------------------------------------


def test_csv_loads_with_the_documented_columns(values):
    assert tuple(values.columns) == COLUMNS
    assert len(values) > 0
    assert values["value"].dtype == float
    assert set(values["scenario"]) == set(SCENARIOS)
    assert set(values["reading"]) <= set(READINGS)


def test_ids_unique(values):
    assert values["id"].is_unique


def test_every_metric_named_is_documented(values):
    for expr in values["metric"]:
        if expr:
            for name in re.findall(r"[A-Za-z_]\w*", expr):
                assert name in METRICS, (expr, name)


def test_figures_covered(values):
    assert set(values["figure"]) == FIGURES_WITH_VALUES


def test_sections_match_scenarios(values):
    sec = {"free_acceleration": {"2.3.2"}, "plug": {"3.2.2"}, "regen": {"3.3.3", "4.3"}, "hybrid": {"4.3"}}
    for _, r in values.iterrows():
        assert r["section"] in sec[r["scenario"]], r["id"]


def test_headline_values_present(values):
    v = values.set_index("id")["value"]
    assert v["fa_omega_rmf"] == 377 and v["fa_t_rated_speed"] == 0.5
    assert v["plug_t_brake"] == 0.1 and v["plug_t_stop"] == 0.34
    assert v["plug_torque_peak"] == -500 and v["plug_i_peak"] == 200
    assert v["plug_i_rated_ratio"] == 16
    assert v["regen_torque_peak"] == -380 and v["hyb_torque_peak"] == -550
    assert v["hyb_t_stop"] == 5 and v["hyb_v_batt_max"] == 518
    assert v["regen_i_peak_4_5"] == -135 and v["hyb_i_peak"] == -60


def test_change_rows_are_the_difference_of_the_stated_values(values):
    v = values.set_index("id")["value"]
    # Values printed to 0.01: differences exact to round-off.
    assert v["plug_soc_change"] == pytest.approx(v["plug_soc_end"] - v["plug_soc_start"], abs=1e-9)
    assert v["plug_v_batt_drop"] == pytest.approx(
        v["plug_v_batt_plugging"] - v["plug_v_batt_before"], abs=1e-9
    )
    # the rise to 518 V is read from the main pack's rated voltage (packs.toml, App. 3)
    assert v["hyb_v_batt_rise"] == pytest.approx(v["hyb_v_batt_max"] - thesis_pack_main().V_nom, abs=1e-9)
    assert v["regen_soc_change"] == pytest.approx(v["regen_soc_end"] - v["regen_soc_start"], abs=1e-9)
    assert v["hyb_soc_change"] == pytest.approx(v["hyb_soc_end"] - v["hyb_soc_start"], abs=1e-9)
    assert v["plug_braking_duration"] == pytest.approx(v["plug_t_stop"] - v["plug_t_brake"], abs=1e-9)
    assert v["hyb_braking_duration"] == pytest.approx(v["hyb_t_stop"] - v["hyb_t_brake"], abs=1e-9)


@pytest.mark.skipif(not THESIS_TXT.exists(), reason="thesis text not available")
def test_quotes_are_verbatim(values):
    text = re.sub(r"\s+", " ", THESIS_TXT.read_text(encoding="utf-8"))
    for _, r in values.iterrows():
        for frag in r["quote"].split(" … "):
            assert re.sub(r"\s+", " ", frag) in text, (r["id"], frag)


# --- malformed files -------------------------------------------------------------------


def _write(tmp_path, df):
    p = tmp_path / "bad.csv"
    df.to_csv(p, index=False)
    return p


def _raw():
    return pd.read_csv(THESIS_VALUES_CSV, dtype=str, keep_default_na=False)


def test_missing_file(tmp_path):
    with pytest.raises(ParameterError, match="nope.csv: file not found"):
        thesis_values(tmp_path / "nope.csv")


def test_missing_column_named(tmp_path):
    p = _write(tmp_path, _raw().drop(columns="reading"))
    with pytest.raises(ParameterError, match=r"bad\.csv: missing column 'reading'"):
        thesis_values(p)


@pytest.mark.parametrize(
    "column, bad, pattern",
    [
        ("value", "abc", "column 'value'"),
        ("value", "", "column 'value': empty"),
        ("reading", "peakish", "column 'reading'"),
        ("scenario", "coast", "column 'scenario'"),
        ("metric", "no_such_metric", "column 'metric'"),
        ("metric", "soc_end_pct * soc_start_pct", "column 'metric'"),
        ("tolerance", "2", "column 'tolerance'"),
        ("quote", "", "column 'quote': empty"),
        ("kind", "fragile", "column 'kind'"),
        ("kind", "", "column 'kind': empty"),
        ("kind_reason", "", "column 'kind_reason': empty"),
    ],
)
def test_bad_cell_named(tmp_path, column, bad, pattern):
    df = _raw()
    df.loc[3, column] = bad
    p = _write(tmp_path, df)
    with pytest.raises(ParameterError, match=rf"bad\.csv: row 5 \(id '{df.loc[3, 'id']}'\), {pattern}"):
        thesis_values(p)


def test_duplicate_id_named(tmp_path):
    df = _raw()
    df.loc[5, "id"] = df.loc[4, "id"]
    with pytest.raises(ParameterError, match=rf"column 'id': duplicate id '{df.loc[4, 'id']}'"):
        thesis_values(_write(tmp_path, df))


def _grouped(df, group, ids):
    df.loc[df.id.isin(ids), "group"] = group
    return df


@pytest.mark.parametrize(
    "edit, row_id, rule",
    [
        (
            lambda df: _grouped(df, "Plug Stop", ["plug_t_stop", "plug_t_v_restore"]),
            "plug_t_stop",
            "'Plug Stop' is not a lower-case name",
        ),
        (
            lambda df: _grouped(df, "lonely", ["plug_t_stop"]),
            "plug_t_stop",
            "'lonely' has one row: leave it empty",
        ),
        (
            lambda df: _grouped(df, "mixed", ["plug_t_stop", "hyb_t_stop"]),
            "hyb_t_stop",
            "'mixed' joins scenario 'hybrid' to 'plug_t_stop''s 'plug': a group has one scenario",
        ),
        (
            lambda df: _grouped(df, "kinds", ["plug_t_brake", "plug_t_stop"]),
            "plug_t_stop",
            "'kinds' joins kind 'substantive' to 'plug_t_brake''s 'simulation input': a group has one kind",
        ),
        (
            lambda df: _grouped(df, "hyb_i_peak", ["plug_t_stop", "plug_t_v_restore"]),
            "plug_t_stop",
            "'hyb_i_peak' is the id of a row outside the group",
        ),
    ],
)
def test_bad_group_named(tmp_path, edit, row_id, rule):
    df = edit(_raw())
    n = int(df.index[df.id == row_id][0]) + 2
    with pytest.raises(ParameterError) as exc:
        thesis_values(_write(tmp_path, df))
    msg = str(exc.value)
    assert "\n" not in msg
    assert (
        msg.startswith(f"{tmp_path / 'bad.csv'}: row {n} (id {row_id!r}), column 'group': ") and rule in msg
    )


def test_groups_are_one_value(values):
    """The groups of issue 22: the same instant, or one less an input, count once."""
    g = values[values.group != ""].groupby("group")
    members = {k: set(v.id) for k, v in g}
    assert {"plug_t_stop", "plug_t_v_restore", "plug_braking_duration"} <= members["plug_stop"]
    assert {"hyb_t_stop", "hyb_braking_duration"} <= members["hyb_stop"]
    assert members["regen_torque_peak"] == {"regen_torque_peak", "regen_torque_peak_4_3"}


# --- kinds and rules ------------------------------------------------------------------

RISE_OR_DIP = re.compile(r"\b(?:increase[sd]?|rises?|dips?|dropped|drops?|falls?)\b", re.I)


def test_every_row_has_a_kind_and_a_reason(values):
    assert set(values["kind"]) == set(KINDS)
    assert (values["kind_reason"].str.len() > 10).all()
    # the brake command times are inputs of the scenarios, not results
    k = values.set_index("id")["kind"]
    assert {k[i] for i in ("plug_t_brake", "regen_t_brake", "hyb_t_brake")} == {"simulation input"}
    assert k["fa_torque_at_sync"] == k["fa_speed_at_zero_torque"] == "model identity"


def test_rises_and_dips_are_compared_as_changes(values):
    """A value the thesis words as a rise or a dip is compared as a change, never as a level."""
    worded = values[values["quote"].str.contains(RISE_OR_DIP) & (values["reading"] != "crossing_time")]
    assert {"plug_v_batt_drop", "hyb_v_batt_rise", "plug_v_batt_plugging", "hyb_v_batt_max"} <= set(worded.id)
    for _, r in worded.iterrows():
        assert r["metric"] == "" or r["reading"] == "change", r["id"]


def test_a_level_within_its_band_is_no_rise(values):
    # 502.2 V is within 5 % of 518 V, but a rise of 1.2 V is not the 58 V the thesis implies
    m = {"v_batt_before_brake_v": 501.0, "v_batt_max_braking_v": 502.2}
    r = _one(values, "hyb_v_batt_rise", {"hybrid": m})
    assert r["ours"] == pytest.approx(1.2) and r["verdict"] == "not reproduced"
    assert _one(values, "hyb_v_batt_max", {"hybrid": m})["verdict"] == "not compared"
    r = _one(values, "hyb_v_batt_rise", {"hybrid": {**m, "v_batt_max_braking_v": 501.0 + 57.0}})
    assert r["verdict"] == "reproduced"
    r = _one(
        values, "plug_v_batt_drop", {"plug": {"v_batt_before_brake_v": 229.7, "v_batt_min_braking_v": 211.0}}
    )
    assert r["ours"] == pytest.approx(-18.7) and r["verdict"] == "reproduced"


def test_rule_states_the_verdict_rule(values):
    c = compare({}, values).set_index("id")
    assert c.loc["regen_torque_peak", "rule"].startswith("|ours/thesis - 1| <= 5 %")
    assert c.loc["plug_torque_peak", "rule"].startswith("|ours/thesis - 1| <= 10 %")
    assert c.loc["regen_soc_change", "rule"].startswith(
        "change soc_end_pct - soc_start_pct: |ours/thesis - 1| <= 17 %"
    )
    assert c.loc["regen_braking_duration_lb", "rule"].startswith("ours > thesis")
    assert c.loc["fa_torque_at_sync", "rule"] == "|ours| <= 0.1 N m"
    assert (
        c.loc["plug_soc_start", "rule"] == "not compared (the row's note in data/thesis_values.csv says why)"
    )
    assert (
        rule("peak", -380.0, 0.05, "N m", "x") == "|ours/thesis - 1| <= 5 %, qualitative if ratio in [0.5, 2]"
    )
    assert (c["kind"] == values.set_index("id")["kind"]).all()
    assert list(substantive(c.reset_index()).id) == list(values.id[values.kind == SUBSTANTIVE])


def test_parse_metric():
    assert parse_metric("t_stop_s") == ("t_stop_s",)
    assert parse_metric(" soc_end_pct - soc_start_pct ") == ("soc_end_pct", "-", "soc_start_pct")
    with pytest.raises(ParameterError, match="unknown"):
        parse_metric("soc_end_pct - nope")


# --- verdict logic on synthetic metrics ----------------------------------------------


def _one(values, row_id, metrics_by_scenario):
    c = compare(metrics_by_scenario, values)
    return c.set_index("id").loc[row_id]


def test_within_tolerance_is_reproduced(values):
    r = _one(values, "regen_torque_peak", {"regen": {"torque_peak_braking_nm": -380 * 1.04}})
    assert r["verdict"] == "reproduced" and r["ratio"] == pytest.approx(1.04)
    assert r["tolerance"] == TOLERANCE["peak"]


def test_outside_tolerance_within_factor_two_is_qualitative(values):
    r = _one(values, "regen_torque_peak", {"regen": {"torque_peak_braking_nm": -380 * 1.3}})
    assert r["verdict"] == "qualitative"


def test_sign_flip_is_not_reproduced(values):
    r = _one(values, "regen_torque_peak", {"regen": {"torque_peak_braking_nm": 380.0}})
    assert r["verdict"] == "not reproduced" and r["ratio"] == pytest.approx(-1.0)


def test_beyond_factor_two_is_not_reproduced(values):
    r = _one(values, "hyb_torque_peak", {"hybrid": {"torque_peak_braking_nm": -550 * 2.5}})
    assert r["verdict"] == "not reproduced"


def test_missing_metric_is_not_compared(values):
    c = compare({}, values)
    assert (c["verdict"] == "not compared").all()
    assert c["ours"].isna().all() and c["ratio"].isna().all()
    r = _one(values, "plug_t_stop", {"plug": {"t_stop_s": math.nan}})
    assert r["verdict"] == "not compared"


def test_row_without_metric_is_not_compared(values):
    r = _one(values, "plug_soc_start", {"plug": {"soc_start_pct": 98.99}})
    assert r["verdict"] == "not compared" and math.isnan(r["ratio"])


def test_change_rows_use_the_difference(values):
    m = {"soc_start_pct": 99.89, "soc_end_pct": 99.95}
    r = _one(values, "regen_soc_change", {"regen": m})
    assert r["ours"] == pytest.approx(0.06, abs=1e-9) and r["verdict"] == "reproduced"
    # Printed to 0.01 %: a change of 0.05 instead of 0.06 is within the row's 17 %.
    r = _one(values, "regen_soc_change", {"regen": {**m, "soc_end_pct": 99.94}})
    assert r["verdict"] == "reproduced"
    # A fall instead of a rise is a sign flip.
    r = _one(values, "regen_soc_change", {"regen": {**m, "soc_end_pct": 99.85}})
    assert r["verdict"] == "not reproduced"


def test_lower_bound(values):
    assert (
        _one(values, "regen_braking_duration_lb", {"regen": {"braking_duration_s": 3.4}})["verdict"]
        == "reproduced"
    )
    assert (
        _one(values, "regen_braking_duration_lb", {"regen": {"braking_duration_s": 2.5}})["verdict"]
        == "qualitative"
    )
    assert (
        _one(values, "regen_braking_duration_lb", {"regen": {"braking_duration_s": 1.0}})["verdict"]
        == "not reproduced"
    )


def test_zero_thesis_value_uses_absolute_tolerance(values):
    r = _one(values, "fa_torque_at_sync", {"free_acceleration": {"torque_at_sync_nm": 0.05}})
    assert r["verdict"] == "reproduced" and math.isnan(r["ratio"])
    r = _one(values, "fa_torque_at_sync", {"free_acceleration": {"torque_at_sync_nm": 3.0}})
    assert r["verdict"] == "not reproduced"


def test_approximate_rows_use_the_wider_band(values):
    r = _one(values, "plug_torque_peak", {"plug": {"torque_peak_braking_nm": -500 * 1.08}})
    assert r["tolerance"] == TOLERANCE["approximate"] and r["verdict"] == "reproduced"


# --- free acceleration (§2.3.2, Figs 2.16-2.17) ---------------------------------------


def test_free_acceleration_metrics(free_acc):
    assert set(free_acc) == set(FREE_ACCELERATION_METRICS)
    # 2π·60 = 376.99 rad/s, the thesis's "377".
    assert free_acc["omega_rmf_rad_s"] == pytest.approx(377.0, abs=0.1)
    # No load, no friction: the rotor settles at synchronism and the torque decays to
    # the integration error (rtol = atol = 1e-9 on states of order 100 V): 1e-3 N m is
    # 1e-4 of the machine's base torque.
    assert free_acc["omega_r_final_rad_s"] == pytest.approx(free_acc["omega_rmf_rad_s"], abs=1e-3)
    assert abs(free_acc["torque_at_sync_nm"]) < 1e-3
    assert 0.0 < free_acc["t_rated_speed_s"] < 1.0


def test_model_identities_hold_at_another_voltage(values):
    """The model-identity rows hold whatever the input: here at 150 V instead of 220 V."""
    c = compare({"free_acceleration": free_acceleration_metrics(v_qs=150.0)}, values)
    ident = c[c.kind == "model identity"]
    assert len(ident) >= 2 and (ident.verdict == "reproduced").all()


def test_free_acceleration_against_thesis(values, free_acc):
    c = compare({"free_acceleration": free_acc}, values).set_index("id")
    assert c.loc["fa_omega_rmf", "verdict"] == "reproduced"
    assert c.loc["fa_torque_at_sync", "verdict"] == "reproduced"
    assert c.loc["fa_speed_at_zero_torque", "verdict"] == "reproduced"
    # Ours reaches 99 % of 377 rad/s well before the thesis's 0.5 s with J from the
    # register (0.089 kg m^2) and 220 V on the q axis: recorded as it comes out.
    assert c.loc["fa_t_rated_speed", "verdict"] in ("reproduced", "qualitative")


def test_free_acceleration_is_fast():
    free_acceleration_metrics()  # warm imports
    t0 = time.perf_counter()
    free_acceleration_metrics()
    # Measured ~0.03 s; 1 s is the budget the book relies on.
    assert time.perf_counter() - t0 < 1.0
