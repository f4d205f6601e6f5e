"""Energetics of the template's gaits (paper sections 6 and 9): losses per stride, cost of
locomotion, the hip torque and speed a drive must deliver, and the active gait that tests the
paper's premise that such a robot runs very close to its passive gait."""

from ._active import ActiveGait, ActiveStatus, active_gait
from ._energetics import (
    GROUND_ASYMPTOTIC_BELOW,
    SWING_PROFILES,
    Energetics,
    EnergeticsError,
    EnergeticsStatus,
    GroundMethod,
    SwingProfile,
    energetics,
)
from ._losses import Losses, LossesSI
from ._profile import StrideProfile, stride_profile

__all__ = [
    "GROUND_ASYMPTOTIC_BELOW",
    "SWING_PROFILES",
    "ActiveGait",
    "ActiveStatus",
    "Energetics",
    "EnergeticsError",
    "EnergeticsStatus",
    "GroundMethod",
    "Losses",
    "LossesSI",
    "StrideProfile",
    "SwingProfile",
    "active_gait",
    "energetics",
    "stride_profile",
]
