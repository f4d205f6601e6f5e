"""What the template leaves out and a machine needs: geometry, torque over the stride, cost measure.

The paper's design (section 10) sizes the drive on the mean loss-replacing torque and ranks the
shapes by its cost of locomotion e* (eq. 40). A robot one builds must also

* keep its toes apart, its body off the ground and its hips within their range over the whole
  stride (read off the passive stride, :func:`quadbound.energetics.stride_profile`);
* carry the torque over the stride: the stance torque plus the swing leg's, whose peak goes
  against the drive's peak rating (the motor's stall torque through the gearhead, the gearhead's
  intermittent rating) and whose RMS goes against the continuous one, both with a safety factor.

The torque enters the sizing of eqs. (48)-(55) as one continuous-equivalent demand per (shape,
pair): ``safety x max(rms, peak x continuous / peak limit)``, so eq. (52)'s thermal limit holds
the RMS and the peak at once (:class:`TorqueDemand` ``MEAN`` gives the paper's: the mean torque
alone).

Cost measures for eq. (56) (:class:`CostMeasure`): ``PAPER`` is e* = (E*/T*)(2p/Fr), which
counts speed in body lengths and so falls with the body length (at the pronk it is exactly
proportional to p); ``SPECIFIC_RESISTANCE`` is E / (m g distance), the energy per weight and
distance an engineer pays for (docs/errata.md#E7).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass
from enum import StrEnum

import numpy as np

from .. import defaults
from ..defaults import DESIGN_LEG_MASS, FOOT_MASS, FOOT_RADIUS, LEG_COM, LEG_INERTIA
from ..energetics import stride_profile
from ..energetics._profile import PER_LEG_TORQUE, stride_torques
from ..errors import (
    ParameterError,
    ParameterRangeWarning,
    check_interval,
    check_member,
    check_positive,
)
from ..model import Shape
from ..robot.description import LEG_MASS_MAX, LegModel


class CostMeasure(StrEnum):
    """The cost of eq. (56)'s performance index (the design's ``cost``; module docstring), a bare
    name: ``variable`` is the evaluations' variable it reads."""

    SPECIFIC_RESISTANCE = "specific_resistance"
    PAPER = "paper"

    @property
    def variable(self) -> str:
        """The shapes' (evaluations.zarr's) variable holding this cost."""
        return "cost_of_locomotion" if self is CostMeasure.PAPER else "specific_resistance"


# each cost measure's name -> its variable, for the modules that rank or draw by either
COSTS = {str(m): m.variable for m in CostMeasure}


class TorqueDemand(StrEnum):
    """The hip torque the sizing holds against the drive's ratings (no parameters: the
    safety factor is :class:`MachineChecks`'). ``STRIDE``: the RMS against the continuous
    rating and the peak against the peak one; ``MEAN``: the paper's mean torque alone."""

    STRIDE = "stride"
    MEAN = "mean"

    def held(self, mean, rms, peak, continuous_over_peak):
        """The continuous-equivalent torque, before the safety factor (arrays broadcast)."""
        if self is TorqueDemand.MEAN:
            return np.asarray(mean)
        return np.maximum(rms, np.asarray(peak) * continuous_over_peak)


@dataclass(frozen=True)
class MachineChecks:
    """Limits a buildable robot keeps (lengths in leg lengths l0, angles in degrees).

    toe_clearance: least front-toe minus back-toe distance over the stride; body_clearance:
    least hip height; hip_range: largest |hip angle|; leg_mass_fraction: one physical leg's mass
    over the robot's, leg_inertia its inertia about the hip over m_leg l0^2, leg_com its centre
    of mass from the hip over l0 (the robot description's leg: the swing torque); foot_mass the
    unsprung foot over the leg's mass, foot_radius over l0 (robot.xml); safety_factor on the hip
    torque;
    torque: a :class:`TorqueDemand` (or its name), STRIDE (peak and RMS over the stride) or
    MEAN (the paper's mean torque);
    rotor_inertia: the motor's reflected inertia I_r g_p^2 loads the swing (catalogue data);
    allow_sensorless: admit motors without position sensing (a hip servo needs it)."""

    toe_clearance: float = defaults.TOE_CLEARANCE
    body_clearance: float = defaults.BODY_CLEARANCE
    hip_range: float = defaults.HIP_RANGE
    leg_mass_fraction: float = DESIGN_LEG_MASS
    safety_factor: float = defaults.SAFETY_FACTOR
    torque: TorqueDemand = TorqueDemand(defaults.TORQUE)
    rotor_inertia: bool = True
    leg_inertia: float = LEG_INERTIA
    leg_com: float = LEG_COM
    foot_mass: float = FOOT_MASS
    foot_radius: float = FOOT_RADIUS
    allow_sensorless: bool = False

    def __post_init__(self):
        check_interval("toe_clearance", self.toe_clearance, -2.0, 2.0, closed=True)
        check_interval("body_clearance", self.body_clearance, -1.0, 1.0, closed=True)
        if check_interval("hip_range", self.hip_range, 0.0, 180.0, closed=True) == 0:
            raise ParameterError(f"hip_range = {self.hip_range!r} is invalid: it must be > 0")
        check_interval("leg_mass_fraction", self.leg_mass_fraction, 0.0, LEG_MASS_MAX, closed=True)
        LegModel.of_robot(
            1.0,
            1.0,
            self.leg_mass_fraction,
            self.leg_inertia,
            self.leg_com,
            self.foot_mass,
            self.foot_radius,
        )
        check_positive("safety_factor", self.safety_factor)
        object.__setattr__(self, "torque", check_member("torque", self.torque, TorqueDemand))

    @classmethod
    def paper(cls) -> MachineChecks:
        """The paper's method: no geometric limits, massless legs, the mean torque, no margin."""
        return cls(-2.0, -1.0, 180.0, 0.0, 1.0, TorqueDemand.MEAN, False)

    def to_dict(self) -> dict:
        return {**asdict(self), "torque": str(self.torque)}


def check_cost(cost: CostMeasure | str) -> CostMeasure:
    """The cost measure of a member or its name; ParameterError naming the allowed names."""
    return check_member("cost", cost, CostMeasure)


@dataclass(frozen=True)
class ShapeChecks:
    """Per shape (flat, C order of the grid): the stride geometry and the hip torque per
    physical hip (m g l0); NaN where there is no gait."""

    toe_gap: np.ndarray
    hip_height: np.ndarray
    hip_angle: np.ndarray  # rad
    torque_peak: np.ndarray  # with the legs' mass, without a rotor
    torque_rms: np.ndarray
    profile: dict  # the profile's per-leg arrays (n, 2) and stride_time (n,), for stride_torques

    def to_dict(self) -> dict:
        return asdict(self)


GEOMETRY_REASONS = ("toe_gap", "hip_height", "hip_angle")


def shape_checks(flat: dict, gait: dict, solved: np.ndarray, checks: MachineChecks) -> ShapeChecks:
    """Profiles of every solved shape's stride; ``gait`` holds flat theta_apex, gamma_back,
    gamma_front and hip_torque (per physical hip)."""
    n = len(solved)
    out = {k: np.full(n, np.nan) for k in ShapeChecks.__dataclass_fields__ if k != "profile"}
    profile = {k: np.full((n,) if k == "stride_time" else (n, 2), np.nan) for k in PER_LEG_TORQUE}
    for q in np.flatnonzero(solved):
        with warnings.catch_warnings():  # the design states its grid's range once (Design)
            warnings.simplefilter("ignore", ParameterRangeWarning)
            shape = Shape(flat["r"][q], flat["p"][q], flat["j"][q])
        apex = (
            flat["apex_height"][q],
            gait["theta_apex"][q],
            flat["froude"][q],
            flat["pitch_rate"][q],
        )
        prof = stride_profile(
            shape,
            apex,
            (gait["gamma_back"][q], gait["gamma_front"][q]),
            leg_inertia=checks.leg_inertia,
            leg_com=checks.leg_com,
        )
        if prof is None:
            continue
        tau = gait["hip_torque"][q]
        out["toe_gap"][q], out["hip_height"][q] = prof.toe_gap, prof.hip_height
        out["hip_angle"][q] = prof.hip_angle
        out["torque_peak"][q], out["torque_rms"][q] = prof.hip_torque(tau, checks.leg_mass_fraction)
        for k, v in prof.arrays().items():
            profile[k][q] = v
    return ShapeChecks(**out, profile=profile)


def geometry_failures(sc: ShapeChecks, checks: MachineChecks) -> dict[str, np.ndarray]:
    """Per geometric reason, the shapes that break it (NaN never breaks: no gait is counted
    elsewhere)."""
    with np.errstate(invalid="ignore"):
        return {
            "toe_gap": sc.toe_gap < checks.toe_clearance,
            "hip_height": sc.hip_height < checks.body_clearance,
            "hip_angle": sc.hip_angle > math.radians(checks.hip_range),
        }


def reflected_inertia(rotor_inertia, reduction, target_mass: float, rho: float, checks):
    """c = I_r g_p^2 / (m l0^2) of drives (arrays), with the target mass and the density law's
    leg length l0 = cbrt(m / rho) (the sizing's own l0 differs only where the speed limit binds);
    0 where the catalogue has no rotor inertia or the checks leave it out."""
    if not checks.rotor_inertia:
        return np.zeros(np.shape(reduction))
    l0 = np.cbrt(target_mass / rho)
    inertia = np.nan_to_num(np.asarray(rotor_inertia, float), nan=0.0)
    return inertia * np.asarray(reduction) ** 2 / (target_mass * l0**2)


def drive_torques(profile: dict, mean, c, checks: MachineChecks):
    """(peak, rms) per physical hip over the stride for shapes (rows of ``profile`` and
    ``mean``) x drives (``c``, reflected inertias): arrays (shapes, drives)."""
    return stride_torques(profile, mean, checks.leg_mass_fraction, np.atleast_1d(c))


def torque_demand(mean, rms, peak, continuous_over_peak, checks: MachineChecks):
    """The continuous-equivalent hip torque the sizing holds against the continuous rating
    (arrays broadcast; see the module docstring)."""
    return checks.safety_factor * checks.torque.held(mean, rms, peak, continuous_over_peak)
