"""Hip kinematics of one stride (passive or active): exact states at the touchdown and liftoff
events, the hip rotation of each stance and the largest hip speed in stance.

The stride is sampled once by the compiled kernel (states from its 7th-order dense output every
``dt``). The kernel does not return the states at the events, so each event state is rebuilt by
a short classical Runge-Kutta integration (step <= RK_STEP) of the body equations (the full
model, ``stance_rhs``) from the last
sample (or the previous event) before it, with the contact set of that interval: over at most
one sample interval, the error is ~ RK_STEP^4 * dt * |d^5 s / dt^5| ~ 1e-12 for the paper's
stiffnesses. Flight is ballistic and RK4 integrates it exactly.

The largest |phidot| in a stance is the largest of the sampled values and the event values;
an interior peak is refined by the vertex of the parabola through the largest sample and its
neighbours, then by the vertex through three exact (RK4) states 0.05 dt apart around it
(the first parabola alone is off by ~1e-6 of the peak at dt = 0.005).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..gait import _kernel as k
from ..model import dynamics as dyn

RK_STEP = 5e-4
SAMPLE_DT = 0.005
REFINE = 0.05  # spacing of the second parabola, in sample steps

# events in the order of the kernel's info layout: touchdown back, front, liftoff back, front
TD, LO = 0, 2
# per-leg outputs of stride_kinematics
OUT_SPEED, OUT_LMIN, OUT_PEAK, OUT_PHI_TD, OUT_PHI_LO, OUT_LDOT_TD, OUT_LDOT_LO, OUT_L_LO = range(8)
N_LEG_OUT = 8


@njit(cache=True, error_model="numpy")
def _rk4(s, duration, par, contact, toes):
    """Advance the body state s (6,) by ``duration`` >= 0 in place (full model, stance_rhs)."""
    if duration <= 0.0:
        return
    n = max(1, int(math.ceil(duration / RK_STEP)))
    h = duration / n
    kk = np.empty((4, dyn.N_BODY))
    tmp = np.empty(dyn.N_BODY)
    # non-literal rows and size: one compiled stance_rhs (the kernel's) serves all four calls
    nb = np.int64(dyn.N_BODY)
    for _ in range(n):
        dyn.stance_rhs(s, kk, np.int64(0), nb, par, contact, toes)
        for q in range(6):
            tmp[q] = s[q] + 0.5 * h * kk[0, q]
        dyn.stance_rhs(tmp, kk, np.int64(1), nb, par, contact, toes)
        for q in range(6):
            tmp[q] = s[q] + 0.5 * h * kk[1, q]
        dyn.stance_rhs(tmp, kk, np.int64(2), nb, par, contact, toes)
        for q in range(6):
            tmp[q] = s[q] + h * kk[2, q]
        dyn.stance_rhs(tmp, kk, np.int64(3), nb, par, contact, toes)
        for q in range(6):
            s[q] += h * (kk[0, q] + 2.0 * kk[1, q] + 2.0 * kk[2, q] + kk[3, q]) / 6.0


@njit(cache=True, error_model="numpy")
def _leg(s, p, i, toe):
    """(l, ldot, gamma, phidot) of leg i with its toe at ``toe``."""
    sp = (-1.0 if i == 0 else 1.0) * p
    c, sn = math.cos(s[2]), math.sin(s[2])
    dx = s[0] + sp * c - toe
    dy = s[1] + sp * sn
    vx = s[3] - sp * sn * s[5]
    vy = s[4] + sp * c * s[5]
    l2 = dx * dx + dy * dy
    l = math.sqrt(l2)
    return l, (dx * vx + dy * vy) / l, math.atan2(-dx, dy), (dx * vy - dy * vx) / l2 - s[5]


@njit(cache=True, error_model="numpy")
def _vertex(fm, f0, fp):
    """Extreme value of the parabola through three equally spaced values (f0 the middle)."""
    den = fp - 2.0 * f0 + fm
    if den == 0.0:
        return f0
    return f0 - (fp - fm) ** 2 / (8.0 * den)


@njit(cache=True, error_model="numpy")
def _refine_peak(rec_t, rec_s, phase, kk, par, toes, i, f0, which):
    """Extreme of _leg(...)[which] (3: phidot, 0: l) of leg i near sample kk: parabola vertex on
    the samples, then again on three exact states REFINE sample steps apart around it."""
    contact = np.zeros(2, np.int64)
    contact[0] = phase & 1
    contact[1] = (phase >> 1) & 1
    p = par[dyn.P_P]
    fm = _leg(rec_s[kk - 1], p, i, toes[i])[which]
    fp = _leg(rec_s[kk + 1], p, i, toes[i])[which]
    dt = rec_t[kk + 1] - rec_t[kk]
    den = fp - 2.0 * f0 + fm
    if den == 0.0:
        return f0
    x = 0.5 * (fm - fp) / den  # vertex offset in sample steps, |x| <= 1/2 at a local peak
    if not (-0.5 <= x <= 0.5):
        return _vertex(fm, f0, fp)
    base = kk if x - REFINE >= 0.0 else kk - 1
    t_mid = (kk - base + x) * dt  # from sample ``base``
    h = REFINE * dt
    # chained: base sample -> t_mid - h -> t_mid -> t_mid + h
    st = rec_s[base, :6].copy()
    _rk4(st, t_mid - h, par, contact, toes)
    gm = _leg(st, p, i, toes[i])[which]
    _rk4(st, h, par, contact, toes)
    g0 = _leg(st, p, i, toes[i])[which]
    _rk4(st, h, par, contact, toes)
    gp = _leg(st, p, i, toes[i])[which]
    return _vertex(gm, g0, gp)


@njit(cache=True, error_model="numpy")
def _last_at_or_before(t, count, te):
    """np.searchsorted(t[:count], te, side="right") - 1 for sorted t, by bisection (faster to
    compile)."""
    lo, hi = 0, count
    while lo < hi:
        mid = (lo + hi) // 2
        if t[mid] <= te:
            lo = mid + 1
        else:
            hi = mid
    return lo - 1


@njit(cache=True, error_model="numpy")
def _stable_order(v):
    """np.argsort(v, kind="mergesort") of a short array, by insertion (much faster to compile)."""
    order = np.arange(v.shape[0])
    for a in range(1, v.shape[0]):
        e = order[a]
        b = a
        while b > 0 and v[order[b - 1]] > v[e]:
            order[b] = order[b - 1]
            b -= 1
        order[b] = e
    return order


@njit(cache=True, error_model="numpy")
def stride_kinematics(rec_t, rec_s, rec_phase, count, par, events, toes, ev_state, leg_out):
    """Event states and stance extremes of one sampled passive stride.

    ``events`` (4,): touchdown times (back, front) then liftoff times; ``toes`` (2,). Fills
    ``ev_state`` (4, 6) with the body state at each event and ``leg_out`` (2, N_LEG_OUT) per
    leg (columns OUT_*).
    """
    p = par[dyn.P_P]
    order = _stable_order(events)
    contact = np.zeros(2, np.int64)
    prev_t = -1.0
    prev = np.empty(6)
    s = np.empty(6)
    for e in order:
        te = events[e]
        kk = _last_at_or_before(rec_t, count, te)
        if kk < 0 or prev_t >= rec_t[kk]:
            t0 = prev_t
            for q in range(6):
                s[q] = prev[q]
        else:
            t0 = rec_t[kk]
            for q in range(6):
                s[q] = rec_s[kk, q]
        _rk4(s, te - t0, par, contact, toes)
        for q in range(6):
            ev_state[e, q] = s[q]
            prev[q] = s[q]
        prev_t = te
        leg = e % 2
        contact[leg] = 1 if e < LO else 0
    for i in range(2):
        best = -1.0
        best_k = np.int64(-1)  # not a literal: calls below are typed once, for int64
        lmin = math.inf
        lmin_k = np.int64(-1)
        for kk in range(count):
            if (rec_phase[kk] >> i) & 1:
                l, _, _, phid = _leg(rec_s[kk], p, i, toes[i])
                if abs(phid) > best:
                    best, best_k = abs(phid), kk
                if l < lmin:
                    lmin, lmin_k = l, kk
        peak = 0.0
        if best_k >= 0:
            peak = _leg(rec_s[best_k], p, i, toes[i])[3]
            if (
                0 < best_k < count - 1
                and (rec_phase[best_k - 1] >> i) & 1
                and (rec_phase[best_k + 1] >> i) & 1
            ):
                peak = _refine_peak(
                    rec_t, rec_s, rec_phase[best_k], best_k, par, toes, i, peak, np.int64(3)
                )
                best = abs(peak)
            if (
                0 < lmin_k < count - 1
                and (rec_phase[lmin_k - 1] >> i) & 1
                and (rec_phase[lmin_k + 1] >> i) & 1
            ):
                lmin = _refine_peak(
                    rec_t, rec_s, rec_phase[lmin_k], lmin_k, par, toes, i, lmin, np.int64(0)
                )
        for e in (TD + i, LO + i):
            phid = _leg(ev_state[e], p, i, toes[i])[3]
            if abs(phid) > best:
                best, peak = abs(phid), phid
        leg_out[i, OUT_SPEED] = best
        leg_out[i, OUT_LMIN] = lmin
        leg_out[i, OUT_PEAK] = peak
        l_td, ldot_td, g_td, _ = _leg(ev_state[TD + i], p, i, toes[i])
        l_lo, ldot_lo, g_lo, _ = _leg(ev_state[LO + i], p, i, toes[i])
        leg_out[i, OUT_PHI_TD] = g_td - ev_state[TD + i, 2]
        leg_out[i, OUT_PHI_LO] = g_lo - ev_state[LO + i, 2]
        leg_out[i, OUT_LDOT_TD] = ldot_td
        leg_out[i, OUT_LDOT_LO] = ldot_lo
        leg_out[i, OUT_L_LO] = l_lo


def sample_stride(par, apex, gtd, stride_time, *, dt=SAMPLE_DT, rtol, atol):
    """One stride sampled every dt by the kernel: (status, info, (t, s, phase, count))."""
    capacity = int(stride_time / dt) + 32
    while True:
        rec = (
            np.empty(capacity),
            np.empty((capacity, dyn.N_FULL)),
            np.empty(capacity, np.int8),
            np.zeros(1, np.int64),
        )
        info = np.full((1, k.N_INFO), np.nan)
        phases = np.zeros((1, k.MAX_PHASES), np.int8)
        nph = np.zeros(1, np.int64)
        status, _ = k.simulate_strides(par, apex, gtd, 1, rtol, atol, dt, rec, info, phases, nph)
        if status != k.RECORD_FULL:
            return status, info[0], rec
        capacity *= 4


def hip_kinematics(par, apex, gtd, stride_time, *, dt=SAMPLE_DT, rtol, atol):
    """Per-leg stance kinematics of the stride (model ``par``) from ``apex`` at angles ``gtd``.

    Returns a dict of arrays: event states (4, 6) (touchdown back/front, liftoff back/front),
    hip angle phi = gamma - theta at touchdown and liftoff (2,), ldot at touchdown and liftoff,
    the largest |phidot| in stance, the shortest leg, and the kernel's status and info.
    """
    status, info, rec = sample_stride(par, apex, gtd, stride_time, dt=dt, rtol=rtol, atol=atol)
    if status != k.OK:
        return {"status": int(status)}
    events = np.r_[info[k.I_TD : k.I_TD + 2], info[k.I_LO : k.I_LO + 2]]
    toes = np.ascontiguousarray(info[k.I_TOE : k.I_TOE + 2])
    ev_state = np.empty((4, 6))
    leg_out = np.empty((2, N_LEG_OUT))
    t, s, phase, count = rec
    stride_kinematics(t, s, phase, int(count[0]), par, events, toes, ev_state, leg_out)
    return {
        "status": int(status),
        "info": info,
        "event_state": ev_state,
        "hip_angle_touchdown": leg_out[:, OUT_PHI_TD],
        "hip_angle_liftoff": leg_out[:, OUT_PHI_LO],
        "ldot_touchdown": leg_out[:, OUT_LDOT_TD],
        "ldot_liftoff": leg_out[:, OUT_LDOT_LO],
        "length_liftoff": leg_out[:, OUT_L_LO],
        "hip_speed_stance": leg_out[:, OUT_SPEED],
        "hip_speed_peak": leg_out[:, OUT_PEAK],
        "min_leg_length": leg_out[:, OUT_LMIN],
    }
