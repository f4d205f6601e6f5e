"""find_gait against an independent search (scipy on the stride map; tests/gait/independent.py).

Targets: random ones over the paper's ranges, apex height exactly 1, and targets within 0.02
(in pitch rate) short of folds of pronk-connected families. A target enters the set where the
independent search finds a gait; find_gait (from no guess) must find one at >= 99.5 % of them.
"""

import numpy as np
import pytest
from independent import confirm, random_targets, solutions

import quadbound as qb
from quadbound.gait import family as fam


def _near_fold_targets(n, seed):
    """Targets 0.002-0.02 short of the first fold in pitch rate of the pronk-connected family
    (traced from thetadot 0), confirmed by the independent search from the fold's unknowns."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        shape = qb.Shape(r=rng.uniform(10, 30), p=rng.uniform(0.25, 1.0), j=rng.uniform(0.7, 1.45))
        y, fr = rng.uniform(1.05, 1.3), rng.uniform(0.6, 2.4)
        start = qb.find_gait(shape, y, fr, 0.0, stability=False)
        if not start.ok:
            continue
        sign = rng.choice([-1.0, 1.0])
        lo, hi = (-4.0, 0.0) if sign < 0 else (0.0, 4.0)
        curve = fam.trace_family(start, "pitch_rate", lo, hi, max_points=150, events=False)
        turns = np.flatnonzero(np.diff(np.sign(curve.tangent[:, 3])))
        if not len(turns):
            continue
        i = turns[0] if sign > 0 else turns[-1]
        thd = curve.values[i] - sign * rng.uniform(0.002, 0.02)
        u = curve.unknowns[np.argmin(np.abs(curve.values[: i + 1] - thd))]
        if confirm(shape, y, fr, thd, u) is not None:  # hybrd from the family's neighbour
            out.append((shape, y, fr, thd, u))
    return out


def _coverage(targets):
    confirmed, missed = 0, []
    for shape, y, fr, thd, *known in targets:
        if not known and not solutions(shape, y, fr, thd, starts=4):
            continue
        confirmed += 1
        fp = qb.find_gait(shape, y, fr, thd, stability=False)
        if not fp.ok:
            missed.append((shape, y, fr, thd, fp.message))
    return confirmed, missed


@pytest.mark.parametrize(
    ("n", "folds", "seed"),
    [(24, 6, 1), pytest.param(300, 60, 2, marks=pytest.mark.slow)],
)
def test_find_gait_covers_the_independent_search(n, folds, seed):
    targets = random_targets(n, seed) + _near_fold_targets(folds, seed)
    confirmed, missed = _coverage(targets)
    assert confirmed >= n // 2 + folds
    assert len(missed) <= 0.005 * confirmed, missed
