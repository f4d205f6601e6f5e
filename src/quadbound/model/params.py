"""Robot parameters: the dimensionless shape (r, p, j) and the physical robot in SI units.

The shape groups are defined in the paper's eqs. (14)-(16) for the virtual leg, which has the
stiffness of the two physical legs of a pair: r = 2 k l0 / (m g) with k the stiffness of ONE
physical leg, p = d / l0, j = J / (m d^2).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from ..defaults import GRAVITY as STANDARD_GRAVITY
from ..errors import check_positive, warn_outside

# Ranges studied by the paper, eq. (33)
PAPER_RANGES = {"r": (10.0, 30.0), "p": (0.25, 1.0), "j": (0.70, 1.45)}


@dataclass(frozen=True)
class Shape:
    """Dimensionless robot shape.

    r: relative leg stiffness of the virtual leg, k_virtual l0 / (m g), eq. (15)
    p: half hip separation over leg rest length, d / l0, eq. (16)
    j: pitch inertia over m d^2, eq. (14)
    """

    r: float
    p: float
    j: float

    def __post_init__(self):
        for name in ("r", "p", "j"):
            value = check_positive(name, getattr(self, name))
            object.__setattr__(self, name, value)
            warn_outside(name, value, *PAPER_RANGES[name], "the paper's range, eq. (33)")

    def to_dict(self) -> dict:
        return asdict(self)

    def robot(self, mass: float, leg_length: float, gravity: float = STANDARD_GRAVITY) -> Robot:
        """The physical robot of this shape with the given mass (kg) and leg rest length (m)."""
        m = check_positive("mass", mass)
        l0 = check_positive("leg_length", leg_length)
        g = check_positive("gravity", gravity)
        d = self.p * l0
        return Robot(
            mass=m,
            inertia=self.j * m * d * d,
            leg_stiffness=self.r * m * g / (2.0 * l0),
            half_hip_separation=d,
            leg_length=l0,
            gravity=g,
        )


@dataclass(frozen=True)
class Robot:
    """A physical robot in SI units (the planar model: a lateral half counts the full body).

    mass (kg), inertia: pitch inertia J (kg m^2), leg_stiffness: k of ONE physical leg (N/m; the
    virtual leg has 2k), half_hip_separation: d, hip to COM (m), leg_length: rest length l0 (m),
    gravity: g (m/s^2).
    """

    mass: float
    inertia: float
    leg_stiffness: float
    half_hip_separation: float
    leg_length: float
    gravity: float = STANDARD_GRAVITY

    def __post_init__(self):
        for name in (
            "mass",
            "inertia",
            "leg_stiffness",
            "half_hip_separation",
            "leg_length",
            "gravity",
        ):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))

    @property
    def shape(self) -> Shape:
        m, g, l0, d = self.mass, self.gravity, self.leg_length, self.half_hip_separation
        return Shape(
            r=2.0 * self.leg_stiffness * l0 / (m * g), p=d / l0, j=self.inertia / (m * d * d)
        )

    @property
    def time_scale(self) -> float:
        """sqrt(l0 / g) in s: one dimensionless time unit."""
        return math.sqrt(self.leg_length / self.gravity)

    @property
    def speed_scale(self) -> float:
        """sqrt(g l0) in m/s: the speed of Froude number 1, eq. (13)."""
        return math.sqrt(self.gravity * self.leg_length)

    @property
    def energy_scale(self) -> float:
        """m g l0 in J (also the torque scale in N m, eq. 18)."""
        return self.mass * self.gravity * self.leg_length

    @property
    def force_scale(self) -> float:
        """m g in N, eq. (18)."""
        return self.mass * self.gravity

    def to_dict(self) -> dict:
        return asdict(self)
