"""Catalogue loader: shipped data, round trip, unit conversion, refusal of bad files."""

from __future__ import annotations

import math

import numpy as np
import pytest

from quadbound.drive import (
    CatalogueError,
    GearheadCatalogue,
    MotorCatalogue,
    load_actuators,
    load_bodies,
    load_gearheads,
    load_motors,
    motor_density_used,
)
from quadbound.errors import ParameterError

GOOD_MOTORS = """\
id,manufacturer,series,mass_kg,diameter_m,length_m,no_load_speed_rad_s,stall_torque_Nm,\
max_cont_torque_Nm
A,acme,X 30,0.19,0.030,0.056,968.6,0.16,0.0338
B,acme,X 30,0.30,0.030,,978.1,0.458,0.0607
"""


def write(tmp_path, text, name="cat.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_shipped_catalogues_load_with_units_in_names():
    motors, gears = load_motors(), load_gearheads()
    assert len(motors) == 423 and len(gears) == 2159
    assert len(load_actuators()) == 8 and len(load_bodies()) == 12
    assert set(motors.manufacturer) == {"maxon", "faulhaber", "tmotor"}
    for name in ("mass_kg", "size_m", "no_load_speed_rad_s", "stall_torque_Nm"):
        assert np.all(getattr(motors, name) > 0)
    assert np.all((gears.efficiency > 0) & (gears.efficiency <= 1))
    assert np.all(gears.stages >= 1)
    # maxon lengths are unknown: size from mass and the fitted density, said per row
    maxon = motors.where(manufacturer="maxon")
    assert set(maxon.size_source) == {"mass_density"}
    np.testing.assert_allclose(maxon.size_m, np.cbrt(maxon.mass_kg / maxon.size_density_kg_m3))
    np.testing.assert_allclose(maxon.size_density_kg_m3, motor_density_used())
    faul = motors.where(manufacturer="faulhaber")
    assert set(faul.size_source) == {"volume"}
    volume = math.pi * (faul.diameter_m / 2) ** 2 * faul.length_m
    np.testing.assert_allclose(faul.size_m, np.cbrt(volume))


def test_catalogue_is_frozen_and_read_only():
    motors = load_motors()
    with pytest.raises(AttributeError):
        motors.mass_kg = motors.mass_kg * 2
    with pytest.raises(ValueError):
        motors.mass_kg[0] = 1.0


def test_known_motor_converted_to_si():
    motors = load_motors()
    row = motors.row(int(motors.index("272768")[0]))  # maxon EC-max 30, 40 W
    assert row["mass_kg"] == pytest.approx(0.190)
    assert row["stall_torque_Nm"] == pytest.approx(0.160)
    assert row["max_cont_torque_Nm"] == pytest.approx(0.0338)
    assert row["no_load_speed_rad_s"] == pytest.approx(9250 * math.pi / 30)


@pytest.mark.parametrize("cls", [MotorCatalogue, GearheadCatalogue])
def test_round_trip_of_shipped_catalogue(tmp_path, cls):
    cat = load_motors() if cls is MotorCatalogue else load_gearheads()
    back = cls.from_csv(cat.to_csv(tmp_path / "copy.csv"))
    for spec in cls.column_specs():
        a, b = getattr(cat, spec.name), getattr(back, spec.name)
        if spec.kind == "str":
            assert np.array_equal(a, b), spec.name
        else:
            np.testing.assert_allclose(a, b, rtol=1e-14, equal_nan=True, err_msg=spec.name)


def test_user_file_round_trip_and_derived_size(tmp_path):
    cat = MotorCatalogue.from_csv(write(tmp_path, GOOD_MOTORS))
    assert list(cat.id) == ["A", "B"]
    assert list(cat.size_source) == ["volume", "mass_density"]
    assert cat.size_m[0] == pytest.approx(np.cbrt(math.pi * 0.015**2 * 0.056))
    assert cat.size_m[1] == pytest.approx(np.cbrt(0.30 / motor_density_used()))
    back = MotorCatalogue.from_csv(cat.to_csv(tmp_path / "again.csv"))
    np.testing.assert_allclose(back.size_m, cat.size_m)
    assert list(back.size_source) == ["volume", "mass_density"]


def test_other_units_of_the_same_dimension_are_converted(tmp_path):
    text = (
        "id,mass_g,diameter_mm,length_mm,no_load_speed_rpm,stall_torque_mNm\nA,190,30,56,9250,160\n"
    )
    cat = MotorCatalogue.from_csv(write(tmp_path, text))
    assert cat.mass_kg[0] == pytest.approx(0.190)
    assert cat.diameter_m[0] == pytest.approx(0.030)
    assert cat.no_load_speed_rad_s[0] == pytest.approx(9250 * math.pi / 30)
    assert cat.stall_torque_Nm[0] == pytest.approx(0.160)
    gears = (
        "id,diameter_mm,length_mm,mass_g,reduction,stages,efficiency_pct,max_cont_torque_Nm,"
        "max_input_speed_rpm,notes\n"
        "G,32,43,162,43,3,72,2.25,8000,free text is ignored\n"
    )
    g = GearheadCatalogue.from_csv(write(tmp_path, gears, "g.csv"))
    assert g.efficiency[0] == pytest.approx(0.72)
    assert g.size_m[0] == pytest.approx(np.cbrt(math.pi * 0.016**2 * 0.043))


BAD = {
    "missing column": (
        "id,mass_kg,no_load_speed_rad_s\nA,0.19,968\n",
        (1, "stall_torque_Nm", "required column is missing"),
    ),
    "non-numeric": (
        GOOD_MOTORS.replace("0.30,0.030", "heavy,0.030"),
        (3, "mass_kg", "'heavy' is not a number"),
    ),
    "negative": (
        GOOD_MOTORS.replace("968.6,0.16", "968.6,-0.16"),
        (2, "stall_torque_Nm", "must be > 0"),
    ),
    "negative optional": (
        GOOD_MOTORS.replace("0.0607", "-0.0607"),
        (3, "max_cont_torque_Nm", "must be > 0"),
    ),
    "unknown unit": (
        GOOD_MOTORS.replace("mass_kg", "mass_lb"),
        (1, "mass_lb", "unknown unit 'lb'"),
    ),
    "unknown column": (
        GOOD_MOTORS.replace("series,", "seires,"),
        (1, "seires", "did you mean 'series'"),
    ),
    "empty required cell": (
        GOOD_MOTORS.replace("B,acme,X 30,0.30", "B,acme,X 30,"),
        (3, "mass_kg", "empty cell"),
    ),
    "not finite": (
        GOOD_MOTORS.replace("978.1", "inf"),
        (3, "no_load_speed_rad_s", "not a finite number"),
    ),
    "duplicate id": (
        GOOD_MOTORS.replace("B,acme", "A,acme"),
        (3, "id", "repeats line 2"),
    ),
    "bad choice": (
        GOOD_MOTORS.replace("max_cont_torque_Nm\n", "max_cont_torque_Nm,size_source\n")
        .replace("0.0338\n", "0.0338,guess\n")
        .replace("0.0607\n", "0.0607,\n"),
        (2, "size_source", "'guess' is not one of"),
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_file_refused_with_line_and_column(tmp_path, case):
    text, (line, column, message) = BAD[case]
    with pytest.raises(CatalogueError) as err:
        MotorCatalogue.from_csv(write(tmp_path, text))
    problem = err.value.problems[0]
    assert (problem.line, problem.column) == (line, column), str(err.value)
    assert message in problem.message
    text_of_error = str(err.value)
    assert f"line {line}" in text_of_error and repr(column) in text_of_error
    assert isinstance(err.value, ParameterError)  # callers may catch ValueError


def test_wrong_cell_count_and_empty_files(tmp_path):
    with pytest.raises(CatalogueError, match="line 4: has 3 cells, the header has 9"):
        MotorCatalogue.from_csv(write(tmp_path, GOOD_MOTORS + "C,acme,X\n"))
    with pytest.raises(CatalogueError, match="no header"):
        MotorCatalogue.from_csv(write(tmp_path, ""))
    with pytest.raises(CatalogueError, match="no data rows"):
        MotorCatalogue.from_csv(write(tmp_path, GOOD_MOTORS.splitlines()[0] + "\n"))
    with pytest.raises(CatalogueError, match="cannot read"):
        MotorCatalogue.from_csv(tmp_path / "absent.csv")


def test_every_problem_is_reported_and_nothing_half_loaded(tmp_path):
    # the first rows are fine, the last two are bad: the whole file is refused
    text = (
        GOOD_MOTORS + "C,acme,X,0.1,0.03,0.05,900,oops,0.01\nD,acme,X,-1,0.03,0.05,900,0.1,0.01\n"
    )
    path = write(tmp_path, text)
    with pytest.raises(CatalogueError) as err:  # no catalogue of the good rows comes back
        MotorCatalogue.from_csv(path)
    found = {(p.line, p.column) for p in err.value.problems}
    assert found == {(4, "stall_torque_Nm"), (5, "mass_kg")}
    assert "and 1 more problem" in str(err.value)
    # the shipped (cached) catalogue is untouched
    assert len(load_motors()) == 423


def test_index_and_where():
    motors = load_motors()
    assert motors.id[motors.index("272768")[0]] == "272768"
    with pytest.raises(ParameterError, match="did you mean"):
        motors.index("272769x")
    assert len(motors.where(manufacturer=("maxon", "faulhaber"))) == 414
    ds = motors.to_xarray()
    assert ds.sizes["row"] == 423 and ds["mass_kg"].attrs["units"] == "kg"
