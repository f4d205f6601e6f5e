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
evaluated in turn, at most MAX_ROUNDS times; a shape whose machine has no bound is infeasible
there (NO_MACHINE, its feasible evaluations moved). The candidates' sheets then carry the
machine's demand (design_point's ``demand``).

What stays the template's: the cost of locomotion (the index's cost term) and the rest of the
grid (measured: an orbit costs ~1-2 s at legs of 3 % per leg, ~80 compiled strides).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..robot.build import describe
from ..robot.gait import HipDemand, machine_gait
from .drives import _Drives
from .reasons import FEASIBLE, NO_MACHINE, REASONS
from .trade_offs import Ranking

MAX_ROUNDS = 4  # rankings evaluated again after a machine evaluation changed them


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

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def to_dict(self) -> dict:
        d = self.demand
        r, p, j = self.shape
        return {"r": r, "p": p, "j": j, "motor": self.motor, "status": self.status,
                "leg_mass": self.leg_mass, "strides": self.strides, "seconds": self.seconds,
                "path": [list(p) for p in self.path],
                "demand_si": None if d is None else d.si(*self.si)}  # fmt: skip

    def line(self) -> str:
        """One line for the terminal."""
        r, p, _ = self.shape
        where = f"machine model: r {r:g}, p {p:g} with {self.motor}"
        if not self.ok or self.demand is None:
            return f"{where}: no orbit ({self.status}; {self.seconds:.1f} s)"
        d = self.demand.si(*self.si)
        return (f"{where}: orbit in {self.strides} strides ({self.seconds:.1f} s); per hip RMS "
                f"/ peak torque {d['torque_rms']:.4g} / {d['torque_peak']:.4g} N m, peak speed "
                f"{d['speed_peak']:.4g} rad/s")  # fmt: skip


def evaluate(index: int, drive: int, point, inputs: dict) -> MachineEvaluation:
    """The machine model's orbit of the robot ``point``'s sheet sizes (its fixed point the
    start), the hips unlimited; ``inputs`` the design's (DesignInputs.to_dict: the leg)."""
    fixed_point, _, sheet = point
    robot = describe({**sheet.to_dict(), "inputs": inputs})
    start = time.process_time()
    gait = machine_gait(robot, fixed_point, linearise=False)
    return MachineEvaluation(
        index, (sheet.r, sheet.p, sheet.j), drive, sheet.motor,
        (robot.mass, robot.leg_length, robot.gravity), gait.status, gait.leg_mass,
        gait.demand if gait.ok else None, gait.strides, time.process_time() - start, gait.path,
    )  # fmt: skip


def best_on_machine(
    ranking: Ranking,
    drives: _Drives,
    counts: dict,
    rho: float,
    choose: Callable[[int], list],
    evaluate_at: Callable[[int, int, tuple], MachineEvaluation],
    count: int,
    progress=None,
) -> tuple[list, dict[int, MachineEvaluation]]:
    """The ``count`` best shapes after their machine evaluation (module docstring):
    ``choose(n)`` the n best with an active gait, [(index, point, P.I.)], best first, from
    ``drives`` as they now are; ``evaluate_at(index, drive, point)`` a MachineEvaluation.
    ``drives``, ``counts`` and ``ranking.demand`` are updated in place. Returns the last
    choice and the evaluations by shape."""
    done: dict[int, MachineEvaluation] = {}
    chosen = choose(count)
    for _ in range(MAX_ROUNDS):
        todo = [(k, pt) for k, pt, _ in chosen
                if k not in done or done[k].drive != int(drives.best[k])]  # fmt: skip
        if not todo:
            break
        for k, point in todo:
            ev = evaluate_at(k, int(drives.best[k]), point)
            done[k] = ev
            _apply(ranking, drives, counts, rho, ev)
            if progress is not None:
                progress(ev.line())
        chosen = choose(count)
    return chosen, done


def _apply(ranking: Ranking, drives: _Drives, counts: dict, rho: float,
           ev: MachineEvaluation) -> None:  # fmt: skip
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
    for code, n in enumerate(delta):
        counts[REASONS[code]] += int(n)
