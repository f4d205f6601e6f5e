"""The performance index of eq. (56) and the Pareto front, on plain arrays.

P.I. = w_e min(e*) / e* + w_p m_p / max(m_p)  (eq. 56, maximised: docs/errata.md#E8)

The minimum and maximum run over the feasible evaluations only; infeasible ones (NaN cost or
payload) get a NaN index. Both terms lie in [0, 1] when every feasible payload is >= 0.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError


def check_weights(weights) -> tuple[float, float]:
    """``(w_e, w_p)`` as floats: finite, >= 0 and not both zero."""
    try:
        w_e, w_p = (float(w) for w in weights)
    except (TypeError, ValueError):
        raise ParameterError(
            f"weights = {weights!r} is invalid: it must be a pair (w_e, w_p)"
        ) from None
    for name, w in (("w_e", w_e), ("w_p", w_p)):
        if not (np.isfinite(w) and w >= 0):
            raise ParameterError(f"weight {name} = {w!r} is invalid: it must be finite and >= 0")
    if w_e + w_p <= 0:
        raise ParameterError(f"weights = ({w_e!r}, {w_p!r}) are invalid: at least one must be > 0")
    return w_e, w_p


MASS_TOLERANCE = 1e-3  # relative: a robot mass within 0.1 % of the target reaches it


def reaching(robot_mass, target: float) -> np.ndarray:
    """The shapes whose robot (with its best drive) reaches the target mass; all of them when
    none does (the design then says by how much the best one misses)."""
    mass = np.asarray(robot_mass, float)
    with np.errstate(invalid="ignore"):
        ok = np.abs(mass / target - 1.0) <= MASS_TOLERANCE
    return ok if ok.any() else np.isfinite(mass)


def performance_index(cost, payload, weights=(0.5, 0.5)) -> np.ndarray:
    """Eq. (56) for every (broadcast) evaluation; NaN where cost or payload is NaN."""
    w_e, w_p = check_weights(weights)
    cost, payload = np.broadcast_arrays(np.asarray(cost, float), np.asarray(payload, float))
    ok = np.isfinite(cost) & np.isfinite(payload) & (cost > 0)
    out = np.full(cost.shape, np.nan)
    if ok.any():
        best_cost, best_payload = cost[ok].min(), payload[ok].max()
        relative_payload = payload[ok] / best_payload if best_payload > 0 else 0.0
        out[ok] = w_e * best_cost / cost[ok] + w_p * relative_payload
    return out


def pareto_mask(objectives: np.ndarray) -> np.ndarray:
    """Non-dominated rows of ``objectives`` (n, k), every column to be maximised; NaN rows are
    never on the front. A row is dominated when another is >= in every column and > in one."""
    x = np.asarray(objectives, float)
    ok = np.all(np.isfinite(x), axis=1)
    front = np.zeros(len(x), dtype=bool)
    idx = np.flatnonzero(ok)
    y = x[idx]
    for n, row in enumerate(y):
        geq = np.all(y >= row, axis=1)
        gt = np.any(y > row, axis=1)
        front[idx[n]] = not np.any(geq & gt)
    return front
