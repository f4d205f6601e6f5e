"""Passive periodic gaits of the template: the hybrid simulation and the apex return map."""

from .family import GaitCurve, switch_branch, trace_family
from .fixedpoint import FixedPoint, GaitStatus, GaitTargets, find_gait, mirror
from .gaits import find_gaits
from .natural import GaitFamily, continue_gait
from .status import StrideStatus
from .stride import StrideResult, Trajectory, simulate, stride_map

__all__ = [
    "FixedPoint",
    "GaitCurve",
    "GaitFamily",
    "GaitStatus",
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
    "switch_branch",
    "trace_family",
]
