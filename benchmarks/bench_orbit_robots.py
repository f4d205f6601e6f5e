"""Newton-Picard (robot/orbit.newton_picard) from the template's start over 25 robots: legs of
0.5, 1, 3, 5 and 8 % of the robot per leg, each at leg stiffness r 20, 24, 25, 26 and 30 about
the default shape (r 25, p 0.25), the machine's start as machine_gait builds it. Per variant:
the CPU time summed over the robots (each solve the least of --repeats runs, the robots and the
variants interleaved, so that the host's changing load hits every variant alike), the strides,
the right-hand sides the strides evaluated (the cost without the host's noise: the CPU sums of
two runs can differ by a third) and the failures, and each robot's strides (F: no orbit). The
numbers behind robot/orbit.py's measured choices (the far phase, the trial retries, the first
far step).

A variant sets module attributes of robot/orbit.py for its solves, e.g. the first far step at
full length against halved:

    uv run python benchmarks/bench_orbit_robots.py \\
        --variant '{"FAR_FIRST_HALVINGS": 0}' --variant '{"FAR_FIRST_HALVINGS": 1}'

(no --variant: the tree as it is). The CPU sums compare only within one run. LEVELS is
derived from FAR_TOL, COARSE_TOL and TOL at import: a variant of a level's tolerance or step
gives LEVELS itself, e.g. '{"LEVELS": [[1e-5, 1e-3], [1e-7, 1e-4], [1e-10, 1e-6]]}'.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from quadbound import find_gait  # noqa: E402
from quadbound.robot import _layout as lay  # noqa: E402
from quadbound.robot import gait as G  # noqa: E402
from quadbound.robot import orbit as O  # noqa: E402
from quadbound.robot.dynamics import parameters  # noqa: E402
from quadbound.robot.template import template_law, template_swing  # noqa: E402
from tests.robot._robot import SHAPE, description, template_gait  # noqa: E402

LEGS = (0.005, 0.01, 0.03, 0.05, 0.08)
STIFFNESS = (20.0, 24.0, 25.0, 26.0, 30.0)


def robots():
    """[(leg, r, p, start state, inputs)]: the 25 robots' parameters and template starts."""
    fp, _, _ = template_gait()
    rows = []
    for leg in LEGS:
        base = description(leg)
        for r in STIFFNESS:
            desc = replace(base, leg_stiffness=base.leg_stiffness * r / SHAPE.r)
            guess = (fp.theta_apex, fp.gamma_back, fp.gamma_front)
            f = find_gait(replace(SHAPE, r=r), 1.2, 1.5, 1.0, guess=guess)
            law = template_law(f, desc.losses)
            p = parameters(desc, f.stride_time)
            s, u = G.machine_start(p, law, template_swing(desc.shape, law.apex, law.inputs))
            rows.append((leg, r, p, s, u))
    return rows


class _Evaluations:
    """orbit.py's machine_strides, counting the right-hand sides its strides evaluated (the
    strides' own count, dynamics.MachineStride.evaluations: the cost without the host's noise)."""

    def __init__(self):
        self.strides, self.count = O.machine_strides, 0

    def __call__(self, p, states, inputs, tol):
        s1, out = self.strides(p, states, inputs, tol)
        self.count += int(out[:, lay.O_EVALUATIONS].sum())
        return s1, out


def run(variants: list[dict], repeats: int) -> list[dict]:
    cases = robots()
    counter = O.machine_strides = _Evaluations()
    default = {name: getattr(O, name) for v in variants for name in v}
    O.newton_picard(*cases[0][2:])  # compile (or load the cache)
    n = (len(variants), len(cases))
    cpu, strides, ok = np.full(n, math.inf), np.zeros(n, int), np.ones(n, bool)
    evaluations = np.zeros(n, int)
    for _ in range(repeats):
        for j, (_, _, p, s, u) in enumerate(cases):
            for i, variant in enumerate(variants):
                for name, value in {**default, **variant}.items():
                    setattr(O, name, value)
                c, counter.count = time.process_time(), 0
                solve = O.newton_picard(p, s, u)
                cpu[i, j] = min(cpu[i, j], time.process_time() - c)
                evaluations[i, j] = counter.count
                strides[i, j], ok[i, j] = solve.strides, solve.converged
    for name, value in default.items():
        setattr(O, name, value)
    O.machine_strides = counter.strides
    return [
        {
            "variant": variant,
            "cpu_ms": 1e3 * float(cpu[i].sum()),
            "strides": int(strides[i].sum()),
            "evaluations": int(evaluations[i].sum()),
            "failed": int((~ok[i]).sum()),
            "per_robot": [
                int(k) if good else None for k, good in zip(strides[i], ok[i], strict=True)
            ],
        }
        for i, variant in enumerate(variants)
    ]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variant", action="append", type=json.loads, default=[])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    rows = run(args.variant or [{}], args.repeats)
    print(f"legs {LEGS} x r {STIFFNESS} from the template's start, best of {args.repeats}")
    for row in rows:
        each = " ".join("F" if k is None else str(k) for k in row["per_robot"])
        print(f"{json.dumps(row['variant'])}: {row['cpu_ms']:.0f} ms CPU, {row['strides']} "
              f"strides, {row['evaluations'] / 1e6:.3f} M right-hand sides, {row['failed']} "
              f"failed; {each}")  # fmt: skip
    if len(rows) > 1:
        base = rows[0]["cpu_ms"]
        print("CPU / the first variant's:", [round(r["cpu_ms"] / base, 3) for r in rows])


if __name__ == "__main__":
    main()
