"""Passive periodic gaits of the template: the hybrid simulation and the apex return map."""

from .status import StrideStatus
from .stride import StrideResult, Trajectory, simulate, stride_map

__all__ = ["StrideResult", "StrideStatus", "Trajectory", "simulate", "stride_map"]
