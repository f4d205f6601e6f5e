"""The machine's periodic bound found in the compiled model (robot/gait.py: Newton on the whole
apex state, continuation in leg mass) against the orbit found on MuJoCo itself (machine/
calibrate.py: Newton on MuJoCo strides in the torso's four unknowns, robot.xml's dt 1e-4), in
one run, CPU seconds and strides; at 0.5 % legs (both converge) and at 3 % (the compiled model
only: MuJoCo's calibration does not reach an orbit there).

    uv run python benchmarks/bench_machine_gait.py
"""

import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from quadbound.control import stride_controller  # noqa: E402
from quadbound.machine import calibrate as cb  # noqa: E402
from quadbound.machine.mjcf import mjcf_spec  # noqa: E402
from quadbound.machine.model import Machine  # noqa: E402
from quadbound.robot.description import HipLimits  # noqa: E402
from quadbound.robot.gait import machine_gait  # noqa: E402
from tests.robot._robot import LOSSES, description, template_gait  # noqa: E402


def _cpu(fn):
    c = time.process_time()
    out = fn()
    return out, time.process_time() - c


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


if __name__ == "__main__":
    main()
