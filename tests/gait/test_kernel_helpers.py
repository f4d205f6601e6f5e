"""Approximations inside the compiled stride kernel, against numpy."""

import numpy as np
from numba import njit

from quadbound.gait._kernel import _inverse_eighth_root
from quadbound.gait._trig import rotate


@njit
def _eighth_roots(x):
    return np.array([_inverse_eighth_root(v) for v in x])


@njit
def _rotated(c0, s0, th0, d):
    out = np.empty((len(d), 2))
    for i in range(len(d)):
        out[i] = rotate(c0, s0, th0, d[i])
    return out


def test_inverse_eighth_root_within_0_4_percent():
    x = np.logspace(-300, 300, 200_001)
    rel = _eighth_roots(x) * x**0.125 - 1.0
    assert np.max(np.abs(rel)) <= 4e-3


def test_rotate_gives_cos_and_sin_of_the_sum():
    th0 = 0.7
    d = np.linspace(-0.4, 0.4, 8001)  # |d| > 0.25 takes the library functions
    got = _rotated(np.cos(th0), np.sin(th0), th0, d)
    np.testing.assert_allclose(got[:, 0], np.cos(th0 + d), rtol=0, atol=4e-16)
    np.testing.assert_allclose(got[:, 1], np.sin(th0 + d), rtol=0, atol=4e-16)
