"""The stride profile: swing torque and geometry read off the passive stride, checked against
limits that hold exactly (the pronk) and against finite differences of the sampled motion."""

import math

import numpy as np
import pytest

import quadbound as qb
from quadbound.defaults import LEG_COM, LEG_INERTIA
from quadbound.energetics import energetics, stride_profile
from quadbound.energetics._profile import _minimum_jerk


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
    """The torque on a swinging rod written out from the sampled state by central differences of
    its angle and of its hip's velocity, instead of the model's accelerations."""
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
    gamma = phi_lo + (phi_td - phi_lo) * _minimum_jerk(np.clip(since / t_sw, 0, 1))[0] + x[:, 2]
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


def test_reflected_inertia_term_is_the_minimum_jerk_profile_of_the_hip_rotation(bound):
    """With massless legs only the rotor's c phidd loads the swing: phidd is the minimum-jerk
    profile through the hip rotation phi_lo - phi_td (the energetics' own) in the swing time,
    whose peak is (10 / sqrt 3) |D| / T_sw^2 and whose square integrates to
    (120 / 7) D^2 / T_sw^3."""
    shape, fp = bound
    prof = _profile(bound)
    rotation = energetics(fp, qb.Losses()).hip_rotation
    c, tau = 0.01, 0.02
    for i in range(2):
        d, t_sw = abs(rotation[i]), prof.swing_time[i]
        assert prof.swing_accel_peak[i] == pytest.approx(10 / math.sqrt(3) * d / t_sw**2, rel=1e-4)
        assert prof.swing_accel_square[i] == pytest.approx(120 / 7 * d**2 / t_sw**3, rel=1e-3)
    peak, rms = prof.hip_torque(tau, 0.0, c)
    square = max(
        tau**2 * st + c**2 * 120 / 7 * abs(r) ** 2 / sw**3
        for st, sw, r in zip(prof.stance_time, prof.swing_time, rotation, strict=True)
    )
    assert rms == pytest.approx(math.sqrt(square / prof.stride_time), rel=1e-3)
    assert peak == pytest.approx(
        max(tau, *(c * 10 / math.sqrt(3) * abs(r) / sw**2
                   for r, sw in zip(rotation, prof.swing_time, strict=True))), rel=1e-4
    )  # fmt: skip
