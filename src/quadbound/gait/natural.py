"""Natural-parameter continuation of a gait family (the former API; ``family.trace_family``
follows families by arclength, through folds)."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..errors import ParameterError
from ..model import dynamics as dyn
from ..model.params import Shape
from . import _kernel as k
from .fixedpoint import (
    SHAPE_PARAMETERS,
    TARGET_PARAMETERS,
    TOLERANCE,
    FixedPoint,
    GaitTargets,
    _residual_and_jacobian,
    _strides,
    newton,
)
from .status import phase_string


@dataclass
class _Path:
    values: np.ndarray
    reached: float
    u: np.ndarray
    history: list
    reason: str
    solutions: list  # (value, u) of every converged point


def _continuation(problem, values, u_start, tol, *, max_halvings=6):
    """Natural-parameter continuation of u through ``values`` with a secant predictor.

    ``problem(value) -> (par, targets)``. Steps that fail are halved up to ``max_halvings``
    times; the path stops there, with the reason (loss of convergence or a fold: the residual
    Jacobian's determinant changing sign along the path).
    """
    solutions = [(float(values[0]), np.asarray(u_start, float))]
    history: list = []
    det_last = None
    for target in values[1:]:
        lam, u = solutions[-1]
        step = target - lam
        if step == 0.0:
            continue
        halvings = 0
        while True:
            trial_value = lam + step
            if len(solutions) > 1:
                (l0, u0), (l1, u1) = solutions[-2], solutions[-1]
                guess = u1 + (u1 - u0) * (trial_value - l1) / (l1 - l0)
            else:
                guess = u
            par, targets = problem(trial_value)
            u_new, ok, history, reason = newton(par, targets, guess, tol=tol)
            if ok:
                _, jac = _residual_and_jacobian(par, targets, u_new)
                det = float(np.linalg.det(jac)) if jac is not None else math.nan
                if det_last is not None and det * det_last < 0:
                    return _Path(
                        values, lam, u, history, "a fold: the family turns back", solutions
                    )
                det_last = det
                solutions.append((float(trial_value), u_new))
                lam, u = solutions[-1]
                if abs(trial_value - target) <= 1e-12 * max(1.0, abs(target)):
                    break
                step = target - lam
                continue
            halvings += 1
            if halvings > max_halvings:
                why = reason or "no convergence"
                return _Path(values, lam, u, history, f"loss of convergence ({why})", solutions)
            step *= 0.5
    lam, u = solutions[-1]
    return _Path(values, lam, u, history, "", solutions)


@dataclass(frozen=True)
class GaitFamily:
    """A gait family followed in one parameter: the values reached and the solution at each."""

    parameter: str
    values: np.ndarray
    unknowns: np.ndarray
    stride_time: np.ndarray
    phases: tuple[str, ...]
    end: str
    end_value: float

    def to_xarray(self):
        import xarray as xr

        return xr.Dataset(
            {
                "theta_apex": (self.parameter, self.unknowns[:, 0]),
                "gamma_back": (self.parameter, self.unknowns[:, 1]),
                "gamma_front": (self.parameter, self.unknowns[:, 2]),
                "stride_time": (self.parameter, self.stride_time),
                "phases": (self.parameter, list(self.phases)),
            },
            coords={self.parameter: self.values},
            attrs={"end": self.end, "end_value": self.end_value},
        )


def continue_gait(start: FixedPoint, parameter: str, values) -> GaitFamily:
    """Follow the family of ``start`` through ``values`` of one target or shape parameter.

    Natural-parameter continuation with a secant predictor and step halving. The family ends at
    a fold (the residual Jacobian turns singular and changes sign), a loss of convergence, or a
    gait change (another phase sequence); ``end`` says which, ``end_value`` where.
    """
    if not start.ok:
        raise ParameterError(f"start = {start.status!r} is invalid: it must be a converged gait")
    names = SHAPE_PARAMETERS + TARGET_PARAMETERS
    if parameter not in names:
        raise ParameterError(f"parameter = {parameter!r} is invalid: it must be one of {names}")
    values = np.asarray(values, float)
    if values.ndim != 1 or len(values) < 2 or not np.all(np.isfinite(values)):
        raise ParameterError("values are invalid: they must be at least 2 finite numbers")
    base = {**start.shape.to_dict(), **asdict(start.targets)}

    def problem(v):
        q = {**base, parameter: v}
        shape = Shape(r=q["r"], p=q["p"], j=q["j"])
        par = dyn.pack_parameters(shape.r, shape.p, shape.j)
        return par, GaitTargets(q["apex_height"], q["froude"], q["pitch_rate"])

    grid = np.concatenate([[base[parameter]], values])
    path = _continuation(problem, grid, start.unknowns, TOLERANCE)
    end, end_value = path.reason or "the last value was reached", path.reached
    reached, unknowns, phases, times = [], [], [], []
    for value, u in path.solutions:
        par, targets = problem(value)
        _, info, _, _, ph, nph = _strides(par, targets, u)
        phase = phase_string(ph[0], nph[0])
        if phase != start.phases:
            end, end_value = f"gait change: {start.phases} -> {phase}", value
            break
        if np.any(np.abs(values - value) <= 1e-12 * max(1.0, abs(value))):  # not a sub-step
            reached.append(value)
            unknowns.append(u)
            phases.append(phase)
            times.append(info[0, k.I_TIME])
    return GaitFamily(
        parameter=parameter,
        values=np.array(reached),
        unknowns=np.array(unknowns).reshape(-1, 3),
        stride_time=np.array(times),
        phases=tuple(phases),
        end=end,
        end_value=float(end_value),
    )
