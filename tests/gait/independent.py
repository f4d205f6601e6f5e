"""An independent search for passive gaits: scipy's root finder on the stride map.

Nothing of the gait solver is used: the pronk angle by a dense scan of the pronk's Froude
residual and brentq, then ``scipy.optimize.root`` (MINPACK hybrd, its own finite-difference
Jacobian) on the three apex equations from structured and random starts around it.
"""

import math

import numpy as np
from scipy.optimize import brentq, root

import quadbound as qb


def random_targets(n, seed):
    """n random targets (shape, y*, Fr, thetadot*) over the paper's ranges, every fourth at
    apex height 1."""
    rng = np.random.default_rng(seed)
    return [
        (
            qb.Shape(r=rng.uniform(10, 30), p=rng.uniform(0.25, 1.0), j=rng.uniform(0.7, 1.45)),
            rng.uniform(1.05, 1.3) if q % 4 else 1.0,
            rng.uniform(0.6, 2.4),
            rng.uniform(-2.0, 2.0),
        )
        for q in range(n)
    ]


def residual(shape, y, fr, thd, u):
    """(theta, xdot, thetadot) residuals of the stride map at unknowns u; None where it fails."""
    res = qb.stride_map(shape, y, u[0], fr, thd, u[1], u[2])
    if int(res.status) != 0:
        return None
    return np.array([float(res.theta) - u[0], float(res.xdot) - fr, float(res.thetadot) - thd])


def pronk_angles(shape, y, fr, n=300):
    """Every touchdown angle of a pronk at (y, Fr) a dense scan brackets."""
    g = np.linspace(math.acos(min(y, 1.0)), 1.45, n + 1)[1:]
    f = np.array([_pronk(shape, y, fr, x) for x in g])
    roots = []
    for q in range(n - 1):
        if np.isfinite(f[q]) and np.isfinite(f[q + 1]) and f[q] * f[q + 1] < 0:
            roots.append(brentq(lambda x: _pronk(shape, y, fr, x), g[q], g[q + 1], xtol=1e-14))
    return roots


def _pronk(shape, y, fr, g):
    r = residual(shape, y, fr, 0.0, (0.0, g, g))
    return math.nan if r is None else r[1]


def solutions(shape, y, fr, thd, *, starts=12, seed=0, tol=1e-9, dense=0):
    """Distinct solutions (theta, gamma_b, gamma_f) found by hybrd from many starts: around
    the pronk's angles, plus ``dense`` starts uniform over theta in +-0.6, angles in +-1.4."""
    rng = np.random.default_rng(seed)
    seeds = [(rng.uniform(-0.6, 0.6), *rng.uniform(-1.4, 1.4, 2)) for _ in range(dense)]
    for g in pronk_angles(shape, y, fr)[:2] or [0.3]:
        seeds += [(0.0, g, g), (0.0, 1.3 * g, 0.7 * g), (0.0, 0.7 * g, 1.3 * g)]
        seeds += [(rng.normal(0, 0.1), *(g * rng.uniform(0.5, 1.6, 2))) for _ in range(starts)]
    found = []
    for s in seeds:
        u = _root(shape, y, fr, thd, np.array(s, float), tol)
        if u is not None and not any(np.max(np.abs(_wrap(u - v))) < 1e-6 for v in found):
            found.append(u)
    return found


def confirm(shape, y, fr, thd, u0, tol=1e-9):
    """The solution hybrd converges to from u0, or None."""
    return _root(shape, y, fr, thd, np.asarray(u0, float), tol)


def _root(shape, y, fr, thd, u0, tol):
    def f(u):
        r = residual(shape, y, fr, thd, u)
        return np.full(3, 1e3) if r is None else r

    sol = root(f, u0, method="hybr", options={"xtol": 1e-13})
    r = residual(shape, y, fr, thd, sol.x)
    return sol.x if r is not None and np.max(np.abs(r)) < tol else None


def _wrap(d):
    return (d + math.pi) % (2 * math.pi) - math.pi
