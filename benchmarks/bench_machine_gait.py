"""The machine's periodic bound found in the compiled model (robot/gait.py: Newton on the whole
apex state, continuation in leg mass) against the orbit found on MuJoCo itself (machine/
calibrate.py: Newton on MuJoCo strides in the torso's four unknowns, robot.xml's dt 1e-4), in
one run, CPU seconds and strides; at 0.5 % legs (both converge) and at 3 % (the compiled model
only: MuJoCo's calibration does not reach an orbit there). Then the orbit without its
linearisation (what the design evaluates per shape) at legs of 3 % for three leg stiffnesses
around the default shape: from the template's start and from the neighbouring shape's orbit
(the design's start once one shape is evaluated), the median over the three of each solve's
CPU time, the least of ROUNDS runs SPREAD seconds apart (issue 22 asks <= 50 ms from the
template's guess). Then
the design's screen along a row of shapes against the full orbit from the row's last shape.
Last, Newton-Picard (the orbit's first try) against Newton on all the unknowns from the same
start.

    uv run python benchmarks/bench_machine_gait.py
"""

import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from quadbound import find_gait  # noqa: E402
from quadbound.control import stride_controller  # noqa: E402
from quadbound.machine import calibrate as cb  # noqa: E402
from quadbound.machine.mjcf import mjcf_spec  # noqa: E402
from quadbound.machine.model import Machine  # noqa: E402
from quadbound.robot.description import HipLimits  # noqa: E402
from quadbound.robot.gait import machine_gait  # noqa: E402
from tests.robot._robot import LOSSES, SHAPE, description, template_gait  # noqa: E402


def _cpu(fn, repeats=1):
    """``fn()`` and its CPU seconds, the least of ``repeats`` runs (the host's other load only
    adds: the least is the solve's own cost)."""
    best = math.inf
    for _ in range(repeats):
        c = time.process_time()
        out = fn()
        best = min(best, time.process_time() - c)
    return out, best


# the neighbours' solves are timed in ROUNDS over all of them, SPREAD wall seconds apart: this
# host's speed moves in phases of seconds (the same solves, the same strides, read 40 ms and
# 65-98 ms a second later; back-to-back repeats fall in one phase), so the least of rounds
# spread over ~10 s is the solve's own cost (measured: 39-41 ms in four runs whose rounds read
# 39-75)
ROUNDS, SPREAD = 6, 2.0


def main():
    fp, template, timing = template_gait()
    free = HipLimits(math.inf, math.inf, math.inf, math.inf)
    machine_gait(description(0.005), fp)  # compile (or load the cache)
    for leg in (0.005, 0.03):
        desc = description(leg)
        g, t_model = _cpu(lambda d=desc: machine_gait(d, fp, step=0.0125))
        per = 1e3 * t_model / g.strides
        print(f"legs {leg:g}: compiled model {t_model:.2f} s CPU, {g.strides} strides, "
              f"{per:.1f} ms/stride, residual {g.residual:.1e} ({g.status})")  # fmt: skip
        if leg > 0.005:
            continue
        machine = Machine(mjcf_spec(desc).compile())
        law = stride_controller(fp, LOSSES, torque_limit=math.inf)
        sign, T = template.torque_sign, fp.stride_time

        def on_mujoco(m=machine, law=law, sign=sign, T=T):
            return cb.calibrate(m, law, free, sign, T, timing, torque_limit=math.inf)

        cal, t_mj = _cpu(on_mujoco)
        print(f"legs {leg:g}: MuJoCo calibration {t_mj:.2f} s CPU, {cal.strides} strides; "
              f"ratio {t_mj / t_model:.1f}x")  # fmt: skip
    neighbours(fp)
    screened_row(fp)
    newton_picard_against_full_newton(fp)


def neighbours(fp, leg=0.03, stiffness=(24.0, 25.0, 26.0)):
    """The orbit (no linearisation) of three shapes, from the template and from a neighbour."""
    from dataclasses import replace

    base = description(leg)
    near = machine_gait(base, fp, linearise=False)
    solves = {"template": [], "neighbour": []}
    for r in stiffness:
        desc = replace(base, leg_stiffness=base.leg_stiffness * r / SHAPE.r)
        shape = replace(SHAPE, r=r)
        fp_r = find_gait(shape, 1.2, 1.5, 1.0, guess=(fp.theta_apex, fp.gamma_back,
                                                         fp.gamma_front))  # fmt: skip
        for how, guess in (("template", None), ("neighbour", near)):
            solves[how].append(lambda d=desc, f=fp_r, q=guess: machine_gait(
                d, f, linearise=False, guess=q))  # fmt: skip
    rows = {how: [(math.inf, 0, "")] * len(stiffness) for how in solves}
    for k in range(ROUNDS):
        if k:
            time.sleep(SPREAD)
        for how, fns in solves.items():
            for i, solve in enumerate(fns):
                g, t = _cpu(solve)
                rows[how][i] = (min(t, rows[how][i][0]), g.strides, g.status)
    for how, got in rows.items():
        times = [t for t, _, _ in got]
        print(f"legs {leg:g}, r {stiffness}: from the {how}: median {1e3 * np.median(times):.0f} "
              f"ms CPU; strides {[n for _, n, _ in got]}; {[s for _, _, s in got]}")  # fmt: skip


ROW = tuple(float(r) for r in range(20, 31))  # the screen's row: r 20-30


def screened_row(fp, leg=0.03, stiffness=ROW):
    """The design's screen along a row of shapes (design/on_machine.py: every shape, a
    ranking's orbit, each Newton from the orbit extrapolated through the last two): CPU per
    shape after the row's first and the strides, against the full orbit from a neighbour (the
    design's evaluation before the screen); the screen's largest demand error to the full."""
    from dataclasses import replace

    from quadbound.robot.gait import extrapolated

    base, fps, f = description(leg), {}, fp
    for r in stiffness:
        f = fps[r] = find_gait(replace(SHAPE, r=r), 1.2, 1.5, 1.0,
                               guess=(f.theta_apex, f.gamma_back, f.gamma_front))  # fmt: skip
    got: dict[str, list] = {"screen": [], "full": []}
    orbits: dict[str, list] = {"screen": [], "full": []}
    for how in got:
        line: list = []
        for r in stiffness:
            desc = replace(base, leg_stiffness=base.leg_stiffness * r / SHAPE.r)
            guess = line[-1] if line else None
            if how == "screen" and len(line) >= 2:
                known = list(zip(stiffness, line, strict=False))[-3:]
                guess = extrapolated(known, r)
            g, t = _cpu(lambda d=desc, q=guess, f=fps[r], s=how == "screen": machine_gait(
                d, f, linearise=False, guess=q, screen=s))  # fmt: skip
            line.append(g)
            got[how].append((t, g.strides))
        orbits[how] = line
    err = max(
        abs(getattr(a.demand, n) / getattr(b.demand, n) - 1.0)
        for a, b in zip(orbits["screen"], orbits["full"], strict=True)
        for n in ("torque_rms", "torque_peak", "speed_peak")
    )
    for how, rows in got.items():
        times = [t for t, _ in rows[1:]]
        print(f"legs {leg:g}, a row r {stiffness[0]:g}-{stiffness[-1]:g}, {how} from the "
              f"row's last: median {1e3 * np.median(times):.0f} ms CPU a shape; strides "
              f"{[n for _, n in rows]}")  # fmt: skip
    ratio = np.median([t for t, _ in got["full"][1:]]) / np.median(
        [t for t, _ in got["screen"][1:]]
    )
    print(f"screen {ratio:.1f}x faster; its largest demand error to the full orbit {err:.1e}")


def newton_picard_against_full_newton(fp, legs=(0.005, 0.03)):
    """Newton-Picard (robot/orbit.newton_picard, the orbit's first try) against Newton on all 25
    unknowns (full_newton) from the same start, CPU time and strides, and their ratio."""
    from quadbound.robot import gait as G
    from quadbound.robot import orbit as O
    from quadbound.robot.dynamics import parameters
    from quadbound.robot.template import template_law, template_swing

    for leg in legs:
        desc = description(leg)
        law = template_law(fp, desc.losses)
        p = parameters(desc, fp.stride_time)
        s, u = G.machine_start(p, law, template_swing(desc.shape, law.apex, law.inputs))
        picard, t1 = _cpu(lambda p=p, s=s, u=u: O.newton_picard(p, s, u))
        full, t2 = _cpu(lambda p=p, s=s, u=u: O.full_newton(p, s, u))
        same = float(np.max(np.abs(picard.state[O.STATE] - full.state[O.STATE])))
        (np_res, n1), (fn_res, n2) = (picard.result, picard.strides), (full.result, full.strides)
        print(f"legs {leg:g}: Newton-Picard {1e3 * t1:.0f} ms, {n1} strides "
              f"({np_res.converged}); full Newton {1e3 * t2:.0f} ms, {n2} strides "
              f"({fn_res.converged}); ratio {t2 / t1:.1f}x; orbits apart {same:.1e}")  # fmt: skip


if __name__ == "__main__":
    main()
