"""The explorer's live gait: a passive gait, its energetics and one sampled stride per input change.

Pure library calls, no web framework: ``solve_gait`` is what the page runs on every change, and
what the tests check against ``quadbound gait``. A change continues from the last good gait
(``guess``), so a dragged slider follows the family; when that fails the pronk-connected start
of ``quadbound gait`` is tried, and the snapshot says which start gave the gait.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import quadbound as qb
from quadbound.energetics import Losses
from quadbound.errors import ParameterError, ParameterRangeWarning
from quadbound.gait import GaitStatus
from quadbound.study.parameters import PARAMETERS

SHAPE = ("r", "p", "j")
TARGETS = ("apex_height", "froude", "pitch_rate")
LOSSES = ("leg_damping", "coulomb", "ground_stiffness", "ground_time_constant")
NAMES = SHAPE + TARGETS + LOSSES
# the explorer's first gait: the study's defaults with the design's pitch rate (a bound)
START = {**{n: PARAMETERS[n].default for n in NAMES}, "pitch_rate": 1.0}
SAMPLE_STEP = 0.01  # of the drawn stride, in sqrt(l0/g)


@dataclass(frozen=True)
class GaitSnapshot:
    """One evaluation of the page: the inputs, and the gait or the reason there is none.

    ``start``: "continued" (from the last gait), "pronk" (the cold start of ``quadbound gait``)
    or "" when nothing converged. ``fixed_point``, ``energetics`` and ``trajectory`` are None
    when the stage before failed; ``status`` / ``message`` are the first failing stage's.
    """

    params: dict
    status: str
    message: str
    start: str = ""
    fixed_point: qb.FixedPoint | None = None
    energetics: qb.Energetics | None = None
    trajectory: qb.Trajectory | None = None

    @property
    def ok(self) -> bool:
        return self.status == GaitStatus.OK

    def found(self) -> tuple[qb.FixedPoint, qb.Energetics]:
        """The gait and its energetics; a ValueError with the reason where there are none."""
        if self.fixed_point is None or self.energetics is None:
            raise ValueError(f"no gait ({self.status}): {self.message}")
        return self.fixed_point, self.energetics

    def to_dict(self) -> dict:
        fp, e = self.fixed_point, self.energetics
        return {
            "params": dict(self.params),
            "status": str(self.status),
            "message": self.message,
            "start": self.start,
            "gait": fp.to_dict() if fp is not None else None,
            "energetics": e.to_dict() if e is not None else None,
        }


def check_params(values: dict) -> dict:
    """The inputs as floats, each checked against the study's range (ParameterError names it)."""
    unknown = set(values) - set(NAMES)
    if unknown:
        raise ParameterError(f"unknown input {sorted(unknown)[0]!r}: it must be one of {NAMES}")
    return {n: PARAMETERS[n].check(values.get(n, START[n])) for n in NAMES}


def losses_of(params: dict) -> Losses:
    """The Losses of the page's checked values."""
    return Losses(*(params[n] for n in LOSSES))


def solve_gait(values: dict, guess=None) -> GaitSnapshot:
    """The passive gait for ``values`` (continuing from ``guess``), its energetics and a stride."""
    params = check_params(values)
    targets = tuple(params[n] for n in TARGETS)
    with warnings.catch_warnings():  # (outside the paper's ranges is the explorer's business)
        warnings.simplefilter("ignore", ParameterRangeWarning)
        shape = qb.Shape(*(params[n] for n in SHAPE))
        fp, start = None, ""
        if guess is not None and all(math.isfinite(g) for g in guess):
            fp, start = qb.find_gait(shape, *targets, guess=guess), "continued"
        if fp is None or not fp.ok:
            cold = qb.find_gait(shape, *targets)
            fp, start = (cold, "pronk") if cold.ok or fp is None else (fp, start)
    if not fp.ok:
        return GaitSnapshot(params, fp.status, fp.message, "", fp)
    try:
        e = qb.energetics(fp, losses_of(params))
    except qb.EnergeticsError as exc:
        return GaitSnapshot(params, str(exc.status), str(exc), start, fp)
    traj = qb.simulate(
        shape, *fp.apex_state, fp.gamma_back, fp.gamma_front, strides=1, dt=SAMPLE_STEP
    )
    if traj.status != qb.StrideStatus.OK:
        return GaitSnapshot(params, traj.status.label, traj.status.message, start, fp, e)
    return GaitSnapshot(params, str(GaitStatus.OK), GaitStatus.OK.message, start, fp, e, traj)
