"""Loss parameters of the template (paper section 6) and their SI counterparts.

Leg friction (eq. 24): viscous b* and Coulomb f_c* along each virtual leg. Ground (eqs. 36-37): a
parallel spring-damper under each toe, b_g lg' + r_g lg = F, with b_g = tau_g r_g. All are
dimensionless with the scales of docs/conventions.md#scales (forces / (m g), time / sqrt(l0/g)).

SI values are given per PHYSICAL leg (one leg, one toe), like ``Robot.leg_stiffness``; the
virtual leg of the model is a leg pair and has twice each coefficient (docs/conventions.md#legs,
paper section 2). With ``per="pair"`` the SI values are those of the virtual leg, i.e. the paper's
eq. (17) read literally: b* = b / m sqrt(l0/g), f_c* = f_c / (m g), r_g = k_g l0 / (m g),
b_g* = b_g / m sqrt(l0/g) = tau_g* r_g.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Literal, NamedTuple

from ..errors import ParameterError, _as_float
from ..model.params import Robot

Per = Literal["leg", "pair"]
_PER = {"leg": 2.0, "pair": 1.0}  # virtual-leg coefficient / given SI coefficient


def _nonnegative(name: str, value, unit: str = "") -> float:
    x = _as_float(name, value)
    if not (math.isfinite(x) and x >= 0.0):
        raise ParameterError(f"{name} = {value!r}{unit} is invalid: it must be finite and >= 0")
    return x


def _stiffness(name: str, value, unit: str = "") -> float:
    x = _as_float(name, value)
    if not (x > 0.0):  # NaN fails too
        raise ParameterError(
            f"{name} = {value!r}{unit} is invalid: it must be > 0 (inf for a rigid ground)"
        )
    return x


def _factor(per) -> float:
    if per not in _PER:
        raise ParameterError(f"per = {per!r} is invalid: it must be one of {tuple(_PER)}")
    return _PER[per]


class LossesSI(NamedTuple):
    """Loss coefficients in SI for one physical leg (``per="leg"``) or one leg pair ("pair")."""

    leg_damping_n_s_per_m: float
    coulomb_n: float
    ground_stiffness_n_per_m: float
    ground_damping_n_s_per_m: float
    ground_time_constant_s: float


@dataclass(frozen=True)
class Losses:
    """Dimensionless loss parameters of the virtual legs and the ground.

    leg_damping: b*, viscous leg friction, eq. (17), >= 0
    coulomb: f_c*, Coulomb leg friction, eq. (18), >= 0
    ground_stiffness: r_g = k_g l0 / (m g) of the ground under a virtual leg, > 0 (inf: rigid)
    ground_time_constant: tau_g* = b_g* / r_g, eq. (37), >= 0 (0: a lossless spring ground)
    """

    leg_damping: float = 0.0
    coulomb: float = 0.0
    ground_stiffness: float = math.inf
    ground_time_constant: float = 0.0

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "leg_damping", _nonnegative("leg_damping", self.leg_damping))
        set_(self, "coulomb", _nonnegative("coulomb", self.coulomb))
        set_(self, "ground_stiffness", _stiffness("ground_stiffness", self.ground_stiffness))
        set_(
            self,
            "ground_time_constant",
            _nonnegative("ground_time_constant", self.ground_time_constant),
        )

    @property
    def ground_damping(self) -> float:
        """b_g* = tau_g* r_g (0 for a spring ground; a rigid ground has no damper motion)."""
        if self.ground_time_constant == 0.0 or math.isinf(self.ground_stiffness):
            return 0.0
        return self.ground_time_constant * self.ground_stiffness

    @property
    def lossless_ground(self) -> bool:
        """True when the ground dissipates nothing: rigid, or a pure spring (tau_g = 0)."""
        return math.isinf(self.ground_stiffness) or self.ground_time_constant == 0.0

    def scaled(self, factor: float) -> Losses:
        """The leg friction (b*, f_c*) times ``factor``; the ground unchanged."""
        f = _nonnegative("factor", factor)
        return Losses(
            self.leg_damping * f, self.coulomb * f, self.ground_stiffness, self.ground_time_constant
        )

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_si(
        cls,
        robot: Robot,
        *,
        leg_damping: float = 0.0,
        coulomb: float = 0.0,
        ground_stiffness: float = math.inf,
        ground_damping: float = 0.0,
        per: Per = "leg",
    ) -> Losses:
        """Losses from SI coefficients: b (N s/m), f_c (N), k_g (N/m, inf: rigid), b_g (N s/m).

        ``per="leg"`` (default): the coefficients of ONE physical leg and its toe, as
        ``Robot.leg_stiffness``; the virtual leg has twice each. ``per="pair"``: of the leg pair.
        """
        if not isinstance(robot, Robot):
            raise ParameterError(f"robot = {robot!r} is invalid: it must be a quadbound.Robot")
        n = _factor(per)
        b = _nonnegative("leg_damping", leg_damping, " N s/m")
        fc = _nonnegative("coulomb", coulomb, " N")
        kg = _stiffness("ground_stiffness", ground_stiffness, " N/m")
        bg = _nonnegative("ground_damping", ground_damping, " N s/m")
        m, g, l0, ts = robot.mass, robot.gravity, robot.leg_length, robot.time_scale
        return cls(
            leg_damping=n * b * ts / m,
            coulomb=n * fc / (m * g),
            ground_stiffness=n * kg * l0 / (m * g),
            ground_time_constant=0.0 if math.isinf(kg) else bg / kg / ts,
        )

    def to_si(self, robot: Robot, *, per: Per = "leg") -> LossesSI:
        """The SI coefficients of this loss set for ``robot`` (see ``from_si`` for ``per``)."""
        if not isinstance(robot, Robot):
            raise ParameterError(f"robot = {robot!r} is invalid: it must be a quadbound.Robot")
        n = _factor(per)
        m, g, l0, ts = robot.mass, robot.gravity, robot.leg_length, robot.time_scale
        kg = self.ground_stiffness * m * g / l0 / n
        tau_s = self.ground_time_constant * ts
        return LossesSI(
            leg_damping_n_s_per_m=self.leg_damping * m / ts / n,
            coulomb_n=self.coulomb * m * g / n,
            ground_stiffness_n_per_m=kg,
            ground_damping_n_s_per_m=0.0 if math.isinf(kg) else tau_s * kg,
            ground_time_constant_s=tau_s,
        )


def check_losses(losses) -> Losses:
    if losses is None:
        return Losses()
    if not isinstance(losses, Losses):
        raise ParameterError(f"losses = {losses!r} is invalid: it must be a quadbound.Losses")
    return losses
