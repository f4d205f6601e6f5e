"""A stance phase (compiled): DOP853 steps with step control to the first event.

The one stance loop of both models, which enter as a StanceModel (_stance_models.py): numba
compiles it once per model. An event is detected on an accepted step by a sign change and
located on the step's 7th-order dense output (_events.py).
"""

from __future__ import annotations

import math

from llvmlite import ir as llvm_ir
from numba import njit, types
from numba.extending import intrinsic

from ..model.layout import (
    EV_LIFTOFF,
    N_DENSE,
    N_EV_KINDS,
    N_EVENTS,
    N_K,
    TH,
    W_F,
    W_F0,
    W_G_NEW,
    W_G_OLD,
    W_K,
    W_YNEW,
    W_YTMP,
)
from ..numerics import FAST as _FAST
from ..numerics import LEAF as _LEAF
from ._codes import (
    MAX_STEPS,
    OK,
    PHASE_TIME_LIMIT,
    RECORD_FULL,
    SIMULTANEOUS,
    STEP_TOO_SMALL,
    TIMEOUT,
    TOUCHDOWN_EXTENDING,
)
from ._dop853_general import N_STAGES, interpolate
from ._events import event_values, locate
from ._record import record, record_step
from ._sensitivity import sens_event, sens_step

SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0


@intrinsic
def _float_bits(typingctx, x):
    """The bits of a float64 as an int64."""

    def codegen(context, builder, sig, args):
        return builder.bitcast(args[0], llvm_ir.IntType(64))

    return types.int64(types.float64), codegen


@intrinsic
def _bits_float(typingctx, i):
    """The float64 with the bits of an int64."""

    def codegen(context, builder, sig, args):
        return builder.bitcast(args[0], llvm_ir.DoubleType())

    return types.float64(types.int64), codegen


# bits(x^(-1/8)) ~ 9/8 bits(1) - bits(x)/8, less 0.055 in the exponent to centre the error
_EIGHTH_ROOT_MAGIC = 9 * (0x3FF << 52) // 8 - round(0.055 * 2**52)


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def _inverse_eighth_root(x):
    """x^(-1/8), the step-size exponent of an order-7 error estimate, to 0.4% (for x > 0).

    The float's bits scaled by -1/8 (exponent and, linearly, mantissa) give it to 3%, and one
    Newton step on y^-8 = x to 0.4%, ample for a step-size factor: ~25 cycles where three
    square roots and a division took ~75, and every stage of the next step waits for it.
    """
    y = _bits_float(_EIGHTH_ROOT_MAGIC - (_float_bits(x) >> 3))
    y2 = y * y
    y4 = y2 * y2
    return 0.125 * y * (9.0 - x * (y4 * y4))


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _fire(model, g_old, g_new, s, F, n, par, ctd, toe, c0, s0, ytmp, h, ev):
    """Locate the events that crossed on the step of size h from s; set ``ev`` for the first
    (and those within SIMULTANEOUS of it); return the fraction x_end of the step they end.
    ``g_new`` receives the located roots (2 where an event did not cross)."""
    for k in range(N_EVENTS):
        if g_old[k] > 0.0 and g_new[k] <= 0.0:
            g_new[k] = locate(model, k, g_old[k], g_new[k], s, F, n, par, ctd, toe, c0, s0, ytmp)
        else:
            g_new[k] = 2.0
    x_end = 2.0
    for k in range(N_EVENTS):
        x_end = min(x_end, g_new[k])
    for k in range(N_EVENTS):
        if g_new[k] <= x_end + SIMULTANEOUS / h:
            ev[k] = 1
    return x_end


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _record_span(s, F, h, n, t0, t, x_end, dt_rec, phase, rec, ytmp):
    """Record the step from stance time t to its fraction x_end (dt_rec > 0: the samples in it,
    dt_rec < 0: the step itself); False where the record is full."""
    rec_t, rec_s, rec_phase, rec_n = rec
    if dt_rec > 0.0:
        q = math.floor((t0 + t) / dt_rec) + 1
        while q * dt_rec - t0 < t + x_end * h:
            interpolate(s, F, (q * dt_rec - t0 - t) / h, n, ytmp)
            if not record(q * dt_rec, ytmp, phase, rec_t, rec_s, rec_phase, rec_n):
                return False
            q += 1
        return True
    return record_step(t0 + t, s, F, h, x_end, phase, rec_t, rec_s, rec_phase, rec_n)


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def _fresh_unloaded(g_old, g_new):
    """Whether a leg that has just touched down is still unloaded at the end of the step."""
    return (g_old[EV_LIFTOFF] <= 0.0 and g_new[EV_LIFTOFF] <= 0.0) or (
        g_old[N_EV_KINDS + EV_LIFTOFF] <= 0.0 and g_new[N_EV_KINDS + EV_LIFTOFF] <= 0.0
    )


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def stance(
    model, s, n, par, ctd, legs, contact, toe, h, rtol, atol, t0, dt_rec, rec, work, ev, var
):
    """Integrate a stance phase of ``model`` (the first n entries of s) to its first event.

    Returns (status, elapsed time, next step size, accepted steps); ``ev[k]`` is set to 1 for
    the events that fired (k = 4 * leg + kind). ``var`` = (sens, swork, gtd): the sensitivities
    carried along (_sensitivity.py; passive model only), or None: numba prunes its branches.
    """
    K = work[W_K : W_K + N_K]
    F = work[W_F : W_F + N_DENSE]
    ynew = work[W_YNEW]
    ytmp = work[W_YTMP]
    f = work[W_F0 : W_F0 + 1]
    g_old = work[W_G_OLD]
    g_new = work[W_G_NEW]
    phase = contact[0] + 2 * contact[1]
    c0, s0 = math.cos(s[TH]), math.sin(s[TH])
    model.rhs(s, f, n, par, contact, toe, c0, s0)
    for k in range(N_EVENTS):
        ev[k] = 0
    event_values(model.leg, s, par, ctd, legs, toe, g_old, c0, s0)
    # a leg that has just touched down starts unloaded (F = 0, rising): its first step must end
    # loaded, or a short compression could hide inside the step; shrink it until it does
    fresh = (g_old[EV_LIFTOFF] <= 0.0) or (g_old[N_EV_KINDS + EV_LIFTOFF] <= 0.0)
    t = 0.0
    steps = 0
    rejected = False
    while True:
        if steps >= MAX_STEPS or t > PHASE_TIME_LIMIT:
            return TIMEOUT, t, h, steps
        err, c1, s1 = model.step(s, f, h, n, par, contact, toe, K, ynew, ytmp, c0, s0, rtol, atol)
        if not (err < 1.0):  # (NaN: stages that overflowed, rejected like a large error)
            shrink = SAFETY * _inverse_eighth_root(err) if err < math.inf else MIN_FACTOR
            h *= max(MIN_FACTOR, shrink)
            rejected = True
            if h < 1e-14:
                return STEP_TOO_SMALL, t, h, steps
            continue
        event_values(model.leg, ynew, par, ctd, legs, toe, g_new, c1, s1)
        if fresh:
            if _fresh_unloaded(g_old, g_new):
                h *= 0.25
                if h < 1e-12:
                    return TOUCHDOWN_EXTENDING, t, h, steps
                continue
            fresh = False
        steps += 1
        crossed = False
        for k in range(N_EVENTS):
            if g_old[k] > 0.0 and g_new[k] <= 0.0:
                crossed = True
        x_end = 1.0
        if crossed or dt_rec != 0.0:
            model.dense(s, ynew, h, n, par, contact, toe, K, F, ytmp, c0, s0)
        if crossed:
            x_end = _fire(model, g_old, g_new, s, F, n, par, ctd, toe, c0, s0, ytmp, h, ev)
        if dt_rec != 0.0 and not _record_span(s, F, h, n, t0, t, x_end, dt_rec, phase, rec, ytmp):
            return RECORD_FULL, t, h, steps
        if crossed:
            interpolate(s, F, x_end, n, ytmp)
            if var is not None:
                sens, sw, gtd = var
                sens_event(
                    s, ytmp, F, x_end, h, K, par, contact, toe, c0, s0, gtd, ev, g_new, sens, sw
                )
            for i in range(n):
                s[i] = ytmp[i]
            return OK, t + x_end * h, h, steps
        if var is not None:
            sens_step(s, K, h, par, contact, toe, c0, s0, var[0])
        t += h
        for i in range(n):
            s[i] = ynew[i]
            f[0, i] = K[N_STAGES, i]
        for k in range(N_EVENTS):
            g_old[k] = g_new[k]
        c0, s0 = c1, s1
        factor = MAX_FACTOR if err == 0.0 else min(MAX_FACTOR, SAFETY * _inverse_eighth_root(err))
        if rejected:
            factor = min(1.0, factor)
        h *= factor
        rejected = False
