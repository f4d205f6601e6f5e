"""The bounding template in dimensionless form: parameters and equations of motion."""

from .params import PAPER_RANGES, Robot, Shape

__all__ = ["PAPER_RANGES", "Robot", "Shape"]
