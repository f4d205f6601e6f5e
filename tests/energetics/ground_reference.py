"""Independent check of the ground loss: the ground ODE integrated by scipy on a sampled stance.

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
