"""The exact linearisation of the passive stride: variational equations and event jumps.

The compiled stride with sensitivities (gait/_sensitivity.py) against central differences of
the plain stride map and of the independent scipy reference; the energy multiplier; the
multipliers against the finite-difference ones; the plain stride left bit-identical.
"""

import sys

import numpy as np
import pytest
from reference import random_stride_inputs, reference_stride

import quadbound as qb
from quadbound.gait import _generate_dop853, _solver
from quadbound.gait import fixedpoint as fpm
from quadbound.gait._monodromy import stride_jacobian_rows
from quadbound.gait.stride import ATOL, RTOL, map_apex
from quadbound.model import dynamics as dyn
from quadbound.model.layout import I_DIST, I_TIME, J_DIST, J_TIME, N_APEX

SHAPE = qb.Shape(r=20, p=0.6, j=1.0)
# (shape, targets) of one gait of each kind, found by find_gait: the phase sequence expected
GAITS = [
    (SHAPE, (1.2, 1.5, 0.0), "fl-bf-fl"),
    (SHAPE, (1.2, 1.5, 1.0), "fl-b-fl-f-fl"),
    (SHAPE, (1.2, 1.5, -1.0), "fl-f-fl-b-fl"),
    (qb.Shape(r=23, p=0.6, j=1.12), (1.24, 1.7, 0.2), "fl-b-bf-f-fl"),
    (qb.Shape(r=23, p=0.6, j=1.12), (1.24, 1.7, -0.2), "fl-f-bf-b-fl"),
    (qb.Shape(r=10, p=0.32, j=1.24), (1.17, 0.9, 0.0), "fl-bf-fl"),
]
FD_STEP = 1e-6  # central differences of the map: truncation ~1e-11, integration noise ~1e-9


def _par(shape):
    return dyn.pack_parameters(shape.r, shape.p, shape.j)


def _gait(shape, targets):
    fp = qb.find_gait(shape, *targets)
    assert fp.ok, fp.message
    return fp


def _map_rows(par, z):
    """Stride map of rows z = (apex, gamma_b, gamma_f): (next apex, stride time, distance)."""
    out, info, _, status, _, _ = map_apex(
        np.broadcast_to(par, (len(z), len(par))), z[:, :4], z[:, 4:]
    )
    assert np.all(status == 0)
    return np.column_stack([out, info[:, I_TIME], info[:, I_DIST]])


def _central_differences(par, z, step=FD_STEP):
    shift = step * np.eye(6)
    rows = np.vstack([z + shift, z - shift])
    f = _map_rows(par, rows)
    return (f[:6] - f[6:]).T / (2 * step)


def _exact(par, z):
    out, jac, status = stride_jacobian_rows(par[None], z[None, :4], z[None, 4:], RTOL, ATOL)
    assert status[0] == 0
    return out[0], jac[0]


def _check_against_differences(par, z, phases):
    _, jac = _exact(par, z)
    fd = _central_differences(par, z)
    assert jac.shape == (6, 6) and J_TIME == 4 and J_DIST == 5
    scale = max(1.0, np.max(np.abs(fd)))
    assert np.max(np.abs(jac - fd)) < 1e-6 * scale, (phases, np.max(np.abs(jac - fd)))


@pytest.mark.parametrize(("shape", "targets", "phases"), GAITS)
def test_jacobian_equals_central_differences_at_gaits(shape, targets, phases):
    fp = _gait(shape, targets)
    assert fp.phases == phases
    _check_against_differences(_par(shape), np.r_[fp.apex, fp.unknowns[1:]], phases)


@pytest.mark.parametrize(
    "z",
    [
        [1.15, 0.05, 1.3, 0.7, 0.30, 0.25],  # asymmetric, back leg first
        [1.25, -0.08, 1.8, -0.9, 0.28, 0.36],  # front leg first
        [1.2, 0.02, 1.5, 0.1, 0.33, 0.31],  # stances overlapping
        [1.1, 0.0, 0.9, 0.0, 0.2, 0.2],  # pronk-like, off the fixed point
    ],
)
def test_jacobian_equals_central_differences_off_fixed_points(z):
    par = _par(SHAPE)
    z = np.array(z)
    phases = qb.stride_map(SHAPE, *z).phases
    assert phases != ""
    _check_against_differences(par, z, phases)


def test_both_stance_orders_and_a_double_stance_are_covered():
    phases = {
        qb.stride_map(SHAPE, *z).phases.item()
        for z in (
            [1.15, 0.05, 1.3, 0.7, 0.30, 0.25],
            [1.25, -0.08, 1.8, -0.9, 0.28, 0.36],
            [1.2, 0.02, 1.5, 0.1, 0.33, 0.31],
        )
    }
    assert {"fl-b-fl-f-fl", "fl-f-fl-b-fl"} <= phases and any("bf" in p for p in phases), phases


def test_jacobian_equals_differences_of_the_scipy_reference():
    """An independent integrator (solve_ivp DOP853 at 1e-12, its own event handling)."""
    fp = _gait(SHAPE, (1.2, 1.5, 1.0))
    z = np.r_[fp.apex, fp.unknowns[1:]]
    _, jac = _exact(_par(SHAPE), z)
    h = 1e-4
    ref = np.empty((5, 6))
    for q in range(6):
        f = []
        for sign in (1, -1):
            w = z.copy()
            w[q] += sign * h
            res = reference_stride(SHAPE.r, SHAPE.p, SHAPE.j, *w, rtol=1e-12, atol=1e-12)
            assert res["status"] == "ok"
            f.append(np.r_[res["apex"], res["stride_time"]])
        ref[:, q] = (f[0] - f[1]) / (2 * h)
    # truncation ~h^2 |F'''| ~ 1e-7 and noise ~1e-12 / h: agreement to ~1e-6 of the largest entry
    assert np.max(np.abs(jac[:5] - ref)) < 1e-6 * np.max(np.abs(ref))


# the fixed-point tests' gaits (tests/gait/test_fixedpoint.py) not in GAITS
MORE_GAITS = [(SHAPE, (1.2, 1.5, 0.5), "fl-b-fl-f-fl"), (SHAPE, (1.2, 1.5, 2.0), "fl-b-fl-f-fl")]


@pytest.mark.parametrize(("shape", "targets", "phases"), GAITS + MORE_GAITS)
def test_energy_multiplier_is_one(shape, targets, phases):
    """The passive map conserves E = y + xdot^2/2 + j p^2 thetadot^2/2 (linear in y at an
    apex) at fixed touchdown angles: E(F(x)) = E(x) for every x, so grad E(F(x)) J(x) =
    grad E(x), and at a fixed point (F(x) = x) grad E is a left eigenvector of the monodromy
    matrix J with eigenvalue 1.

    J is the exact derivative of the computed map, which conserves E only to its integration
    error: at the solver's tolerance 3e-11 the multiplier's distance from 1 is the derivative
    of that error, up to 2.2e-8 (the double stances; it falls with the tolerance, and the
    central differences' is the same), so find_gait's multipliers come from the map at 1e-13,
    at its fixed point (one Newton step from the solver's): 1 to 1e-10. Here also at that
    map's fixed point found independently (Newton to 1e-12 on the exact 6 x 6 Jacobian), both
    the eigenvalue and the left eigenvector identity.
    """
    fp = _gait(shape, targets)
    assert fp.phases == phases
    assert abs(fp.eigenvalues[fp.energy_index] - 1.0) < 1e-10
    assert abs(_energy_multiplier(_par(shape), fp, fpm.RTOL) - 1.0) < 5e-8  # solver's tolerance
    z, out, jac = _fixed_point(_par(shape), np.r_[fp.apex, fp.unknowns[1:]], 1e-13)
    jp2 = shape.j * shape.p**2
    grad_in = np.array([1.0, 0.0, z[2], jp2 * z[3]])
    grad_out = np.array([1.0, 0.0, out[2], jp2 * out[3]])
    np.testing.assert_allclose(grad_out @ jac, grad_in, rtol=0, atol=1e-10 * np.abs(jac).max())
    values = np.linalg.eigvals(jac)
    assert np.min(np.abs(values - 1.0)) < 1e-10
    # find_gait's multipliers are those of this fixed point
    np.testing.assert_allclose(
        np.sort_complex(np.array(fp.eigenvalues)), np.sort_complex(values), rtol=0, atol=1e-8
    )


def test_the_multipliers_say_whether_the_polish_was_taken():
    """find_gait's multipliers are at the polished point (one Newton step to the fixed point of
    the map at MULTIPLIER_TOL) or, where that step fails, at the solver's own point: a flag the
    caller reads, not a silent fallback."""
    fp = qb.find_gait(SHAPE, 1.2, 1.5, 1.0)
    assert fp.multipliers_polished is True
    assert abs(fp.eigenvalues[fp.energy_index] - 1.0) < 1e-10
    # solved only to 1e-3 (residual ~6e-4): the polishing step exceeds POLISH_LIMIT and fails
    rough = qb.find_gait(SHAPE, 1.2, 1.5, 1.0, tol=1e-3)
    assert rough.ok and rough.residual > 1e-4
    assert rough.multipliers_polished is False
    assert rough.to_dict()["multipliers_polished"] is False
    # what the flag warns of: these multipliers are not at a fixed point (energy's is not 1)
    assert abs(rough.eigenvalues[rough.energy_index] - 1.0) > 1e-5
    # no multipliers, no flag
    assert qb.find_gait(SHAPE, 1.2, 1.5, 1.0, stability=False).multipliers_polished is None
    assert qb.find_gait(SHAPE, 0.5, 1.5, 0.0).multipliers_polished is None  # no gait


def _energy_multiplier(par, fp, tol):
    """The energy multiplier of the exact monodromy matrix at fp's own point, rtol = atol = tol."""
    _, jac, status = stride_jacobian_rows(par[None], fp.apex[None], fp.unknowns[None, 1:], tol, tol)
    assert status[0] == 0
    spectra = fpm._spectra(jac[:, :N_APEX, :N_APEX], par[None], fp.apex[None], np.zeros(1))
    return spectra.values[0, spectra.energy_index[0]]


def _fixed_point(par, z, tol):
    """Newton on (theta, gamma_b, gamma_f) with the exact Jacobian, the map at rtol = atol =
    tol: (apex and angles z, next apex, the 4 x 4 monodromy matrix) at the fixed point."""
    z = z.copy()
    unknowns = [1, 4, 5]  # theta, gamma_b, gamma_f
    equations = [1, 2, 3]  # theta, xdot, thetadot
    for _ in range(4):
        out, jac, status = stride_jacobian_rows(par[None], z[None, :4], z[None, 4:], tol, tol)
        assert status[0] == 0
        r = out[0, equations] - z[equations]
        d = jac[0][np.ix_(equations, unknowns)] - np.eye(6)[np.ix_(equations, unknowns)]
        z[unknowns] -= np.linalg.solve(d, r)
    assert np.max(np.abs(r)) < 1e-12
    return z, out[0], jac[0, :N_APEX, :N_APEX]


def test_energy_is_conserved_to_first_order_off_fixed_points():
    """grad E(F(x)) J(x) = grad E(x) away from fixed points too (E(F(x)) = E(x) for all x),
    over random strides, at rtol = atol = 1e-13 (at 3e-11: to ~6e-8 of the largest entry, the
    derivative of the integration error, see test_energy_multiplier_is_one)."""
    par, apex, gtd = _random_rows(seed=7, n=40)
    out, jac, status = stride_jacobian_rows(par, apex, gtd, 1e-13, 1e-13)
    ok = status == 0
    assert ok.sum() >= 10

    def grad(a, pr):
        return np.column_stack(
            [
                np.ones(len(a)),
                np.zeros(len(a)),
                a[:, 2],
                pr[:, dyn.P_J] * pr[:, dyn.P_P] ** 2 * a[:, 3],
            ]
        )

    lhs = np.einsum("mi,mik->mk", grad(out[ok], par[ok]), jac[ok, :N_APEX, :N_APEX])
    scale = np.max(np.abs(jac[ok, :N_APEX, :N_APEX]), axis=(1, 2))[:, None]
    assert np.max(np.abs(lhs - grad(apex[ok], par[ok])) / scale) < 1e-9


@pytest.mark.parametrize("pitch_rate", [0.0, 0.5, 1.0, -1.0, 2.0])
def test_multipliers_equal_the_finite_difference_ones(pitch_rate):
    """At the gaits of test_fixedpoint.py: exact vs central differences (STABILITY_STEP)."""
    fp = _gait(SHAPE, (1.2, 1.5, pitch_rate))
    par = _par(SHAPE)
    exact = fpm.apex_jacobian(par, fp.apex, fp.unknowns[1:])
    fd = fpm.apex_jacobian(par, fp.apex, fp.unknowns[1:], step=fpm.STABILITY_STEP)
    assert np.max(np.abs(exact - fd)) < 1e-6 * np.max(np.abs(fd))
    a = np.sort_complex(np.linalg.eigvals(exact))
    b = np.sort_complex(np.linalg.eigvals(fd))
    np.testing.assert_allclose(a, b, atol=1e-5)
    # find_gait's: the map at fpm.MULTIPLIER_TOL (test_energy_multiplier_is_one), whose
    # derivative differs from the solver tolerance's by the latter's integration error
    np.testing.assert_allclose(np.sort_complex(np.array(fp.eigenvalues)), a, atol=1e-6)


def test_residual_jacobian_equals_forward_differences():
    """Newton's Jacobian dR/du, u = (theta, gamma_b, gamma_f), R = (theta, xdot, thetadot)
    residuals, against central differences of fixedpoint's batch residuals."""
    fp = _gait(SHAPE, (1.2, 1.5, 1.0))
    par = _par(SHAPE)
    targets = np.array([1.2, 1.5, 1.0])
    u = np.array(fp.unknowns) + np.array([0.01, -0.02, 0.015])
    r, jac = np.empty(3), np.empty((3, 3))
    assert _solver.residual_jacobian(par, targets, u, r, jac)
    h = 1e-6
    rows = np.vstack([u + h * np.eye(3), u - h * np.eye(3)])
    out, *_ = fpm._strides(par, fp.targets, rows)
    res = fpm._residuals(fp.targets, rows, out)
    fd = (res[:3] - res[3:]).T / (2 * h)
    assert np.max(np.abs(jac - fd)) < 1e-6 * np.max(np.abs(fd))
    out0, *_ = fpm._strides(par, fp.targets, u)
    np.testing.assert_array_equal(r, fpm._residuals(fp.targets, u, out0)[0])


def _random_rows(seed: int, n: int):
    """(parameters, apexes, touchdown angles) of n random strides, as the batch maps take them."""
    inputs = random_stride_inputs(n, seed=seed)
    shapes = zip(inputs["r"], inputs["p"], inputs["j"], strict=True)
    par = np.stack([dyn.pack_parameters(r, p, j) for r, p, j in shapes])
    apex = np.stack([inputs[q] for q in ("y", "theta", "xdot", "thetadot")], axis=1)
    gtd = np.stack([inputs["gamma_back"], inputs["gamma_front"]], axis=1)
    return par, apex, gtd


def test_stride_with_sensitivities_leaves_the_stride_bit_identical():
    par, apex, gtd = _random_rows(seed=11, n=300)
    plain, _, _, status, _, _ = map_apex(par, apex, gtd)
    out, jac, status_sens = stride_jacobian_rows(par, apex, gtd, RTOL, ATOL)
    np.testing.assert_array_equal(status_sens, status)
    ok = status == 0
    assert ok.sum() > 50
    np.testing.assert_array_equal(out[ok], plain[ok])
    assert np.all(np.isfinite(jac[ok])) and np.all(np.isnan(jac[~ok]))


def test_the_multipliers_kernel_gives_the_plain_stride_bit_identical():
    """monodromy_rows takes its row's stride from the stride with sensitivities with no
    columns: next apex, info, status and phases as the plain batch map's, bit for bit."""
    par, apex, gtd = _random_rows(seed=12, n=300)
    plain, info, _, status, phases, nph = map_apex(par, apex, gtd)
    out, info_m, status_m, phases_m, nph_m, _, _ = fpm._linearised_rows(par, apex, gtd, False)
    np.testing.assert_array_equal(status_m, status)
    ok = status == 0
    assert ok.sum() > 50
    np.testing.assert_array_equal(out[ok], plain[ok])
    np.testing.assert_array_equal(info_m[ok], info[ok])
    np.testing.assert_array_equal(nph_m, nph)
    np.testing.assert_array_equal(phases_m, phases)


def test_lossy_rows_are_refused_and_apex_jacobians_falls_back_to_differences():
    par = dyn.pack_parameters(20.0, 0.6, 1.0, leg_damping=0.05)
    apex = np.array([[1.2, 0.0, 1.5, 1.0]])
    gtd = np.array([[0.38, 0.33]])
    with pytest.raises(qb.ParameterError, match="passive"):
        stride_jacobian_rows(par[None], apex, gtd, RTOL, ATOL)
    jac = fpm.apex_jacobians(par[None], apex, gtd)
    fd = fpm.apex_jacobians(par[None], apex, gtd, step=fpm.STABILITY_STEP)
    np.testing.assert_array_equal(jac, fd)


def test_generated_variational_step_is_up_to_date():
    assert _generate_dop853.VARIATIONAL.read_text() == _generate_dop853.variational_source()


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-q"]))
