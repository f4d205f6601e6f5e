"""cos and sin of an angle near one whose cos and sin are known (compiled helper)."""

import math

from numba import njit

from ..numerics import FAST as _FAST
from ..numerics import LEAF as _LEAF

# Taylor coefficients of sin and cos (|d| <= 0.25: truncation below 1e-17)
_S3, _S5, _S7, _S9, _S11 = ((-1.0) ** k / math.factorial(2 * k + 1) for k in range(1, 6))
_C2, _C4, _C6, _C8, _C10, _C12 = ((-1.0) ** k / math.factorial(2 * k) for k in range(1, 7))


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def trig(c0, s0, th0, th):
    """cos and sin of th from those of a nearby th0: a short series of the difference, rotated.

    Within a step the stage pitch angles differ little from the step's start, so this replaces
    two library calls per right-hand side by a few multiplications (error ~1e-17).
    """
    d = th - th0
    if abs(d) > 0.25:
        return math.cos(th), math.sin(th)
    d2 = d * d
    sd = d * (1.0 + d2 * (_S3 + d2 * (_S5 + d2 * (_S7 + d2 * (_S9 + d2 * _S11)))))
    cd = 1.0 + d2 * (_C2 + d2 * (_C4 + d2 * (_C6 + d2 * (_C8 + d2 * (_C10 + d2 * _C12)))))
    return c0 * cd - s0 * sd, s0 * cd + c0 * sd
