"""Passive periodic gaits of the template: the hybrid simulation and the apex return map."""

from .fixedpoint import (
    FixedPoint,
    GaitFamily,
    GaitTargets,
    continue_gait,
    find_gait,
    find_gaits,
    mirror,
)
from .status import StrideStatus
from .stride import StrideResult, Trajectory, simulate, stride_map

__all__ = [
    "FixedPoint",
    "GaitFamily",
    "GaitTargets",
    "StrideResult",
    "StrideStatus",
    "Trajectory",
    "continue_gait",
    "find_gait",
    "find_gaits",
    "mirror",
    "simulate",
    "stride_map",
]
