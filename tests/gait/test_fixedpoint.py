"""Passive periodic gaits: symmetry, Newton's convergence, stability, SI robots, families."""

import math
import time

import numpy as np
import pytest
from reference import reference_stride
from robots import SCOUT_II

import quadbound as qb
from quadbound.gait import _newton, _solver, continue_gait
from quadbound.gait import fixedpoint as fpm
from quadbound.model import dynamics as dyn
from quadbound.model import units

SHAPE = qb.Shape(r=20, p=0.6, j=1.0)


@pytest.mark.parametrize("pitch_rate", [0.0, 0.5, 1.0, -1.0, 2.0])
def test_symmetric_fixed_point_is_time_reversal_symmetric(pitch_rate):
    fp = qb.find_gait(SHAPE, 1.2, 1.5, pitch_rate)
    assert fp.ok, fp.message
    assert abs(fp.theta_apex) < 1e-9
    # each leg lifts off at minus the other leg's touchdown angle
    np.testing.assert_allclose(fp.liftoff_angle, [-fp.gamma_front, -fp.gamma_back], atol=1e-8)
    assert fp.residual <= fpm.TOLERANCE
    assert abs(fp.y_residual) < 1e-9  # the y equation holds without being solved (energy)
    expected = (
        "pronk"
        if pitch_rate == 0
        else ("bound_back_first" if pitch_rate > 0 else "bound_front_first")
    )
    assert fp.gait == expected


def test_mirror_image_is_a_solution():
    fp = qb.find_gait(SHAPE, 1.2, 1.5, 1.0)
    par = dyn.pack_parameters(SHAPE.r, SHAPE.p, SHAPE.j)
    image = qb.gait.mirror(fp)
    out, *_ = fpm._strides(par, fp.targets, image)
    assert np.max(np.abs(fpm._residuals(fp.targets, image, out))) < 1e-9
    # an asymmetric start (theta != 0 and unequal angles) mirrors to a different start whose
    # stride is the time- and x-reversed one: same stride time
    u = np.array([0.05, 0.36, 0.31])
    apex = np.array([[1.2, u[0], 1.5, 1.0]])
    fwd = qb.stride_map(SHAPE, *apex[0], u[1], u[2])
    back = qb.stride_map(
        SHAPE,
        fwd.y,
        -fwd.theta,
        fwd.xdot,
        fwd.thetadot,
        -fwd.liftoff_angle[1],
        -fwd.liftoff_angle[0],
    )
    np.testing.assert_allclose([back.y, -back.theta, back.xdot, back.thetadot], apex[0], atol=1e-8)
    assert back.stride_time == pytest.approx(fwd.stride_time, abs=1e-8)


def test_newton_converges_quadratically():
    fp = qb.find_gait(SHAPE, 1.2, 1.5, 1.0)
    e = np.array(fp.residual_history)
    assert len(e) >= 4
    # in the asymptotic range (below 1e-2, above the noise floor) log e_{k+1} ~ 2 log e_k
    for a, b in zip(e[:-1], e[1:], strict=True):
        if a < 1e-2 and b > 1e-11:
            assert math.log(b) / math.log(a) > 1.7, e


def test_the_solver_integrates_at_the_stride_maps_tolerance():
    # Newton's residual is the public stride map's at its default tolerance: the gait it
    # returns is a fixed point of qb.stride_map to the solver's tolerance, not of another map
    fp = qb.find_gait(SHAPE, 1.2, 1.5, 1.0)
    res = qb.stride_map(SHAPE, 1.2, fp.theta_apex, 1.5, 1.0, fp.gamma_back, fp.gamma_front)
    residual = max(abs(res.theta - fp.theta_apex), abs(res.xdot - 1.5), abs(res.thetadot - 1.0))
    assert residual <= fpm.TOLERANCE
    assert residual == pytest.approx(fp.residual, abs=1e-13)


def test_energy_eigenvalue_and_perturbation_growth():
    fp = qb.find_gait(SHAPE, 1.2, 1.5, 0.5)
    lam = np.array(fp.eigenvalues)
    assert abs(lam[fp.energy_index] - 1) < 1e-6
    rho = fp.spectral_radius
    assert rho > 1 and not fp.stable  # passive bounding is unstable (eigenvalues in closing note)
    # iterate the map from a small energy-preserving perturbation: growth per stride -> rho
    par = dyn.pack_parameters(SHAPE.r, SHAPE.p, SHAPE.j)
    x0 = fp.apex
    jac = fpm.apex_jacobian(par, x0, fp.unknowns[1:])
    values, vectors = np.linalg.eig(jac)
    dominant = np.argmax(np.where(np.arange(4) == fp.energy_index, 0, np.abs(values)))
    v = np.real(vectors[:, dominant])
    x = x0 + 1e-9 * v / np.linalg.norm(v)
    norms = []
    for _ in range(4):
        res = qb.stride_map(SHAPE, *x, fp.gamma_back, fp.gamma_front)
        x = res.apex
        norms.append(np.linalg.norm(x - x0))
    growth = np.array(norms[1:]) / np.array(norms[:-1])
    np.testing.assert_allclose(growth, abs(values[dominant]), rtol=0.02)
    assert abs(values[dominant]) == pytest.approx(rho, rel=1e-9)


def test_jacobian_step_is_converged():
    """The documented central-difference step gives the Jacobian to ~1e-6 (vs 10x the step)."""
    fp = qb.find_gait(SHAPE, 1.2, 1.5, 1.0)
    par = dyn.pack_parameters(SHAPE.r, SHAPE.p, SHAPE.j)
    a = fpm.apex_jacobian(par, fp.apex, fp.unknowns[1:], step=fpm.STABILITY_STEP)
    b = fpm.apex_jacobian(par, fp.apex, fp.unknowns[1:], step=10 * fpm.STABILITY_STEP)
    c = fpm.apex_jacobian(par, fp.apex, fp.unknowns[1:], step=0.1 * fpm.STABILITY_STEP)
    scale = np.max(np.abs(a))
    assert np.max(np.abs(a - b)) / scale < 1e-5  # truncation O(h^2)
    assert np.max(np.abs(a - c)) / scale < 1e-5  # integration noise O(tol / h)


@pytest.mark.parametrize("pitch_deg_s", [0.0, 100.0, 200.0, -200.0, 300.0])
def test_scout_ii_in_si_against_reference(pitch_deg_s):
    shape = SCOUT_II.shape
    y = units.length_to_dimensionless(SCOUT_II, 0.35)
    fr = units.speed_to_froude(SCOUT_II, 1.0)
    thd = units.rate_to_dimensionless(SCOUT_II, math.radians(pitch_deg_s))
    assert y == pytest.approx(1.08359, rel=1e-5) and fr == pytest.approx(0.56206, rel=1e-5)
    fp = qb.find_gait(shape, y, fr, thd)
    assert fp.ok, fp.message
    ref = reference_stride(
        shape.r, shape.p, shape.j, y, fp.theta_apex, fr, thd, fp.gamma_back, fp.gamma_front
    )
    assert ref["status"] == "ok" and ref["phases"] == fp.phases
    np.testing.assert_allclose(ref["apex"], fp.apex, atol=1e-8)  # periodic in the reference too
    assert ref["stride_time"] == pytest.approx(fp.stride_time, abs=1e-8)


@pytest.mark.parametrize(
    ("apex_height", "froude"), [(0.5, 1.5), (0.3, 1.5), (1.2, 60.0), (1.2, 0.0)]
)
def test_no_gait_is_a_quick_status(apex_height, froude):
    t = time.perf_counter()
    fp = qb.find_gait(SHAPE, apex_height, froude, 0.0)
    assert time.perf_counter() - t < 1.0  # a status, never a hang (generous bound)
    # below the leg length, at 60 times gravity's speed or at none, no pronk leaves the apex to
    # start the continuation from: the solver never ran, so no gait (not "not converged")
    assert fp.status == qb.GaitStatus.NO_GAIT and fp.status == "no gait"
    assert fp.message == "no pronk at this apex height and speed to start from"


def test_user_guess_and_bad_input():
    fp = qb.find_gait(SHAPE, 1.2, 1.5, 1.0, guess=(0.0, 0.38, 0.33))
    assert fp.ok and fp.iterations <= 5
    with pytest.raises(qb.ParameterError, match="guess"):
        qb.find_gait(SHAPE, 1.2, 1.5, 1.0, guess=(0.0, math.nan, 0.3))
    with pytest.raises(qb.ParameterError, match="apex_height"):
        qb.find_gait(SHAPE, -1.0, 1.5)
    with pytest.raises(qb.ParameterError, match="froude"):
        qb.find_gait(SHAPE, 1.2, math.inf)


def test_results_convert():
    fp = qb.find_gait(SHAPE, 1.2, 1.5, 1.0)
    d = fp.to_dict()
    assert d["gait"] == "bound_back_first" and len(d["eigenvalues"]) == 4
    ds = fp.to_xarray()
    assert ds.attrs["phases"] == fp.phases and ds["stance_time"].shape == (2,)


def test_continuation_follows_the_family_and_reports_its_end():
    fp = qb.find_gait(SHAPE, 1.2, 1.5, 1.0)
    fam = continue_gait(fp, "pitch_rate", np.linspace(1.0, 4.0, 13))
    assert fam.values[0] == 1.0 and 2.0 < fam.end_value < 4.0
    assert "convergence" in fam.end or "fold" in fam.end or "gait change" in fam.end
    # each member is a fixed point found directly from the previous one
    direct = qb.find_gait(SHAPE, 1.2, 1.5, fam.values[-1], guess=fam.unknowns[-1])
    np.testing.assert_allclose(direct.unknowns, fam.unknowns[-1], atol=1e-9)
    along_r = continue_gait(fp, "r", np.linspace(20, 12, 9))
    assert along_r.end == "the last value was reached" and len(along_r.values) == 9
    ds = along_r.to_xarray()
    assert ds["gamma_back"].dims == ("r",)


def test_find_gaits_returns_distinct_classified_solutions():
    sols = qb.find_gaits(SHAPE, 1.2, 1.5, 2.5, starts=8)
    assert sols and sols[0].ok
    assert sols[0].crossed  # at this pitch rate the front toe lands behind its hip
    for a in range(len(sols)):
        for b in range(a + 1, len(sols)):
            assert not fpm._same(sols[a].unknowns, sols[b].unknowns)


@pytest.mark.parametrize(
    "jacobian",
    [
        _newton.FD_BROYDEN,
        # the exact first Jacobian compiles a solver tree of its own (with the stride with
        # sensitivities, ~20 CPU s cold): an option the benchmark compares, not the solver's
        pytest.param(_newton.EXACT_BROYDEN, marks=pytest.mark.slow),
    ],
    ids=["fd-broyden", "exact-broyden"],
)
@pytest.mark.parametrize(
    ("shape", "targets"),
    [
        (SHAPE, (1.2, 1.5, 0.5)),
        (SHAPE, (1.2, 1.5, -1.0)),
        (SHAPE, (1.2, 1.5, 2.0)),
        (qb.Shape(r=23, p=0.6, j=1.12), (1.24, 1.7, 0.2)),
        (qb.Shape(r=12, p=0.9, j=0.8), (1.1, 2.2, -1.7)),
    ],
)
def test_continuation_jacobians_give_the_same_fixed_point(shape, targets, jacobian):
    """The cold start with each of newton's Jacobians on its continuation's steps (Newton's
    differences at every iterate; differences or the exact one at the first iterate, Broyden's
    updates after): the same gait, to the solution's accuracy (residual 1e-10, so ~1e-9 in the
    unknowns)."""
    par = dyn.pack_parameters(shape.r, shape.p, shape.j)
    found = []
    for choice in (_newton.NEWTON, jacobian):
        u = np.zeros(3)
        history = np.full(fpm.MAX_ITERATIONS + 1, np.nan)
        outcome, its, _ = _solver.solve_one(
            par, np.array(targets), u, False, fpm.TOLERANCE, fpm.MAX_ITERATIONS, u, history,
            choice,
        )  # fmt: skip
        assert outcome == _solver.CONVERGED and history[its] <= fpm.TOLERANCE, choice
        found.append(u)
    np.testing.assert_allclose(found[1], found[0], rtol=0, atol=1e-9)
