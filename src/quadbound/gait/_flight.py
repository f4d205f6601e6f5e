"""Flight of a stride (compiled): ballistic, so its events are roots of closed-form functions.

The roots are found by conservative stepping that cannot skip a first crossing
(docs/conventions.md#stride).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..model.dynamics import side
from ..model.layout import N_BODY, N_LEGS, P_P, TH, THD, XD, YD, X, Y
from ..numerics import FAST as _FAST
from ..numerics import LEAF as _LEAF
from ._codes import (
    DONE,
    FLIGHT,
    HIP_GROUND,
    NO_APEX,
    OK,
    PENDING,
    PHASE_TIME_LIMIT,
    RECORD_FULL,
    SIMULTANEOUS,
    TIMEOUT,
)
from ._record import record
from ._trig import rotate as _rotate


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _first_root(y, yd, th, thd, sp, c, t_limit, c0, s0):
    """First t in (0, t_limit] where y + yd t - t^2/2 + sp sin(th + thd t) falls to c, else inf.

    Steps are conservative: with |h''| <= M = 1 + |sp| thd^2 the function cannot reach zero
    before the root of its quadratic lower bound, so no crossing is skipped; near a simple root
    the steps converge quadratically. A final Newton step polishes the root. ``c0, s0``: cos
    and sin of th; those of later iterates are rotated from the last (library calls only for
    turns over 0.25).
    """
    # none where even the concave bound y + yd t - t^2/2 - |sp| stays above c (at its ends)
    if min(y, y + (yd - 0.5 * t_limit) * t_limit) - abs(sp) - c > 1e-13:
        return math.inf
    m = 1.0 + abs(sp) * thd * thd
    t = 0.0
    a, ca, sa = th, c0, s0
    for _ in range(400):
        h = y + yd * t - 0.5 * t * t + sp * sa - c
        hd = yd - t + sp * thd * ca
        if h <= 1e-13:
            break
        t += 2.0 * h / (math.sqrt(hd * hd + 2.0 * m * h) - hd)
        if t > t_limit:
            return math.inf
        ca, sa = _rotate(ca, sa, a, th + thd * t - a)
        a = th + thd * t
    else:
        return math.inf
    if hd < 0.0:
        t -= h / hd
    return t


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def _flight_state(s, t, out):
    out[X] = s[X] + s[XD] * t
    out[Y] = s[Y] + s[YD] * t - 0.5 * t * t
    out[TH] = s[TH] + s[THD] * t
    out[XD] = s[XD]
    out[YD] = s[YD] - t
    out[THD] = s[THD]


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def flight(s, n, par, ctd, legs, t0, dt_rec, rec, tmp, t_leg):
    """Fly from s to the next event; return (status, event time, touchdown mask, is_apex).

    ``ctd``: cos of the touchdown angles (the hip height at touchdown).
    """
    p = par[P_P]
    rec_t, rec_s, rec_phase, rec_n = rec
    all_done = legs[0] == DONE and legs[1] == DONE
    if all_done:
        if s[YD] <= 0.0:
            return NO_APEX, 0.0, 0, False
        t_limit = s[YD]
    else:
        t_limit = PHASE_TIME_LIMIT
    t_td = math.inf
    t_ground = math.inf
    c0, s0 = math.cos(s[TH]), math.sin(s[TH])
    for i in range(N_LEGS):
        c = ctd[i] if legs[i] == PENDING else 0.0
        t_leg[i] = _first_root(s[Y], s[YD], s[TH], s[THD], side(i) * p, c, t_limit, c0, s0)
        if legs[i] == PENDING:
            t_td = min(t_td, t_leg[i])
        else:
            t_ground = min(t_ground, t_leg[i])
    t_event = min(t_td, t_ground)
    is_apex = False
    status = OK
    mask = 0
    if t_ground <= t_event and not math.isinf(t_ground):
        status = HIP_GROUND
    elif math.isinf(t_event):
        if all_done:
            t_event = t_limit
            is_apex = True
        else:
            status = TIMEOUT
            t_event = PHASE_TIME_LIMIT
    else:
        for i in range(N_LEGS):
            if legs[i] == PENDING and t_leg[i] <= t_event + SIMULTANEOUS:
                mask |= 1 << i
    if dt_rec > 0.0:
        k = math.floor(t0 / dt_rec) + 1
        while k * dt_rec - t0 < t_event:
            _flight_state(s, k * dt_rec - t0, tmp)
            for q in range(N_BODY, n):
                tmp[q] = s[q]
            if not record(k * dt_rec, tmp, np.int64(FLIGHT), rec_t, rec_s, rec_phase, rec_n):
                return RECORD_FULL, 0.0, 0, False
            k += 1
    _flight_state(s, t_event, tmp)
    for q in range(N_BODY):
        s[q] = tmp[q]
    if is_apex:
        s[YD] = 0.0
    return status, t_event, mask, is_apex
