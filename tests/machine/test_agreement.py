"""MuJoCo against the template: a passive stride from a template fixed point (a pronk and a
bound from find_gait) returns to the template's apex, with light legs, no damping and a rigid
ground, and the error shrinks with the timestep and the leg mass.

Measured (shape r 20, p 0.6, j 1; m 10 kg, l0 0.4 m, toe radius 1e-4 l0; relative error
|apex - apex*|_inf / |apex*|_inf, massless-leg resets of model.passive_stride):

    leg mass / m     1e-2    1e-3    1e-4     (per virtual leg)
    pronk dt 1e-4    3.3e-3  2.8e-4  8.3e-4
    pronk dt 5e-5    3.3e-3  3.2e-4  1.8e-4
    bound dt 1e-4    7.4e-3  7.0e-4  1.8e-3
    bound dt 5e-5    7.2e-3  7.4e-4  3.5e-4

i.e. error ~ c1 m_leg / m + c2 dt^2 / m_foot: the leg-mass term is linear (c1 ~ 0.35 pronk,
~0.7 bound: the foot's momentum, ~1.5 m_foot / m), the contact's penetration term falls as
dt^2 (x5 for dt / 2 at m_leg 1e-4 m, where it dominates)."""

import mujoco
import numpy as np
import pytest

import quadbound as qb
from quadbound.machine.mjcf import mjcf_string
from quadbound.machine.model import Machine, passive_stride, relative_error
from quadbound.robot.build import describe_shape

from .conftest import split_leg

SHAPE = qb.Shape(20.0, 0.6, 1.0)


@pytest.fixture(scope="module", params=[0.0, 1.0], ids=["pronk", "bound"])
def gait(request):
    fp = qb.find_gait(SHAPE, 1.2, 1.5, request.param)
    assert fp.ok
    return fp


def _error(fp, dt, leg_mass):
    robot = describe_shape(SHAPE, 10.0, 0.4, **split_leg(leg_mass, 1e-4))
    machine = Machine(mujoco.MjModel.from_xml_string(mjcf_string(robot, timestep=dt)))
    out = passive_stride(machine, fp.apex, (fp.gamma_back, fp.gamma_front))
    assert out.ok
    # the template's next apex from the same start (the fixed point, to ~1e-11)
    nxt = np.asarray(qb.stride_map(SHAPE, *fp.apex, fp.gamma_back, fp.gamma_front).apex)
    return relative_error(out.apex, nxt.ravel())


def test_agrees_within_1e3(gait):
    assert _error(gait, 5e-5, 1e-4) < 1e-3


def test_error_shrinks_with_the_leg_mass(gait):
    e = [_error(gait, 5e-5, f) for f in (1e-2, 1e-3)]
    assert e[1] < 0.2 * e[0]


def test_error_shrinks_with_the_timestep(gait):
    e = [_error(gait, dt, 1e-4) for dt in (1e-4, 5e-5)]
    assert e[1] < 0.5 * e[0]


def test_physical_run_agrees_too(gait):
    """run.run, the physical robot (no resets: the hip servo places the legs in flight, the
    toes land with their momentum, the hips free in stance): with light legs (1e-4 m) at dt
    5e-5 s it returns within 1e-3 too (measured 2.8e-4 pronk, 8.8e-4 bound; 2.8e-3 for both at
    1e-3 m and dt 1e-4: the foot's landing momentum and the leg's swing inertia)."""
    import math

    from quadbound.machine.run import OpenLoop, run
    from quadbound.robot.description import HipLimits

    robot = describe_shape(SHAPE, 10.0, 0.4, **split_leg(1e-4, 1e-4))
    machine = Machine(mujoco.MjModel.from_xml_string(mjcf_string(robot, timestep=5e-5)))
    law = OpenLoop(np.array([gait.gamma_back, gait.gamma_front, 0.0]), gait.apex)
    free = HipLimits(math.inf, math.inf, math.inf, math.inf)
    # the "hold" servo: the leg at its absolute touchdown angle through the flight, as the
    # template's massless leg (the profile servo swings it on the design's minimum-jerk path)
    out = run(machine, law, 1, free, stride_time=gait.stride_time, hip_torque_on=False,
              swing="hold")  # fmt: skip
    assert not out.fell and out.strides == 1
    assert relative_error(out.apexes[1], gait.apex) < 1e-3
