"""The general model's DOP853 step (compiled): any state size n, losses and actuation.

The explicit 8(5,3) Runge-Kutta pair of Dormand and Prince with its error estimate and
7th-order continuous extension; loops run over the state outermost, compact code for a run-time
n. The passive model's step is unrolled and generated (_dop853_passive.py).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..model.dynamics import stance_rhs
from ..model.layout import N_DENSE, N_K, TH
from ..numerics import FAST as _FAST
from ..numerics import LEAF as _LEAF
from . import _dop853_tableau as _dop
from ._dop853_dense import dense_coefficients
from ._trig import trig as _trig

# DOP853 tableau (Hairer, Norsett & Wanner), scipy's copy written out by _generate_dop853.py
_A = np.array(_dop.A)
_B = np.array(_dop.B)
_E3 = np.array(_dop.E3)
_E5 = np.array(_dop.E5)
N_STAGES = 12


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
def general_dense(s, ynew, h, n, par, contact, toe, K, F, ytmp, c0, s0):
    """Coefficients F of the 7th-order continuous extension of the last step.

    Loops over the state outermost (compact code for a run-time n, see _stage_state).
    """
    for st in range(N_STAGES + 1, N_K):
        _stage_state(s, h, n, K, st, ytmp)
        _rhs(ytmp, K, st, n, par, contact, toe, c0, s0, s[TH])
    dense_coefficients(s, ynew, h, n, K, F)


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def interpolate(s, F, x, n, out):
    """out = the first n entries of the step from s at fraction x of it (dense output F)."""
    for i in range(n):
        acc = 0.0
        for r in range(N_DENSE - 1, -1, -1):
            acc += F[r, i]
            acc *= x if (N_DENSE - 1 - r) % 2 == 0 else 1.0 - x
        out[i] = s[i] + acc


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def general_first_rhs(s, f, n, par, contact, toe, c0, s0):
    """f[0] = the derivative at the start s of a stance (c0, s0: cos and sin of s[TH])."""
    _rhs(s, f, 0, n, par, contact, toe, c0, s0, s[TH])


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def general_step(s, f, h, n, par, contact, toe, K, ynew, ytmp, c0, s0, rtol, atol):
    """_rk_step with its error norm: (error, cos and sin of the pitch of ynew)."""
    c1, s1 = _rk_step(s, f, h, n, par, contact, toe, K, ynew, ytmp, c0, s0)
    return _error_norm(s, ynew, h, n, K, rtol, atol), c1, s1
