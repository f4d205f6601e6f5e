"""The hip in flight and its limits: the swing servo on the design's minimum-jerk profile, the
nominal swing timing it predicts with, and the drive's torque-speed limits (run.py uses them)."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from ..energetics._profile import _carry, _minimum_jerk


class SwingServo:
    """The swing servo of one leg: from its liftoff, the design's hip-angle reference
    (energetics/_profile.py) from the liftoff hip angle phi_lo, leaving at the leg's liftoff
    speed w_lo, to the touchdown hip angle phi_td = gamma_td - theta_td at rest, over the
    predicted swing time T: phi_lo + (phi_td - phi_lo) q(s) + w_lo T c(s) (q the minimum-jerk
    move, c the liftoff speed's share over the swing's first half); tracked with the leg's
    inverse dynamics as feedforward and a PD around it. (A reference that starts at rest would
    brake the leg's liftoff speed at once: a torque spike of the PD's damping times that speed.)

    Re-aiming: the target phi_td and the touchdown time t_td may change in the swing (the law's
    angle at the apex, the body's predicted pitch at touchdown); the reference is then
    phi_lo + (phi_td - phi_lo) q(s), with the progress s advanced at the rate (1 - s) /
    (t_td - t), so a new t_td changes the reference's speed, not its position (s = (t - t_lo) /
    (t_td - t_lo) while t_td holds), and a new phi_td moves it by dphi_td q(s). Where the flight
    turns ballistic (the other leg's liftoff, at t_switch) the predicted touchdown (time and
    pitch from the torso's ballistic flight) replaces the nominal one over a minimum-jerk blend
    from t_switch to the predicted touchdown (robot/_servo.switch_blend): the nominal swing
    may be far from the real one (with legs of 3 % of the robot each the front's nominal target
    was 0.5 rad off; switched at once, the reference jumped by that and the PD asked 19 N m).

    Feedforward, per virtual leg, the moment balance about the accelerating hip (as the
    profile's): tau = I_leg gammadd + I_arm phidd + m_f l_f (sin gamma (a_z + g) + cos gamma a_x)
    with gamma = phi + theta, gammadd = phidd_ref + thetadd, (a_x, a_z) the hip's acceleration
    (the last step's, from MuJoCo's qacc), I_leg the leg's inertia about the hip, I_arm the
    rotors' (armature), m_f l_f the foot's moment arm; PD: kp = I omega_n^2, kd = 2 I omega_n.
    """

    MOTION = (
        "t_lo",
        "phi_lo",
        "s",
        "t_td",
        "t_nominal",
        "phi_td",
        "ref",
        "ref_speed",
        "carry",
        "t_switch",
    )
    __slots__ = ("inertia", "armature", "moment", "kp", "kd", *MOTION)

    def __init__(self, inertia, armature, moment, omega_n):
        total = inertia + armature
        self.inertia, self.armature, self.moment = inertia, armature, moment
        self.kp, self.kd = total * omega_n**2, 2.0 * total * omega_n
        self.t_lo = self.t_td = self.t_nominal = 0.0
        self.phi_lo = self.phi_td = self.ref = self.ref_speed = self.carry = 0.0
        self.t_switch = 0.0  # when the flight turned ballistic (the other leg's liftoff)
        self.s = 1.0

    def start(self, t, phi, t_td, phi_td, speed=0.0):
        """A swing from time t at hip angle phi and hip speed ``speed`` (a liftoff, or the
        run's start in flight), its touchdown expected at t_td (the nominal time, until
        re-aimed) at hip angle phi_td."""
        self.t_lo, self.phi_lo, self.s = t, phi, 0.0
        self.carry = speed * (t_td - t)
        self.t_td = self.t_nominal = t_td
        self.phi_td = phi_td

    def torque(self, t, dt, phi, w, gamma, thdd, ax, az, g):
        """Hip torque (virtual leg) at time t for hip angle phi and speed w."""
        s = self.s
        left = self.t_td - t
        rate = (1.0 - s) / left if left > dt and s < 1.0 else 0.0
        s = min(s + rate * dt, 1.0) if rate > 0.0 else 1.0
        self.s = s
        q, qd, qdd = _minimum_jerk(s)
        c, cd, cdd = _carry(s)
        rise, carry = self.phi_td - self.phi_lo, self.carry
        ref = self.phi_lo + rise * q + carry * c
        speed = (rise * qd + carry * cd) * rate
        acc = (rise * qdd + carry * cdd) * rate * rate
        self.ref, self.ref_speed = ref, speed
        ff = (
            self.inertia * (acc + thdd)
            + self.armature * acc
            + self.moment * (math.sin(gamma) * (az + g) + math.cos(gamma) * ax)
        )
        return ff + self.kp * (ref - phi) + self.kd * (speed - w)


@dataclass(frozen=True)
class Timing:
    """The nominal swing of each leg (back, front), SI: swing time (liftoff to touchdown, s)
    and the body's pitch at touchdown (rad); the swing servo's prediction while the body's
    flight to the touchdown is not yet ballistic (the other leg lands first)."""

    swing_time: tuple[float, float]
    theta_touchdown: tuple[float, float]
    apex_to_touchdown: tuple[float, float]  # s, from the apex (the run's start)

    def to_dict(self) -> dict:
        return asdict(self)
