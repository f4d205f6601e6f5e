"""Motor-gearhead compatibility rule and combined properties."""

from __future__ import annotations

import numpy as np
import pytest

from quadbound.drive import combine, load_gearheads, load_motors, pair
from quadbound.errors import ParameterError

G = 9.81


@pytest.fixture(scope="module")
def pairs():
    return combine()


def test_every_pair_obeys_the_rule(pairs):
    motors, gears = load_motors(), load_gearheads()
    im, ig = pairs.motor_index, pairs.gearhead_index
    assert len(pairs) > 10_000
    assert np.all(
        np.abs(gears.diameter_m[ig] - motors.diameter_m[im]) <= 0.15 * motors.diameter_m[im]
    )
    assert set(gears.gear_type[ig]) == {"GP", "GPX"}
    assert np.all(motors.manufacturer[im] == gears.manufacturer[ig])
    through = motors.max_cont_torque_Nm[im] * gears.reduction[ig] * gears.efficiency[ig]
    assert np.all(gears.max_cont_torque_Nm[ig] >= 0.25 * through)


def test_rule_excludes_what_it_should(pairs):
    motors = load_motors()
    paired = set(pairs.motor_id)
    assert not paired & set(motors.where(manufacturer=("faulhaber", "tmotor")).id)
    # EC-max 30 (30 mm) gets GP/GPX 26 and 32, never GP 42
    ec_max = pairs.take(pairs.motor_id == "272768")
    assert set(ec_max.gearhead_series) <= {"GP 26", "GP 32", "GPX 26", "GPX 32"}
    loose = combine(torque_fraction=0.0, diameter_tolerance=0.5)
    assert len(loose) > len(pairs)


def test_combined_properties(pairs):
    motors, gears = load_motors(), load_gearheads()
    im, ig = pairs.motor_index, pairs.gearhead_index
    speed = np.minimum(motors.max_speed_rad_s[im], gears.max_input_speed_rad_s[ig])
    np.testing.assert_allclose(pairs.max_input_speed_rad_s, speed)
    i_n = gears.reduction[ig] * gears.efficiency[ig]
    motor_side = np.minimum(motors.max_cont_torque_Nm[im], gears.max_cont_torque_Nm[ig] / i_n)
    np.testing.assert_allclose(pairs.max_cont_torque_Nm, motor_side)
    np.testing.assert_allclose(pairs.output_cont_torque_Nm, motor_side * i_n)
    np.testing.assert_allclose(pairs.unit_mass_increase, gears.mass_kg[ig] / motors.mass_kg[im])
    f = pairs.own_factors()
    np.testing.assert_allclose(f.omega_g * np.sqrt(G / pairs.motor_size_m), speed)
    np.testing.assert_allclose(
        f.tau_max * pairs.motor_mass_kg * G * pairs.motor_size_m, pairs.max_cont_torque_Nm
    )
    assert f.c2 == 0.01 and f.name.startswith("catalogue")
    assert pairs.to_xarray().sizes["pair"] == len(pairs)


def test_pair_by_ids():
    p = pair(["272768", "272763"], "166939")
    assert len(p) == 2 and list(p.gearhead_id) == ["166939", "166939"]
    with pytest.raises(ParameterError, match="did you mean"):
        pair("272768", "16693")
    with pytest.raises(ParameterError, match="do not broadcast"):
        pair(["272768", "272763"], ["166939", "166939", "166939"])
