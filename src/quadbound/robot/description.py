"""One description of the designed robot, from the sizing to MuJoCo (SI throughout).

The design builds a :class:`RobotDescription` once, from the optimum's sheet, its drive and the
leg model; design.json carries it (``to_dict`` / ``from_dict``, a round trip), and the sheet's
swing torque, the MJCF writer, the compiled machine model, the stride law and verify all read
it. Every leg figure is per PHYSICAL leg; the planar models join two into a virtual leg
(:meth:`RobotDescription.virtual_leg`).

A physical leg (:class:`LegModel`) is two rigid parts on its hip:

* the upper leg, fixed to the hip's rotation: mass m_l - m_f, its centre of mass at c_u from the
  hip along the leg, its own inertia I_u about that centre;
* the foot, below the leg spring (unsprung: it slides along the leg with the leg length l and
  hits the ground): a sphere of mass m_f and radius rho whose lowest point is the toe, so its
  centre sits at l - rho from the hip.

Given the leg's mass m_l, its centre of mass c and inertia I about the hip with the leg at rest
length l0, and the foot's mass m_f, the upper part follows: c_u = (m_l c - m_f (l0 - rho)) / (m_l -
m_f) and I_u = I - m_f (l0 - rho)^2 - I_f - (m_l - m_f) c_u^2, with I_f = 0.4 m_f rho^2 the foot
sphere's own. A leg whose numbers need I_u < 0 or c_u outside the leg does not exist and is
refused.

The defaults (:data:`LEG_MASS`, :data:`LEG_INERTIA`, ...) are taken from public models of electric
quadrupeds with the hip motors in the body; the distal leg (thigh and shank) weighs 5-10 % of the
robot per leg: Cheetah 3 5.3 %, ANYmal C 8.1 %, Mini Cheetah 8.4 %, Solo-8 8.5 %, Go2 9.2 %, A1
9.9 % (mujoco_menagerie's unitree_a1/a1.xml, unitree_go2/go2.xml, anybotics_anymal_c/
anymal_c.xml; mit-biomimetics/Cheetah-Software MiniCheetah.h and Cheetah3.h; open-dynamic-robot-
initiative/robot_properties_solo solo8.urdf), a rough Minitaur model 3.3 %; their inertia about
the hip is 0.15-0.21 m_leg l^2 (the mass near the hip; a uniform rod has 1/3). The default leg is
3 % of the robot with 0.2 m_leg l0^2, the light end of that range; its foot (the unsprung tip) 10
% of the leg, its centre of mass 0.35 l0 from the hip.

Drive ratings (:class:`DriveRatings`) are per physical hip at the gearhead output; the four
limits a run is checked against are :meth:`DriveRatings.limits`: the RMS torque against the
continuous rating, the peak torque against the peak rating, the RMS speed against the continuous
speed and the peak speed against the intermittent one.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields, replace

from ..defaults import (
    APEX_HEIGHT,
    BODY_HEIGHT,
    FOOT_MASS,
    FOOT_RADIUS,
    FROUDE,
    GRAVITY,
    HIP_WIDTH,
    LEG_COM,
    LEG_INERTIA,
    LEG_MASS,
    LOSSES,
    PITCH_RATE,
)
from ..energetics import Losses
from ..errors import ParameterError, check_interval, check_positive

FRICTION = 2.0  # toe on ground (Coulomb); the toe does not slip
LEG_MASS_MAX = 0.2  # per physical leg: four legs of 20 % leave the body 20 % of the robot


def _positive(name: str, value, *, zero: bool = False) -> float:
    return check_positive(name, value, allow_zero=zero)


@dataclass(frozen=True)
class LegModel:
    """One PHYSICAL leg, SI (module docstring): mass, centre of mass and inertia about the hip at
    rest length, the unsprung foot's mass and radius."""

    mass: float  # kg
    com: float  # m from the hip, along the leg
    inertia: float  # kg m^2 about the hip (the leg straight, at rest length)
    foot_mass: float  # kg, unsprung (below the spring)
    foot_radius: float  # m
    rest_length: float  # m, l0: hip to toe

    def __post_init__(self):
        for name in ("mass", "com", "inertia", "foot_mass"):
            object.__setattr__(self, name, _positive(name, getattr(self, name), zero=True))
        for name in ("foot_radius", "rest_length"):
            object.__setattr__(self, name, _positive(name, getattr(self, name)))
        if self.foot_mass > self.mass:
            raise ParameterError(
                f"foot_mass = {self.foot_mass:.6g} kg is invalid: it must be at most the leg's "
                f"mass {self.mass:.6g} kg"
            )
        if self.foot_radius >= 0.5 * self.rest_length:
            raise ParameterError(
                f"foot_radius = {self.foot_radius:.6g} m is invalid: it must be < half the leg's "
                f"rest length {self.rest_length:.6g} m"
            )
        if self.mass == 0.0:
            return
        l0, m = self.rest_length, self.mass
        if not (self.com <= l0):
            raise ParameterError(
                f"leg_com = {self.com / l0:.6g} (of l0) is invalid: it must lie on the leg, in "
                "[0, 1]"
            )
        upper, cu = self.upper_mass, self.upper_com
        if upper > 0.0 and not (-1e-12 * l0 <= cu <= l0):
            raise ParameterError(
                f"leg_com = {self.com / l0:.6g} (of l0) is invalid with foot_mass = "
                f"{self.foot_mass / m:.6g} (of the leg): the rest of the leg would have its centre "
                f"of mass at {cu / l0:.4g} l0, off the leg"
            )
        least = self.foot_mass * self.foot_center**2 + self.foot_own_inertia + upper * cu**2
        if self.inertia < least * (1.0 - 1e-12):
            raise ParameterError(
                f"leg_inertia = {self.inertia / (m * l0 * l0):.6g} (of m_leg l0^2) is invalid: a "
                f"leg with its centre of mass at {self.com / l0:.4g} l0 and a foot of "
                f"{self.foot_mass / m:.4g} of its mass has at least {least / (m * l0 * l0):.4g} "
                "m_leg l0^2 about the hip"
            )

    @classmethod
    def of_robot(
        cls,
        robot_mass: float,
        leg_length: float,
        mass: float = LEG_MASS,
        inertia: float = LEG_INERTIA,
        com: float = LEG_COM,
        foot_mass: float = FOOT_MASS,
        foot_radius: float = FOOT_RADIUS,
    ) -> LegModel:
        """A leg from ratios: ``mass`` of the robot's, ``inertia`` of m_leg l0^2, ``com`` and
        ``foot_radius`` of l0, ``foot_mass`` of the leg's mass."""
        check_interval("leg_mass", mass, 0.0, LEG_MASS_MAX, closed=True)
        _positive("leg_inertia", inertia, zero=True)
        check_interval("leg_com", com, 0.0, 1.0, closed=True)
        check_interval("foot_mass", foot_mass, 0.0, 1.0, closed=True)
        m_l = mass * robot_mass
        return cls(
            mass=m_l,
            com=com * leg_length,
            inertia=inertia * m_l * leg_length**2,
            foot_mass=foot_mass * m_l,
            foot_radius=foot_radius * leg_length,
            rest_length=leg_length,
        )

    @property
    def foot_center(self) -> float:
        """m: the foot's centre from the hip with the leg at rest length."""
        return self.rest_length - self.foot_radius

    @property
    def foot_own_inertia(self) -> float:
        """kg m^2: the foot sphere's about its centre."""
        return 0.4 * self.foot_mass * self.foot_radius**2

    @property
    def upper_mass(self) -> float:
        return self.mass - self.foot_mass

    @property
    def upper_com(self) -> float:
        """m from the hip: the upper leg's centre of mass (0 for a leg that is all foot)."""
        upper = self.upper_mass
        if upper <= 0.0:
            return 0.0
        return (self.mass * self.com - self.foot_mass * self.foot_center) / upper

    @property
    def upper_inertia(self) -> float:
        """kg m^2: the upper leg's own inertia about its centre of mass."""
        rest = (
            self.inertia
            - self.foot_mass * self.foot_center**2
            - self.foot_own_inertia
            - self.upper_mass * self.upper_com**2
        )
        return max(rest, 0.0)

    def scaled(self, factor: float) -> LegModel:
        """The same leg with masses and inertias x ``factor`` (two legs: a virtual leg)."""
        return replace(
            self,
            mass=self.mass * factor,
            inertia=self.inertia * factor,
            foot_mass=self.foot_mass * factor,
        )

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class HipLimits:
    """A leg's drives at the hip (DriveRatings.hip_limits: a virtual leg's two, or one leg of
    the 3-D robot): the torque-speed line and the gearhead's ratings."""

    stall_torque: float  # N m at the hip (drives x stall x g_p x n_g), inf when unknown
    no_load_speed: float  # rad/s at the hip (motor no-load speed / g_p), inf when unknown
    peak_torque: float  # N m at the hip (drives x gearhead intermittent output), or stall
    speed: float  # rad/s at the hip, the gearhead's max input speed / g_p

    def clip(self, tau: float, omega: float) -> float:
        """tau limited by the peak torque and, when motoring, tau_stall (1 - |omega| / omega_0)."""
        lim = self.peak_torque
        if tau * omega > 0.0 and math.isfinite(self.no_load_speed):
            lim = min(lim, max(self.stall_torque * (1.0 - abs(omega) / self.no_load_speed), 0.0))
        return min(max(tau, -lim), lim)


@dataclass(frozen=True)
class DriveRatings:
    """One PHYSICAL hip's drive, SI at the gearhead output unless said (NaN: not known).

    ``stall_torque`` and ``no_load_speed`` give the motor's torque-speed line at the output
    (stall x g_p x n_g, no-load / g_p); ``rotor_inertia`` is the motor's (at the motor shaft),
    reflected to the hip as I_r g_p^2; ``torque_constant`` (N m/A) and ``resistance`` (ohm) at
    the motor, ``voltage`` its nominal supply."""

    motor: str = "custom"
    gearhead: str = "custom"
    reduction: float = 1.0
    efficiency: float = 1.0
    continuous_torque: float = math.nan  # N m
    peak_torque: float = math.nan  # N m
    continuous_speed: float = math.nan  # rad/s
    peak_speed: float = math.nan  # rad/s, intermittent
    stall_torque: float = math.nan  # N m at the output
    no_load_speed: float = math.nan  # rad/s at the output
    rotor_inertia: float = math.nan  # kg m^2 at the motor
    torque_constant: float = math.nan  # N m / A
    resistance: float = math.nan  # ohm
    voltage: float = math.nan  # V
    mass: float = math.nan  # kg, motor and gearhead of one hip
    sensorless: bool = False
    safety_factor: float = 1.0

    @property
    def armature(self) -> float:
        """kg m^2: the rotor's inertia at the hip, I_r g_p^2 (0 when not in the catalogue)."""
        rotor = self.rotor_inertia if math.isfinite(self.rotor_inertia) else 0.0
        return rotor * self.reduction**2

    def limits(self) -> dict[str, float]:
        """The four ratings a run is held to (N m, rad/s at the output; module docstring)."""
        return {
            "torque_continuous": self.continuous_torque,
            "torque_peak": self.peak_torque,
            "speed_continuous": self.continuous_speed,
            "speed_peak": self.peak_speed,
        }

    def hip_limits(self, drives: int = 2) -> HipLimits:
        """The torque-speed line and peaks at the hip of a leg of ``drives`` drives (2: the
        planar model's virtual leg; 1: a leg of the 3-D robot)."""
        stall, omega0 = drives * self.stall_torque, self.no_load_speed
        return HipLimits(
            stall_torque=stall if math.isfinite(stall) else math.inf,
            no_load_speed=omega0 if math.isfinite(omega0) else math.inf,
            peak_torque=drives * self.peak_torque,
            speed=self.peak_speed,
        )

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class RobotDescription:
    """The robot as built, SI: body, legs (per physical leg), drive (per physical hip), losses,
    ground and the gait targets (module docstring).

    ``mass`` and ``inertia`` are the whole robot's (the template's m and J = j m d^2, the legs
    counted at their hips); the torso is the rest: m - 4 m_leg and J - 4 m_leg d^2."""

    mass: float  # kg
    inertia: float  # kg m^2, J
    half_hip_separation: float  # m, d
    leg_length: float  # m, l0
    leg_stiffness: float  # N/m, one physical leg
    leg: LegModel
    drive: DriveRatings = field(default_factory=DriveRatings)
    losses: Losses = field(default_factory=lambda: Losses(**LOSSES))
    apex_height: float = APEX_HEIGHT  # of l0
    froude: float = FROUDE
    pitch_rate: float = PITCH_RATE  # dimensionless, sqrt(l0/g)
    gravity: float = GRAVITY
    friction: float = FRICTION
    # floats once built: None (not given) becomes the ratio times l0 in __post_init__
    hip_width: float = None  # type: ignore[assignment]  # m, left leg to right (3-D); HIP_WIDTH l0
    body_height: float = None  # type: ignore[assignment]  # m (3-D: roll, yaw); BODY_HEIGHT l0

    def __post_init__(self):
        for name, ratio in (("hip_width", HIP_WIDTH), ("body_height", BODY_HEIGHT)):
            if getattr(self, name) is None:
                object.__setattr__(self, name, ratio * float(self.leg_length))
        for name in (
            "mass",
            "inertia",
            "half_hip_separation",
            "leg_length",
            "leg_stiffness",
            "gravity",
            "apex_height",
            "froude",
            "friction",
        ):
            object.__setattr__(self, name, _positive(name, getattr(self, name)))
        for name in ("hip_width", "body_height"):
            value = float(getattr(self, name)) / self.leg_length
            if not (0.0 < value <= 2.0):  # NaN fails too
                raise ParameterError(
                    f"{name} = {value!r} (of l0) is invalid: it must lie in (0, 2] (a body wider "
                    "or taller than two leg lengths is not this robot)"
                )
        if not math.isfinite(self.pitch_rate):
            raise ParameterError(f"pitch_rate = {self.pitch_rate!r} is invalid: it must be finite")
        if not math.isclose(self.leg.rest_length, self.leg_length, rel_tol=1e-12):
            raise ParameterError(
                f"leg rest_length = {self.leg.rest_length!r} m must equal leg_length "
                f"{self.leg_length!r} m"
            )
        if not (4.0 * self.leg.mass < self.mass):
            raise ParameterError(
                f"leg mass = {self.leg.mass:.6g} kg is invalid: four legs must weigh less than "
                f"the robot's {self.mass:.6g} kg (at most {LEG_MASS_MAX:g} of it per leg)"
            )
        if not (self.torso_inertia > 0.0):
            raise ParameterError(
                f"leg mass = {self.leg.mass:.6g} kg leaves the torso no pitch inertia "
                f"(J - 4 m_leg d^2 = {self.torso_inertia:.6g} kg m^2)"
            )

    # -- scales and derived figures ---------------------------------------------------------
    @property
    def robot(self):
        """The template's SI robot (model.Robot: m, J, k, d, l0, g): its scales and shape."""
        from ..model import Robot

        return Robot(
            self.mass,
            self.inertia,
            self.leg_stiffness,
            self.half_hip_separation,
            self.leg_length,
            self.gravity,
        )

    @property
    def time_scale(self) -> float:
        return self.robot.time_scale

    @property
    def speed_scale(self) -> float:
        return self.robot.speed_scale

    @property
    def energy_scale(self) -> float:
        """J: m g l0 (also the torque scale, N m)."""
        return self.robot.energy_scale

    @property
    def torso_mass(self) -> float:
        return self.mass - 4.0 * self.leg.mass

    @property
    def torso_inertia(self) -> float:
        return self.inertia - 4.0 * self.leg.mass * self.half_hip_separation**2

    @property
    def shape(self):
        """The template's shape (r, p, j) of this robot."""
        return self.robot.shape

    @property
    def targets_si(self) -> dict[str, float]:
        """The gait targets in SI: apex height (m), speed (m/s), pitch rate (rad/s)."""
        return {
            "apex_height": self.apex_height * self.leg_length,
            "speed": self.froude * self.speed_scale,
            "pitch_rate": self.pitch_rate / self.time_scale,
        }

    def virtual_leg(self) -> LegModel:
        """The planar models' leg: two physical legs side by side (masses and inertias x 2)."""
        return self.leg.scaled(2.0)

    @property
    def virtual_leg_stiffness(self) -> float:
        return 2.0 * self.leg_stiffness

    @property
    def virtual_leg_damping(self) -> float:
        """N s/m of a virtual leg: b* m / t_s (``Losses.to_si(per="pair")``)."""
        return self.losses.leg_damping * self.mass / self.time_scale

    @property
    def virtual_ground(self) -> tuple[float, float]:
        """(k_g N/m, b_g N s/m) under one virtual leg's toe (inf, 0 for a rigid ground)."""
        r_g = self.losses.ground_stiffness
        if math.isinf(r_g):
            return math.inf, 0.0
        k = r_g * self.mass * self.gravity / self.leg_length
        return k, self.losses.ground_time_constant * self.time_scale * k

    def with_leg(self, **ratios) -> RobotDescription:
        """The same robot with another leg, from :meth:`LegModel.of_robot`'s ratios."""
        return replace(self, leg=LegModel.of_robot(self.mass, self.leg_length, **ratios))

    # -- serialisation ----------------------------------------------------------------------
    def to_dict(self) -> dict:
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        out["leg"], out["drive"] = self.leg.to_dict(), self.drive.to_dict()
        out["losses"] = self.losses.to_dict()
        return out

    @classmethod
    def from_dict(cls, data: dict) -> RobotDescription:
        """The inverse of :meth:`to_dict` (JSON's null for an infinite ground stiffness)."""
        if not isinstance(data, dict):
            raise ParameterError(f"a robot description must be an object, not {data!r}")
        names = {f.name for f in fields(cls)}
        missing = sorted(
            {"mass", "inertia", "half_hip_separation", "leg_length", "leg_stiffness", "leg"}
            - set(data)
        )
        if missing:
            raise ParameterError(f"the robot description has no {', '.join(missing)}")
        kw = {k: v for k, v in data.items() if k in names}
        kw["leg"] = _typed(LegModel, data["leg"], "leg")
        kw["drive"] = _typed(DriveRatings, data.get("drive") or {}, "drive", nan=True)
        losses = dict(data.get("losses") or LOSSES)
        if losses.get("ground_stiffness") is None:
            losses["ground_stiffness"] = math.inf
        kw["losses"] = Losses(**{k: float(v) for k, v in losses.items()})
        return cls(**kw)


def _typed(cls, data: dict, what: str, *, nan: bool = False):
    """``cls(**data)`` for one of the description's parts, JSON's null as NaN where allowed."""
    if not isinstance(data, dict):
        raise ParameterError(f"the robot description's {what} must be an object, not {data!r}")
    known = {f.name: f for f in fields(cls)}
    unknown = sorted(set(data) - set(known))
    if unknown:
        raise ParameterError(f"the robot description's {what} has unknown keys {unknown}")
    kw = {}
    for k, v in data.items():
        if v is None and nan:
            v = math.nan
        kw[k] = v
    return cls(**kw)
