"""Compiled hybrid simulation of strides: analytic flight, DOP853 stance, events located exactly.

One stride runs from a flight apex through one stance of each leg to the next apex
(docs/conventions.md#stride).
Flight is ballistic, so its events are roots of closed-form functions, found by conservative
stepping that cannot skip a first crossing. Stances are integrated by the explicit 8(5,3)
Runge-Kutta pair of Dormand and Prince (DOP853) with step control; an event is detected on an
accepted step by a sign change and located on the step's 7th-order dense output.

Everything here is numba-compiled; Python wrappers live in ``stride.py``.
"""

from __future__ import annotations

import math

import numpy as np
from llvmlite import ir as llvm_ir
from numba import njit, types
from numba.extending import intrinsic

from ..model.dynamics import (
    hip_height,
    is_passive,
    leg_terms,
    passive_rhs,
    side,
    stance_rhs,
)
from ..model.layout import (  # noqa: F401 (the packed layouts; I_*, N_WORK, STEP_* re-exported)
    A_TH,
    A_THD,
    A_XD,
    A_Y,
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
    N_DENSE,
    N_EV_KINDS,
    N_EVENTS,
    N_FULL,
    N_INFO,
    N_IWORK,
    N_K,
    N_LEGS,
    N_POSITION,
    N_WORK,
    P_P,
    P_R,
    STEP_H,
    STEP_ROWS,
    STEP_X_END,
    TH,
    THD,
    W_F,
    W_F0,
    W_G_NEW,
    W_G_OLD,
    W_G_TMP,
    W_K,
    W_LEGS,
    W_YNEW,
    W_YTMP,
    WL_CTD,
    WL_T_LEG,
    WL_TOE,
    XD,
    YD,
    X,
    Y,
    pack_step,
)
from ..numerics import FAST as _FAST
from ..numerics import LEAF as _LEAF
from ..status import stage_codes
from . import _dop853_tableau as _dop
from ._dop853_dense import passive_dense
from ._dop853_passive import passive_step
from ._sensitivity import flight_jump, sens_event, sens_step
from ._trig import rotate as _rotate
from ._trig import trig as _trig

# DOP853 tableau (Hairer, Norsett & Wanner), scipy's copy written out by _generate_dop853.py
_A = np.array(_dop.A)
_B = np.array(_dop.B)
_C = np.array(_dop.C)
_E3 = np.array(_dop.E3)
_E5 = np.array(_dop.E5)
_D = np.array(_dop.D)
N_STAGES = 12
SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0

# --- statuses: the stride's codes of the one status table (quadbound/status.py) -----------------
_STRIDE = stage_codes("stride")
OK = _STRIDE["ok"]
INVALID_INPUT = _STRIDE["invalid_input"]
BAD_ANGLE = _STRIDE["bad_angle"]
APEX_BELOW_TOUCHDOWN = _STRIDE["apex_below_touchdown"]
HIP_GROUND = _STRIDE["hip_ground"]
LEG_COLLAPSED = _STRIDE["leg_collapsed"]
TOUCHDOWN_EXTENDING = _STRIDE["touchdown_extending"]
NO_APEX = _STRIDE["no_apex"]
TOO_MANY_PHASES = _STRIDE["too_many_phases"]
TIMEOUT = _STRIDE["timeout"]
STEP_TOO_SMALL = _STRIDE["step_too_small"]
RECORD_FULL = _STRIDE["record_full"]

# --- phases: bit 0 back leg on the ground, bit 1 front leg ----------------------------------------
FLIGHT, BACK_STANCE, FRONT_STANCE, DOUBLE_STANCE = 0, 1, 2, 3
PENDING, IN_STANCE, DONE = 0, 1, 2  # leg progress through the stride

MAX_PHASES = 8
PHASE_TIME_LIMIT = 50.0
MAX_STEPS = 20000
SIMULTANEOUS = 1e-12  # events closer in time than this fire together
COLLAPSED_LENGTH = 1e-3
ROOT_ITERATIONS = 60
# per-stride results in ``info`` (I_*), event kinds (EV_*), the work arrays (N_WORK, W_*, IW_*)
# and the recorded step (STEP_*): model/layout.py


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
def _record(t, s, phase, rec_t, rec_s, rec_phase, rec_n):
    k = rec_n[0]
    if k >= rec_t.shape[0]:
        return False
    rec_t[k] = t
    for i in range(rec_s.shape[1]):
        rec_s[k, i] = s[i]
    rec_phase[k] = phase
    rec_n[0] = k + 1
    return True


# With dt_rec < 0 the kernel records every accepted stance step instead of samples: STEP_ROWS
# rows of rec per step in the format of model/layout.py (pack_step); rec_t holds the step's
# start time, rec_phase its phase.
@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _record_step(t, s, F, h, x_end, phase, rec_t, rec_s, rec_phase, rec_n):
    k = rec_n[0]
    if k + STEP_ROWS > rec_t.shape[0]:
        return False
    pack_step(rec_s, k, s, F, h, x_end)
    for q in range(STEP_ROWS):
        rec_t[k + q] = t
        rec_phase[k + q] = phase
    rec_n[0] = k + STEP_ROWS
    return True


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _flight(s, n, par, ctd, legs, t0, dt_rec, rec, tmp, t_leg):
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
            if not _record(k * dt_rec, tmp, np.int64(FLIGHT), rec_t, rec_s, rec_phase, rec_n):
                return RECORD_FULL, 0.0, 0, False
            k += 1
    _flight_state(s, t_event, tmp)
    for q in range(N_BODY):
        s[q] = tmp[q]
    if is_apex:
        s[YD] = 0.0
    return status, t_event, mask, is_apex


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def _rhs(s, out, row, n, par, contact, toe, c0, s0, th0):
    """Derivative of state s into out[row] (rows of 2-d buffers avoid creating array views).

    Returns cos and sin of the pitch angle of s (from those of th0 nearby).
    """
    c, sn = _trig(c0, s0, th0, s[TH])
    # np.int64(): non-literal row and size, so that one compiled stance_rhs serves all calls
    stance_rhs(s, out, np.int64(row), np.int64(n), par, contact, toe)
    return c, sn


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def _stage_state(s, h, n, K, st, out):
    """out = s + h sum_q A[st, q] K[q], with the state loop outermost.

    For a run-time n: a short constant inner loop over the stages, compact code (the other order
    unrolls the stages around vectorised state loops and compiles slowly).
    """
    for i in range(n):
        acc = s[i]
        for q in range(st):
            a = _A[st, q]
            if a != 0.0:
                acc += h * a * K[q, i]
        out[i] = acc


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _rk_step(s, f, h, n, par, contact, toe, K, ynew, ytmp, c0, s0):
    """One DOP853 step of size h; stages in K, result in ynew, f(ynew) in K[12].

    c0, s0 are cos and sin of the pitch at the step's start; returns those of ynew.
    """
    th0 = s[TH]
    for i in range(n):
        K[0, i] = f[0, i]
    for st in range(1, N_STAGES):
        _stage_state(s, h, n, K, st, ytmp)
        _rhs(ytmp, K, st, n, par, contact, toe, c0, s0, th0)
    for i in range(n):
        acc = s[i]
        for q in range(N_STAGES):
            b = _B[q]
            if b != 0.0:
                acc += h * b * K[q, i]
        ynew[i] = acc
    return _rhs(ynew, K, N_STAGES, n, par, contact, toe, c0, s0, th0)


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
def _error_norm(s, ynew, h, n, K, rtol, atol):
    e5 = 0.0
    e3 = 0.0
    for i in range(n):
        a5 = 0.0
        a3 = 0.0
        for q in range(N_STAGES + 1):
            a5 += _E5[q] * K[q, i]
            a3 += _E3[q] * K[q, i]
        sc = atol + rtol * max(abs(s[i]), abs(ynew[i]))
        e5 += (a5 / sc) ** 2
        e3 += (a3 / sc) ** 2
    if e5 == 0.0 and e3 == 0.0:
        return 0.0
    return abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * n)


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _dense(s, ynew, h, n, par, contact, toe, K, F, ytmp, c0, s0):
    """Coefficients F of the 7th-order continuous extension of the last step.

    Loops over the state outermost (compact code for a run-time n, see _stage_state).
    """
    for st in range(N_STAGES + 1, N_K):
        _stage_state(s, h, n, K, st, ytmp)
        _rhs(ytmp, K, st, n, par, contact, toe, c0, s0, s[TH])
    for i in range(n):
        dy = ynew[i] - s[i]
        F[0, i] = dy
        F[1, i] = h * K[0, i] - dy
        F[2, i] = 2.0 * dy - h * (K[N_STAGES, i] + K[0, i])
        for r in range(4):
            acc = 0.0
            for q in range(N_K):
                d = _D[r, q]
                if d != 0.0:
                    acc += h * d * K[q, i]
            F[3 + r, i] = acc


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _interpolate(s, F, x, n, out):
    for i in range(n):
        acc = 0.0
        for r in range(N_DENSE - 1, -1, -1):
            acc += F[r, i]
            acc *= x if (N_DENSE - 1 - r) % 2 == 0 else 1.0 - x
        out[i] = s[i] + acc


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _event_values(s, par, ctd, legs, toe, g, c, sn):
    """Values of all candidate events (index 4 * leg + kind); 1 where an event does not apply.

    All are falling crossings: touchdown (hip height down to cos(gamma_td)), hip at the ground,
    liftoff (axial force down to zero), leg collapsed to zero.
    ``c, sn`` are cos and sin of the pitch angle of s.
    """
    p = par[P_P]
    for i in range(N_LEGS):
        hip = s[Y] + side(i) * p * sn
        g[N_EV_KINDS * i + EV_HIP_GROUND] = hip
        g[N_EV_KINDS * i + EV_TOUCHDOWN] = hip - ctd[i] if legs[i] == PENDING else 1.0
        if legs[i] == IN_STANCE:
            _, _, l, _, force, _ = leg_terms(s, par, i, toe[i], c, sn)
            g[N_EV_KINDS * i + EV_LIFTOFF] = force
            g[N_EV_KINDS * i + EV_COLLAPSE] = l - COLLAPSED_LENGTH
        else:
            g[N_EV_KINDS * i + EV_LIFTOFF] = 1.0
            g[N_EV_KINDS * i + EV_COLLAPSE] = 1.0


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _passive_event_values(s, par, ctd, legs, toe, g, c, sn):
    """_event_values of the passive model (liftoff where the leg is back at l = 1)."""
    p = par[P_P]
    for i in range(N_LEGS):
        hip = s[Y] + side(i) * p * sn
        g[N_EV_KINDS * i + EV_HIP_GROUND] = hip
        g[N_EV_KINDS * i + EV_TOUCHDOWN] = hip - ctd[i] if legs[i] == PENDING else 1.0
        if legs[i] == IN_STANCE:
            dx = s[X] + side(i) * p * c - toe[i]
            l = math.sqrt(dx * dx + hip * hip)
            g[N_EV_KINDS * i + EV_LIFTOFF] = par[P_R] * (1.0 - l)
            g[N_EV_KINDS * i + EV_COLLAPSE] = l - COLLAPSED_LENGTH
        else:
            g[N_EV_KINDS * i + EV_LIFTOFF] = 1.0
            g[N_EV_KINDS * i + EV_COLLAPSE] = 1.0


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _locate(k, g0, g1, s, F, n, par, ctd, legs, toe, ytmp, gtmp):
    """Root in (0, 1] of event k on the dense output of the step (Illinois regula falsi)."""
    xa, xb, ga, gb = 0.0, 1.0, g0, g1
    side_kept = 0
    x_last = -1.0
    for _ in range(ROOT_ITERATIONS):
        x = (xa * gb - xb * ga) / (gb - ga)
        if abs(x - x_last) <= 1e-15:
            break  # converged to rounding: the event time is known to ~1e-15 of a step
        x_last = x
        _interpolate(s, F, x, n, ytmp)
        _event_values(ytmp, par, ctd, legs, toe, gtmp, math.cos(ytmp[TH]), math.sin(ytmp[TH]))
        g = gtmp[k]
        if g > 0.0:
            xa, ga = x, g
            if side_kept == 1:
                gb *= 0.5
            side_kept = 1
        else:
            xb, gb = x, g
            if side_kept == -1:
                ga *= 0.5
            side_kept = -1
        if g == 0.0:
            break
    return xb


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def _passive_event(k, s, par, ctd, toe, c, sn):
    """Value of event k (4 * leg + kind) of _passive_event_values, for a k that applies."""
    i = k // N_EV_KINDS
    kind = k - N_EV_KINDS * i
    sp = side(i) * par[P_P]
    hip = s[Y] + sp * sn
    if kind == EV_HIP_GROUND:
        return hip
    if kind == EV_TOUCHDOWN:
        return hip - ctd[i]
    dx = s[X] + sp * c - toe[i]
    l = math.sqrt(dx * dx + hip * hip)
    if kind == EV_LIFTOFF:
        return par[P_R] * (1.0 - l)
    return l - COLLAPSED_LENGTH


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _passive_locate(k, g0, g1, s, F, par, ctd, toe, c0, s0, ytmp):
    """_locate of the passive model (the same iteration: a separate copy, so that the passive
    stride compiles none of the general code). Its events depend on positions only, so only
    those are interpolated, and only event k is evaluated; ``c0, s0``: cos and sin of s[TH].
    """
    xa, xb, ga, gb = 0.0, 1.0, g0, g1
    side_kept = 0
    x_last = -1.0
    for _ in range(ROOT_ITERATIONS):
        x = (xa * gb - xb * ga) / (gb - ga)
        if abs(x - x_last) <= 1e-15:
            break  # converged to rounding: the event time is known to ~1e-15 of a step
        x_last = x
        _interpolate(s, F, x, N_POSITION, ytmp)
        c, sn = _rotate(c0, s0, s[TH], ytmp[TH] - s[TH])
        g = _passive_event(k, ytmp, par, ctd, toe, c, sn)
        if g > 0.0:
            xa, ga = x, g
            if side_kept == 1:
                gb *= 0.5
            side_kept = 1
        else:
            xb, gb = x, g
            if side_kept == -1:
                ga *= 0.5
            side_kept = -1
        if g == 0.0:
            break
    return xb


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def _stance(s, n, par, ctd, legs, contact, toe, h, rtol, atol, t0, dt_rec, rec, work, ev):
    """Integrate a stance phase to its first event.

    Returns (status, elapsed time, next step size, accepted steps); ``ev[k]`` is set to 1 for
    the event kinds that fired (k = 4 * leg + kind). The passive model (body state only, no
    losses or actuation) takes its own specialised loop.
    """
    if n == N_BODY and is_passive(par):
        # var None as run_passive_stride passes it: one compiled _passive_stance for both
        return _passive_stance(
            s, par, ctd, legs, contact, toe, h, rtol, atol, t0, dt_rec, rec, work, ev, None
        )
    return _stance_loop(
        s, n, par, ctd, legs, contact, toe, h, rtol, atol, t0, dt_rec, rec, work, ev
    )


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _stance_loop(s, n, par, ctd, legs, contact, toe, h, rtol, atol, t0, dt_rec, rec, work, ev):
    """The stance integration of the general model (any n, losses, actuation)."""
    rec_t, rec_s, rec_phase, rec_n = rec
    K = work[W_K : W_K + N_K]
    F = work[W_F : W_F + N_DENSE]
    ynew = work[W_YNEW]
    ytmp = work[W_YTMP]
    f = work[W_F0 : W_F0 + 1]
    g_old = work[W_G_OLD]
    g_new = work[W_G_NEW]
    gtmp = work[W_G_TMP]
    phase = contact[0] + 2 * contact[1]
    c0, s0 = math.cos(s[TH]), math.sin(s[TH])
    _rhs(s, f, 0, n, par, contact, toe, c0, s0, s[TH])
    for k in range(N_EVENTS):
        ev[k] = 0
    _event_values(s, par, ctd, legs, toe, g_old, c0, s0)
    # a leg that has just touched down starts unloaded (F = 0, rising): its first step must end
    # loaded, or a short compression could hide inside the step; shrink it until it does
    fresh = (g_old[EV_LIFTOFF] <= 0.0) or (g_old[N_EV_KINDS + EV_LIFTOFF] <= 0.0)
    t = 0.0
    steps = 0
    rejected = False
    while True:
        if steps >= MAX_STEPS or t > PHASE_TIME_LIMIT:
            return TIMEOUT, t, h, steps
        c1, s1 = _rk_step(s, f, h, n, par, contact, toe, K, ynew, ytmp, c0, s0)
        err = _error_norm(s, ynew, h, n, K, rtol, atol)
        if err >= 1.0:
            h *= max(MIN_FACTOR, SAFETY * _inverse_eighth_root(err))
            rejected = True
            if h < 1e-14:
                return STEP_TOO_SMALL, t, h, steps
            continue
        _event_values(ynew, par, ctd, legs, toe, g_new, c1, s1)
        if fresh:
            if (g_old[EV_LIFTOFF] <= 0.0 and g_new[EV_LIFTOFF] <= 0.0) or (
                g_old[N_EV_KINDS + EV_LIFTOFF] <= 0.0 and g_new[N_EV_KINDS + EV_LIFTOFF] <= 0.0
            ):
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
            _dense(s, ynew, h, n, par, contact, toe, K, F, ytmp, c0, s0)
        if crossed:
            for k in range(N_EVENTS):
                if g_old[k] > 0.0 and g_new[k] <= 0.0:
                    x = _locate(k, g_old[k], g_new[k], s, F, n, par, ctd, legs, toe, ytmp, gtmp)
                    g_new[k] = x  # reuse as the located root
                else:
                    g_new[k] = 2.0
            x_end = 2.0
            for k in range(N_EVENTS):
                x_end = min(x_end, g_new[k])
            for k in range(N_EVENTS):
                if g_new[k] <= x_end + SIMULTANEOUS / h:
                    ev[k] = 1
        if dt_rec > 0.0:
            q = math.floor((t0 + t) / dt_rec) + 1
            while q * dt_rec - t0 < t + x_end * h:
                _interpolate(s, F, (q * dt_rec - t0 - t) / h, n, ytmp)
                if not _record(q * dt_rec, ytmp, phase, rec_t, rec_s, rec_phase, rec_n):
                    return RECORD_FULL, t, h, steps
                q += 1
        elif dt_rec < 0.0 and not _record_step(
            t0 + t, s, F, h, x_end, phase, rec_t, rec_s, rec_phase, rec_n
        ):
            return RECORD_FULL, t, h, steps
        if crossed:
            _interpolate(s, F, x_end, n, ytmp)
            for i in range(n):
                s[i] = ytmp[i]
            return OK, t + x_end * h, h, steps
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


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _passive_stance(
    s, par, ctd, legs, contact, toe, h, rtol, atol, t0, dt_rec, rec, work, ev, var=None
):
    """The stance integration of the passive model: the same loop as _stance_loop with the
    unrolled passive step (n = 6). A separate function, not a literal-flag copy of one: numba
    types both branches of a constant flag, so the passive stride would compile the general
    step too. ``var`` = (sens, swork, gtd): the sensitivities carried along (_sensitivity.py),
    or None: numba prunes its branches (``var is not None`` of an omitted argument).
    """
    rec_t, rec_s, rec_phase, rec_n = rec
    K = work[W_K : W_K + N_K]
    F = work[W_F : W_F + N_DENSE]
    ynew = work[W_YNEW]
    ytmp = work[W_YTMP]
    f = work[W_F0 : W_F0 + 1]
    g_old = work[W_G_OLD]
    g_new = work[W_G_NEW]
    phase = contact[0] + 2 * contact[1]
    c0, s0 = math.cos(s[TH]), math.sin(s[TH])
    passive_rhs(s, f, 0, par, contact, toe, c0, s0)
    for k in range(N_EVENTS):
        ev[k] = 0
    _passive_event_values(s, par, ctd, legs, toe, g_old, c0, s0)
    # a leg that has just touched down starts unloaded (F = 0, rising): its first step must end
    # loaded, or a short compression could hide inside the step; shrink it until it does
    fresh = (g_old[EV_LIFTOFF] <= 0.0) or (g_old[N_EV_KINDS + EV_LIFTOFF] <= 0.0)
    t = 0.0
    steps = 0
    rejected = False
    while True:
        if steps >= MAX_STEPS or t > PHASE_TIME_LIMIT:
            return TIMEOUT, t, h, steps
        err, c1, s1 = passive_step(
            s,
            f,
            h,
            par,
            contact[0],
            contact[1],
            toe[0],
            toe[1],
            c0,
            s0,
            K,
            ynew,
            rtol,
            atol,
        )
        if err >= 1.0:
            h *= max(MIN_FACTOR, SAFETY * _inverse_eighth_root(err))
            rejected = True
            if h < 1e-14:
                return STEP_TOO_SMALL, t, h, steps
            continue
        _passive_event_values(ynew, par, ctd, legs, toe, g_new, c1, s1)
        if fresh:
            if (g_old[EV_LIFTOFF] <= 0.0 and g_new[EV_LIFTOFF] <= 0.0) or (
                g_old[N_EV_KINDS + EV_LIFTOFF] <= 0.0 and g_new[N_EV_KINDS + EV_LIFTOFF] <= 0.0
            ):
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
            passive_dense(s, ynew, h, par, contact[0], contact[1], toe[0], toe[1], c0, s0, K, F)
        if crossed:
            for k in range(N_EVENTS):
                if g_old[k] > 0.0 and g_new[k] <= 0.0:
                    x = _passive_locate(k, g_old[k], g_new[k], s, F, par, ctd, toe, c0, s0, ytmp)
                    g_new[k] = x  # reuse as the located root
                else:
                    g_new[k] = 2.0
            x_end = 2.0
            for k in range(N_EVENTS):
                x_end = min(x_end, g_new[k])
            for k in range(N_EVENTS):
                if g_new[k] <= x_end + SIMULTANEOUS / h:
                    ev[k] = 1
        if dt_rec > 0.0:
            q = math.floor((t0 + t) / dt_rec) + 1
            while q * dt_rec - t0 < t + x_end * h:
                _interpolate(s, F, (q * dt_rec - t0 - t) / h, N_BODY, ytmp)
                if not _record(q * dt_rec, ytmp, phase, rec_t, rec_s, rec_phase, rec_n):
                    return RECORD_FULL, t, h, steps
                q += 1
        elif dt_rec < 0.0 and not _record_step(
            t0 + t, s, F, h, x_end, phase, rec_t, rec_s, rec_phase, rec_n
        ):
            return RECORD_FULL, t, h, steps
        if crossed:
            _interpolate(s, F, x_end, N_BODY, ytmp)
            if var is not None:
                sens, sw, gtd = var
                sens_event(
                    s, ytmp, F, x_end, h, K, par, contact, toe, c0, s0, gtd, ev, g_new, sens, sw
                )
            for i in range(N_BODY):
                s[i] = ytmp[i]
            return OK, t + x_end * h, h, steps
        if var is not None:
            sens_step(s, K, h, par, contact, toe, c0, s0, var[0])
        t += h
        for i in range(N_BODY):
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


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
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
    if dt_rec > 0.0 and not _record(t0, s, np.int64(FLIGHT), rec_t, rec_s, rec_phase, rec_n):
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
    status, dt, mask, is_apex = _flight(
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
        if dt_rec > 0.0 and not _record(
            t0 + t, s, np.int64(FLIGHT), rec_t, rec_s, rec_phase, rec_n
        ):
            return RECORD_FULL, t, False
        return OK, t, True
    for i in range(N_LEGS):
        if mask & (1 << i) and not _touch_down(s, par, gtd, i, legs, contact, toe, t, info):
            return TOUCHDOWN_EXTENDING, t, False
    return OK, t, False


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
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
def run_stride(s, n, par, gtd, rtol, atol, h, t0, dt_rec, rec, work, iwork, info, phases):
    """Advance s (apex state, n entries) by one stride in place.

    Returns (status, number of phases, last step size). ``info`` receives the stride time,
    distance and event data (layout I_*); ``phases`` the phase sequence. With dt_rec > 0 the
    trajectory is sampled every dt_rec into ``rec`` = (times, states, phases, count).
    """
    status, nph = _begin(s, par, gtd, t0, dt_rec, rec, work, iwork, info, phases)
    if status != OK:
        return status, nph, h
    contact = iwork[IW_CONTACT : IW_CONTACT + N_LEGS]
    x_start = s[X]
    t = 0.0
    while True:
        if not (contact[0] or contact[1]):
            status, t, is_apex = _fly(  # var None as run_passive_stride passes it
                s, n, par, gtd, t0, t, x_start, dt_rec, rec, work, iwork, info, None
            )
            if status != OK or is_apex:
                return status, nph, h
        else:
            status, dt, h, steps = _stance(
                s,
                n,
                par,
                work[W_LEGS, WL_CTD : WL_CTD + N_LEGS],
                iwork[IW_LEGS : IW_LEGS + N_LEGS],
                contact,
                work[W_LEGS, WL_TOE : WL_TOE + N_LEGS],
                h,
                rtol,
                atol,
                t0 + t,
                dt_rec,
                rec,
                work,
                iwork[IW_EV : IW_EV + N_EVENTS],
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


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def run_passive_stride(
    s, par, gtd, rtol, atol, h, t0, dt_rec, rec, work, iwork, info, phases, var=None
):
    """run_stride for the passive model (body state only, ``par`` without losses or actuation):
    the same stride, with none of the general model's stance code in its compiled call tree
    (the solver's stride; each compiled caller of the kernel compiles all of its callees).

    ``var`` = (sens, swork, gtd): carry the sensitivities ``sens`` (layout SN_*, seeded by the
    caller) through the stride (_sensitivity.py); None (the default) compiles them out.
    """
    status, nph = _begin(s, par, gtd, t0, dt_rec, rec, work, iwork, info, phases)
    if status != OK:
        return status, nph, h
    contact = iwork[IW_CONTACT : IW_CONTACT + N_LEGS]
    x_start = s[X]
    t = 0.0
    n = np.int64(N_BODY)  # non-literal: the same compiled _fly as run_stride's
    while True:
        if not (contact[0] or contact[1]):
            status, t, is_apex = _fly(
                s, n, par, gtd, t0, t, x_start, dt_rec, rec, work, iwork, info, var
            )
            if status != OK or is_apex:
                return status, nph, h
        else:
            status, dt, h, steps = _passive_stance(
                s,
                par,
                work[W_LEGS, WL_CTD : WL_CTD + N_LEGS],
                iwork[IW_LEGS : IW_LEGS + N_LEGS],
                contact,
                work[W_LEGS, WL_TOE : WL_TOE + N_LEGS],
                h,
                rtol,
                atol,
                t0 + t,
                dt_rec,
                rec,
                work,
                iwork[IW_EV : IW_EV + N_EVENTS],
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


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def initial_step(par):
    """First trial step of a stride: a small fraction of the stance time scale 1/sqrt(r)."""
    return 0.05 / math.sqrt(par[P_R])


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def run_strides(
    par,
    apex,
    gtd,
    n,
    strides,
    rtol,
    atol,
    dt_rec,
    rec,
    out_apex,
    info,
    extra,
    status,
    done,
    phases,
    nph,
):
    """Run ``strides`` consecutive strides from each apex state (rows of ``apex``: y, theta,
    xdot, thetadot), sampling every dt_rec > 0 into ``rec``: the one compiled entry of the kernel.

    Per start e: the final apex in out_apex[e], extra states in extra[e], the status and the
    number of strides completed in status[e], done[e]; per stride q the rows e * strides + q of
    info, phases, nph. A failed stride ends its start's run. Passive rows take run_passive_stride
    (the solver's stride; ~2% faster here than the passive branch of run_stride).
    """
    m = apex.shape[0]
    work = np.empty((N_WORK, N_FULL))
    iwork = np.zeros(N_IWORK, np.int64)
    s = np.zeros(N_FULL)
    for e in range(m):
        s[:] = 0.0
        s[Y], s[TH], s[XD], s[THD] = apex[e, A_Y], apex[e, A_TH], apex[e, A_XD], apex[e, A_THD]
        pe = par[e]
        passive = n == N_BODY and is_passive(pe)
        t0 = 0.0
        st = OK
        q = 0
        while q < strides:
            row = e * strides + q
            if passive:
                st, k, _ = run_passive_stride(
                    s,
                    pe,
                    gtd[e],
                    rtol,
                    atol,
                    initial_step(pe),
                    t0,
                    dt_rec,
                    rec,
                    work,
                    iwork,
                    info[row],
                    phases[row],
                )
            else:
                st, k, _ = run_stride(
                    s,
                    n,
                    pe,
                    gtd[e],
                    rtol,
                    atol,
                    initial_step(pe),
                    t0,
                    dt_rec,
                    rec,
                    work,
                    iwork,
                    info[row],
                    phases[row],
                )
            nph[row] = k
            if st != OK:
                break
            t0 += info[row, I_TIME]
            q += 1
        status[e] = st
        done[e] = q
        out_apex[e, A_Y], out_apex[e, A_TH], out_apex[e, A_XD], out_apex[e, A_THD] = (
            s[Y],
            s[TH],
            s[XD],
            s[THD],
        )
        for i in range(n - N_BODY):
            extra[e, i] = s[N_BODY + i]


def _no_record():
    return (
        np.empty(0),
        np.empty((0, N_FULL)),
        np.empty(0, np.int8),
        np.zeros(1, np.int64),
    )


def stride_batch(par, apex, gtd, n, rtol, atol, out_apex, out_info, out_extra, status, phases, nph):
    """Map each apex state (rows of ``apex``: y, theta, xdot, thetadot) through one stride.

    C-contiguous float64 / int64 / int8 arrays as map_apex makes them; results in place.
    """
    done = np.empty(len(apex), np.int64)
    run_strides(
        par,
        apex,
        gtd,
        int(n),
        1,
        float(rtol),
        float(atol),
        0.0,
        _no_record(),
        out_apex,
        out_info,
        out_extra,
        status,
        done,
        phases,
        nph,
    )


def simulate_strides(
    par, apex, gtd, strides, rtol, atol, dt_rec, rec, info, phases, nph, out_apex=None
):
    """Run up to ``strides`` strides from an apex, sampling the trajectory every dt_rec > 0
    (or recording every stance step: dt_rec < 0, see STEP_ROWS).

    Returns (status, strides completed); per-stride results in rows of info, phases, nph; the
    last apex reached in ``out_apex`` (1, 4) if given.
    """
    status = np.empty(1, np.int64)
    done = np.empty(1, np.int64)
    run_strides(
        np.require(par, float, "CW")[None],
        np.require(apex, float, "CW")[None],
        np.require(gtd, float, "CW")[None],
        N_BODY,
        int(strides),
        float(rtol),
        float(atol),
        float(dt_rec),
        rec,
        np.empty((1, 4)) if out_apex is None else out_apex,
        info,
        np.empty((1, 0)),
        status,
        done,
        phases,
        nph,
    )
    return int(status[0]), int(done[0])
