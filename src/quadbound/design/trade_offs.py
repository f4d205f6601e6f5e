"""Beyond the weighted sum: the Pareto front of payload against cost (and speed), and the
optimum's sensitivity to the weights and to the body density."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from ..drive import DriveLimits, DrivePairs, ScalingFactors
from .checks import COSTS, MachineChecks, reflected_inertia
from .drives import _Demand, _Drives, _evaluate_drives
from .index import pareto_mask, performance_index, reaching

WEIGHT_STEPS = 11
MAX_REJECTED = 20  # shapes an optimum of the trade-offs may reject (search.MAX_ACTIVE_TRIES)


def _optimum(pi: np.ndarray) -> int | None:
    return None if not np.isfinite(pi).any() else int(np.nanargmax(pi))


def _pareto(shapes: xr.Dataset, cost_name: str, with_speed: bool) -> xr.Dataset:
    payload = shapes.payload.values.reshape(-1)
    cost = shapes[cost_name].values.reshape(-1)
    speed = shapes.speed.values.reshape(-1)
    columns = [payload, -cost] + ([speed] if with_speed else [])
    on = np.flatnonzero(pareto_mask(np.stack(columns, axis=1)))
    on = on[np.argsort(cost[on])]
    dims = shapes.status.dims
    data = {
        "payload": payload[on],
        **{name: shapes[name].values.reshape(-1)[on] for name in COSTS.values()},
        "speed": speed[on],
        "performance_index": shapes.performance_index.values.reshape(-1)[on],
        "drive": shapes.drive.values.reshape(-1)[on],
    }
    for d, idx in zip(dims, np.unravel_index(on, shapes.status.shape), strict=True):
        data[d] = shapes[d].values[idx]
    return xr.Dataset(
        {k: ("front", v) for k, v in data.items()},
        attrs={
            "objectives": f"payload max, {cost_name} min" + (", speed max" if with_speed else "")
        },
    )


@dataclass(frozen=True)
class Ranking:
    """What a design's optima are ranked and re-sized with: the shapes' flat inputs and both
    cost measures, the representative drives with their class sizes and the shapes' demand, the
    sizing inputs (target mass kg, factors, limits, g, checks), the cost measure and weights."""

    flat: dict
    costs: dict
    cost: str
    weights: tuple[float, float]
    demand: _Demand
    reps: DrivePairs
    sizes: np.ndarray
    target: float
    factors: ScalingFactors
    limits: DriveLimits
    g: float
    checks: MachineChecks

    def drives_at(self, rho: float, *, exhaustive: bool = True) -> _Drives:
        """The representative drives sized at every shape for body density ``rho``."""
        sizing = (self.target, self.factors, self.limits, rho, self.g, self.checks)
        return _evaluate_drives(self.demand, self.reps, self.sizes, *sizing, exhaustive=exhaustive)

    def resize(self, drives: _Drives, k, rho: float) -> np.ndarray:
        """The drives of shapes ``k`` (an index or an index array) sized again (their demand
        as it is now), written into ``drives`` in place; returns their evaluation counts per
        reason."""
        return drives.put(k, self.sized(k, rho))

    def sized(self, k, rho: float) -> _Drives:
        """The drives of shapes ``k`` sized on their demand as it is now (rows in k's order),
        for _Drives.put (here or in the parent of a forked process that sized them)."""
        k = np.atleast_1d(np.asarray(k, dtype=np.int64))
        sizing = (self.target, self.factors, self.limits, rho, self.g, self.checks)
        return _evaluate_drives(self.demand.rows(k), self.reps, self.sizes, *sizing)

    def template_torques(self, k: int, drive: int, rho: float) -> tuple[float, float]:
        """(peak, rms) of the template's stride demand at shape ``k`` with drive class
        ``drive`` (its rotor reflected), per physical hip, m g l0."""
        reps = self.reps
        c = reflected_inertia(
            reps.rotor_inertia_kg_m2[drive : drive + 1],
            reps.reduction[drive : drive + 1],
            self.target,
            rho,
            self.checks,
        )
        return self.demand.template_torques(k, c, self.checks)

    def index(self, drives: _Drives, cost: str | None = None, weights=None) -> np.ndarray:
        """Eq. (56) at every shape with its best drive, over the shapes whose robot reaches the
        target mass when any does (a design is for its target mass; NaN elsewhere and where no
        drive is feasible)."""
        cost_values = self.costs[self.cost if cost is None else cost]
        payload = np.where(reaching(drives.robot_mass, self.target), drives.payload, np.nan)
        return performance_index(cost_values, payload, weights or self.weights)

    def optimum_row(self, pi: np.ndarray, drives: _Drives, accept=None) -> tuple[int | None, dict]:
        """The optimum of ``pi`` (None: no feasible shape) and its row, with both costs;
        ``accept(k)``: the design's own test of a shape (its gait runs actively), the best
        accepted shape is taken (at most MAX_REJECTED rejected, then None)."""
        k = _optimum(pi)
        if accept is not None:
            pi = pi.copy()
            for _ in range(MAX_REJECTED):
                if k is None or accept(k):
                    break
                pi[k] = np.nan
                k = _optimum(pi)
            else:
                k = None
        return k, self._row(k, pi, drives)

    def _row(self, k, pi, drives: _Drives) -> dict:
        """The optimum ``k`` of ``pi`` (None: no feasible one) with both cost measures."""
        if k is None:
            return {
                "r": math.nan,
                "p": math.nan,
                "j": math.nan,
                "froude": math.nan,
                "payload": math.nan,
                "cost_of_locomotion": math.nan,
                "specific_resistance": math.nan,
                "performance_index": math.nan,
                "motor": "",
                "reduction": math.nan,
            }
        flat, costs, b = self.flat, self.costs, int(drives.best[k])
        return {
            "r": float(flat["r"][k]),
            "p": float(flat["p"][k]),
            "j": float(flat["j"][k]),
            "froude": float(flat["froude"][k]),
            "payload": float(drives.payload[k]),
            "cost_of_locomotion": float(costs["paper"][k]),
            "specific_resistance": float(costs["specific_resistance"][k]),
            "performance_index": float(pi[k]),
            "motor": str(self.reps.motor_order_code[b]),
            "reduction": float(self.reps.reduction[b]),
        }


def _weight_sensitivity(ranking: Ranking, drives: _Drives, accept=None) -> xr.Dataset:
    """The optimum as w_e varies (w_p = total - w_e), each the best shape ``accept`` admits
    (the design's own rejections: a gait that does not run actively)."""
    total = sum(ranking.weights)
    w_e = np.linspace(0.0, total, WEIGHT_STEPS)
    rows = [
        ranking.optimum_row(ranking.index(drives, weights=(we, total - we)), drives, accept)[1]
        for we in w_e
    ]
    return _sensitivity_dataset("w_e", w_e, rows)


def _density_sensitivity(
    ranking: Ranking, densities, known: dict | None = None, accept=None
) -> xr.Dataset:
    """The optimum at each body density; ``known`` maps densities already searched (the
    design's own) to their drives; ``accept`` as for :func:`_weight_sensitivity`."""
    known = known or {}
    rows = []
    for rho in densities:
        d = known.get(rho) or ranking.drives_at(rho, exhaustive=False)
        k, row = ranking.optimum_row(ranking.index(d), d, accept)
        row["leg_length"] = math.nan if k is None else float(d.leg_length[k])
        rows.append(row)
    return _sensitivity_dataset("rho", np.asarray(densities), rows)


def _sensitivity_dataset(dim: str, values, rows: list[dict]) -> xr.Dataset:
    keys = rows[0].keys()
    return xr.Dataset(
        {k: (dim, np.asarray([r[k] for r in rows])) for k in keys},
        coords={dim: np.asarray(values, float)},
    )
