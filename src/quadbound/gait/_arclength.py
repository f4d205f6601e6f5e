"""Compiled pseudo-arclength continuation of a gait family in one parameter.

A point of the family is x = (theta*, gamma_b, gamma_f, lambda), lambda one of the shape
parameters r, p, j or the targets y*, Fr, thetadot* (``PARAMETERS``, by index ``which``). The
three apex residuals R(x) (``_newton._residual``) vanish on the family; the tangent t spans the
null space of the 3x4 extended Jacobian [dR/du | dR/dlambda]. A step predicts x + ds t and
corrects by Newton on R = 0 plus the arclength constraint t . (x - x_pred) = 0 (a 4x4 system),
so the family turns at folds (where dR/du is singular but the extended Jacobian is not).

Derivatives: all in ``extended`` (the one place where an exact monodromy drops in: the flag
U_FROM_SOLVER takes dR/du from ``_newton.residual_jacobian``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..numerics import FAST as _FAST
from ..numerics import INNER as _INNER
from ..numerics import gauss
from ..status import stage_codes
from . import _newton
from ._kernel import OK
from ._newton import _residual, _workspace, residual_jacobian

PARAMETERS = ("r", "p", "j", "apex_height", "froude", "pitch_rate")
N_SHAPE = 3  # PARAMETERS[:3] are par columns 0-2 (P_R, P_P, P_J); the rest target columns
# the pitch rate's index as reach passes it: an int64 as from family.py (a literal 5 would compile
# the whole continuation tree once more in a process that also traces a family)
_PITCH_RATE = np.int64(PARAMETERS.index("pitch_rate"))

_FAMILY = stage_codes("family")
CONVERGED = _FAMILY["ok"]
RANGE_END = CONVERGED  # the family reached an end of the parameter range: a normal end
STEP_TOO_SMALL = _FAMILY["step_too_small"]
MAX_POINTS = _FAMILY["max_points"]
START_FAILS = _FAMILY["start_fails"]
STRIDE_FAILS = _FAMILY["stride_fails"]
NOT_CONVERGED = _FAMILY["not_converged"]
TURNED = _FAMILY["turned"]

U_FROM_SOLVER = True  # dR/du from _newton.residual_jacobian (exact: the monodromy)
DIFF_STEP = 1e-7  # relative central-difference step: the map bends on a 1e-5 scale near grazing
CORRECTOR_ITERATIONS = 8
GROW, SHRINK = 1.5, 0.5
CHORD_QUICK = 4  # chord iterations of a quick correction (the step grows after one)
MIN_ALIGNMENT = 0.9  # cosine between successive tangents: a sharper turn halves the step


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_INNER)
def _place(par, targets, which, lam, par_w, targets_w):
    """par_w, targets_w: copies of par, targets with the parameter ``which`` set to lam."""
    for q in range(par.shape[0]):
        par_w[q] = par[q]
    for q in range(3):
        targets_w[q] = targets[q]
    if which < N_SHAPE:
        par_w[which] = lam
    else:
        targets_w[which - N_SHAPE] = lam


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_INNER)
def _solve(a, b, x):
    """x = a^-1 b (n x n, numerics.gauss; a, b overwritten); det."""
    return gauss(a, b, b.shape[0], x)


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def extended(par, targets, which, x, r, jac):
    """Residuals r (3) and the extended Jacobian jac (3x4) at x; False where a stride fails.

    The one place of the family's derivatives. With U_FROM_SOLVER the dR/du columns come from
    ``_newton.residual_jacobian`` (the exact monodromy); without it, like
    dR/dlambda, from central differences of the residual: residual_jacobian's forward
    differences are too coarse near grazing strides (entries ~1e4 with a smallest singular
    value ~0.4: a 3e-4 relative error stalls the corrector short of the fold).
    """
    par_w = np.empty_like(par)
    targets_w = np.empty(3)
    u = x[:3].copy()
    _place(par, targets, which, x[3], par_w, targets_w)
    if U_FROM_SOLVER:
        jac_u = np.empty((3, 3))
        if not residual_jacobian(par_w, targets_w, u, r, jac_u):
            return False
        for i in range(3):
            for q in range(3):
                jac[i, q] = jac_u[i, q]
    ws = _workspace()
    if not U_FROM_SOLVER and _residual(par_w, targets_w, u, ws, r) != OK:
        return False
    r_plus = np.empty(3)
    r_minus = np.empty(3)
    for q in range(3 if U_FROM_SOLVER else 0, 4):
        y = x.copy()
        h = DIFF_STEP * max(1.0, abs(x[q]))
        y[q] = x[q] + h
        _place(par, targets, which, y[3], par_w, targets_w)
        if _residual(par_w, targets_w, y[:3], ws, r_plus) != OK:
            return False
        y[q] = x[q] - h
        _place(par, targets, which, y[3], par_w, targets_w)
        if _residual(par_w, targets_w, y[:3], ws, r_minus) != OK:
            return False
        for i in range(3):
            jac[i, q] = (r_plus[i] - r_minus[i]) / (2.0 * h)
    return True


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_INNER)
def _bordered(jac, t, a):
    """a = [jac; t] (4x4)."""
    for i in range(3):
        for q in range(4):
            a[i, q] = jac[i, q]
    for q in range(4):
        a[3, q] = t[q]


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_INNER)
def _corrector_step(jac, t, r, x_pred, x, a, b, dx):
    """One Newton step on [R(x); t . (x - x_pred)] = 0 with the bordered matrix [jac; t]: x
    updated in place; False where the matrix is singular or x turns non-finite."""
    g = 0.0
    for q in range(4):
        g += t[q] * (x[q] - x_pred[q])
    _bordered(jac, t, a)
    for i in range(3):
        b[i] = -r[i]
    b[3] = -g
    if _solve(a, b, dx) == 0.0:
        return False
    for q in range(4):
        x[q] += dx[q]
    return math.isfinite(x[0] + x[1] + x[2] + x[3])


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_INNER)
def tangent(jac, t_prev, t):
    """The unit null vector t of jac (3x4) with t . t_prev > 0; det([jac; t]) (0: singular)."""
    a = np.empty((4, 4))
    e = np.zeros(4)
    e[3] = 1.0
    _bordered(jac, t_prev, a)
    if _solve(a, e, t) == 0.0:
        return 0.0
    norm = math.sqrt(t[0] ** 2 + t[1] ** 2 + t[2] ** 2 + t[3] ** 2)
    dot = 0.0
    for q in range(4):
        t[q] /= norm
        dot += t[q] * t_prev[q]
    if dot < 0.0:
        for q in range(4):
            t[q] = -t[q]
    _bordered(jac, t, a)
    return _solve(a, np.zeros(4), np.empty(4))


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def correct(par, targets, which, x_pred, t, tol, x, t_new):
    """Newton on R(x) = 0, t . (x - x_pred) = 0 from x_pred; at convergence the tangent t_new
    (oriented along t). Returns (outcome, iterations, det([dR/dx; t_new]))."""
    r = np.empty(3)
    jac = np.empty((3, 4))
    a = np.empty((4, 4))
    b = np.empty(4)
    dx = np.empty(4)
    for q in range(4):
        x[q] = x_pred[q]
    last = math.inf
    for it in range(CORRECTOR_ITERATIONS + 1):
        if not extended(par, targets, which, x, r, jac):
            return STRIDE_FAILS, it, math.nan
        err = max(abs(r[0]), abs(r[1]), abs(r[2]))
        if err <= tol:
            det = tangent(jac, t, t_new)
            return (CONVERGED if det != 0.0 else NOT_CONVERGED), it, det
        if it == CORRECTOR_ITERATIONS or not err < last:  # no contraction: a smaller step
            return NOT_CONVERGED, it, math.nan
        last = err
        if not _corrector_step(jac, t, r, x_pred, x, a, b, dx):
            return NOT_CONVERGED, it, math.nan
    return NOT_CONVERGED, CORRECTOR_ITERATIONS, math.nan


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_INNER)
def _residual_at(par, targets, which, x, r, ws):
    par_w = np.empty_like(par)
    targets_w = np.empty(3)
    _place(par, targets, which, x[3], par_w, targets_w)
    return _residual(par_w, targets_w, x[:3].copy(), ws, r) == OK


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def correct_chord(par, targets, which, x_pred, t, tol, x, t_new, jac):
    """``correct`` that starts from the Jacobian ``jac`` of the previous point (chord steps:
    one stride each); a step that does not halve the residual takes a fresh Jacobian, and
    one that does not reduce it after a fresh one fails. ``jac`` receives the Jacobian at x."""
    r = np.empty(3)
    a = np.empty((4, 4))
    b = np.empty(4)
    dx = np.empty(4)
    ws = _workspace()
    for q in range(4):
        x[q] = x_pred[q]
    last = math.inf
    fresh = False
    for it in range(2 * CORRECTOR_ITERATIONS + 1):
        ok = (
            extended(par, targets, which, x, r, jac)
            if fresh
            else _residual_at(par, targets, which, x, r, ws)
        )
        if not ok:
            return STRIDE_FAILS, it, math.nan
        err = max(abs(r[0]), abs(r[1]), abs(r[2]))
        if err <= tol:
            if not fresh and not extended(par, targets, which, x, r, jac):
                return STRIDE_FAILS, it, math.nan
            det = tangent(jac, t, t_new)
            return (CONVERGED if det != 0.0 else NOT_CONVERGED), it, det
        if it == 2 * CORRECTOR_ITERATIONS or (fresh and not err < last):
            return NOT_CONVERGED, it, math.nan
        if not fresh and not err < 0.5 * last and it > 0:
            fresh = True  # the chord stalls: a fresh Jacobian here, then Newton
            continue
        last = err
        if not _corrector_step(jac, t, r, x_pred, x, a, b, dx):
            return NOT_CONVERGED, it, math.nan
    return NOT_CONVERGED, 2 * CORRECTOR_ITERATIONS, math.nan


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_INNER)
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_INNER)
def _to_bound(par, targets, which, x0, x1, bound, tol, x, t_new):
    """The family's point at lambda = bound between x0 and x1 (a fixed-lambda corrector from
    their linear interpolation); t_new its tangent oriented along x1 - x0."""
    w = (bound - x0[3]) / (x1[3] - x0[3])
    pred = np.empty(4)
    along = np.empty(4)
    for q in range(4):
        pred[q] = x0[q] + w * (x1[q] - x0[q])
        along[q] = x1[q] - x0[q]
    pred[3] = bound
    fix = np.zeros(4)
    fix[3] = 1.0
    outcome, its, det = correct(par, targets, which, pred, fix, tol, x, t_new)
    if outcome == CONVERGED:
        det = tangent(_jac_at(par, targets, which, x), along, t_new)
    return outcome, det


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_INNER)
def _jac_at(par, targets, which, x):
    jac = np.empty((3, 4))
    extended(par, targets, which, x, np.empty(3), jac)
    return jac


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def march(par, targets, which, x0, t0, ds, ds_min, ds_max, lo, hi, tol, xs, ts, dets, turn=False):
    """Follow the family from (x0, tangent t0) until lambda leaves [lo, hi] (the last point
    is then on the bound), the rows of xs are full, or the step falls below ds_min.

    With ``turn`` it stops at the first fold too (the tangent's lambda component changes
    sign: TURNED). Rows of xs/ts/dets receive the points, their tangents and det([dR/dx; t])
    (its sign changes at a branch point of the family). Step: x + ds t corrected; ds grows by GROW
    after a quick correction, halves after a failure or a turn sharper than MIN_ALIGNMENT.
    Returns (outcome, number of points).
    """
    m = xs.shape[0]
    x = np.empty(4)
    t = np.empty(4)
    pred = np.empty(4)
    jac = np.empty((3, 4))
    jac_last = np.empty((3, 4))
    for q in range(4):
        xs[0, q] = x0[q]
    outcome, _, dets[0] = correct(par, targets, which, x0, t0, tol, xs[0], ts[0])
    if outcome != CONVERGED:
        return START_FAILS, 0
    extended(par, targets, which, xs[0], np.empty(3), jac_last)
    n = 1
    while n < m:
        if ds < ds_min:
            return STEP_TOO_SMALL, n
        for q in range(4):
            pred[q] = xs[n - 1, q] + ds * ts[n - 1, q]
        jac[:, :] = jac_last
        outcome, its, det = correct_chord(par, targets, which, pred, ts[n - 1], tol, x, t, jac)
        if outcome != CONVERGED or _dot(t, ts[n - 1]) < MIN_ALIGNMENT:
            ds *= SHRINK
            continue
        if x[3] < lo or x[3] > hi:
            bound = lo if x[3] < lo else hi
            outcome, det = _to_bound(par, targets, which, xs[n - 1], x, bound, tol, xs[n], ts[n])
            if outcome != CONVERGED:
                ds *= SHRINK
                continue
            dets[n] = det
            return RANGE_END, n + 1
        for q in range(4):
            xs[n, q] = x[q]
            ts[n, q] = t[q]
        dets[n] = det
        jac_last[:, :] = jac
        n += 1
        if turn and ts[n - 1, 3] * ts[0, 3] < 0.0:
            return TURNED, n
        if its <= CHORD_QUICK:
            ds = min(ds * GROW, ds_max)
    return MAX_POINTS, n


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def initial_tangent(par, targets, which, x, direction, t):
    """The tangent at x whose lambda component has the sign of ``direction`` (or, at a fold,
    whose first unknown does); False where a stride fails or the Jacobian is rank deficient."""
    r = np.empty(3)
    jac = np.empty((3, 4))
    if not extended(par, targets, which, x, r, jac):
        return False
    guess = np.zeros(4)
    guess[3] = 1.0
    if tangent(jac, guess, t) == 0.0:
        guess[3], guess[0] = 0.0, 1.0
        if tangent(jac, guess, t) == 0.0:
            return False
    if t[3] * direction < 0.0 or (t[3] == 0.0 and direction < 0.0):
        for q in range(4):
            t[q] = -t[q]
    return True


REACH_POINTS = 64  # arclength steps of the cold start's rescue, at most
REACH_STEP = 0.02


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_INNER)
def reach(par, targets, u, prev, w, w_prev, tol, max_iterations, history, ws, its):
    """The cold start past the end of its natural continuation in pitch rate (``_solver``):
    from the last solution u at pitch rate w (prev at w_prev) the family is followed by
    arclength toward the target pitch rate, up to its first fold (where it turns away from the
    target: the pronk-connected family has no gait there); where it reaches the target,
    Newton there fills u and history. Returns (outcome, iterations, reached)."""
    target = targets[2]
    x0 = np.empty(4)
    t0 = np.empty(4)
    for q in range(3):
        x0[q] = u[q]
        t0[q] = u[q] - prev[q]
    x0[3], t0[3] = w, w - w_prev
    if w == w_prev:
        t0[3] = 1.0 if target > w else -1.0
    xs = np.empty((REACH_POINTS, 4))
    ts = np.empty((REACH_POINTS, 4))
    dets = np.empty(REACH_POINTS)
    lo, hi = min(0.0, target), max(0.0, target)
    ds, ds_max = REACH_STEP, 8 * REACH_STEP
    outcome, n = march(
        par, targets, _PITCH_RATE, x0, t0, ds, 1e-9, ds_max, lo, hi, tol, xs, ts, dets, True
    )
    reached = w
    for q in range(n):
        if abs(xs[q, 3]) > abs(reached) and (xs[q, 3] > 0.0) == (target > 0.0):
            reached = xs[q, 3]
    if outcome != RANGE_END or n == 0 or abs(xs[n - 1, 3] - target) > 1e-12 * max(1.0, abs(target)):
        return _newton.CONTINUATION_STOPPED, its, reached
    for q in range(3):
        u[q] = xs[n - 1, q]
    outcome, its = _newton.newton(
        par, targets, u, tol, max_iterations, history, ws, _newton.NEWTON_I64, None
    )
    return outcome, its, target
