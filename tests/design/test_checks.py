"""The machine checks of the design: each geometric reason triggers on a case built to break it
and not at the defaults; the index on either cost measure; the torque over the stride against
the drive's ratings; the electrical power."""

import math

import numpy as np
import pytest

from quadbound.design import REASONS, design
from quadbound.design.checks import COSTS, MachineChecks
from quadbound.design.reasons import HIP_ANGLE, HIP_HEIGHT, TOE_GAP
from quadbound.drive import load_motors
from quadbound.errors import NoSolution, ParameterError

GRID = {"r": np.array([20.0, 25.0]), "p": np.array([0.4, 0.6])}


@pytest.fixture(scope="module")
def default():
    return design(10.0, grid=GRID)


def _count(result, code):
    return result.counts[REASONS[code]]


@pytest.mark.parametrize(
    ("code", "checks"),
    [
        (TOE_GAP, MachineChecks(toe_clearance=1.9)),  # toes 1.9 l0 apart: no shape has that
        (HIP_HEIGHT, MachineChecks(body_clearance=0.95)),  # hips above 0.95 l0 all stride long
        (HIP_ANGLE, MachineChecks(hip_range=5.0)),  # legs swing by more than 5 deg
    ],
)
def test_each_geometric_reason_triggers_on_a_built_case(default, code, checks):
    assert _count(default, code) == 0
    shapes = default.shapes.status.size
    with pytest.raises(NoSolution, match=REASONS[code].split(":")[0]):
        design(10.0, grid=GRID, checks=checks)
    # just past the least value found at the defaults: one shape fails, the others do not
    name = {TOE_GAP: "toe_gap", HIP_HEIGHT: "hip_height_min", HIP_ANGLE: "hip_angle_max"}[code]
    values = default.shapes[name].values.ravel()
    worst = values.min() if code != HIP_ANGLE else values.max()
    tight = {
        TOE_GAP: dict(toe_clearance=worst + 1e-9),
        HIP_HEIGHT: dict(body_clearance=worst + 1e-9),
        HIP_ANGLE: dict(hip_range=math.degrees(worst) - 1e-7),
    }[code]
    d = design(10.0, grid=GRID, checks=MachineChecks(**tight))
    per_shape = len(d.pairs)
    assert _count(d, code) == per_shape
    assert sum(d.counts.values()) == shapes * per_shape


def test_the_optimum_keeps_the_default_limits(default):
    o, c = default.optimum, default.inputs.checks
    assert o.toe_gap >= c.toe_clearance * o.leg_length
    assert o.hip_height_min >= c.body_clearance * o.leg_length
    assert o.hip_angle_max <= c.hip_range


def test_both_cost_measures_have_their_optimum_from_the_stored_evaluations(default):
    """Eq. (56) re-derived from the stored shapes, once per cost measure."""
    ds = default.shapes
    payload = ds.payload.values.ravel()
    for measure, column in COSTS.items():
        cost = ds[column].values.ravel()
        ok = np.isfinite(cost) & np.isfinite(payload)
        pi = np.where(ok, 0.5 * cost[ok].min() / cost + 0.5 * payload / payload[ok].max(), np.nan)
        k = int(np.nanargmax(pi))
        row = default.cost_optima[measure]
        assert (row["r"], row["p"]) == (ds.r.values.repeat(2)[k], np.tile(ds.p.values, 2)[k])
        assert row["performance_index"] == pytest.approx(pi[k], rel=1e-14)
    assert default.inputs.cost == "specific_resistance"
    assert default.optimum.performance_index == pytest.approx(
        default.cost_optima["specific_resistance"]["performance_index"], rel=1e-12
    )


def test_torque_ratings_hold_with_the_safety_factor_and_heavier_legs_cost_payload(default):
    o = default.optimum
    assert o.safety_factor == 1.25
    assert o.hip_torque_peak >= o.hip_torque  # the stance torque is part of the stride
    assert o.hip_torque_rms < o.hip_torque  # torque in stance only (light legs): below the mean
    assert o.rms_torque_use <= 1 + 1e-12 and o.peak_torque_use <= 1 + 1e-12
    # the binding limit is the largest use, each recomputed from the sheet's own SI entries
    uses = {
        "rms torque": o.safety_factor * o.hip_torque_rms / o.hip_torque_limit,
        "peak torque": o.safety_factor * o.hip_torque_peak / o.hip_torque_peak_limit,
        "peak speed": o.hip_speed / o.hip_speed_peak_limit,  # the intermittent speed rating
        "rms speed": o.hip_speed_rms / o.hip_speed_limit,  # the continuous one
        "motor line (eq. 46)": o.motor_load,
    }
    assert all(math.isfinite(u) and u > 0 for u in uses.values())
    assert max(uses.values()) > 1.5 * min(uses.values())  # the uses differ: the choice matters
    assert o.binding_use == max(uses, key=uses.get)
    assert o.to_dict()["binding_use"] == o.binding_use
    heavy = design(10.0, grid=GRID, checks=MachineChecks(leg_mass_fraction=0.08))
    assert heavy.optimum.hip_torque_peak > o.hip_torque_peak
    assert heavy.optimum.payload <= o.payload + 1e-12


def test_electrical_power_adds_the_copper_losses_to_the_mechanical_power(default):
    o = default.optimum
    motors = load_motors()
    i = int(np.flatnonzero(motors.order_codes == o.motor)[0])  # the sheet names the order code
    k_t, resistance = motors.torque_constant_Nm_per_A[i], motors.terminal_resistance_ohm[i]
    current = o.hip_torque_rms / (o.reduction * o.efficiency * k_t)
    assert o.electrical_power == pytest.approx(
        o.mean_power / o.efficiency + 4 * resistance * current**2, rel=1e-12
    )
    assert o.run_time_100wh == pytest.approx(100 * 60 / o.electrical_power, rel=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"hip_range": 0.0}, "hip_range = 0.0"),
        ({"leg_mass_fraction": 0.5}, "leg_mass_fraction = 0.5"),
        ({"safety_factor": -1.0}, "safety_factor = -1.0"),
        ({"torque": "max"}, "torque = 'max'"),
    ],
)
def test_bad_checks_name_the_parameter(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        MachineChecks(**kwargs)


def test_bad_cost_names_the_choices():
    with pytest.raises(ParameterError, match="cost = 'speed'"):
        design(10.0, grid=GRID, cost="speed")


def test_the_swing_torque_and_the_robot_description_share_one_leg():
    """The sheet's swing torque and design.json's robot (robot.xml's) are one leg: the
    description's inertia and centre of mass are the checks' ratios, and the swing torque of
    the profile is the leg's: I gammadd + m_l c (u x (a_H + g)) is linear in (inertia, com)."""
    from quadbound.energetics import stride_profile
    from quadbound.model import Shape

    checks = MachineChecks(leg_mass_fraction=0.03, leg_inertia=0.18, leg_com=0.3)
    d = design(10.0, grid=GRID, checks=checks)
    leg, o = d.robot.leg, d.optimum
    l0, m = o.leg_length, o.robot_mass
    assert leg.mass == pytest.approx(0.03 * m, rel=1e-12) == pytest.approx(o.leg_mass)
    assert leg.inertia == pytest.approx(0.18 * leg.mass * l0**2, rel=1e-12)
    assert leg.inertia == pytest.approx(o.leg_inertia, rel=1e-12)
    assert leg.com == pytest.approx(0.3 * l0, rel=1e-12)
    fp = d.fixed_point
    shape, gammas = Shape(o.r, o.p, o.j), (fp.gamma_back, fp.gamma_front)

    def peak(iota, kappa):
        p = stride_profile(shape, fp.apex, gammas, leg_inertia=iota, leg_com=kappa)
        return np.array(p.swing_torque_peak), np.array(p.swing_torque_square)

    # the peak of a sum is at most the sum of the peaks, the square integral is a quadratic form
    a, b, both = peak(1.0, 0.0), peak(0.0, 1.0), peak(0.18, 0.3)
    assert np.all(both[0] <= 0.18 * a[0] + 0.3 * b[0] + 1e-12)
    assert np.all(both[0] > 0) and not np.allclose(both[0], peak(1 / 3, 0.5)[0])


def test_sensorless_motors_are_left_out_unless_asked():
    """A hip servo needs the rotor's position: pairs with a sensorless motor are not among the
    design's unless allow_sensorless (``--allow-sensorless``)."""
    from quadbound.design.drives import _catalogue
    from quadbound.drive import combine, load_motors

    motors = load_motors()
    text = [f"{a} {b}".lower() for a, b in zip(motors.source, motors.order_codes, strict=True)]
    assert motors.sensorless.tolist() == ["sensorless" in t for t in text]
    assert 0 < motors.sensorless.sum() < len(motors)
    everything = combine()
    pairs, _ = _catalogue(None)
    assert not pairs.motor_sensorless.any()
    assert len(pairs) == int((~everything.motor_sensorless).sum())
    allowed, _ = _catalogue(None, allow_sensorless=True)
    assert len(allowed) == len(everything) and allowed.motor_sensorless.any()
    only = everything.take(np.flatnonzero(everything.motor_sensorless))
    with pytest.raises(ParameterError, match="only sensorless motors"):
        _catalogue(only)


def test_trade_off_optima_apply_the_designs_rejection():
    """The weights' and the other cost measure's optima skip a shape the design rejects (its
    gait has no active twin), as the design's own optimum does."""
    from types import SimpleNamespace

    from quadbound.design.trade_offs import Ranking

    fake = SimpleNamespace(_row=lambda k, pi, drives: {"k": k})
    pi = np.array([0.2, 0.9, 0.5, np.nan, 0.7])
    assert Ranking.optimum_row(fake, pi, None)[0] == 1
    assert Ranking.optimum_row(fake, pi, None, accept=lambda k: k != 1)[0] == 4
    assert Ranking.optimum_row(fake, pi, None, accept=lambda k: k in (0, 2))[0] == 2
    assert Ranking.optimum_row(fake, pi, None, accept=lambda k: False)[0] is None
    assert pi[1] == 0.9  # the caller's index is left alone
