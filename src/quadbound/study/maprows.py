"""Computations on a map for the findings checks: the solved part of a (y, x) slice, the
minimum of a row and where it sits, monotonicity, curvature, jumps to another gait branch, and
the wording helpers of the reports."""

from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass

import numpy as np

from ..errors import ParameterError
from .figures import StudyFigure
from .verdicts import REL_TOL

JUMP_FACTOR = 10.0  # a step in stride time this many times the row's median step: a new branch
JUMP_LEAST = 0.05  # ... and more than 5 % of the stride time

# --- computations on a map --------------------------------------------------------------------


def matrix(ds, var: str, y: str, x: str):
    """(y values, x values, values[y, x]) of ``var``, NaN where the point is not ok."""
    if var not in ds:
        raise ParameterError(f"variable '{var}' is not in the map (it has: {', '.join(ds)})")
    for name in (x, y):
        if name not in ds.dims:
            raise ParameterError(f"'{name}' is not a dimension of the map ({', '.join(ds.dims)})")
    values = ds[var]
    if "status" in ds:
        values = values.where(ds["status"] == 0)
    data = np.asarray(values.transpose(y, x).values, float)
    data = np.where(np.isfinite(data), data, np.nan)
    return np.asarray(ds[y].values, float), np.asarray(ds[x].values, float), data


def zero_index(values) -> int | None:
    """The index of the grid value 0 (the pronk on a pitch-rate axis), None when there is none:
    the value nearest 0 is not the pronk."""
    v = np.abs(np.asarray(values, float))
    i = int(np.argmin(v))
    return i if v[i] <= 1e-9 * max(float(v.max()), 1.0) else None


def _relative(value: float, reference: float) -> float:
    """(value - reference) / |reference| (the plain difference when the reference is 0)."""
    return (value - reference) / abs(reference) if reference else value - reference


def _tol(row) -> float:
    finite = row[np.isfinite(row)]
    return REL_TOL * float(np.max(np.abs(finite))) if finite.size else 0.0


@dataclass(frozen=True)
class RowMinimum:
    """The minimum of one grid row. ``where``: "interior" (both neighbours solved), "edge" (at
    an end of the studied range), "fold edge" (a neighbour has no gait: the family ends there,
    so the minimum may be the fold's, not the cost's), "other branch" (the stride time jumps
    from the minimum to a neighbour: the sweep went over to another gait family there) or
    "no gait" (nothing solved). Only an "interior" minimum is an optimum inside the range.
    ``refined``: the vertex of the parabola through the minimum and its
    neighbours (the grid value where that is not possible)."""

    index: int
    x: float
    value: float
    where: str
    refined: float
    local_minima: int  # strict local minima along the solved stretches (ends included)

    def to_dict(self) -> dict:
        return asdict(self)


def row_minimum(xv, row, stride_time=None) -> RowMinimum:
    """The minimum of ``row`` over ``xv``; with the row's ``stride_time`` a minimum at a jump to
    another gait branch is told as such."""
    xv, row = np.asarray(xv, float), np.asarray(row, float)
    ok = np.isfinite(row)
    if not ok.any():
        return RowMinimum(-1, math.nan, math.nan, "no gait", math.nan, 0)
    i = int(np.argmin(np.where(ok, row, np.inf)))
    n = len(row)
    if i == 0 or i == n - 1:
        where = "edge"
    elif not (ok[i - 1] and ok[i + 1]):
        where = "fold edge"
    else:
        where = "interior"
    if stride_time is not None and on_other_branch(xv, stride_time, i):
        where = "other branch"
    refined = float(xv[i])
    if where == "interior":
        a, b, _ = np.polyfit(xv[i - 1 : i + 2], row[i - 1 : i + 2], 2)
        if a > 0:
            refined = float(np.clip(-b / (2 * a), xv[i - 1], xv[i + 1]))
    tol = _tol(row)
    minima = 0
    for k in np.flatnonzero(ok):
        left = row[k - 1] if k > 0 and ok[k - 1] else math.inf
        right = row[k + 1] if k < n - 1 and ok[k + 1] else math.inf
        if math.isinf(left) and math.isinf(right):
            continue
        if row[k] < left - tol and row[k] < right - tol:
            minima += 1
    return RowMinimum(i, float(xv[i]), float(row[i]), where, refined, minima)


def stride_times(ds, y: str, x: str):
    """The stride time over (y, x) as :func:`matrix` gives it, None when the map has none."""
    return matrix(ds, "stride_time", y, x)[2] if "stride_time" in ds else None


def row_minima(ds, var: str, y: str, x: str):
    """(y values, x values, values[y, x], the :class:`RowMinimum` of every row), the minima told
    apart from jumps to another gait branch where the map has the stride time."""
    yv, xv, data = matrix(ds, var, y, x)
    t = stride_times(ds, y, x)
    mins = [row_minimum(xv, row, None if t is None else t[k]) for k, row in enumerate(data)]
    return yv, xv, data, mins


def monotonicity(row) -> str:
    """'increasing', 'decreasing', 'constant' or 'mixed' along the solved stretches of a row
    (differences between solved neighbours only; changes below the tolerance count as none)."""
    row = np.asarray(row, float)
    d = np.diff(row)
    d = d[np.isfinite(d)]
    if d.size == 0:
        return "undetermined"
    tol = _tol(row)
    up, down = bool((d > tol).any()), bool((d < -tol).any())
    if up and down:
        return "mixed"
    return "increasing" if up else "decreasing" if down else "constant"


def curvature(xv, row) -> tuple[str, int, int, int]:
    """('convex' | 'concave' | 'linear' | 'mixed' | 'undetermined', triples with a positive, a
    negative and a zero second divided difference), over consecutive solved triples."""
    xv, row = np.asarray(xv, float), np.asarray(row, float)
    if len(row) < 3:
        return "undetermined", 0, 0, 0
    x0, x1, x2 = xv[:-2], xv[1:-1], xv[2:]
    v0, v1, v2 = row[:-2], row[1:-1], row[2:]
    d2 = 2.0 * ((v2 - v1) / (x2 - x1) - (v1 - v0) / (x1 - x0)) / (x2 - x0)
    h = float(np.min(np.diff(xv)))
    tol = 4.0 * _tol(row) / h**2
    d2 = d2[np.isfinite(d2)]
    pos, neg = int((d2 > tol).sum()), int((d2 < -tol).sum())
    zero = int(d2.size - pos - neg)
    if d2.size == 0:
        return "undetermined", 0, 0, 0
    if pos and neg:
        return "mixed", pos, neg, zero
    return ("convex" if pos else "concave" if neg else "linear"), pos, neg, zero


# --- wording helpers --------------------------------------------------------------------------


def _g(v) -> str:
    return "nan" if not math.isfinite(v) else f"{v:.3g}"


def _span(values) -> str:
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if not v.size:
        return "none"
    lo, hi = _g(v.min()), _g(v.max())
    return lo if lo == hi else f"{lo} to {hi}"


def _sym(name: str) -> str:
    return {
        "pitch_rate": "pitch rate",
        "ground_stiffness": "r_g",
        "froude": "Fr",
        "leg_damping": "b*",
        "coulomb": "f_c*",
        "ground_time_constant": "tau_g*",
        "apex_height": "apex height",
    }.get(name, name)


# --- gait branches ----------------------------------------------------------------------------


def gait_jump(xv, stride_time, index: int) -> tuple[float, float]:
    """(largest relative change of the stride time from point ``index`` to a solved neighbour,
    the median relative change between solved neighbours along the row): a change far above
    the median marks a jump to another gait family rather than a point of a smooth one."""
    t = np.asarray(stride_time, float)
    steps = np.abs(np.diff(t)) / np.abs(t[:-1])
    steps = steps[np.isfinite(steps)]
    if not steps.size or not math.isfinite(t[index]):
        return math.nan, math.nan
    own = [
        abs(t[k] - t[index]) / abs(t[index])
        for k in (index - 1, index + 1)
        if 0 <= k < len(t) and math.isfinite(t[k])
    ]
    return (max(own) if own else math.nan), float(np.median(steps))


def on_other_branch(xv, stride_time, index: int) -> bool:
    """Is the point ``index`` of a row a jump to another gait branch (its stride time off a solved
    neighbour's by more than JUMP_FACTOR times the row's median step and by JUMP_LEAST)?"""
    jump, typical = gait_jump(xv, stride_time, index)
    return bool(math.isfinite(jump) and jump > JUMP_FACTOR * typical and jump > JUMP_LEAST)


def branch_jumps(ds, x: str, y: str, *, extra=None) -> dict:
    """Steps between grid neighbours where the stride time jumps (by more than JUMP_FACTOR
    times the median step along that row or column, and by more than 5 %): the sweep's
    continuation went over to another gait family there. ``extra`` selects further dimensions.
    Returns the number of such steps along x and along y and the span of the points involved."""
    if "stride_time" not in ds:
        return {"along_x": 0, "along_y": 0, x: [], y: []}
    if extra:
        ds = ds.sel(extra)
    yv, xv, t = matrix(ds, "stride_time", y, x)
    found = {"along_x": 0, "along_y": 0}
    xs, ys = [], []
    for axis, key in ((1, "along_x"), (0, "along_y")):
        a = t if axis == 1 else t.T
        step = np.abs(np.diff(a, axis=1)) / np.abs(a[:, :-1])
        with warnings.catch_warnings(), np.errstate(invalid="ignore"):
            warnings.simplefilter("ignore", RuntimeWarning)  # (rows without a gait: all NaN)
            median = np.nanmedian(step, axis=1, keepdims=True)
            jump = np.isfinite(step) & (step > JUMP_FACTOR * median) & (step > JUMP_LEAST)
        found[key] = int(jump.sum())
        for i, k in zip(*np.nonzero(jump), strict=True):
            if axis == 1:
                ys += [yv[i]] * 2
                xs += [xv[k], xv[k + 1]]
            else:
                xs += [xv[i]] * 2
                ys += [yv[k], yv[k + 1]]
    return {**found, x: [min(xs), max(xs)] if xs else [], y: [min(ys), max(ys)] if ys else []}


def branch_note(fig: StudyFigure, ds) -> str | None:
    """One line on the gait-branch jumps of a figure's map (None when there are none)."""
    extras = [{}] if fig.lines is None else [{fig.lines.name: v} for v in fig.lines.values]
    notes = []
    for extra in extras:
        b = branch_jumps(ds, fig.x.name, fig.y.name, extra=extra)
        if b["along_x"] or b["along_y"]:
            where = ", ".join(f"{_sym(n)} {_span(b[n])}" for n in (fig.y.name, fig.x.name))
            label = "".join(f"{_sym(k)} = {_g(v)}: " for k, v in extra.items())
            notes.append(
                f"{label}{b['along_x']} step(s) along {_sym(fig.x.name)} and {b['along_y']} "
                f"along {_sym(fig.y.name)} ({where})"
            )
    if not notes:
        return None
    return (
        f"{fig.name}: the stride time jumps between grid neighbours (the sweep went over to "
        f"another gait family): " + "; ".join(notes)
    )
