"""Compiler settings and small numerical helpers shared by the compiled kernels."""

from numba import njit

# LLVM fast-math flags that keep IEEE NaN and infinity semantics (no "nnan"/"ninf"), so that the
# kernels' finiteness checks stay meaningful: contraction to FMA, reassociation, reciprocals.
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


@njit(cache=True, inline="always", **INNER)
def illinois(x, f, a, fa, b, fb, side):
    """One step of the Illinois (modified regula falsi) bracketed root search.

    The new point x, value f, replaces the end of the bracket (a, fa), (b, fb) whose value has
    f's sign; when the same end is replaced twice in a row (``side`` remembers which: 1 for a,
    -1 for b) the value kept at the other end is halved. Returns (a, fa, b, fb, side).
    """
    if (f > 0.0) == (fa > 0.0):
        return x, f, b, fb * 0.5 if side == 1 else fb, 1
    return a, fa * 0.5 if side == -1 else fa, x, f, -1
