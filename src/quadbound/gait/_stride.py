"""One stride (compiled): from a flight apex through one stance of each leg to the next apex.

docs/conventions.md#stride. The phases alternate between flight (_flight.py) and stance
(_stance.py) at the legs' touchdowns and liftoffs, applied here.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..model.dynamics import hip_height, leg_terms, side
from ..model.layout import (
    EV_COLLAPSE,
    EV_HIP_GROUND,
    EV_LIFTOFF,
    EV_TOUCHDOWN,
    I_DIST,
    I_GLO,
    I_LO,
    I_RECORD,
    I_STEPS,
    I_TD,
    I_TIME,
    I_TOE,
    IW_CONTACT,
    IW_EV,
    IW_LEGS,
    LG,
    N_BODY,
    N_EV_KINDS,
    N_EVENTS,
    N_INFO,
    N_LEGS,
    P_P,
    P_R,
    TH,
    W_LEGS,
    W_YTMP,
    WL_CTD,
    WL_T_LEG,
    WL_TOE,
    X,
)
from ..numerics import FAST as _FAST
from ..numerics import LEAF as _LEAF
from ._codes import (
    APEX_BELOW_TOUCHDOWN,
    BAD_ANGLE,
    DONE,
    FLIGHT,
    HIP_GROUND,
    IN_STANCE,
    INVALID_INPUT,
    LEG_COLLAPSED,
    MAX_PHASES,
    OK,
    PENDING,
    RECORD_FULL,
    TOO_MANY_PHASES,
    TOUCHDOWN_EXTENDING,
)
from ._flight import flight
from ._record import record
from ._sensitivity import flight_jump
from ._stance import stance
from ._stance_models import PASSIVE


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _touch_down(s, par, gtd, i, legs, contact, toe, t, info):
    """Place the toe of leg i; fail if the leg would be extending (it could bear no load)."""
    p = par[P_P]
    toe[i] = s[X] + side(i) * p * math.cos(s[TH]) + math.sin(gtd[i])
    legs[i] = IN_STANCE
    contact[i] = True
    s[LG + i] = 0.0
    info[I_TD + i] = t
    info[I_TOE + i] = toe[i]
    c, sn = math.cos(s[TH]), math.sin(s[TH])
    ldot = leg_terms(s, par, i, toe[i], c, sn)[3]
    return ldot < 0.0


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _lift_off(s, par, i, legs, contact, toe, t, info):
    c, sn = math.cos(s[TH]), math.sin(s[TH])
    dx, dy, _, _, _, _ = leg_terms(s, par, i, toe[i], c, sn)
    legs[i] = DONE
    contact[i] = False
    info[I_LO + i] = t
    info[I_GLO + i] = math.atan2(-dx, dy)


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def check_apex(s, par, gtd):
    """Status of an apex state as the start of a stride."""
    for q in range(N_BODY):
        if not math.isfinite(s[q]):
            return INVALID_INPUT
    for i in range(N_LEGS):
        if not math.isfinite(gtd[i]):
            return INVALID_INPUT
        if abs(gtd[i]) >= 0.5 * math.pi:
            return BAD_ANGLE
        if hip_height(s, par[P_P], i) <= math.cos(gtd[i]):
            return APEX_BELOW_TOUCHDOWN
    return OK


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def _begin(s, par, gtd, t0, dt_rec, rec, work, iwork, info, phases):
    """Start a stride at apex s: reset the legs and results; (status, number of phases)."""
    for q in range(N_INFO):
        info[q] = math.nan
    info[I_STEPS] = 0.0
    rec_t, rec_s, rec_phase, rec_n = rec
    info[I_RECORD] = rec_n[0]
    status = check_apex(s, par, gtd)
    if status != OK:
        return status, 0
    legs = iwork[IW_LEGS : IW_LEGS + N_LEGS]
    contact = iwork[IW_CONTACT : IW_CONTACT + N_LEGS]
    toe = work[W_LEGS, WL_TOE : WL_TOE + N_LEGS]
    ctd = work[W_LEGS, WL_CTD : WL_CTD + N_LEGS]
    for i in range(N_LEGS):
        legs[i] = PENDING
        contact[i] = 0
        toe[i] = 0.0
        ctd[i] = math.cos(gtd[i])
    phases[0] = FLIGHT
    if dt_rec > 0.0 and not record(t0, s, np.int64(FLIGHT), rec_t, rec_s, rec_phase, rec_n):
        return RECORD_FULL, 1
    return OK, 1


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _fly(s, n, par, gtd, t0, t, x_start, dt_rec, rec, work, iwork, info, var=None):
    """A flight phase from time t of the stride: (status, time after it, apex reached).

    ``var``: the sensitivities (_sensitivity.py) or None (pruned at compile time).
    """
    legs = iwork[IW_LEGS : IW_LEGS + N_LEGS]
    contact = iwork[IW_CONTACT : IW_CONTACT + N_LEGS]
    toe = work[W_LEGS, WL_TOE : WL_TOE + N_LEGS]
    status, dt, mask, is_apex = flight(
        s,
        n,
        par,
        work[W_LEGS, WL_CTD : WL_CTD + N_LEGS],
        legs,
        t0 + t,
        dt_rec,
        rec,
        work[W_YTMP],
        work[W_LEGS, WL_T_LEG : WL_T_LEG + N_LEGS],
    )
    t += dt
    if status != OK:
        return status, t, False
    if var is not None:
        sens, _, _ = var
        flight_jump(s, dt, mask, is_apex, par, toe, gtd, iwork[IW_EV : IW_EV + N_EVENTS], sens)
    if is_apex:
        info[I_TIME] = t
        info[I_DIST] = s[X] - x_start
        rec_t, rec_s, rec_phase, rec_n = rec
        if dt_rec > 0.0 and not record(t0 + t, s, np.int64(FLIGHT), rec_t, rec_s, rec_phase, rec_n):
            return RECORD_FULL, t, False
        return OK, t, True
    for i in range(N_LEGS):
        if mask & (1 << i) and not _touch_down(s, par, gtd, i, legs, contact, toe, t, info):
            return TOUCHDOWN_EXTENDING, t, False
    return OK, t, False


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def _end_stance(s, par, gtd, t, work, iwork, info):
    """Apply the events that ended a stance phase at time t (``ev`` in iwork); status."""
    legs = iwork[IW_LEGS : IW_LEGS + N_LEGS]
    contact = iwork[IW_CONTACT : IW_CONTACT + N_LEGS]
    ev = iwork[IW_EV : IW_EV + N_EVENTS]
    toe = work[W_LEGS, WL_TOE : WL_TOE + N_LEGS]
    for i in range(N_LEGS):
        if ev[N_EV_KINDS * i + EV_HIP_GROUND]:
            return HIP_GROUND
        if ev[N_EV_KINDS * i + EV_COLLAPSE]:
            return LEG_COLLAPSED
    for i in range(N_LEGS):
        if ev[N_EV_KINDS * i + EV_LIFTOFF]:
            _lift_off(s, par, i, legs, contact, toe, t, info)
    for i in range(N_LEGS):
        if ev[N_EV_KINDS * i + EV_TOUCHDOWN] and not _touch_down(
            s, par, gtd, i, legs, contact, toe, t, info
        ):
            return TOUCHDOWN_EXTENDING
    return OK


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def run_stride(
    model, s, n, par, gtd, rtol, atol, h, t0, dt_rec, rec, work, iwork, info, phases, var
):
    """Advance s (apex state, n entries) by one stride of ``model`` (_stance_models.py) in place.

    Returns (status, number of phases, last step size). ``info`` receives the stride time,
    distance and event data (layout I_*); ``phases`` the phase sequence. With dt_rec > 0 the
    trajectory is sampled every dt_rec into ``rec`` = (times, states, phases, count), with
    dt_rec < 0 every stance step is recorded (_record.py). ``var`` = (sens, swork, gtd): carry
    the sensitivities ``sens`` (layout SN_*, seeded by the caller; passive model only) through
    the stride (_sensitivity.py); None compiles them out.
    """
    status, nph = _begin(s, par, gtd, t0, dt_rec, rec, work, iwork, info, phases)
    if status != OK:
        return status, nph, h
    legs = iwork[IW_LEGS : IW_LEGS + N_LEGS]
    contact = iwork[IW_CONTACT : IW_CONTACT + N_LEGS]
    ctd = work[W_LEGS, WL_CTD : WL_CTD + N_LEGS]
    toe = work[W_LEGS, WL_TOE : WL_TOE + N_LEGS]
    ev = iwork[IW_EV : IW_EV + N_EVENTS]
    x_start = s[X]
    t = 0.0
    while True:
        if not (contact[0] or contact[1]):
            status, t, is_apex = _fly(
                s, n, par, gtd, t0, t, x_start, dt_rec, rec, work, iwork, info, var
            )
            if status != OK or is_apex:
                return status, nph, h
        else:
            status, dt, h, steps = stance(
                model,
                s,
                n,
                par,
                ctd,
                legs,
                contact,
                toe,
                h,
                rtol,
                atol,
                t0 + t,
                dt_rec,
                rec,
                work,
                ev,
                var,
            )
            t += dt
            info[I_STEPS] += steps
            if status == OK:
                status = _end_stance(s, par, gtd, t, work, iwork, info)
            if status != OK:
                return status, nph, h
        if nph >= MAX_PHASES:
            return TOO_MANY_PHASES, nph, h
        phases[nph] = contact[0] + 2 * contact[1]
        nph += 1


# inlined into its callers (numba IR): a compiled wrapper would be one more library over the
# whole stride, optimised and code-generated again (~0.6-1.8 CPU s of a cold compile per tree)
@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def run_passive_stride(
    s, par, gtd, rtol, atol, h, t0, dt_rec, rec, work, iwork, info, phases, var=None
):
    """run_stride of the passive model (body state only, ``par`` without losses or actuation):
    none of the general model's stance code is in its compiled call tree (the solver's stride;
    each compiled caller of the kernel compiles all of its callees)."""
    n = np.int64(N_BODY)  # non-literal: the same compiled flight as the general model's
    return run_stride(
        PASSIVE, s, n, par, gtd, rtol, atol, h, t0, dt_rec, rec, work, iwork, info, phases, var
    )


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def initial_step(par):
    """First trial step of a stride: a small fraction of the stance time scale 1/sqrt(r)."""
    return 0.05 / math.sqrt(par[P_R])
