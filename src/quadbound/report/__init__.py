"""Reports of the pipeline's results: summaries, figures and animations."""

from .design_report import write_report
from .summary import stride_table, trajectory_summary
from .trajectory import animate_trajectory, plot_trajectory, stance_intervals

__all__ = [
    "animate_trajectory",
    "plot_trajectory",
    "stance_intervals",
    "stride_table",
    "trajectory_summary",
    "write_report",
]
