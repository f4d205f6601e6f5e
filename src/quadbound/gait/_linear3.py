"""Three-by-three linear algebra for the compiled solvers: the Newton step's solve and copies."""

from __future__ import annotations

from numba import njit

from ..numerics import FAST as _FAST
from ..numerics import INNER as _INNER


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_INNER)
def _copy3(dst, src):
    """dst[:3] = src[:3] (an explicit loop compiles much faster than array slice assignment)."""
    dst[0], dst[1], dst[2] = src[0], src[1], src[2]


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_INNER)
def _solve3(a, b, lu, x):
    """x = a^-1 b for a 3x3 system by Gaussian elimination with partial pivoting; det(a).

    The arithmetic of LAPACK's getrf/getrs, without np.linalg.solve and det, whose compiled
    implementations cost several seconds of compile time.
    """
    for i in range(3):
        for q in range(3):
            lu[i, q] = a[i, q]
        x[i] = b[i]
    det = 1.0
    for c in range(3):
        p = c
        for i in range(c + 1, 3):
            if abs(lu[i, c]) > abs(lu[p, c]):
                p = i
        if p != c:
            det = -det
            for q in range(3):
                lu[c, q], lu[p, q] = lu[p, q], lu[c, q]
            x[c], x[p] = x[p], x[c]
        pivot = lu[c, c]
        det *= pivot
        if pivot == 0.0:
            return 0.0
        for i in range(c + 1, 3):
            f = lu[i, c] / pivot
            for q in range(c + 1, 3):
                lu[i, q] -= f * lu[c, q]
            x[i] -= f * x[c]
    for c in range(2, -1, -1):
        acc = x[c]
        for q in range(c + 1, 3):
            acc -= lu[c, q] * x[q]
        x[c] = acc / lu[c, c]
    return det
