"""What to order: part numbers, designations and unidentifiable rows; the rotor inertia column."""

from __future__ import annotations

import csv
import re
from dataclasses import replace

import numpy as np
import pytest

from quadbound.drive import CatalogueError, MotorCatalogue, combine, load_gearheads, load_motors
from quadbound.drive.build_catalogue import DEFAULT_RAW

# the forms an orderable shipped row's order code takes, by id_kind and manufacturer
PART_NUMBER = re.compile(r"\d{6}")  # a maxon order number
FAULHABER_TYPE = re.compile(r"\d{4}[A-Z]\d{3}[A-Z0-9]*")
GEAR_DESIGNATION = re.compile(
    r"maxon GPX? (\d+), \1 mm, \d+(\.\d+)?:1, [1-9]-stage, [A-Za-z][A-Za-z ,]*"
)
MOTOR_DESIGNATION = re.compile(
    r"maxon ECX SPEED (\d+) [LM], \1 mm(, [A-Za-z ]+)+, \d+ V, \d+ rpm/V"
)
TMOTOR_DESIGNATION = re.compile(r"T-MOTOR G\d+ KV\d+")
PAGE_NAME = re.compile(r"(motor|gear)_\d{4}")


def orderable_form(code: str, kind: str, manufacturer: str = "maxon") -> bool:
    """True when ``code`` has the form its ``kind`` promises (the tests' definition)."""
    if kind == "part_number":
        return manufacturer == "maxon" and bool(PART_NUMBER.fullmatch(code))
    if kind == "type_code":
        return bool(FAULHABER_TYPE.fullmatch(code))
    if kind == "designation":
        forms = (GEAR_DESIGNATION, MOTOR_DESIGNATION, TMOTOR_DESIGNATION)
        return any(f.fullmatch(code) for f in forms)
    return False


def raw_rows(name: str) -> list[dict[str, str]]:
    with (DEFAULT_RAW / name).open(newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


@pytest.mark.parametrize("load", [load_motors, load_gearheads])
def test_every_orderable_row_has_the_form_of_its_kind(load):
    cat = load()
    kinds = set(cat.id_kind)
    assert kinds <= {"part_number", "designation", "type_code", "none"}
    for code, kind, maker, id_ in zip(
        cat.order_code, cat.id_kind, cat.manufacturer, cat.id, strict=True
    ):
        if kind == "none":
            assert code == ""
            continue
        assert orderable_form(code, kind, maker), (id_, code, kind)
        assert not PAGE_NAME.fullmatch(code)
        if kind == "part_number":
            assert code == id_  # the id already was the part number
    # an order code names one row
    codes = cat.order_code[cat.orderable]
    assert len(set(codes)) == len(codes)
    # a scraped page name is never called a part number
    paged = np.array([bool(PAGE_NAME.fullmatch(i)) for i in cat.id])
    assert not np.any(paged & (cat.id_kind == "part_number"))


def test_counts_of_each_kind():
    motors, gears = load_motors(), load_gearheads()
    maxon = motors.where(manufacturer="maxon")
    assert dict(zip(*np.unique(maxon.id_kind, return_counts=True), strict=True)) == {
        "part_number": 70,
        "designation": 256,
        "none": 12,
    }
    assert (motors.where(manufacturer="faulhaber").id_kind == "type_code").all()
    assert list(motors.where(manufacturer="tmotor").id_kind).count("none") == 1
    assert dict(zip(*np.unique(gears.id_kind, return_counts=True), strict=True)) == {
        "part_number": 1027,
        "designation": 1132,
    }
    # the designations are exactly the gearheads whose id is a scraped page name
    paged = np.array([bool(PAGE_NAME.fullmatch(i)) for i in gears.id])
    np.testing.assert_array_equal(paged, gears.id_kind == "designation")


def test_designation_spot_checks():
    gears, motors = load_gearheads(), load_motors()
    g = gears.take(gears.index("gear_0001"))
    assert g.order_code[0] == "maxon GPX 22, 22 mm, 103:1, 3-stage, Ultra Performance"
    m = motors.take(motors.index("motor_0586"))
    assert m.order_code[0] == (
        "maxon ECX SPEED 22 L, 22 mm, ceramic bearings, brushless, with Hall sensors, 24 V, "
        "2260 rpm/V"
    )
    # two variants of one winding the raw data do not tell apart by name: neither is orderable
    twins = motors.take(motors.index(["motor_0532", "motor_0540"]))
    assert list(twins.id_kind) == ["none", "none"] and not twins.orderable.any()
    assert motors.order_codes[motors.index("315173")[0]] == "315173"


def test_pairs_carry_the_flags():
    pairs, motors, gears = combine(), load_motors(), load_gearheads()
    im, ig = pairs.motor_index, pairs.gearhead_index
    np.testing.assert_array_equal(pairs.motor_orderable, motors.orderable[im])
    np.testing.assert_array_equal(pairs.gearhead_orderable, gears.orderable[ig])
    np.testing.assert_array_equal(pairs.orderable, motors.orderable[im] & gears.orderable[ig])
    np.testing.assert_array_equal(pairs.gearhead_order_code, gears.order_codes[ig])
    assert 0 < (~pairs.orderable).sum() < len(pairs)  # the ECX SPEED 19 L twins pair
    # a catalogue built in code without the columns: every row orderable by its id
    bare = replace(motors, order_code=None, id_kind=None)
    assert bare.orderable.all() and (bare.order_codes == motors.id).all()


@pytest.mark.skipif(not DEFAULT_RAW.exists(), reason="raw data folder not available")
def test_rotor_inertia_matches_the_raw_files():
    motors = load_motors()
    inertia = dict(zip(motors.id, motors.rotor_inertia_kg_m2, strict=True))
    stem = lambda s: s.split("/")[-1].removesuffix(".html")  # noqa: E731
    checked = 0
    for r in raw_rows("maxon_motors_catalog.csv"):
        if r["brushless"] == "1":
            key = r["part_number"] or stem(r["source_file"])
            assert inertia[key] == pytest.approx(float(r["rotor_inertia_gcm2"]) * 1e-7, rel=1e-12)
            checked += 1
    assert checked == 338
    for r in raw_rows("faulhaber_bldc_motors_mgdb.csv"):
        assert inertia[r["ID"]] == pytest.approx(float(r["inertia_kgm2"]), rel=1e-12)
    # spot values: maxon datasheet g cm^2 (EC 10 8 W 0.0691, EC-4pole 22 90 W 5.54); MGDB SI
    assert inertia["315173"] == pytest.approx(0.0691e-7)
    assert inertia["323219"] == pytest.approx(5.54e-7)
    assert inertia["3274G024BP4"] == pytest.approx(4.8e-6)
    assert inertia["TM_G30_KV290"] == pytest.approx(2.42e-6)
    assert np.nanmin(motors.rotor_inertia_kg_m2) > 1e-12  # Faulhaber 0308H (3 mm): 2e-11
    assert np.isfinite(motors.rotor_inertia_kg_m2).all()
    assert np.nanmax(motors.rotor_inertia_kg_m2) < 1e-2


def test_columns_round_trip_and_convert(tmp_path):
    motors = load_motors()
    back = MotorCatalogue.from_csv(motors.to_csv(tmp_path / "m.csv"))
    np.testing.assert_array_equal(back.rotor_inertia_kg_m2, motors.rotor_inertia_kg_m2)
    np.testing.assert_array_equal(back.order_code, motors.order_code)
    np.testing.assert_array_equal(back.id_kind, motors.id_kind)
    text = (
        "id,mass_kg,no_load_speed_rad_s,stall_torque_Nm,rotor_inertia_gcm2,id_kind\n"
        "A,0.1,900,0.1,4.2,part_number\nB,0.1,900,0.1,,none\nC,0.1,900,0.1,,\n"
    )
    (tmp_path / "u.csv").write_text(text)
    user = MotorCatalogue.from_csv(tmp_path / "u.csv")
    assert user.rotor_inertia_kg_m2[0] == pytest.approx(4.2e-7)  # g cm^2 -> kg m^2
    assert list(user.orderable) == [True, False, True]  # empty: not stated, ordered by the id
    assert list(user.order_codes) == ["A", "B", "C"]
    (tmp_path / "b.csv").write_text(text.replace("part_number", "catalogue"))
    with pytest.raises(CatalogueError, match="is not one of"):
        MotorCatalogue.from_csv(tmp_path / "b.csv")
