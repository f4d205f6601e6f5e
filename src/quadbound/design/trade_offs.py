"""Beyond the weighted sum: the Pareto front of payload against cost (and speed), and the
optimum's sensitivity to the weights and to the body density."""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from .checks import COSTS
from .drives import _evaluate_drives
from .index import pareto_mask, performance_index

WEIGHT_STEPS = 11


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


def _weight_sensitivity(costs, cost_name, payload, weights, flat, reps, best) -> xr.Dataset:
    cost = costs[cost_name]
    total = sum(weights)
    w_e = np.linspace(0.0, total, WEIGHT_STEPS)
    rows = []
    for we in w_e:
        pi = performance_index(
            np.where(np.isfinite(payload), cost, np.nan), payload, (we, total - we)
        )
        k = _optimum(pi)
        rows.append(_row(k, pi, costs, payload, flat, reps, best))
    return _sensitivity_dataset("w_e", w_e, rows)


def _density_sensitivity(
    demand,
    costs,
    cost_name,
    reps,
    sizes,
    target,
    f,
    limits,
    densities,
    g,
    weights,
    flat,
    checks,
    known: dict | None = None,
) -> xr.Dataset:
    """The optimum at each body density; ``known`` maps densities already searched (the
    design's own) to their drives."""
    cost, known = costs[cost_name], known or {}
    rows = []
    for rho in densities:
        d = known.get(rho) or _evaluate_drives(
            demand, reps, sizes, target, f, limits, rho, g, checks, exhaustive=False
        )
        pi = performance_index(np.where(np.isfinite(d.payload), cost, np.nan), d.payload, weights)
        k = _optimum(pi)
        row = _row(k, pi, costs, d.payload, flat, reps, d.best)
        row["leg_length"] = math.nan if k is None else float(d.leg_length[k])
        rows.append(row)
    return _sensitivity_dataset("rho", np.asarray(densities), rows)


def _row(k, pi, costs, payload, flat, reps, best) -> dict:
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
    b = int(best[k])
    return {
        "r": float(flat["r"][k]),
        "p": float(flat["p"][k]),
        "j": float(flat["j"][k]),
        "froude": float(flat["froude"][k]),
        "payload": float(payload[k]),
        "cost_of_locomotion": float(costs["paper"][k]),
        "specific_resistance": float(costs["specific_resistance"][k]),
        "performance_index": float(pi[k]),
        "motor": str(reps.motor_order_code[b]),
        "reduction": float(reps.reduction[b]),
    }


def _sensitivity_dataset(dim: str, values, rows: list[dict]) -> xr.Dataset:
    keys = rows[0].keys()
    return xr.Dataset(
        {k: (dim, np.asarray([r[k] for r in rows])) for k in keys},
        coords={dim: np.asarray(values, float)},
    )
