"""A bounding robot (the default design's shape) with its template gait, inputs and swing timing
as verify builds them, for the machine model's tests."""

import math

import numpy as np

import quadbound as qb
from quadbound.energetics import Losses
from quadbound.robot import DriveRatings, LegModel, RobotDescription

SHAPE = qb.Shape(25.0, 0.25, 1.0)
MASS, LEG_LENGTH, GRAVITY = 10.0, 0.3585, 9.81
LOSSES = Losses(leg_damping=0.1, ground_stiffness=100.0, ground_time_constant=0.01)


def description(leg_mass=0.005, losses=LOSSES, rotor_inertia=1e-7, **kw):
    rob = SHAPE.robot(MASS, LEG_LENGTH)
    return RobotDescription(
        mass=MASS, inertia=rob.inertia, half_hip_separation=rob.half_hip_separation,
        leg_length=LEG_LENGTH, leg_stiffness=rob.leg_stiffness,
        leg=LegModel.of_robot(MASS, LEG_LENGTH, mass=leg_mass),
        drive=DriveRatings(reduction=88.79, rotor_inertia=rotor_inertia), losses=losses,
        gravity=GRAVITY, **kw,
    )  # fmt: skip


def template_gait():
    """(fixed point, open-loop law, Timing) of the default shape's bound, as verify has them."""
    from quadbound.machine.verify import nominal_law, template_timing

    fp = qb.find_gait(SHAPE, 1.2, 1.5, 1.0)
    law = nominal_law(fp, LOSSES, qb.energetics(fp, LOSSES))
    ts = math.sqrt(LEG_LENGTH / GRAVITY)
    timing = template_timing(SHAPE, law.nominal_apex, law.nominal_inputs, ts)
    return fp, law, timing


def machine_start(desc, gait):
    """(p, start state, inputs) of run.py's first stride from the law's apex."""
    from quadbound.robot import dynamics as dyn

    fp, law, timing = gait
    ts = math.sqrt(desc.leg_length / desc.gravity)
    p = dyn.parameters(desc, stride_time=fp.stride_time)
    s0 = dyn.start_state(law.nominal_apex, law.nominal_inputs, timing.theta_touchdown,
                         np.array(timing.apex_to_touchdown) / ts)  # fmt: skip
    u = dyn.stride_inputs(law.nominal_inputs, law.torque_sign, np.array(timing.swing_time) / ts,
                          timing.theta_touchdown)  # fmt: skip
    return p, s0, u
