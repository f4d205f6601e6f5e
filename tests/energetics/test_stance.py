"""Stance integrals on the recorded stride against the kernel's own extra-state integration.

The two are independent: one integrates the loss integrals as extra ODE states alongside the
stance (explicit DOP853 under error control, here at rtol = atol = 1e-13), the other evaluates
them on the recorded passive stride at the default tolerance (quadrature, roots of ldot,
collocation of the ground equation). They agree to the default tolerance's level.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import quadbound as qb
from quadbound.energetics import _ground as gr
from quadbound.energetics._stance import stance_quantities
from quadbound.gait import _kernel as k
from quadbound.gait.stride import ATOL, RTOL, map_apex
from quadbound.model import dynamics as dyn

GAITS = [  # (r, p, j, pitch rate): a pronk, bounds with flight phases, one with double stance
    (20.0, 0.5, 1.0, 0.0),
    (20.0, 0.5, 1.0, 0.8),
    (10.0, 0.6, 1.2, -0.8),
    (15.0, 0.25, 1.4, 0.3),
]


@pytest.fixture(scope="module", params=GAITS, ids=lambda g: f"r{g[0]:g}-p{g[1]:g}-w{g[3]:g}")
def gait(request):
    r, p, j, w = request.param
    fp = qb.find_gait(qb.Shape(r=r, p=p, j=j), 1.2, 1.5, w, stability=False)
    assert fp.ok
    return fp


# The path integral's extra state integrates |ldot|, whose kink at the deepest compression the
# general stance does not locate: the three tolerances below differ by up to ~1e-11 there. One
# cold-compiled run was 9e-10 off at 1e-13 (before the event locator stopped on its bracket's
# width, which may have been the cause). The median over three tolerances is robust to one such
# run; the smooth integrals agree among the three to ~1e-12.
REFERENCE_TOLERANCES = (1e-12, 1e-13, 3e-14)


def _extra_states(fp, tg, n):
    """The first n states of a stride with the loss integrals as extra states, the ground with
    a reference stiffness r_ref (see energetics.ground_parameters): (extra states, r_ref), the
    median over REFERENCE_TOLERANCES."""
    s = fp.shape
    r_ref = s.r / max(1.0, tg / min(fp.stance_time))
    par = dyn.pack_parameters(s.r, s.p, s.j, ground_stiffness=r_ref, ground_time_constant=tg)
    gtd = np.array([[fp.gamma_back, fp.gamma_front]])
    runs = []
    for tol in REFERENCE_TOLERANCES:
        _, _, extra, status, _, _ = map_apex(
            par[None], fp.apex[None], gtd, n_states=n, rtol=tol, atol=tol
        )
        assert status[0] == k.OK
        runs.append(extra[0])
    return np.median(runs, axis=0), r_ref


@pytest.mark.parametrize("tg", [0.002, 0.01, 0.05])
def test_stance_integrals_agree_with_the_extra_state_integration(gait, tg):
    s = gait.shape
    par = dyn.pack_parameters(s.r, s.p, s.j)
    gtd = np.array([gait.gamma_back, gait.gamma_front])
    q = stance_quantities(par, gait.apex, gtd, tau_g=tg, rtol=RTOL, atol=ATOL)
    assert q["status"] == k.OK
    # the friction integrals without the stiff ground states (which crowd the steps)
    x, _ = _extra_states(gait, 0.0, dyn.PATH + 2)
    np.testing.assert_allclose(q["viscous_integral"], x[dyn.VISC - 6 : dyn.VISC - 4], rtol=2e-10)
    np.testing.assert_allclose(q["path_integral"], x[dyn.PATH - 6 : dyn.PATH - 4], rtol=2e-10)
    x, r_ref = _extra_states(gait, tg, dyn.GROUND + 2)  # int F lg' dt, lg = g / r_ref
    np.testing.assert_allclose(q["ground_integral"], r_ref * x[dyn.GROUND - 6 :], rtol=5e-10)
    # the recorded stride is the passive stride: it returns to the apex
    np.testing.assert_allclose(q["apex"], gait.apex, atol=1e-9)


def test_without_a_ground_its_integral_is_zero(gait):
    s = gait.shape
    par = dyn.pack_parameters(s.r, s.p, s.j)
    gtd = np.array([gait.gamma_back, gait.gamma_front])
    q = stance_quantities(par, gait.apex, gtd, rtol=RTOL, atol=ATOL)
    assert (q["ground_integral"] == 0.0).all()
    assert (q["min_leg_length"] < 1.0).all() and (q["path_integral"] > 0.0).all()


@pytest.mark.parametrize("w", [0.1, -0.3])
def test_hip_speed_peak_just_past_a_phase_change(w):
    """Double-stance bounds (r = 15, p = 0.6) whose front hip speed peaks a fraction of a step
    after the back leg lifts off: the peak is found on the step past the event, and agrees with
    the trajectory sampled every 1e-5 (its own error ~1e-9)."""
    fp = qb.find_gait(qb.Shape(r=15.0, p=0.6, j=1.0), 1.2, 1.5, w, stability=False)
    assert fp.gait == "bound_double_stance"
    s = fp.shape
    gtd = np.array([fp.gamma_back, fp.gamma_front])
    q = stance_quantities(dyn.pack_parameters(s.r, s.p, s.j), fp.apex, gtd, rtol=RTOL, atol=ATOL)
    tr = qb.simulate(s, *fp.apex, *gtd, dt=1e-5)
    for leg in range(2):
        on = (tr.phase >> leg) & 1 == 1
        sampled = np.abs(np.gradient(tr.hip_angle[on, leg], tr.time[on]))[2:-2].max()
        assert q["hip_speed_stance"][leg] == pytest.approx(sampled, rel=3e-9)


def _ground_by_collocation(z, g, force):
    lu, stage = np.empty((gr.N_GAUSS, gr.N_GAUSS)), np.empty(gr.N_GAUSS)
    gr._ground_factor(z, lu)
    return gr._ground_collocation(lu, z, g, force(gr.GAUSS_C), stage)


def _ground_exactly(z, g, force):
    in_v = force(np.polynomial.Polynomial([0.5, 0.5]))  # u = (v + 1) / 2
    e = 2.0 / z
    powers = e ** np.arange(gr.N_GAUSS)
    signs = (-1.0) ** np.arange(gr.N_GAUSS)
    return gr._ground_exact(g, in_v.coef, signs * powers, powers, np.exp(-z), np.empty(8))


def _polynomial_force(seed):
    """A force of degree 7 over a step (in its fraction u)."""
    coef = np.random.default_rng(seed).normal(size=8) / np.arange(1, 9) ** 2
    return np.polynomial.Polynomial(coef)


def test_ground_fit_reproduces_a_force_of_degree_7():
    """F's coefficients in v = 2 u - 1 from its values at the start, nodes and end of a step
    and its slopes at the ends."""
    force = _polynomial_force(4)(np.polynomial.Polynomial([0.5, 0.5]))
    v = np.r_[-1.0, 2 * gr.FRICTION_C - 1, 1.0]
    data = np.r_[force(v), force.deriv()([-1.0, 1.0])]
    np.testing.assert_allclose(gr.GROUND_FIT @ data, force.coef, rtol=0, atol=1e-14)


@pytest.mark.parametrize("z", [0.3, 1.0, 2.0, 30.0, 3000.0])
@pytest.mark.parametrize("seed", [1, 2])
def test_ground_step_is_exact_for_a_polynomial_force(z, seed):
    """Over one step, tau_g g' + g = F (in u: g' = z (F - g)) with int F g', against scipy at
    tight tolerance (Radau: the stiff end), by the method the stance integrals use at this z:
    the exact solution, or below Z_EXACT the collocation (order 16)."""
    force = _polynomial_force(seed)
    g0 = 0.3

    def rhs(u, y):
        rate = z * (force(u) - y[0])
        return [rate, force(u) * rate]

    ref = solve_ivp(rhs, (0, 1), [g0, 0.0], method="Radau", rtol=1e-13, atol=1e-15).y[:, -1]
    method = _ground_exactly if z >= gr.Z_EXACT else _ground_by_collocation
    np.testing.assert_allclose(method(z, g0, force), ref, rtol=0, atol=1e-11 * abs(ref).max())


@pytest.mark.parametrize("z", [0.75 * gr.Z_EXACT, gr.Z_EXACT, 1.25 * gr.Z_EXACT])
def test_ground_step_methods_agree_near_the_switch(z):
    """The two ground solutions agree to rounding where the stance integrals switch between
    them (below Z_EXACT the exact one's series lose digits, ~1e-5 at z = 0.3; above it the
    collocation's error ~2e-19 z^17 grows)."""
    force = _polynomial_force(3)
    a, b = _ground_exactly(z, 0.2, force), _ground_by_collocation(z, 0.2, force)
    np.testing.assert_allclose(a, b, rtol=1e-12)
