"""The series ground of a stance, per recorded step (compiled helpers of _stance.py): the
quadrature nodes, the interpolant of the spring force F over a step, and the ground's linear
ODE tau_g g' + g = F over the step, by Gauss-Legendre collocation on short steps and exactly on
long ones (_stance.py's docstring gives the method)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..numerics import FAST

N_FRICTION = 4  # nodes per step: order 8, ~1e-13 relative for steps of h omega ~ 0.3
# the ground's collocation stages, and the terms of F's interpolant per step: F at the nodes and
# both ends, F' at both ends
N_GAUSS = N_FRICTION + 4
Z_EXACT = 2.0  # steps of at least Z_EXACT tau_g: the ground's exact solution (below: collocation)


def _gauss_legendre(m: int):
    """Nodes c, weights b on [0, 1] and the collocation matrix A (a_ij = int_0^c_i l_j)."""
    x, w = np.polynomial.legendre.leggauss(m)
    c, b = 0.5 * (x + 1.0), 0.5 * w
    powers = np.arange(m)
    vander = c[None, :] ** powers[:, None]  # [k, j] = c_j^k
    integrals = c[:, None] ** (powers + 1)[None, :] / (powers + 1)[None, :]  # [i, k]
    return c, b, np.linalg.solve(vander, integrals.T).T


GAUSS_C, GAUSS_B, GAUSS_A = _gauss_legendre(N_GAUSS)
FRICTION_C, FRICTION_B, _ = _gauss_legendre(N_FRICTION)


def _ground_fit():
    """The matrix from F's values at the step's start, its N_FRICTION nodes and its end, and
    dF/dv at both ends, to F's coefficients in v = 2 u - 1 (u the fraction of the step)."""
    v = np.r_[-1.0, 2.0 * FRICTION_C - 1.0, 1.0]
    m = np.arange(N_GAUSS)
    slope = m * np.array([-1.0, 1.0])[:, None] ** np.maximum(m - 1, 0)
    return np.linalg.inv(np.vstack([v[:, None] ** m, slope]))


GROUND_FIT = _ground_fit()  # (the interpolant of degree 7 = N_GAUSS - 1)
# the factors (m + q)! / m! of the q-th derivative of v^(m + q), and int_-1^1 v^n dv
FALLING = np.array(
    [
        [math.perm(m + q, q) if m + q < N_GAUSS else 0.0 for q in range(N_GAUSS)]
        for m in range(N_GAUSS)
    ]
)
_MOMENTS = [2.0 / (n + 1) if n % 2 == 0 else 0.0 for n in range(2 * N_GAUSS)]
# int_-1^1 F g' dv = sum_mq coef_m (F) SLOPE_MOMENTS[m, q] coef_q (g)
SLOPE_MOMENTS = np.array(
    [[q * _MOMENTS[m + q - 1] if q else 0.0 for q in range(N_GAUSS)] for m in range(N_GAUSS)]
)


@njit(cache=True, error_model="numpy", fastmath=FAST, _nrt=False)
def _ground_factor(z, lu):
    """LU factors (in place, unit lower) of M = I + z A, the Gauss-Legendre collocation of
    tau_g g' + g = F over a step of z = length / tau_g. Without pivots: for z <= Z_EXACT the
    elimination grows M's entries by at most 1.01 (cond M < 2.3)."""
    n = N_GAUSS
    for r in range(n):
        for q in range(n):
            lu[r, q] = z * GAUSS_A[r, q] + (1.0 if r == q else 0.0)
    for c in range(n):
        for r in range(c + 1, n):
            f = lu[r, c] / lu[c, c]
            lu[r, c] = f
            for q in range(c + 1, n):
                lu[r, q] -= f * lu[c, q]


@njit(cache=True, error_model="numpy", fastmath=FAST, _nrt=False)
def _ground_collocation(lu, z, g, force, stage):
    """(g at the step's end, int F g' dt over it): collocation with stage values G solving
    M G = g + z A F, M's factors in ``lu``."""
    n = N_GAUSS
    for r in range(n):
        acc = 0.0
        for q in range(n):
            acc += GAUSS_A[r, q] * force[q]
        stage[r] = g + z * acc
    for r in range(n):
        for q in range(r):
            stage[r] -= lu[r, q] * stage[q]
    for r in range(n - 1, -1, -1):
        for q in range(r + 1, n):
            stage[r] -= lu[r, q] * stage[q]
        stage[r] /= lu[r, r]
    work = 0.0
    for r in range(n):
        rate = z * GAUSS_B[r] * (force[r] - stage[r])  # the change of g over the node's weight
        g += rate
        work += rate * force[r]
    return g, work


@njit(cache=True, error_model="numpy", fastmath=FAST, _nrt=False)
def _ground_exact(g, coef, signed, plain, decay, series):
    """(g at the step's end, int F g' dt over it), exactly for the force F(v) = sum coef[m] v^m
    over a step of z = length / tau_g >= Z_EXACT; ``signed`` and ``plain`` hold (-e)^q and e^q
    with e = 2 / z, ``decay`` exp(-z). In v = 2 u - 1 (u the fraction of the step),
    g_p = sum_q (-e)^q F^(q)(v) solves tau_g g' + g = F, and with h_p = sum_q e^q F^(q),
    int_0^1 F z exp(-z u) du = h_p(-1) - exp(-z) h_p(1) (by parts, repeatedly), so
        int F dg = int F dg_p - (g - g_p(-1)) (h_p(-1) - exp(-z) h_p(1)).
    Both series end at q = 7 and their terms shrink (e <= 1): no cancellation. ``series``:
    scratch for g_p's coefficients.
    """
    n = N_GAUSS
    gp_lo = gp_hi = hp_lo = hp_hi = 0.0
    for m in range(n):  # coefficient m of g_p and h_p; their values at v = -1 and 1
        gm = hm = 0.0
        for q in range(n - m):
            term = FALLING[m, q] * coef[m + q]
            gm += signed[q] * term
            hm += plain[q] * term
        series[m] = gm
        odd = -1.0 if m % 2 else 1.0
        gp_lo += odd * gm
        gp_hi += gm
        hp_lo += odd * hm
        hp_hi += hm
    work = 0.0
    for m in range(n):  # int_-1^1 F g_p' dv
        acc = 0.0
        for q in range(1, n):
            acc += SLOPE_MOMENTS[m, q] * series[q]
        work += coef[m] * acc
    jump = g - gp_lo
    return gp_hi + jump * decay, work - jump * (hp_lo - decay * hp_hi)
