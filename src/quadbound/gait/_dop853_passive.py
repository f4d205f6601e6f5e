"""One DOP853 step of the passive model: the stages as loops over the tableau's arrays.

The six-component state lives in scalars and the tableau in numba's frozen global arrays, so
LLVM unrolls the fixed loops and keeps the step in registers as the generated, unrolled step
did (_generate_dop853.py wrote it until session 19), while numba types a loop instead of ~250
lines: the step's cold compile ~2.4 -> ~0.6 CPU s a specialisation, its states, stages and
error norm bit for bit the generated step's (3000 random steps; the norm's 3rd-order part is
summed as that code had it: b - BHH k over BHH's three nonzero weights, as in Hairer's code).
"""

import math

from numba import njit

from ..model.dynamics import passive_accel as _accel
from ..numerics import FAST
from ..numerics import LEAF as _LEAF
from ._dop853_arrays import A as _A
from ._dop853_arrays import B as _B
from ._dop853_arrays import E3 as _E3
from ._dop853_arrays import E5 as _E5
from ._dop853_arrays import N_STAGES
from ._trig import rotate as _rotate

_BHH = _B - _E3[:N_STAGES]  # the 3rd-order weights: nonzero at stages 0, 8 and 11 only


@njit(cache=True, error_model="numpy", fastmath=FAST, **_LEAF)
def passive_step(s, f, h, par, cb, cf, tb, tf, c0, s0, K, ynew, rtol, atol):
    """Step s by h; stages into K, result into ynew; returns (error norm, cos, sin)."""
    th0 = s[2]
    for a in range(6):
        K[0, a] = f[0, a]
    c, sn = c0, s0
    x = y = dth = xd = yd = thd = 0.0
    bx = by = bth = bxd = byd = bthd = 0.0  # the last stage's weighted sums: B's
    for st in range(1, N_STAGES + 1):
        last = st == N_STAGES
        bx = by = bth = bxd = byd = bthd = 0.0
        for q in range(st):
            w = _B[q] if last else _A[st, q]
            bx += w * K[q, 0]
            by += w * K[q, 1]
            bth += w * K[q, 2]
            bxd += w * K[q, 3]
            byd += w * K[q, 4]
            bthd += w * K[q, 5]
        x, y, dth = s[0] + h * bx, s[1] + h * by, h * bth  # the pitch as its change
        xd, yd, thd = s[3] + h * bxd, s[4] + h * byd, s[5] + h * bthd
        c, sn = _rotate(c0, s0, th0, dth)
        ax, ay, athd = _accel(x, y, c, sn, par, cb, cf, tb, tf)
        K[st, 0], K[st, 1], K[st, 2] = xd, yd, thd
        K[st, 3], K[st, 4], K[st, 5] = ax, ay, athd
    ynew[0], ynew[1], ynew[2], ynew[3], ynew[4], ynew[5] = x, y, th0 + dth, xd, yd, thd
    b = (bx, by, bth, bxd, byd, bthd)
    e5 = 0.0
    e3 = 0.0
    for a in range(6):
        sc = atol + rtol * max(abs(s[a]), abs(ynew[a]))
        d5 = (
            _E5[0] * K[0, a]
            + _E5[5] * K[5, a]
            + _E5[6] * K[6, a]
            + _E5[7] * K[7, a]
            + _E5[8] * K[8, a]
            + _E5[9] * K[9, a]
            + _E5[10] * K[10, a]
            + _E5[11] * K[11, a]
        ) / sc  # (E5's nonzero weights, summed in the order the generated step had them)
        d3 = (b[a] - (_BHH[0] * K[0, a] + _BHH[8] * K[8, a] + _BHH[11] * K[11, a])) / sc
        e5 += d5 * d5
        e3 += d3 * d3
    if e5 == 0.0 and e3 == 0.0:
        return 0.0, c, sn
    return abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * 6.0), c, sn
