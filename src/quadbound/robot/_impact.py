"""The machine model's impacts, compiled: a new hard row (a foot reaching its slide limit, a
toe stopped on the ground) against every active row, plastic and unilateral (the complementarity
problem of the slide limits and the ground's normal rows, solved by enumeration). The model's
layout is _layout.py's, its right-hand side _multibody.py's."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..numerics import INNER as _INNER
from ..numerics import LEAF as _LEAF
from ._factor import (
    _cholesky,
    _chosolve,
    _solve,
)
from ._layout import (
    M_GROUND,
    M_LOCK,
    M_RST,
    M_SLIP,
    N_WS,
    NQ,
    P_MADD,
    P_RHO,
    P_RIGID,
    P_TF,
    W_JXF,
    W_JZF,
    W_L,
    W_M,
    W_W,
    W_X,
    Y_AF,
)
from ._multibody import (
    _mass_bias,
    _placed,
    _toe_speed,
)


@njit(cache=True, **_LEAF)
def _impact_rows(mask, uni, nu, nr, kind, R, G, v0, on, A, rhs, P, any_limit):
    """impulse's solve with the unilateral rows of ``mask`` in (the others out): P, and whether
    it is the impact's (limits in push, or ``any_limit``; normal rows in push; limits out
    separate)."""
    for r in range(nr):
        on[r] = 1
    for k in range(nu):
        if (mask >> k) & 1 == 0:
            on[uni[k]] = 0
    m = np.int64(0)
    for r in range(nr):  # the reduced system over the rows in
        if on[r] == 0:
            continue
        rhs[m] = 0.0 if R[r] > 0.0 else -v0[r]  # soft rows: J dv + R P = 0
        c2 = 0
        for c in range(nr):
            if on[c] != 0:
                A[m, c2] = G[r, c] + (R[r] if c == r else 0.0)
                c2 += 1
        m += 1
    _solve(A, rhs, m)
    m = 0
    for r in range(nr):
        if on[r] != 0:
            P[r] = rhs[m]
            m += 1
        else:
            P[r] = 0.0
    for r in range(nr):
        if kind[r] >= 2:
            continue
        if on[r] != 0:
            if kind[r] == 1 and P[r] < 0.0:
                return False
            if kind[r] == 0 and P[r] > 0.0 and not any_limit:
                return False
        elif kind[r] == 0:  # out of the impact: the foot leaves its limit
            v = v0[r]
            for c in range(nr):
                v += G[r, c] * P[c]
            if v > -SEPARATION:
                return False
    return True


SEPARATION = 1e-6  # the least speed (l0 / t_s) at which an impact releases a slide limit


@njit(cache=True, **_INNER)
def impulse(p, y, md, new_leg, new_kind):
    """The impact of a new hard row (kind 0: leg new_leg's slide limit; 2: its toe's horizontal
    stop, with the normal row soft, or hard on a rigid ground) with every active row: qdot
    changes in y; returns the kinetic energy lost. The unilateral rows (the slide limits, the
    ground's normal rows) are those of the plastic impact's complementarity problem, solved by
    enumeration (the largest set first): a limit in the impact pushes and ends at rest, one out
    of it separates; a soft normal row in the impact pushes (MuJoCo's never pull). A limit out
    of the impact is released (md updated)."""
    S = np.zeros((N_WS, NQ))  # the workspace's rows (W_*): M, its factor, W, X, the feet's
    _mass_bias(p, y, S)
    qd = y[NQ : 2 * NQ]
    ke0 = 0.0
    for a in range(NQ):
        for b in range(NQ):
            ke0 += 0.5 * qd[a] * S[W_M + a, b] * qd[b]
    _cholesky(S, W_M, W_L, np.int64(0))  # (the impact's own limit rows)
    rho = p[P_RHO]
    J = np.zeros((6, NQ))
    W = W_W  # S's rows of the force directions: J but for a placed leg's
    R = np.zeros(6)
    kind = np.zeros(6, np.int64)
    leg = np.zeros(6, np.int64)
    nr = np.int64(0)  # (an int64 from the start: a literal 0 would compile callees twice)
    for i in range(2):
        ph, sl = 3 + 2 * i, 4 + 2 * i
        if md[M_LOCK + i] != 0:
            J[nr, sl] = 1.0
            kind[nr], leg[nr] = 0, i
            nr += 1
        if md[M_GROUND + i] != 0:
            if p[P_RIGID] != 0.0 or p[P_MADD] > 0.0:
                for a in range(NQ):
                    J[nr, a] = S[W_JZF + i, a]
                R[nr] = 0.0 if p[P_RIGID] != 0.0 else 1.0 / p[P_MADD]
                kind[nr], leg[nr] = 1, i
                nr += 1
            if md[M_SLIP + i] != 0:  # a slipping toe: no stop (its friction ~ the soft
                continue  # normal row's impulse, of order the added mass, is left out)
            lever = rho * math.cos(y[ph] + y[2])  # the toe's tip
            for a in range(NQ):
                J[nr, a] = S[W_JXF + i, a]
            J[nr, 2] += lever
            J[nr, ph] += lever
            kind[nr], leg[nr] = 2, i
            nr += 1
    for r in range(nr):
        for a in range(NQ):
            S[W + r, a] = J[r, a]
    for i in range(2):
        if _placed(p, md, i):  # the placed leg keeps its absolute angle through the impact
            J[nr, 2] = 1.0
            J[nr, 3 + 2 * i] = 1.0
            S[W + nr, 3 + 2 * i] = 1.0
            kind[nr], leg[nr] = 3, i
            nr += 1
    G = np.empty((6, 6))  # J M^-1 W^T + R
    v0 = np.empty(6)
    for r in range(nr):
        _chosolve(S, W_L, W + r, W_X + r)
    for r in range(nr):
        v = 0.0
        for a in range(NQ):
            v += J[r, a] * qd[a]
        v0[r] = v
        for c in range(nr):
            w = 0.0
            for a in range(NQ):
                w += J[r, a] * S[W_X + c, a]
            G[r, c] = w
    uni = np.empty(6, np.int64)  # the unilateral rows
    nu = np.int64(0)
    for r in range(nr):
        if kind[r] < 2:
            uni[nu] = r
            nu += 1
    A = np.empty((6, 6))
    rhs = np.empty(6)
    on = np.empty(6, np.int64)
    P = np.zeros(6)
    best = -1
    # pass 0: the sets with every limit in (the most rows first); 1: any set, a limit out of the
    # impact only when it separates at SEPARATION at least (slower, the foot stays on its limit
    # and is released at the acceleration level, _settle: else both feet re-hit their limits in
    # turn without end, a Zeno sequence); 2: every limit in, pushing or not
    best = -1
    for stage in range(3):
        for count in range(nu, -1, -1):
            for mask in range(1 << nu):
                bits = 0
                limits_out = False
                for k in range(nu):
                    bits += (mask >> k) & 1
                    if kind[uni[k]] == 0 and (mask >> k) & 1 == 0:
                        limits_out = True
                if bits != count or (limits_out and stage != 1):
                    continue
                if _impact_rows(mask, uni, nu, nr, kind, R, G, v0, on, A, rhs, P, stage == 2):
                    best = mask
                    break
            if best >= 0:
                break
        if best >= 0:
            break
    for r in range(nr):
        if kind[r] == 0 and on[r] == 0:
            md[M_LOCK + leg[r]] = 0
    both = md[M_RST] != 0 and md[M_RST + 1] != 0
    for a in range(NQ):
        dv = 0.0
        for r in range(nr):
            dv += S[W_X + r, a] * P[r]
        qd[a] += dv
        if a < 3 and not both:  # the servo's low-passed torso acceleration takes the impulse
            y[Y_AF + a] += dv / p[P_TF]  # (run.py's filter on MuJoCo's qacc does)
    for i in range(2):  # a slipping toe the impact turned back sticks
        if md[M_GROUND + i] != 0 and md[M_SLIP + i] * _toe_speed(p, y, i) <= 0.0:
            md[M_SLIP + i] = 0
    ke1 = 0.0
    for a in range(NQ):
        for b in range(NQ):
            ke1 += 0.5 * qd[a] * S[W_M + a, b] * qd[b]
    return ke0 - ke1
