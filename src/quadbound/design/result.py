"""The design search's result: its inputs, the optimum's sheet, the per-shape Dataset, the
counts, the trade-offs; design.json."""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np
import xarray as xr

from ..control import DesignControl
from ..drive import DriveLimits, DrivePairs
from ..energetics import Energetics, Losses
from ..gait import FixedPoint, GaitTargets
from ..robot import RobotDescription
from ..robot.gait import ORBIT_KEY
from ..serialize import json_safe
from .checks import CostMeasure, MachineChecks
from .details import OptimumDetails
from .on_machine import orbit_record
from .reasons import FEASIBLE, REASONS
from .sheet import DesignSheet


@dataclass(frozen=True)
class DesignInputs:
    target_mass: float
    gait: GaitTargets
    losses: Losses
    weights: tuple[float, float]
    grid: dict[str, tuple[float, ...]]
    j: float
    factors: str
    limits: DriveLimits
    rho: float
    g: float
    catalogue: str
    pairs: int
    cost: CostMeasure = CostMeasure.SPECIFIC_RESISTANCE
    checks: MachineChecks = field(default_factory=MachineChecks)

    def to_dict(self) -> dict:
        return {
            "target_mass": self.target_mass,
            "apex_height": self.gait.apex_height,
            "froude": self.gait.froude,
            "pitch_rate": self.gait.pitch_rate,
            "leg_damping": self.losses.leg_damping,
            "coulomb": self.losses.coulomb,
            "ground_stiffness": self.losses.ground_stiffness,
            "ground_time_constant": self.losses.ground_time_constant,
            "w_e": self.weights[0],
            "w_p": self.weights[1],
            "grid": {k: list(v) for k, v in self.grid.items()},
            "j": self.j,
            "factors": self.factors,
            "limits": str(self.limits),
            "rho": self.rho,
            "gravity": self.g,
            "catalogue": self.catalogue,
            "pairs": self.pairs,
            "cost": str(self.cost),
            **self.checks.to_dict(),
        }


@dataclass(frozen=True)
class Screening:
    """A candidate design's machine check (quadbound.machine.loop): passed or not, why, the
    one-line summary, the check's own record (verify.json's verdict keys); ``run`` False for a
    candidate not needed (a better one passed: stopped, never started, or its result set aside
    so that the outcome does not depend on which run ended first), neither passed nor
    rejected."""

    passed: bool
    reasons: tuple[str, ...] = ()
    summary: str = ""
    record: dict = field(default_factory=dict)
    run: bool = True

    @property
    def rejected(self) -> bool:
        return self.run and not self.passed

    def to_dict(self) -> dict:
        return {
            "passed": self.passed,
            "run": self.run,
            "reasons": list(self.reasons),
            "summary": self.summary,
            **self.record,
        }


@dataclass(frozen=True, eq=False)
class Candidate:
    """One of the best designs by eq. (56) put to the machine check: its rank, its shape's flat
    index in the grid, its sheet and the robot description built from it."""

    rank: int
    index: int
    sheet: DesignSheet
    performance_index: float
    robot: RobotDescription
    orbit: dict | None = None  # its machine-model orbit (MachineGait.start_record): verify's start

    def to_dict(self) -> dict:
        s = self.sheet
        return {
            "rank": self.rank,
            "r": s.r,
            "p": s.p,
            "j": s.j,
            "motor": s.motor,
            "gearhead": s.gearhead,
            "payload": s.payload,
            "performance_index": self.performance_index,
        }


@dataclass(frozen=True, eq=False)
class Design:
    """Result of :func:`design`.

    ``shapes``: Dataset over the grid (the sweep's gait and energetics outputs, plus per shape:
    ``payload`` of its best pair (kg), ``drive`` (that pair's index into ``pairs``),
    ``feasible_pairs``, ``performance_index``, the best pair's ``leg_length``, ``robot_mass``,
    ``speed`` and ``binding``); ``optimum``: the sheet of the best (shape, pair); ``infeasible``:
    evaluations per failing reason (all shape x pair evaluations); ``pareto``: the front;
    ``weight_sensitivity`` / ``density_sensitivity``: the optimum as the weights / rho change.
    """

    inputs: DesignInputs
    shapes: xr.Dataset
    pairs: DrivePairs
    optimum: DesignSheet
    optimum_index: dict[str, int]
    counts: dict[str, int]
    pareto: xr.Dataset
    weight_sensitivity: xr.Dataset
    density_sensitivity: xr.Dataset
    timings: dict[str, float] = field(default_factory=dict)
    fixed_point: FixedPoint | None = None  # the optimum's passive gait
    energetics: Energetics | None = None  # and its energetics
    cost_optima: dict[str, dict] = field(default_factory=dict)  # the optimum per cost measure
    details: OptimumDetails | None = None  # what the report shows of the optimum
    robot: RobotDescription | None = None  # the optimum as built (robot.xml, verify read it)
    screening: tuple = ()  # (Candidate, Screening) pairs of the machine check, best first
    control: DesignControl | None = None  # the stride controller of the optimum's gait
    # the shapes evaluated on the machine model (design/on_machine.py), by flat index: every
    # shape's screen, replaced by its full evaluation where it was evaluated in full (the
    # last of each: a shape whose best drive changed is evaluated again)
    machine: dict = field(default_factory=dict)

    @property
    def machine_orbit_start(self) -> dict | None:
        """The optimum's machine-model orbit as a start for verify's (design.json's
        machine_orbit_start; on_machine.orbit_record), None where it was not evaluated."""
        status = self.shapes.status
        at = tuple(self.optimum_index[d] for d in status.dims)
        return orbit_record(self.machine.get(int(np.ravel_multi_index(at, status.shape))))

    @property
    def verified(self) -> bool | None:
        """Whether a screened design passed its machine check (None: not screened)."""
        if not self.screening:
            return None
        return any(r.passed for _, r in self.screening)

    @property
    def grid_edges(self) -> dict[str, float]:
        """The varied parameters whose optimum value is the first or last of the grid (a larger
        grid may hold a better design there)."""
        return {
            dim: float(self.shapes[dim].values[i])
            for dim, i in self.optimum_index.items()
            if dim in self.shapes.dims
            and self.shapes.sizes[dim] > 1
            and i in (0, self.shapes.sizes[dim] - 1)
        }

    @property
    def outside_paper_range(self) -> dict[str, tuple[float, float]]:
        """Shape parameters whose grid reaches outside the paper's ranges of eq. (33)."""
        from ..model.params import PAPER_RANGES

        out = {}
        for name, values in self.inputs.grid.items():
            if name in PAPER_RANGES:
                low, high = PAPER_RANGES[name]
                if min(values) < low or max(values) > high:
                    out[name] = (float(low), float(high))
        return out

    @property
    def infeasible(self) -> dict[str, int]:
        return {k: v for k, v in self.counts.items() if k != REASONS[FEASIBLE]}

    def to_xarray(self) -> xr.Dataset:
        ds = self.shapes.copy()
        ds.attrs.update({f"design_{k}": _attr(v) for k, v in self.inputs.to_dict().items()})
        return ds

    def to_dict(self) -> dict:
        """design.json: the optimum's sheet (SI) with the inputs and the summaries."""
        sheet = self.optimum.to_dict()
        return {
            **sheet,
            "inputs": self.inputs.to_dict(),
            "evaluations": int(sum(self.counts.values())),
            "feasible_evaluations": int(self.counts[REASONS[FEASIBLE]]),
            "infeasible": self.infeasible,
            "optimum_index": self.optimum_index,
            "grid_edges": self.grid_edges,
            "outside_paper_range": self.outside_paper_range,
            "cost_optima": self.cost_optima,
            "pareto": _records(self.pareto),
            "weight_sensitivity": _records(self.weight_sensitivity),
            "density_sensitivity": _records(self.density_sensitivity),
            "control": None if self.control is None else self.control.to_dict(),
            "robot": None if self.robot is None else self.robot.to_dict(),
            "machine_check": [{**c.to_dict(), **r.to_dict()} for c, r in self.screening],
            # the full evaluations; the screen's per-shape demand is evaluations.zarr's
            # (machine_*_ratio), its totals here
            "machine_model": [e.to_dict() for e in self.machine.values() if not e.screened],
            "machine_screen": self.machine_screen,
            ORBIT_KEY: self.machine_orbit_start,
            "verified": self.verified,
        }

    @property
    def machine_screen(self) -> dict | None:
        """The screen of every shape on the machine model (design/on_machine.py) in totals:
        shapes screened and not evaluated in full, those with an orbit, strides, CPU seconds;
        None without a screen."""
        screened = [e for e in self.machine.values() if e.screened]
        if not screened:
            return None
        return {
            "shapes": len(screened),
            "orbits": sum(e.ok for e in screened),
            "strides": sum(e.strides for e in screened),
            "seconds": sum(e.seconds for e in screened),
        }

    def to_json(self, **extra) -> str:
        """design.json: :meth:`to_dict` (and ``extra`` keys) as strict JSON (NaN -> null)."""
        return json.dumps(json_safe({**self.to_dict(), **extra}), indent=1, allow_nan=False)


def _attr(v):
    return str(v) if isinstance(v, dict) else v


def _records(ds: xr.Dataset) -> list[dict]:
    dim = next(iter(ds.dims))
    cols = {k: ds[k].values.tolist() for k in ds.variables}
    return [{k: cols[k][i] for k in cols} for i in range(ds.sizes[dim])]
