"""The machine model's massless-leg limit: the template (quadbound.gait.stride_map).

The machine reduces to the template with: a rigid ground, toes that stick (infinite friction), no
leg damping, a point toe (radius 1e-10 l0), no rotor inertia, no hip torque in stance and the
template's swing (dynamics.parameters(placed_swing=True): the swing leg placed at its touchdown
angle at liftoff and held there by its hip; the run.py servo, whose reference moves with its
re-aimed touchdown, misses the angle by ~3e-3 rad whatever the leg's mass), and legs of mass m ->
0 (inertia and foot in proportion: 0.2 m l0^2, the foot 15 % of the leg).

Measured from the template's fixed point (r 25, p 0.25, j 1; apex 1.2, Fr 1.5, pitch rate 1) at
m = 4e-4 / 2^k, k = 0..6: every stride's apex difference is first order, on branches: (1.4625,
-2.1321, -1.4695, -4.942) m at 2e-4 to 2.5e-5, others at one mass each (coefficients 1.67 at
4e-4 and 6.25e-6, 1.93 at 1.25e-5); the main branch's quadratic through its three lightest
extrapolates to m = 0 at 2.3e-10. Which branch a mass takes is not smooth in m: the unsprung
foot (15 % of the leg, undamped) bounces on its slide limit in flight at a period ~ sqrt(m), and
at the front leg's liftoff its slide reaches the limit either with the liftoff (the others) or
1.7e-3 later (the main branch); the step sequence moves it too (a step control that does not
grow the step after an event put three of the seven masses on other branches), so the tests group
the strides by branch. The limit is not uniform in the leg's build: with the foot 10 % of the
leg the coefficient wanders (1.9-14.6), at 5 % each toe bounces at touchdown (the leg's inertia
pulls while its spring is at rest) and the error is not O(m); at 2 % a stride falls. Before the
rigid ground's liftoff and touchdown were fixed (_multibody: E_OFF, the events' RIGID_CLEAR,
_settle's hold) every stride here fell: a toe's height on a rigid ground is the solver's drift,
and a leg lifted off in stance when that drift was positive, or a toe released at touchdown
sank through the ground undetected."""

import math

import numpy as np
import pytest

import quadbound as qb
from quadbound.energetics import Losses
from quadbound.robot import DriveRatings, LegModel, RobotDescription
from quadbound.robot import _layout as lay
from quadbound.robot import dynamics as dyn

from ._robot import GRAVITY, LEG_LENGTH, MASS, SHAPE

pytestmark = pytest.mark.slow

FOOT = 0.15  # of the leg's mass
MASSES = tuple(4e-4 / 2.0**k for k in range(7))  # of the robot's, per physical leg
RIGID = Losses(leg_damping=0.0, ground_stiffness=math.inf, ground_time_constant=0.01)


def _template_machine(fraction, foot=None, radius=1e-10):
    rob = SHAPE.robot(MASS, LEG_LENGTH)
    foot = FOOT if foot is None else foot
    leg = LegModel.of_robot(MASS, LEG_LENGTH, mass=fraction, foot_mass=foot, foot_radius=radius)
    return RobotDescription(
        mass=MASS, inertia=rob.inertia, half_hip_separation=rob.half_hip_separation,
        leg_length=LEG_LENGTH, leg_stiffness=rob.leg_stiffness, leg=leg,
        drive=DriveRatings(reduction=1.0, rotor_inertia=0.0), losses=RIGID, gravity=GRAVITY,
    )  # fmt: skip


def _stride(fp, fraction, tol=1e-12, foot=None, radius=1e-10):
    """The machine's stride from the template's fixed point at its touchdown angles."""
    gamma = np.array([fp.gamma_back, fp.gamma_front])
    p = dyn.parameters(_template_machine(fraction, foot, radius), stride_time=fp.stride_time,
                       hip_torque_on=False, placed_swing=True)  # fmt: skip
    p[lay.P_FRIC] = math.inf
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


@pytest.fixture(scope="module")
def strides(template):
    return [_stride(template[0], m) for m in MASSES]


def _branches(template, strides):
    """The strides grouped by their apex difference / m (one branch: the same to 1e-3 as the
    branch's last, the next heavier mass on it; the difference / m moves with m by its
    second-order term, ~14 m on one branch measured, so two masses a factor 8 apart on one
    branch may differ by more), each group's masses in decreasing order."""
    _, ref = template
    groups: list[list[int]] = []
    for k, r in enumerate(strides):
        rate = (r.apex - ref.apex) / MASSES[k]
        for g in groups:
            last = (strides[g[-1]].apex - ref.apex) / MASSES[g[-1]]
            if np.max(np.abs(rate - last)) < 1e-3 * np.max(np.abs(last)):
                g.append(k)
                break
        else:
            groups.append([k])
    return groups


def test_the_massless_limit_is_the_templates_stride_to_first_order(template, strides):
    """Each stride completes, its apex and touchdown times within 6 m of the template's (the
    largest coefficient measured 4.94), and a branch (the same apex difference / m to 1e-3)
    holds at least three of the masses (measured: four of seven)."""
    _, ref = template
    for m, r in zip(MASSES, strides, strict=True):
        assert r.status == lay.ST_OK
        assert np.max(np.abs(r.apex - ref.apex)) < 6.0 * m
        assert np.max(np.abs(r.touchdown - ref.touchdown_time)) < 6.0 * m
    assert max(len(g) for g in _branches(template, strides)) >= 3


def test_the_extrapolated_limit_is_the_template_at_1e_9(template, strides):
    """On each branch of three masses or more, the quadratic through its three lightest
    extrapolated to m = 0 (measured 2.3e-10): the template's stride map (its tolerance
    3e-11, ~2e-9 against a tight reference) at 1e-9."""
    _, ref = template
    fitted = 0
    for g in _branches(template, strides):
        if len(g) < 3:
            continue
        k = g[-3:]
        m = np.asarray([MASSES[j] for j in k])
        V = np.vander(m, 3, increasing=True)  # a + b m + c m^2
        limit = np.linalg.solve(V, np.asarray([strides[j].apex for j in k]))[0]
        assert np.max(np.abs(limit - ref.apex)) < 1e-9
        fitted += 1
    assert fitted >= 1


@pytest.mark.parametrize("fraction", [1e-4, 1e-5])
def test_a_lighter_foot_lands_and_stays_near_the_template(template, fraction):
    """The foot 10 % of the leg: at touchdown the leg's inertia pulls on the toe while its spring
    is at rest, and released the toe would sink (it is held: _settle); the toe's radius 1e-6 l0;
    within 20 m (measured 3.7 and 1.9 m). (With the radius 1e-10 the stride at 1e-4 falls: not
    diagnosed.)"""
    fp, ref = template
    r = _stride(fp, fraction, foot=0.1, radius=1e-6)
    assert r.status == lay.ST_OK
    assert np.max(np.abs(r.apex - ref.apex)) < 20.0 * fraction
