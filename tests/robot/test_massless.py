"""The machine model's massless-leg limit: the template (quadbound.gait.stride_map).

The machine reduces to the template with: a rigid ground, toes that stick (infinite friction), no
leg damping, a point toe, no rotor inertia, no hip torque in stance and the template's swing
(dynamics.parameters(placed_swing=True): the swing leg placed at its touchdown angle at liftoff
and held there by its hip; the run.py servo, whose reference moves with its re-aimed touchdown,
misses the angle by ~3e-3 rad whatever the leg's mass), and legs of mass m -> 0 (inertia and foot
in proportion).

Measured from the template's fixed point (r 25, p 0.25, j 1; apex 1.2, Fr 1.5, pitch rate 1), the
largest apex difference / m: 3.7 (m = 1e-4), 1.9 (5e-5), 14.6 (2.5e-5), 1.9 (1e-5): first order,
its coefficient erratic (the foot, on its slide limit in flight, leaves it and bounces, undamped:
its phase at touchdown moves the touchdown by O(m)), so no extrapolation to 1e-9. Before the
rigid ground's liftoff and touchdown were fixed (_multibody: E_OFF, _settle) every stride here
fell: the toe's height on a rigid ground is the solver's drift, and a leg compressed by EXTENDED
lifted off in stance, or a toe released at touchdown sank through the ground undetected."""

import math

import numpy as np
import pytest

import quadbound as qb
from quadbound.energetics import Losses
from quadbound.robot import DriveRatings, LegModel, RobotDescription
from quadbound.robot import _multibody as mb
from quadbound.robot import dynamics as dyn

from ._robot import GRAVITY, LEG_LENGTH, MASS, SHAPE

pytestmark = pytest.mark.slow

RIGID = Losses(leg_damping=0.0, ground_stiffness=math.inf, ground_time_constant=0.01)


def _template_machine(fraction):
    rob = SHAPE.robot(MASS, LEG_LENGTH)
    leg = LegModel.of_robot(MASS, LEG_LENGTH, mass=fraction, foot_radius=1e-6)
    return RobotDescription(
        mass=MASS, inertia=rob.inertia, half_hip_separation=rob.half_hip_separation,
        leg_length=LEG_LENGTH, leg_stiffness=rob.leg_stiffness, leg=leg,
        drive=DriveRatings(reduction=1.0, rotor_inertia=0.0), losses=RIGID, gravity=GRAVITY,
    )  # fmt: skip


def _stride(fp, fraction, tol=1e-12):
    """The machine's stride from the template's fixed point at its touchdown angles."""
    gamma = np.array([fp.gamma_back, fp.gamma_front])
    p = dyn.parameters(_template_machine(fraction), stride_time=fp.stride_time,
                       hip_torque_on=False, placed_swing=True)  # fmt: skip
    p[mb.P_FRIC] = math.inf
    td = np.array(fp.touchdown_time)
    theta_td = fp.apex[1] + fp.apex[3] * td  # (each touchdown from a flight: ballistic pitch)
    inputs = [*gamma, 0.0]
    s0 = dyn.start_state(fp.apex, inputs, theta_td, td)
    u = dyn.stride_inputs(inputs, [1.0, -1.0], fp.stride_time - np.array(fp.stance_time),
                          theta_td)  # fmt: skip
    return dyn.machine_stride(p, s0, u, tol)


@pytest.fixture(scope="module")
def template():
    fp = qb.find_gait(SHAPE, 1.2, 1.5, 1.0)
    assert fp.phases == "fl-b-fl-f-fl"
    ref = qb.stride_map(SHAPE, *fp.apex, fp.gamma_back, fp.gamma_front)
    return fp, ref


@pytest.mark.parametrize("fraction", [1e-4, 5e-5, 2.5e-5, 1e-5])
def test_the_massless_limit_is_the_templates_stride(template, fraction):
    """The apex after one stride within 20 m of the template's (measured 1.9-14.6 m), its
    touchdown times within 20 m too."""
    fp, ref = template
    r = _stride(fp, fraction)
    assert r.status == mb.ST_OK
    assert np.max(np.abs(r.apex - ref.apex)) < 20.0 * fraction
    assert np.max(np.abs(r.touchdown - ref.touchdown_time)) < 20.0 * fraction


def test_the_limit_is_first_order(template):
    """From m = 1e-4 to 1e-5 the apex difference falls 10x (measured 19.8x), not less than 5x."""
    fp, ref = template
    e = [np.max(np.abs(_stride(fp, m).apex - ref.apex)) for m in (1e-4, 1e-5)]
    assert e[1] < e[0] / 5.0
