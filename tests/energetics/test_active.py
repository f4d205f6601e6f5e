"""The active gait (friction and constant hip torques fed back) against the passive gait."""

import json

import numpy as np
import pytest

from quadbound.energetics import Losses, active_gait, energetics

from .ground_reference import active_losses_reference


@pytest.mark.parametrize(
    "losses",
    [Losses(leg_damping=0.01), Losses(coulomb=0.01), Losses(0.02, 0.005, 60.0, 0.02)],
    ids=["viscous", "coulomb", "all"],
)
def test_hip_work_equals_the_losses_over_the_active_orbit(gait, losses):
    a = active_gait(gait, losses)
    assert a.ok, a.message
    assert a.residual <= 1e-9
    # energy balance from the integrals run alongside the stance (HIPWORK, VISC, PATH)
    assert abs(a.energy_residual) < 5e-8 * max(1.0, a.hip_work / 1e-2)
    assert a.hip_work == pytest.approx(a.mechanical_loss, abs=5e-8)
    # each loss against its own integral over the active stride, sampled and integrated here
    reference = active_losses_reference(a, gait.targets)
    for leg, (viscous, coulomb, liftoff, _) in enumerate(reference):
        assert a.viscous_loss_leg[leg] == pytest.approx(viscous, rel=1e-6, abs=1e-12)
        assert a.coulomb_loss_leg[leg] == pytest.approx(coulomb, rel=1e-6, abs=1e-12)
        assert a.liftoff_loss_leg[leg] == pytest.approx(liftoff, rel=1e-6, abs=1e-12)
    assert a.mechanical_loss == pytest.approx(sum(sum(leg[:3]) for leg in reference), rel=1e-6)
    # the torque per physical hip (two hips per virtual leg) replaces the losses over the
    # rotation of the hips in stance
    rotation = sum(abs(v) for v in a.hip_rotation)
    assert 2 * a.hip_torque * rotation == pytest.approx(a.mechanical_loss, rel=1e-6)
    # a constant torque does tau (phi_lo - phi_td) on each leg. The hip rotation comes from a
    # sampled stride with reconstructed event states; one cold-cache CI run gave a relative
    # difference of 2e-7 here (1e-9 absolute) where warm runs give < 1e-9: see the session note
    for leg in range(2):
        expected = a.hip_torque_sign[leg] * a.virtual_hip_torque * a.hip_rotation[leg]
        assert a.hip_work_leg[leg] == pytest.approx(expected, rel=1e-6)
        assert a.hip_work_leg[leg] > 0
    # the spring energy a leg still holds at liftoff is a second-order loss
    assert sum(a.liftoff_loss_leg) < 0.01 * a.mechanical_loss


def test_zero_losses_give_the_passive_gait(gait):
    a = active_gait(gait, Losses())
    assert a.ok
    assert abs(a.virtual_hip_torque) < 1e-9
    assert a.orbit_distance < 1e-8
    assert abs(a.d_stride_time) < 1e-8


def _fit_slope(x, y):
    return float(np.polyfit(np.log(x), np.log(np.abs(y)), 1)[0])


@pytest.mark.parametrize("kind", ["leg_damping", "coulomb"])
def test_distance_from_the_passive_gait_is_linear_in_the_losses(gait, kind):
    values = np.geomspace(1e-4, 1e-2, 4)
    runs = [active_gait(gait, Losses(**{kind: v})) for v in values]
    assert all(a.ok for a in runs)
    distance = [a.orbit_distance for a in runs]
    assert _fit_slope(values, distance) == pytest.approx(1.0, abs=0.02)
    # measured: the stride time moves at second order (slope ~2)
    assert _fit_slope(values, [a.d_stride_time for a in runs]) > 1.8
    # the torque is O(lambda); the paper's passive estimate of it is off by a relative O(lambda)
    torque = [a.virtual_hip_torque for a in runs]
    assert _fit_slope(values, torque) == pytest.approx(1.0, abs=0.01)
    errors = [a.torque_error for a in runs]
    assert max(abs(e) for e in errors) < 0.05 * values[-1]
    if kind == "leg_damping":  # Coulomb's estimate error is too close to the noise at 1e-4
        assert _fit_slope(values, errors) == pytest.approx(1.0, abs=0.1)


def test_passive_estimate_of_the_torque_is_reported(gait):
    losses = Losses(0.01, 0.002, 50.0, 0.01)
    a = active_gait(gait, losses)
    passive = energetics(gait, losses)
    rotation = sum(abs(v) for v in passive.hip_rotation)
    assert a.hip_torque_estimate == pytest.approx(0.5 * passive.mechanical_loss / rotation)
    # ground compliance is not fed back: its loss along the active orbit is close to the passive one
    assert a.ground_method == "integrated"
    assert a.ground_loss == pytest.approx(passive.ground_loss, rel=0.02)
    assert a.hip_torque_with_ground > a.hip_torque
    assert a.passive_unknowns == tuple(gait.unknowns)


def test_ground_loss_along_the_active_orbit_and_the_torque_that_also_replaces_it(gait):
    """The ground loss is integrated along the active orbit (not the passive one, ~1e-4 away),
    and hip_torque_with_ground, per physical hip, does work equal to all the losses."""
    rg, tg = 60.0, 0.02
    a = active_gait(gait, Losses(leg_damping=0.02, ground_stiffness=rg, ground_time_constant=tg))
    assert a.ok and a.ground_method == "integrated"
    reference = active_losses_reference(a, gait.targets, rg, tg)
    ground = sum(leg[3] for leg in reference)
    assert a.ground_loss == pytest.approx(ground, rel=1e-8)
    mechanical = sum(sum(leg[:3]) for leg in reference)
    rotation = sum(abs(v) for v in a.hip_rotation)
    assert 2 * a.hip_torque_with_ground * rotation == pytest.approx(mechanical + ground, rel=1e-6)
    assert 2 * a.hip_torque * rotation == pytest.approx(mechanical, rel=1e-6)


def test_failure_is_a_value(gait):
    a = active_gait(gait, Losses(leg_damping=0.01), max_iterations=0)
    assert not a.ok and a.status == "not converged"
    assert a.message == "too many iterations"
    json.dumps(a.to_dict(), default=str)


def test_to_dict_serialises(gait):
    d = active_gait(gait, Losses(leg_damping=0.005)).to_dict()
    json.dumps(d)
    assert d["ok"] and d["losses"]["leg_damping"] == 0.005
    assert len(d["hip_work_leg"]) == 2
