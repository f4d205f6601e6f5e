"""Compiled Newton-Raphson for passive gaits: one call solves one target or a whole path.

The same method as ``fixedpoint.py`` describes (three apex equations in theta, gamma_b,
gamma_f; forward-difference Jacobian from the stride map; backtracking line search; a pronk
start refined by bracketed secant; continuation in pitch rate from the pronk), written against
the stride kernel so that no Python runs between strides. ``solve_path`` solves a sequence of
targets, each from the previous solution, falling back to a cold start where that fails: the
continuation a sweep uses inside each chunk.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..model.layout import N_FULL, N_IWORK, N_PAR, TH, THD, XD, Y
from ..numerics import FAST as _FAST
from ..numerics import INNER as _INNER
from ..numerics import illinois
from ..status import stage_codes
from ._kernel import MAX_PHASES, N_INFO, N_WORK, OK, initial_step, run_passive_stride
from ._monodromy import exact_residual_jacobian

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

# solve_rows modes
FROM_GUESS, COLD, PATH = 0, 1, 2

FD_STEP = 1e-7
PRONK_SCAN = 16
PRONK_EDGE_BISECTIONS = 48  # toward a failure boundary, at most (far below the tolerance)
PRONK_EDGE_MIN = 2  # bisections toward a failure boundary, at least
PRONK_EDGE_SAFETY = 4.0  # the secant's slope factor that keeps a boundary bisection going
PITCH_NODE = 0.25  # continuation nodes of the cold start, in pitch rate
MAX_CONTINUATION_STEPS = 256
STEP_ITERATIONS = 8  # Newton iterations per continuation step (a slower one halves the step)
MAX_HALVINGS = 12
ANGLE_LIMIT = 1.5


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


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def _workspace():
    rec = (
        np.empty(0),
        np.empty((0, N_FULL)),
        np.empty(0, np.int8),
        np.zeros(1, np.int64),
    )
    return (
        np.zeros(N_FULL),
        np.empty((N_WORK, N_FULL)),
        np.zeros(N_IWORK, np.int64),
        np.empty(N_INFO),
        np.zeros(MAX_PHASES, np.int8),
        rec,
    )


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_INNER)
def _residual(par, targets, u, ws, out):
    """Apex residuals (theta, xdot, thetadot) of one stride from the unknowns u; status."""
    s, work, iwork, info, phases, rec = ws
    s[:] = 0.0
    s[Y], s[TH], s[XD], s[THD] = targets[0], u[0], targets[1], targets[2]
    gtd = u[1:3]
    # the passive stride: the general model's stance code is never compiled into the solver
    st, _, _ = run_passive_stride(
        s,
        par,
        gtd,
        3e-11,
        3e-11,
        initial_step(par),
        0.0,
        0.0,
        rec,
        work,
        iwork,
        info,
        phases,
    )
    out[0] = s[TH] - u[0]
    out[1] = s[XD] - targets[1]
    out[2] = s[THD] - targets[2]
    return st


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


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_INNER)
def newton(par, targets, u, tol, max_iterations, history, ws):
    """Damped Newton from u (updated in place). Returns (outcome, iterations).

    Its Jacobian is the forward difference _jacobian. The exact one (one stride with
    sensitivities, _monodromy.exact_residual_jacobian) costs about as much (~4 plain strides,
    against the differences' 3 plus the residual's), and find_gait was not faster with it, in
    alternate runs of bench_find_gait (thread CPU time, 3 rounds): the exact Jacobian computed
    at each accepted iterate (a plain stride per trial): median and 99th percentile from 0.75x
    to 1.5x the differences' (noise); every line-search trial a stride with
    sensitivities: 99th percentile 2.1-2.3x (the continuation's failing steps take many
    trials). residual_jacobian (continuation's tangents) and the multipliers use the exact one.
    """
    r = np.empty(3)
    r_new = np.empty(3)
    jac = np.empty((3, 3))
    trial = np.empty(3)
    step = np.empty(3)
    lu = np.empty((3, 3))
    minus_r = np.empty(3)
    if _residual(par, targets, u, ws, r) != OK or not _jacobian(par, targets, u, r, ws, jac):
        return START_FAILS, 0
    history[0] = _max_abs(r)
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
                    e <= tol or _jacobian(par, targets, trial, r_new, ws, jac)
                ):
                    _copy3(u, trial)
                    _copy3(r, r_new)
                    history[it + 1] = e
                    accepted = True
                    break
            alpha *= 0.5
        if not accepted:
            return NO_DECREASE, it
    return (CONVERGED if history[max_iterations] <= tol else TOO_MANY), max_iterations


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def _pronk_residual(par, targets, u, ws, r, g):
    """The pronk's Froude residual at touchdown angle g (both legs), NaN where the stride fails."""
    u[0], u[1], u[2] = 0.0, g, g
    return r[1] if _residual(par, targets, u, ws, r) == OK else math.nan


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_INNER)
def _pronk_edge(par, targets, u, ws, r, g_fail, g_ok, f_ok):
    """Bisect from the feasible g_ok toward the failing g_fail (the failure boundary).

    A root can sit just inside the feasible side of the boundary, between two scan points of
    which one fails. Returns the first feasible point (g, f) whose residual's sign differs
    from f_ok's (a bracket with g_ok); else the feasible point nearest the boundary reached.
    After PRONK_EDGE_MIN bisections the search goes on only while the residual could still
    change sign before the boundary: the secant through the last two feasible points, its
    slope PRONK_EDGE_SAFETY times steeper (a square-root approach to the boundary changes
    2.4 times faster over the rest of the interval than over the last half), crosses zero
    before g_fail.
    """
    f_far = f_ok
    g_prev, f_prev = g_ok, f_ok
    for q in range(PRONK_EDGE_BISECTIONS):
        m = 0.5 * (g_fail + g_ok)
        if m == g_fail or m == g_ok:  # noqa: SIM109 (the interval is at rounding)
            break
        f = _pronk_residual(par, targets, u, ws, r, m)
        if math.isnan(f):
            g_fail = m
            continue
        g_prev, f_prev, g_ok, f_ok = g_ok, f_ok, m, f
        if (f > 0.0) != (f_far > 0.0):
            break
        if q + 1 >= PRONK_EDGE_MIN:
            slope = (f_ok - f_prev) / (g_ok - g_prev)
            reach = f_ok + PRONK_EDGE_SAFETY * slope * (g_fail - g_ok)
            if (reach > 0.0) == (f_ok > 0.0):
                break
    return g_ok, f_ok


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_INNER)
def _pronk_bracket(par, targets, ws, u, r, bracket):
    """Bracket the smallest-angle root of the pronk residual in gamma; False where none.

    An adaptive scan: PRONK_SCAN angles from the lowest touchdown angle the apex allows
    (acos(y*) for y* < 1; 0, excluded, at y* = 1, where a vertical leg touches down at the
    apex) to 1.45. A sign change between two feasible neighbours brackets a root; where a
    stride fails next to one that succeeds, the failure boundary is bisected for a sign change
    just inside its feasible side; where three feasible neighbours of one sign bend back
    toward zero (the parabola through them changes sign between them), its vertex is evaluated.
    ``bracket`` receives (a, fa, b, fb) with a < b.
    """
    y = targets[0]
    g_lo = math.acos(y) if y < 1.0 else 0.0
    g0 = f0 = g1 = f1 = math.nan  # the last two scan points (f NaN where the stride failed)
    for q in range(PRONK_SCAN):
        g = g_lo + (1.45 - g_lo) * q / (PRONK_SCAN - 1)
        if math.cos(g) >= y:  # touchdown at or above the apex: no stride, a boundary
            g0, f0, g1, f1 = g1, f1, g, math.nan
            continue
        f = _pronk_residual(par, targets, u, ws, r, g)
        a = b = fa = fb = math.nan
        if not math.isnan(f):
            if math.isnan(f1):
                if not math.isnan(g1):  # failure -> success: the boundary just below g
                    ge, fe = _pronk_edge(par, targets, u, ws, r, g1, g, f)
                    a, fa, b, fb = ge, fe, g, f
            elif (f1 > 0.0) != (f > 0.0):
                a, fa, b, fb = g1, f1, g, f
            elif not math.isnan(f0):  # three feasible points of one sign
                # the parabola through them: its vertex, where it bends back toward zero
                d1 = (f1 - f0) / (g1 - g0)
                d2 = (f - f1) / (g - g1)
                c2 = (d2 - d1) / (g - g0)
                if c2 != 0.0:
                    gv = 0.5 * (g0 + g1) - d1 / (2.0 * c2)
                    if g0 < gv < g:
                        fv_model = f1 + d1 * (gv - g1) + c2 * (gv - g0) * (gv - g1)
                        if (fv_model > 0.0) != (f > 0.0):
                            fv = _pronk_residual(par, targets, u, ws, r, gv)
                            if not math.isnan(fv) and (fv > 0.0) != (f > 0.0):
                                if gv < g1:
                                    a, fa, b, fb = g0, f0, gv, fv
                                else:
                                    a, fa, b, fb = g1, f1, gv, fv
        elif not math.isnan(f1):  # success -> failure: the boundary just above g1
            ge, fe = _pronk_edge(par, targets, u, ws, r, g, g1, f1)
            a, fa, b, fb = g1, f1, ge, fe
        if not math.isnan(fa) and not math.isnan(fb) and (fa > 0.0) != (fb > 0.0):
            bracket[0], bracket[1], bracket[2], bracket[3] = a, fa, b, fb
            return True
        g0, f0, g1, f1 = g1, f1, g, f
    return False


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def pronk_angle(par, apex_height, froude, ws):
    """Touchdown angle of the pronk at (y*, Fr), or NaN: adaptive scan, then bracketed secant."""
    targets = np.array([apex_height, froude, 0.0])
    u = np.zeros(3)
    r = np.empty(3)
    bracket = np.empty(4)
    if not _pronk_bracket(par, targets, ws, u, r, bracket):
        return math.nan
    a, fa, b, fb = bracket[0], bracket[1], bracket[2], bracket[3]
    side = 0
    x = b
    for _ in range(80):
        x = (a * fb - b * fa) / (fb - fa)
        f = _pronk_residual(par, targets, u, ws, r, x)
        if math.isnan(f):
            x = 0.5 * (a + b)
            f = _pronk_residual(par, targets, u, ws, r, x)
            if math.isnan(f):
                return math.nan
        a, fa, b, fb, side = illinois(x, f, a, fa, b, fb, side)
        if abs(f) < 1e-13 or b - a < 1e-14:
            break
    return x


# The cold start's memo (see cold_start): the key (par, apex height, Froude number) and the pronk
# angle; then per direction of the pitch rate (negative, positive) the continuation it took:
# the Newton iterations of its last failed try, the node count, and per node the state on
# arrival (pitch rate, the previous node's, step, solution and previous solution) and the
# smallest |step| that failed from there.
MAX_NODES = 64
N_W, N_W_PREV, N_STEP, N_FAIL, N_U, N_PREV = 0, 1, 2, 3, 4, 7
N_NODE = 10
M_PRONK = N_PAR + 2
M_DIR = M_PRONK + 1
D_ITS, D_NODES, D_NODE = 0, 1, 2
D_SIZE = D_NODE + MAX_NODES * N_NODE
N_MEMO = M_DIR + 2 * D_SIZE


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def new_memo():
    memo = np.zeros(N_MEMO)
    memo[0] = math.nan  # matches no key
    return memo


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def _memo_key(memo, par, targets):
    """True when the memo holds this (par, apex height, Froude number); else takes it, cleared."""
    same = memo[N_PAR] == targets[0] and memo[N_PAR + 1] == targets[1]
    for q in range(N_PAR):
        same = same and memo[q] == par[q]
    if not same:
        for q in range(N_PAR):
            memo[q] = par[q]
        memo[N_PAR], memo[N_PAR + 1] = targets[0], targets[1]
        memo[M_DIR + D_NODES] = memo[M_DIR + D_SIZE + D_NODES] = 0.0
    return same


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def _predict(u, prev, w, w_prev, w_next, guess):
    """Secant predictor of the solution at pitch rate w_next from the last two nodes."""
    for q in range(3):
        slope = (u[q] - prev[q]) / (w - w_prev) if w != w_prev else 0.0
        guess[q] = u[q] + slope * (w_next - w)


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def _save_node(memo, d, k, w, w_prev, step, u, prev):
    """Node k of direction d (the memo's last); False when the memo is full."""
    if k >= MAX_NODES:
        return False
    b = d + D_NODE + k * N_NODE
    memo[b + N_W], memo[b + N_W_PREV], memo[b + N_STEP] = w, w_prev, step
    memo[b + N_FAIL] = math.inf
    for q in range(3):
        memo[b + N_U + q], memo[b + N_PREV + q] = u[q], prev[q]
    memo[d + D_NODES] = k + 1
    return True


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def _load_node(memo, d, k, u, prev):
    b = d + D_NODE + k * N_NODE
    for q in range(3):
        u[q], prev[q] = memo[b + N_U + q], memo[b + N_PREV + q]
    return memo[b + N_W], memo[b + N_W_PREV], memo[b + N_STEP]


@njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def cold_start(par, targets, u, tol, max_iterations, history, ws, memo):
    """Solve from no guess: the pronk, then continuation in pitch rate from it.

    The continuation steps on the fixed nodes k * PITCH_NODE short of the target, then onto
    the target, each from a secant predictor by Newton (at most STEP_ITERATIONS); a failed step
    is halved, down to PITCH_NODE / 64: near a fold the family is not followed further.

    The tries do not depend on the target, except where one would pass it and is cut to it.
    ``memo`` (from new_memo) keeps the pronk angle and, per direction, the nodes of the last
    continuation and the tries that failed from each. A later target with the same parameters
    replays them: a try known to succeed moves to the next node, one known to fail halves the
    step, and only the tries cut to the target (once per node) and those beyond the memo are
    computed. The result is exactly that without the memo, for far fewer strides where a sweep
    runs along the pitch rate (past a fold: one Newton solve per point).

    Returns (outcome, iterations, pitch rate reached).
    """
    if not _memo_key(memo, par, targets):
        memo[M_PRONK] = pronk_angle(par, targets[0], targets[1], ws)
    g = memo[M_PRONK]
    if not math.isfinite(g):
        return NO_PRONK, 0, 0.0
    target = targets[2]
    u[0], u[1], u[2] = 0.0, g, g
    if target == 0.0:
        outcome, its = newton(par, targets, u, tol, max_iterations, history, ws)
        return outcome, its, 0.0
    step_iterations = min(max_iterations, STEP_ITERATIONS)
    trial_targets = targets.copy()
    guess = np.empty(3)
    prev = u.copy()
    d = M_DIR + (D_SIZE if target > 0.0 else 0)
    recording = True
    if memo[d + D_NODES] == 0.0:
        _save_node(memo, d, 0, 0.0, 0.0, math.copysign(PITCH_NODE, target), u, prev)
    k = 0
    w, w_prev, step = _load_node(memo, d, 0, u, prev)
    cut_its = -1  # Newton iterations of the failed try cut to the target from node k
    its = 0
    for _ in range(MAX_CONTINUATION_STEPS):
        nodes = int(memo[d + D_NODES]) if recording else k + 1
        w_next = w + step
        fail_at = d + D_NODE + k * N_NODE + N_FAIL
        if abs(w_next) >= abs(target):  # cut to the target: computed once per node
            if cut_its < 0:
                _predict(u, prev, w, w_prev, target, guess)
                outcome, its = newton(par, targets, guess, tol, step_iterations, history, ws)
                if outcome == CONVERGED:
                    _copy3(u, guess)
                    return CONVERGED, its, target
                cut_its = its
            its = cut_its
        elif recording and k + 1 < nodes and w_next == memo[d + D_NODE + (k + 1) * N_NODE]:
            k += 1  # known to succeed
            w, w_prev, step = _load_node(memo, d, k, u, prev)
            cut_its = -1
            continue
        elif recording and abs(step) >= memo[fail_at]:
            its = int(memo[d + D_ITS])  # known to fail (only the last try's count is needed)
        else:
            if recording and k + 1 < nodes:  # a new branch of tries from node k: forget the rest
                memo[d + D_NODES] = k + 1
            trial_targets[2] = w_next
            _predict(u, prev, w, w_prev, w_next, guess)
            outcome, its = newton(par, trial_targets, guess, tol, step_iterations, history, ws)
            if outcome == CONVERGED:
                _copy3(prev, u)
                _copy3(u, guess)
                w_prev, w = w, w_next
                k += 1
                cut_its = -1
                if recording:
                    recording = _save_node(memo, d, k, w, w_prev, step, u, prev)
                continue
            if recording:
                memo[fail_at] = abs(step)
                memo[d + D_ITS] = its
        if abs(step) < PITCH_NODE / 32.0:
            return CONTINUATION_STOPPED, its, w
        step *= 0.5
    return CONTINUATION_STOPPED, its, w  # too many steps


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def solve_rows(par, targets, guess, mode, tol, max_iterations, u_out, out, history):
    """Solve the targets (rows, with parameter rows ``par``) in one compiled call.

    ``mode`` FROM_GUESS: each row by Newton from its row of ``guess`` alone; COLD: each row by
    the cold start; PATH: in order, each from the previous solution (from the secant through
    the last two where the last three rows are equally spaced on a line, as along a grid
    line), with the cold start where that fails (or at the start, or after a failure), so that
    the path follows one gait family, the pronk-connected one, wherever it can. The cold
    starts share one memo. ``u_out`` receives the last iterate of every row (failed rows too);
    ``out`` rows (outcome, iterations, pitch rate reached); ``history`` the residuals of the
    last Newton run.
    The one compiled entry of the solver: each separately compiled caller of the stride kernel
    costs seconds of compile time.
    """
    ws = _workspace()
    memo = new_memo()
    u = np.empty(3)
    solved_run = 0  # consecutive solved rows just before e
    for e in range(targets.shape[0]):
        reached = targets[e, 2]
        if mode == FROM_GUESS:
            _copy3(u, guess[e])
            oc, its = newton(par[e], targets[e], u, tol, max_iterations, history, ws)
        else:
            done = False
            if solved_run >= 2 and mode == PATH and _equal_steps(par, targets, e):
                for q in range(3):  # the secant through the last two solutions
                    u[q] = 2.0 * u_out[e - 1, q] - u_out[e - 2, q]
                oc, its = newton(par[e], targets[e], u, tol, max_iterations, history, ws)
                done = oc == CONVERGED
            if not done and solved_run >= 1 and mode == PATH:
                _copy3(u, u_out[e - 1])
                oc, its = newton(par[e], targets[e], u, tol, max_iterations, history, ws)
                done = oc == CONVERGED
            if not done:
                oc, its, reached = cold_start(
                    par[e], targets[e], u, tol, max_iterations, history, ws, memo
                )
        out[e, 0] = oc
        out[e, 1] = its
        out[e, 2] = reached
        _copy3(u_out[e], u)
        solved_run = solved_run + 1 if oc == CONVERGED else 0


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_INNER)
def _same_step(a, b, c):
    """True when b - a equals c - b (to rounding: the steps of a grid line)."""
    if a == b == c:
        return True  # also infinite entries (a rigid ground)
    return abs((c - b) - (b - a)) <= 1e-9 * (abs(a) + abs(b) + abs(c))


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_INNER)
def _equal_steps(par, targets, e):
    """Rows e - 2, e - 1, e lie equally spaced on a line in parameter space."""
    for q in range(par.shape[1]):
        if not _same_step(par[e - 2, q], par[e - 1, q], par[e, q]):
            return False
    for q in range(3):  # noqa: SIM110 (a generator does not compile)
        if not _same_step(targets[e - 2, q], targets[e - 1, q], targets[e, q]):
            return False
    return True


def solve_one(par, targets, guess, has_guess, tol, max_iterations, u, history):
    """One target: from the guess, else a cold start. Returns (outcome, iterations, reached).

    ``u`` receives the last iterate, ``history`` (length max_iterations + 1) the residuals.
    """
    u_out = np.empty((1, 3))
    out = np.empty((1, 3))
    solve_rows(
        np.require(par, float, "CW")[None],
        np.require(targets, float, "CW")[None],
        np.require(guess, float, "CW")[None],
        FROM_GUESS if has_guess else COLD,
        float(tol),
        int(max_iterations),
        u_out,
        out,
        history,
    )
    u[:] = u_out[0]
    return int(out[0, 0]), int(out[0, 1]), float(out[0, 2])


def solve_path(par, targets, tol, max_iterations, u_out, outcome, iterations):
    """Targets (rows) in order, each from the previous solution, with a cold start fallback.

    ``par`` rows are the packed parameters per point. The previous point's solution seeds the
    next; where that fails (or at the start, or after a failure) the cold start is used, so the
    path follows one gait family, the pronk-connected one, wherever it can. Fills ``u_out``
    (NaN rows where no gait was found), ``outcome`` and ``iterations``.
    """
    targets = np.require(targets, float, "CW")
    m = targets.shape[0]
    u = np.empty((m, 3))
    out = np.empty((m, 3))
    solve_rows(
        np.require(par, float, "CW"),
        targets,
        u,
        PATH,
        float(tol),
        int(max_iterations),
        u,
        out,
        np.empty(int(max_iterations) + 1),
    )
    ok = out[:, 0] == CONVERGED
    u[~ok] = math.nan
    u_out[...] = u
    outcome[...] = out[:, 0]
    iterations[...] = out[:, 1]


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def residual_jacobian(par, targets, u, r, jac):
    """Residuals r and their exact Jacobian at u (one stride with sensitivities); False if the
    stride fails."""
    return exact_residual_jacobian(par, targets, u, _workspace(), r, jac) == OK
