"""The package's Python-level Newton (numerics.newton) and the Illinois step, against scipy;
the compiled kernels' dense solve (numerics.gauss), against numpy."""

import numpy as np
import pytest
import scipy.optimize
from numba import njit

from quadbound.numerics import FAST, gauss, illinois_step, newton


def _system(x):
    """A nonlinear system with a root scipy finds too: r and its Jacobian."""
    r = np.array([x[0] ** 2 + x[1] ** 2 - 4.0, np.exp(x[0]) + x[1] - 1.0])
    jac = np.array([[2 * x[0], 2 * x[1]], [np.exp(x[0]), 1.0]])
    return r, jac


def test_newton_finds_scipys_root_with_its_line_search():
    found = newton(_system, [1.0, -1.0], tol=1e-13, max_iterations=30)
    reference = scipy.optimize.root(lambda x: _system(x)[0], [1.0, -1.0], tol=1e-14)
    assert found.converged and found.reason == ""
    np.testing.assert_allclose(found.x, reference.x, rtol=0, atol=1e-12)
    assert found.history[-1] <= 1e-13 and found.history[0] > found.history[-1]
    # quadratic convergence: the last steps square the residual (within a factor)
    h = found.history
    assert h[-2] < 1e-4 and h[-1] < 10 * h[-2] ** 2


def test_chord_newton_takes_every_step_and_stops_at_its_limit():
    """With one matrix (the chord method) every step is taken; at the limit it says so."""
    _, fixed = _system(np.array([1.0, -1.0]))
    found = newton(lambda x: (_system(x)[0], fixed), [1.0, -1.0], tol=1e-300,
                   max_iterations=3, line_search=False)  # fmt: skip
    assert not found.converged and found.reason == "too many iterations"
    assert len(found.history) == 4  # the start and three steps


def test_a_failed_start_a_failed_step_and_a_singular_matrix_are_reasons():
    start = newton(lambda x: "the stride fails", [0.0], tol=1e-9, max_iterations=5)
    assert start.reason == "the start fails: the stride fails" and start.history == ()
    calls = []

    def fails_after_the_start(x):
        calls.append(x)
        return _system(x) if len(calls) == 1 else "a trial fails"

    step = newton(fails_after_the_start, [1.0, -1.0], tol=1e-9, max_iterations=5)
    assert step.reason == "the line search found no decrease of the residual"
    assert len(calls) == 1 + 12  # the start and twelve halvings
    calls.clear()
    chord = newton(fails_after_the_start, [1.0, -1.0], tol=1e-9, max_iterations=5,
                   line_search=False)  # fmt: skip
    assert chord.reason == "a trial fails"
    singular = newton(lambda x: (x - 1.0, np.zeros((1, 1))), [0.0], tol=1e-9, max_iterations=5)
    assert singular.reason == "singular Jacobian" and not singular.converged


@pytest.mark.parametrize("fa_sign", [1.0, -1.0])
def test_illinois_step_replaces_the_end_of_the_same_sign_and_halves_the_kept_one(fa_sign):
    a, fa, b, fb = 0.0, fa_sign, 1.0, -fa_sign
    same = illinois_step(0.4, 0.5 * fa_sign, a, fa, b, fb, 1)  # a replaced twice: fb halved
    assert same == (0.4, 0.5 * fa_sign, 1.0, -0.5 * fa_sign, 1)
    other = illinois_step(0.6, -0.5 * fa_sign, a, fa, b, fb, 1)  # b replaced: nothing halved
    assert other == (0.0, fa_sign, 0.6, -0.5 * fa_sign, -1)


def test_the_line_search_keeps_newton_from_diverging():
    """arctan from 1.5: the full Newton steps overshoot and grow (|x| 1.5 -> 1.69 -> 2.32 ...);
    halved until the residual decreases, they converge to 0."""
    found = newton(lambda x: (np.arctan(x), np.diag(1 / (1 + x**2))), [1.5], tol=1e-13,
                   max_iterations=40)  # fmt: skip
    assert found.converged and abs(found.x[0]) < 1e-13
    assert all(b < a for a, b in zip(found.history, found.history[1:], strict=False))
    undamped = newton(lambda x: (np.arctan(x), np.diag(1 / (1 + x**2))), [1.5], tol=1e-13,
                      max_iterations=5, line_search=False)  # fmt: skip
    assert not undamped.converged and undamped.history[-1] > undamped.history[0]


@njit(cache=False)
def _gauss_ieee(a, b, n, x):
    return gauss(a, b, n, x)


@njit(cache=False, error_model="numpy", fastmath=FAST)
def _gauss_fast(a, b, n, x):
    return gauss(a, b, n, x)


@pytest.mark.parametrize("solve", [_gauss_ieee, _gauss_fast], ids=["ieee", "fast"])
def test_gauss_solves_like_numpy(solve):
    """Random well-conditioned systems of 1 to 6 unknowns, in the leading block of a strided
    6x6 view (the machine model's workspace) and with x in b: numpy's solution and det."""
    rng = np.random.default_rng(7)
    for n in range(1, 7):
        for _ in range(20):
            m = rng.standard_normal((n, n)) + n * np.eye(n)[rng.permutation(n)]
            assert np.linalg.cond(m) < 1e3
            rhs = rng.standard_normal(n)
            a = np.zeros((12, 7))[::2, :6]
            a[:n, :n] = m
            b = np.zeros(6)
            b[:n] = rhs
            det = solve(a, b, n, b)
            np.testing.assert_allclose(b[:n], np.linalg.solve(m, rhs), rtol=1e-13, atol=1e-14)
            assert det == pytest.approx(np.linalg.det(m), rel=1e-13)


@pytest.mark.parametrize("solve", [_gauss_ieee, _gauss_fast], ids=["ieee", "fast"])
def test_gauss_returns_zero_for_a_zero_pivot(solve):
    """det 0.0 (the gait's callers' singular status) and x left as it was."""
    for m in ([[1.0, 2.0], [2.0, 4.0]], [[0.0, 1.0], [0.0, 3.0]]):
        x = np.full(2, 9.0)
        assert solve(np.array(m), np.array([1.0, 1.0]), 2, x) == 0.0
        assert np.all(x == 9.0)


def test_the_machine_models_contact_solve_says_where_its_matrix_is_singular():
    """Its contact solve returns False with NaN where a pivot is zero (the stride's status then
    says so, ST_SINGULAR), True with the solution otherwise."""
    from quadbound.robot import _factor as fa

    b = np.array([1.0, 1.0])
    assert not fa._solve(np.array([[1.0, 2.0], [2.0, 4.0]]), b, 2)
    assert np.all(np.isnan(b))
    b = np.array([1.0, 1.0])
    assert fa._solve(np.array([[2.0, 1.0], [1.0, 3.0]]), b, 2)
    np.testing.assert_allclose(b, [0.4, 0.2], rtol=1e-15)


def test_newtons_broyden_update_spares_jacobians_and_finds_the_same_root():
    """With ``broyden`` a step that cut the residual keeps the Jacobian (rank-one updated):
    the same root as with a fresh Jacobian each step, in fewer of the caller's Jacobians."""
    from quadbound.numerics import newton

    def r(x):
        return np.array([x[0] ** 3 + x[1] - 2.0, np.sin(x[0]) + 2.0 * x[1] - 1.0])

    def jac(x, _r):
        calls.append(1)
        return np.array([[3.0 * x[0] ** 2, 1.0], [np.cos(x[0]), 2.0]])

    found = {}
    for rate in (0.0, 0.9):
        calls: list = []
        res = newton(lambda x: (r(x), None), [2.0, 2.0], tol=1e-12, max_iterations=50,
                     jacobian=jac, broyden=rate)  # fmt: skip
        assert res.converged
        found[rate] = (res.x, len(calls))
    np.testing.assert_allclose(found[0.9][0], found[0.0][0], atol=1e-10)
    assert np.max(np.abs(r(found[0.9][0]))) <= 1e-12
    assert found[0.9][1] < found[0.0][1]
