"""Li-ion battery (thesis §2.4, eqs 2.51–2.53) and pack scaling (Appendix 3, A3.1–A3.5)."""

import dataclasses
import math
from decimal import Decimal

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad, solve_ivp

from hbrake import ParameterError
from hbrake._validate import DATA_DIR, read_toml
from hbrake.errors import BatteryDomainError
from hbrake.model.battery import (
    BatteryModel,
    BatteryParameters,
    discharge_curve,
    it_from_soc,
    soc,
    thesis_cell,
    thesis_pack_aux,
    thesis_pack_main,
)

CELL = thesis_cell()
MAIN = thesis_pack_main()
AUX = thesis_pack_aux()
ALL = {"cell": CELL, "main": MAIN, "aux": AUX}
PACKS = {"main": MAIN, "aux": AUX}
PRINTED = read_toml(DATA_DIR / "appendix3_printed.toml")
SYMBOLS = ("E_0", "R", "K", "A", "B")

# Appendix 3 values that are printed truncated instead of rounded (see
# test_appendix3_truncated_values): 17.6146… printed 17.614, 9.394155… printed 9.3941.
TRUNCATED = {("aux", "A"), ("aux", "B")}


def _decimals(printed: str) -> int:
    return -Decimal(printed).as_tuple().exponent


def _v_or_violation(model, i, i_star, it):
    """The voltage, or the out-of-range voltage carried by the domain error."""
    try:
        return model.voltage(i, i_star, it)
    except BatteryDomainError as exc:
        assert exc.state == "V"
        return exc.value


# --- parameters and Appendix 3 ------------------------------------------------------


def test_cell_is_section_2_4():
    assert (CELL.V_nom, CELL.Q, CELL.tau) == (3.3, 2.3, 30.0)
    assert (CELL.E_0, CELL.R, CELL.K, CELL.A, CELL.B) == (3.366, 0.01, 0.0076, 0.26422, 26.5487)
    assert CELL.N_series == CELL.N_parallel == 1.0


def test_pack_ratings_and_arrangement():
    assert (MAIN.V_nom, MAIN.Q, AUX.V_nom, AUX.Q) == (460.0, 100.0, 220.0, 6.5)
    assert MAIN.tau == AUX.tau == CELL.tau
    assert MAIN.it_max == MAIN.Q and AUX.it_max == AUX.Q
    # Ratios of decimal inputs: exact to a few ulps.
    assert MAIN.N_series == pytest.approx(460 / 3.3, rel=1e-15)
    assert MAIN.N_parallel == pytest.approx(100 / 2.3, rel=1e-15)
    assert AUX.N_series == pytest.approx(220 / 3.3, rel=1e-15)
    assert AUX.N_parallel == pytest.approx(6.5 / 2.3, rel=1e-15)
    # Appendix 3 treats the arrangement as continuous: none of these is an integer.
    for n in (MAIN.N_series, MAIN.N_parallel, AUX.N_series, AUX.N_parallel):
        assert not float(n).is_integer()


@pytest.mark.parametrize("pack", ["main", "aux"])
@pytest.mark.parametrize("symbol", SYMBOLS)
def test_appendix3_printed_values(pack, symbol):
    """Ours agree with the print to its precision: |ours − printed| ≤ ½ unit of the last digit."""
    printed = PRINTED[pack][symbol]
    ours = getattr(PACKS[pack], symbol)
    half_unit = 0.5 * 10.0 ** -_decimals(printed)
    if (pack, symbol) in TRUNCATED:
        # Documented misprint: off by more than half a unit (rounding would differ).
        assert abs(ours - float(printed)) > half_unit
    else:
        # The factor 1 + 1e-9 only absorbs the binary representation of the decimal bound.
        assert abs(ours - float(printed)) <= half_unit * (1 + 1e-9)


@pytest.mark.parametrize("pack, symbol", sorted(TRUNCATED))
def test_appendix3_truncated_values(pack, symbol):
    """Two auxiliary-pack values are printed truncated (not rounded) from A3.4 and A3.5."""
    printed = PRINTED[pack][symbol]
    d = _decimals(printed)
    ours = getattr(PACKS[pack], symbol)
    assert math.floor(ours * 10**d) / 10**d == pytest.approx(float(printed), abs=1e-12)
    assert round(ours, d) != pytest.approx(float(printed), abs=1e-12)


def test_scaling_formulas_A3():
    c = CELL
    for p in (MAIN, AUX):
        v, q = p.V_nom / c.V_nom, c.Q / p.Q
        # Same arithmetic in another order: a few ulps.
        assert p.E_0 == pytest.approx(c.E_0 * v, rel=1e-14)  # A3.1
        assert p.R == pytest.approx(c.R * v * q, rel=1e-14)  # A3.2
        assert p.K == pytest.approx(c.K * v * q, rel=1e-14)  # A3.3
        assert p.A == pytest.approx(c.A * v, rel=1e-14)  # A3.4
        assert p.B == pytest.approx(c.B * q, rel=1e-14)  # A3.5


@pytest.mark.parametrize("pack", ["main", "aux"])
@pytest.mark.parametrize("soc0", [0.05, 0.5, 0.92, 0.999])
@pytest.mark.parametrize("i, i_star", [(40.0, 25.0), (-30.0, -10.0), (5.0, -2.0), (0.0, 0.0)])
def test_pack_is_series_parallel_of_cells(pack, soc0, i, i_star):
    """Pack voltage = N_s × cell voltage at the per-cell current and charge (both branches)."""
    p = PACKS[pack]
    n_s, n_p = p.N_series, p.N_parallel
    it = it_from_soc(p, soc0)
    v_pack = _v_or_violation(BatteryModel(p), i, i_star, it)
    v_cell = _v_or_violation(BatteryModel(CELL), i / n_p, i_star / n_p, it / n_p)
    # Same terms scaled by exact ratios: round-off only, ~1e-15 relative per operation.
    assert v_pack == pytest.approx(n_s * v_cell, rel=1e-12)


# --- SOC and the current filter -----------------------------------------------------


@pytest.mark.parametrize("pack", ["main", "aux"])
def test_soc_equals_coulomb_counting(pack):
    p = PACKS[pack]
    m = BatteryModel(p)
    Q = p.Q

    def current(t):
        # Charge/discharge in C-rate units: offset 0.3 C, swings of ±2 C and ±0.5 C.
        return Q * (0.3 + 2.0 * math.sin(2 * math.pi * t / 50.0) + 0.5 * math.sin(2 * math.pi * t / 7.0))

    def rhs(t, y):
        return m.derivatives(current(t), y[0])

    it0 = it_from_soc(p, 0.9)
    t_end = 300.0
    t_eval = np.linspace(0.0, t_end, 61)
    sol = solve_ivp(
        rhs,
        (0.0, t_end),
        [current(0.0), it0],
        method="RK45",
        t_eval=t_eval,
        rtol=1e-10,
        atol=1e-12,
        max_step=1.0,
    )  # max_step: resolve the 7-s ripple
    assert sol.success
    soc_model = np.array([soc(p, it) for it in sol.y[1]])
    soc_count = np.array(
        [
            1.0 - (it0 + quad(current, 0.0, t, limit=500, epsabs=1e-11, epsrel=1e-13)[0] / 3600.0) / Q
            for t in t_eval
        ]
    )
    # rtol 1e-10 on it ~ 0.1 Q accumulated over ~1700 steps: an SOC error of order 1e-11
    # (observed 1.0e-11 for both packs); quad adds < 1e-11 A s. 1e-9 keeps a margin of 100
    # and is 3e5 times smaller than the 0.03-point SOC change the thesis reports (§4).
    assert np.max(np.abs(soc_model - soc_count)) < 1e-9
    # The profile really charges and discharges, and the voltage stays in the model's domain.
    assert np.ptp(soc_model) > 0.01
    for k in range(t_eval.size):
        v = m.voltage(current(t_eval[k]), sol.y[0, k], sol.y[1, k])
        assert 0.0 < v < p.V_max


@pytest.mark.parametrize("pack", ["main", "aux"])
def test_filtered_current_is_first_order(pack):
    p = PACKS[pack]
    m = BatteryModel(p)
    i_step = 50.0
    t = np.linspace(0.0, 5 * p.tau, 11)
    sol = solve_ivp(
        lambda t, y: m.derivatives(i_step, y[0]), (0.0, t[-1]), [0.0, 0.0], t_eval=t, rtol=1e-10, atol=1e-12
    )
    # Solver tolerance 1e-10 relative on |i*| <= 50 A: 1e-7 A is a margin of ~20.
    assert np.allclose(sol.y[0], i_step * (1 - np.exp(-t / p.tau)), rtol=0, atol=1e-7)
    assert np.allclose(sol.y[1], i_step * t / 3600.0, rtol=0, atol=1e-9)


def test_soc_round_trip():
    for s in (0.0, 0.25, 0.9989, 1.0):
        # One multiply and one subtract each way: 1e-15 absolute.
        assert soc(MAIN, it_from_soc(MAIN, s)) == pytest.approx(s, abs=1e-15)
    assert soc(MAIN, 0.0) == 1.0 and soc(MAIN, 100.0) == 0.0


# --- voltage: branches, continuity, limits ------------------------------------------


@pytest.mark.parametrize("name", ["cell", "main", "aux"])
@pytest.mark.parametrize("soc0", [0.02, 0.3, 0.9, 0.99])
@pytest.mark.parametrize("i", [-20.0, 0.0, 0.7])
def test_voltage_continuous_at_zero_filtered_current(name, soc0, i):
    p = ALL[name]
    m = BatteryModel(p)
    it = it_from_soc(p, soc0)
    eps = 1e-13
    from_discharge = _v_or_violation(m, i, eps, it)  # eq. 2.52 branch, i* -> 0+
    from_charge = _v_or_violation(m, i, -eps, it)  # eq. 2.51 branch, i* -> 0-
    at_zero = _v_or_violation(m, i, 0.0, it)
    # The branches differ by (K Q/(Q-it) + K Q/(it+0.1Q)) eps, with the bracket < 10 Ω at
    # these states, i.e. < 1e-12 V; plus round-off of sums of size E_0 (~1e-16 E_0).
    # 1e-12 E_0 bounds both.
    assert from_discharge == pytest.approx(from_charge, rel=0, abs=1e-12 * p.E_0)
    assert at_zero == pytest.approx(from_charge, rel=0, abs=1e-12 * p.E_0)


@pytest.mark.parametrize("name", ["cell", "main", "aux"])
def test_charge_branch_finite_at_full_charge_and_at_ten_percent_extracted(name):
    """The printed eq. 2.51 (it − 0.1 Q) is singular at it = 0.1 Q; the corrected form is not."""
    p = ALL[name]
    m = BatteryModel(p)
    i = -0.5 * p.Q  # a 0.5 C charge
    for it in (0.0, 0.1 * p.Q):
        v = m.voltage(i, i, it)
        expected = (
            p.E_0
            - p.R * i
            - p.K * p.Q / (it + 0.1 * p.Q) * i
            - p.K * p.Q / (p.Q - it) * it
            + p.A * math.exp(-p.B * it)
        )
        assert math.isfinite(v)
        # Same expression, different association: a few ulps of E_0.
        assert v == pytest.approx(expected, rel=1e-14)
        assert v > m.voltage(0.0, 0.0, it)  # charging raises the terminal voltage
    # Smooth through it = 0.1 Q: neighbours within 1e-6 Q differ by O(1e-6) of the voltage.
    it = 0.1 * p.Q
    dv = abs(m.voltage(i, i, it * (1 + 1e-6)) - m.voltage(i, i, it * (1 - 1e-6)))
    assert dv < 1e-5 * p.E_0


def test_discharge_branch_at_full_charge():
    m = BatteryModel(CELL)
    i = 2.3  # 1 C
    # it = 0: V = E_0 - R i - K i + A exactly (exp(0) = 1, Q/(Q-0) = 1).
    assert m.voltage(i, i, 0.0) == pytest.approx(3.366 - 0.01 * i - 0.0076 * i + 0.26422, rel=1e-15)


def test_derivatives():
    m = BatteryModel(MAIN)
    assert m.derivatives(100.0, 40.0) == pytest.approx((60.0 / 30.0, 100.0 / 3600.0), rel=1e-15)
    assert all(type(x) is float for x in m.derivatives(100.0, 40.0))
    assert type(m.voltage(10.0, 10.0, 5.0)) is float


currents = st.floats(-500.0, 500.0, allow_nan=False)
socs = st.floats(0.01, 0.999)
batteries = st.sampled_from(sorted(ALL))


@settings(max_examples=300, deadline=None)
@given(name=batteries, i=currents, i_star=currents, s=socs)
def test_voltage_finite_and_in_range_or_domain_error(name, i, i_star, s):
    p = ALL[name]
    it = it_from_soc(p, s)
    try:
        v = BatteryModel(p).voltage(i, i_star, it)
    except BatteryDomainError as exc:
        assert exc.state == "V" and not exc.low <= exc.value <= exc.high
        assert "battery voltage V =" in str(exc) and f"{p.V_max:g}" in str(exc)
        return
    assert math.isfinite(v) and 0.0 <= v <= 2.0 * p.E_0


@settings(max_examples=300, deadline=None)
@given(
    name=batteries, a=st.floats(0.0, 500.0), b=st.floats(0.0, 500.0), s=socs, i_star=st.floats(1e-3, 500.0)
)
def test_discharge_voltage_decreases_with_current(name, a, b, s, i_star):
    p = ALL[name]
    m = BatteryModel(p)
    it = it_from_soc(p, s)
    lo, hi = min(a, b), max(a, b)
    if hi - lo < 1e-6:
        return
    # At a fixed state (i*, it): slope -R.
    assert _v_or_violation(m, lo, i_star, it) > _v_or_violation(m, hi, i_star, it)
    # Settled filter, i* = i > 0: slope -R - K Q/(Q - it).
    if lo > 0.0:
        assert _v_or_violation(m, lo, lo, it) > _v_or_violation(m, hi, hi, it)


@settings(max_examples=300, deadline=None)
@given(name=batteries, i=st.floats(-500.0, -1e-9), s=socs)
def test_charge_voltage_not_below_open_circuit(name, i, s):
    p = ALL[name]
    m = BatteryModel(p)
    it = it_from_soc(p, s)
    v_oc = m.voltage(0.0, 0.0, it)  # in range for SOC >= 0.01 (checked by the call)
    assert _v_or_violation(m, i, i, it) >= v_oc


# --- discharge curve ----------------------------------------------------------------


@pytest.mark.parametrize("name", ["cell", "main", "aux"])
@pytest.mark.parametrize("c_rate", [0.2, 1.0, 5.0])
def test_discharge_curve(name, c_rate):
    p = ALL[name]
    i = c_rate * p.Q
    df = discharge_curve(p, i, n=101)
    assert list(df.columns) == ["capacity_Ah", "voltage_V"] and len(df) == 101
    assert df.capacity_Ah.iloc[0] == 0.0 and df.capacity_Ah.iloc[-1] < p.Q
    assert df.voltage_V.iloc[-1] == 0.0
    assert np.all(np.diff(df.capacity_Ah) > 0) and np.all(np.diff(df.voltage_V) < 0)
    # First point: V = E_0 - (R + K) i + A at it = 0 (exact up to round-off).
    assert df.voltage_V.iloc[0] == pytest.approx(p.E_0 - (p.R + p.K) * i + p.A, rel=1e-14)
    # Every point except the zero end agrees with the model (i* = i), to round-off.
    m = BatteryModel(p)
    for it, v in zip(df.capacity_Ah.iloc[:-1], df.voltage_V.iloc[:-1], strict=True):
        assert v == pytest.approx(m.voltage(i, i, it), rel=1e-13)
    # The last capacity is the root of eq. 2.52: brentq's xtol 1e-12 Ah times the slope
    # K Q (Q + i)/(Q - it)^2 there (< 6e3 V/Ah for these cases) gives < 6e-9 V.
    it = df.capacity_Ah.iloc[-1]
    v_end = p.E_0 - p.R * i - p.K * p.Q / (p.Q - it) * (it + i) + p.A * math.exp(-p.B * it)
    assert abs(v_end) < 1e-8


def test_discharge_curve_uses_most_of_capacity_at_low_rate():
    df = discharge_curve(CELL, 0.2 * CELL.Q)
    # At 0.2 C the Tremblay cell delivers > 99 % of Q before reaching 0 V.
    assert df.capacity_Ah.iloc[-1] > 0.99 * CELL.Q


# --- bad inputs ----------------------------------------------------------------------


def _cell_values(**change):
    return {**{f.name: getattr(CELL, f.name) for f in dataclasses.fields(CELL)}, **change}


@pytest.mark.parametrize(
    "field, value", [("R", -0.01), ("Q", 0.0), ("E_0", float("nan")), ("tau", -1.0), ("B", 0.0), ("K", "x")]
)
def test_bad_parameter_named(field, value):
    with pytest.raises(ParameterError, match=rf"^{field} = "):
        BatteryParameters(**_cell_values(**{field: value}))


@pytest.mark.parametrize(
    "kw, field", [({"V_nom": 0.0, "Q": 1.0}, "V_nom"), ({"V_nom": 10.0, "Q": -1.0}, "Q")]
)
def test_bad_pack_rating_named(kw, field):
    with pytest.raises(ParameterError, match=rf"^{field} = "):
        BatteryParameters.from_cell(CELL, **kw)


@pytest.mark.parametrize("value", [1.2, -0.1, float("nan"), "full"])
def test_soc_out_of_range(value):
    with pytest.raises(ParameterError, match=r"^soc = "):
        it_from_soc(MAIN, value)


def test_missing_key_in_toml(tmp_path):
    path = tmp_path / "cell.toml"
    path.write_text(
        "[values]\nV_nom = 3.3\nQ = 2.3\ntau = 30.0\nE_0 = 3.366\nR = 0.01\nK = 0.0076\nA = 0.26422\n"
    )
    with pytest.raises(ParameterError, match=r"cell\.toml: missing key 'B'"):
        BatteryParameters.from_toml(path)


def test_unknown_key_and_missing_table_in_toml(tmp_path):
    path = tmp_path / "cell.toml"
    path.write_text((DATA_DIR / "cell_li_ion_3v3_2ah3.toml").read_text().replace("B = ", "b = "))
    with pytest.raises(ParameterError, match=r"cell\.toml: unknown key 'b'"):
        BatteryParameters.from_toml(path)
    path.write_text("E_0 = 3.366\n")
    with pytest.raises(ParameterError, match=r"cell\.toml: missing table \[values\]"):
        BatteryParameters.from_toml(path)


@pytest.mark.parametrize("it_frac", [1.0, 1.012, -0.001, float("nan")])
def test_it_outside_domain(it_frac):
    m = BatteryModel(MAIN)
    it = it_frac * MAIN.Q
    with pytest.raises(BatteryDomainError, match=r"^battery it = .* Ah is outside \[0, 100\) Ah \(SOC "):
        m.voltage(0.0, 0.0, it)


def test_it_domain_message():
    with pytest.raises(BatteryDomainError) as exc:
        BatteryModel(MAIN).voltage(10.0, 10.0, 101.2)
    assert str(exc.value) == "battery it = 101.2 Ah is outside [0, 100) Ah (SOC -1.2 %)"
    assert (exc.value.state, exc.value.value, exc.value.high) == ("it", 101.2, 100.0)


def test_voltage_out_of_range_raises():
    m = BatteryModel(CELL)
    with pytest.raises(BatteryDomainError, match=r"^battery voltage V = -.* V is outside \[0, 6\.732\] V"):
        m.voltage(400.0, 400.0, 1.0)  # deep discharge at ~170 C
    with pytest.raises(BatteryDomainError, match=r"outside \[0, 6\.732\] V"):
        m.voltage(-400.0, -400.0, 1.0)  # charging far above 2 E_0


def test_discharge_curve_bad_inputs():
    with pytest.raises(ParameterError, match=r"^current = "):
        discharge_curve(CELL, -1.0)
    with pytest.raises(ParameterError, match=r"^n = "):
        discharge_curve(CELL, 1.0, n=1)
    with pytest.raises(ParameterError, match=r"^current = 1000"):
        discharge_curve(CELL, 1000.0)


# --- current limits from the cell rating (issue 22, point 9) ----------------------------------


@pytest.mark.parametrize("pack", ["main", "aux"])
def test_current_limits_are_cells_in_parallel_times_the_cell_rating(pack):
    from hbrake.model.assumptions import number_value
    from hbrake.model.battery import current_limits

    Q_pack = read_toml(DATA_DIR / "packs.toml")[pack]["Q"]
    Q_cell = read_toml(DATA_DIR / "cell_li_ion_3v3_2ah3.toml")["values"]["Q"]
    n_p = Q_pack / Q_cell
    lim = current_limits(pack)
    assert lim.charge == pytest.approx(n_p * number_value("battery.cell_charge_C") * Q_cell, rel=1e-12)
    assert lim.discharge == pytest.approx(n_p * number_value("battery.cell_discharge_C") * Q_cell, rel=1e-12)
    assert 0 < lim.charge < lim.discharge


def test_current_limits_unknown_pack_refused():
    from hbrake.model.battery import current_limits

    with pytest.raises(ParameterError, match="pack = 'x' is not one of main, aux"):
        current_limits("x")


def test_current_limits_follow_a_changed_packs_file(tmp_path, monkeypatch):
    """The limits are kept per process, keyed by the data files read: a packs file that
    changes (another capacity) gives the new limits, not the ones kept."""
    from hbrake.model import battery

    packs = tmp_path / "packs.toml"
    packs.write_text((DATA_DIR / "packs.toml").read_text())
    monkeypatch.setattr(battery, "PACKS_FILE", packs)
    before = battery.current_limits("main")
    assert battery.current_limits("main") is before  # kept
    packs.write_text(packs.read_text().replace("Q = 100.0", "Q = 50.0"))
    after = battery.current_limits("main")
    assert after.charge == pytest.approx(before.charge / 2, rel=1e-12)
