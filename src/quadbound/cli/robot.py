"""The robot and its apex state from the options of ``simulate``, ``gait`` and ``control``:
dimensionless (a shape and an apex state) or in SI (a robot and its apex state)."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING

import typer

from .. import defaults
from ..errors import ParameterError, ParameterRangeWarning, check_finite, check_positive
from .options import (
    ApexHeightSI,
    ApexOptions,
    Gravity,
    HalfHipSeparation,
    Inertia,
    LegLength,
    LegStiffness,
    Mass,
    OptionGroup,
    PitchRateSI,
    ShapeOptions,
    SpeedSI,
)

if TYPE_CHECKING:
    from ..model import Robot, Shape
    from ..model.units import ApexState

Resolved = tuple["Shape", "Robot | None", "ApexState"]  # shape, robot or None, apex state

SI_ROBOT = ("mass", "inertia", "leg_stiffness", "half_hip_separation", "leg_length")


@dataclass(frozen=True)
class SIOptions(OptionGroup):
    mass: Mass = None
    inertia: Inertia = None
    leg_stiffness: LegStiffness = None
    half_hip_separation: HalfHipSeparation = None
    leg_length: LegLength = None
    gravity: Gravity = defaults.GRAVITY
    apex_height_m: ApexHeightSI = None
    speed: SpeedSI = None
    pitch_rate_si: PitchRateSI = 0.0


def flag(name: str) -> str:
    """The option of a parameter: ``leg_length`` -> ``--leg-length``."""
    return "--" + name.replace("_", "-")


def resolve(
    shape: ShapeOptions,
    apex: ApexOptions,
    si: SIOptions | None = None,
    *,
    theta: float = 0.0,
    radians: bool = False,
) -> Resolved:
    """(shape, robot or None, dimensionless apex state); ``theta`` the apex pitch (rad).
    Warnings of values outside the paper's ranges are printed on stderr."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ParameterRangeWarning)
        resolved = _resolve(shape, apex, si or SIOptions(), theta, radians)
    for warning in caught:
        typer.echo(f"warning: {warning.message}", err=True)
    return resolved


def _resolve(
    shape: ShapeOptions, apex: ApexOptions, si: SIOptions, theta: float, radians: bool
) -> Resolved:
    from ..model import Robot, Shape, units

    si_given = [n for n in SIOptions.names() if n in si.given]
    dim_given = [n for n in (*shape.names(), *apex.names()) if n in shape.given | apex.given]
    if si_given and dim_given:
        raise ParameterError(
            f"{', '.join(map(flag, dim_given))} cannot be mixed with the SI options "
            f"{', '.join(map(flag, si_given))}: give the robot either in dimensionless form "
            "(--r --p --j --apex-height --froude --pitch-rate) or in SI"
        )
    if not si_given:
        state = units.ApexState(
            y=check_positive("--apex-height", apex.apex_height),
            theta=theta,
            xdot=check_finite("--froude", apex.froude),
            thetadot=check_finite("--pitch-rate", apex.pitch_rate),
        )
        return Shape(shape.r, shape.p, shape.j), None, state
    missing = [flag(n) for n in SI_ROBOT if getattr(si, n) is None]
    if missing:
        raise ParameterError(
            f"an SI robot needs {', '.join(map(flag, SI_ROBOT))} (--gravity is optional); "
            f"missing: {', '.join(missing)}"
        )
    robot = Robot(**{n: getattr(si, n) for n in SI_ROBOT}, gravity=si.gravity)
    height, speed = si.apex_height_m, si.speed
    to_rad = (lambda a: a) if radians else math.radians
    state_si = units.ApexStateSI(
        height=check_positive(
            "--apex-height-m",
            units.length_to_si(robot, apex.apex_height) if height is None else height,
        ),
        pitch=theta,
        speed=check_finite(
            "--speed", units.froude_to_speed(robot, apex.froude) if speed is None else speed
        ),
        pitch_rate=to_rad(check_finite("--pitch-rate-si", si.pitch_rate_si)),
    )
    return robot.shape, robot, units.apex_to_dimensionless(robot, state_si)
