"""The stride profile: swing torque and geometry read off the passive stride, checked against
limits that hold exactly (the pronk) and against finite differences of the sampled motion."""

import math

import numpy as np
import pytest

import quadbound as qb
from quadbound.defaults import LEG_COM, LEG_INERTIA
from quadbound.energetics import energetics, stride_profile
from quadbound.energetics._profile import CARRY_SPAN, _carry, _minimum_jerk


@pytest.fixture(scope="module")
def pronk():
    shape = qb.Shape(r=20.0, p=0.6, j=1.0)
    return shape, qb.find_gait(shape, apex_height=1.2, froude=1.5, pitch_rate=0.0)


@pytest.fixture(scope="module")
def bound():
    shape = qb.Shape(r=25.0, p=0.25, j=1.0)
    return shape, qb.find_gait(shape, apex_height=1.2, froude=1.5, pitch_rate=1.0)


def _profile(gait, **kw):
    shape, fp = gait
    return stride_profile(shape, fp.apex, (fp.gamma_back, fp.gamma_front), **kw)


def test_pronk_toes_keep_the_hip_separation_and_hips_dip_to_the_least_leg_length(pronk):
    """In a pronk both legs move alike and the body does not pitch: the toes are always 2p
    apart, and the hips are lowest at mid-stance, with the leg vertical at its least length."""
    shape, fp = pronk
    prof = _profile(pronk)
    assert abs(fp.apex[1]) < 1e-9
    assert prof.toe_gap == pytest.approx(2 * shape.p, abs=1e-9)
    en = energetics(fp, qb.Losses())
    # sampled every 5e-3 near a minimum of y (ydot = 0): off by < ydd dt^2 / 8 ~ 1e-5
    assert prof.hip_height == pytest.approx(min(en.min_leg_length), abs=2e-5)
    assert prof.hip_height >= min(en.min_leg_length) - 1e-12
    back, front = prof.swing_torque_peak
    assert back == pytest.approx(front, rel=1e-6)


def test_extrema_converge_with_the_sampling(bound):
    """A sampled extremum is off by at most (second derivative) dt^2 / 8: with accelerations of
    a few g and dt 5e-3, ~1e-5 (the limits are checked with margins of 0.05 l0 and more)."""
    fine, coarse = _profile(bound, dt=1e-3), _profile(bound)
    for name in ("toe_gap", "hip_height", "hip_angle"):
        assert getattr(coarse, name) == pytest.approx(getattr(fine, name), abs=5e-5)
    # the swing torque jumps where the other leg touches down or lifts off (the pitch
    # acceleration does), and its peak sits on such a jump: the samples miss it by up to its
    # slope x dt, and the trapezoid rule straddles the jumps: ~3e-4 relative at dt 5e-3
    np.testing.assert_allclose(coarse.swing_torque_peak, fine.swing_torque_peak, rtol=1e-3)
    np.testing.assert_allclose(coarse.swing_torque_square, fine.swing_torque_square, rtol=1e-3)


def test_swing_torque_against_finite_differences_of_the_sampled_motion(bound):
    """The torque on a swinging leg written out from the sampled state by central differences of
    its angle and of its hip's velocity, instead of the model's accelerations; the swing leaves
    at the liftoff speed read off the sampled stance."""
    shape, fp = bound
    prof = _profile(bound)
    dt = 1e-3
    tr = qb.simulate(shape, *fp.apex, fp.gamma_back, fp.gamma_front, dt=dt)
    t, x = tr.time, tr.state
    period = tr.stride_end[0]
    i, s = 1, 1.0  # the front leg
    td, lo = tr.touchdown_time[0, i], tr.liftoff_time[0, i]
    toe = tr.toe[(tr.phase >> i) & 1 == 1, i][0]
    th_lo = np.interp(lo, t, x[:, 2])
    phi_lo = math.asin(toe - (np.interp(lo, t, x[:, 0]) + s * shape.p * math.cos(th_lo))) - th_lo
    phi_td = fp.gamma_front - np.interp(td, t, x[:, 2])
    t_sw = period - (lo - td)
    since = np.where(t >= lo, t - lo, t + period - lo)
    # the leg leaves at its stance speed: the template's hip rate at liftoff, differenced from
    # the sampled stance (the profile computes it from the hip's velocity and the leg angle)
    stance = ((tr.phase >> i) & 1 == 1) & (t < lo)
    k = np.flatnonzero(stance)[-2:]
    w_lo = np.diff(tr.hip_angle[k, i])[0] / np.diff(t[k])[0]
    u = np.clip(since / t_sw, 0, 1)
    phi = phi_lo + (phi_td - phi_lo) * _minimum_jerk(u)[0] + w_lo * t_sw * _carry(u)[0]
    gamma = phi + x[:, 2]
    hip_vx = x[:, 3] - s * shape.p * np.sin(x[:, 2]) * x[:, 5]
    hip_vy = x[:, 4] + s * shape.p * np.cos(x[:, 2]) * x[:, 5]
    inner = slice(1, -1)
    gdd = (gamma[2:] - 2 * gamma[1:-1] + gamma[:-2]) / dt**2
    ax = (hip_vx[2:] - hip_vx[:-2]) / (2 * dt)
    ay = (hip_vy[2:] - hip_vy[:-2]) / (2 * dt)
    g = gamma[inner]
    iota, kappa = LEG_INERTIA, LEG_COM  # the profile's default leg (of m_leg l0^2, of l0)
    tau = iota * gdd + kappa * (np.sin(g) * (ay + 1) + np.cos(g) * ax)
    # away from the phase changes (where the differences straddle a kink) and from the samples
    # shortened at the stride's end
    tt = t[inner]
    events = np.concatenate([tr.touchdown_time[0], tr.liftoff_time[0], [0.0, period]])
    clear = np.min(np.abs(tt[:, None] - events[None, :]), axis=1) > 3 * dt
    swinging = ((tr.phase[inner] >> i) & 1 == 0) & clear & (np.diff(t)[1:] > dt / 2)
    peak = np.abs(tau[swinging]).max()
    assert peak == pytest.approx(prof.swing_torque_peak[i], rel=2e-3)


def test_hip_torque_combines_stance_and_swing(bound):
    prof = _profile(bound)
    tau = 0.06
    peak0, rms0 = prof.hip_torque(tau, 0.0)
    assert peak0 == pytest.approx(tau)
    duty = max(prof.stance_time) / prof.stride_time
    assert rms0 == pytest.approx(tau * math.sqrt(duty), rel=1e-12)
    peak, rms = prof.hip_torque(tau, 0.05)
    assert peak == pytest.approx(max(tau, 0.05 * max(prof.swing_torque_peak)))
    assert rms > rms0


def _liftoff_speed(shape, fp, i):
    """The template's hip rate at leg i's liftoff, differenced from the sampled stance."""
    tr = qb.simulate(shape, *fp.apex, fp.gamma_back, fp.gamma_front, dt=1e-4)
    lo = tr.liftoff_time[0, i]
    k = np.flatnonzero(((tr.phase >> i) & 1 == 1) & (tr.time < lo))[-2:]
    return np.diff(tr.hip_angle[k, i])[0] / np.diff(tr.time[k])[0]


def test_reflected_inertia_term_is_the_swing_profile_of_the_hip_rotation(bound):
    """With massless legs only the rotor's c phidd loads the swing: phidd is the profile through
    the hip rotation D = phi_td - phi_lo (the energetics' own) leaving at the liftoff speed w,
    W = w T_sw: phidd T_sw^2 = D h''(s) + W c''(s), whose square integrates to
    (120/7 D^2 + 2 (192/7 f^3 - 36 f^2) D W + 192/35 W^2 / f) / T_sw^3 (h the minimum-jerk
    move, c the carry over the swing's first f = CARRY_SPAN)."""
    shape, fp = bound
    prof = _profile(bound)
    rotation = energetics(fp, qb.Losses()).hip_rotation
    c, tau = 0.01, 0.02
    s = np.linspace(0.0, 1.0, 200001)
    squares = []
    for i in range(2):
        d, t_sw = -rotation[i], prof.swing_time[i]
        w = _liftoff_speed(shape, fp, i) * t_sw
        f = CARRY_SPAN
        cross = 192 / 7 * f**3 - 36 * f**2
        square = (120 / 7 * d * d + 2 * cross * d * w + 192 / 35 * w * w / f) / t_sw**3
        peak = np.abs(d * _minimum_jerk(s)[2] + w * _carry(s)[2]).max() / t_sw**2
        assert prof.swing_accel_peak[i] == pytest.approx(peak, rel=2e-3)
        assert prof.swing_accel_square[i] == pytest.approx(square, rel=2e-3)
        squares.append(tau**2 * prof.stance_time[i] + c**2 * square)
    peak, rms = prof.hip_torque(tau, 0.0, c)
    assert rms == pytest.approx(math.sqrt(max(squares) / prof.stride_time), rel=2e-3)
    assert peak == pytest.approx(max(tau, c * max(prof.swing_accel_peak)), rel=1e-12)
