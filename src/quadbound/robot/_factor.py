"""The machine model's linear algebra: the mass matrix's Cholesky factor in the legs-first order
(the legs do not couple: no fill between them; a locked slide held out), its substitutions, and
the constraint system's solve (numerics.gauss, a singular system a status). The right-hand side
(_multibody.py) and the impacts (_impact.py) call them on the workspace's rows (W_*)."""

from __future__ import annotations

import math

from numba import njit

from ..numerics import LEAF as _LEAF
from ..numerics import gauss
from ._layout import (
    W_PIVOT,
)


@njit(cache=True, **_LEAF)
def _root(s):
    """A pivot's square root; NaN where it is <= 0 (M not positive definite: a trial stage state
    far off), which the step control rejects."""
    return math.sqrt(s) if s > 0.0 else math.nan


@njit(cache=True, **_LEAF)
def _cholesky(S, m, r, held):
    """The Cholesky factor of the mass matrix at S's rows m.. into its rows r.. (rows of one
    array, not views: a view or another array passed costs numba reference counts), in the
    order (phi_b, s_b, phi_f, s_f, x, y, theta): the legs do not couple, so in that order the
    factor has no fill between them (each leg a 2 x 2 block, then the torso's three rows
    against all); the factor's rows and columns in that order, the reciprocals of its
    diagonal in row W_PIVOT (a division per row, as LAPACK's potrf). ``held``: bit i set, leg
    i's slide is held at rest (its stop's lock): the factor is then that of the other
    coordinates, and _chosolve gives the slide's acceleration 0 (its pivot's reciprocal 0, its
    column 0), whatever the force on it (the lock's, which the caller reads off its row)."""
    for i in range(2):  # the legs' blocks
        a, k = 3 + 2 * i, 2 * i
        d = _root(S[m + a, a])
        S[r + k, k], S[W_PIVOT, k] = d, 1.0 / d
        if (held >> i) & 1:
            S[r + k + 1, k], S[r + k + 1, k + 1], S[W_PIVOT, k + 1] = 0.0, 1.0, 0.0
            continue
        low = S[m + a + 1, a] * S[W_PIVOT, k]
        d = _root(S[m + a + 1, a + 1] - low * low)
        S[r + k + 1, k], S[r + k + 1, k + 1], S[W_PIVOT, k + 1] = low, d, 1.0 / d
    for t in range(3):  # the torso's rows against the legs' columns
        for i in range(2):
            a, k = 3 + 2 * i, 2 * i
            l0 = S[m + t, a] * S[W_PIVOT, k]
            S[r + 4 + t, k] = l0
            S[r + 4 + t, k + 1] = (S[m + t, a + 1] - l0 * S[r + k + 1, k]) * S[W_PIVOT, k + 1]
    for j in range(3):  # the torso's Schur complement, factored
        for t in range(j, 3):
            s = S[m + t, j]
            for k in range(4 + j):
                s -= S[r + 4 + t, k] * S[r + 4 + j, k]
            if t == j:
                d = _root(s)
                S[r + 4 + j, 4 + j], S[W_PIVOT, 4 + j] = d, 1.0 / d
            else:
                S[r + 4 + t, 4 + j] = s * S[W_PIVOT, 4 + j]


@njit(cache=True, **_LEAF)
def _chosolve(S, r, b, x):
    """S[x] = M^-1 S[b] (x another row than b), M's factor at S's rows r.. (as _cholesky: legs
    first), the substitutions in place in S[x]."""
    for i in range(2):  # forward: the legs, then the torso
        a, k = 3 + 2 * i, 2 * i
        S[x, a] = S[b, a] * S[W_PIVOT, k]
        S[x, a + 1] = (S[b, a + 1] - S[r + k + 1, k] * S[x, a]) * S[W_PIVOT, k + 1]
    for t in range(3):
        s = S[b, t]
        for k in range(4):
            s -= S[r + 4 + t, k] * S[x, 3 + k]
        for u in range(t):
            s -= S[r + 4 + t, 4 + u] * S[x, u]
        S[x, t] = s * S[W_PIVOT, 4 + t]
    for t in range(2, -1, -1):  # back: the torso, then the legs
        s = S[x, t]
        for u in range(t + 1, 3):
            s -= S[r + 4 + u, 4 + t] * S[x, u]
        S[x, t] = s * S[W_PIVOT, 4 + t]
    for i in range(2):
        a, k = 3 + 2 * i, 2 * i
        s = S[x, a + 1]
        for t in range(3):
            s -= S[r + 4 + t, k + 1] * S[x, t]
        S[x, a + 1] = s * S[W_PIVOT, k + 1]
        s = S[x, a] - S[r + k + 1, k] * S[x, a + 1]
        for t in range(3):
            s -= S[r + 4 + t, k] * S[x, t]
        S[x, a] = s * S[W_PIVOT, k]


@njit(cache=True)
def _solve(A, b, n):
    """A[:n, :n] x = b[:n] in place (numerics.gauss): x in b; where A is singular (the contact
    rows dependent) x is NaN and the result False (the stride's status says so)."""
    if gauss(A, b, n, b) == 0.0:
        for i in range(n):
            b[i] = math.nan
        return False
    return True
