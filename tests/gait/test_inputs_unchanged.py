"""find_gait and find_gaits leave the caller's arrays alone (issue 14)."""

import numpy as np

import quadbound as qb

SHAPE = qb.Shape(r=20, p=0.6, j=1.0)


def test_find_gait_does_not_modify_the_guess():
    guess = np.array([0.01, 0.40, 0.30])  # float64: once returned as is and overwritten
    kept = guess.copy()
    fp = qb.find_gait(SHAPE, 1.2, 1.5, 1.0, guess=guess)
    assert fp.ok
    assert not np.allclose(fp.unknowns, kept)  # the solution differs from the guess ...
    np.testing.assert_array_equal(guess, kept)  # ... and the guess is untouched
