"""The hips' laws in flight, compiled: the drive's torque limits (HipLimits.clip) and the swing
servo (machine/servo.py's SwingServo, run.py's profile swing, in continuous time), as the
right-hand side (_multibody.py) calls them."""

from __future__ import annotations

import math

from numba import njit

from ..energetics._profile import _carry, _minimum_jerk
from ..numerics import LEAF as _LEAF
from ._layout import (
    A_RATE,
    A_TTD,
    I_THB,
    I_UB,
    M_BALL,
    M_RST,
    NQ,
    P_D,
    P_G,
    P_L0,
    P_PEAK,
    P_RHO,
    P_STALL,
    P_SVA,
    P_SVI,
    P_SVM,
    P_W0,
    P_WSW,
    S_CARRY,
    S_PHILO,
    S_SWITCH,
    S_TNOM,
    W_TRIG,
    Y_AF,
    Y_SV,
)


@njit(cache=True, **_LEAF)
def clip(p, tau, w):
    """HipLimits.clip: the peak torque and, when motoring, the torque-speed line."""
    lim = p[P_PEAK]
    if tau * w > 0.0 and math.isfinite(p[P_W0]):
        lim = min(lim, max(p[P_STALL] * (1.0 - abs(w) / p[P_W0]), 0.0))
    return min(max(tau, -lim), lim)


@njit(cache=True)
def switch_blend(t, t_switch, t_landing):
    """The share of the ballistic prediction in the swing servo's target at time t: the
    minimum-jerk move from 0 at the switch (t_switch: the other leg's liftoff) to 1 at the
    predicted touchdown, so that the reference keeps its position, speed and acceleration
    where the prediction takes over (the nominal swing's end may lie far from it)."""
    if t_landing <= t_switch:
        return 1.0
    x = (t - t_switch) / (t_landing - t_switch)
    if x >= 1.0:
        return 1.0
    if x <= 0.0:
        return 0.0
    return _minimum_jerk(x)[0]


@njit(cache=True, **_LEAF)
def _servo(t, y, p, md, fs, inp, i, aux, S):
    """SwingServo.torque of leg i (run.py's profile swing), in continuous time: the progress
    rate (1 - s) / (t_td - t) goes to aux[A_RATE + i], the touchdown time to aux[A_TTD + i]
    (the workspace S's sines and cosines, W_TRIG, at y)."""
    th, thd, vz = y[2], y[NQ + 2], y[NQ + 1]
    si = -1.0 if i == 0 else 1.0
    h = si * p[P_D]
    st, ct = S[W_TRIG, 0], S[W_TRIG, 1]
    cmd = inp[I_UB + i]
    g = p[P_G]
    flying = md[M_RST] == 0 and md[M_RST + 1] == 0
    land = math.inf
    if flying and md[M_BALL + i] != 0:
        c = y[1] + h * st - (p[P_L0] - p[P_RHO]) * math.cos(cmd) - p[P_RHO]
        if c > 0.0:
            b = vz + h * ct * thd
            land = (b + math.sqrt(b * b + 2.0 * g * c)) / g
    t_td = fs[S_TNOM - S_PHILO + i]
    th_td = inp[I_THB + i]
    if land < math.inf:  # the prediction blended in from the nominal one since the switch
        t0 = fs[S_SWITCH - S_PHILO + i]
        b = switch_blend(t, t0, t + land)
        t_td += b * (t + land - t_td)
        th_td += b * (th + thd * land - th_td)
    aux[A_TTD + i] = t_td
    s = y[Y_SV + i]
    left = t_td - t
    rate = (1.0 - s) / left if (left > 0.0 and s < 1.0) else 0.0
    aux[A_RATE + i] = rate
    q, qd, qdd = _minimum_jerk(s)
    c, cd, cdd = _carry(s)
    phi_lo, carry = fs[i], fs[S_CARRY - S_PHILO + i]
    rise = (cmd - th_td) - phi_lo
    ref = phi_lo + rise * q + carry * c
    speed = (rise * qd + carry * cd) * rate
    acc = (rise * qdd + carry * cdd) * rate * rate
    xdd, zdd, thdd = y[Y_AF], y[Y_AF + 1], y[Y_AF + 2]
    ax = xdd - thdd * h * st - thd * thd * h * ct
    az = zdd + thdd * h * ct - thd * thd * h * st
    ff = (
        p[P_SVI] * (acc + thdd)
        + p[P_SVA] * acc
        + p[P_SVM] * (S[W_TRIG, 2 + 2 * i] * (az + g) + S[W_TRIG, 3 + 2 * i] * ax)
    )
    total = p[P_SVI] + p[P_SVA]
    w = p[P_WSW]
    return ff + total * w * w * (ref - y[3 + 2 * i]) + 2.0 * total * w * (speed - y[NQ + 3 + 2 * i])
