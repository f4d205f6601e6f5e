"""Losses along passive gaits, cost of locomotion, hip torque and speed."""

import json
import math

import numpy as np
import pytest

import quadbound as qb
from quadbound.energetics import GROUND_ASYMPTOTIC_BELOW, Losses, energetics
from quadbound.gait import _kernel as k
from quadbound.gait.stride import map_apex
from quadbound.model import dynamics as dyn
from quadbound.model import units

from .conftest import SHAPE
from .ground_reference import force_squared_integral, ground_loss_reference


@pytest.fixture(scope="module")
def trajectory(gait):
    return qb.simulate(gait.shape, *gait.apex, gait.gamma_back, gait.gamma_front, dt=1e-5)


# --- the loss stride is the passive stride -------------------------------------------------------


def test_extra_states_do_not_change_the_stride(gait):
    gtd = np.array([[gait.gamma_back, gait.gamma_front]])
    plain = map_apex(dyn.pack_parameters(SHAPE.r, SHAPE.p, SHAPE.j)[None], gait.apex[None], gtd)
    par = dyn.pack_parameters(
        SHAPE.r, SHAPE.p, SHAPE.j, ground_stiffness=7.0, ground_time_constant=0.3
    )
    full = map_apex(par[None], gait.apex[None], gtd, n_states=dyn.N_FULL)
    np.testing.assert_allclose(full[0], plain[0], atol=1e-9)  # next apex
    np.testing.assert_allclose(full[1][0, : k.I_STEPS], plain[1][0, : k.I_STEPS], atol=1e-9)
    e = energetics(gait, Losses(0.01, 0.01, 50.0, 0.01))
    assert e.apex_mismatch < 1e-9


# --- ground -----------------------------------------------------------------------------------


@pytest.mark.parametrize(("rg", "tg"), [(50.0, 0.5), (50.0, 0.01), (200.0, 0.002), (1e4, 0.01)])
def test_ground_loss_agrees_with_scipy_on_the_sampled_stance(gait, rg, tg):
    e = energetics(gait, Losses(ground_stiffness=rg, ground_time_constant=tg))
    assert e.ground_method == "integrated"
    for leg in range(2):
        ref = ground_loss_reference(gait, leg, rg, tg)
        assert e.ground_loss_leg[leg] == pytest.approx(ref, rel=1e-8)
    assert e.ground_loss == pytest.approx(sum(e.ground_loss_leg))


def test_pure_damper_ground_dissipates_int_f2_over_bg(gait):
    # r_g -> 0 at fixed b_g: the spring vanishes, lg' = F / b_g, E_g = int F^2 / b_g
    bg = 0.5
    closed = [force_squared_integral(gait, leg) / bg for leg in range(2)]
    errors = []
    for rg in (1e-3, 1e-5):
        e = energetics(gait, Losses(ground_stiffness=rg, ground_time_constant=bg / rg))
        errors.append(abs(e.ground_loss_leg[0] / closed[0] - 1))
        np.testing.assert_allclose(e.ground_loss_leg, closed, rtol=20 * rg)
    assert errors[1] < 0.02 * errors[0]  # the deviation is O(r_g T_s / b_g)


def test_ground_loss_vanishes_as_the_ground_stiffens(gait):
    # at fixed tau_g the loss is exactly proportional to 1 / r_g (the ODE is linear in lg / F)
    tg = 0.002
    values = [
        energetics(gait, Losses(ground_stiffness=rg, ground_time_constant=tg)).ground_loss
        for rg in (10.0, 100.0, 1e3, 1e4, 1e5)
    ]
    assert np.all(np.diff(values) < 0) and values[-1] < 1e-5
    np.testing.assert_allclose(
        np.array(values) * [10, 100, 1e3, 1e4, 1e5], values[0] * 10, rtol=1e-8
    )
    # and tends to the damper moving at lg' = -(r / r_g) ldot: tau_g r^2 / r_g int ldot^2
    base = energetics(gait)
    lead = tg * SHAPE.r**2 / 1e5 * sum(base.viscous_integral)
    assert values[-1] == pytest.approx(lead, rel=10 * tg)


def test_spring_and_rigid_grounds_are_lossless(gait):
    for losses in (Losses(ground_stiffness=30.0), Losses(ground_time_constant=0.1)):
        e = energetics(gait, losses)
        assert e.ground_loss == 0.0 and e.ground_method == "none"


@pytest.mark.parametrize("tg", [1e-3, 1e-4, 1e-5])
def test_asymptotic_ground_loss_is_second_order_accurate(gait, tg):
    losses = Losses(ground_stiffness=50.0, ground_time_constant=tg)
    integrated = energetics(gait, losses, ground="integrate")
    asymptotic = energetics(gait, losses, ground="asymptotic")
    error = abs(asymptotic.ground_loss / integrated.ground_loss - 1)
    assert error < 60 * tg**2  # measured ~44 tau_g^2 (pronk and bound)
    assert energetics(gait, losses).ground_method == "integrated"


def test_auto_takes_the_expansion_where_the_integral_loses_digits(gait):
    # the integral's terms cancel to O(tau_g): its rounding error grows as ~1e-16 / tau_g
    tg = 0.1 * GROUND_ASYMPTOTIC_BELOW
    losses = Losses(ground_stiffness=50.0, ground_time_constant=tg)
    auto = energetics(gait, losses)
    assert auto.ground_method == "asymptotic"
    integrated = energetics(gait, losses, ground="integrate")
    assert auto.ground_loss == pytest.approx(integrated.ground_loss, rel=1e-15 / tg)


# --- leg friction -------------------------------------------------------------------------------


def test_coulomb_loss_is_twice_the_compression_per_stance(gait, trajectory):
    fc = 0.01
    e = energetics(gait, Losses(coulomb=fc))
    for leg in range(2):
        on = (trajectory.phase >> leg) & 1 == 1
        l_min = trajectory.leg_length[on, leg].min()
        assert e.coulomb_loss_leg[leg] == pytest.approx(2 * fc * (1 - l_min), rel=1e-7)
        assert e.min_leg_length[leg] == pytest.approx(l_min, abs=1e-9)
    # the paper's literal f_c* T_s is a different (impulse) number, kept only for comparison
    assert e.coulomb_loss_eq35 == pytest.approx(fc * sum(gait.stance_time))
    assert e.coulomb_loss_eq35 != pytest.approx(sum(e.coulomb_loss_leg), rel=0.05)


def test_viscous_integral_agrees_with_the_trajectory(gait, trajectory):
    e = energetics(gait, Losses(leg_damping=0.02))
    for leg in range(2):
        on = (trajectory.phase >> leg) & 1 == 1
        t, l = trajectory.time[on], trajectory.leg_length[on, leg]
        ldot = np.gradient(l, t)
        ref = np.trapezoid(ldot**2, t)
        assert e.viscous_integral[leg] == pytest.approx(ref, rel=2e-4)
        assert e.viscous_loss_leg[leg] == pytest.approx(0.02 * e.viscous_integral[leg], rel=1e-14)


def test_losses_are_linear_in_the_friction_coefficients(gait):
    one = energetics(gait, Losses(leg_damping=0.01, coulomb=0.004))
    two = energetics(gait, Losses(leg_damping=0.02, coulomb=0.008))
    viscous = energetics(gait, Losses(leg_damping=0.01))
    coulomb = energetics(gait, Losses(coulomb=0.004))
    assert two.mechanical_loss == pytest.approx(2 * one.mechanical_loss, rel=1e-9)
    assert one.mechanical_loss == pytest.approx(
        viscous.mechanical_loss + coulomb.mechanical_loss, rel=1e-9
    )
    assert two.hip_torque == pytest.approx(2 * one.hip_torque, rel=1e-9)
    assert energetics(gait).total_loss == 0.0


def test_totals_cost_and_specific_resistance(gait, trajectory):
    b, fc, rg, tg = 0.01, 0.003, 80.0, 0.01
    e = energetics(gait, Losses(b, fc, rg, tg))
    # each leg's friction from the sampled stride: b* int ldot^2 + f_c* 2 (1 - l_min) (the
    # Coulomb force does f_c* over the compression and again over the extension)
    reference = []
    for leg in range(2):
        on = (trajectory.phase >> leg) & 1 == 1
        t, l = trajectory.time[on], trajectory.leg_length[on, leg]
        viscous = np.trapezoid(np.gradient(l, t) ** 2, t)
        reference.append(b * viscous + fc * 2 * (1 - l.min()))
        assert e.mechanical_loss_leg[leg] == pytest.approx(reference[leg], rel=2e-4)
    assert e.mechanical_loss == pytest.approx(sum(reference), rel=2e-4)
    ground = sum(ground_loss_reference(gait, leg, rg, tg) for leg in range(2))
    assert e.total_loss == pytest.approx(sum(reference) + ground, rel=2e-4)
    assert e.stride_time == pytest.approx(gait.stride_time, abs=1e-9)
    assert e.distance == pytest.approx(gait.distance, abs=1e-9)
    assert e.cost_of_locomotion == pytest.approx(
        e.total_loss / e.stride_time * 2 * SHAPE.p / gait.targets.froude, rel=1e-14
    )
    assert e.specific_resistance == pytest.approx(e.total_loss / e.distance, rel=1e-14)


# --- cost of locomotion is independent of units and size at equal groups -------------------------


def _si_cost(robot, si_losses, height_m, speed):
    apex = units.apex_to_dimensionless(robot, units.ApexStateSI(height_m, 0.0, speed, 0.0))
    fp = qb.find_gait(robot.shape, apex.y, apex.xdot, 0.0, stability=False)
    e = energetics(fp, Losses.from_si(robot, **si_losses))
    si = e.to_si(robot)
    m, g, d = robot.mass, robot.gravity, robot.half_hip_separation
    # eq. (40) from SI numbers only: mean power over (m g) times speed in body lengths (2 d)
    cost = si["mean_power_w"] / (m * g * speed) * 2 * d / robot.leg_length
    resistance = si["total_loss_j"] / (m * g * si["distance_m"])
    return e, si, cost, resistance


def test_cost_of_locomotion_is_the_same_for_geometrically_scaled_robots():
    base = SHAPE.robot(mass=12.0, leg_length=0.25)
    lam, gravity = 3.0, 3.71  # a robot three times larger, on Mars
    scaled = SHAPE.robot(mass=12.0 * lam**3, leg_length=0.25 * lam, gravity=gravity)
    si = {"leg_damping": 25.0, "coulomb": 4.0, "ground_stiffness": 3e4, "ground_damping": 120.0}
    # equal dimensionless groups: b ~ m / sqrt(l0/g), f_c ~ m g, k_g ~ m g / l0, b_g likewise b
    ratio_t = scaled.time_scale / base.time_scale
    ratio_m = scaled.mass / base.mass
    ratio_f = ratio_m * gravity / base.gravity
    si_scaled = {
        "leg_damping": si["leg_damping"] * ratio_m / ratio_t,
        "coulomb": si["coulomb"] * ratio_f,
        "ground_stiffness": si["ground_stiffness"] * ratio_f / lam,
        "ground_damping": si["ground_damping"] * ratio_m / ratio_t,
    }
    height, speed = 1.2 * 0.25, 1.5 * base.speed_scale
    e1, si1, cost1, sr1 = _si_cost(base, si, height, speed)
    e2, si2, cost2, sr2 = _si_cost(
        scaled, si_scaled, height * lam, speed * scaled.speed_scale / base.speed_scale
    )
    assert cost1 == pytest.approx(e1.cost_of_locomotion, rel=1e-12)
    assert cost2 == pytest.approx(cost1, rel=1e-8)
    assert e2.cost_of_locomotion == pytest.approx(e1.cost_of_locomotion, rel=1e-8)
    assert sr2 == pytest.approx(sr1, rel=1e-8)
    assert sr1 == pytest.approx(e1.specific_resistance, rel=1e-12)
    # the SI numbers themselves scale with the robot
    energy_ratio = ratio_f * lam
    assert si2["total_loss_j"] == pytest.approx(si1["total_loss_j"] * energy_ratio, rel=1e-8)
    assert si2["hip_torque_n_m"] == pytest.approx(si1["hip_torque_n_m"] * energy_ratio, rel=1e-8)
    assert si2["hip_speed_max_rad_s"] == pytest.approx(
        si1["hip_speed_max_rad_s"] / ratio_t, rel=1e-8
    )


def test_to_si_checks_the_robot_shape(gait):
    e = energetics(gait, Losses(0.01))
    other = qb.Shape(r=25, p=0.6, j=1.0).robot(mass=10, leg_length=0.3)
    with pytest.raises(qb.ParameterError, match="r = 25"):
        e.to_si(other)


# --- hip demand ---------------------------------------------------------------------------------


def test_hip_torque_injects_the_loss(gait):
    e = energetics(gait, Losses(0.01, 0.003, 80.0, 0.01))
    assert e.virtual_hip_torque * sum(abs(v) for v in e.hip_rotation) == pytest.approx(
        e.total_loss, rel=1e-14
    )
    assert e.hip_torque == pytest.approx(0.5 * e.virtual_hip_torque, rel=1e-15)
    # legs sweep back relative to the body in stance: clockwise torques on the legs do work
    assert e.hip_torque_sign == (-1.0, -1.0)


def test_hip_rotation_and_speed_agree_with_the_trajectory(gait, trajectory):
    e = energetics(gait, Losses(0.01))
    for leg in range(2):
        on = (trajectory.phase >> leg) & 1 == 1
        phi = trajectory.hip_angle[on, leg]
        t = trajectory.time[on]
        # samples 1e-5 inside the stance: phi moves ~2e-5 per sample
        assert e.hip_rotation[leg] == pytest.approx(phi[-1] - phi[0], abs=5e-5)
        speed = np.abs(np.gradient(phi, t))[2:-2].max()
        assert e.hip_speed_stance[leg] == pytest.approx(speed, rel=2e-9)
    # time-reversal symmetric gaits: both legs rotate alike
    assert e.hip_rotation[0] == pytest.approx(e.hip_rotation[1], rel=1e-9)
    assert e.hip_speed_stance[0] == pytest.approx(e.hip_speed_stance[1], rel=1e-9)


def test_swing_profiles(gait):
    const = energetics(gait, Losses(0.01), swing="constant")
    jerk = energetics(gait, Losses(0.01))
    half = energetics(gait, Losses(0.01), swing_fraction=0.5)
    for leg in range(2):
        swing_time = gait.stride_time - gait.stance_time[leg]
        assert const.swing_time[leg] == pytest.approx(swing_time, abs=1e-9)
        assert const.hip_speed_swing[leg] == pytest.approx(
            abs(const.hip_rotation[leg]) / swing_time, rel=1e-9
        )
        assert jerk.hip_speed_swing[leg] == pytest.approx(15 / 8 * const.hip_speed_swing[leg])
        assert half.hip_speed_swing[leg] == pytest.approx(2 * jerk.hip_speed_swing[leg])
    assert jerk.hip_speed_max == max(*jerk.hip_speed_stance, *jerk.hip_speed_swing)


# --- results and input checks --------------------------------------------------------------------


def test_results_serialise(gait):
    e = energetics(gait, Losses(0.01, 0.002, 60.0, 0.02))
    d = e.to_dict()
    json.dumps(d)
    for key in ("mechanical_loss", "ground_loss", "total_loss", "cost_of_locomotion"):
        assert d[key] == getattr(e, key)
    assert d["mechanical_loss_eq35"] == pytest.approx(e.mechanical_loss_eq35)
    ds = e.to_xarray()
    assert ds["ground_loss_leg"].dims == ("leg",)
    assert float(ds["specific_resistance"]) == e.specific_resistance
    assert ds.attrs["r"] == SHAPE.r


def test_bad_arguments(gait):
    with pytest.raises(qb.ParameterError, match="fixed_point"):
        energetics("gait", Losses())
    failed = qb.find_gait(SHAPE, 0.5, 1.5)  # the apex is below any touchdown height
    assert not failed.ok
    with pytest.raises(qb.ParameterError, match="converged gait"):
        energetics(failed, Losses())
    with pytest.raises(qb.ParameterError, match="losses"):
        energetics(gait, {"leg_damping": 0.1})
    with pytest.raises(qb.ParameterError, match="swing = 'cubic'"):
        energetics(gait, swing="cubic")
    for fraction in (0.0, 1.5, math.nan):
        with pytest.raises(qb.ParameterError, match="swing_fraction"):
            energetics(gait, swing_fraction=fraction)
    with pytest.raises(qb.ParameterError, match="ground = 'exact'"):
        energetics(gait, ground="exact")
