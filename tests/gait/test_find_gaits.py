"""find_gaits against a dense independent search (scipy on the stride map), issue 14."""

import numpy as np
import pytest
from independent import _wrap, confirm, random_targets, residual, solutions

import quadbound as qb
from quadbound.gait import gaits, mirror

# a target whose second gait sits on the upper branch of the pitch-rate family, past its fold
SHAPE = qb.Shape(r=26.12430662054087, p=0.4873390655533676, j=0.8117789376501668)
TARGET = (1.2246279975795777, 1.407379381368677, 1.195757963852536)


@pytest.fixture(scope="module")
def found():
    return qb.find_gaits(SHAPE, *TARGET)


def test_find_gaits_has_every_solution_of_the_dense_search(found):
    reference = solutions(SHAPE, *TARGET, starts=16, seed=6, dense=300)
    assert len(reference) >= 2  # the pronk-connected gait and the upper-branch one
    for u in reference:
        assert any(np.max(np.abs(_wrap(u - f.unknowns))) < 1e-6 for f in found), u


def test_find_gaits_are_distinct_fixed_points(found):
    for a in range(len(found)):
        r = residual(SHAPE, *TARGET, found[a].unknowns)
        assert r is not None and np.max(np.abs(r)) < 1e-9
        for b in range(a + 1, len(found)):
            assert np.max(np.abs(_wrap(found[a].unknowns - found[b].unknowns))) > 1e-6


def test_turned_body_is_the_same_gait(found):
    """Turning the body by pi swaps the hips: (theta + pi, gamma_f, gamma_b) is a gait whose
    stride is the original's with the legs relabelled."""
    fp = found[0]
    image = qb.find_gait(SHAPE, *TARGET, guess=gaits.turned(fp.unknowns))
    assert image.ok and image.iterations == 0
    assert image.stride_time == pytest.approx(fp.stride_time, abs=1e-9)
    assert image.stance_time[::-1] == pytest.approx(fp.stance_time, abs=1e-9)


def _coverage(targets):
    """Solutions of the dense independent search that find_gaits has, of all it found; and
    the pairs of find_gaits' solutions that are the same modulo 2 pi."""
    found_of_reference, reference, duplicates = 0, 0, []
    for shape, y, fr, thd in targets:
        dense = solutions(shape, y, fr, thd, starts=16, seed=6, dense=300)
        found = [f.unknowns for f in qb.find_gaits(shape, y, fr, thd)]
        reference += len(dense)
        found_of_reference += sum(
            any(np.max(np.abs(_wrap(u - f))) < 1e-6 for f in found) for u in dense
        )
        duplicates += [
            (shape, y, fr, thd, a, b)
            for a in range(len(found))
            for b in range(a + 1, len(found))
            if np.max(np.abs(_wrap(found[a] - found[b]))) < 1e-6
        ]
    return found_of_reference, reference, duplicates


@pytest.mark.parametrize(("n", "seed"), [(8, 1), pytest.param(60, 2, marks=pytest.mark.slow)])
def test_find_gaits_covers_the_dense_search_on_random_targets(n, seed):
    """>= 95 % of the distinct solutions a dense independent search finds (issue 14) on random
    targets over the paper's ranges (drawn as test_coverage draws them), none twice."""
    found, reference, duplicates = _coverage(random_targets(n, seed))
    assert reference >= n
    assert found >= 0.95 * reference, (found, reference)
    assert not duplicates


# a target (random_targets(60, 2)[50]) whose asymmetric gait lies on a family that branches off
# the upper symmetric one at a pitchfork (pitch rate ~0.4485) the corrector does not locate
# (next to it, it lands on either branch): switched onto from the bracketing segment's end
PITCHFORK_SHAPE = qb.Shape(r=24.188695860446362, p=0.5087667023448351, j=1.069371222705894)
PITCHFORK_TARGET = (1.0676122651344704, 1.159856625597985, 0.8999372714619422)


def test_find_gaits_has_the_asymmetric_gaits_off_a_pitchfork():
    found = qb.find_gaits(PITCHFORK_SHAPE, *PITCHFORK_TARGET)
    asymmetric = confirm(PITCHFORK_SHAPE, *PITCHFORK_TARGET, [0.89, 1.167, -0.507])
    assert asymmetric is not None and abs(asymmetric[0]) > 0.5  # the independent search's gait
    same = [f for f in found if np.max(np.abs(_wrap(asymmetric - f.unknowns))) < 1e-6]
    assert len(same) == 1
    image = mirror(same[0])  # and its mirror image, the other side of the pitchfork
    assert any(np.max(np.abs(_wrap(image - f.unknowns))) < 1e-6 for f in found), image
