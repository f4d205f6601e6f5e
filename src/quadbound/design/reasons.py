"""Why a (shape, drive) evaluation of the design search is infeasible: one code and message each,
the first failing reason counted per evaluation."""

from __future__ import annotations

from .checks import GEOMETRY_REASONS

FEASIBLE, NO_GAIT, TOE_GAP, HIP_HEIGHT, HIP_ANGLE, PAYLOAD_NEGATIVE, OVER_MASS, OVERLOAD = range(8)
NO_ACTIVE = 8
GEOMETRY_CODES = dict(zip(GEOMETRY_REASONS, (TOE_GAP, HIP_HEIGHT, HIP_ANGLE), strict=True))
REASONS = {
    FEASIBLE: "feasible",
    NO_GAIT: "no passive gait at this shape and gait target",
    TOE_GAP: "toes too close: the front and back toes come nearer than the toe clearance",
    HIP_HEIGHT: "body too low: a hip comes nearer the ground than the body clearance",
    HIP_ANGLE: "hip out of range: a leg swings beyond the hip range",
    PAYLOAD_NEGATIVE: "negative payload: the four drives outweigh the robot the limits allow",
    OVER_MASS: "over the target mass: the gearhead speed limit (eq. 51) needs legs so long that "
    "the density law makes the robot heavier than the target",
    OVERLOAD: "motor overload: the load point lies above the universal motor line (eq. 46)",
    NO_ACTIVE: "no active gait: constant hip torques cannot keep this passive gait running "
    "(counted only at the shapes tried, best first)",
}
