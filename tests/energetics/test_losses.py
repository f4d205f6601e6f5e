"""Loss parameters: validation, SI conversions, dimensionless groups."""

import math

import pytest

import quadbound as qb
from quadbound.energetics import Losses

ROBOT = qb.Shape(r=20, p=0.6, j=1.0).robot(mass=20.0, leg_length=0.3)


def test_defaults_are_lossless():
    losses = Losses()
    assert losses.leg_damping == 0 and losses.coulomb == 0
    assert math.isinf(losses.ground_stiffness) and losses.lossless_ground
    assert losses.ground_damping == 0


@pytest.mark.parametrize(
    ("name", "value", "fragment"),
    [
        ("leg_damping", -0.1, ">= 0"),
        ("leg_damping", math.nan, ">= 0"),
        ("leg_damping", math.inf, "finite"),
        ("coulomb", -1e-3, ">= 0"),
        ("coulomb", "abc", "not a number"),
        ("ground_stiffness", 0.0, "> 0"),
        ("ground_stiffness", -50.0, "> 0"),
        ("ground_stiffness", math.nan, "> 0"),
        ("ground_time_constant", -0.01, ">= 0"),
        ("ground_time_constant", math.inf, "finite"),
    ],
)
def test_bad_losses_name_parameter_value_and_range(name, value, fragment):
    with pytest.raises(qb.ParameterError) as info:
        Losses(**{name: value})
    message = str(info.value)
    assert message.startswith(f"{name} = {value!r}")
    assert fragment in message
    assert isinstance(info.value, ValueError)


def test_bad_si_values_name_the_unit():
    with pytest.raises(qb.ParameterError, match=r"leg_damping = -3.0 N s/m is invalid"):
        Losses.from_si(ROBOT, leg_damping=-3.0)
    with pytest.raises(qb.ParameterError, match=r"ground_stiffness = 0.0 N/m"):
        Losses.from_si(ROBOT, ground_stiffness=0.0)
    with pytest.raises(qb.ParameterError, match="per = 'foot'"):
        Losses.from_si(ROBOT, coulomb=1.0, per="foot")
    with pytest.raises(qb.ParameterError, match="robot"):
        Losses.from_si("robot", coulomb=1.0)


def test_from_si_per_leg_pair_is_the_papers_eq_17():
    m, l0, g = ROBOT.mass, ROBOT.leg_length, ROBOT.gravity
    b, fc, kg, bg = 30.0, 5.0, 4e4, 150.0
    pair = Losses.from_si(
        ROBOT, leg_damping=b, coulomb=fc, ground_stiffness=kg, ground_damping=bg, per="pair"
    )
    assert pair.leg_damping == pytest.approx(b / m * math.sqrt(l0 / g), rel=1e-14)
    assert pair.coulomb == pytest.approx(fc / (m * g), rel=1e-14)
    assert pair.ground_stiffness == pytest.approx(kg * l0 / (m * g), rel=1e-14)
    assert pair.ground_damping == pytest.approx(bg / m * math.sqrt(l0 / g), rel=1e-14)
    assert pair.ground_time_constant == pytest.approx(bg / kg / math.sqrt(l0 / g), rel=1e-14)
    # per physical leg (the default, like Robot.leg_stiffness): the leg pair has twice each
    leg = Losses.from_si(ROBOT, leg_damping=b, coulomb=fc, ground_stiffness=kg, ground_damping=bg)
    assert leg.leg_damping == pytest.approx(2 * pair.leg_damping, rel=1e-14)
    assert leg.coulomb == pytest.approx(2 * pair.coulomb, rel=1e-14)
    assert leg.ground_stiffness == pytest.approx(2 * pair.ground_stiffness, rel=1e-14)
    assert leg.ground_time_constant == pytest.approx(pair.ground_time_constant, rel=1e-14)


@pytest.mark.parametrize("per", ["leg", "pair"])
def test_si_round_trip(per):
    si = {"leg_damping": 12.0, "coulomb": 3.0, "ground_stiffness": 2e4, "ground_damping": 80.0}
    losses = Losses.from_si(ROBOT, **si, per=per)
    back = losses.to_si(ROBOT, per=per)
    assert back.leg_damping_n_s_per_m == pytest.approx(si["leg_damping"], rel=1e-13)
    assert back.coulomb_n == pytest.approx(si["coulomb"], rel=1e-13)
    assert back.ground_stiffness_n_per_m == pytest.approx(si["ground_stiffness"], rel=1e-13)
    assert back.ground_damping_n_s_per_m == pytest.approx(si["ground_damping"], rel=1e-13)
    assert back.ground_time_constant_s == pytest.approx(80.0 / 2e4, rel=1e-13)


def test_rigid_ground_in_si():
    losses = Losses.from_si(ROBOT, ground_stiffness=math.inf, ground_damping=100.0)
    assert losses.lossless_ground and losses.ground_time_constant == 0
    assert math.isinf(losses.to_si(ROBOT).ground_stiffness_n_per_m)


def test_scaled_multiplies_leg_friction_only():
    losses = Losses(0.01, 0.002, 50.0, 0.01)
    twice = losses.scaled(2.0)
    assert (twice.leg_damping, twice.coulomb) == (0.02, 0.004)
    assert (twice.ground_stiffness, twice.ground_time_constant) == (50.0, 0.01)
    with pytest.raises(qb.ParameterError, match="factor"):
        losses.scaled(-1)
