"""Compiler settings and small numerical helpers shared by the compiled kernels, and the
package's Python-level Newton iteration (:func:`newton`)."""

from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np
from numba import njit

# LLVM fast-math flags that keep IEEE NaN and infinity semantics (no "nnan"/"ninf"), so that the
# kernels' finiteness checks stay meaningful: contraction to FMA, reassociation, reciprocals.
#
# They make results depend, in the last bits, on whether a process compiled the kernels itself
# or loaded them from numba's cache (measured, issue 25): two cold runs agree bit for bit (in
# either compile order), as do runs on caches written by different programs (the design with
# its forked child, the test suite, a script); cold against cached differ by a few ulp (and a
# DOP853 step more or less on kinked integrands); with FAST empty, cold and cached agree bit for
# bit. A process that mixes the two (an entry loaded from a cache another process wrote while
# compiling another itself) fails test_monodromy's bit-identity of the plain stride and the
# stride with sensitivities by 1.8e-15, which holds all-cold and all-cached. The likely reason
# (inferred, not traced): numba links a copy of every callee into each caller's module, where
# LLVM optimises it again in the caller's context, and with these flags the copies may round
# differently; a cold process runs the callees' own compiles (the first definition of a symbol
# in the JIT), a cached entry its own copies. Tests that depend on a step sequence must allow
# for it. (Also: numba's cache does not see edits to callees in other files, so a cache written
# before a kernel edit keeps the old code in its callers; delete __pycache__ after such edits.)
# Kept for speed (bench_ab's probe, this tree against FAST empty, 5 alternating rounds on a
# loaded machine, issue 25): the stride with sensitivities 0.88x without them (best 29.3k
# against 33.1k strides/s), the plain stride 0.96x (within the noise), find_gait's median no
# slower. Without them, a process that mixes compiled and cached kernels (the warm-up
# children's, quadbound.jit) would agree with one that compiled all.
FAST = {"contract", "reassoc", "arcp", "nsz", "afn"}

# FAST for code that multiplies by a reciprocal on purpose: with "reassoc" or "arcp" LLVM folds
# x * (1 / y) into x / y, which would put the division back behind whatever computes x.
FAST_RECIPROCAL = FAST - {"reassoc", "arcp"}

# Options of compiled helpers that only compiled code calls: no CPython or C-function wrapper is
# generated for them (each costs compile time, once per helper and specialisation).
INNER = {"no_cpython_wrapper": True, "no_cfunc_wrapper": True}

# INNER for helpers that neither allocate nor return arrays (the stride kernel): no reference
# counting of the arrays and views they take and pass on (those calls were ~12% of a stride).
LEAF = {**INNER, "_nrt": False}


def illinois_step(x, f, a, fa, b, fb, side):
    """One step of the Illinois (modified regula falsi) bracketed root search.

    The new point x, value f, replaces the end of the bracket (a, fa), (b, fb) whose value has
    f's sign; when the same end is replaced twice in a row (``side`` remembers which: 1 for a,
    -1 for b) the value kept at the other end is halved. Returns (a, fa, b, fb, side).
    """
    if (f > 0.0) == (fa > 0.0):
        return x, f, b, fb * 0.5 if side == 1 else fb, 1
    return a, fa * 0.5 if side == -1 else fa, x, f, -1


# the same step compiled, for the kernels (the event locator, the solver's bracket)
illinois = njit(cache=True, inline="always", **INNER)(illinois_step)


@njit(cache=True, inline="always", **INNER)
def gauss(a, b, n, x):
    """x[:n] = a[:n, :n]^-1 b[:n] by Gaussian elimination with partial pivoting; det(a[:n, :n]).

    The compiled kernels' one dense solve (the gait's Newton steps, the family's bordered
    systems, the machine model's constraint forces and impacts): the arithmetic of LAPACK's
    getrf/getrs, without np.linalg.solve and det, whose compiled implementations cost several
    seconds of compile time. Inlined, so it takes its caller's fastmath and error model. a[:n, :n]
    and b[:n] are overwritten; x may be b. Returns 0.0 where a pivot is zero (x then unwritten).
    """
    det = 1.0
    for c in range(n):
        p = c
        for i in range(c + 1, n):
            if abs(a[i, c]) > abs(a[p, c]):
                p = i
        if p != c:
            det = -det
            for q in range(n):
                a[c, q], a[p, q] = a[p, q], a[c, q]
            b[c], b[p] = b[p], b[c]
        pivot = a[c, c]
        det *= pivot
        if pivot == 0.0:
            return 0.0
        for i in range(c + 1, n):
            f = a[i, c] / pivot
            for q in range(c + 1, n):
                a[i, q] -= f * a[c, q]
            b[i] -= f * b[c]
    for c in range(n - 1, -1, -1):
        acc = b[c]
        for q in range(c + 1, n):
            acc -= a[c, q] * x[q]
        x[c] = acc / a[c, c]
    return det


def leg_pair(values: Iterable[float]) -> tuple[float, float]:
    """A per-leg (back, front) pair as two floats; a ValueError unless there are exactly two."""
    back, front = values
    return float(back), float(front)


@dataclass(frozen=True)
class NewtonResult:
    """Where :func:`newton` stopped: ``x`` and its ``residual``, whether max |r| <= tol, the max
    norms of the residual from the start's on (``history``), and ``reason`` ("" if converged)."""

    x: np.ndarray
    residual: np.ndarray | None
    converged: bool
    history: tuple[float, ...]
    reason: str

    def to_dict(self) -> dict:
        return {
            "x": self.x.tolist(),
            "residual": None if self.residual is None else self.residual.tolist(),
            "converged": self.converged,
            "history": list(self.history),
            "reason": self.reason,
        }


# what ``evaluate`` gives :func:`newton`: (r, J) at x (J None: ``jacobian``'s), or why x
# cannot be evaluated
Evaluation = tuple[np.ndarray, np.ndarray | None] | str


def newton(
    evaluate: Callable[[np.ndarray], Evaluation],
    x0,
    *,
    tol: float,
    max_iterations: int,
    line_search: bool = True,
    halvings: int = 12,
    start: Evaluation | None = None,
    jacobian: Callable[[np.ndarray, np.ndarray], np.ndarray | str] | None = None,
    broyden: float = 0.0,
) -> NewtonResult:
    """Newton-Raphson on r(x) = 0 in the max norm, the Python-level one of the package.

    ``evaluate(x)`` returns (r, J): the residual and a Jacobian (at x; or the same matrix each
    time: the chord method), or a str saying why x cannot be evaluated. With ``line_search``
    a step is halved (at most ``halvings`` trials) until max |r| decreases by the Armijo
    fraction 1e-4 of the step; without, every step is taken and a failed evaluation ends the
    search. ``start``: the evaluation at x0 when the caller has it. ``jacobian(x, r)``: the
    Jacobian where ``evaluate`` gives None for it, computed at the accepted iterates only (the
    line search's trials then cost a residual each), or a str saying why it cannot be; a line
    search that fails on a Jacobian ``evaluate`` gave (an update, not ``jacobian``'s) is tried
    again once with ``jacobian``'s. ``broyden`` > 0: where ``evaluate`` gives no Jacobian, a step
    that cut max |r| to at most ``broyden`` times its last keeps the Jacobian with Broyden's
    rank-one update (J + (dr - J dx) dx^T / dx.dx), else the next is ``jacobian``'s."""
    x = np.asarray(x0, float).copy()
    here = evaluate(x) if start is None else start
    if isinstance(here, str):
        return NewtonResult(x, None, False, (), f"the start fails: {here}")
    r, jac = here
    history = [float(np.max(np.abs(r)))]
    for _ in range(max_iterations):
        if history[-1] <= tol:
            break
        fresh = jac is None
        if jac is None:
            got = jacobian(x, r) if jacobian is not None else "no Jacobian"
            if isinstance(got, str):
                return NewtonResult(x, r, False, tuple(history), got)
            jac = got
        try:
            step = np.linalg.solve(jac, -r)
        except np.linalg.LinAlgError:
            return NewtonResult(x, r, False, tuple(history), "singular Jacobian")
        taken = _newton_step(evaluate, x, step, history[-1], line_search, halvings)
        if isinstance(taken, str) and not fresh and jacobian is not None:
            jac = None  # the update failed: once more with the caller's Jacobian
            continue
        if isinstance(taken, str):
            return NewtonResult(x, r, False, tuple(history), taken)
        (x_new, (r_new, jac_new)), norm = taken, float(np.max(np.abs(taken[1][0])))
        if jac_new is None and broyden > 0.0 and norm <= broyden * history[-1]:
            dx = x_new - x
            jac_new = jac + np.outer(r_new - r - jac @ dx, dx) / (dx @ dx)
        x, r, jac = x_new, r_new, jac_new
        history.append(norm)
    converged = history[-1] <= tol
    return NewtonResult(x, r, converged, tuple(history), "" if converged else "too many iterations")


def _newton_step(evaluate, x, step, norm: float, line_search: bool, halvings: int):
    """The next iterate and its evaluation, or why there is none."""
    if not line_search:
        trial = evaluate(x + step)
        return trial if isinstance(trial, str) else (x + step, trial)
    alpha = 1.0
    for _ in range(halvings):
        z = x + alpha * step
        trial = evaluate(z)
        if not isinstance(trial, str) and np.max(np.abs(trial[0])) < (1 - 1e-4 * alpha) * norm:
            return z, trial
        alpha *= 0.5
    return "the line search found no decrease of the residual"
