"""The paper's Findings 1-6 and Guidelines 1-3 (section 7), checked against the model's maps.

The modules, by job: this one holds the claims as data (:data:`FINDINGS`) and runs the sweeps;
:mod:`.claims` has each claim's checks, built from the generic checks of :mod:`.checks`, which
read the maps through :mod:`.maprows`; :mod:`.verdicts` has the results and the verdict rules;
the report (the table) is printed by :mod:`.cli`.

Each claim is data (:data:`FINDINGS`: the paper's words, the figures it rests on) with a check
function that reads the maps of those figures (xarray Datasets of :data:`~.figures.FIGURES`
sweeps) and computes what they show: optimum locations (argmin along an axis, as the paper's
white stars), monotonicity (signs of differences), curvature (signs of second divided
differences), always over the solved region only (status 0, finite; no-gait points are NaN and
are never bridged). The verdict comes from those computations, never from the text: the model
is the judge.

Each check yields :class:`Check` items, "core" ones testing the finding's statement and
"supporting" ones testing the arguments the text gives for it (e.g. "GDSR is concave in pitch
rate"); the finding's verdict combines its core checks only, the supporting ones are reported
beside it. :func:`check_findings` runs the sweeps (resumable Zarr stores, the same stores as
``quadbound study figN``) and returns one :class:`FindingResult` per claim.

Tolerance. Two map values are "equal" when they differ by less than ``REL_TOL`` times the
largest magnitude on the row. The gait is solved to a residual of 1e-10, strides integrated at
rtol = atol = 3e-11 and the loss integrals refined to ~1e-12; the largest solution difference
seen between a cold and a warm start is 2e-7 relative (the active-gait hip work). 1e-6 is above
all of that and far below any real variation along a grid row (1e-3 relative or more per step).
For second divided differences the value tolerance becomes 4 tol / h^2 (h: the grid step).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path

from ..errors import ParameterError
from .claims import _finding1, _finding2, _finding3, _finding4, _finding5, _finding6
from .figures import FIGURES, StudyFigure
from .guidelines import (
    CONSECUTIVE_GAP,
    NEAR_OPTIMAL,
    SUFFICIENT_RANGE,
    _guideline1,
    _guideline2,
    _guideline3,
)
from .maprows import (
    JUMP_FACTOR,
    RowMinimum,
    branch_jumps,
    branch_note,
    curvature,
    gait_jump,
    matrix,
    monotonicity,
    row_minimum,
)
from .parameters import check_fixed
from .verdicts import (
    REL_TOL,
    VERDICTS,
    Check,
    FindingResult,
    combine,
    fraction_verdict,
    results_to_dataset,
)

__all__ = [
    "CONSECUTIVE_GAP",
    "DEFAULT_COUNT",
    "FINDINGS",
    "JUMP_FACTOR",
    "NEAR_OPTIMAL",
    "REL_TOL",
    "SUFFICIENT_RANGE",
    "VERDICTS",
    "Check",
    "Finding",
    "FindingResult",
    "RowMinimum",
    "branch_jumps",
    "branch_note",
    "check_findings",
    "combine",
    "curvature",
    "evaluate",
    "LOSSES",
    "SHAPE_AND_TARGET",
    "figure_store",
    "fraction_verdict",
    "held_fixed",
    "overridden",
    "with_fixed",
    "gait_jump",
    "matrix",
    "monotonicity",
    "needed_figures",
    "results_to_dataset",
    "row_minimum",
    "run_figure",
]

DEFAULT_COUNT = 21
SHAPE_AND_TARGET = ("r", "p", "j", "apex_height", "froude", "pitch_rate")
LOSSES = ("leg_damping", "coulomb", "ground_stiffness", "ground_time_constant")


@dataclass(frozen=True)
class Finding:
    """A finding or guideline of the paper's section 7: its words, the figures it rests on and
    the check that reads them."""

    key: str
    text: str  # the paper's words
    figures: tuple[int, ...]
    check: Callable[[Mapping[int, object]], tuple[Check, ...]]

    def evaluate(self, maps: Mapping[int, object]) -> FindingResult:
        checks = tuple(self.check(maps))
        verdict = combine(checks)
        core = [c for c in checks if c.core]
        shows = "; ".join(c.shows for c in core)
        evidence = {
            "verdicts": {c.claim: c.verdict for c in checks},
            **{c.claim: c.evidence for c in core},
        }
        fixed = {f"fig{n}": held_fixed(n, maps[n]) for n in self.figures if n in maps}
        return FindingResult(
            self.key, self.text, self.figures, verdict, shows, evidence, checks, fixed
        )


def held_fixed(n: int, ds) -> dict[str, float]:
    """The values the sweep of figure ``n`` held fixed, as its map records them (the figure's
    definition's where the map does not say)."""
    attrs = getattr(ds, "attrs", {})
    names = attrs.get("fixed_parameters") or list(FIGURES[n].fixed)
    return {k: float(attrs.get(k, FIGURES[n].fixed.get(k, math.nan))) for k in names}


FINDINGS: tuple[Finding, ...] = (
    Finding(
        "Finding 1",
        "There is a particular value of leg relative stiffness that is optimal "
        "in terms of locomotion cost, which lies in between the extreme values of leg "
        "relative stiffness that are found in experimental biology references.",
        (3,),
        _finding1,
    ),
    Finding(
        "Finding 2",
        "Pitching motion should be kept to a minimum, for the robot to move "
        "most efficiently all the time.",
        (3, 7, 9),
        _finding2,
    ),
    Finding(
        "Finding 3",
        "Leg stiffness should be adjusted to ground stiffness for the robot "
        "to run economically on different ground surfaces.",
        (4, 5),
        _finding3,
    ),
    Finding(
        "Guideline 1",
        "For a given robot structure, known ground surface properties and "
        "specific motion characteristics the optimal leg spring stiffness can be found "
        "from Figs. 3 and 4, in a consecutive manner.",
        (3, 4),
        _guideline1,
    ),
    Finding(
        "Finding 4",
        "There exists an optimal speed to run efficiently for a given robot "
        "configuration and ground surface properties, which is neither very slow nor "
        "fast.",
        (6,),
        _finding4,
    ),
    Finding(
        "Guideline 2",
        "The robot could be designed for a nominal forward speed with the "
        "aid of Fig. 6, and operated close to its efficient function for a sufficient "
        "range of forward speeds.",
        (6,),
        _guideline2,
    ),
    Finding(
        "Finding 5",
        "There is a particular value of the dimensionless body length that "
        "is optimal in terms of locomotion cost, which is neither very large nor small.",
        (7, 8),
        _finding5,
    ),
    Finding(
        "Finding 6",
        "There exists an optimal relative leg stiffness and dimensionless "
        "body length ratio for given motion characteristics and ground surface "
        "properties.",
        (8,),
        _finding6,
    ),
    Finding(
        "Guideline 3",
        "The optimal dimensionless body length may be determined for given "
        "motion characteristics and known ground surface properties from Fig. 8, provided "
        "that the optimal relative stiffness has been selected earlier as in Guideline 1.",
        (4, 8),
        _guideline3,
    ),
)


def needed_figures(findings=FINDINGS) -> tuple[int, ...]:
    """The figure numbers whose maps the ``findings`` need."""
    return tuple(sorted({n for f in findings for n in f.figures}))


def evaluate(maps: Mapping[int, object], findings=FINDINGS) -> tuple[FindingResult, ...]:
    """Check every finding against ``maps`` (figure number -> Dataset); a finding whose maps
    are missing comes out inconclusive."""
    return tuple(f.evaluate(maps) for f in findings)


# --- running the sweeps -----------------------------------------------------------------------


def with_fixed(fig: StudyFigure, overrides: Mapping[str, float] | None) -> StudyFigure:
    """The figure holding ``overrides`` fixed instead of its own values; a parameter the figure
    varies keeps its axis (the override does not apply there)."""
    varied = set(fig.grid())
    own = {k: float(v) for k, v in (overrides or {}).items() if k not in varied}
    return replace(fig, fixed={**fig.fixed, **own}) if own else fig


def overridden(fig: StudyFigure) -> dict[str, float]:
    """The fixed values of ``fig`` that differ from its definition's in :data:`FIGURES`."""
    base = FIGURES[fig.number].fixed if fig.number in FIGURES else {}
    return {k: v for k, v in fig.fixed.items() if base.get(k) != v}


def figure_store(fig: StudyFigure, count: int | None, store_dir) -> Path:
    """Where ``quadbound study figN [--count N] --out DIR`` keeps its sweep; a figure with other
    fixed values than its definition's (``quadbound study findings --leg-damping ...``) keeps
    its own, named by them (fig3-21-leg_damping0.2.zarr)."""
    suffix = "" if count is None else f"-{count}"
    suffix += "".join(f"-{k}{v:g}" for k, v in overridden(fig).items())
    return Path(store_dir) / f"{fig.name}{suffix}.zarr"


def run_figure(fig: StudyFigure, count: int | None = None, store_dir=None, **run_options):
    """Sweep one study figure (a :class:`~._engine.SweepOutcome`); with ``store_dir`` into its
    resumable store there (shared with ``quadbound study figN``), else in memory. ``run_options``
    go to :func:`quadbound.study.run` (evaluator, workers, scheduler, chunk_size, progress)."""
    from ._engine import run

    grid = fig.grid(count)  # (checks count before anything is created)
    store = None
    if store_dir is not None:
        Path(store_dir).mkdir(parents=True, exist_ok=True)
        store = figure_store(fig, count, store_dir)
    return run(grid, fig.fixed, store=store, **run_options)


def check_findings(
    count: int | None = DEFAULT_COUNT,
    workers: int | None = None,
    store_dir=None,
    *,
    findings=FINDINGS,
    fixed: Mapping[str, float] | None = None,
    on_sweep: Callable | None = None,
    **run_options,
) -> tuple[FindingResult, ...]:
    """Sweep the figures the findings rest on (``count`` points along each axis; None: the
    definitions' grids) and check every finding. ``fixed`` replaces values the figures hold
    fixed (each figure's own otherwise; a figure that varies one keeps its axis). With
    ``store_dir`` the sweeps go into (and resume from) the same Zarr stores as ``quadbound
    study figN``. ``on_sweep(fig, store, outcome, seconds)`` is called after each sweep (the
    CLI prints a line)."""
    import time

    if count is not None and (isinstance(count, bool) or not isinstance(count, int) or count < 3):
        raise ParameterError(f"count = {count!r} is invalid: it must be an integer >= 3")
    overrides = check_fixed(fixed)
    maps = {}
    for n in needed_figures(findings):
        fig = with_fixed(FIGURES[n], overrides)
        t0 = time.perf_counter()
        outcome = run_figure(fig, count, store_dir, workers=workers, **run_options)
        maps[n] = outcome.dataset
        if on_sweep is not None:
            store = None if store_dir is None else figure_store(fig, count, store_dir)
            on_sweep(fig, store, outcome, time.perf_counter() - t0)
    return evaluate(maps, findings)
