"""The gait solver's core, compiled: the three apex residuals of a passive gait in (theta,
gamma_b, gamma_f), their Jacobian and damped Newton-Raphson with a backtracking line search.
``_solver`` (the pronk start, the cold start's continuation, paths) and ``_arclength`` (the
pseudo-arclength continuation of a family) both build on it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..numerics import FAST as _FAST
from ..numerics import INNER as _INNER
from ..status import stage_codes
from ._kernel import OK, STRIDE_TOL
from ._linear3 import _copy3, _solve3
from ._monodromy import apex_residuals, exact_residual_jacobian
from ._monodromy import stride_workspace as _workspace

# solver outcomes: the solver's codes of the one status table (quadbound/status.py; converged
# is OK, the messages are the table's)
_SOLVER = stage_codes("solver")
CONVERGED = _SOLVER["ok"]
NO_PRONK = _SOLVER["no_pronk"]
START_FAILS = _SOLVER["start_fails"]
SINGULAR = _SOLVER["singular"]
NO_DECREASE = _SOLVER["no_decrease"]
TOO_MANY = _SOLVER["too_many"]
CONTINUATION_STOPPED = _SOLVER["continuation_stopped"]

FD_STEP = 1e-7  # Newton's forward-difference step
ANGLE_LIMIT = 1.5  # rad: Newton keeps the unknowns within this
MAX_HALVINGS = 12  # line-search halvings per Newton step
# newton's Jacobians: at every iterate (forward differences), or at the first only (forward
# differences or exact) with Broyden's updates after
NEWTON, FD_BROYDEN, EXACT_BROYDEN = 0, 1, 2
# NEWTON as compiled callers pass it: an int64 like the run-time choices, not a literal (numba
# compiles a function once more for each literal argument value)
NEWTON_I64 = np.int64(NEWTON)


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_INNER)
def _residual(par, targets, u, ws, out):
    """Apex residuals (theta, xdot, thetadot) of one stride from the unknowns u; status."""
    # the passive stride: the general model's stance code is never compiled into the solver
    return apex_residuals(par, targets, u, STRIDE_TOL, ws, out, None)


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_INNER)
def _max_abs(r):
    return max(abs(r[0]), abs(r[1]), abs(r[2]))


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def _jacobian(par, targets, u, r0, ws, jac):
    trial = np.empty(3)
    r = np.empty(3)
    for q in range(3):
        _copy3(trial, u)
        trial[q] += FD_STEP
        if _residual(par, targets, trial, ws, r) != OK:
            return False
        for i in range(3):
            jac[i, q] = (r[i] - r0[i]) / FD_STEP
    return True


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def _broyden_update(jac, du, r_old, r_new):
    """Broyden's rank-one update: jac += (dr - jac du) du^T / (du . du), dr = r_new - r_old."""
    dd = du[0] * du[0] + du[1] * du[1] + du[2] * du[2]
    if dd == 0.0:
        return
    for i in range(3):
        miss = r_new[i] - r_old[i] - (jac[i, 0] * du[0] + jac[i, 1] * du[1] + jac[i, 2] * du[2])
        for q in range(3):
            jac[i, q] += miss * du[q] / dd


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_INNER)
def newton(par, targets, u, tol, max_iterations, history, ws, jacobian, exact):
    """Damped Newton from u (updated in place). Returns (outcome, iterations).

    ``jacobian`` NEWTON: the forward-difference _jacobian at every accepted iterate (quadratic
    convergence; the exact one, a stride with sensitivities, costs about as much, ~4.8 plain
    strides against the differences' 3 plus the residual's). FD_BROYDEN, EXACT_BROYDEN: the
    Jacobian at the first iterate only (forward differences; or the exact one, whose stride
    also gives the residual), then Broyden's rank-one update after each accepted step (one
    stride per iteration, superlinear). A Jacobian is computed only where the residual is
    above ``tol``. The choice for the cold start's continuation: _solver.CONTINUATION_JACOBIAN.

    ``exact``: None, or anything else where ``jacobian`` may be EXACT_BROYDEN. With None (the
    solver's own choices) numba prunes the exact Jacobian's branch, so that the solver's tree
    compiles none of the stride with sensitivities (~20 CPU s of a cold compile); EXACT_BROYDEN
    with ``exact`` None is FD_BROYDEN.
    """
    r = np.empty(3)
    r_new = np.empty(3)
    jac = np.empty((3, 3))
    trial = np.empty(3)
    step = np.empty(3)
    lu = np.empty((3, 3))
    minus_r = np.empty(3)
    started = False  # residual and Jacobian from the stride with sensitivities
    # the outer branch is on an argument's type: pruned at compile time where exact is None
    if exact is not None:  # noqa: SIM102 (one branch with `and` would not be pruned)
        if jacobian == EXACT_BROYDEN:
            if exact_residual_jacobian(par, targets, u, ws, r, jac) != OK:
                return START_FAILS, 0
            started = True
    if not started and _residual(par, targets, u, ws, r) != OK:
        return START_FAILS, 0
    history[0] = _max_abs(r)
    if history[0] > tol and not started and not _jacobian(par, targets, u, r, ws, jac):
        return START_FAILS, 0
    for it in range(max_iterations):
        if history[it] <= tol:
            return CONVERGED, it
        for q in range(3):
            minus_r[q] = -r[q]
        if abs(_solve3(jac, minus_r, lu, step)) < 1e-300:
            return SINGULAR, it
        if not (math.isfinite(step[0]) and math.isfinite(step[1]) and math.isfinite(step[2])):
            return SINGULAR, it
        alpha = 1.0
        accepted = False
        for _ in range(MAX_HALVINGS):
            for q in range(3):
                trial[q] = u[q] + alpha * step[q]
            for q in range(1, 3):
                trial[q] = min(ANGLE_LIMIT, max(-ANGLE_LIMIT, trial[q]))
            if _residual(par, targets, trial, ws, r_new) == OK:
                e = _max_abs(r_new)
                if e < (1.0 - 1e-4 * alpha) * history[it] and (
                    e <= tol or jacobian != NEWTON or _jacobian(par, targets, trial, r_new, ws, jac)
                ):
                    if jacobian != NEWTON:
                        for q in range(3):
                            step[q] = trial[q] - u[q]
                        _broyden_update(jac, step, r, r_new)
                    _copy3(u, trial)
                    _copy3(r, r_new)
                    history[it + 1] = e
                    accepted = True
                    break
            alpha *= 0.5
        if not accepted:
            return NO_DECREASE, it
    return (CONVERGED if history[max_iterations] <= tol else TOO_MANY), max_iterations


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def residual_jacobian(par, targets, u, r, jac):
    """Residuals r and their exact Jacobian at u (one stride with sensitivities); False if the
    stride fails."""
    return exact_residual_jacobian(par, targets, u, _workspace(), r, jac) == OK
