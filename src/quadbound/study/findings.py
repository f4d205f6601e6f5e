"""The paper's Findings 1-6 and Guidelines 1-3 (section 7), checked against the model's maps.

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

import json
import math
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from .figures import FIGURES, StudyFigure

REL_TOL = 1e-6
DEFAULT_COUNT = 21
VERDICTS = ("agree", "partly", "disagree", "inconclusive")
NEAR_OPTIMAL = 0.05  # Guideline 2: "close to its efficient function": within 5 % of the optimum
SUFFICIENT_RANGE = 0.20  # ... over a band of speeds at least 20 % of the optimal speed wide
CONSECUTIVE_GAP = 0.01  # Guideline 3: the consecutive choice within 1 % of the joint optimum
COST = "cost_of_locomotion"
MDSR, GDSR = "mechanical_cost", "ground_cost"
NAMES = {COST: "cost", MDSR: "MDSR", GDSR: "GDSR"}


# --- results ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Check:
    """One computed test of a claim on a map: what was tested, the verdict, what the map shows
    and the numbers behind it. ``core``: part of the finding's statement (else an argument the
    text gives for it)."""

    claim: str
    verdict: str
    shows: str
    evidence: dict = field(default_factory=dict)
    core: bool = True

    def __post_init__(self):
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict {self.verdict!r} is not one of {VERDICTS}")

    def to_dict(self) -> dict:
        return {
            "claim": self.claim,
            "verdict": self.verdict,
            "shows": self.shows,
            "evidence": _plain(self.evidence),
            "core": self.core,
        }


@dataclass(frozen=True)
class FindingResult:
    """A finding or guideline checked: the paper's claim, what the model shows, the verdict
    (one of ``VERDICTS``), the evidence, and the individual checks."""

    key: str  # "Finding 1", "Guideline 2", ...
    claim: str
    figures: tuple[int, ...]
    verdict: str
    model_shows: str  # what the core checks found
    evidence: dict  # the core checks' numbers and every check's verdict
    checks: tuple[Check, ...] = ()

    @property
    def supporting(self) -> str:
        """The text's own reasons for the claim, as checked (one line each)."""
        return "\n".join(
            f"{c.claim}: {c.verdict.upper()}: {c.shows}" for c in self.checks if not c.core
        )

    def to_dict(self) -> dict:
        return {
            "key": self.key,
            "claim": self.claim,
            "figures": list(self.figures),
            "verdict": self.verdict,
            "model_shows": self.model_shows,
            "evidence": _plain(self.evidence),
            "supporting": self.supporting,
            "checks": [c.to_dict() for c in self.checks],
        }


def results_to_dataset(results):
    """The results as an ``xarray.Dataset`` along a ``finding`` dimension (strings; the evidence
    and the checks as JSON text)."""
    import xarray as xr

    rows = [r.to_dict() for r in results]
    keys = [r["key"] for r in rows]

    def column(name, dump=False):
        return ("finding", [json.dumps(r[name]) if dump else r[name] for r in rows])

    return xr.Dataset(
        {
            "claim": column("claim"),
            "figures": ("finding", [",".join(str(f) for f in r["figures"]) for r in rows]),
            "verdict": column("verdict"),
            "model_shows": column("model_shows"),
            "supporting": column("supporting"),
            "evidence": column("evidence", dump=True),
            "checks": column("checks", dump=True),
        },
        coords={"finding": keys},
        attrs={"rel_tol": REL_TOL, "verdicts": ", ".join(VERDICTS)},
    )


def _plain(value):
    """JSON-friendly: numpy scalars and arrays as Python floats and lists, NaN as None."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple | np.ndarray):
        return [_plain(v) for v in value]
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        v = float(value)
        return None if not math.isfinite(v) else round(v, 6)
    return value


def combine(checks) -> str:
    """A finding's verdict from its core checks: all agree -> agree, all disagree -> disagree,
    else partly; inconclusive checks count only when every check is inconclusive."""
    verdicts = [c.verdict for c in checks if c.core and c.verdict != "inconclusive"]
    if not verdicts:
        return "inconclusive"
    if all(v == "agree" for v in verdicts):
        return "agree"
    if all(v == "disagree" for v in verdicts):
        return "disagree"
    return "partly"


def fraction_verdict(hits: int, total: int) -> str:
    """agree when every row supports the claim, disagree when none does, partly in between."""
    if total == 0:
        return "inconclusive"
    if hits == total:
        return "agree"
    return "disagree" if hits == 0 else "partly"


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


def _relative(value: float, reference: float) -> float:
    """(value - reference) / |reference| (the plain difference when the reference is 0)."""
    return (value - reference) / abs(reference) if reference else value - reference


def _tol(row) -> float:
    finite = row[np.isfinite(row)]
    return REL_TOL * float(np.max(np.abs(finite))) if finite.size else 0.0


@dataclass(frozen=True)
class RowMinimum:
    """The minimum of one grid row. ``where``: "interior" (both neighbours solved), "edge" (at
    an end of the studied range), "no-gait boundary" (a neighbour has no gait) or "no gait"
    (nothing solved). ``refined``: the vertex of the parabola through the minimum and its
    neighbours (the grid value where that is not possible)."""

    index: int
    x: float
    value: float
    where: str
    refined: float
    local_minima: int  # strict local minima along the solved stretches (ends included)


def row_minimum(xv, row) -> RowMinimum:
    xv, row = np.asarray(xv, float), np.asarray(row, float)
    ok = np.isfinite(row)
    if not ok.any():
        return RowMinimum(-1, math.nan, math.nan, "no gait", math.nan, 0)
    i = int(np.argmin(np.where(ok, row, np.inf)))
    n = len(row)
    if i == 0 or i == n - 1:
        where = "edge"
    elif not (ok[i - 1] and ok[i + 1]):
        where = "no-gait boundary"
    else:
        where = "interior"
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
    return {"pitch_rate": "pitch rate", "ground_stiffness": "r_g", "froude": "Fr",
            "leg_damping": "b*"}.get(name, name)  # fmt: skip


def _missing(figs, maps, claim, core=True):
    absent = [n for n in figs if n not in maps]
    if not absent:
        return None
    names = ", ".join(f"Fig. {n}" for n in absent)
    return Check(claim, "inconclusive", f"{names} not computed", {"missing": absent}, core)


def _optimum_rows(ds, var, y, x):
    yv, xv, data = matrix(ds, var, y, x)
    return yv, xv, data, [row_minimum(xv, row) for row in data]


def _interior_check(n, maps, var, y, x, claim, *, core=True, what=None) -> Check:
    """Is the minimum of ``var`` over ``x`` inside the studied range for every ``y``?"""
    missing = _missing((n,), maps, claim, core)
    if missing:
        return missing
    yv, xv, data, mins = _optimum_rows(maps[n], var, y, x)
    solved = [m for m in mins if m.where != "no gait"]
    inside = [m for m in solved if m.where == "interior"]
    places = {}
    for m in solved:
        places[m.where] = places.get(m.where, 0) + 1
    opt = np.array([m.x for m in solved])
    edge_x = sorted({_g(m.x) for m in solved if m.where == "edge"})
    shows = (
        f"optimal {_sym(x)} {_span(opt)} over {_sym(y)} {_span(yv)} (Fig. {n}); "
        f"inside the range at {len(inside)} of {len(solved)} rows"
    )
    if edge_x:
        shows += f", at the range's end ({', '.join(edge_x)}) at {places.get('edge', 0)}"
    if places.get("no-gait boundary"):
        shows += f", next to the no-gait region at {places['no-gait boundary']}"
    evidence = {
        "figure": n,
        "variable": var,
        "x": x,
        "y": y,
        f"{y}": yv[[m.where != "no gait" for m in mins]],
        f"{x}_opt": opt,
        "where": [m.where for m in solved],
        f"{x}_range": [xv[0], xv[-1]],
    }
    verdict = fraction_verdict(len(inside), len(solved))
    return Check(what or claim, verdict, shows, evidence, core)


def _monotone_check(n, maps, var, y, x, expected, claim, *, core=False) -> Check:
    """Does ``var`` change along ``x`` in the ``expected`` direction at every ``y``?"""
    missing = _missing((n,), maps, claim, core)
    if missing:
        return missing
    yv, xv, data = matrix(maps[n], var, y, x)
    kinds = [monotonicity(row) for row in data]
    solved = [k for k in kinds if k != "undetermined"]
    hits = sum(k == expected for k in solved)
    counts = {k: solved.count(k) for k in sorted(set(solved))}
    shows = f"{NAMES.get(var, var)} {expected} in {_sym(x)} at {hits} of {len(solved)} " + (
        f"{_sym(y)} rows (Fig. {n})"
    )
    others = {k: c for k, c in counts.items() if k != expected}
    if others:
        shows += " (" + ", ".join(f"{k} at {c}" for k, c in others.items()) + ")"
    evidence = {"figure": n, "variable": var, "along": x, "expected": expected, "rows": counts}
    return Check(claim, fraction_verdict(hits, len(solved)), shows, evidence, core)


def _curvature_check(n, maps, var, y, x, expected, claim, *, core=False) -> Check:
    missing = _missing((n,), maps, claim, core)
    if missing:
        return missing
    yv, xv, data = matrix(maps[n], var, y, x)
    results = [curvature(xv, row) for row in data]
    kinds = [k for k, *_ in results if k != "undetermined"]
    pos = sum(r[1] for r in results)
    neg = sum(r[2] for r in results)
    zero = sum(r[3] for r in results)
    hits = kinds.count(expected)
    counts = {k: kinds.count(k) for k in sorted(set(kinds))}
    total = pos + neg + zero
    share = (lambda c: f"{100 * c / total:.0f} %") if total else (lambda c: "-")
    shows = (
        f"{NAMES.get(var, var)} {expected} in {_sym(x)} at {hits} of {len(kinds)} {_sym(y)} rows "
        f"(Fig. {n}; rows: {', '.join(f'{k} {c}' for k, c in counts.items())}); second "
        f"differences > 0 at {share(pos)}, < 0 at {share(neg)}, ~0 at {share(zero)} of "
        f"{total} solved triples"
    )
    evidence = {
        "figure": n,
        "variable": var,
        "along": x,
        "expected": expected,
        "rows": counts,
        "second_differences": {"positive": pos, "negative": neg, "zero": zero},
    }
    return Check(claim, fraction_verdict(hits, len(kinds)), shows, evidence, core)


# --- the findings -----------------------------------------------------------------------------


def _finding1(maps):
    claim = "an optimal r inside the studied (biological) range 10-30"
    missing = _missing((3,), maps, claim)
    if missing:
        return (missing,)
    ds = maps[3]
    wv, rv, data = matrix(ds, COST, "pitch_rate", "r")
    iz = int(np.argmin(np.abs(wv)))
    m = row_minimum(rv, data[iz])
    ok = np.isfinite(data)
    pronk = Check(
        "optimal r of the pronk (pitch rate 0) inside the range",
        "inconclusive" if m.where == "no gait" else "agree" if m.where == "interior" else
        "disagree",
        f"pronk (pitch rate {_g(wv[iz])}): optimal r = {_g(m.x)} (refined {_g(m.refined)}), "
        f"{m.where}, in r {_span(rv)} (Fig. 3)",
        {"pitch_rate": wv[iz], "r_opt": m.x, "r_opt_refined": m.refined, "where": m.where},
    )  # fmt: skip
    checks = [pronk]
    if ok.any():
        flat = np.where(ok, data, np.inf)
        iw, ir = np.unravel_index(int(np.argmin(flat)), data.shape)
        gm = row_minimum(rv, data[iw])
        checks.append(
            Check(
                "global minimum of the cost at an interior r",
                "agree" if gm.where == "interior" else "disagree",
                f"global minimum {_g(data[iw, ir])} at r = {_g(rv[ir])}, pitch rate "
                f"{_g(wv[iw])} ({gm.where} in r)",
                {"r": rv[ir], "pitch_rate": wv[iw], "cost": data[iw, ir], "where": gm.where},
            )
        )
    checks.append(
        _interior_check(3, maps, COST, "pitch_rate", "r", "optimal r inside the range at "
                        "every pitch rate", core=False)
    )  # fmt: skip
    checks.append(
        _monotone_check(3, maps, MDSR, "pitch_rate", "r", "decreasing",
                        "MDSR is reduced for larger r (text before Finding 1)")
    )  # fmt: skip
    checks.append(
        _monotone_check(3, maps, GDSR, "pitch_rate", "r", "increasing",
                        "GDSR is minimized for the smallest r (text before Finding 1)")
    )  # fmt: skip
    return tuple(checks)


JUMP_FACTOR = 10.0  # a step in stride time this many times the row's median step: a new branch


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
            jump = np.isfinite(step) & (step > JUMP_FACTOR * median) & (step > 0.05)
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


def _zero_pitch_check(n, maps, y) -> Check:
    claim = f"optimal pitch rate 0 for every {_sym(y)} (Fig. {n})"
    missing = _missing((n,), maps, claim)
    if missing:
        return missing
    ds = maps[n]
    yv, wv, data = matrix(ds, COST, y, "pitch_rate")
    periods = matrix(ds, "stride_time", y, "pitch_rate")[2] if "stride_time" in ds else None
    iz = int(np.argmin(np.abs(wv)))
    rows, hits, exceptions, solved = 0, 0, [], []
    for k, row in enumerate(data):
        m = row_minimum(wv, row)
        if m.where == "no gait":
            continue
        rows += 1
        solved.append(yv[k])
        excess = _relative(row[iz], m.value) if math.isfinite(row[iz]) else math.inf
        if m.index == iz or excess <= REL_TOL:
            hits += 1
            continue
        e = {y: yv[k], "pitch_rate_opt": m.x, "where": m.where, "pronk_excess": excess}
        if periods is not None:
            jump, typical = gait_jump(wv, periods[k], m.index)
            e.update(stride_time_jump=jump, stride_time_typical_step=typical,
                     branch_jump=bool(jump > JUMP_FACTOR * typical))  # fmt: skip
        exceptions.append(e)
    shows = f"optimal pitch rate {_g(wv[iz])} at {hits} of {rows} rows, {_sym(y)} {_span(solved)}"
    groups = {}
    for e in exceptions:
        groups.setdefault(e["where"], []).append(e)
    parts = []
    for where, group in groups.items():
        ys = [e[y] for e in group]
        text = (
            f"{len(group)} row{'s' if len(group) > 1 else ''} ({_sym(y)} {_span(ys)}) optimal at "
            f"pitch rate {_span([e['pitch_rate_opt'] for e in group])}"
        )
        if where != "interior":
            text += f" ({where})"
        pronk = [100 * e["pronk_excess"] for e in group if math.isfinite(e["pronk_excess"])]
        if pronk:
            text += f", the pronk {_span(pronk)} % dearer"
        jumps = [e for e in group if e.get("branch_jump")]
        if jumps:
            worst = max(jumps, key=lambda e: e["stride_time_jump"])
            text += (
                f"; at {len(jumps)} of them the optimum is a jump to another gait branch "
                f"(stride time {100 * worst['stride_time_jump']:.0f} % off its neighbour's, "
                f"typical step {100 * worst['stride_time_typical_step']:.1g} %)"
            )
        parts.append(text)
    if parts:
        shows += "; elsewhere " + "; ".join(parts)
    evidence = {"figure": n, "rows": rows, "at_zero": hits, "exceptions": exceptions}
    return Check(claim, fraction_verdict(hits, rows), shows, evidence)


def _rising_away_from_zero(n, maps, y) -> Check:
    """Does the cost grow with |pitch rate| on both sides of 0 ('kept to a minimum')?"""
    claim = f"the cost grows with |pitch rate| on both sides (Fig. {n})"
    missing = _missing((n,), maps, claim, core=False)
    if missing:
        return missing
    yv, wv, data = matrix(maps[n], COST, y, "pitch_rate")
    iz = int(np.argmin(np.abs(wv)))
    rows = hits = 0
    for row in data:
        if not np.isfinite(row[iz]):
            continue
        rows += 1
        right, left = monotonicity(row[iz:]), monotonicity(row[: iz + 1][::-1])
        hits += right in ("increasing", "constant") and left in ("increasing", "constant")
    shows = f"cost rising monotonically away from pitch rate 0 on both sides at {hits} of {rows} "
    shows += f"{_sym(y)} rows (Fig. {n})"
    return Check(claim, fraction_verdict(hits, rows), shows,
                 {"figure": n, "rows": rows, "monotone": hits}, core=False)  # fmt: skip


def _finding2(maps):
    return (
        _zero_pitch_check(3, maps, "r"),
        _zero_pitch_check(7, maps, "p"),
        _zero_pitch_check(9, maps, "j"),
        _curvature_check(3, maps, MDSR, "r", "pitch_rate", "convex",
                         "MDSR is convex in pitch rate (text before Finding 2)"),
        _curvature_check(3, maps, GDSR, "r", "pitch_rate", "concave",
                         "GDSR is concave in pitch rate (text before Finding 2)"),
        _rising_away_from_zero(3, maps, "r"),
    )  # fmt: skip


def _locus(ds, x, y, var=COST):
    """Rows with an interior optimum: (y values, refined x_opt, grid x_opt, all row minima)."""
    yv, xv, data, mins = _optimum_rows(ds, var, y, x)
    keep = np.array([m.where == "interior" for m in mins], bool)
    refined = np.array([m.refined for m in mins])
    grid = np.array([m.x for m in mins])
    return yv, xv, keep, refined, grid, mins


def _depends_check(n, maps, x, y, claim, *, sel=None) -> Check:
    """Does the optimal ``x`` move with ``y`` (by more than a grid step, over interior rows)?"""
    missing = _missing((n,), maps, claim)
    if missing:
        return missing
    ds = maps[n] if sel is None else maps[n].sel(sel)
    yv, xv, keep, refined, grid, mins = _locus(ds, x, y)
    step = float(np.min(np.diff(xv)))
    edges = [(yv[k], m.x) for k, m in enumerate(mins) if m.where == "edge"]
    label = "" if sel is None else ", ".join(f"{_sym(k)} = {_g(v)}" for k, v in sel.items()) + ": "
    evidence = {"figure": n, **({k: v for k, v in sel.items()} if sel else {}),
                y: yv[keep], f"{x}_opt": refined[keep],
                "at_range_end": [{y: a, x: b} for a, b in edges]}  # fmt: skip
    if keep.sum() < 2:
        shows = f"{label}fewer than 2 rows with an interior optimal {_sym(x)} (Fig. {n})"
        return Check(claim, "inconclusive", shows, evidence)
    opt = refined[keep]
    trend = monotonicity(opt)  # (row tolerance: far below a grid step)
    moved = float(opt.max() - opt.min())
    shows = (
        f"{label}optimal {_sym(x)} {_g(opt[0])} at {_sym(y)} {_g(yv[keep][0])} to "
        f"{_g(opt[-1])} at {_g(yv[keep][-1])} ({trend}, {int(keep.sum())} interior rows)"
    )
    if edges:
        shows += (
            f"; at the range's end ({_sym(x)} {_span([e[1] for e in edges])}) for "
            f"{_sym(y)} {_span([e[0] for e in edges])}"
        )
    evidence.update(trend=trend, moved=moved, grid_step=step)
    return Check(claim, "agree" if moved > step else "disagree", shows, evidence)


def _linear_check(n, maps, x, y, claim) -> Check:
    missing = _missing((n,), maps, claim, core=False)
    if missing:
        return missing
    yv, xv, keep, refined, grid, mins = _locus(maps[n], x, y)
    if keep.sum() < 3:
        return Check(claim, "inconclusive", f"fewer than 3 interior optima (Fig. {n})",
                     {"figure": n}, core=False)  # fmt: skip
    ys, xs = yv[keep], refined[keep]
    slope, icpt = np.polyfit(ys, xs, 1)
    resid = float(np.max(np.abs(xs - (slope * ys + icpt))))
    step = float(np.min(np.diff(xv)))
    curv = curvature(ys, xs)[0]
    verdict = "agree" if resid <= step else "disagree"
    shows = (
        f"interior locus fits {_sym(x)}_opt = {_g(slope)} {_sym(y)} + {_g(icpt)} with largest "
        f"deviation {_g(resid)} ({_g(resid / step)} grid steps; {curv}) (Fig. {n})"
    )
    evidence = {"figure": n, "slope": slope, "intercept": icpt, "max_deviation": resid,
                "grid_step": step, "shape": curv}  # fmt: skip
    return Check(claim, verdict, shows, evidence, core=False)


def _damping_shift_check(maps) -> Check:
    claim = "the optimal r moves right when b* increases (Fig. 5)"
    missing = _missing((5,), maps, claim, core=False)
    if missing:
        return missing
    ds = maps[5]
    bs = np.asarray(ds["leg_damping"].values, float)
    loci = [_locus(ds.sel(leg_damping=b), "r", "ground_stiffness") for b in bs]
    yv, xv = loci[0][0], loci[0][1]
    step = float(np.min(np.diff(xv)))
    rows = hits = 0
    saturated = 0
    for k in range(len(yv)):
        inside = [lc[2][k] for lc in loci]
        if not all(inside):
            saturated += 1
            continue
        rows += 1
        opt = np.array([lc[3][k] for lc in loci])
        hits += bool((np.diff(opt) > -0.5 * step).all() and opt[-1] - opt[0] > 0.5 * step)
    shows = (
        f"optimal r rises with b* ({_span(bs)}) at {hits} of {rows} r_g rows where every b* "
        f"has an interior optimum ({saturated} rows left out: an optimum at the range's end)"
    )
    return Check(claim, fraction_verdict(hits, rows), shows,
                 {"figure": 5, "rows": rows, "rising": hits, "left_out": saturated},
                 core=False)  # fmt: skip


def _damping_loci_check(maps) -> Check:
    claim = "the optimal r depends on r_g for every b* (Fig. 5)"
    missing = _missing((5,), maps, claim)
    if missing:
        return missing
    ds = maps[5]
    parts, verdicts, evidence = [], [], {}
    for b in np.asarray(ds["leg_damping"].values, float):
        c = _depends_check(5, {5: ds.sel(leg_damping=b)}, "r", "ground_stiffness", claim)
        verdicts.append(c.verdict)
        ev = c.evidence
        evidence[f"b*={b:g}"] = ev
        if c.verdict == "inconclusive":
            parts.append(f"b* {b:g}: {c.shows}")
            continue
        ys, xs = ev["ground_stiffness"], ev["r_opt"]
        end = ev["at_range_end"]
        tail = (
            f"; at the r range's end ({_span([e['r'] for e in end])}) for r_g "
            f"{_span([e['ground_stiffness'] for e in end])}"
            if end
            else ""
        )
        parts.append(
            f"b* {b:g}: r {_g(xs[0])} to {_g(xs[-1])} over r_g {_g(ys[0])} to {_g(ys[-1])}{tail}"
        )
    shows = "Fig. 5: " + "; ".join(parts)
    verdict = combine([Check(claim, v, "") for v in verdicts])
    return Check(claim, verdict, shows, evidence)


def _finding3(maps):
    return (
        _depends_check(4, maps, "r", "ground_stiffness", "the optimal r depends on r_g (Fig. 4)"),
        _damping_loci_check(maps),
        _linear_check(4, maps, "r", "ground_stiffness",
                      "the optimal r and r_g are linearly related (Fig. 4)"),
        _damping_shift_check(maps),
    )  # fmt: skip


def _guideline1(maps):
    claim3 = "Fig. 3 fixes the pitch rate (0) and gives one interior optimal r there"
    checks = []
    missing = _missing((3,), maps, claim3)
    if missing:
        checks.append(missing)
    else:
        wv, rv, data = matrix(maps[3], COST, "pitch_rate", "r")
        tv, _, tdata = matrix(maps[3], COST, "r", "pitch_rate")
        iz = int(np.argmin(np.abs(wv)))
        w_opt = [row_minimum(wv, row) for row in tdata]
        zero_rows = sum(m.index == iz for m in w_opt if m.where != "no gait")
        m = row_minimum(rv, data[iz])
        good = m.where == "interior" and m.local_minima == 1
        checks.append(
            Check(
                claim3,
                "agree" if good and zero_rows == len(w_opt) else "partly" if good else "disagree",
                f"pitch rate {_g(wv[iz])} optimal at {zero_rows} of {len(w_opt)} r rows; there "
                f"r = {_g(m.refined)} ({m.where}, {m.local_minima} local minimum"
                f"{'s' if m.local_minima != 1 else ''} in r)",
                {
                    "figure": 3,
                    "r_opt": m.refined,
                    "where": m.where,
                    "local_minima": m.local_minima,
                    "rows_at_zero": zero_rows,
                },
            )  # fmt: skip
        )
    claim4 = "Fig. 4 then gives one interior optimal r for each r_g"
    missing = _missing((4,), maps, claim4)
    if missing:
        checks.append(missing)
    else:
        yv, xv, data, mins = _optimum_rows(maps[4], COST, "ground_stiffness", "r")
        good = [m.where == "interior" and m.local_minima == 1 for m in mins]
        solved = [m.where != "no gait" for m in mins]
        edge = [yv[k] for k, m in enumerate(mins) if m.where == "edge"]
        shows = f"a single interior optimal r at {sum(good)} of {sum(solved)} r_g rows (Fig. 4)"
        if edge:
            shows += f"; at the end of the r range for r_g {_span(edge)}"
        checks.append(
            Check(
                claim4,
                fraction_verdict(sum(good), sum(solved)),
                shows,
                {
                    "figure": 4,
                    "single_interior": int(sum(good)),
                    "rows": int(sum(solved)),
                    "edge_rows_ground_stiffness": edge,
                },
            )  # fmt: skip
        )
    return tuple(checks)


def _finding4(maps):
    checks = [
        _interior_check(6, maps, COST, "r", "froude",
                        "an optimal Fr inside the range for every r (Fig. 6)"),
    ]  # fmt: skip
    claim = "the optimal speeds lie along a steep line, Fr between 1.5 and 2.4 (text, Fig. 6)"
    missing = _missing((6,), maps, claim, core=False)
    if missing:
        checks.append(missing)
    else:
        rv, fv, keep, refined, grid, mins = _locus(maps[6], "froude", "r")
        solved = [m.where != "no gait" for m in mins]
        opt = grid[solved]
        within = int(((opt >= 1.5 - 1e-9) & (opt <= 2.4 + 1e-9)).sum())
        checks.append(
            Check(claim, fraction_verdict(within, len(opt)),
                  f"optimal Fr {_span(opt)} over r {_span(rv)}; in 1.5-2.4 at {within} of "
                  f"{len(opt)} rows",
                  {"figure": 6, "froude_opt": opt, "in_range": within}, core=False)
        )  # fmt: skip
        checks.append(_linear_check(6, maps, "froude", "r", "the optimal speeds lie on a line"))
    return tuple(checks)


def _guideline2(maps):
    claim = (
        f"near-optimal (within {100 * NEAR_OPTIMAL:g} %) over a band of Fr at least "
        f"{100 * SUFFICIENT_RANGE:g} % of the optimal Fr wide, for every r (Fig. 6)"
    )
    missing = _missing((6,), maps, claim)
    if missing:
        return (missing,)
    rv, fv, data = matrix(maps[6], COST, "r", "froude")
    widths, rel, hits, rows = [], [], 0, 0
    for row in data:
        m = row_minimum(fv, row)
        if m.where == "no gait":
            continue
        rows += 1
        near = np.isfinite(row) & (row <= m.value * (1 + NEAR_OPTIMAL))
        lo = hi = m.index  # the contiguous band around the optimum
        while lo > 0 and near[lo - 1]:
            lo -= 1
        while hi < len(row) - 1 and near[hi + 1]:
            hi += 1
        width = float(fv[hi] - fv[lo])
        widths.append(width)
        rel.append(width / m.x)
        hits += width >= SUFFICIENT_RANGE * m.x
    checks = [
        Check(
            claim,
            fraction_verdict(hits, rows),
            f"cost within {100 * NEAR_OPTIMAL:g} % of the optimum over Fr bands {_span(widths)} "
            f"wide ({_span(100 * np.array(rel))} % of the optimal Fr); wide enough at {hits} of "
            f"{rows} r rows",
            {"figure": 6, "band_width": widths, "band_width_relative": rel},
        )
    ]
    # one nominal speed for every stiffness: the Fr whose worst excess over the rows is least
    excess = data / np.nanmin(data, axis=1, keepdims=True) - 1.0
    worst = np.where(np.isfinite(excess).all(axis=0), np.nanmax(excess, axis=0), np.inf)
    if np.isfinite(worst).any():
        k = int(np.argmin(worst))
        checks.append(
            Check(
                f"one nominal Fr near-optimal for every r (within {100 * NEAR_OPTIMAL:g} %)",
                "agree" if worst[k] <= NEAR_OPTIMAL else "disagree",
                f"nominal Fr = {_g(fv[k])}: at most {100 * worst[k]:.1f} % above each r's "
                f"optimum over r {_span(rv)}",
                {"froude_nominal": fv[k], "worst_excess": worst[k]},
                core=False,
            )
        )
    return tuple(checks)


def _finding5(maps):
    checks = [
        _interior_check(7, maps, COST, "pitch_rate", "p",
                        "an optimal p inside the range for every pitch rate (Fig. 7)"),
        _interior_check(8, maps, COST, "r", "p",
                        "an optimal p inside the range for every r (Fig. 8)"),
        _monotone_check(8, maps, COST, "r", "p", "increasing",
                        "(the alternative) the cost grows with p (Fig. 8)"),
    ]  # fmt: skip
    if 8 in maps:
        rv, pv, data = matrix(maps[8], COST, "r", "p")
        per_p = data / pv[None, :]
        lo, hi = np.nanmin(per_p, axis=1), np.nanmax(per_p, axis=1)
        spread = (hi - lo) / np.maximum(np.abs(lo), np.abs(hi))
        worst = float(np.nanmax(spread)) if np.isfinite(spread).any() else math.nan
        checks.append(
            Check(
                "(explanation) cost / p constant along p (Fig. 8)",
                "agree" if worst <= 1e3 * REL_TOL else "disagree",
                f"cost / p varies by at most {worst:.1e} (relative) along p at every r: the "
                "losses per unit time do not depend on p, only the 2p/Fr normalisation (eq. 40) "
                "does" if worst <= 1e3 * REL_TOL else
                f"cost / p varies by up to {100 * worst:.2g} % along p",
                {"figure": 8, "max_relative_spread": worst},
                core=False,
            )
        )  # fmt: skip
    if 7 in maps:
        places = {}
        for var in (MDSR, GDSR, COST):
            _, _, data = matrix(maps[7], var, "pitch_rate", "p")
            if np.isfinite(data).any():
                ip = np.unravel_index(int(np.nanargmin(data)), data.shape)[1]
                places[NAMES[var]] = float(maps[7]["p"].values[ip])
        pv = maps[7]["p"].values
        inner = [v for v in places.values() if pv[0] < v < pv[-1]]
        distinct = len(set(places.values())) > 1
        checks.append(
            Check(
                "MDSR, GDSR and cost have global minima at different p (Fig. 7)",
                "agree" if distinct and len(inner) == len(places) else
                "partly" if distinct or inner else "disagree",
                "global minima at p = " + ", ".join(f"{k} {_g(v)}" for k, v in places.items()),
                {"figure": 7, "p_global_min": places},
                core=False,
            )
        )  # fmt: skip
    return tuple(checks)


def _finding6(maps):
    claim = "an optimal (r, p) combination inside the studied ranges (Fig. 8)"
    missing = _missing((8,), maps, claim)
    if missing:
        return (missing,)
    rv, pv, data = matrix(maps[8], COST, "r", "p")
    checks = []
    if np.isfinite(data).any():
        ir, ip = np.unravel_index(int(np.nanargmin(data)), data.shape)
        in_p = row_minimum(pv, data[ir]).where
        in_r = row_minimum(rv, data[:, ip]).where
        both = in_p == "interior" and in_r == "interior"
        checks.append(
            Check(
                claim,
                "agree" if both else "disagree",
                f"global minimum at r = {_g(rv[ir])} ({in_r}), p = {_g(pv[ip])} ({in_p})",
                {"figure": 8, "r": rv[ir], "p": pv[ip], "where_r": in_r, "where_p": in_p},
            )
        )
    else:
        checks.append(Check(claim, "inconclusive", "no gait on the map", {"figure": 8}))
    checks.append(
        _interior_check(8, maps, COST, "r", "p", "an optimal p inside the range for every r")
    )
    yv, xv, keep, refined, grid, mins = _locus(maps[8], "p", "r")
    if keep.sum() >= 2:
        ratio = refined[keep] / yv[keep]
        cv = float(np.std(ratio) / np.mean(ratio))
        checks.append(
            Check(
                "the optimal p / r ratio is constant along the locus (within 10 %)",
                "agree" if cv <= 0.1 else "disagree",
                f"p_opt / r {_span(ratio)} over {int(keep.sum())} interior r rows "
                f"(variation {100 * cv:.0f} %)",
                {"figure": 8, "ratio": ratio, "coefficient_of_variation": cv},
                core=False,
            )
        )
    checks.append(
        _curvature_check(
            8, maps, MDSR, "r", "p", "convex", "MDSR is rather convex in p (text before Finding 6)"
        )
    )
    checks.append(
        _curvature_check(
            8,
            maps,
            GDSR,
            "r",
            "p",
            "concave",
            "GDSR is rather concave in p (text before Finding 6)",
        )
    )
    checks.append(
        _monotone_check(
            8,
            maps,
            MDSR,
            "p",
            "r",
            "decreasing",
            "large r gives small MDSR (text before Finding 6)",
        )
    )
    checks.append(
        _monotone_check(
            8,
            maps,
            GDSR,
            "p",
            "r",
            "increasing",
            "GDSR is reduced for small r (text before Finding 6)",
        )
    )
    return tuple(checks)  # fmt: skip


def _guideline3(maps):
    claim = "Fig. 8 gives an interior optimal p at the r chosen by Guideline 1 (Fig. 4)"
    missing = _missing((4, 8), maps, claim)
    if missing:
        return (missing,)
    ds4, ds8 = maps[4], maps[8]
    rg = float(ds8.attrs.get("ground_stiffness", math.nan))
    gv, rv4, d4 = matrix(ds4, COST, "ground_stiffness", "r")
    k = int(np.argmin(np.abs(gv - rg))) if math.isfinite(rg) else len(gv) // 2
    m4 = row_minimum(rv4, d4[k])
    rv, pv, d8 = matrix(ds8, COST, "r", "p")
    if m4.where == "no gait" or not np.isfinite(d8).any():
        return (Check(claim, "inconclusive", "no gait on the maps", {}),)
    ir = int(np.argmin(np.abs(rv - m4.x)))
    m8 = row_minimum(pv, d8[ir])
    checks = [
        Check(
            claim,
            "agree" if m8.where == "interior" else "disagree",
            f"Guideline 1 (Fig. 4, r_g = {_g(gv[k])}): r = {_g(m4.x)} ({m4.where}); Fig. 8 at "
            f"r = {_g(rv[ir])}: optimal p = {_g(m8.x)} ({m8.where}; p range {_span(pv)})",
            {"ground_stiffness": gv[k], "r_chosen": m4.x, "where_r": m4.where,
             "p_opt": m8.x, "where_p": m8.where},
        )
    ]  # fmt: skip
    best = float(np.nanmin(d8))
    gap = _relative(m8.value, best)
    checks.append(
        Check(
            "the consecutive choice (r, then p) reaches the joint optimum of Fig. 8",
            "agree" if gap <= CONSECUTIVE_GAP else "disagree",
            f"cost at (r {_g(rv[ir])}, p {_g(m8.x)}) is {100 * gap:.2f} % above Fig. 8's "
            "global minimum",
            {"gap": gap},
            core=False,
        )
    )
    # the two maps share a line when their fixed values agree (Fig. 4 at p, Fig. 8 at r_g)
    p4 = float(ds4.attrs.get("p", math.nan))
    same = all(
        math.isclose(float(ds4.attrs.get(n, math.nan)), float(ds8.attrs.get(n, math.nan)))
        for n in ("j", "apex_height", "froude", "pitch_rate", "leg_damping", "coulomb",
                  "ground_time_constant")
    ) and math.isclose(gv[k], rg)  # fmt: skip
    ip = int(np.argmin(np.abs(pv - p4))) if math.isfinite(p4) else -1
    if same and ip >= 0 and math.isclose(pv[ip], p4) and np.array_equal(rv, rv4):
        a, b = d4[k], d8[:, ip]
        both = np.isfinite(a) & np.isfinite(b)
        diff = float(np.max(np.abs(a[both] - b[both]) / np.abs(b[both]))) if both.any() else 0
        checks.append(
            Check(
                "(consistency) Fig. 4 and Fig. 8 agree where they overlap",
                "agree" if diff <= 1e3 * REL_TOL else "disagree",
                f"Fig. 4 at r_g {_g(rg)} and Fig. 8 at p {_g(p4)} differ by at most "
                f"{diff:.1e} (relative) over {int(both.sum())} r values",
                {"max_relative_difference": diff},
                core=False,
            )
        )
    return tuple(checks)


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
        return FindingResult(self.key, self.text, self.figures, verdict, shows, evidence, checks)


FINDINGS: tuple[Finding, ...] = (
    Finding("Finding 1", "There is a particular value of leg relative stiffness that is optimal "
            "in terms of locomotion cost, which lies in between the extreme values of leg "
            "relative stiffness that are found in experimental biology references.",
            (3,), _finding1),
    Finding("Finding 2", "Pitching motion should be kept to a minimum, for the robot to move "
            "most efficiently all the time.", (3, 7, 9), _finding2),
    Finding("Finding 3", "Leg stiffness should be adjusted to ground stiffness for the robot "
            "to run economically on different ground surfaces.", (4, 5), _finding3),
    Finding("Guideline 1", "For a given robot structure, known ground surface properties and "
            "specific motion characteristics the optimal leg spring stiffness can be found "
            "from Figs. 3 and 4, in a consecutive manner.", (3, 4), _guideline1),
    Finding("Finding 4", "There exists an optimal speed to run efficiently for a given robot "
            "configuration and ground surface properties, which is neither very slow nor "
            "fast.", (6,), _finding4),
    Finding("Guideline 2", "The robot could be designed for a nominal forward speed with the "
            "aid of Fig. 6, and operated close to its efficient function for a sufficient "
            "range of forward speeds.", (6,), _guideline2),
    Finding("Finding 5", "There is a particular value of the dimensionless body length that "
            "is optimal in terms of locomotion cost, which is neither very large nor small.",
            (7, 8), _finding5),
    Finding("Finding 6", "There exists an optimal relative leg stiffness and dimensionless "
            "body length ratio for given motion characteristics and ground surface "
            "properties.", (8,), _finding6),
    Finding("Guideline 3", "The optimal dimensionless body length may be determined for given "
            "motion characteristics and known ground surface properties from Fig. 8, provided "
            "that the optimal relative stiffness has been selected earlier as in Guideline 1.",
            (4, 8), _guideline3),
)  # fmt: skip


def needed_figures(findings=FINDINGS) -> tuple[int, ...]:
    return tuple(sorted({n for f in findings for n in f.figures}))


def evaluate(maps: Mapping[int, object], findings=FINDINGS) -> tuple[FindingResult, ...]:
    """Check every finding against ``maps`` (figure number -> Dataset); a finding whose maps
    are missing comes out inconclusive."""
    return tuple(f.evaluate(maps) for f in findings)


# --- running the sweeps -----------------------------------------------------------------------


def figure_store(fig: StudyFigure, count: int | None, store_dir) -> Path:
    """Where ``quadbound study figN [--count N] --out DIR`` keeps its sweep."""
    suffix = "" if count is None else f"-{count}"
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
    on_sweep: Callable | None = None,
    **run_options,
) -> tuple[FindingResult, ...]:
    """Sweep the figures the findings rest on (``count`` points along each axis; None: the
    definitions' grids) and check every finding. With ``store_dir`` the sweeps go into (and
    resume from) the same Zarr stores as ``quadbound study figN``. ``on_sweep(fig, store,
    outcome, seconds)`` is called after each sweep (the CLI prints a line)."""
    import time

    if count is not None and (isinstance(count, bool) or not isinstance(count, int) or count < 3):
        raise ParameterError(f"count = {count!r} is invalid: it must be an integer >= 3")
    maps = {}
    for n in needed_figures(findings):
        fig = FIGURES[n]
        t0 = time.perf_counter()
        outcome = run_figure(fig, count, store_dir, workers=workers, **run_options)
        maps[n] = outcome.dataset
        if on_sweep is not None:
            store = None if store_dir is None else figure_store(fig, count, store_dir)
            on_sweep(fig, store, outcome, time.perf_counter() - t0)
    return evaluate(maps, findings)
