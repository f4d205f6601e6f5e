"""The ground mapping (machine/ground.py): a loaded foot's static penetration and its rebound
match the spring-damper k_g, b_g it was given, measured in MuJoCo."""

import math

import mujoco
import pytest
from scipy.integrate import solve_ivp

from quadbound.machine.ground import IMPEDANCE, contact_law, contact_parameters, ground_si

MASS = 2.5  # kg on the foot
RADIUS = 0.002


def _foot(k, b, dt=1e-5, z0=0.0):
    xml = """<mujoco><option timestep="{dt}" gravity="0 0 -9.81" integrator="implicitfast"/>
      <worldbody><geom name="ground" type="plane" size="0 0 1" contype="0" conaffinity="0"/>
      <body name="foot" pos="0 0 {r}"><joint name="z" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="{m}" diaginertia="1e-4 1e-4 1e-4"/>
      <geom name="toe" type="sphere" size="{r}" contype="0" conaffinity="0"/></body></worldbody>
      <contact><pair geom1="toe" geom2="ground" condim="1" solref="{sr}" solimp="{si}"/></contact>
    </mujoco>"""
    fmt = dict(dt=dt, r=RADIUS, m=MASS)
    probe = mujoco.MjModel.from_xml_string(xml.format(sr="0.02 1", si="0.9 0.95 0.001", **fmt))
    w = float(probe.body_invweight0[1, 0])
    solref, solimp = contact_parameters(k, b, w, timestep=dt)
    m = mujoco.MjModel.from_xml_string(
        xml.format(sr=" ".join(map(str, solref)), si=" ".join(map(str, solimp)), **fmt)
    )
    return m, w


def test_inverse_mapping():
    solref, solimp = contact_parameters(3e4, 50.0, 13.3)
    k, b, m_add = contact_law(solref, solimp, 13.3)
    assert k == pytest.approx(3e4) and b == pytest.approx(50.0)
    assert m_add == pytest.approx(IMPEDANCE / (1 - IMPEDANCE) / 13.3)


def test_ground_si_is_the_losses_definition():
    import quadbound as qb

    robot = qb.Shape(25, 0.25, 1).robot(10.0, 0.3585)
    si = qb.Losses(0.1, 0, 100, 0.01).to_si(robot, per="pair")
    k, b = ground_si(100, 0.01, 10.0, 0.3585, 9.81)
    assert k == pytest.approx(si.ground_stiffness_n_per_m)
    assert b == pytest.approx(si.ground_damping_n_s_per_m)


@pytest.mark.parametrize("k", [2e4, 2e5])
def test_static_penetration(k):
    b = 2.0 * math.sqrt(k * MASS)  # critically damped: settles fast
    m, _ = _foot(k, b)
    d = mujoco.MjData(m)
    for _ in range(40000):
        mujoco.mj_step(m, d)
    penetration = -(d.qpos[0])  # the body starts with its bottom at z = 0
    assert penetration == pytest.approx(MASS * 9.81 / k, rel=2e-3)


def _kelvin_voigt_exit(k, b, mass, added, v0):
    """Exit speed of a mass hitting a spring-damper at v0 (down), with gravity on ``mass``;
    ``added``, MuJoCo's added normal mass (ground.py), takes part in the inertia only:
    (mass + added) u'' = mass g - F, F = k u + b u'. The contact force on the body is
    (F mass + g mass added) / (mass + added), >= 0 while the contact holds, i.e. F >= -added g
    (F >= 0 when added = 0); below it the body is in free fall."""

    def f(t, s):
        u, du = s  # penetration, its rate
        force = max(k * u + b * du, -added * 9.81)
        return [du, (mass * 9.81 - force) / (mass + added)]

    def out(t, s):
        return s[0]

    out.terminal, out.direction = True, -1
    sol = solve_ivp(f, (0, 1.0), [0.0, v0], events=out, rtol=1e-10, atol=1e-13, max_step=1e-4)
    return -sol.y_events[0][0][1]


@pytest.mark.parametrize("zeta", [0.0, 0.2])
def test_rebound(zeta):
    k = 2e4
    b = 2 * zeta * math.sqrt(k * MASS)
    m, w = _foot(k, b, dt=1e-5)
    d = mujoco.MjData(m)
    v0 = 1.0
    d.qvel[0] = -v0
    touched = False
    for _ in range(200000):
        mujoco.mj_step(m, d)
        touched |= d.ncon > 0 and d.qpos[0] < -1e-5
        if touched and d.qpos[0] > 0:
            break
    _, _, m_add = contact_law(m.pair_solref[0], m.pair_solimp[0], w)
    expected = _kelvin_voigt_exit(k, b, MASS, m_add, v0)
    assert d.qvel[0] == pytest.approx(expected, rel=1e-3)  # measured 3e-4
    if zeta == 0.0:
        assert d.qvel[0] == pytest.approx(v0, rel=3e-3)  # no loss: it comes back
    else:
        assert d.qvel[0] < 0.7 * v0
