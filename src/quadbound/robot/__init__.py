"""The designed robot as a machine: its one description (body, legs with mass, drive ratings,
losses, targets), read by the sheet, the MJCF writer, the stride law and verify."""

from .description import DriveRatings, LegModel, RobotDescription

__all__ = ["DriveRatings", "LegModel", "RobotDescription"]
