"""The pronk search's scan brackets every root, also where the stride fails just below it.

At apex height 1 (a vertical leg touches down at the apex) the stride fails (no apex after
liftoff) at small touchdown angles, and the pronk's root can sit just inside the feasible
side of that failure boundary, between two scan points of which the lower one fails
(issue 14). The scan bisects such boundaries; these tests hold find_gait against an
independent dense scan with brentq on every sign change.
"""

import contextlib
import math

import numpy as np
import pytest
from scipy.optimize import brentq

import quadbound as qb
from quadbound.gait import fixedpoint as fpm
from quadbound.model import dynamics as dyn


def _froude_residual(par, targets, gamma):
    """The pronk's Froude residual at touchdown angles gamma (array); NaN where it fails."""
    g = np.atleast_1d(np.asarray(gamma, float))
    u = np.stack([np.zeros_like(g), g, g], axis=1)
    out, _, _, status, _, _ = fpm._strides(par, targets, u)
    res = fpm._residuals(targets, u, out)[:, 1]
    return np.where(status == 0, res, np.nan)


def _dense_pronk_roots(shape, apex_height, froude, n=2000):
    """Every root of the pronk residual a dense scan of gamma brackets (brentq on each sign
    change between two feasible neighbours)."""
    par = dyn.pack_parameters(shape.r, shape.p, shape.j)
    targets = fpm.GaitTargets(apex_height, froude, 0.0)
    lo = math.acos(min(apex_height, 1.0))
    g = np.linspace(lo, 1.45, n + 1)[1:]
    f = _froude_residual(par, targets, g)
    roots = []
    for q in range(n - 1):
        if np.isfinite(f[q]) and np.isfinite(f[q + 1]) and (f[q] > 0) != (f[q + 1] > 0):
            # a stride failing inside the bracket: no root this scan can vouch for
            with contextlib.suppress(ValueError):
                roots.append(
                    brentq(
                        lambda x: _froude_residual(par, targets, x)[0],
                        g[q],
                        g[q + 1],
                        xtol=1e-14,
                        rtol=1e-14,
                    )
                )
    return roots


def test_pronk_just_above_the_failure_boundary_at_apex_height_1():
    """The scan point below the root (gamma 0.0967) fails; the root is at 0.183579."""
    fp = qb.find_gait(qb.Shape(r=14.306, p=0.3702, j=1.1594), 1.0, 0.4923, 0.0)
    assert fp.ok, fp.message
    assert fp.gait == "pronk"
    assert fp.gamma_back == pytest.approx(0.183579, abs=1e-6)
    assert fp.gamma_front == pytest.approx(0.183579, abs=1e-6)


def test_bound_from_a_pronk_just_above_the_failure_boundary():
    """Before the fix: 'no pronk'. The pronk at apex height 1 exists, and its family reaches
    pitch rate 3."""
    fp = qb.find_gait(qb.Shape(r=20.0, p=0.25, j=0.7), 1.0, 0.6, 3.0)
    assert fp.ok, fp.message
    assert fp.gait.startswith("bound")


def _random_targets(n=50, seed=14):
    rng = np.random.default_rng(seed)
    return [
        (
            rng.uniform(10, 30),
            rng.uniform(0.25, 1.0),
            rng.uniform(0.7, 1.45),
            1.0 if q % 2 == 0 else 1.0005,
            rng.uniform(0.4, 2.5),
        )
        for q in range(n)
    ]


def test_find_gait_finds_every_pronk_a_dense_scan_finds():
    """50 random shapes and speeds over the paper's ranges at apex height 1.0 and 1.0005:
    wherever the dense scan finds a pronk, find_gait finds one of its roots."""
    missed, checked = [], 0
    for r, p, j, y, fr in _random_targets():
        shape = qb.Shape(r=r, p=p, j=j)
        roots = _dense_pronk_roots(shape, y, fr)
        if not roots:
            continue
        checked += 1
        fp = qb.find_gait(shape, y, fr, 0.0, stability=False)
        if not (fp.ok and fp.gait == "pronk") or min(abs(fp.gamma_back - g) for g in roots) > 1e-6:
            missed.append((r, p, j, y, fr, roots, fp.status, fp.gamma_back))
    assert checked >= 20  # the batch has pronks to find
    assert not missed, missed
