"""The stride as a machine sees it: hip torque over the stride, swing-leg torque, and geometry.

The paper sizes the drive on the constant torque that replaces the losses (section 9). A hip
motor also swings its leg, and a body must keep its legs and its belly clear. All of it is read
off the passive stride sampled by :func:`quadbound.simulate` (its dense output, so the samples
lie on the stride itself), per virtual leg (back, front), dimensionless (lengths / l0, time /
sqrt(l0/g), torques / (m g l0)).

Stance. The hip applies the constant loss-replacing torque tau_st (per physical hip); the leg is
massless there (the template's assumption, kept).

Swing. The hip brings its leg from the liftoff hip angle phi_lo, leaving at the hip speed w_lo
the leg has there, to the next touchdown's phi_td at rest, in the swing time T_sw = T - T_st:
phi = phi_lo + D (10 s^3 - 15 s^4 + 6 s^5) + w_lo T_sw c(s) (the minimum-jerk move and the
liftoff speed's share, brought to rest over the first half of the swing: ``_carry``; no
acceleration at either end), s = (t - t_lo) /
T_sw. A physical leg of mass mu m (mu = ``leg_mass_fraction``) pivots at its hip with its
inertia I = iota mu m l0^2 about the hip and its centre of mass at kappa l0 along it (the robot
description's leg, quadbound.robot.LegModel: ``leg_inertia`` iota, ``leg_com`` kappa; a uniform
rod has 1/3 and 1/2).
With the leg direction u = (sin gamma, -cos gamma), gamma = phi + theta, and the hip's
acceleration a_H (from the body's: a_cm + thetadd x r - thetadot^2 r), the moment balance about
the accelerating hip gives the torque of the body on the leg

    tau_sw = I gammadd + mu m kappa l0 u x (a_H + g),

in m g l0: tau_sw* = mu [iota gammadd + kappa (sin gamma (a_y + 1) + cos gamma a_x)]. It is linear
in mu, so the profile stores it per unit mu (``swing_torque``) and any leg mass is a product.
In flight the body falls freely (a_H + g is the rotation's part alone), so the leg's weight
loads the hip only while the other leg is in stance.

The motor's rotor turns g_p times as fast as the hip: its reflected inertia I_r g_p^2 takes the
torque I_r g_p^2 phidd on top, in m g l0: c phidd* with c = I_r g_p^2 / (m l0^2), a property of
the drive (so the profile keeps int phidd^2, int tau_sw phidd and max |phidd| as well). Counted
in swing, where the hip angle is driven; in stance the reflected inertia is left out (the hip
angle there follows the body, and its acceleration is ~10x smaller).

Over the stride, per physical hip of leg i: the peak, bounded by max(|tau_st|, mu max|tau_sw| +
c max|phidd|) (the two swing peaks need not coincide: a bound, exact for c = 0), and the RMS
sqrt((tau_st^2 T_st + int (mu tau_sw + c phidd)^2 dt) / T) (a motor heats with the RMS).

Geometry, with the swing leg at full length on its swing profile (the template's swing legs
retract near the ground, docs/conventions.md#swing; a real leg sweeps through):
- ``toe_gap``: the least x_toe,front - x_toe,back over the stride (toes must not pass);
- ``hip_height``: the least height of either hip (the body between them is a straight segment,
  so its lowest point is a hip);
- ``hip_angle``: the largest |phi| over the stride (a hip's range of motion);
- ``hip_speed_rms``: the RMS hip speed phidot over the stride, the worse leg (against the
  drive's continuous speed; its peak, the energetics' ``hip_speed_max``, against the
  intermittent one).
Sampled every ``dt``: a smooth extremum is off by at most (second derivative) x dt^2 / 8 (~1e-5
l0 at the default dt); the swing torque's peak sits where the other leg's touchdown makes the
pitch acceleration jump, and is missed by up to its slope x dt (~3e-4 relative).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..defaults import LEG_COM, LEG_INERTIA
from ..gait.status import StrideStatus
from ..gait.stride import simulate
from ..model.params import Shape
from ..numerics import leg_pair
from ..serialize import record_dict

SAMPLE_DT = 5e-3  # sqrt(l0/g): ~500 samples a stride (sampling errors: the module docstring)


@dataclass(frozen=True)
class StrideProfile:
    """Swing torque per unit leg-mass fraction and the stride's geometry; per-leg tuples are
    (back, front). See the module docstring for the definitions."""

    stride_time: float
    stance_time: tuple[float, float]
    swing_time: tuple[float, float]
    swing_torque_peak: tuple[float, float]  # max |tau_sw*| / mu
    swing_torque_square: tuple[float, float]  # int tau_sw*^2 dt / mu^2 over the swing
    swing_accel_peak: tuple[float, float]  # max |phidd*| in swing
    swing_accel_square: tuple[float, float]  # int phidd*^2 dt
    swing_cross: tuple[float, float]  # int (tau_sw* / mu) phidd* dt
    toe_gap: float  # least x_toe,f - x_toe,b (l0)
    hip_height: float  # least hip height (l0)
    hip_angle: float  # largest |phi| (rad)
    hip_speed_rms: float = math.nan  # RMS phidot over the stride, the worse leg (sqrt(g/l0))

    def hip_torque(
        self, stance_torque: float, leg_mass_fraction: float, reflected_inertia: float = 0.0
    ) -> tuple[float, float]:
        """(peak, rms) per physical hip over the stride, the worse leg of each, in m g l0;
        ``reflected_inertia`` c = I_r g_p^2 / (m l0^2) (see the module docstring)."""
        peak, rms = stride_torques(
            self.arrays(), stance_torque, leg_mass_fraction, reflected_inertia
        )
        return float(peak), float(rms)

    def arrays(self) -> dict[str, np.ndarray]:
        """The per-leg numbers as arrays (2,) (stride_time as a scalar), for stride_torques."""
        return {k: np.asarray(getattr(self, k), float) for k in PER_LEG_TORQUE}

    def to_dict(self) -> dict:
        return record_dict(self)


PER_LEG_TORQUE = (
    "stride_time",
    "stance_time",
    "swing_torque_peak",
    "swing_torque_square",
    "swing_accel_peak",
    "swing_accel_square",
    "swing_cross",
)


def stride_torques(a: dict, stance_torque, leg_mass_fraction, reflected_inertia=0.0):
    """(peak, rms) per physical hip, the worse leg of each (module docstring), for profiles
    ``a``: per-leg arrays (2,) of one profile or (n, 2) of n, stride_time () or (n,), with the
    stance torques (one or n) and reflected inertias c (one or u drives). Returns arrays of
    shape (n, u), without the axes given as single values; one compiled pass over n x u."""
    legs = {k: np.atleast_2d(np.asarray(a[k], float)) for k in PER_LEG_TORQUE[1:]}
    n = legs["stance_time"].shape[0]
    stride = np.broadcast_to(np.asarray(a["stride_time"], float).reshape(-1), (n,))
    tau = np.broadcast_to(np.abs(np.asarray(stance_torque, float)).reshape(-1), (n,))
    c = np.asarray(reflected_inertia, float).reshape(-1)
    peak, rms = np.empty((n, len(c))), np.empty((n, len(c)))
    _torque_table(
        legs["stance_time"],
        stride,
        legs["swing_torque_peak"],
        legs["swing_torque_square"],
        legs["swing_accel_peak"],
        legs["swing_accel_square"],
        legs["swing_cross"],
        np.ascontiguousarray(tau),
        c,
        float(leg_mass_fraction),
        peak,
        rms,
    )
    rows = slice(None) if np.ndim(a["stance_time"]) == 2 else 0
    cols = slice(None) if np.ndim(reflected_inertia) else 0
    return peak[rows, cols], rms[rows, cols]


@njit(cache=True, error_model="numpy")
def _torque_table(stance, stride, t_peak, t_square, a_peak, a_square, cross, tau, c, mu, peak, rms):
    """peak[q, k], rms[q, k] of profile q with drive k (see stride_torques)."""
    for q in range(peak.shape[0]):
        t = tau[q]
        for k in range(peak.shape[1]):
            ck, top, mean_square = c[k], t, 0.0
            for leg in range(2):
                top = max(top, mu * t_peak[q, leg] + ck * a_peak[q, leg])
                swing = (
                    mu * mu * t_square[q, leg]
                    + 2.0 * mu * ck * cross[q, leg]
                    + ck * ck * a_square[q, leg]
                )
                mean_square = max(mean_square, (t * t * stance[q, leg] + swing) / stride[q])
            peak[q, k], rms[q, k] = top, math.sqrt(mean_square)


CARRY_SPAN = 0.5  # of the swing: the leg's liftoff speed is brought to rest over its first half


@njit(cache=True)
def _carry(s):
    """The liftoff speed's share of the swing and its two derivatives in s: f k(s / f) for
    s < f = CARRY_SPAN, 0 after, with k(u) = u - 6 u^3 + 8 u^4 - 3 u^5 (slope 1 and no curvature
    at u = 0; no value, slope or curvature at u = 1, so the share ends smoothly). Measured on
    the default design in MuJoCo, against carrying the speed over the whole swing (f = 1) and
    over 0.3 of it: RMS hip torque 1.15 against 1.24 and 1.18 N m, peak 2.45 against 2.63 and
    2.52 N m; with half the leg's mass at its toe only f = 0.5 kept the stride law calibrated
    and the RMS torque within the continuous rating."""
    f = CARRY_SPAN
    u = np.minimum(s / f, 1.0)  # a number or an array (numba compiles each)
    u2 = u * u
    return (
        f * (u - 6.0 * u2 * u + 8.0 * u2 * u2 - 3.0 * u2 * u2 * u),
        1.0 - 18.0 * u2 + 32.0 * u2 * u - 15.0 * u2 * u2,
        (-36.0 * u + 96.0 * u2 - 60.0 * u2 * u) / f,
    )


@njit(cache=True)
def _minimum_jerk(s):
    """Position, speed and acceleration shapes of the minimum-jerk move over s in [0, 1]."""
    s2 = s * s
    return (
        s2 * s * (10.0 - 15.0 * s + 6.0 * s2),
        30.0 * s2 * (1.0 - s) ** 2,
        60.0 * s * (1.0 - s) * (1.0 - 2.0 * s),
    )


def _body_acceleration(shape: Shape, state, force, angle, stance):
    """(xdd, ydd, thetadd) of the passive template at the samples (docs/conventions.md#equations
    gives the equations)."""
    f = np.where(stance, force, 0.0)
    side = np.array([-1.0, 1.0])
    xdd = -(f * np.sin(angle)).sum(axis=1)
    ydd = (f * np.cos(angle)).sum(axis=1) - 1.0
    thdd = (side * f * np.cos(angle - state[:, 2:3])).sum(axis=1) / (shape.j * shape.p)
    return xdd, ydd, thdd


def stride_profile(
    shape: Shape,
    apex,
    gamma_touchdown,
    *,
    dt: float = SAMPLE_DT,
    leg_inertia: float = LEG_INERTIA,
    leg_com: float = LEG_COM,
) -> StrideProfile | None:
    """The profile of the periodic stride from ``apex`` (y, theta, xdot, thetadot) at touchdown
    angles (back, front), for a leg of ``leg_inertia`` m_leg l0^2 about the hip with its centre
    of mass ``leg_com`` l0 from it; None when the stride fails or a leg never touches down."""
    y0, th0, xd0, thd0 = (float(a) for a in apex)
    gb, gf = (float(a) for a in gamma_touchdown)
    traj = simulate(shape, y0, th0, xd0, thd0, gb, gf, strides=1, dt=dt)
    if traj.status != StrideStatus.OK or traj.strides != 1:
        return None
    td, lo = traj.touchdown_time[0], traj.liftoff_time[0]
    if not (np.all(np.isfinite(td)) and np.all(np.isfinite(lo))):
        return None
    t, state = traj.time, traj.state
    period = float(traj.stride_end[0])
    keep = t <= period
    t, state = t[keep], state[keep]
    stance = np.stack([(traj.phase[keep] >> i) & 1 == 1 for i in range(2)], axis=1)
    force, angle = traj.leg_force[keep], traj.leg_angle[keep]
    xdd, ydd, thdd = _body_acceleration(shape, state, force, angle, stance)
    th, thd = state[:, 2], state[:, 5]
    cos_th, sin_th = np.cos(th), np.sin(th)
    gamma_td = (gb, gf)
    hip_y = np.empty((len(t), 2))
    toe_x = np.empty((len(t), 2))
    phi_all = np.empty((len(t), 2))
    swing_peak, swing_square, stance_time, swing_time = [], [], [], []
    accel_peak, accel_square, cross = [], [], []
    for i, s in enumerate((-1.0, 1.0)):
        rx, ry = s * shape.p * cos_th, s * shape.p * sin_th
        hip_y[:, i] = state[:, 1] + ry
        t_sw = period - (lo[i] - td[i])
        # at liftoff the leg has unit length from its toe to the hip: gamma_lo = asin(toe - hip)
        theta_lo = float(np.interp(lo[i], t, th))
        hip_lo = float(np.interp(lo[i], t, state[:, 0])) + s * shape.p * np.cos(theta_lo)
        toe = float(traj.toe[keep][stance[:, i], i][0])
        phi_lo = float(np.arcsin(np.clip(toe - hip_lo, -1.0, 1.0))) - theta_lo
        theta_td = float(np.interp(td[i], t, th))
        rise = (gamma_td[i] - theta_td) - phi_lo
        # the hip's speed at liftoff (the toe at rest, the leg at unit length):
        # gammadot = -(v_hip . (cos gamma, sin gamma)), phidot = gammadot - thetadot
        xd_lo, yd_lo, thd_lo = (float(np.interp(lo[i], t, state[:, k])) for k in (3, 4, 5))
        gamma_lo = phi_lo + theta_lo
        hvx = xd_lo - s * shape.p * np.sin(theta_lo) * thd_lo
        hvy = yd_lo + s * shape.p * np.cos(theta_lo) * thd_lo
        carry = -(hvx * np.cos(gamma_lo) + hvy * np.sin(gamma_lo)) - thd_lo  # w_lo
        since = np.where(t >= lo[i], t - lo[i], t + period - lo[i])
        u = np.clip(since / t_sw, 0.0, 1.0)
        q, qd, qdd = _minimum_jerk(u)
        c, _, cdd = _carry(u)
        phi_sw = phi_lo + rise * q + carry * t_sw * c
        phi_dd = (rise * qdd + carry * t_sw * cdd) / t_sw**2
        gamma_dd = phi_dd + thdd
        gamma_sw = phi_sw + th
        ax = xdd - thdd * ry - thd**2 * rx
        ay = ydd + thdd * rx - thd**2 * ry
        tau = leg_inertia * gamma_dd + leg_com * (
            np.sin(gamma_sw) * (ay + 1.0) + np.cos(gamma_sw) * ax
        )
        swinging = ~stance[:, i]
        tau = np.where(swinging, tau, 0.0)
        phi_dd = np.where(swinging, phi_dd, 0.0)
        swing_peak.append(float(np.abs(tau).max()))
        swing_square.append(float(np.trapezoid(tau**2, t)))
        accel_peak.append(float(np.abs(phi_dd).max()))
        accel_square.append(float(np.trapezoid(phi_dd**2, t)))
        cross.append(float(np.trapezoid(tau * phi_dd, t)))
        stance_time.append(float(lo[i] - td[i]))
        swing_time.append(float(t_sw))
        hip_x = state[:, 0] + rx
        toe_x[:, i] = np.where(stance[:, i], traj.toe[keep][:, i], hip_x + np.sin(gamma_sw))
        phi_all[:, i] = np.where(stance[:, i], traj.hip_angle[keep][:, i], phi_sw)
    # the hip speed over the stride: phi is continuous (liftoff and touchdown angles are the
    # swing's ends), its derivative sampled (stance: the template's; swing: the profile's)
    speed_square = [float(np.trapezoid(np.gradient(phi_all[:, i], t) ** 2, t)) for i in range(2)]
    return StrideProfile(
        stride_time=period,
        stance_time=leg_pair(stance_time),
        swing_time=leg_pair(swing_time),
        swing_torque_peak=leg_pair(swing_peak),
        swing_torque_square=leg_pair(swing_square),
        swing_accel_peak=leg_pair(accel_peak),
        swing_accel_square=leg_pair(accel_square),
        swing_cross=leg_pair(cross),
        toe_gap=float((toe_x[:, 1] - toe_x[:, 0]).min()),
        hip_height=float(hip_y.min()),
        hip_angle=float(np.abs(phi_all).max()),
        hip_speed_rms=math.sqrt(max(speed_square) / period),
    )
