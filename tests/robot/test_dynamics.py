"""The machine model's equations against MuJoCo's (robot.xml from the same description) and its
energy bookkeeping; an independent scipy solve of a stance phase against the compiled kernel."""

import math

import mujoco
import numpy as np
import pytest

from quadbound.machine.mjcf import mjcf_spec
from quadbound.robot import _layout as lay
from quadbound.robot import dynamics as dyn

from ._robot import description, machine_start

# the machine model's ~40 s cold compile stays out of `make test`; CI runs these with the
# slow tests
pytestmark = pytest.mark.slow


def _scales(desc):
    L = np.array([1, 1, 0, 0, 1, 0, 1], float) * (desc.leg_length - 1.0) + 1.0  # l0 or 1
    return L, math.sqrt(desc.leg_length / desc.gravity)


@pytest.mark.parametrize("leg", [0.005, 0.03, 0.08])
def test_mass_matrix_and_bias_equal_mujocos(leg):
    """mj_fullM and qfrc_bias at random states (SI) = the model's M and bias, to 1e-12; the
    foot's body_invweight0 (the ground's added mass) too."""
    desc = description(leg)
    p = dyn.parameters(desc)
    m = mjcf_spec(desc).compile()
    d = mujoco.MjData(m)
    assert dyn._foot_invweight(p) / desc.mass == pytest.approx(
        m.body_invweight0[m.body("foot_b").id, 0], rel=1e-12
    )
    L, ts = _scales(desc)
    l0 = desc.leg_length
    rng = np.random.default_rng(1)
    for _ in range(20):
        q = np.array([rng.normal(), 1 + 0.2 * rng.normal(), 0.4 * rng.normal(), rng.normal(),
                      -0.2 * rng.random(), rng.normal(), -0.2 * rng.random()])  # fmt: skip
        qd = 2.0 * rng.normal(size=7)
        d.qpos[:], d.qvel[:] = q * L, qd * L / ts
        mujoco.mj_forward(m, d)
        full = np.zeros((7, 7))
        mujoco.mj_fullM(m, full, d.M) if False else mujoco.mj_fullM(m, d, full)
        M, bias = dyn.mass_matrix(p, q, qd)
        M_si = M * desc.mass * l0**2 / np.outer(L, L)
        b_si = bias * desc.mass * desc.gravity * l0 / L
        assert np.max(np.abs(M_si - full)) <= 1e-12 * np.max(np.abs(full))
        assert np.max(np.abs(b_si - d.qfrc_bias)) <= 1e-12 * np.max(np.abs(d.qfrc_bias))


def test_energy_balance_of_an_active_stride(gait):
    """Over a whole stride with every loss and the hips acting: E1 - E0 = hip work - leg
    damping - ground work - impact losses, to the solver's tolerance."""
    p, s0, u = machine_start(description(0.005), gait)
    r = dyn.machine_stride(p, s0, u, 1e-10)
    assert r.status == lay.ST_OK
    assert r.leg_damping_loss > 0 and r.ground_work.min() > 0 and r.hip_work.sum() != 0
    assert abs(r.balance) < 1e-9


def test_passive_flight_conserves_energy(gait):
    """Hips torque-free (servo off), no touchdown within the time: E1 = E0 to 1e-10."""
    p, s0, u = machine_start(description(0.03), gait)
    p[[lay.P_SVI, lay.P_SVA, lay.P_SVM]] = 0.0
    u[lay.I_TMAX] = 0.3
    r = dyn.machine_stride(p, s0, u, 1e-11)
    assert r.status == lay.ST_TIMEOUT and np.all(np.isnan(r.touchdown))
    assert abs(r.energy[1] - r.energy[0]) < 1e-10
    assert abs(r.state[9] - s0[9]) > 1e-6  # the body's pitch rate changed: legs moved


def _reference_rhs(desc, p, m, d, tau, madd, kg, bg):
    """An independent stance right-hand side (SI): MuJoCo's M and bias, the back toe's normal
    row from mj_jac at the foot's centre, its stick row from mj_jac and mj_jacDot at the toe's
    tip (a point of the foot, rho below its centre on the leg), the front foot on its limit;
    solved as a KKT system with numpy."""
    rho = desc.leg.foot_radius
    foot = m.body("foot_b").id
    k, b = desc.virtual_leg_stiffness, desc.virtual_leg_damping

    def f(t, x):
        d.qpos[:], d.qvel[:] = x[:7], x[7:]
        mujoco.mj_forward(m, d)
        M = np.zeros((7, 7))
        mujoco.mj_fullM(m, d, M)
        Q = -d.qfrc_bias.copy()
        Q[[4, 6]] += -k * x[[4, 6]] - b * x[[11, 13]]
        Q[[3, 5]] += tau
        centre = d.xpos[foot].copy()
        dist = centre[2] - rho
        gam = x[2] + x[3]
        point = centre + rho * np.array([np.sin(gam), 0.0, -np.cos(gam)])  # the toe's tip
        jp, jr = np.zeros((3, 7)), np.zeros((3, 7))
        mujoco.mj_jac(m, d, jp, jr, point, foot)
        jdp, jdr = np.zeros((3, 7)), np.zeros((3, 7))
        mujoco.mj_jacDot(m, d, jdp, jdr, point, foot)
        jc = np.zeros((3, 7))
        mujoco.mj_jac(m, d, jc, jr, centre, foot)
        vz = jc[2] @ x[7:]
        Jn, Jt = jc[2], jp[0]
        Jl = np.eye(7)[6]
        u, ud = -dist, -vz
        A = np.zeros((10, 10))
        A[:7, :7] = M
        rows = [Jn, Jt, Jl]
        for r, J in enumerate(rows):
            A[:7, 7 + r] = -J
            A[7 + r, :7] = J
        A[7, 7] = 1.0 / madd
        # the normal row is MuJoCo's: f_n = k u + b u' - m_add J_n qacc (no J_n-dot term)
        rhs = np.concatenate([Q, [(kg * u + bg * ud) / madd,
                                  -(jdp[0] @ x[7:]), 0.0]])  # fmt: skip
        sol = np.linalg.solve(A, rhs)
        return np.concatenate([x[7:], sol[:7]])

    return f


def test_stance_against_an_independent_scipy_solve(gait):
    """A back stance (toe stuck, soft ground with the added mass, front foot on its limit,
    constant hip torques) from the same state: the kernel at 1e-12 against solve_ivp DOP853 at
    rtol 1e-12 on the reference equations above, over 0.08 time units (before the front foot
    leaves its limit)."""
    from scipy.integrate import solve_ivp

    desc = description(0.03)
    p, s0, u = machine_start(desc, gait)
    p[[lay.P_SVI, lay.P_SVA, lay.P_SVM]] = 0.0  # the flight leg's servo off: its hip torque 0
    p[lay.P_FRIC] = math.inf
    r, rt, ry, _ = dyn.machine_stride(p, s0, u, 1e-10, record=4000)
    t_td = r.touchdown[0]
    k = np.searchsorted(rt, t_td + 0.1)
    state = np.concatenate([ry[k, : lay.Y_W], r.state[lay.Y_W :]])  # a state in the back stance
    state[lay.S_MODE :] = 0
    for flag, val in ((lay.M_GROUND, 1), (lay.M_LOCK + 1, 1), (lay.M_RST, 1), (lay.M_LOADED, 1),
                      (lay.M_ARMED, 1), (lay.M_ARMED + 1, 0)):  # fmt: skip
        state[lay.S_MODE + flag] = val
    state[lay.S_PHILO : lay.S_MODE] = r.state[lay.S_PHILO : lay.S_MODE]
    state[4 + 2] = 0.0
    uu = u.copy()
    uu[lay.I_TMAX] = 0.08
    out, _, _, log = dyn.machine_stride(p, state, uu, 1e-12, record=1)
    assert out.status == lay.ST_TIMEOUT and out.events == 0, log
    L, ts = _scales(desc)
    m = mjcf_spec(desc).compile()
    dd = mujoco.MjData(m)
    tau = np.array([u[lay.I_SB] * u[lay.I_UT], 0.0]) * desc.mass * desc.gravity * desc.leg_length
    f = _reference_rhs(desc, p, m, dd, tau, p[lay.P_MADD] * desc.mass,
                       p[lay.P_KG] * desc.mass * desc.gravity / desc.leg_length,
                       p[lay.P_BG] * desc.mass / ts)  # fmt: skip
    x0 = np.concatenate([state[:7] * L, state[7:14] * L / ts])
    sol = solve_ivp(f, (0, 0.08 * ts), x0, method="DOP853", rtol=1e-12, atol=1e-13)
    x1 = sol.y[:, -1]
    mine = np.concatenate([out.state[:7] * L, out.state[7:14] * L / ts])
    mine[0] += x0[0]  # the kernel starts x at 0
    scale = np.concatenate([np.full(7, 1.0), np.full(7, 1.0 / ts)])
    err = np.max(np.abs(mine - x1) / scale)
    assert err < 1e-8, err


def test_a_stride_whose_arithmetic_fails_is_a_status_not_an_exception():
    """A division by zero inside the compiled stride (planted: the feedforward filter's time
    constant 0) is the stride's status with its reason, one stride or a batch, the others of
    the batch unharmed."""
    from ._robot import template_gait

    p, s0, u = machine_start(description(0.005), template_gait())
    bad = p.copy()
    bad[lay.P_TF] = 0.0
    one = dyn.machine_stride(bad, s0, u, 1e-8)
    assert one.status == lay.ST_RAISED and np.all(np.isnan(one.state))
    assert "division by zero" in dyn.STATUS_REASONS[one.status]
    s1, out = dyn.machine_strides(np.stack([bad, p]), np.stack([s0, s0]), np.stack([u, u]), 1e-8)
    assert out[0, lay.O_STATUS] == lay.ST_RAISED and out[1, lay.O_STATUS] == lay.ST_OK
    assert np.all(np.isfinite(s1[1, : lay.S_MODE]))


@pytest.mark.parametrize("leg", [0.005, 0.03])
def test_a_looser_tolerance_completes_the_stride_near_the_tight_one(gait, leg):
    """From the template's start every tolerance from 1e-4 to 1e-10 completes the stride; from
    1e-5 on its apex is within 2e-4 of the stride at 1e-12 (a tenth of the agreement with
    MuJoCo, test_agreement), within 10 x tol from 1e-8 on (where the orbit's final strides run,
    3e-10, robot/orbit.py). Measured: 0.5 % legs 3.9e-5 at 1e-4, 6.7e-5 at 3e-5, 5.8e-6 at
    1e-5, 7.1e-6 at 1e-6, 1.7e-8 at 1e-8, 7.0e-11 at 1e-10; 3 % 5.1e-3, 2.0e-4, 3.3e-5,
    7.2e-5, 1.1e-8, 2.2e-10. Above 1e-6 the events' timing sets the error, not the tolerance:
    at 1e-4 (the warm-up's, robot/dynamics.py) and 3e-5 a far start's error is a matter of
    which steps straddle which events (of 22 far starts, bench_orbit_robots' robots, 11 did not
    complete at 1e-4 that did at 1e-12; 15 before robot/_stride.py's step rule), so it is not
    asserted there. (At 1e-5 and 5e-6 with 0.5 % legs the step after the back touchdown,
    ten times the last in flight, overflowed in the stiff toe-on-ground mode and was accepted
    as exact: its error norm NaN was taken for 0, the stride's state NaN, status
    "singular".)"""
    p, s0, u = machine_start(description(leg), gait)
    exact = dyn.machine_stride(p, s0, u, 1e-12)
    for tol in (1e-4, 3e-5, 1e-5, 5e-6, 1e-6, 1e-8, 1e-10):
        r = dyn.machine_stride(p, s0, u, tol)
        assert r.status == lay.ST_OK, (tol, dyn.STATUS_REASONS[r.status])
        err = np.max(np.abs(r.apex - exact.apex) / np.maximum(np.abs(exact.apex), 1.0))
        if tol <= 1e-5:
            assert err < (2e-4 if tol > 1e-8 else 10.0 * tol), (tol, err)


def test_a_stride_counts_its_cost(gait):
    """The stride's right-hand sides (O_EVALUATIONS: the benchmarks' host-independent cost): at
    least DOP853's 12 stages for every step tried (accepted or rejected), plus the events'
    searches and restarts; more at a tighter tolerance."""
    p, s0, u = machine_start(description(0.03), gait)
    loose, tight = (dyn.machine_stride(p, s0, u, tol) for tol in (1e-6, 1e-10))
    for r in (loose, tight):
        assert r.status == lay.ST_OK and r.rejected > 0
        assert r.evaluations > 12 * (r.steps + r.rejected) + r.events
    assert tight.evaluations > 2 * loose.evaluations
