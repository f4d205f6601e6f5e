"""Independent checks of the losses: the ground ODE integrated by scipy on a sampled stance.

The passive stance force F(t) = r (1 - l(t)) of one leg is sampled from ``quadbound.simulate``
(fine dt, plus F = 0 at the exact touchdown and liftoff times), interpolated by a cubic spline,
and b_g lg' + r_g lg = F, lg(0) = 0 is integrated by an implicit method (Radau) together with
the ground work int F lg' dt.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

import quadbound as qb


def stance_force(fp, leg: int, dt: float = 2e-4):
    """(times, force) of leg ``leg`` over its stance in the gait ``fp``, ends included."""
    traj = qb.simulate(fp.shape, *fp.apex, fp.gamma_back, fp.gamma_front, dt=dt)
    on = (traj.phase >> leg) & 1 == 1
    t0, t1 = traj.touchdown_time[0, leg], traj.liftoff_time[0, leg]
    t = np.r_[t0, traj.time[on], t1]
    f = np.r_[0.0, traj.leg_force[on, leg], 0.0]
    keep = np.r_[True, np.diff(t) > 1e-9]
    return t[keep] - t0, f[keep]


def ground_loss_reference(fp, leg: int, ground_stiffness: float, ground_time_constant: float):
    t, f = stance_force(fp, leg)
    force = CubicSpline(t, f)
    rg, bg = ground_stiffness, ground_time_constant * ground_stiffness

    def rhs(_, z):
        ff = force(_)
        lgdot = (ff - rg * z[0]) / bg
        return [lgdot, ff * lgdot]

    sol = solve_ivp(rhs, (0.0, t[-1]), [0.0, 0.0], method="Radau", rtol=1e-11, atol=1e-13)
    return float(sol.y[1, -1])


def force_squared_integral(fp, leg: int) -> float:
    """int F^2 dt over the stance of ``leg`` (spline quadrature)."""
    t, f = stance_force(fp, leg)
    return float(CubicSpline(t, f**2).integrate(0.0, t[-1]))


def active_stance(a, targets, dt: float = 1e-5):
    """Per leg (t_touchdown, t_liftoff, t, l, ldot) along the active orbit ``a`` (an ActiveGait
    with ``targets``): its stride sampled by the kernel with the active gait's parameters
    (friction and constant hip torques), the leg length and rate computed here from the body
    state and the toe, at the samples inside the stance."""
    from quadbound.gait import _kernel as k
    from quadbound.model import dynamics as dyn

    shape, losses, sign, tau = a.shape, a.losses, a.hip_torque_sign, a.virtual_hip_torque
    par = dyn.pack_parameters(
        shape.r,
        shape.p,
        shape.j,
        leg_damping=losses.leg_damping,
        coulomb=losses.coulomb,
        hip_torque=(sign[0] * tau, sign[1] * tau),
    )
    apex = np.array([targets.apex_height, a.theta_apex, targets.froude, targets.pitch_rate])
    gtd = np.array([a.gamma_back, a.gamma_front])
    capacity = int(20.0 / dt) + 16
    rec = (
        np.empty(capacity),
        np.empty((capacity, dyn.N_FULL)),
        np.empty(capacity, np.int8),
        np.zeros(1, np.int64),
    )
    info = np.full((1, k.N_INFO), np.nan)
    phases, nph = np.zeros((1, k.MAX_PHASES), np.int8), np.zeros(1, np.int64)
    status, done = k.simulate_strides(par, apex, gtd, 1, 1e-12, 1e-12, dt, rec, info, phases, nph)
    assert status == k.OK and done == 1
    n = int(rec[3][0])
    time, z, phase = rec[0][:n], rec[1][:n, :6], rec[2][:n].astype(np.int64)
    legs = []
    for leg, side in enumerate((-1.0, 1.0)):
        on = (phase >> leg) & 1 == 1
        x, y, th, xd, yd, thd = z[on].T
        dx = x + side * shape.p * np.cos(th) - info[0, k.I_TOE + leg]
        dy = y + side * shape.p * np.sin(th)
        vx = xd - side * shape.p * np.sin(th) * thd
        vy = yd + side * shape.p * np.cos(th) * thd
        length = np.hypot(dx, dy)
        keep = np.r_[True, np.diff(time[on]) > 1e-9]
        ldot = (dx * vx + dy * vy) / length
        t0, t1 = info[0, k.I_TD + leg], info[0, k.I_LO + leg]
        legs.append((t0, t1, time[on][keep], length[keep], ldot[keep]))
    return legs


def active_losses_reference(a, targets, ground_stiffness=None, ground_time_constant=None):
    """Per leg (viscous, Coulomb, liftoff spring, ground) losses of the active orbit ``a``
    integrated here (splines over the sampled stance; the ground ODE by Radau on the force
    r (1 - l) - b ldot, which needs f_c = 0 for a smooth force)."""
    r, b, fc = a.shape.r, a.losses.leg_damping, a.losses.coulomb
    out = []
    for t0, t1, t, length, ldot in active_stance(a, targets):
        viscous = b * float(CubicSpline(t, ldot**2).integrate(t0, t1))
        coulomb = fc * float(CubicSpline(t, np.abs(ldot)).integrate(t0, t1))
        liftoff = 0.5 * r * (1.0 - float(CubicSpline(t, length)(t1))) ** 2
        ground = np.nan
        if ground_stiffness is not None:
            assert fc == 0.0
            rg, bg = ground_stiffness, ground_time_constant * ground_stiffness
            force = CubicSpline(np.r_[t, t1], np.r_[r * (1.0 - length) - b * ldot, 0.0])

            def rhs(s, z, force=force, rg=rg, bg=bg):
                ff = force(s)
                lgdot = (ff - rg * z[0]) / bg
                return [lgdot, ff * lgdot]

            sol = solve_ivp(rhs, (t0, t1), [0.0, 0.0], method="Radau", rtol=1e-11, atol=1e-13)
            ground = float(sol.y[1, -1])
        out.append((viscous, coulomb, liftoff, ground))
    return out
