"""The compiled machine stride (quadbound.robot.dynamics) against MuJoCo's stride of the same
robot (robot.xml from the same description, run.py's runner and servo), in one run: CPU time
per stride and their ratio (issue 22 asks >= 100x at the agreement of tests/robot: MuJoCo at
dt 2.5e-5 s, where its stride is within 2e-3 of the model's at 0.5 % legs; the model at tol
1e-6, 1e-8 and 1e-10, each against its own stride at 1e-12).

    uv run python benchmarks/bench_machine_stride.py
"""

import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from quadbound.machine.mjcf import mjcf_spec  # noqa: E402
from quadbound.machine.model import Machine, relative_error  # noqa: E402
from quadbound.machine.run import run  # noqa: E402
from quadbound.robot import dynamics as dyn  # noqa: E402
from quadbound.robot.description import HipLimits  # noqa: E402
from tests.robot._robot import description, machine_start, template_gait  # noqa: E402


def main(leg=0.005, dt=2.5e-5, repeats=3):
    gait = template_gait()
    fp, law, timing = gait
    desc = description(leg)
    p, s0, u = machine_start(desc, gait)
    dyn.machine_stride(p, s0, u, 1e-8)  # compile (or load the cache), both entries
    dyn.machine_strides(p, s0, u, 1e-8)
    inf = math.inf
    machine = Machine(mjcf_spec(desc, timestep=dt).compile())
    mj_times, apex = [], None
    for _ in range(repeats):
        c = time.process_time()
        r = run(machine, law, 1, HipLimits(inf, inf, inf, inf), law.torque_sign,
                stride_time=fp.stride_time, timing=timing, swing="profile")  # fmt: skip
        mj_times.append(time.process_time() - c)
        apex = np.asarray(r.apexes[-1])
    mj = float(np.median(mj_times))
    print(f"MuJoCo stride (dt {dt:g} s, {r.steps} steps): {1e3 * mj:.1f} ms CPU")
    exact = dyn.machine_stride(p, s0, u, 1e-12).apex
    for tol in (1e-6, 1e-8, 1e-10):
        n = 20
        states, inputs = np.tile(s0, (n, 1)), np.tile(u, (n, 1))
        c = time.process_time()
        _, out = dyn.machine_strides(p, states, inputs, tol)
        per = (time.process_time() - c) / n
        one = dyn.machine_stride(p, s0, u, tol)
        print(
            f"machine stride tol {tol:g}: {1e3 * per:.2f} ms CPU ({one.steps} steps), "
            f"ratio {mj / per:.1f}x, apex vs MuJoCo {relative_error(one.apex, apex):.2e}, "
            f"vs tol 1e-12 {relative_error(one.apex, exact):.1e}"
        )


if __name__ == "__main__":
    main()
