"""Three-by-three linear algebra for the compiled solvers: the Newton step's solve and copies."""

from __future__ import annotations

from numba import njit

from ..numerics import FAST as _FAST
from ..numerics import INNER as _INNER
from ..numerics import gauss


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_INNER)
def _copy3(dst, src):
    """dst[:3] = src[:3] (an explicit loop compiles much faster than array slice assignment)."""
    dst[0], dst[1], dst[2] = src[0], src[1], src[2]


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_INNER)
def _solve3(a, b, lu, x):
    """x = a^-1 b for a 3x3 system (numerics.gauss on a copy lu of a; a and b kept); det(a)."""
    for i in range(3):
        for q in range(3):
            lu[i, q] = a[i, q]
        x[i] = b[i]
    return gauss(lu, x, 3, x)
