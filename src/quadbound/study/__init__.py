"""Parametric studies: sweeps of a point evaluator over parameter grids, stored and plotted.

``sweep`` evaluates a grid serially, on local worker processes or on a Dask cluster, streaming
the results into a resumable Zarr store; ``plot_study`` and ``optima`` draw and read the
paper's heatmaps (section 7); ``FIGURES`` holds the definitions of its figures 3 to 9;
``check_findings`` checks its Findings 1-6 and Guidelines 1-3 against the maps (``FINDINGS``).
"""

from ._engine import SweepOutcome, SweepStats, run, sweep
from ._store import open_sweep
from .evaluate import (
    DEFAULT_EVALUATOR,
    TOY_EVALUATOR,
    ChunkEvaluator,
    gait_evaluate_chunk,
    toy_evaluate_chunk,
)
from .figures import FIGURES, StudyFigure, figure
from .findings import FINDINGS, Check, Finding, FindingResult, check_findings, results_to_dataset
from .grid import Grid, make_grid, parse_grid, parse_values, snake_order
from .parameters import DEFAULTS, OUTPUTS, PARAMETERS
from .plot import COST_VARIABLES, Optima, optima, plot_locus, plot_study
from .progress import SweepProgress

__all__ = [
    "COST_VARIABLES",
    "DEFAULTS",
    "DEFAULT_EVALUATOR",
    "FIGURES",
    "FINDINGS",
    "OUTPUTS",
    "PARAMETERS",
    "TOY_EVALUATOR",
    "Check",
    "ChunkEvaluator",
    "Finding",
    "FindingResult",
    "Grid",
    "Optima",
    "StudyFigure",
    "SweepOutcome",
    "SweepProgress",
    "SweepStats",
    "check_findings",
    "figure",
    "gait_evaluate_chunk",
    "make_grid",
    "open_sweep",
    "optima",
    "parse_grid",
    "parse_values",
    "plot_locus",
    "plot_study",
    "results_to_dataset",
    "run",
    "snake_order",
    "sweep",
    "toy_evaluate_chunk",
]
