"""The design of section 10: the performance index over shapes and catalogue drives gives the
optimal robot for a target mass (Table 4), with its trade-offs and sensitivities."""

from .index import pareto_mask, performance_index
from .search import (
    REASONS,
    Design,
    DesignInputs,
    design,
    design_point,
    design_sheet,
    drive_classes,
)
from .sheet import DesignSheet, build_sheet

__all__ = [
    "REASONS",
    "Design",
    "DesignInputs",
    "DesignSheet",
    "build_sheet",
    "design",
    "design_point",
    "design_sheet",
    "drive_classes",
    "pareto_mask",
    "performance_index",
]
