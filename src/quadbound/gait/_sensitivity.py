"""Sensitivities of the passive stride: variational equations in stance, exact flight, event jumps.

The passive stride (``_kernel.run_passive_stride``) given ``var = (sens, swork, gtd)`` carries
the derivatives of its state with respect to inputs chosen by the caller, one column of
``sens`` each, seeded by the caller (layout SN_*: the body state, the toes, the elapsed time,
the touchdown angles). Without ``var`` (None) numba prunes every branch that uses it: the plain
stride compiles to the same code as before.

- Flight is ballistic: its flow is affine in the state, with the exact Jacobian.
- Stance: each accepted DOP853 step is differentiated as computed. The variational equations
  dS/dt = Df S run on the same stages with the same step size (error control acts on the state
  only), so that S is the derivative of the computed map: the generated, unrolled step of
  _dop853_variational.py, and here the step that ends at an event, with its continuous
  extension. Df (_accel_jacobian.py) includes the toe positions, which are constants of a
  stance that depend on the touchdown.
- With no columns (``sens`` of shape (N_SENS, 0)) the stride is the plain one, state for
  state: the multipliers' kernel (_monodromy.monodromy_rows) takes its row's stride so, from
  the one compiled stride with sensitivities (no plain stride's tree of its own to compile).
- Events: an event located at time tau of a flight (or at fraction x of a step, on its
  continuous extension P) moves with the inputs by d tau = -(grad g . S) / (grad g . rate), from
  its guard g (rate: f in flight, dP/dx in stance); the state there moves by S + rate d tau.
  The passive vector field is continuous across touchdown and liftoff (a leg lands and leaves
  at rest length, with no force), so beyond that shift the only jump is the toe's: a landing
  toe is placed at x_hip + sin(gamma), which depends on the state at its own touchdown and on
  gamma. The flight apex (ydot = 0) is the last such section.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..model.dynamics import passive_accel, side
from ..model.layout import (
    EV_HIP_GROUND,
    EV_TOUCHDOWN,
    N_BODY,
    N_DENSE,
    N_EV_KINDS,
    N_EVENTS,
    N_K,
    P_P,
    SN_GAMMA,
    SN_TIME,
    SN_TOE,
    SW_F,
    SW_K,
    SW_STAGE,
    TH,
    THD,
    XD,
    YD,
    X,
    Y,
)
from ..numerics import FAST as _FAST
from ..numerics import LEAF as _LEAF
from ._accel_jacobian import accel_jacobian as _accel_jacobian
from ._dop853_arrays import N_STAGES
from ._dop853_arrays import A as _A
from ._dop853_arrays import B as _B
from ._dop853_arrays import D as _D
from ._dop853_variational import variational_step
from ._trig import rotate as _rotate

# int64 starts of the first event's index: a literal start makes numba's type inference resolve
# the call with that literal first, compiling _jump once per literal before the int64 one
_ZERO, _MINUS_ONE = np.int64(0), np.int64(-1)


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _state_stage(st, s, K, h, par, contact, toe, c0, s0):
    """K[st] = f(s + h sum_q A[st, q] K[q]): a stage of the state the step did not keep."""
    x, y, dth, xd, yd, thd = s[X], s[Y], 0.0, s[XD], s[YD], s[THD]
    for q in range(st):
        a = _A[st, q]
        if a != 0.0:
            x += h * a * K[q, X]
            y += h * a * K[q, Y]
            dth += h * a * K[q, TH]
            xd += h * a * K[q, XD]
            yd += h * a * K[q, YD]
            thd += h * a * K[q, THD]
    c, sn = _rotate(c0, s0, s[TH], dth)
    ax, ay, ath = passive_accel(x, y, c, sn, par, contact[0], contact[1], toe[0], toe[1])
    K[st, X], K[st, Y], K[st, TH], K[st, XD], K[st, YD], K[st, THD] = xd, yd, thd, ax, ay, ath


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _stage(st, s, K, h, par, contact, toe, c0, s0, sens, sw):
    """Stage st of the variational equations: KS[st] = Df(y_st) S_st, where y_st and
    S_st = S + h sum_q A[st, q] KS[q] are the stage's state and sensitivities."""
    x, y, dth = s[X], s[Y], 0.0
    for q in range(st):
        a = _A[st, q]
        if a != 0.0:
            x += h * a * K[q, X]
            y += h * a * K[q, Y]
            dth += h * a * K[q, TH]
    c, sn = _rotate(c0, s0, s[TH], dth)
    j = _accel_jacobian(x, y, c, sn, par, contact[0], contact[1], toe[0], toe[1])
    for col in range(sens.shape[1]):
        for i in range(N_BODY):
            acc = sens[i, col]
            for q in range(st):
                a = _A[st, q]
                if a != 0.0:
                    acc += h * a * sw[SW_K + q, i, col]
            sw[SW_STAGE, i, col] = acc
        px, py, pth = sw[SW_STAGE, X, col], sw[SW_STAGE, Y, col], sw[SW_STAGE, TH, col]
        tb, tf = sens[SN_TOE, col], sens[SN_TOE + 1, col]
        k = SW_K + st
        sw[k, X, col] = sw[SW_STAGE, XD, col]
        sw[k, Y, col] = sw[SW_STAGE, YD, col]
        sw[k, TH, col] = sw[SW_STAGE, THD, col]
        sw[k, XD, col] = j[0] * px + j[1] * py + j[2] * pth + j[3] * tb + j[4] * tf
        sw[k, YD, col] = j[5] * px + j[6] * py + j[7] * pth + j[8] * tb + j[9] * tf
        sw[k, THD, col] = j[10] * px + j[11] * py + j[12] * pth + j[13] * tb + j[14] * tf


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def sens_step(s, K, h, par, contact, toe, c0, s0, sens):
    """Advance the sensitivities over an accepted step of size h from s (its stages in K):
    the generated, unrolled variational step (nothing with no columns: the plain stride)."""
    if sens.shape[1] > 0:
        variational_step(s, K, h, par, contact[0], contact[1], toe[0], toe[1], c0, s0, sens)


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def _increment(F, x, i):
    """The continuous extension's increment sum_r F[r] (x (1 - x) ...) of component i at
    fraction x (as _kernel._interpolate) and its derivative in x."""
    acc = 0.0
    dacc = 0.0
    for r in range(N_DENSE - 1, -1, -1):
        acc += F[r, i]
        if (N_DENSE - 1 - r) % 2 == 0:
            dacc = dacc * x + acc
            acc *= x
        else:
            dacc = dacc * (1.0 - x) - acc
            acc *= 1.0 - x
    return acc, dacc


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def _guard_gradient(k, e, par, toe, gtd):
    """Gradient of the guard of stance event k (4 * leg + kind) at state e, over (x, y, theta,
    the leg's toe, its touchdown angle): touchdown hip - cos(gamma), hip height, leg length."""
    i = k // N_EV_KINDS
    kind = k - N_EV_KINDS * i
    sp = side(i) * par[P_P]
    c, sn = math.cos(e[TH]), math.sin(e[TH])
    if kind == EV_TOUCHDOWN:
        return 0.0, 1.0, sp * c, 0.0, math.sin(gtd[i])
    if kind == EV_HIP_GROUND:
        return 0.0, 1.0, sp * c, 0.0, 0.0
    dx = e[X] + sp * c - toe[i]
    dy = e[Y] + sp * sn
    l = math.sqrt(dx * dx + dy * dy)
    return dx / l, dy / l, sp * (dy * c - dx * sn) / l, -dx / l, 0.0


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def _shift(k, e, par, toe, gtd, rate, sens, col):
    """d(time of event k)/d(input col), in the unit of ``rate`` (the positions' rate)."""
    gx, gy, gth, gtoe, ggam = _guard_gradient(k, e, par, toe, gtd)
    i = k // N_EV_KINDS
    num = gx * sens[X, col] + gy * sens[Y, col] + gth * sens[TH, col]
    num += gtoe * sens[SN_TOE + i, col] + ggam * sens[SN_GAMMA + i, col]
    return -num / (gx * rate[X] + gy * rate[Y] + gth * rate[TH])


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def _jump(e, par, toe, gtd, ev, first, rate, time_unit, sens):
    """The sensitivities at a section: each landing toe (events ev[k] of kind touchdown) placed
    at its own touchdown time, then the state moved to the time of event ``first``.

    ``sens`` holds the derivatives at fixed time on entry; ``rate``: the state's rate per unit
    of the section's time (time_unit of stride time).
    """
    for col in range(sens.shape[1]):
        for k in range(N_EVENTS):
            if ev[k] and k % N_EV_KINDS == EV_TOUCHDOWN:
                i = k // N_EV_KINDS
                d = _shift(k, e, par, toe, gtd, rate, sens, col)
                sp = side(i) * par[P_P]
                sens[SN_TOE + i, col] = (
                    sens[X, col]
                    + rate[X] * d
                    - sp * math.sin(e[TH]) * (sens[TH, col] + rate[TH] * d)
                    + math.cos(gtd[i]) * sens[SN_GAMMA + i, col]
                )
        d = _shift(first, e, par, toe, gtd, rate, sens, col)
        for q in range(N_BODY):
            sens[q, col] += rate[q] * d
        sens[SN_TIME, col] += time_unit * d


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def sens_event(s, e, F, x_end, h, K, par, contact, toe, c0, s0, gtd, ev, roots, sens, sw):
    """The sensitivities at the events that end a stance, located at fraction x_end of the
    step of size h from s (cos and sin of its pitch c0, s0; stages in K, the state's continuous
    extension F, the state there e; ``roots``: each event's located fraction, ``ev`` those
    that fired)."""
    if sens.shape[1] == 0:  # no columns: the plain stride
        return
    for st in range(N_STAGES + 1, N_K):
        _state_stage(st, s, K, h, par, contact, toe, c0, s0)
    for st in range(N_K):  # stage 12 (A[12] = B) is the step's end, 13-15 the extension's
        _stage(st, s, K, h, par, contact, toe, c0, s0, sens, sw)
    for col in range(sens.shape[1]):
        for i in range(N_BODY):
            dq = 0.0
            for q in range(N_STAGES):
                dq += h * _B[q] * sw[SW_K + q, i, col]
            k0, k12 = sw[SW_K, i, col], sw[SW_K + N_STAGES, i, col]
            sw[SW_F, i, col] = dq
            sw[SW_F + 1, i, col] = h * k0 - dq
            sw[SW_F + 2, i, col] = 2.0 * dq - h * (k12 + k0)
            for r in range(4):
                acc = 0.0
                for q in range(N_K):
                    d = _D[r, q]
                    if d != 0.0:
                        acc += d * sw[SW_K + q, i, col]
                sw[SW_F + 3 + r, i, col] = h * acc
        for i in range(N_BODY):
            sens[i, col] += _increment(sw[SW_F : SW_F + N_DENSE, :, col], x_end, i)[0]
    rate = (
        _increment(F, x_end, X)[1],
        _increment(F, x_end, Y)[1],
        _increment(F, x_end, TH)[1],
        _increment(F, x_end, XD)[1],
        _increment(F, x_end, YD)[1],
        _increment(F, x_end, THD)[1],
    )
    first = _ZERO  # not a literal 0: numba would compile _jump once more for it
    for k in range(N_EVENTS):
        if roots[k] < roots[first]:
            first = k
    _jump(e, par, toe, gtd, ev, first, rate, h, sens)


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def flight_jump(e, t, mask, is_apex, par, toe, gtd, ev, sens):
    """The sensitivities over a flight of duration t ending at state e: the ballistic flow's
    Jacobian, then the section, the apex (ydot = 0) or the touchdowns of the legs in ``mask``
    (``ev``: scratch of N_EVENTS)."""
    if sens.shape[1] == 0:  # no columns: the plain stride
        return
    for col in range(sens.shape[1]):
        sens[X, col] += t * sens[XD, col]
        sens[Y, col] += t * sens[YD, col]
        sens[TH, col] += t * sens[THD, col]
    rate = (e[XD], e[YD], e[THD], 0.0, -1.0, 0.0)
    if is_apex:  # guard ydot: its time moves by d(ydot) / 1
        for col in range(sens.shape[1]):
            d = sens[YD, col]
            for q in range(N_BODY):
                sens[q, col] += rate[q] * d
            sens[SN_TIME, col] += d
        return
    first = _MINUS_ONE  # not a literal -1: numba would compile _jump once more for it
    for k in range(N_EVENTS):
        i = k // N_EV_KINDS
        ev[k] = k % N_EV_KINDS == EV_TOUCHDOWN and (mask & (1 << i)) != 0
        if ev[k] and first < 0:
            first = k
    _jump(e, par, toe, gtd, ev, first, rate, 1.0, sens)
