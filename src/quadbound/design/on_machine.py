"""Every shape evaluated on the machine model: legs with mass, the rotors' inertia, the swing
servo and the ground as robot.xml has them (robot/gait.py), in place of the template.

The template's grid gives every shape its gait and a first ranking (eq. 56 with the stride
demand of design/checks.py: the massless-leg gait, the swing's torque estimated). Then:

1. The screen. Every shape with a gait and a feasible drive gets a ranking's orbit of the
   machine model (robot/gait's screen: Newton-Picard with strides at its coarse tolerance, the
   residual to 1e-4, the demand to ~3e-4), with the rotor of its best drive and the hips
   unlimited; the shapes run row by row of the grid (r up and down by turns), each Newton
   started from the orbit extrapolated through the last three of its row and with the last
   Jacobian, in SCREEN_PARTS forked processes. The orbit's stride demand per physical hip (RMS
   and peak torque, peak and RMS speed, the hips' power) replaces the template's there and every
   drive class is sized again against it (a drive too slow for the machine's swing drops out, a
   faster one may take its place). A shape whose screen finds no orbit keeps the template's
   demand scaled (below) and is not made infeasible: only a full evaluation decides that.
2. The best. The ``count`` best with an active gait are evaluated in full (the orbit to the
   model's own precision, from its screened orbit; where Newton fails, by continuation in leg
   mass), their drives sized again and the index ranked again; shapes new among the best, or
   whose best drive changed, are evaluated in turn, at most MAX_ROUNDS times (then the best
   ``count`` are evaluated without ranking again, and one whose best drive that last sizing
   changed is evaluated once more with that drive's rotor: design/search.py). A shape whose
   machine has no bound in full is infeasible there (NO_MACHINE, its feasible evaluations
   moved). After each round the shapes without a machine demand have the template's scaled by
   the median ratio of the machine's to the template's over the shapes evaluated (RMS torque,
   peak torque, peak speed). The candidates' sheets carry the machine's demand
   (design_point's ``demand``).

What stays the template's: the cost of locomotion (the index's cost term). Measured on the
default design (legs 3 %, 378 shapes screened): the screen 2167 strides in all, 4 a shape
along a row from its prediction (13 ms CPU, bench_machine_gait), more where a row starts or its
orbits turn; a full orbit ~0.1 s CPU from the template's start, ~0.04 s from a neighbouring
shape's.
"""

from __future__ import annotations

import os
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterRangeWarning
from ..jit import can_fork, run_in_processes
from ..robot.build import describe
from ..robot.gait import HipDemand, MachineGait, extrapolated, machine_gait
from .drives import _Drives
from .reasons import NO_MACHINE, REASONS
from .trade_offs import Ranking

MAX_ROUNDS = 10  # rankings evaluated again after a machine evaluation changed them
SCREEN_PARTS = min(os.cpu_count() or 1, 4)  # forked processes screening the grid
SCREEN_TIMEOUT = 1800.0  # s per part (the default grid: ~10 s CPU in all)
# a screen's Newton starts from the polynomial through its row's last orbits (quadratic: on the
# default design 2167 strides in all, linear through two 2454)
ROW_POINTS = 3


@dataclass(frozen=True)
class MachineEvaluation:
    """One shape on the machine model: its flat grid index and (r, p, j), the drive class
    whose rotor the orbit had (and its motor), the orbit's status and leg mass reached (per
    physical leg), its demand (None without an orbit; dimensionless, design's ``si`` in SI),
    the compiled strides run and the CPU seconds."""

    index: int
    shape: tuple[float, float, float]
    drive: int
    motor: str
    si: tuple[float, float, float]  # the robot's mass kg, leg length m, gravity m/s^2
    status: str
    leg_mass: float
    demand: HipDemand | None
    strides: int
    seconds: float
    path: tuple = ()  # robot/gait.MachineGait.path: (leg mass, Newton iterations, residual)
    gait: MachineGait | None = None  # the orbit (a neighbour's start)
    screened: bool = False  # a ranking's orbit (robot/gait's screen), not the sheet's

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def to_dict(self) -> dict:
        d = self.demand
        r, p, j = self.shape
        return {
            "r": r,
            "p": p,
            "j": j,
            "motor": self.motor,
            "status": self.status,
            "leg_mass": self.leg_mass,
            "strides": self.strides,
            "seconds": self.seconds,
            "path": [list(p) for p in self.path],
            "demand_si": None if d is None else d.si(*self.si),
            "screened": self.screened,
        }

    def line(self) -> str:
        """One line for the terminal."""
        r, p, _ = self.shape
        where = f"machine model: r {r:g}, p {p:g} with {self.motor}"
        if not self.ok or self.demand is None:
            return f"{where}: no orbit ({self.status}; {self.seconds:.1f} s)"
        d = self.demand.si(*self.si)
        return (
            f"{where}: orbit in {self.strides} strides ({self.seconds:.1f} s); per hip RMS "
            f"/ peak torque {d['torque_rms']:.4g} / {d['torque_peak']:.4g} N m, peak speed "
            f"{d['speed_peak']:.4g} rad/s"
        )


def evaluate(
    index: int,
    drive: int,
    point,
    inputs: dict,
    near: MachineEvaluation | MachineGait | None = None,
    screen: bool = False,
) -> MachineEvaluation:
    """The machine model's orbit of the robot ``point``'s sheet sizes (its fixed point the
    start), the hips unlimited; ``inputs`` the design's (DesignInputs.to_dict: the leg);
    ``near`` a neighbouring shape's evaluation (or a predicted orbit), whose orbit Newton tries
    first; ``screen``: a ranking's orbit (robot/gait.machine_gait's screen)."""
    fixed_point, _, sheet = point
    start = time.process_time()
    guess = near.gait if isinstance(near, MachineEvaluation) else near
    with warnings.catch_warnings():  # the design states its grid's range (outside_paper_range)
        warnings.simplefilter("ignore", ParameterRangeWarning)
        robot = describe({**sheet.to_dict(), "inputs": inputs})
        gait = machine_gait(robot, fixed_point, linearise=False, guess=guess, screen=screen)
    return MachineEvaluation(
        index,
        (sheet.r, sheet.p, sheet.j),
        drive,
        sheet.motor,
        (robot.mass, robot.leg_length, robot.gravity),
        gait.status,
        gait.leg_mass,
        gait.demand if gait.ok else None,
        gait.strides,
        time.process_time() - start,
        gait.path,
        gait,
        screen,
    )


def best_on_machine(
    ranking: Ranking,
    drives: _Drives,
    counts: dict,
    rho: float,
    choose: Callable[[int], list],
    evaluate_at: Callable[[int, int, tuple, MachineEvaluation | None], MachineEvaluation],
    count: int,
    progress=None,
    screen_at: Callable[[int, MachineEvaluation | MachineGait | None], MachineEvaluation]
    | None = None,
) -> tuple[list, dict[int, MachineEvaluation]]:
    """The ``count`` best shapes after their machine evaluation (module docstring):
    ``choose(n)`` the n best with an active gait, [(index, point, P.I.)], best first, from
    ``drives`` as they now are; ``evaluate_at(index, drive, point, near)`` a
    MachineEvaluation (``near``: the nearest shape's orbit found so far, or None);
    ``screen_at(index, near)`` where given: first every shape a ranking's orbit
    (:func:`screen_every_shape`), each sized again on it, the best then evaluated in full.
    ``drives``, ``counts`` and ``ranking.demand`` are updated in place. Returns the last
    choice and the evaluations by shape (the screened shapes' where not evaluated in full)."""
    done: dict[int, MachineEvaluation] = {}
    if screen_at is not None:
        done, failed = screen_every_shape(ranking, drives, counts, rho, screen_at)
        if progress is not None:
            progress(_screen_line(done, failed))

    def stale(chosen) -> list:
        return [
            (k, pt)
            for k, pt, _ in chosen
            if k not in done or done[k].screened or done[k].drive != int(drives.best[k])
        ]

    def run(todo) -> None:
        for k, point in todo:
            ev = evaluate_at(k, int(drives.best[k]), point, _nearest(ranking, k, done))
            done[k] = ev
            _apply(ranking, drives, counts, rho, ev)
            if progress is not None:
                progress(ev.line())

    chosen = choose(count)
    for _ in range(MAX_ROUNDS):
        todo = stale(chosen)
        if not todo:
            break
        run(todo)
        _rescale(ranking, drives, counts, rho, done)
        chosen = choose(count)
    run(stale(chosen))  # the rounds ran out: the best evaluated, not ranked again
    return [c for c in chosen if done[c[0]].ok], done


# the grid's inputs other than r: one value of each makes a row of :func:`screen_order`
_ROW_INPUTS = ("j", "apex_height", "froude", "pitch_rate", "p")


def screen_order(flat: dict, shapes) -> list[int]:
    """``shapes`` (indices into the grid's ``flat`` inputs) row by row of the grid, r up and
    down by turns, so that each shape follows a neighbour."""
    rows: dict[tuple, list[int]] = {}
    for k in shapes:
        rows.setdefault(_row(flat, k), []).append(int(k))
    order: list[int] = []
    for i, key in enumerate(sorted(rows)):
        row = sorted(rows[key], key=lambda k: flat["r"][k])
        order += row[::-1] if i % 2 else row
    return order


def _row(flat: dict, k: int) -> tuple:
    return tuple(float(flat[n][k]) for n in _ROW_INPUTS if n in flat)


def screen_every_shape(
    ranking: Ranking,
    drives: _Drives,
    counts: dict,
    rho: float,
    screen_at: Callable[[int, MachineEvaluation | MachineGait | None], MachineEvaluation],
    parts: int | None = None,
) -> tuple[dict[int, MachineEvaluation], list[str]]:
    """Every shape with a gait and a feasible drive, a ranking's orbit (robot/gait's screen,
    with its best drive's rotor), in :func:`screen_order` split into ``parts`` runs of rows,
    each in a forked process (here where none can be forked; ``parts`` default SCREEN_PARTS),
    which also sizes its shapes' drives again on their orbits' demand: ``drives``, ``counts``
    and ``ranking.demand`` updated here. Returns the evaluations by shape and why a part
    failed (its shapes then not screened)."""
    shapes = np.flatnonzero(ranking.demand.solved & (np.asarray(drives.best) >= 0))
    order = screen_order(ranking.flat, shapes)
    parts = SCREEN_PARTS if parts is None else parts
    if not can_fork() or parts < 2:
        outcomes = [("ok", _screen_part(ranking, rho, order, screen_at))]
    else:
        cuts = np.array_split(np.asarray(order, np.int64), parts)
        outcomes = run_in_processes(
            lambda run: _screen_part(ranking, rho, run, screen_at),
            [c.tolist() for c in cuts if c.size],
            parts,
            SCREEN_TIMEOUT,
        )
    found: dict[int, MachineEvaluation] = {}
    failed = []
    for kind, value in outcomes:
        if kind != "ok":
            failed.append(str(value))
            continue
        part, rows, some = value
        found.update(part)
        _machine_demand(ranking, rho, part.values())  # (a forked part set its own copy's)
        if rows.size:
            _put(drives, counts, rows, some)
    return found, failed


def _screen_part(ranking: Ranking, rho: float, order, screen_at):
    """The shapes ``order`` screened (:func:`_screen_run`) and those with an orbit sized again
    on its demand: (the evaluations, those shapes, their drives: Ranking.sized)."""
    found = _screen_run(ranking, order, screen_at)
    rows = _machine_demand(ranking, rho, found.values())
    return found, rows, ranking.sized(rows, rho) if rows.size else None


def _screen_run(ranking: Ranking, order, screen_at) -> dict[int, MachineEvaluation]:
    """The shapes ``order`` screened one after the other: Newton starts from the orbit
    extrapolated through the last ROW_POINTS of its row (robot/gait.extrapolated; two at least),
    else from the nearest shape's orbit found so far (or the template's start)."""
    flat = ranking.flat
    found: dict[int, MachineEvaluation] = {}
    line: list[tuple] = []  # (r, orbit, row) of the orbits found so far in this row
    for k in order:
        if line and line[-1][2] != _row(flat, k):
            line = []
        near: MachineEvaluation | MachineGait | None = _nearest(ranking, k, found)
        if len(line) >= 2:
            near = extrapolated([(r, g) for r, g, _ in line[-ROW_POINTS:]], flat["r"][k])
        ev = found[k] = screen_at(k, near)
        if ev.ok and ev.gait is not None:
            line.append((float(flat["r"][k]), ev.gait, _row(flat, k)))
    return found


def _screen_line(screened: dict[int, MachineEvaluation], failed: list[str]) -> str:
    """One line for the terminal: the shapes screened, those without an orbit, the time, the
    parts that failed."""
    ok = [ev for ev in screened.values() if ev.ok]
    seconds = sum(ev.seconds for ev in screened.values())
    strides = sum(ev.strides for ev in screened.values())
    missing = len(screened) - len(ok)
    return (
        f"machine model: every shape screened, {len(ok)} of {len(screened)} with an orbit "
        f"({strides} strides, {seconds:.1f} s CPU)"
        + (
            f"; {missing} without one keep the template's demand, scaled, until they rank "
            "among the best (then evaluated in full)"
            if missing
            else ""
        )
        + "".join(f"; a part of the grid not screened: {why}" for why in failed)
    )


def _rescale(ranking: Ranking, drives: _Drives, counts: dict, rho: float, done: dict) -> None:
    """The template's demand at the shapes not evaluated scaled by the median ratio of the
    machine's to the template's at those evaluated (RMS and peak torque, peak speed), and
    their drives sized again: the shapes not evaluated then rank by what the machine would
    likely need, not by the template's (lower) estimate."""
    demand = ranking.demand
    m = demand.machine
    ok = [ev.index for ev in done.values() if ev.ok]
    if not ok:
        return
    ratios = np.stack([m[ok, 0] / m[ok, 3], m[ok, 1] / m[ok, 4], m[ok, 2] / demand.omega[ok]], 1)
    rows = np.flatnonzero(demand.solved & ~np.isfinite(m[:, 0]))
    before = drives.shape_counts[rows].sum(axis=0)
    demand.scale[:] = np.median(ratios, axis=0)
    _count(counts, ranking.resize(drives, rows, rho) - before)


def orbit_record(ev: MachineEvaluation | None) -> dict | None:
    """The orbit of evaluation ``ev`` as a start for another solve (design.json's
    machine_orbit_start: verify's Newton starts there), None without one."""
    if ev is None or not ev.ok or ev.gait is None:
        return None
    return ev.gait.start_record()


def _nearest(ranking: Ranking, k: int, done: dict) -> MachineEvaluation | None:
    """The evaluated shape with an orbit nearest shape ``k`` (in r and 10 p), or None."""
    flat = ranking.flat
    found = [ev for ev in done.values() if ev.ok and ev.gait is not None]
    if not found:
        return None
    return min(
        found,
        key=lambda ev: (
            abs(flat["r"][ev.index] - flat["r"][k]) + 10.0 * abs(flat["p"][ev.index] - flat["p"][k])
        ),
    )


def _apply(
    ranking: Ranking, drives: _Drives, counts: dict, rho: float, *evs: MachineEvaluation
) -> None:
    """The shapes ``evs`` evaluated sized again on their machine demand (in one sizing), or
    made infeasible without one."""
    rows = _machine_demand(ranking, rho, evs)
    if rows.size:
        _put(drives, counts, rows, ranking.sized(rows, rho))
    failed = np.array([ev.index for ev in evs if not (ev.ok and ev.demand is not None)], np.int64)
    if failed.size:
        ranking.demand.solved[failed] = False
        drives.reject(failed, NO_MACHINE, counts)


def _machine_demand(ranking: Ranking, rho: float, evs) -> np.ndarray:
    """The machine's demand of the evaluations ``evs`` with one, into ``ranking.demand`` (with
    the template's torques at the same drive, their ratio's reference); returns their shapes."""
    demand = ranking.demand
    ok = [ev for ev in evs if ev.ok and ev.demand is not None]
    for ev in ok:
        d = ev.demand
        peak, rms = ranking.template_torques(ev.index, ev.drive, rho)
        demand.machine[ev.index] = (d.torque_rms, d.torque_peak, d.speed_peak, rms, peak)
    return np.array([ev.index for ev in ok], np.int64)


def _put(drives: _Drives, counts: dict, rows: np.ndarray, some: _Drives) -> None:
    """``some`` (Ranking.sized at ``rows``) into ``drives``, ``counts`` moved by the change."""
    before = drives.shape_counts[rows].sum(axis=0)
    _count(counts, drives.put(rows, some) - before)


def _count(counts: dict, delta) -> None:
    """``counts`` (by reason) moved by ``delta`` (by reason code)."""
    for code, n in enumerate(delta):
        counts[REASONS[code]] += int(n)
