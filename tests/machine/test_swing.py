"""The swing servo (servo.SwingServo) and the stride law calibrated on MuJoCo's map
(calibrate.py), on the default 10 kg design (tests/machine/design10.json).

Tolerances (measured values in the comments):

* Flight-only tracking: the body held high with its contacts off, each leg swung by the
  minimum-jerk profile (the design's: 0.75 rad in 0.3 s, the size of the design's swing) under
  the drive's limits. The feedforward is the leg's exact inverse dynamics but for the body's
  acceleration, taken one step late and low-passed (3 ms), and the PD (omega_n = 25 / T) takes
  up the rest: measured, the largest error is 5.1e-4 rad (0.07 % of the move), 3.4e-6 rad at
  the end; asserted < 0.5 % of the move and < 1e-4 rad (the margin: another design's leg).
* The calibrated fixed point: Newton on MuJoCo strides stops at |F(x*, u*) - x*|_inf < 2e-3
  or after its iterations; the map itself jumps by up to ~4e-3 where a contact event moves by
  a time step (measured on theta: 3.7e-3), so the residual is asserted < 2e-2, the jump's
  order x5 (measured 1.4e-3 on this design, 1.5e-3 on the current `quadbound design` one).
* The closed loop: from the template's apex the calibrated law brings the apex within 1e-2 of
  MuJoCo's fixed point, the brief's bound (measured from stride 4: 2.3e-3 at stride 10, at
  most 7.0e-3 after it; the stride-to-stride wander is the map's jumps).
"""

import json

import numpy as np
import pytest

from quadbound.energetics._profile import _minimum_jerk
from quadbound.machine.mjcf import write_design_mjcf
from quadbound.machine.model import HIPS, TH, Machine, Z
from quadbound.machine.model import leg_parts as _leg_parts
from quadbound.machine.run import CLEARED
from quadbound.machine.servo import SwingServo
from quadbound.machine.verify import verify
from quadbound.robot.build import description_of, read_design


@pytest.fixture
def machine(design_dir):
    return Machine.from_xml(write_design_mjcf(design_dir))


@pytest.fixture
def limits(design_dir):
    return description_of(read_design(design_dir)).drive.hip_limits()


# the machine law's runs about the model's orbit: MuJoCo at robot.xml's dt 1e-4 agrees with the
# compiled model to ~1 % (to 2e-3 at dt 1.25e-5: tests/robot/test_gait.py)
MACHINE_ORBIT_ERROR = 2e-2


def test_servo_tracks_its_reference_in_flight(machine, limits):
    mj, m, d = machine.mujoco, machine.m, machine.d
    mj.mj_resetData(m, d)
    d.qpos[Z] = 4.0 * machine.l0  # a flight long enough for the swing (no ground reached)
    m.pair_margin[:] = CLEARED
    inertia, armature, moment = _leg_parts(machine)
    omega = 25.0 / 0.38  # SWING_BANDWIDTH / the design's stride time
    start, end, duration = (-0.35, 0.3), (0.4, -0.45), 0.3
    servos = [SwingServo(inertia, armature, moment, omega) for _ in range(2)]
    for i, sv in enumerate(servos):
        d.qpos[HIPS[i]] = start[i]
        sv.start(0.0, start[i], duration, end[i])
    mj.mj_forward(m, d)
    errors, refs = [], []
    for _ in range(int(1.2 * duration / machine.dt)):
        torques = []
        for i, sv in enumerate(servos):
            phi, w = float(d.qpos[HIPS[i]]), float(d.qvel[HIPS[i]])
            theta, thdd = float(d.qpos[TH]), float(d.qacc[TH])
            tau = sv.torque(d.time, machine.dt, phi, w, phi + theta, thdd, 0.0, -machine.g,
                            machine.g)  # fmt: skip
            torques.append(limits.clip(tau, w))
        d.ctrl[:] = np.array(torques) / machine.gear
        mj.mj_step(m, d)
        errors.append([float(d.qpos[HIPS[i]]) - servos[i].ref for i in range(2)])
        refs.append([servos[i].ref for i in range(2)])
    errors, refs = np.abs(np.array(errors)), np.array(refs)
    # the reference is the design's profile: phi_lo + D q(t / T_sw)
    t = (np.arange(len(refs)) + 1) * machine.dt
    q = _minimum_jerk(np.clip(t / duration, 0.0, 1.0))[0]
    for i in range(2):
        expected = start[i] + (end[i] - start[i]) * q
        assert np.max(np.abs(refs[:, i] - expected)) < 1e-3 * abs(end[i] - start[i])
        move = abs(end[i] - start[i])
        assert errors[:, i].max() < 5e-3 * move, errors[:, i].max()
        assert errors[-1, i] < 1e-4
    assert d.qpos[Z] > machine.l0  # still in the air


def _with_leg(design_dir, **leg):
    """The design in ``design_dir`` with its robot description's leg replaced (description_of's
    leg ratios: leg_mass, leg_com, leg_inertia, foot_mass, ...)."""
    from quadbound.serialize import json_safe

    sheet = read_design(design_dir)
    sheet["robot"] = json_safe(description_of(sheet, **leg).to_dict())
    (design_dir / "design.json").write_text(json.dumps(sheet))
    return design_dir


def _split_leg_design(design_dir):
    """The default design with its legs' mass half at the hip and half in the foot (the leg of
    robot.xml before the robot description): the 4-state law on MuJoCo's map settles there."""
    from .conftest import split_leg

    sheet = read_design(design_dir)
    ratios = split_leg(2 * sheet["leg_mass"] / sheet["robot_mass"])
    names = {"mass": "leg_mass", "com": "leg_com", "inertia": "leg_inertia"}
    return _with_leg(design_dir, **{names.get(k, k): v for k, v in ratios.items()})


@pytest.mark.slow  # MuJoCo runs (~6-22 s): CI's whole suite runs it, `make test` does not
def test_calibrated_law_settles_with_the_default_leg(design_dir):
    """With the leg's mass near the hip (the description's default leg) the legs' swing used to
    carry over from stride to stride (the apex wandered 0.2-1.4 % about the law's fixed point
    while the swing's reference started at rest and the servo braked the leg's liftoff speed at
    once); with the liftoff speed carried into the swing it settles."""
    result = verify(design_dir, 30, figures=False, law_kind="calibrated")
    assert result.strides_completed == 30 and not result.fell
    assert max(result.apex_error_per_stride[9:]) < 1e-2


@pytest.mark.slow  # the orbit's linearisation and a MuJoCo run (9 s)
def test_the_law_is_linearised_on_the_orbits_own_legs(design_dir):
    """The map depends on the legs' state S at apex: Jacobians measured with the S of an earlier
    Newton iterate gave an LQR that over-corrected the pitch (closed-loop multiplier ~ -2: with
    legs of 1 % per leg the robot fell after 6 strides); measured again at the fixed point with
    the orbit's own S the law holds the robot for 30 strides on the designed gait."""
    result = verify(_with_leg(design_dir, leg_mass=0.01), 30, figures=False, law_kind="calibrated")
    assert result.strides_completed == 30 and not result.fell, result.reasons
    assert max(result.apex_error_per_stride[9:]) < 2e-2  # measured 1.6e-2 (1e-2 before the blend)
    result = verify(_with_leg(design_dir, leg_mass=0.01), 30, figures=False)  # the machine law
    assert result.strides_completed == 30 and not result.fell, result.reasons
    assert max(result.apex_error_per_stride[9:]) < MACHINE_ORBIT_ERROR  # measured 1.1e-2
    assert result.on_designed_gait


@pytest.mark.slow  # MuJoCo runs (~6-22 s): CI's whole suite runs it, `make test` does not
def test_calibrated_law_converges_on_the_default_design(design_dir):
    """On the default design's leg (mass near the hip). With the leg's mass split half at the
    hip and half in the foot the 4-unknown calibration no longer converges since the swing
    servo blends its re-aim (residual 0.063 after erratic iterates, 0.45 -> 0.06: the legs'
    state it cannot see carries over); the machine law holds that design (test below)."""
    result = verify(design_dir, 30, figures=False, law_kind="calibrated")
    cal = result.calibration
    assert result.law == "calibrated" and cal is not None
    assert cal["residual_norm"] < 2e-2, cal["residual_history"]
    assert cal["spectral_radius"] < 1.0
    assert result.strides_completed == 30 and not result.fell
    errors = result.apex_error_per_stride
    assert max(errors[9:]) < 1e-2, errors
    assert result.converged_after is not None and result.converged_after <= 10
    # within the drive's limits, or which limit by how much is stated
    if not result.within_limits:
        assert result.limit_violations
        assert all("limit" in v and "(x" in v for v in result.limit_violations)
    # the fixed point keeps the design's apex height, speed and pitch rate (the unknowns are
    # the apex pitch, the touchdown angles and the torque, as the template's)
    x, x0 = np.array(cal["apex"]), np.array(cal["template_apex"])
    assert x[[0, 2, 3]] == pytest.approx(x0[[0, 2, 3]], abs=1e-12)
    assert abs(x[1] - x0[1]) < 0.3
    # the calibration is cached: a second run reads it and reproduces the run
    again = verify(design_dir, 30, figures=False, law_kind="calibrated")
    assert again.calibration["cached"]
    assert again.apex_states == result.apex_states


@pytest.mark.slow  # MuJoCo runs (~6-22 s): CI's whole suite runs it, `make test` does not
def test_the_machine_law_holds_the_split_leg_design(design_dir):
    result = verify(_split_leg_design(design_dir), 30, figures=False)
    assert result.law == "machine" and result.machine_orbit["status"] == "ok"
    assert result.strides_completed == 30 and not result.fell, result.reasons
    errors = result.apex_error_per_stride
    assert max(errors[9:]) < MACHINE_ORBIT_ERROR, errors  # measured 1.5e-2 (the foot's impacts)
    assert result.on_designed_gait
