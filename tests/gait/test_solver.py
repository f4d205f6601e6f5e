"""The compiled solver's cold start: its memo changes the cost, never the result."""

import numpy as np
import pytest

from quadbound.gait import _solver
from quadbound.gait.fixedpoint import MAX_ITERATIONS, TOLERANCE
from quadbound.model import dynamics as dyn

PITCH_RATES = np.round(np.linspace(-2.0, 2.0, 41), 12)


def _alone(par, targets):
    """Each row by its own cold start (a fresh memo), as find_gait solves it."""
    rows = []
    for e in range(len(targets)):
        u = np.empty(3)
        oc, its, reached = _solver.solve_one(
            par[e], targets[e], np.zeros(3), False, TOLERANCE, MAX_ITERATIONS, u,
            np.empty(MAX_ITERATIONS + 1),
        )  # fmt: skip
        rows.append((oc, its, reached, *u))
    return np.array(rows)


@pytest.mark.parametrize("order", ["ascending", "descending", "shuffled"])
def test_cold_starts_sharing_a_memo_equal_each_alone(order):
    """r = 10: the family folds near pitch rate -1.25, so the row holds solved points and
    points where the continuation stops, reached in every order (a sweep meets them both
    ways along its boustrophedon). Shared memo or not: the same outcome, iterations, pitch
    rate reached and last iterate, bit for bit."""
    w = {"ascending": PITCH_RATES, "descending": PITCH_RATES[::-1]}.get(order)
    if w is None:
        w = np.random.default_rng(7).permutation(PITCH_RATES)
    n = len(w)
    par = np.repeat(dyn.pack_parameters(10.0, 0.5, 1.0)[None], n, axis=0)
    targets = np.stack([np.full(n, 1.2), np.full(n, 1.5), w], axis=1)
    u = np.empty((n, 3))
    out = np.empty((n, 3))
    _solver._solve_rows(
        par, targets, u, _solver.COLD, TOLERANCE, MAX_ITERATIONS, u, out,
        np.empty(MAX_ITERATIONS + 1), _solver.CONTINUATION_JACOBIAN,
    )  # fmt: skip
    shared = np.column_stack([out, u])
    alone = _alone(par, targets)
    stopped = alone[:, 0] == _solver.CONTINUATION_STOPPED
    assert stopped.any() and (alone[:, 0] == _solver.CONVERGED).any()
    np.testing.assert_array_equal(shared, alone)


def test_the_memo_is_keyed_on_the_parameters():
    """Alternating shapes: each row's memo is cleared on a new key, and results stay exact."""
    w = np.array([-1.6, -1.6, -1.5, -1.5, -1.4, 1.0])
    par = np.array([dyn.pack_parameters(r, 0.5, 1.0) for r in (10.0, 30.0, 10.0, 30.0, 10.0, 10.0)])
    targets = np.stack([np.full(6, 1.2), np.full(6, 1.5), w], axis=1)
    u = np.empty((6, 3))
    out = np.empty((6, 3))
    _solver._solve_rows(
        par, targets, u, _solver.COLD, TOLERANCE, MAX_ITERATIONS, u, out,
        np.empty(MAX_ITERATIONS + 1), _solver.CONTINUATION_JACOBIAN,
    )  # fmt: skip
    np.testing.assert_array_equal(np.column_stack([out, u]), _alone(par, targets))
