"""The compiled stride map against invariants, an independent reference and its own convergence."""

import math

import numpy as np
import pytest
from reference import INPUT_KEYS, random_stride_inputs, reference_slip_stride, reference_stride
from robots import SCOUT_II

import quadbound as qb
from quadbound.gait import _kernel as k
from quadbound.gait.stride import map_apex
from quadbound.model import dynamics as dyn

N_REFERENCE = 360


def _batch(inputs, **kw):
    """Run the compiled map on a dict of per-element inputs (shapes may differ per element)."""
    par = np.stack(
        [
            dyn.pack_parameters(r, p, j)
            for r, p, j in zip(inputs["r"], inputs["p"], inputs["j"], strict=True)
        ]
    )
    apex = np.stack([inputs[k] for k in ("y", "theta", "xdot", "thetadot")], axis=1)
    gtd = np.stack([inputs["gamma_back"], inputs["gamma_front"]], axis=1)
    return map_apex(par, apex, gtd, **kw)


def _apex_energy(apex, r, p, j):
    y, _, xd, thd = apex.T
    return 0.5 * xd**2 + 0.5 * j * p**2 * thd**2 + y


@pytest.fixture(scope="module")
def random_strides():
    inputs = random_stride_inputs(N_REFERENCE, seed=7)
    refs = [reference_stride(*(inputs[k][i] for k in INPUT_KEYS)) for i in range(N_REFERENCE)]
    return inputs, refs


def test_agrees_with_scipy_reference(random_strides):
    inputs, refs = random_strides
    out, info, _, status, phases, nph = _batch(inputs)
    from quadbound.gait import _kernel as k
    from quadbound.gait.status import StrideStatus, phase_string

    compared = 0
    kinds = set()
    extending = 0
    for e, ref in enumerate(refs):
        if ref["status"] == "ok" and np.any(ref["touchdown_time"] == ref["liftoff_time"]):
            assert status[e] == StrideStatus.TOUCHDOWN_EXTENDING
        if status[e] == StrideStatus.TOUCHDOWN_EXTENDING:
            # the reference lets a leg that lands while extending lift off at once (a stance of
            # zero length); the compiled map reports it as a failure: the leg bears no load
            extending += 1
            continue
        assert StrideStatus(status[e]).label == ref["status"], e
        if ref["status"] != "ok":
            continue
        assert phase_string(phases[e], nph[e]) == ref["phases"]
        got = np.r_[out[e], info[e, k.I_TIME], info[e, k.I_TD : k.I_TD + 4]]
        want = np.r_[ref["apex"], ref["stride_time"], ref["touchdown_time"], ref["liftoff_time"]]
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-8)
        compared += 1
        kinds.add(ref["phases"])
    assert compared >= 200 and extending <= 0.05 * len(refs)
    # pitching bounds with double stance, with two flights, and pronks are all covered
    assert {"fl-bf-fl", "fl-b-bf-f-fl", "fl-b-fl-f-fl"} <= kinds


def test_energy_conserved(random_strides):
    inputs, _ = random_strides
    out, _, _, status, _, _ = _batch(inputs)
    ok = status == 0
    start = np.stack([inputs[k] for k in ("y", "theta", "xdot", "thetadot")], axis=1)
    r, p, j = inputs["r"], inputs["p"], inputs["j"]
    e0 = _apex_energy(start, r, p, j)[ok]
    e1 = _apex_energy(out, r, p, j)[ok]
    assert np.max(np.abs(e1 - e0) / e0) <= 1e-9


@pytest.mark.parametrize(
    ("thetadot", "gamma", "phases"), [(0.3, 0.25, "fl-b-bf-f-fl"), (0.5, 0.3, "fl-b-fl-f-fl")]
)
def test_energy_conserved_along_trajectory(thetadot, gamma, phases):
    traj = qb.simulate(
        qb.Shape(r=18, p=0.7, j=1.1), 1.15, 0.0, 1.4, thetadot, gamma, gamma, dt=0.002
    )
    assert traj.status == qb.StrideStatus.OK and traj.phases == (phases,)
    # samples come from the 7th-order dense output, so they carry the integration error
    assert np.ptp(traj.energy) / traj.energy[0] <= 1e-9


def test_tolerance_convergence():
    """Error against a much tighter run falls with the tolerance as an 8th-order pair predicts.

    With the local error per step held at tol, an order-8 method takes steps h ~ tol^(1/8), so the
    global error scales like tol^(7/8) (to tol^1 when the error per unit step is what is held):
    halving the tolerance divides the error by 2^(7/8) = 1.83 to 2. The median error over many
    strides is fitted in log-log over five decades of tolerance.
    """
    inputs = random_stride_inputs(60, seed=3)
    exact = _batch(inputs, rtol=1e-14, atol=1e-14)
    ok = exact[3] == 0
    reference = np.c_[exact[0], exact[1][:, 0]][ok]
    tols = np.logspace(-5, -10, 11)
    errors = []
    for tol in tols:
        out, info, _, status = _batch(inputs, rtol=tol, atol=tol)[:4]
        both = status[ok] == 0  # a loose tolerance may fail a stride that is close to failing
        diff = np.abs(np.c_[out, info[:, 0]][ok] - reference)[both]
        errors.append(np.median(diff.max(axis=1)))
    slope = np.polyfit(np.log(tols), np.log(errors), 1)[0]
    assert 2 ** (7 / 8) * 0.95 <= 2**slope <= 2.0 * 1.05, (slope, errors)


def test_pronk_equals_spring_mass_hopper():
    rng = np.random.default_rng(11)
    for _ in range(25):
        r, p, j = rng.uniform(10, 30), rng.uniform(0.25, 1.0), rng.uniform(0.7, 1.45)
        y, xd, g = rng.uniform(1.05, 1.3), rng.uniform(0.6, 2.4), rng.uniform(0.1, 0.35)
        res = qb.stride_map(qb.Shape(r=r, p=p, j=j), y, 0.0, xd, 0.0, g, g)
        slip = reference_slip_stride(2 * r, y, xd, g)
        if slip["status"] != "ok":
            assert not res.ok
            continue
        assert res.phases == "fl-bf-fl"
        np.testing.assert_allclose([res.y, res.xdot], slip["apex"], atol=1e-8)
        np.testing.assert_allclose(res.stride_time, slip["stride_time"], atol=1e-8)
        assert abs(res.theta) < 1e-12 and abs(res.thetadot) < 1e-12


def test_batch_elements_are_independent():
    """An element's result does not depend on what else is in the batch (bitwise)."""
    inputs = random_stride_inputs(30, seed=5)
    together = _batch(inputs)[0]
    for e in (0, 13, 29):
        alone = _batch({k: v[e : e + 1] for k, v in inputs.items()})[0]
        np.testing.assert_array_equal(alone[0], together[e])


def test_broadcasting_and_shapes():
    shape = qb.Shape(r=20, p=0.6, j=1.0)
    res = qb.stride_map(
        shape, np.array([[1.2], [1.25]]), 0.0, np.array([1.2, 1.5, 1.8]), 0.0, 0.2, 0.2
    )
    assert res.y.shape == (2, 3) and res.touchdown_time.shape == (2, 3, 2)
    assert res.apex.shape == (2, 3, 4)
    ds = res.to_xarray()
    assert ds["y"].shape == (2, 3)


@pytest.mark.parametrize(
    ("args", "status"),
    [
        ((math.nan, 0.0, 1.5, 0.0, 0.2, 0.2), qb.StrideStatus.INVALID_INPUT),
        ((1.2, 0.0, math.inf, 0.0, 0.2, 0.2), qb.StrideStatus.INVALID_INPUT),
        ((1.2, 0.0, 1.5, 0.0, math.pi / 2, 0.2), qb.StrideStatus.BAD_ANGLE),
        ((1.2, 0.0, 1.5, 0.0, 0.2, -1.7), qb.StrideStatus.BAD_ANGLE),
        ((0.9, 0.0, 1.5, 0.0, 0.2, 0.2), qb.StrideStatus.APEX_BELOW_TOUCHDOWN),
        # the centre is above the touchdown height cos(0.2) = 0.980, the pitched-down back hip
        # (y - p sin(theta) = 0.912) below it; and the front hip pitched up the other way
        ((1.2, 0.5, 1.5, 0.0, 0.2, 0.2), qb.StrideStatus.APEX_BELOW_TOUCHDOWN),
        ((1.2, -0.5, 1.5, 0.0, 0.2, 0.2), qb.StrideStatus.APEX_BELOW_TOUCHDOWN),
    ],
)
def test_bad_inputs_give_status(args, status):
    res = qb.stride_map(qb.Shape(r=20, p=0.6, j=1.0), *args)
    assert res.status == status
    assert np.isnan(res.y)
    assert res.messages()[()] == status.message


def test_failure_statuses():
    shape = qb.Shape(r=10, p=0.6, j=1.0)
    # dropped from high up with a vertical leg: the legs bottom out
    assert (
        qb.stride_map(shape, 25.0, 0.0, 0.0, 0.0, 0.0, 0.0).status == qb.StrideStatus.LEG_COLLAPSED
    )
    # far too steep touchdown angles for the speed: the robot bounces back and leaves the
    # ground falling. The last sample's vertical speed plus the legs' push over the time left
    # to liftoff bounds the liftoff's from above; below zero, the flight has no apex
    steep = (1.1, 0.0, 0.3, 0.0, 0.6, 0.6)
    assert qb.stride_map(shape, *steep).status == qb.StrideStatus.NO_APEX
    t = qb.simulate(shape, *steep, dt=1e-5)
    assert t.status == qb.StrideStatus.NO_APEX and np.isfinite(t.liftoff_time).all()
    left = t.liftoff_time.max() - t.time[-1]
    assert 0 <= left < 1e-5
    assert t.state[-1, 4] + t.leg_force[-1].sum() * left < 0
    # pitching from a low apex: the back hip swings into the ground
    low = qb.stride_map(qb.Shape(r=10, p=0.6, j=1.0), 1.05, 0.0, 1.0, 2.0, 0.2, 0.2)
    assert low.status == qb.StrideStatus.HIP_GROUND


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf, "x"])
@pytest.mark.parametrize("name", ["r", "p", "j"])
def test_shape_validation(name, bad):
    kw = {"r": 20.0, "p": 0.6, "j": 1.0, name: bad}
    with pytest.raises(qb.ParameterError, match=name):
        qb.Shape(**kw)


def test_shape_outside_paper_range_warns():
    with pytest.warns(qb.ParameterRangeWarning, match="r = 40"):
        qb.Shape(r=40, p=0.6, j=1.0)


def test_robot_round_trip():
    robot = SCOUT_II
    shape = robot.shape
    assert shape.r == pytest.approx(
        11.12066, rel=1e-5
    )  # ../shared/data/scoutII_model_parameters.csv
    assert shape.p == pytest.approx(0.85449, rel=1e-5)
    assert shape.j == pytest.approx(0.81791, rel=1e-5)
    back = shape.robot(robot.mass, robot.leg_length, robot.gravity)
    for field in ("inertia", "leg_stiffness", "half_hip_separation"):
        assert getattr(back, field) == pytest.approx(getattr(robot, field), rel=1e-12)
    with pytest.raises(qb.ParameterError, match="leg_stiffness"):
        qb.Robot(mass=1, inertia=1, leg_stiffness=-5, half_hip_separation=0.2, leg_length=0.3)


def test_simulate_several_strides_and_dataset():
    shape = qb.Shape(r=20, p=0.6, j=1.0)
    # a pronk fixed point by bisection on the touchdown angle (apex height returns)
    from scipy.optimize import brentq

    g = brentq(lambda g: qb.stride_map(shape, 1.2, 0, 1.5, 0, g, g).y - 1.2, 0.15, 0.35, xtol=1e-14)
    traj = qb.simulate(shape, 1.2, 0.0, 1.5, 0.0, g, g, strides=3, dt=0.01)
    assert traj.status == qb.StrideStatus.OK and traj.strides == 3
    assert traj.phases == ("fl-bf-fl",) * 3
    np.testing.assert_allclose(np.diff(traj.stride_end), traj.stride_end[0], rtol=1e-8)
    stance = traj.phase == 3
    # stance legs meet the ground at their toes, with forces r (1 - l) >= 0
    assert np.all(traj.leg_force[stance] >= -1e-9)
    ds = traj.to_xarray()
    assert set(ds.data_vars) >= {"y", "theta", "leg_force", "leg_length", "hip_angle", "phase"}


@pytest.mark.parametrize("tol", [1e-10, 3e-11, 1e-11])
def test_located_events_converge_with_the_tolerance(tol):
    """Damped, actuated random strides (b* 0-0.2, hip torques -+0-0.02): where the phases match
    those of the map at 1e-14, the touchdown and liftoff times agree with it to 100 tol but on
    under 1 % of the strides (a near-grazing stride is ill-conditioned: one of 300 is at 137 tol
    at 1e-11). (The locator once stopped when two iterates agreed, returning its bracket's far
    end: 11-16 % of such strides were then off by more, up to 5e-5.)"""
    n = 300
    inp = random_stride_inputs(n, seed=3)
    rng = np.random.default_rng(0)
    losses = zip(rng.uniform(0.0, 0.2, n), rng.uniform(0.0, 0.02, n), strict=True)
    rows = zip(inp["r"], inp["p"], inp["j"], losses, strict=True)
    par = np.stack([dyn.pack_parameters(r, p, j, leg_damping=b, hip_torque=(-t, t))
                    for r, p, j, (b, t) in rows])  # fmt: skip
    apex = np.stack([inp[q] for q in ("y", "theta", "xdot", "thetadot")], axis=1)
    gtd = np.stack([inp["gamma_back"], inp["gamma_front"]], axis=1)
    _, ref, _, ref_status, ref_phases, _ = map_apex(par, apex, gtd, rtol=1e-14, atol=1e-14)
    _, info, _, status, phases, _ = map_apex(par, apex, gtd, rtol=tol, atol=tol)
    same = (status == 0) & (ref_status == 0) & np.all(phases == ref_phases, axis=1)
    assert same.sum() > 150
    events = np.r_[k.I_TD : k.I_TD + 2, k.I_LO : k.I_LO + 2]
    error = np.nanmax(np.abs(info[same][:, events] - ref[same][:, events]), axis=1)
    assert np.mean(error > 100 * tol) < 0.01
