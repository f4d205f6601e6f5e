"""Gait families by pseudo-arclength continuation: folds, multipliers, the near-fold example."""

import numpy as np
import pytest
from independent import confirm
from polish import fail_polish

import quadbound as qb
from quadbound.gait import family as fam
from quadbound.gait import fixedpoint as fpm
from quadbound.model import dynamics as dyn

SHAPE = qb.Shape(r=20, p=0.6, j=1.0)


@pytest.fixture(scope="module")
def curve():
    start = qb.find_gait(SHAPE, 1.2, 1.5, 1.0)
    return fam.trace_family(start, "pitch_rate", 0.0, 3.0)


def _solves(value, guess, froude=1.5):
    """A fixed point at pitch rate ``value`` found by Newton from ``guess`` (or None)."""
    fp = qb.find_gait(SHAPE, 1.2, froude, value, guess=guess)
    return fp.unknowns if fp.ok else None


def _interpolated(values, unknowns, value):
    """Unknowns interpolated on the first segment of a branch that brackets ``value``."""
    q = np.flatnonzero((values[:-1] - value) * (values[1:] - value) <= 0)[0]
    w = (value - values[q]) / (values[q + 1] - values[q])
    return unknowns[q] + w * (unknowns[q + 1] - unknowns[q])


def test_family_passes_its_fold_and_comes_back_on_the_upper_branch(curve):
    folds = curve.events_of("fold")
    assert folds, curve.events
    fold = folds[0]
    i = int(np.searchsorted(curve.arclength, fold.arclength))
    assert curve.values[:i].max() <= fold.value + 1e-9  # the fold is the family's maximum
    assert curve.values[i:].max() <= fold.value + 1e-9
    # both branches at a pitch rate just below the fold: two distinct fixed points
    below = fold.value - 0.05
    lower = _interpolated(curve.values[:i], curve.unknowns[:i], below)
    upper = _interpolated(curve.values[i:], curve.unknowns[i:], below)
    a, b = _solves(below, lower), _solves(below, upper)
    assert a is not None and b is not None and np.max(np.abs(a - b)) > 0.05
    # independently: Newton from the fold's unknowns converges just below it, never just above
    u_fold = np.array(fold.unknowns)
    assert _solves(fold.value - 1e-4, u_fold) is not None
    assert _solves(fold.value + 1e-4, u_fold) is None
    # every point of the curve is a fixed point
    for q in range(0, len(curve), 17):
        np.testing.assert_allclose(
            _solves(curve.values[q], curve.unknowns[q]), curve.unknowns[q], atol=1e-8
        )


def test_fold_agrees_between_pitch_rate_and_froude_parametrisations(curve):
    fold = curve.events_of("fold")[0]
    start = qb.find_gait(SHAPE, 1.2, 1.5, fold.value, guess=fold.unknowns)
    assert start.ok
    along_froude = fam.trace_family(start, "froude", 1.45, 1.55, step=0.005)
    folds = along_froude.events_of("fold")
    assert len(folds) == 1
    # the fold point of one parametrisation is the fold point of the other (R = 0, dR/du
    # singular): its location, Froude 1.5, to the solver's accuracy (residuals 1e-10,
    # Jacobian ~1e-7 relative; a fold's parameter is stationary along the arc)
    assert folds[0].value == pytest.approx(1.5, abs=1e-7)
    np.testing.assert_allclose(folds[0].unknowns, fold.unknowns, atol=1e-4)


def test_fold_location_converges_with_the_step(curve):
    fold = curve.events_of("fold")[0]
    start = qb.find_gait(SHAPE, 1.2, 1.5, 1.0)
    finer = fam.trace_family(start, "pitch_rate", 0.0, 3.0, step=0.01).events_of("fold")[0]
    assert finer.value == pytest.approx(fold.value, abs=1e-8)


def test_multipliers_equal_the_fixed_points(curve):
    for q in (5, len(curve) // 2):
        fp = qb.find_gait(SHAPE, 1.2, 1.5, curve.values[q], guess=curve.unknowns[q])
        np.testing.assert_allclose(
            np.sort_complex(curve.multipliers[q]),
            np.sort_complex(fp.eigenvalues),
            rtol=1e-6,
            atol=1e-8,
        )
        assert curve.stable[q] == fp.stable
    # along a shape parameter too: the rows carry the varied r
    start = qb.find_gait(SHAPE, 1.2, 1.5, 0.5)
    along_r = fam.trace_family(start, "r", 15.0, 25.0, step=0.5, events=False)
    q = len(along_r) // 3
    shape = qb.Shape(r=along_r.values[q], p=0.6, j=1.0)
    fp = qb.find_gait(shape, 1.2, 1.5, 0.5, guess=along_r.unknowns[q])
    np.testing.assert_allclose(
        np.sort_complex(along_r.multipliers[q]),
        np.sort_complex(fp.eigenvalues),
        rtol=1e-6,
        atol=1e-8,
    )
    par = dyn.pack_parameters(shape.r, shape.p, shape.j)
    jac = fpm.apex_jacobian(par, fp.apex, fp.unknowns[1:])
    np.testing.assert_allclose(
        np.sort_complex(np.linalg.eigvals(jac)), np.sort_complex(along_r.multipliers[q]), rtol=1e-9
    )


def test_crossed_leg_is_a_label_and_located(curve):
    crossings = curve.events_of("crossed_leg")
    assert crossings  # the front touchdown angle passes through 0 on the lower branch
    e = crossings[0]
    leg = 1 if e.detail == "back leg" else 2
    assert abs(e.unknowns[leg]) < 1e-9
    i = int(np.searchsorted(curve.arclength, e.arclength))
    assert curve.crossed[i - 1, leg - 1] != curve.crossed[i, leg - 1]  # the family goes on


def test_the_curve_says_where_the_polish_fell_back(curve, monkeypatch):
    """Each point's multipliers are at the polished point (True) or, where the polish failed,
    at the curve's own point (False): in the curve, its xarray and its JSON."""
    assert (curve.multipliers_polished == 1).all()
    start = qb.find_gait(SHAPE, 1.2, 1.5, 1.0)
    fail_polish(monkeypatch)  # at every other row of a stability_rows call
    failed = fam.trace_family(start, "pitch_rate", 0.8, 1.2, step=0.05, events=False)
    expected = np.arange(len(failed)) % 2 == 0
    assert len(failed) > 4
    np.testing.assert_array_equal(failed.multipliers_polished, expected.astype(float))
    np.testing.assert_array_equal(failed.to_xarray()["multipliers_polished"].values, expected)
    assert failed.to_dict()["multipliers_polished"] == expected.tolist()


def test_curve_converts(curve):
    ds = curve.to_xarray()
    assert ds["pitch_rate"].dims == ("point",) and ds.sizes["point"] == len(curve)
    assert set(ds["event_kind"].values) <= set(fam.EVENT_KINDS)
    d = curve.to_dict()
    assert len(d["values"]) == len(curve) and d["events"][0]["kind"] in fam.EVENT_KINDS


def test_bad_parameter_and_range():
    start = qb.find_gait(SHAPE, 1.2, 1.5, 1.0)
    with pytest.raises(qb.ParameterError, match="parameter"):
        fam.trace_family(start, "speed", 0.0, 1.0)
    with pytest.raises(qb.ParameterError, match="pitch_rate"):
        fam.trace_family(start, "pitch_rate", 2.0, 3.0)


def test_near_fold_target_of_the_issue_solves():
    """Natural continuation stopped at 1.75; the gait (8.9e-12, 0.975150, 0.475117) exists."""
    shape = qb.Shape(r=12.415, p=0.3116, j=0.8426)
    fp = qb.find_gait(shape, 1.2041, 2.4282, 1.7954)
    assert fp.ok, fp.message
    np.testing.assert_allclose(fp.unknowns, [0.0, 0.975150, 0.475117], atol=2e-6)


def _nearest_one(multipliers, energy_index):
    """The real multiplier nearest 1 other than the energy one."""
    others = np.delete(multipliers, energy_index)
    real = others[np.abs(others.imag) < 1e-12].real
    return real[np.argmin(np.abs(real - 1))]


def test_no_branch_switch_where_the_extended_jacobian_has_full_rank():
    """Along Froude (pitch rate 1) a multiplier crosses +1 near Fr 1.9 (the apex map at fixed
    touchdown angles); the family's extended Jacobian keeps full rank there, so no other
    family branches off: switch_branch says so instead of retracing the same family."""
    start = qb.find_gait(SHAPE, 1.2, 1.5, 1.0)
    curve = fam.trace_family(start, "froude", 1.2, 2.4)
    crossings = curve.events_of("multiplier_plus_one")
    assert len(crossings) == 1 and 1.8 < crossings[0].value < 2.0
    e = crossings[0]
    i = int(np.searchsorted(curve.arclength, e.arclength))
    a, b = (_nearest_one(curve.multipliers[q], curve.energy_index[q]) for q in (i - 1, i))
    assert (a - 1) * (b - 1) < 0  # a real multiplier other than the energy one passes 1
    with pytest.raises(qb.NoSolution, match="full rank"):
        fam.switch_branch(curve, e, 1.2, 2.4)


# a family of symmetric bounds (theta* = 0: each its own mirror image) with the front leg far
# behind its hip, where an asymmetric family branches off (a pitchfork of the time-reversal
# symmetry); its start is found by find_gaits' level-pitch grid
PITCHFORK_SHAPE = qb.Shape(r=24.4, p=0.88, j=0.91)
PITCHFORK_TARGET = (1.1, 1.75, 1.2)
PITCHFORK_GUESS = (0.0, 1.14, -1.03)
NEAR_BRANCH_POINT = 1e-2  # rad (max norm of the unknowns)
PITCHFORK_RANGE = (0.8, 1.6)
# the corrector's accuracy at a rank-deficient point: the square root of its tolerance
AT_BRANCH_POINT = np.sqrt(fpm.TOLERANCE)


@pytest.fixture(scope="module")
def pitchfork():
    start = qb.find_gait(PITCHFORK_SHAPE, *PITCHFORK_TARGET, guess=PITCHFORK_GUESS)
    curve = fam.trace_family(start, "pitch_rate", *PITCHFORK_RANGE)
    points = curve.events_of("branch_point")
    assert len(points) == 1, curve.events
    return curve, points[0], fam.switch_branch(curve, points[0], *PITCHFORK_RANGE)


def test_branch_point_of_the_symmetric_family_is_not_a_fold(pitchfork):
    curve, bp, _ = pitchfork
    assert np.max(np.abs(curve.unknowns[:, 0])) < 1e-6  # symmetric all along
    assert not curve.events_of("fold")
    i = int(np.searchsorted(curve.arclength, bp.arclength))
    assert min(abs(curve.tangent[i - 1, 3]), abs(curve.tangent[i, 3])) > 0.5  # lambda moves on
    # a real multiplier other than the energy one passes +1 there
    a, b = (_nearest_one(curve.multipliers[q], curve.energy_index[q]) for q in (i - 1, i))
    assert (a - 1) * (b - 1) < 0
    at = qb.find_gait(PITCHFORK_SHAPE, 1.1, 1.75, bp.value, guess=bp.unknowns)
    assert at.ok
    others = np.delete(at.eigenvalues, at.energy_index)
    assert np.min(np.abs(others - 1)) < 1e-4
    # the extended Jacobian there is rank deficient: two null vectors
    problem = fam._problem(curve.shape, curve.targets, "pitch_rate")
    sv = np.linalg.svd(problem.jacobian(np.array([*bp.unknowns, bp.value])), compute_uv=False)
    assert sv[-1] < fam.BRANCH_RANK_TOLERANCE * sv[0]


def test_switched_branch_is_an_asymmetric_family_through_the_branch_point(pitchfork):
    curve, bp, branch = pitchfork
    # a family of valid gaits: Newton from each sampled point stays there, and the
    # independent search (hybrd on the stride map) confirms it (not the two ends: the family
    # stops at the edge of the strides' domain, where find_gait's Jacobian strides fail; nor
    # within NEAR_BRANCH_POINT of the branch point, where the two families meet and hybrd's
    # difference Jacobian, singular there, can take it onto the other: seen 3e-5 from it)
    confirmed = 0
    for q in range(1, len(branch) - 1, 23):
        w, u = branch.values[q], branch.unknowns[q]
        fp = qb.find_gait(PITCHFORK_SHAPE, 1.1, 1.75, w, guess=u)
        assert fp.ok and fp.iterations <= 1
        np.testing.assert_allclose(fp.unknowns, u, atol=1e-8)
        if np.max(np.abs(u - np.array(bp.unknowns))) > NEAR_BRANCH_POINT:
            np.testing.assert_allclose(confirm(PITCHFORK_SHAPE, 1.1, 1.75, w, u), u, atol=1e-6)
            confirmed += 1
    assert confirmed >= 6
    # distinct from the symmetric family: the apex pitch leaves 0 (both signs: a pitchfork)
    assert branch.unknowns[:, 0].min() < -0.5 and branch.unknowns[:, 0].max() > 0.5
    # it meets the first family at the branch point: its own branch point is the same point
    met = branch.events_of("branch_point")
    assert len(met) == 1
    assert met[0].value == pytest.approx(bp.value, abs=AT_BRANCH_POINT)
    np.testing.assert_allclose(met[0].unknowns, bp.unknowns, atol=AT_BRANCH_POINT)
    # asymmetric: each gait's mirror image is another gait of the branch at the same pitch rate
    for q in (len(branch) // 4, 3 * len(branch) // 4):
        w, u = branch.values[q], branch.unknowns[q]
        fp = qb.find_gait(PITCHFORK_SHAPE, 1.1, 1.75, w, guess=u)
        image = qb.find_gait(PITCHFORK_SHAPE, 1.1, 1.75, w, guess=fpm.mirror(fp))
        assert image.ok and image.iterations <= 1  # one step from the integration error
        assert abs(image.unknowns[0] + u[0]) < 1e-8 and abs(u[0]) > 0.05
        v = branch.values
        crossings = np.flatnonzero((v[:-1] - w) * (v[1:] - w) < 0)
        solved = [_solves_at(w, branch.unknowns[c : c + 2], v[c : c + 2]) for c in crossings]
        assert any(s is not None and np.max(np.abs(s - image.unknowns)) < 1e-8 for s in solved)


def _solves_at(w, unknowns, values):
    """The pitchfork target's gait at pitch rate w from unknowns interpolated on a segment."""
    u = unknowns[0] + (w - values[0]) / (values[1] - values[0]) * (unknowns[1] - unknowns[0])
    fp = qb.find_gait(PITCHFORK_SHAPE, 1.1, 1.75, w, guess=u)
    return fp.unknowns if fp.ok else None


def test_no_branch_switch_at_a_fold(curve):
    with pytest.raises(qb.ParameterError, match="fold.*must be a branch point"):
        fam.switch_branch(curve, curve.events_of("fold")[0], 0.0, 3.0)
