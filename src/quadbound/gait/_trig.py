"""cos and sin of an angle near one whose cos and sin are known (compiled helper)."""

import math

from numba import njit

from ..numerics import FAST as _FAST
from ..numerics import LEAF as _LEAF

# Taylor coefficients of sin and cos (|d| <= 0.25: truncation below 1e-17)
_S3, _S5, _S7, _S9, _S11 = ((-1.0) ** k / math.factorial(2 * k + 1) for k in range(1, 6))
_C2, _C4, _C6, _C8, _C10, _C12 = ((-1.0) ** k / math.factorial(2 * k) for k in range(1, 7))


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def rotate(c0, s0, th0, d):
    """cos and sin of th0 + d from those of th0: a short series of d, rotated.

    Within a step the stage pitch angles differ little from the step's start, so this replaces
    two library calls per right-hand side by a few multiplications (error ~1e-17). The series
    are summed in Estrin's order (powers d^2, d^4, d^8 in parallel): a shorter dependency chain
    than Horner's, and the stages of a step wait on it.
    """
    if abs(d) > 0.25:
        return math.cos(th0 + d), math.sin(th0 + d)
    z = d * d
    z2 = z * z
    z4 = z2 * z2
    sd = d * ((1.0 + _S3 * z) + z2 * (_S5 + _S7 * z) + z4 * (_S9 + _S11 * z))
    cd = (1.0 + _C2 * z) + z2 * (_C4 + _C6 * z) + z4 * ((_C8 + _C10 * z) + z2 * _C12)
    return c0 * cd - s0 * sd, s0 * cd + c0 * sd


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def trig(c0, s0, th0, th):
    """cos and sin of th from those of a nearby th0 (see rotate)."""
    return rotate(c0, s0, th0, th - th0)
