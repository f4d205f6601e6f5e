"""Compiled gait solving: one call solves one target or a whole path.

The method ``fixedpoint.py`` describes, on ``_newton``'s core (three apex equations in theta,
gamma_b, gamma_f; Newton with a backtracking line search): a pronk start refined by bracketed
secant, continuation in pitch rate from the pronk (on by pseudo-arclength, ``_arclength``, past
the natural continuation's stop), written against the stride kernel so that no Python runs
between strides. ``solve_path`` solves a sequence of targets, each from the previous solution,
falling back to a cold start where that fails: the continuation a sweep uses inside each chunk.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..model.layout import N_PAR
from ..numerics import FAST as _FAST
from ..numerics import INNER as _INNER
from ..numerics import illinois
from . import _arclength
from ._kernel import OK
from ._newton import (  # noqa: F401 (the solver's outcomes and core, re-exported)
    ANGLE_LIMIT,
    CONTINUATION_STOPPED,
    CONVERGED,
    EXACT_BROYDEN,
    FD_BROYDEN,
    FD_STEP,
    NEWTON,
    NEWTON_I64,
    NO_DECREASE,
    NO_PRONK,
    SINGULAR,
    START_FAILS,
    TOO_MANY,
    _copy3,
    _max_abs,
    _residual,
    _solve3,
    _workspace,
    newton,
    residual_jacobian,
)

# solve_rows modes
FROM_GUESS, COLD, PATH = 0, 1, 2

# A cold start that needs the arclength rescue (never leaves this module: solve_rows stops there
# and its driver runs reach_row, a compiled entry of its own) and the rescue's start state
NEEDS_ARCLENGTH = -1
R_PREV, R_W, R_W_PREV, R_ITS = 0, 3, 4, 5
N_RESCUE = 6

PRONK_SCAN = 16
PRONK_EDGE_BISECTIONS = 48  # toward a failure boundary, at most (far below the tolerance)
PRONK_EDGE_MIN = 2  # bisections toward a failure boundary, at least
PRONK_EDGE_SAFETY = 4.0  # the secant's slope factor that keeps a boundary bisection going
PITCH_NODE = 0.5  # continuation nodes of the cold start, in pitch rate
MIN_PITCH_STEP = 0.25 / 32  # the cold start's continuation halves a failed step down to this
MAX_CONTINUATION_STEPS = 256
STEP_ITERATIONS = 8  # Newton iterations per continuation step (a slower one halves the step)
# the Jacobian of the continuation's steps, one of newton's: bench_find_gait, solver from no guess
# in turn on 1,000 targets, median / 99th percentile against Newton's (forward differences at
# every iterate): differences at the first iterate and Broyden's updates 0.84-0.85 / 0.54-0.62,
# the exact Jacobian there 0.85-0.89 / 0.54-0.61 (three runs; the exact one never faster)
CONTINUATION_JACOBIAN = FD_BROYDEN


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


@njit(cache=True, error_model="numpy", fastmath=_FAST)  # also called from Python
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


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_INNER)
def cold_start(par, targets, u, tol, max_iterations, history, ws, memo, jacobian, rescue, exact):
    """Solve from no guess: the pronk, then continuation in pitch rate from it.

    The continuation steps on the fixed nodes k * PITCH_NODE short of the target, then onto
    the target, each from a secant predictor by Newton (at most STEP_ITERATIONS); a failed step
    is halved, down to MIN_PITCH_STEP / 2; from there the family is followed by pseudo-arclength
    continuation (``_arclength.reach``) to the target, or to the fold where the family turns:
    cold_start then returns NEEDS_ARCLENGTH, u and ``rescue`` holding where reach starts.

    The tries do not depend on the target, except where one would pass it and is cut to it.
    ``memo`` (from new_memo) keeps the pronk angle and, per direction, the nodes of the last
    continuation and the tries that failed from each. A later target with the same parameters
    replays them: a try known to succeed moves to the next node, one known to fail halves the
    step, and only the tries cut to the target (once per node) and those beyond the memo are
    computed. The result is exactly that without the memo, for far fewer strides where a sweep
    runs along the pitch rate (past a fold: one Newton solve per point).

    The steps between nodes take newton's ``jacobian`` (the Jacobian at the first iterate,
    Broyden's updates after: CONTINUATION_JACOBIAN); the step onto the target, whose residual
    history the gait reports, Newton's. ``exact``: newton's (None but where the continuation
    takes the exact Jacobian, EXACT_BROYDEN).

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
        outcome, its = newton(par, targets, u, tol, max_iterations, history, ws, NEWTON_I64, exact)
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
                outcome, its = newton(
                    par, targets, guess, tol, step_iterations, history, ws, NEWTON_I64, exact
                )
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
            outcome, its = newton(
                par, trial_targets, guess, tol, step_iterations, history, ws, jacobian, exact
            )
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
        if abs(step) < MIN_PITCH_STEP:
            break
        step *= 0.5
    # (also after too many steps) on by arclength, to the target or the family's fold: handed to
    # the caller with the state it starts from (see solve_rows)
    for q in range(3):
        rescue[R_PREV + q] = prev[q]
    rescue[R_W], rescue[R_W_PREV], rescue[R_ITS] = w, w_prev, its
    return NEEDS_ARCLENGTH, its, w


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def solve_rows(
    par,
    targets,
    guess,
    mode,
    tol,
    max_iterations,
    u_out,
    out,
    history,
    jacobian,
    start,
    memo,
    rescue,
    exact,
):
    """Solve the targets (rows, with parameter rows ``par``) from row ``start`` on, in one
    compiled call; returns the row where it stopped: the number of rows, or a row whose cold
    start needs the arclength rescue (``out`` row NEEDS_ARCLENGTH, ``rescue`` its state: the
    driver, ``_solve_rows``, runs reach_row on it and calls again from the next row).

    ``mode`` FROM_GUESS: each row by Newton from its row of ``guess`` alone; COLD: each row by
    the cold start; PATH: in order, each from the previous solution (from the secant through
    the last two where the last three rows are equally spaced on a line, as along a grid
    line), with the cold start where that fails (or at the start, or after a failure), so that
    the path follows one gait family, the pronk-connected one, wherever it can. The cold
    starts share one ``memo`` (new_memo). ``u_out`` receives the last iterate of every row
    (failed rows too); ``out`` rows (outcome, iterations, pitch rate reached); ``history`` the
    residuals of the last Newton run; ``jacobian`` the continuation's (cold_start); ``exact``
    None (pruned: no stride with sensitivities in this tree) but with EXACT_BROYDEN.
    The solver's compiled entry for the strides between rescues: each separately compiled
    caller of the stride kernel costs seconds of compile time, and the rescue's tree
    (continuation with exact Jacobians) compiles apart from this one, in parallel at a cold
    start (quadbound.jit).
    """
    ws = _workspace()
    u = np.empty(3)
    solved_run = 0  # consecutive solved rows just before e
    for e in range(start - 1, max(start - 3, -1), -1):
        if out[e, 0] != CONVERGED:
            break
        solved_run += 1
    for e in range(start, targets.shape[0]):
        reached = targets[e, 2]
        if mode == FROM_GUESS:
            _copy3(u, guess[e])
            oc, its = newton(
                par[e], targets[e], u, tol, max_iterations, history, ws, NEWTON_I64, exact
            )
        else:
            done = False
            if solved_run >= 2 and mode == PATH and _equal_steps(par, targets, e):
                for q in range(3):  # the secant through the last two solutions
                    u[q] = 2.0 * u_out[e - 1, q] - u_out[e - 2, q]
                oc, its = newton(
                    par[e], targets[e], u, tol, max_iterations, history, ws, NEWTON_I64, exact
                )
                done = oc == CONVERGED
            if not done and solved_run >= 1 and mode == PATH:
                _copy3(u, u_out[e - 1])
                oc, its = newton(
                    par[e], targets[e], u, tol, max_iterations, history, ws, NEWTON_I64, exact
                )
                done = oc == CONVERGED
            if not done:
                oc, its, reached = cold_start(
                    par[e],
                    targets[e],
                    u,
                    tol,
                    max_iterations,
                    history,
                    ws,
                    memo,
                    jacobian,
                    rescue,
                    exact,
                )
        out[e, 0] = oc
        out[e, 1] = its
        out[e, 2] = reached
        _copy3(u_out[e], u)
        if oc == NEEDS_ARCLENGTH:
            return e
        solved_run = solved_run + 1 if oc == CONVERGED else 0
    return targets.shape[0]


@njit(cache=True, error_model="numpy", fastmath=_FAST)
def reach_row(par, targets, tol, max_iterations, history, u, out, rescue):
    """The arclength rescue of one row's cold start (``_arclength.reach``) from the state
    solve_rows left: u (the last solution) and ``rescue``; fills u and out (the row's
    outcome, iterations, pitch rate reached)."""
    prev = rescue[R_PREV : R_PREV + 3].copy()
    oc, its, reached = _arclength.reach(
        par,
        targets,
        u,
        prev,
        rescue[R_W],
        rescue[R_W_PREV],
        tol,
        max_iterations,
        history,
        _workspace(),
        int(rescue[R_ITS]),
    )
    out[0], out[1], out[2] = oc, its, reached


def _solve_rows(par, targets, guess, mode, tol, max_iterations, u_out, out, history, jacobian):
    """solve_rows over all rows, with reach_row where a cold start needs the rescue."""
    memo = new_memo()
    rescue = np.empty(N_RESCUE)
    exact = True if jacobian == EXACT_BROYDEN else None  # None: one compiled tree without it
    n = targets.shape[0]
    e = 0
    while e < n:
        e = solve_rows(
            par,
            targets,
            guess,
            mode,
            tol,
            max_iterations,
            u_out,
            out,
            history,
            jacobian,
            e,
            memo,
            rescue,
            exact,
        )
        if e < n:
            reach_row(par[e], targets[e], tol, max_iterations, history, u_out[e], out[e], rescue)
            e += 1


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


def solve_one(
    par, targets, guess, has_guess, tol, max_iterations, u, history, jacobian=CONTINUATION_JACOBIAN
):
    """One target: from the guess, else a cold start. Returns (outcome, iterations, reached).

    ``u`` receives the last iterate, ``history`` (length max_iterations + 1) the residuals;
    ``jacobian``: the cold start's continuation's (solve_rows).
    """
    u_out = np.empty((1, 3))
    out = np.empty((1, 3))
    _solve_rows(
        np.require(par, float, "CW")[None],
        np.require(targets, float, "CW")[None],
        np.require(guess, float, "CW")[None],
        FROM_GUESS if has_guess else COLD,
        float(tol),
        int(max_iterations),
        u_out,
        out,
        history,
        jacobian,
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
    _solve_rows(
        np.require(par, float, "CW"),
        targets,
        u,
        PATH,
        float(tol),
        int(max_iterations),
        u,
        out,
        np.empty(int(max_iterations) + 1),
        CONTINUATION_JACOBIAN,
    )
    ok = out[:, 0] == CONVERGED
    u[~ok] = math.nan
    u_out[...] = u
    outcome[...] = out[:, 0]
    iterations[...] = out[:, 1]
