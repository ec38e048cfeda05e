"""Tampered copies of every kind of data file (issue 8, point 2).

Each failure reading ``data/*.toml`` is a :class:`DataFileError` (a ``ParameterError``, exit 2
from the CLI) with a one-line message that names the file, the key, the value and the rule.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from hbrake._validate import DATA_DIR, number, show
from hbrake.errors import DataFileError, ParameterError
from hbrake.model import assumptions, battery, machine, vehicle
from hbrake.model.battery import BatteryParameters
from hbrake.model.machine import InductionMachineParameters
from hbrake.model.vehicle import VehicleParameters

# file name -> loader(path)
LOADERS = {
    "table_ii_50hp.toml": lambda p: InductionMachineParameters.from_toml(p, J=1.662),
    "krause_50hp.toml": lambda p: InductionMachineParameters.from_toml(p, J=1.662),
    "table_iii_3hp.toml": lambda p: InductionMachineParameters.from_toml(p, J=0.089),
    "cell_li_ion_3v3_2ah3.toml": BatteryParameters.from_toml,
    "table_i_vehicle.toml": VehicleParameters.from_toml,
    "packs.toml": lambda p: (battery._pack_rating("main", p), battery._pack_rating("aux", p)),
    "assumptions.toml": lambda p: assumptions.load_entries(p, "assumption"),
    "scenario_thesis.toml": lambda p: assumptions.load_entries(p, "thesis"),
}
TABLES = ("table_ii_50hp.toml", "table_iii_3hp.toml", "cell_li_ion_3v3_2ah3.toml", "table_i_vehicle.toml")


def _copy(tmp_path: Path, name: str) -> Path:
    path = tmp_path / name
    shutil.copy(DATA_DIR / name, path)
    return path


def _set(path: Path, key: str, new: str | None, section: str | None = None) -> None:
    """Replace the line ``key = ...`` (in ``[section]`` if given) by ``key = new``; None deletes it."""
    text = path.read_text()
    start = 0
    if section is not None:
        start = text.index(f"[{section}]\n")
    m = re.compile(rf"^{re.escape(key)} = [^\n]*\n", re.M).search(text, start)
    assert m, (path, key)
    line = "" if new is None else f"{key} = {new}\n"
    path.write_text(text[: m.start()] + line + text[m.end() :])


def _error(path: Path, name: str | None = None) -> str:
    with pytest.raises(DataFileError) as exc:
        LOADERS[name or path.name](path)
    msg = str(exc.value)
    assert isinstance(exc.value, ParameterError)
    assert "\n" not in msg
    assert msg.startswith(str(path)), msg
    return msg


@pytest.mark.parametrize("name", list(LOADERS))
def test_shipped_files_load(name):
    LOADERS[name](DATA_DIR / name)


# --- the parameter tables: machines, cell, vehicle -------------------------------------

FIRST_KEY = {
    "table_ii_50hp.toml": "R_s",
    "table_iii_3hp.toml": "X_m",
    "cell_li_ion_3v3_2ah3.toml": "Q",
    "table_i_vehicle.toml": "m_v",
}


@pytest.mark.parametrize("name", TABLES)
@pytest.mark.parametrize(
    "new, rule",
    [
        ('"0.5"', "= '0.5' is not a number (a string)"),  # a numeric string is refused, not coerced
        ('"abc"', "= 'abc' is not a number (a string)"),
        ("inf", "= inf is out of range: allowed (0, inf)"),
        ("nan", "= nan is out of range: allowed (0, inf)"),
        ("-1.0", "= -1.0 is out of range: allowed (0, inf)"),
        ("0.0", "= 0.0 is out of range: allowed (0, inf)"),
        ("[1.0]", "= [1.0] is not a number (a list)"),
        ("true", "= True is not a number (a bool)"),
    ],
)
def test_table_bad_value_named(tmp_path, name, new, rule):
    path = _copy(tmp_path, name)
    key = FIRST_KEY[name]
    _set(path, key, new)
    msg = _error(path)
    assert f"{path}: {key} {rule}" in msg


@pytest.mark.parametrize("name", TABLES)
def test_table_missing_misspelt_and_stray_keys(tmp_path, name):
    path = _copy(tmp_path, name)
    key = FIRST_KEY[name]
    original = path.read_text()
    _set(path, key, None)
    assert _error(path) == f"{path}: missing key {key!r}"
    path.write_text(original.replace(f"\n{key} = ", f"\n{key.lower()}x = "))
    assert _error(path).startswith(f"{path}: unknown key {key.lower() + 'x'!r} (allowed: ")
    path.write_text("stray = 1.0\n" + original)
    assert _error(path).startswith(f"{path}: unknown top-level key 'stray'")
    path.write_text(original.replace("source = ", "source = 3 #"))
    assert _error(path) == f"{path}: source = 3 is not a string (a int)"
    path.write_text(original.replace("[values]", "[valuez]"))
    assert _error(path) == f"{path}: missing table [values]"


@pytest.mark.parametrize(
    "name, key, new, rule",
    [
        (
            "table_ii_50hp.toml",
            "P",
            '"4"',
            "P = '4' is not a number (a string): allowed even integers in [2, 1000]",
        ),
        ("table_ii_50hp.toml", "P", "3", "P = 3 is out of range: allowed even integers in [2, 1000]"),
        ("table_ii_50hp.toml", "P", "4.5", "P = 4.5 is out of range"),
        ("table_iii_3hp.toml", "P", "inf", "P = inf is out of range"),
        ("table_iii_3hp.toml", "X_m", "inf", "X_m = inf is out of range: allowed (0, inf) Ω"),
        ("table_i_vehicle.toml", "eta_dr", "1.5", "eta_dr = 1.5 is out of range: allowed (0, 1]"),
        ("table_i_vehicle.toml", "s_x", "1.0", "s_x = 1.0 is out of range: allowed [0, 1)"),
        ("table_i_vehicle.toml", "C_d", "-0.3", "C_d = -0.3 is out of range: allowed [0, inf)"),
        ("cell_li_ion_3v3_2ah3.toml", "Q", "inf", "Q = inf is out of range: allowed (0, inf) Ah"),
    ],
)
def test_table_out_of_range_named(tmp_path, name, key, new, rule):
    path = _copy(tmp_path, name)
    _set(path, key, new)
    assert _error(path).startswith(f"{path}: {rule}")


# --- packs -------------------------------------------------------------------------


@pytest.mark.parametrize(
    "key, new, rule",
    [
        ("V_nom", "1e6", "V_nom = 1000000.0 is out of range: allowed (0, 1500] V"),
        ("V_nom", '"460"', "V_nom = '460' is not a number (a string)"),
        ("V_nom", "nan", "V_nom = nan is out of range"),
        ("Q", "inf", "Q = inf is out of range: allowed (0, 1000] Ah"),
        ("Q", "-100.0", "Q = -100.0 is out of range"),
    ],
)
def test_packs_bad_value_named(tmp_path, key, new, rule):
    path = _copy(tmp_path, "packs.toml")
    _set(path, key, new, section="main")
    assert _error(path).startswith(f"{path}: [main] {rule}")


def test_packs_missing_misspelt_and_stray(tmp_path):
    path = _copy(tmp_path, "packs.toml")
    original = path.read_text()
    _set(path, "Q", None, section="aux")
    assert _error(path) == f"{path}: [aux] missing key 'Q'"
    path.write_text(original.replace("V_nom = 460.0", "Vnom = 460.0"))
    assert _error(path) == f"{path}: [main] unknown key 'Vnom' (allowed: V_nom, Q)"
    path.write_text("stray = 1\n" + original)
    assert _error(path).startswith(f"{path}: unknown top-level key 'stray'")
    path.write_text(original.replace("[aux]", "[auxx]"))
    assert _error(path).startswith(f"{path}: unknown top-level key 'auxx'")


# --- the register and the thesis inputs -----------------------------------------------

REG = "assumptions.toml"


@pytest.mark.parametrize(
    "entry, key, new, rule",
    [
        ("machine_main.J", "value", '"1.662"', "value = '1.662' is not a number (a string)"),
        ("machine_main.J", "value", "inf", "value = inf is out of range: allowed [0.8, 2.5] kg m^2"),
        ("machine_main.J", "value", "nan", "value = nan is out of range"),
        ("machine_main.J", "value", "-1.0", "value = -1.0 is out of range: allowed [0.8, 2.5] kg m^2"),
        ("machine_main.J", "value", "3.0", "value = 3.0 is out of range: allowed [0.8, 2.5] kg m^2"),
        ("machine_main.J", "low", '"abc"', "low = 'abc' is not a number (a string)"),
        ("machine_main.J", "high", "inf", "high = inf is out of range"),
        ("machine_main.J", "low", "3.0", "low = 3 > high = 2.5: the range must have low <= high"),
        ("machine_main.J", "unit", "1", "unit = 1 is not a string (a int)"),
        (
            "plug.coupling",
            "choices",
            '"power"',
            'choices = \'power\' is not a list of strings (write choices = ["a", "b"])',
        ),
        ("plug.coupling", "choices", "[]", "choices = [] is not a list of strings"),
        ("plug.coupling", "choices", "[1, 2]", "choices = (1, 2) is not a list of strings"),
        ("plug.coupling", "value", '"watts"', "value = 'watts' is not one of the choices power, thesis"),
    ],
)
def test_register_bad_field_named(tmp_path, entry, key, new, rule):
    path = _copy(tmp_path, REG)
    _set(path, key, new, section=entry)
    assert _error(path).startswith(f"{path}: [{entry}] {rule}")


def test_register_structure_errors(tmp_path):
    path = _copy(tmp_path, REG)
    original = path.read_text()
    _set(path, "reason", None, section="foc.f_1")
    assert _error(path) == f"{path}: [foc.f_1] missing key 'reason'"
    path.write_text(original)
    _set(path, "high", None, section="foc.f_1")
    assert _error(path) == f"{path}: [foc.f_1] missing key 'high'"
    path.write_text(original.replace("[foc.f_1]\nvalue", "[foc.f_1]\nvalu = 1.0\nvalue"))
    assert _error(path).startswith(f"{path}: [foc.f_1] unknown key 'valu' (allowed: ")
    path.write_text("stray = 1\n" + original)
    assert _error(path).startswith(f"{path}: top-level key 'stray' = 1 is not a table")
    path.write_text(original.replace("[plug.t_end]\n", "[plug]\nt_end2 = 3\n[plug.t_end]\n"))
    assert _error(path).startswith(f"{path}: [plug.t_end2] = 3 is not a table")
    path.write_text(original.replace("[foc.f_1]", "[foc.f_2]"))
    assert _error(path).startswith(f"{path}: missing entry [foc.f_1]")


def test_register_deleted_entry_named(tmp_path):
    path = _copy(tmp_path, REG)
    text = path.read_text()
    start = text.index("[foc.speed_bandwidth]")
    end = text.index("\n[", start + 1)
    path.write_text(text[:start] + text[end + 1 :])
    assert _error(path).startswith(f"{path}: missing entry [foc.speed_bandwidth]")


def test_register_unknown_entry_named(tmp_path):
    path = _copy(tmp_path, REG)
    extra = '\n[foc.new_knob]\nvalue = 1.0\nunit = "-"\nlow = 0.0\nhigh = 2.0\nsource = "x"\nreason = "y"\n'
    path.write_text(path.read_text() + extra)
    assert _error(path).startswith(f"{path}: unknown entry [foc.new_knob] (misspelt?")


@pytest.mark.parametrize(
    "entry, key, new, rule",
    [
        ("plug.t_brake", "value", '"0.1"', "value = '0.1' is not a number (a string)"),
        ("plug.soc0", "value", "101.0", "value = 101.0 is out of range: allowed [1, 100] %"),
        ("hybrid.R_ext", "value", '"8"', "value = '8' is not a number (a string)"),
        ("foc.T_max", "low", "1e9", "low = 1e+09 > high"),
    ],
)
def test_thesis_inputs_bad_field_named(tmp_path, entry, key, new, rule):
    path = _copy(tmp_path, "scenario_thesis.toml")
    _set(path, key, new, section=entry)
    assert _error(path).startswith(f"{path}: [{entry}] {rule}")


# --- every file: truncated, invalid TOML, missing, not UTF-8 ----------------------------


@pytest.mark.parametrize("name", list(LOADERS))
@pytest.mark.parametrize("fraction", [0.0, 0.3, 0.55, 0.8])
def test_truncated_file_named(tmp_path, name, fraction):
    path = tmp_path / name
    data = (DATA_DIR / name).read_bytes()
    path.write_bytes(data[: int(len(data) * fraction)])
    _error(path)


@pytest.mark.parametrize("name", list(LOADERS))
def test_truncated_inside_the_last_value_named(tmp_path, name):
    """Cut right after the ``=`` of the file's last assignment (a write that stopped)."""
    path = tmp_path / name
    data = (DATA_DIR / name).read_text()
    cut = data.rindex(" = ") + 3
    path.write_text(data[:cut])
    assert _error(path).startswith(f"{path}: invalid TOML: ")
    # A cut inside a number's digits can leave valid TOML with a different value; the
    # range and type checks catch what they can, and a cut in a trailing comment is harmless.


@pytest.mark.parametrize("name", list(LOADERS))
def test_invalid_toml_named(tmp_path, name):
    path = _copy(tmp_path, name)
    path.write_text(path.read_text() + "\nthis is = = not toml\n")
    assert _error(path).startswith(f"{path}: invalid TOML: ")
    path.write_bytes(b"\xff\xfe" + path.read_bytes())
    assert _error(path).startswith(f"{path}: invalid TOML")
    path.unlink()
    assert _error(path) == f"{path}: file not found"
    path.mkdir()
    assert _error(path).startswith(f"{path}: cannot read: ")


# --- the shipped loaders follow DATA_DIR / the module's file constants -------------------


def test_thesis_loaders_name_the_tampered_file(tmp_path, monkeypatch):
    for name in ("table_ii_50hp.toml", "table_iii_3hp.toml", "table_i_vehicle.toml"):
        _copy(tmp_path, name)
    _set(tmp_path / "table_ii_50hp.toml", "R_r", '"0.413"')
    monkeypatch.setattr(machine, "DATA_DIR", tmp_path)
    monkeypatch.setattr(vehicle, "DATA_DIR", tmp_path)
    with pytest.raises(DataFileError, match=r"table_ii_50hp\.toml: R_r = '0\.413' is not a number"):
        machine.thesis_table_ii()
    machine.thesis_table_iii()
    _set(tmp_path / "table_i_vehicle.toml", "g_dr", "inf")
    with pytest.raises(DataFileError, match=r"table_i_vehicle\.toml: g_dr = inf is out of range"):
        vehicle.thesis_table_i()

    cell, packs = _copy(tmp_path, "cell_li_ion_3v3_2ah3.toml"), _copy(tmp_path, "packs.toml")
    monkeypatch.setattr(battery, "CELL_FILE", cell)
    monkeypatch.setattr(battery, "PACKS_FILE", packs)
    _set(packs, "V_nom", "1e6", section="aux")
    with pytest.raises(DataFileError, match=r"packs\.toml: \[aux\] V_nom = 1000000\.0 is out of range"):
        battery.thesis_pack_aux()
    battery.thesis_pack_main()


def test_register_cache_follows_the_file(tmp_path, monkeypatch):
    path = _copy(tmp_path, REG)
    _set(path, "value", '"power"', section="foc.f_1")
    monkeypatch.setattr(assumptions, "REGISTER", path)
    assumptions.register.cache_clear()
    try:
        with pytest.raises(DataFileError, match=r"\[foc\.f_1\] value = 'power' is not a number"):
            assumptions.value("foc.f_1")
    finally:
        monkeypatch.undo()
        assumptions.register.cache_clear()
    assert assumptions.value("foc.f_1") == 10000.0


# --- Krause's 50-hp machine (issue 22, point 8) --------------------------------------------


def test_krause_50hp_loads_and_its_base_values_follow_from_its_rating():
    """T_B and I_B are transcribed by one source only: they must follow from the rating that
    two sources give (50 hp, 460 V, 4 poles, 60 Hz): T_B = P_B/omega_bm, I_B = P_B/(3 V_ph,rms)."""
    import math

    k = InductionMachineParameters.from_toml(DATA_DIR / "krause_50hp.toml", J=1.662)
    P_B = 50 * 746.0
    assert k.T_b == pytest.approx(P_B / k.omega_sync_mech, rel=5e-3)
    assert k.I_b == pytest.approx(P_B / (3 * k.V_ll_rms / math.sqrt(3)), rel=5e-3)


def test_krause_50hp_is_a_different_machine_of_the_same_rating():
    t2 = machine.main_machine("table_ii")
    k = machine.main_machine("krause_50hp")
    assert (k.V_ll_rms, k.P, k.f_b, k.T_b, k.I_b, k.J) == (t2.V_ll_rms, t2.P, t2.f_b, t2.T_b, t2.I_b, t2.J)
    assert k.R_s != t2.R_s and k.X_m != t2.X_m
    assert machine.thesis_table_ii() == t2


def test_unknown_main_machine_refused():
    with pytest.raises(
        ParameterError, match="machine_main.parameters = 'x' is not one of table_ii, krause_50hp"
    ):
        machine.main_machine("x")


@pytest.mark.parametrize(
    ("value", "shown"),
    [(np.float64("nan"), "nan"), (np.float64(2.5), "2.5"), (np.float32(1.5), "1.5"), (np.int64(3), "3")],
)
def test_a_numpy_scalar_is_named_as_a_plain_number(value, shown):
    """A NumPy scalar in a message reads as the number, not ``np.float64(nan)``."""
    assert show(value) == shown
    if value != value:
        with pytest.raises(ParameterError, match=rf"^x = {shown} is out of range"):
            number("x", value)
