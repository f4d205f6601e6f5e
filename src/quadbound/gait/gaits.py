"""All the passive gaits at a target (issue 14): Newton from structured and random starts, the
pitch-rate families through every solution found (``family.both_ways``, compiled), the families
that branch off them at their branch points (``family.other_branch``), and the images of
every solution (the mirror and the body turned by pi)."""

from __future__ import annotations

import math

import numpy as np

from ..errors import NoSolution
from ..model import dynamics as dyn
from ..model.params import Shape
from . import family as fam
from .fixedpoint import (
    TOLERANCE,
    FixedPoint,
    GaitTargets,
    _check_shape,
    _finish,
    _same,
    find_gait,
    mirror,
    newton,
    pronk_angle,
)
from .stride import ATOL, RTOL, map_apex

FAMILY_SPAN = 3.0  # the pitch-rate interval each side of the target families are followed over
FAMILY_POINTS = 1000  # arclength points of a family in each direction, at most
FAMILY_STEP = 0.05  # initial arclength step
MAX_FAMILIES = 12  # families (branches included) traced per target, at most
BRANCH_STEP = 0.02  # the step off a branch point onto the other family
NEAR_BRANCH_RANK = 1e-2  # the rank test next to a branch point the corrector did not locate
SAME_BRANCH_POINT = 1e-4  # branch points closer than this (max norm in x) are one
# the grid of level-pitch starts (theta 0, the touchdown angles over +-ANGLE_LIMIT): the
# symmetric bounds off the families through the pronk (narrow Newton basins near 1 rad where
# the stride turns to double stance need a grid step of ~0.02)
GRID_POINTS = 128
ANGLE_LIMIT = 1.45


def find_gaits(
    shape: Shape,
    apex_height: float,
    froude: float,
    pitch_rate: float = 0.0,
    *,
    starts: int = 24,
    seed: int = 0,
    tol: float = TOLERANCE,
) -> list[FixedPoint]:
    """All distinct passive gaits found, the pronk-connected one first.

    Starts: the pronk-connected solution; structured (either leg crossed) and random (theta,
    gamma_b, gamma_f) around the pronk's angles; the cells of a level-pitch grid of touchdown
    angles (one batched stride call) where all three residuals change sign. Families: the
    pitch-rate family of every solution not yet on a traced family is followed by arclength
    (through folds) over FAMILY_SPAN each side of the target, and Newton starts wherever it
    crosses the target pitch rate (the upper branches past folds); at each branch point of a
    family (det([dR/dx; t]) changes sign and the extended Jacobian is rank deficient; where
    the corrector cannot locate it, next to a pitchfork, the segment's nearer end with the
    looser NEAR_BRANCH_RANK) the family branching off is followed too (the asymmetric bounds
    off the symmetric ones), up to MAX_FAMILIES in all. Then for every solution its images:
    the mirror (x and time reversed, legs relabelled) and the body turned by pi (theta + pi,
    the legs swapped). Solutions are identified modulo 2 pi.
    """
    _check_shape(shape)
    search = _Search(shape, GaitTargets(apex_height, froude, pitch_rate), tol)
    first = find_gait(shape, apex_height, froude, pitch_rate, tol=tol)
    if first.ok:
        search.found.append(first)
    for u0 in _starts(pronk_angle(search.par, search.targets) or 0.3, starts, seed):
        search.add(u0)
    for u0 in _level_starts(search.par, search.targets):
        search.add(u0)
    search.follow_families()
    for fp in list(search.found):
        search.add(mirror(fp))
        search.add(turned(fp.unknowns))
    return search.found


class _Search:
    """The solutions found at one target and the families traced through them."""

    def __init__(self, shape: Shape, targets: GaitTargets, tol: float):
        self.shape, self.targets, self.tol = shape, targets, tol
        self.par = dyn.pack_parameters(shape.r, shape.p, shape.j)
        self.problem = fam._problem(shape, targets, "pitch_rate")
        self.found: list[FixedPoint] = []
        self.on_family: set[int] = set()  # indices of solutions on a traced family
        self.branch_points: list[np.ndarray] = []
        self.branch_starts: list[np.ndarray] = []

    def index(self, u) -> int | None:
        return next((q for q, f in enumerate(self.found) if _same(u, f.unknowns)), None)

    def add(self, u0) -> int | None:
        """The index of the solution Newton reaches from u0 (appended if new), or None."""
        q = self.index(u0)
        if q is not None:
            return q
        solved = newton(self.par, self.targets, u0, tol=self.tol)
        if not solved[1]:
            return None
        q = self.index(solved[0])
        if q is None:
            self.found.append(_finish(self.par, self.shape, self.targets, solved, True))
            q = len(self.found) - 1
        return q

    def follow_families(self) -> None:
        for _ in range(MAX_FAMILIES):
            x0 = self._next_start()
            if x0 is None:
                return
            self._trace(x0)

    def _next_start(self):
        if self.branch_starts:
            return self.branch_starts.pop(0)
        for q, fp in enumerate(self.found):
            if q not in self.on_family and not self._image_on_family(fp):
                self.on_family.add(q)
                return np.array([*fp.unknowns, self.targets.pitch_rate])
        return None

    def _image_on_family(self, fp: FixedPoint) -> bool:
        """The mirror or turned image of fp is on a traced family (so fp is on its image)."""
        images = (mirror(fp), turned(fp.unknowns))
        return any(q in self.on_family for q in (self.index(u) for u in images) if q is not None)

    def _trace(self, x0) -> None:
        w = self.targets.pitch_rate
        xs, ts, dets, _ = fam.both_ways(
            self.problem, x0, w - FAMILY_SPAN, w + FAMILY_SPAN, FAMILY_STEP, FAMILY_POINTS
        )
        for u0 in _crossings(xs, w):
            q = self.add(u0)
            if q is not None:
                self.on_family.add(q)
        for i in np.flatnonzero(np.sign(dets[:-1]) * np.sign(dets[1:]) < 0):
            self._branch(xs, ts, dets, i)

    def _branch(self, xs, ts, dets, i) -> None:
        """Locate the branch point between points i and i + 1 and queue the other family."""
        f0, f1 = dets[i], dets[i + 1]
        event = fam._locate(self.problem, "branch_point", xs[i], ts[i], xs[i + 1], f0, f1, 0.0)
        if event is not None:
            x_b, rank = np.array([*event.unknowns, event.value]), fam.BRANCH_RANK_TOLERANCE
        else:  # the corrector fails next to the branch point: the nearer end, a looser rank
            x_b, rank = xs[i if abs(f0) < abs(f1) else i + 1], NEAR_BRANCH_RANK
        if any(np.max(np.abs(x_b - b)) < SAME_BRANCH_POINT for b in self.branch_points):
            return
        self.branch_points.append(x_b)
        try:
            points = fam.other_branch(
                self.problem, x_b, ts[i], xs, BRANCH_STEP, "branch point", rank
            )
        except NoSolution:
            return  # det changes sign where the stride's phases change, not at a branch point
        if points:
            self.branch_starts.append(points[0])


def _crossings(xs: np.ndarray, w: float) -> list[np.ndarray]:
    """Unknowns interpolated where a family's points xs cross pitch rate w."""
    v, u = xs[:, 3], xs[:, :3]
    out = []
    for q in np.flatnonzero((v[:-1] - w) * (v[1:] - w) <= 0):
        if v[q + 1] != v[q]:
            out.append(u[q] + (w - v[q]) / (v[q + 1] - v[q]) * (u[q + 1] - u[q]))
    return out


def _starts(g: float, starts: int, seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    structured = [(0.0, g, -g), (0.0, -g, g), (0.1, g, g), (-0.1, g, g), (0.0, 1.5 * g, 0.5 * g)]
    out = [np.array(u) for u in structured]
    for _ in range(starts):
        signs = rng.choice([-1.0, 1.0], size=2, p=[0.3, 0.7])
        out.append(np.array([rng.normal(0.0, 0.15), *(signs * g * rng.uniform(0.6, 1.5, size=2))]))
    return out


def _level_starts(par, targets: GaitTargets) -> list[np.ndarray]:
    """Centres of the cells of a GRID_POINTS^2 grid of (gamma_b, gamma_f) at theta 0 where each
    residual changes sign between the cell's corners (no corner's stride failing)."""
    g = np.linspace(-ANGLE_LIMIT, ANGLE_LIMIT, GRID_POINTS)
    gb, gf = (a.ravel() for a in np.meshgrid(g, g, indexing="ij"))
    apex = np.zeros((len(gb), 4))
    apex[:] = (targets.apex_height, 0.0, targets.froude, targets.pitch_rate)
    rows = np.repeat(par[None], len(gb), axis=0)
    out, _, _, status, _, _ = map_apex(rows, apex, np.column_stack([gb, gf]), rtol=RTOL, atol=ATOL)
    res = out[:, 1:] - apex[:, 1:]  # theta, xdot, thetadot
    res[status != 0] = math.nan
    res = res.reshape(GRID_POINTS, GRID_POINTS, 3)
    corners = np.stack([res[:-1, :-1], res[1:, :-1], res[:-1, 1:], res[1:, 1:]])
    with np.errstate(invalid="ignore"):
        change = (corners.min(axis=0) < 0) & (corners.max(axis=0) > 0)  # NaN: no change
    centre = 0.5 * (g[:-1] + g[1:])
    return [np.array([0.0, centre[i], centre[j]]) for i, j in np.argwhere(change.all(axis=2))]


def turned(u) -> np.ndarray:
    """Unknowns of the same gait with the body turned by pi: the hips trade places, so the
    back leg's angle is the front's and the apex pitch is theta + pi (wrapped)."""
    return np.array([(u[0] + 2 * math.pi) % (2 * math.pi) - math.pi, u[2], u[1]])
