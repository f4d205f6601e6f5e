"""The parameters a study can vary or fix, and the outputs a point evaluation returns.

One table each, so that defaults, units, meanings (written to the dataset ``attrs``) and the
ranges a value is checked against live in one place. Everything is dimensionless
(docs/conventions.md#scales): lengths in l0, times in sqrt(l0/g), energies in m g l0, torques
in m g l0, speeds in sqrt(g l0).
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass

from .. import defaults as D
from ..errors import ParameterError


class _Described:
    """A table entry with a long name, units and a description: its variable's attrs."""

    long_name: str
    units: str
    description: str

    def attrs(self) -> dict:
        return {"long_name": self.long_name, "units": self.units, "description": self.description}


@dataclass(frozen=True)
class Parameter(_Described):
    """A dimensionless parameter of the study.

    ``low`` / ``high`` bound the values accepted (``low_closed`` says whether ``low`` itself is
    allowed); ``studied`` is the range the paper studied, when it states one (eq. 33).
    """

    name: str
    default: float
    symbol: str  # matplotlib mathtext
    long_name: str
    units: str
    description: str
    low: float = -math.inf
    high: float = math.inf
    low_closed: bool = False
    studied: tuple[float, float] | None = None

    def check(self, value, *, what: str | None = None) -> float:
        """``value`` as a float if it is allowed, else a ParameterError naming the range."""
        label = what or self.name
        try:
            x = float(value)
        except (TypeError, ValueError):
            raise ParameterError(f"{label} = {value!r} is not a number") from None
        if not math.isfinite(x):
            raise ParameterError(f"{label} = {value!r} is invalid: it must be finite")
        above = x >= self.low if self.low_closed else x > self.low
        if not (above and x <= self.high):
            raise ParameterError(f"{label} = {value!r} is invalid: it must be {self.range_text}")
        return x

    @property
    def range_text(self) -> str:
        if math.isinf(self.low) and math.isinf(self.high):
            return "finite"
        if math.isinf(self.high):
            return f"{'>=' if self.low_closed else '>'} {self.low:g}"
        return f"in {'[' if self.low_closed else '('}{self.low:g}, {self.high:g}]"

    @property
    def label(self) -> str:
        """Axis label: symbol and meaning."""
        return f"{self.symbol}  ({self.long_name})"


_P = Parameter
# the gait targets' and losses' defaults are the paper's (quadbound/defaults.py); the study's
# shape (r 20, p 0.6, j 1) and pitch rate (0, the pronk) are its own
PARAMETERS: dict[str, Parameter] = {
    p.name: p
    for p in (
        _P(
            "r",
            20.0,
            "$r$",
            "relative leg stiffness",
            "1",
            "virtual-leg stiffness k_virtual l0 / (m g), eq. (15)",
            0.0,
            studied=(10.0, 30.0),
        ),
        _P(
            "p",
            0.6,
            "$p$",
            "half hip separation",
            "l0",
            "hip to centre-of-mass distance d / l0, eq. (16)",
            0.0,
            studied=(0.25, 1.0),
        ),
        _P(
            "j",
            1.0,
            "$j$",
            "pitch inertia",
            "1",
            "body pitch inertia J / (m d^2), eq. (14)",
            0.0,
            studied=(0.70, 1.45),
        ),
        _P(
            "apex_height",
            D.APEX_HEIGHT,
            "$y^*$",
            "apex height",
            "l0",
            "centre-of-mass height at the flight apex (Poincare section) / l0",
            0.0,
        ),
        _P(
            "froude",
            D.FROUDE,
            "$Fr$",
            "Froude number",
            "sqrt(g l0)",
            "forward speed at the apex, v / sqrt(g l0), eq. (13)",
            0.0,
        ),
        _P(
            "pitch_rate",
            0.0,
            r"$\dot\theta^*$",
            "apex pitch rate",
            "rad / sqrt(l0/g)",
            "body pitch rate at the apex, nose up > 0; 0 is the pronk",
        ),  # (the design's: 1)
        _P(
            "leg_damping",
            D.LEG_DAMPING,
            "$b^*$",
            "leg viscous friction",
            "m sqrt(g/l0)",
            "dimensionless viscous friction coefficient of a virtual leg, eq. (17)",
            0.0,
            low_closed=True,
        ),
        _P(
            "coulomb",
            D.COULOMB,
            "$f_c^*$",
            "leg Coulomb friction",
            "m g",
            "dimensionless Coulomb friction force of a virtual leg, eq. (24)",
            0.0,
            low_closed=True,
        ),
        _P(
            "ground_stiffness",
            D.GROUND_STIFFNESS,
            "$r_g$",
            "relative ground stiffness",
            "1",
            "ground stiffness along the leg, k_g l0 / (m g), eq. (36)",
            0.0,
        ),
        _P(
            "ground_time_constant",
            D.GROUND_TIME_CONSTANT,
            r"$\tau_g^*$",
            "ground time constant",
            "sqrt(l0/g)",
            "ground damping over ground stiffness, b_g / r_g, eq. (37)",
            0.0,
            low_closed=True,
        ),
    )
}

DEFAULTS: dict[str, float] = {name: p.default for name, p in PARAMETERS.items()}


@dataclass(frozen=True)
class Output(_Described):
    """An output of a point evaluation (a variable of the sweep's dataset)."""

    name: str
    long_name: str
    units: str
    description: str


_O = Output
OUTPUTS: dict[str, Output] = {
    o.name: o
    for o in (
        _O(
            "gamma_back",
            "back touchdown angle",
            "rad",
            "absolute back-leg angle from the downward vertical at touchdown, toe ahead > 0",
        ),
        _O(
            "gamma_front",
            "front touchdown angle",
            "rad",
            "absolute front-leg angle from the downward vertical at touchdown, toe ahead > 0",
        ),
        _O("theta_apex", "apex pitch", "rad", "body pitch angle at the apex, nose up > 0"),
        _O("stride_time", "stride time", "sqrt(l0/g)", "apex-to-apex period T*"),
        _O(
            "mechanical_loss",
            "mechanical loss per stride",
            "m g l0",
            "energy dissipated by leg friction over one stride, E_m*, eq. (35)",
        ),
        _O(
            "ground_loss",
            "ground loss per stride",
            "m g l0",
            "energy dissipated in the ground over one stride, E_g*, eq. (38)",
        ),
        _O("total_loss", "total loss per stride", "m g l0", "E* = E_m* + E_g*, eq. (34)"),
        _O(
            "mechanical_cost",
            "mechanical cost of locomotion",
            "1",
            "(E_m*/T*) (2p/Fr): the mechanical part of eq. (40)",
        ),
        _O(
            "ground_cost",
            "ground cost of locomotion",
            "1",
            "(E_g*/T*) (2p/Fr): the ground part of eq. (40)",
        ),
        _O(
            "cost_of_locomotion",
            "cost of locomotion",
            "1",
            "e* = (E*/T*) (2p/Fr), eq. (40): power per speed in body lengths (docs/errata.md#E7)",
        ),
        _O(
            "specific_resistance",
            "specific resistance",
            "1",
            "E / (m g distance) = E*/x*, eq. (39), with x* the distance covered per stride",
        ),
        _O(
            "hip_torque",
            "hip torque",
            "m g l0",
            "constant torque per physical hip that injects the energy lost per stride (section 9)",
        ),
        _O(
            "hip_speed_max",
            "peak hip speed",
            "rad / sqrt(l0/g)",
            "largest hip (relative leg) angular speed over a stride",
        ),
        _O(
            "stable",
            "stable",
            "1",
            "1 if the apex-map eigenvalues other than the energy one lie inside the unit circle, "
            "0 if not, NaN where no gait was found",
        ),
        _O(
            "multipliers_polished",
            "multipliers polished",
            "1",
            "where the multipliers behind stable are: 1 at the point one Newton step nearer the "
            "fixed point of the map at its tight tolerance, 0 where that step failed and they "
            "are at the solver's point (less exact), NaN where no multipliers were computed",
        ),
    )
}

STATUS_ATTRS = {
    "long_name": "evaluation status",
    "units": "1",
    "description": "0: ok; -1: not computed yet; any other value: the evaluator's failure code",
}
NOT_COMPUTED = -1


def check_name(name: str, *, what: str = "parameter") -> str:
    """``name`` if it is a known parameter, else a ParameterError with a suggestion."""
    if name in PARAMETERS:
        return name
    close = difflib.get_close_matches(name, PARAMETERS, n=1)
    hint = f"; did you mean '{close[0]}'?" if close else ""
    raise ParameterError(f"unknown {what} '{name}'{hint} (known: {', '.join(PARAMETERS)})")


def check_fixed(fixed) -> dict[str, float]:
    """The fixed parameters given, checked (names and ranges); defaults are not filled in."""
    if fixed is None:
        return {}
    if not hasattr(fixed, "items"):
        raise ParameterError(f"fixed = {fixed!r} is invalid: it must map parameter names to values")
    out = {}
    for name, value in fixed.items():
        check_name(str(name), what="fixed parameter")
        out[name] = PARAMETERS[name].check(value, what=f"fixed {name}")
    return out
