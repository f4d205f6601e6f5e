"""The best designs evaluated on the machine model: legs with mass, the rotors' inertia, the
swing servo and the ground as robot.xml has them (robot/gait.py), in place of the template.

The template's grid ranks every shape (eq. 56 with the stride demand of design/checks.py: the
massless-leg gait, the swing's torque estimated). The ``count`` best with an active gait are then
evaluated on the machine model: its periodic bound at the design's leg mass, found from the
template's gait at that shape, with the rotor of the shape's best drive and the hips unlimited.
The orbit's stride demand per physical hip (RMS and peak torque, peak and RMS speed, the hips'
power) replaces the template's at that shape, every drive class is sized there again against
it (a drive too slow for the machine's swing drops out, a faster one may take its place) and the
index is ranked again. Shapes new among the best ``count``, or whose best drive changed, are
evaluated in turn, at most MAX_ROUNDS times (then the best ``count`` are evaluated without
ranking again, and one whose best drive that last sizing changed is evaluated once more with
that drive's rotor: design/search.py); a shape whose machine has no bound is infeasible there
(NO_MACHINE, its feasible evaluations moved). After each round the shapes not evaluated have
the template's demand scaled by the median ratio of the machine's to the template's over the
shapes evaluated (measured on the default design: RMS torque x1.00, peak x1.10, peak speed
x1.34), so they rank by what the machine would likely need and the ranking settles in a round
or two. Newton starts
from the nearest evaluated shape's orbit. The candidates' sheets carry the machine's demand
(design_point's ``demand``).

What stays the template's: the cost of locomotion (the index's cost term) and the rest of the
grid (measured at legs of 3 % per leg: an orbit costs ~0.17 s CPU from the template's start,
~30 compiled strides, ~0.1 s from a neighbouring shape's).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..robot.build import describe
from ..robot.gait import HipDemand, MachineGait, machine_gait
from .drives import _Drives
from .reasons import FEASIBLE, NO_MACHINE, REASONS
from .trade_offs import Ranking

MAX_ROUNDS = 10  # rankings evaluated again after a machine evaluation changed them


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
    index: int, drive: int, point, inputs: dict, near: MachineEvaluation | None = None
) -> MachineEvaluation:
    """The machine model's orbit of the robot ``point``'s sheet sizes (its fixed point the
    start), the hips unlimited; ``inputs`` the design's (DesignInputs.to_dict: the leg);
    ``near`` a neighbouring shape's evaluation, whose orbit Newton tries first."""
    fixed_point, _, sheet = point
    robot = describe({**sheet.to_dict(), "inputs": inputs})
    start = time.process_time()
    guess = near.gait if near is not None else None
    gait = machine_gait(robot, fixed_point, linearise=False, guess=guess)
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
) -> tuple[list, dict[int, MachineEvaluation]]:
    """The ``count`` best shapes after their machine evaluation (module docstring):
    ``choose(n)`` the n best with an active gait, [(index, point, P.I.)], best first, from
    ``drives`` as they now are; ``evaluate_at(index, drive, point, near)`` a
    MachineEvaluation (``near``: the nearest shape's orbit found so far, or None).
    ``drives``, ``counts`` and ``ranking.demand`` are updated in place. Returns the last
    choice and the evaluations by shape."""
    done: dict[int, MachineEvaluation] = {}

    def stale(chosen) -> list:
        return [
            (k, pt) for k, pt, _ in chosen if k not in done or done[k].drive != int(drives.best[k])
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
    before = ranking.resize(drives, rows, rho)
    demand.scale[:] = np.median(ratios, axis=0)
    _count(counts, ranking.resize(drives, rows, rho) - before)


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
    ranking: Ranking, drives: _Drives, counts: dict, rho: float, ev: MachineEvaluation
) -> None:
    """Shape ev.index sized again on its machine demand, or made infeasible without one."""
    k = ev.index
    before = ranking.resize(drives, k, rho)
    demand = ranking.demand
    if ev.ok and ev.demand is not None:
        d = ev.demand
        peak, rms = ranking.template_torques(k, ev.drive, rho)
        demand.machine[k] = (d.torque_rms, d.torque_peak, d.speed_peak, rms, peak)
        delta = ranking.resize(drives, k, rho) - before
    else:
        demand.solved[k] = False
        drives.payload[k], drives.best[k], drives.feasible_pairs[k] = math.nan, -1, 0
        delta = np.zeros_like(before)
        delta[FEASIBLE], delta[NO_MACHINE] = -before[FEASIBLE], before[FEASIBLE]
    _count(counts, delta)


def _count(counts: dict, delta) -> None:
    """``counts`` (by reason) moved by ``delta`` (by reason code)."""
    for code, n in enumerate(delta):
        counts[REASONS[code]] += int(n)
