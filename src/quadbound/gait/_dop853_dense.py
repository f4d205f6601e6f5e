"""The continuous extension of a DOP853 step (compiled helpers): its coefficients from the
stages (both models), and the passive step's three extra stages.

Written with loops over the tableau, not unrolled like the step itself (_dop853_passive.py): it
runs only at the steps where an event fires or a record is due, a few per stride against the
step's dozens, and the loop form compiles in a fraction of the unrolled one's time.
"""

from numba import njit

from ..model.dynamics import passive_accel
from ..model.layout import N_BODY, N_K
from ..numerics import FAST
from ..numerics import LEAF as _LEAF
from ._dop853_arrays import N_STAGES  # the step's stages; K[N_STAGES] holds f(ynew)
from ._dop853_arrays import A as _A
from ._dop853_arrays import D as _D
from ._trig import rotate


@njit(cache=True, error_model="numpy", fastmath=FAST, **_LEAF)
def passive_dense(s, ynew, h, par, cb, cf, tb, tf, c0, s0, K, F):
    """Coefficients F of the 7th-order continuous extension of the step from s to ynew
    (stages in K, as passive_step leaves them; the three extra stages go to K[13:16])."""
    th0 = s[2]
    for st in range(N_STAGES + 1, N_K):
        x = y = dth = xd = yd = thd = 0.0
        for q in range(st):
            a = _A[st, q]
            if a != 0.0:
                x += a * K[q, 0]
                y += a * K[q, 1]
                dth += a * K[q, 2]
                xd += a * K[q, 3]
                yd += a * K[q, 4]
                thd += a * K[q, 5]
        c, sn = rotate(c0, s0, th0, h * dth)
        ax, ay, ath = passive_accel(s[0] + h * x, s[1] + h * y, c, sn, par, cb, cf, tb, tf)
        K[st, 0] = s[3] + h * xd
        K[st, 1] = s[4] + h * yd
        K[st, 2] = s[5] + h * thd
        K[st, 3] = ax
        K[st, 4] = ay
        K[st, 5] = ath
    dense_coefficients(s, ynew, h, N_BODY, K, F)


@njit(cache=True, error_model="numpy", fastmath=FAST, **_LEAF)
def dense_coefficients(s, ynew, h, n, K, F):
    """F from the 16 stages in K of the step of size h from s to ynew (first n entries)."""
    for i in range(n):
        dq = ynew[i] - s[i]
        F[0, i] = dq
        F[1, i] = h * K[0, i] - dq
        F[2, i] = 2.0 * dq - h * (K[N_STAGES, i] + K[0, i])
        for r in range(4):
            acc = 0.0
            for q in range(N_K):
                d = _D[r, q]
                if d != 0.0:
                    acc += d * K[q, i]
            F[3 + r, i] = h * acc
