"""Gait families as curves: pseudo-arclength continuation, folds, bifurcations, branch switching.

``trace_family`` follows the family of a gait in one parameter (a shape parameter r, p, j or a
target y*, Fr, thetadot*) through both directions of an interval with the compiled marcher
(``_arclength.march``), then labels the curve: the Floquet multipliers of the 4x4 apex map at
every point (one batched call of ``fixedpoint.stability_rows``), the gait type and the crossed
legs (a touchdown angle < 0: a label, the family goes on through gamma = 0), and its events,
each located along the arc by a bracketed secant on a test function with the corrector at
every trial point:

- ``fold``: the tangent's parameter component changes sign (the family turns back);
- ``branch_point``: det([dR/dx; t]) changes sign (two families cross; ``switch_branch``);
- ``multiplier_plus_one``: a multiplier other than the energy one crosses +1
  (test function prod(1 - mu) over the three others);
- ``period_doubling``: a multiplier crosses -1 (prod(1 + mu));
- ``crossed_leg``: a touchdown angle passes through 0.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..errors import NoSolution, ParameterError
from ..model import dynamics as dyn
from ..model.params import Shape
from ..numerics import illinois_step
from ..status import message as status_message
from . import _arclength as arc
from . import _kernel as k
from .fixedpoint import (
    TOLERANCE,
    FixedPoint,
    GaitTargets,
    Spectra,
    classify,
    complex_pairs,
    find_gait,
    polished_flags,
    stability_rows,
)
from .status import phase_string
from .stride import ATOL, RTOL, map_apex

PARAMETERS = arc.PARAMETERS
EVENT_KINDS = (
    "fold",
    "branch_point",
    "multiplier_plus_one",
    "period_doubling",
    "crossed_leg",
)
LOCATE_ITERATIONS = 60
MAX_POINTS = 400


@dataclass(frozen=True)
class FamilyEvent:
    """A located event of a family: its kind, parameter value, unknowns and arclength."""

    kind: str
    value: float
    unknowns: tuple[float, float, float]
    arclength: float
    detail: str = ""

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class GaitCurve:
    """A gait family traced as a curve in (parameter, theta*, gamma_b, gamma_f).

    Per point (ordered by ``arclength``): ``values`` of the parameter, ``unknowns`` (n, 3) in
    rad, ``tangent`` (n, 4), ``stride_time``, ``phases``, ``gait`` type, ``crossed`` (n, 2)
    legs (back, front) landing behind their hips, ``multipliers`` (n, 4) of the apex map with
    the energy one at ``energy_index``, ``stable``, and ``multipliers_polished`` (Spectra.
    polished: 1 at the polished point, 0 where the polish fell back to the curve's own point,
    NaN without multipliers). ``events`` are located folds, branch
    points, multiplier crossings and leg crossings; ``end`` the family-stage status codes of
    the two ends (backward, forward; 0: the range's end), ``end_message`` their meanings.
    """

    parameter: str
    shape: Shape
    targets: GaitTargets
    values: np.ndarray
    arclength: np.ndarray
    unknowns: np.ndarray
    tangent: np.ndarray
    stride_time: np.ndarray
    phases: tuple[str, ...]
    gait: tuple[str, ...]
    crossed: np.ndarray
    multipliers: np.ndarray
    energy_index: np.ndarray
    stable: np.ndarray
    multipliers_polished: np.ndarray
    events: tuple[FamilyEvent, ...]
    end: tuple[int, int]
    end_message: tuple[str, str]

    def __len__(self) -> int:
        return len(self.values)

    def events_of(self, kind: str) -> list[FamilyEvent]:
        return [e for e in self.events if e.kind == kind]

    def to_xarray(self):
        import xarray as xr

        point = ("point",)
        data = {
            self.parameter: (point, self.values),
            "arclength": (point, self.arclength),
            "theta_apex": (point, self.unknowns[:, 0]),
            "gamma_back": (point, self.unknowns[:, 1]),
            "gamma_front": (point, self.unknowns[:, 2]),
            "stride_time": (point, self.stride_time),
            "phases": (point, np.array(self.phases, dtype=str)),
            "gait": (point, np.array(self.gait, dtype=str)),
            "crossed_back": (point, self.crossed[:, 0]),
            "crossed_front": (point, self.crossed[:, 1]),
            "multiplier_real": (("point", "mode"), self.multipliers.real),
            "multiplier_imag": (("point", "mode"), self.multipliers.imag),
            "energy_index": (point, self.energy_index),
            "stable": (point, self.stable),
            "multipliers_polished": (point, self.multipliers_polished),
        }
        ev = ("event",)
        events = {
            "event_kind": (ev, np.array([e.kind for e in self.events], dtype=str)),
            "event_value": (ev, np.array([e.value for e in self.events], float)),
            "event_arclength": (ev, np.array([e.arclength for e in self.events], float)),
            "event_unknowns": (
                ("event", "unknown"),
                np.array([e.unknowns for e in self.events], float).reshape(-1, 3),
            ),
        }
        attrs = {
            **self.shape.to_dict(),
            **asdict(self.targets),
            "parameter": self.parameter,
            "end_backward": self.end[0],
            "end_forward": self.end[1],
            "end_backward_message": self.end_message[0],
            "end_forward_message": self.end_message[1],
        }
        return xr.Dataset(
            {**data, **events},
            coords={"point": np.arange(len(self)), "mode": np.arange(4)},
            attrs=attrs,
        )

    def to_dict(self) -> dict:
        return {
            "parameter": self.parameter,
            "shape": self.shape.to_dict(),
            "targets": asdict(self.targets),
            "values": self.values.tolist(),
            "arclength": self.arclength.tolist(),
            "unknowns": self.unknowns.tolist(),
            "stride_time": self.stride_time.tolist(),
            "phases": list(self.phases),
            "gait": list(self.gait),
            "crossed": self.crossed.tolist(),
            "multipliers": complex_pairs(self.multipliers),
            "energy_index": self.energy_index.tolist(),
            "stable": self.stable.tolist(),
            "multipliers_polished": polished_flags(self.multipliers_polished),
            "events": [e.to_dict() for e in self.events],
            "end": list(self.end),
            "end_message": list(self.end_message),
        }


# --- the problem: base parameters, the varied one, rows for batched calls ----------------------


@dataclass(frozen=True)
class _Problem:
    par: np.ndarray
    targets: np.ndarray
    which: int

    def rows(self, x: np.ndarray):
        """Packed parameters (n, N_PAR), apex states (n, 4) and touchdown angles at points x."""
        x = np.atleast_2d(x)
        par = np.repeat(self.par[None], len(x), axis=0)
        tg = np.repeat(self.targets[None], len(x), axis=0)
        if self.which < arc.N_SHAPE:
            par[:, self.which] = x[:, 3]
        else:
            tg[:, self.which - arc.N_SHAPE] = x[:, 3]
        apex = np.column_stack([tg[:, 0], x[:, 0], tg[:, 1], tg[:, 2]])
        return par, apex, np.ascontiguousarray(x[:, 1:3])

    def correct(self, x_pred, t, jac=None):
        """The corrected point, its tangent and det([dR/dx; t]), or None. With ``jac`` (the
        extended Jacobian of a nearby point) chord steps (``_arclength.correct_chord``)."""
        x, t_new = np.empty(4), np.empty(4)
        args = (self.par, self.targets, self.which, x_pred, t, TOLERANCE, x, t_new)
        if jac is None:
            outcome, _, det = arc.correct(*args)
        else:
            outcome, _, det = arc.correct_chord(*args, jac.copy())
        return (x, t_new, det) if outcome == arc.CONVERGED else None

    def jacobian(self, x):
        r, jac = np.empty(3), np.empty((3, 4))
        ok = arc.extended(self.par, self.targets, self.which, x, r, jac)
        return jac if ok else None


def end_message(end: int) -> str:
    """What ended one side of a family's continuation (an end code of _arclength)."""
    return "the range's end was reached" if end == arc.RANGE_END else status_message(end)


def _problem(shape: Shape, targets: GaitTargets, parameter: str) -> _Problem:
    if parameter not in PARAMETERS:
        raise ParameterError(
            f"parameter = {parameter!r} is invalid: it must be one of {PARAMETERS}"
        )
    par = dyn.pack_parameters(shape.r, shape.p, shape.j)
    tg = np.array([targets.apex_height, targets.froude, targets.pitch_rate])
    return _Problem(par, tg, PARAMETERS.index(parameter))


def _start_value(shape: Shape, targets: GaitTargets, parameter: str) -> float:
    return float({**shape.to_dict(), **asdict(targets)}[parameter])


# --- tracing ------------------------------------------------------------------------------------


def _march(problem: _Problem, x0, direction, lo, hi, ds, max_points):
    t0 = np.empty(4)
    if not arc.initial_tangent(problem.par, problem.targets, problem.which, x0, direction, t0):
        return arc.START_FAILS, np.empty((0, 4)), np.empty((0, 4)), np.empty(0)
    xs, ts, dets = np.empty((max_points, 4)), np.empty((max_points, 4)), np.empty(max_points)
    outcome, n = arc.march(
        problem.par,
        problem.targets,
        problem.which,
        x0,
        t0,
        ds,
        1e-5 * ds,
        8 * ds,
        lo,
        hi,
        TOLERANCE,
        xs,
        ts,
        dets,
    )
    return outcome, xs[:n], ts[:n], dets[:n]


def trace_family(
    start: FixedPoint,
    parameter: str,
    lo: float,
    hi: float,
    *,
    step: float | None = None,
    max_points: int = MAX_POINTS,
    events: bool = True,
) -> GaitCurve:
    """The family of the gait ``start`` in ``parameter`` over [lo, hi], traced both ways.

    Pseudo-arclength continuation (the family turns at folds); the curve runs from its
    backward end to its forward end. ``step`` is the initial arclength step (default 1/50 of
    the interval, at most 0.05); ``max_points`` bounds each direction.
    """
    if not isinstance(start, FixedPoint) or not start.ok:
        raise ParameterError("start is invalid: it must be a converged gait (a FixedPoint)")
    problem = _problem(start.shape, start.targets, parameter)
    value = _start_value(start.shape, start.targets, parameter)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ParameterError(f"range = {lo}:{hi} is invalid: it must be finite with lo < hi")
    if not lo <= value <= hi:
        raise ParameterError(
            f"{parameter} = {value} (the start's) is invalid: it must lie in {lo}:{hi}"
        )
    if max_points < 2:
        raise ParameterError(f"max_points = {max_points} is invalid: it must be >= 2")
    ds = step if step is not None else min(0.05, (hi - lo) / 50)
    x0 = np.array([*start.unknowns, value])
    xs, ts, dets, ends = both_ways(problem, x0, lo, hi, ds, max_points)
    return _curve(problem, start, parameter, xs, ts, dets, ends, events)


def both_ways(problem: _Problem, x0, lo, hi, ds, max_points):
    """The family through x0 marched backward and forward, joined into one curve from its
    backward end: points, tangents, det([dR/dx; t]) and the two ends' outcomes."""
    back = _march(problem, x0, -1.0, lo, hi, ds, max_points)
    fore = _march(problem, x0, 1.0, lo, hi, ds, max_points)
    xs = np.concatenate([back[1][::-1], fore[1][1:]])
    ts = np.concatenate([-back[2][::-1], fore[2][1:]])
    dets = np.concatenate([-back[3][::-1], fore[3][1:]])  # det([J; -t]) = -det([J; t])
    return xs, ts, dets, (back[0], fore[0])


def _curve(problem, start, parameter, xs, ts, dets, ends, with_events) -> GaitCurve:
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xs, axis=0), axis=1))])
    par, apex, gtd = problem.rows(xs)
    _, info, _, _, phases, nph = map_apex(par, apex, gtd, rtol=RTOL, atol=ATOL)
    phase = tuple(phase_string(phases[i], nph[i]) for i in range(len(xs)))
    spectra = stability_rows(par, apex, gtd)
    curve_events = _events(problem, xs, ts, dets, spectra, s) if with_events else ()
    return GaitCurve(
        parameter=parameter,
        shape=start.shape,
        targets=start.targets,
        values=xs[:, 3].copy(),
        arclength=s,
        unknowns=xs[:, :3].copy(),
        tangent=ts,
        stride_time=info[:, k.I_TIME].copy(),
        phases=phase,
        gait=tuple(classify(p) for p in phase),
        crossed=xs[:, 1:3] < 0,
        multipliers=spectra.values,
        energy_index=spectra.energy_index,
        stable=spectra.stable,
        multipliers_polished=spectra.polished,
        events=curve_events,
        end=(int(ends[0]), int(ends[1])),
        end_message=(end_message(ends[0]), end_message(ends[1])),
    )


# --- events -------------------------------------------------------------------------------------


def _crossing_products(spectra: Spectra):
    """prod(1 - mu) and prod(1 + mu) over the multipliers other than the energy one."""
    mult, energy = spectra.values, spectra.energy_index
    keep = np.ones(mult.shape, bool)
    ok = energy >= 0
    keep[np.flatnonzero(ok), energy[ok]] = False
    others = np.where(keep, mult, 0.0).reshape(len(mult), 4)
    minus = np.where(keep, 1 - others, 1.0).prod(axis=1).real
    plus = np.where(keep, 1 + others, 1.0).prod(axis=1).real
    minus[~ok], plus[~ok] = math.nan, math.nan
    return minus, plus


def _test_function(problem, name, x, t, det):
    """Test function ``name`` at one point (x, its tangent t, det([dR/dx; t]))."""
    if name == "fold":
        return t[3]
    if name == "branch_point":
        return det
    if name.startswith("crossed"):
        return x[1] if name == "crossed_back" else x[2]
    minus, plus = _crossing_products(stability_rows(*problem.rows(x[None])))
    return minus[0] if name == "multiplier_plus_one" else plus[0]


def _events(problem, xs, ts, dets, spectra: Spectra, s) -> tuple[FamilyEvent, ...]:
    minus, plus = _crossing_products(spectra)
    series = {
        "fold": ts[:, 3],
        "branch_point": dets,
        "multiplier_plus_one": minus,
        "period_doubling": plus,
        "crossed_back": xs[:, 1],
        "crossed_front": xs[:, 2],
    }
    found = []
    for name, f in series.items():
        for i in np.flatnonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0):
            event = _locate(problem, name, xs[i], ts[i], xs[i + 1], f[i], f[i + 1], s[i])
            if event is not None:
                found.append(event)
    return tuple(sorted(found, key=lambda e: e.arclength))


def _locate(problem, name, x0, t0, x1, f0, f1, s0):
    """The zero of test function ``name`` between points x0 and x1 by the Illinois method in the
    arclength sigma along t0 (the corrector at each trial: each is on the family)."""
    a, fa, b, fb = 0.0, f0, float(t0 @ (x1 - x0)), f1
    side = 0
    x, value = x1, math.nan
    jac0 = problem.jacobian(x0)
    for _ in range(LOCATE_ITERATIONS):
        sigma = (a * fb - b * fa) / (fb - fa) if fb != fa else 0.5 * (a + b)
        if not min(a, b) < sigma < max(a, b):
            sigma = 0.5 * (a + b)
        point = problem.correct(x0 + sigma * t0, t0, jac0)
        if point is None:
            return None
        x, t, det = point
        f = _test_function(problem, name, x, t, det)
        if not math.isfinite(f):
            return None
        previous, value = value, x[3]
        if f == 0.0 or abs(b - a) < 1e-12 or abs(value - previous) < 1e-12:
            break
        a, fa, b, fb, side = illinois_step(sigma, f, a, fa, b, fb, side)
    kind = "crossed_leg" if name.startswith("crossed") else name
    detail = name.split("_")[1] + " leg" if kind == "crossed_leg" else ""
    u = (float(x[0]), float(x[1]), float(x[2]))
    return FamilyEvent(kind, float(x[3]), u, float(s0 + np.linalg.norm(x - x0)), detail)


# --- branch switching ---------------------------------------------------------------------------


BRANCH_RANK_TOLERANCE = 1e-5  # smallest / largest singular value of a rank-deficient Jacobian


def switch_branch(
    curve: GaitCurve, event: FamilyEvent, lo: float, hi: float, *, step: float = 0.02, **kw
) -> GaitCurve:
    """The other family through a branch point of ``curve``: a step along the null vector of
    the extended Jacobian there that is not the curve's tangent, corrected, then traced.

    A branch point of the family has a rank-deficient extended Jacobian (two null vectors);
    where it has full rank (a multiplier +1 need not be one: the touchdown angles move too)
    no other family leaves the point, and that is the error raised (NoSolution: valid input,
    nothing to find).
    """
    if event.kind not in ("branch_point", "multiplier_plus_one"):
        raise ParameterError(f"event = {event.kind!r} is invalid: it must be a branch point")
    problem = _problem(curve.shape, curve.targets, curve.parameter)
    x_b = np.array([*event.unknowns, event.value])
    i = int(np.argmin(np.abs(curve.arclength - event.arclength)))
    on_curve = np.column_stack([curve.unknowns, curve.values])
    where = f"{event.kind} at {curve.parameter} {event.value:.8g}"
    for x in other_branch(problem, x_b, curve.tangent[i], on_curve, step, where):
        targets, shape = _at(curve, x[3])
        fp = find_gait(shape, *targets, guess=x[:3])
        if fp.ok:
            return trace_family(fp, curve.parameter, lo, hi, step=step, **kw)
    raise NoSolution(f"no other family leaves {where}")


def other_branch(problem, x_b, along, on_curve, step, where, rank=BRANCH_RANK_TOLERANCE):
    """Points (x: unknowns and parameter) a step from the branch point x_b on the family that
    crosses the curve there (tangent ``along``, points ``on_curve``), corrected; a
    NoSolution naming ``where`` if the extended Jacobian has full rank at x_b (its smallest
    singular value over the largest above ``rank``) or the stride fails there."""
    jac = problem.jacobian(x_b)
    if jac is None:
        raise NoSolution(f"no other family at {where}: the stride fails there")
    _, sv, vt = np.linalg.svd(jac)
    if sv[-1] > rank * sv[0]:
        raise NoSolution(
            f"no other family at {where}: the extended Jacobian has full rank there (singular "
            f"values {sv[-1]:.3g} / {sv[0]:.3g})"
        )
    null = vt[-2:]  # the two right singular vectors of the smallest values
    t = null.T @ (null @ along)
    other = null[0] - (null[0] @ t) * t / (t @ t) if t @ t > 0 else null[0]
    other = null[1] if np.linalg.norm(other) < 1e-3 else other
    other /= np.linalg.norm(other)
    points = []
    for sign in (1.0, -1.0):
        point = problem.correct(x_b + sign * step * other, other)
        if point is None or np.min(np.linalg.norm(on_curve - point[0], axis=1)) < 0.1 * step:
            continue  # back on the curve it left
        points.append(point[0])
    return points


def _at(curve: GaitCurve, value: float):
    q = {**curve.shape.to_dict(), **asdict(curve.targets), curve.parameter: value}
    shape = Shape(r=q["r"], p=q["p"], j=q["j"])
    return (q["apex_height"], q["froude"], q["pitch_rate"]), shape
