"""The options the commands share, declared once: typer ``Annotated`` types and option groups.

An option group is a frozen dataclass whose fields are options (their annotations the types
below, their defaults the dataclass's); :func:`grouped` puts its fields into a command's
options in the place of one parameter and hands the command one instance, with the names of
the options given on the command line in ``given``.
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import math
import typing
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any

import typer

from .. import defaults

SHAPE = "Shape (dimensionless)"
APEX = "Apex state (dimensionless; a gait's targets)"
SI = "Robot and apex state in SI (any of these switches to SI)"
LOSSES = "Losses (dimensionless)"
DRIVE = "Robot mass and drive"
RUN = "Run and output"


def option(help: str, panel: str | None = None, *names: str):
    """A typer option for ``Annotated``: its help, its panel of the help, its names."""
    return typer.Option(*names, help=help, rich_help_panel=panel)


# the shape, eqs. (14)-(16)
R = Annotated[float, option("relative leg stiffness r = 2 k l0 / (m g)", SHAPE, "--r")]
P = Annotated[float, option("half hip separation / leg length, p = d / l0", SHAPE, "--p")]
J = Annotated[float, option("pitch inertia / (m d^2), j", SHAPE, "--j")]

# the apex state (a simulation's start, a gait's targets)
ApexHeight = Annotated[float, option("apex COM height / l0", APEX)]
Froude = Annotated[float, option("apex speed, Froude number v / sqrt(g l0)", APEX)]
PitchRate = Annotated[float, option("apex pitch rate, rad per sqrt(l0/g) (0: a pronk)", APEX)]

# the robot and apex state in SI
Mass = Annotated[float | None, option("body mass, kg", SI)]
Inertia = Annotated[float | None, option("pitch inertia J, kg m^2", SI)]
LegStiffness = Annotated[float | None, option("stiffness of ONE physical leg, N/m", SI)]
HalfHipSeparation = Annotated[float | None, option("hip to COM distance d, m", SI)]
LegLength = Annotated[float | None, option("leg rest length l0, m", SI)]
Gravity = Annotated[float, option("gravity, m/s^2", SI)]
ApexHeightSI = Annotated[float | None, option("apex COM height, m (default: --apex-height)", SI)]
SpeedSI = Annotated[float | None, option("apex forward speed, m/s (default: --froude)", SI)]
PitchRateSI = Annotated[float, option("apex pitch rate, deg/s (rad/s with --radians)", SI)]

# the losses (None: not given, where a command says what that means)
LegDamping = Annotated[float | None, option("viscous leg friction b*", LOSSES)]
Coulomb = Annotated[float | None, option("Coulomb leg friction f_c*", LOSSES)]
GroundStiffness = Annotated[float | None, option("ground relative stiffness r_g", LOSSES)]
GroundTimeConstant = Annotated[
    float | None, option("ground time constant tau_g* = b_g*/r_g", LOSSES)
]

# the robot's mass and drive
TargetMass = Annotated[float, option("target robot mass, kg", DRIVE)]
MotorId = Annotated[str | None, option("catalogue motor ID (with --gearhead)", DRIVE)]
GearheadId = Annotated[str | None, option("catalogue gearhead ID (with --motor)", DRIVE)]
Factors = Annotated[str, option("scaling factors: paper (Table 3) or refit", DRIVE)]
BodyDensity = Annotated[float, option("robot equivalent body density, kg/m^3 (Fig. 13)", DRIVE)]

# running and output
Json = Annotated[bool, option("print the results as JSON", RUN, "--json")]
Plot = Annotated[Path | None, option("draw the time histories to FILE (.png, .pdf, .svg)", RUN)]
Animate = Annotated[Path | None, option("animate the run into FILE.gif", RUN)]


@dataclass(frozen=True)
class OptionGroup:
    """A group of options; ``given``: the names of those given on the command line."""

    given: frozenset[str] = field(default=frozenset(), kw_only=True, repr=False)

    @classmethod
    def names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in dataclasses.fields(cls) if f.name != "given")


@dataclass(frozen=True)
class ShapeOptions(OptionGroup):
    r: R = defaults.TABLE4_SHAPE["r"]
    p: P = defaults.TABLE4_SHAPE["p"]
    j: J = defaults.TABLE4_SHAPE["j"]

    def shape(self):
        from ..model import Shape

        return Shape(self.r, self.p, self.j)


@dataclass(frozen=True)
class ApexOptions(OptionGroup):
    apex_height: ApexHeight = defaults.APEX_HEIGHT
    froude: Froude = defaults.FROUDE
    pitch_rate: PitchRate = 0.0

    def targets(self):
        from ..gait import GaitTargets

        return GaitTargets(self.apex_height, self.froude, self.pitch_rate)


@dataclass(frozen=True)
class LossOptions(OptionGroup):
    leg_damping: LegDamping = defaults.LEG_DAMPING
    coulomb: Coulomb = defaults.COULOMB
    ground_stiffness: GroundStiffness = defaults.GROUND_STIFFNESS
    ground_time_constant: GroundTimeConstant = defaults.GROUND_TIME_CONSTANT

    def losses(self):
        from ..energetics import Losses

        return Losses(
            self.leg_damping, self.coulomb, self.ground_stiffness, self.ground_time_constant
        )

    def values(self) -> dict[str, float]:
        """The losses that have a value (not None)."""
        return {n: getattr(self, n) for n in self.names() if getattr(self, n) is not None}


LEG = "The leg (per PHYSICAL leg)"
LegMass = Annotated[
    float | None,
    option("mass of ONE physical leg over the robot's (0: the template's massless legs)", LEG),
]
LegInertia = Annotated[
    float | None, option("one leg's inertia about its hip over m_leg l0^2 (a uniform rod 1/3)", LEG)
]
LegCom = Annotated[float | None, option("the leg's centre of mass from the hip over l0", LEG)]
FootMass = Annotated[
    float | None, option("the unsprung foot's mass (below the leg spring) over the leg's", LEG)
]
FootRadius = Annotated[float | None, option("the foot sphere's radius over l0", LEG)]


@dataclass(frozen=True)
class LegOptions(OptionGroup):
    """The leg model's ratios (quadbound.robot.LegModel.of_robot); None: not given."""

    leg_mass: LegMass = None
    leg_inertia: LegInertia = None
    leg_com: LegCom = None
    foot_mass: FootMass = None
    foot_radius: FootRadius = None

    def ratios(self) -> dict[str, float]:
        """The given ratios, by quadbound.robot.build.describe's names."""
        return {n: getattr(self, n) for n in self.names() if getattr(self, n) is not None}

    def checked(self) -> dict[str, float]:
        """:meth:`ratios` after LegModel's checks (ParameterError naming a bad ratio)."""
        from ..robot import LegModel
        from ..robot.build import of_robot_ratios

        given = self.ratios()
        LegModel.of_robot(1.0, 1.0, **of_robot_ratios(given))
        return given

    def check_fields(self) -> dict[str, Any]:
        """:meth:`checked` by quadbound.design.MachineChecks' field names (the sizing's leg)."""
        return {
            ("leg_mass_fraction" if k == "leg_mass" else k): v for k, v in self.checked().items()
        }


# the gait's losses when only some are given: none (a rigid ground)
NO_LOSSES = dict(leg_damping=0.0, coulomb=0.0, ground_stiffness=math.inf, ground_time_constant=0.0)
# the pronk that `simulate`, `gait` and `control` start from (it repeats for ~5 strides)
PRONK = dict(
    r=20.0, p=0.6, j=1.0, apex_height=defaults.APEX_HEIGHT, froude=defaults.FROUDE, pitch_rate=0.0
)


CONTEXT = "_context"  # the parameter typer fills with the running command's context


def given_options(ctx: typer.Context | None) -> frozenset[str]:
    """The parameters of the running command that were given (not left at their default)."""
    if ctx is None:
        return frozenset()
    sources = {n: ctx.get_parameter_source(n) for n in ctx.params}
    return frozenset(
        n for n, s in sources.items() if s and s.name not in ("DEFAULT", "DEFAULT_MAP")
    )


def grouped(defaults: Mapping[str, object] | None = None, **groups: type[OptionGroup]):
    """Decorate a command (keyword-only parameters) whose parameters named in ``groups`` are
    option groups: each is replaced by its fields as options (``defaults`` overrides a field's
    default by name) and the command receives the group's instance."""
    defaults = dict(defaults or {})

    def decorate(func):
        params, members = [], {}
        for param in inspect.signature(func, eval_str=True).parameters.values():
            cls = groups.get(param.name)
            if cls is None:
                params.append(param.replace(kind=inspect.Parameter.KEYWORD_ONLY))
                continue
            hints = typing.get_type_hints(cls, include_extras=True)
            members[param.name] = cls
            params += [
                inspect.Parameter(
                    f.name,
                    inspect.Parameter.KEYWORD_ONLY,
                    annotation=hints[f.name],
                    default=defaults.pop(f.name, f.default),
                )
                for f in dataclasses.fields(cls)
                if f.name != "given"
            ]
        params.append(
            inspect.Parameter(CONTEXT, inspect.Parameter.KEYWORD_ONLY, annotation=typer.Context)
        )
        if set(groups) - set(members) or defaults:
            raise TypeError(f"{func.__name__}: no such group or field in {groups}, {defaults}")

        @functools.wraps(func)
        def wrapper(**kwargs):
            given = given_options(kwargs.pop(CONTEXT, None))
            for name, cls in members.items():
                values = {n: kwargs.pop(n) for n in cls.names()}
                kwargs[name] = cls(**values, given=given & set(values))
            return func(**kwargs)

        wrapper.__signature__ = inspect.Signature(params)
        wrapper.__annotations__ = {p.name: p.annotation for p in params}
        return wrapper

    return decorate
