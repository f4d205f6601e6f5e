"""The compiled machine stride (quadbound.robot.dynamics) against MuJoCo's stride of the same
robot (robot.xml from the same description, run.py's runner and servo), in one run: CPU time
per stride and their ratio at each of issue 22's leg masses (0.5, 3 and 8 % per leg; the issue
asks >= 100x at the agreement of tests/robot/test_agreement.py: MuJoCo at the largest dt there
whose stride is within 2e-3 of the model's, 2.5e-5 s at 0.5 %, 1.25e-5 s at 3 and 8 %; 8 % from
that test's start, the template's own falls). The model at tol 1e-4 to 1e-10, each against its
own stride at 1e-12 and against MuJoCo's. "At the agreement": the loosest of them whose stride
is within a tenth of the 2e-3 (AGREEMENT / 10) of its own converged stride, so that the 2e-3
is MuJoCo's error and not the model's; its ratio is the case's last line (the one at 1e-6, the
tolerance this benchmark reported before, is printed beside it).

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
from quadbound.machine.run import OpenLoop, run  # noqa: E402
from quadbound.robot import dynamics as dyn  # noqa: E402
from quadbound.robot.description import HipLimits  # noqa: E402
from tests.robot._robot import description, machine_start, template_gait  # noqa: E402

# (leg mass per physical leg, MuJoCo's dt: the largest within 2e-3 of the model, test_agreement)
CASES = ((0.005, 2.5e-5), (0.03, 1.25e-5), (0.08, 1.25e-5))


def _start(gait, leg):
    """The gait with test_agreement's law at ``leg`` (at 8 %: the pitch rate 0.3 lower, both
    touchdowns 0.1 and 0.05 rad steeper)."""
    fp, law, timing = gait
    if leg < 0.08:
        return gait
    apex = np.asarray(law.nominal_apex) - [0.0, 0.0, 0.0, 0.3]
    inputs = np.asarray(law.nominal_inputs) - [0.1, 0.05, 0.0]
    return fp, OpenLoop(inputs, apex, torque_sign=law.torque_sign), timing


def _mujoco_stride(machine, gait):
    """(CPU s of MuJoCo's stride, its apex, its steps)."""
    fp, law, timing = gait
    inf = math.inf
    c = time.process_time()
    r = run(machine, law, 1, HipLimits(inf, inf, inf, inf), law.torque_sign,
            stride_time=fp.stride_time, timing=timing, swing="profile")  # fmt: skip
    return time.process_time() - c, np.asarray(r.apexes[-1]), r.steps


def _model_stride(p, s0, u, tol, n):
    """CPU s per stride of a batch of n."""
    c = time.process_time()
    dyn.machine_strides(p, np.tile(s0, (n, 1)), np.tile(u, (n, 1)), tol)
    return (time.process_time() - c) / n


TOLS = (1e-4, 1e-5, 1e-6, 1e-8, 1e-10)
AGREEMENT = 2e-3  # test_agreement's bound on the apex of one stride, model against MuJoCo


def case(leg, dt, gait, rounds=5, n=20):
    """MuJoCo's stride and the model's at each of TOLS, alternating (the machine's speed
    drifts over minutes on a shared host), the medians of ``rounds``."""
    desc = description(leg)
    gait = _start(gait, leg)
    p, s0, u = machine_start(desc, gait)
    dyn.machine_strides(p, s0[None], u[None], 1e-8)  # compile (or load the cache)
    machine = Machine(mjcf_spec(desc, timestep=dt).compile())
    mj, model = [], {tol: [] for tol in TOLS}
    for _ in range(rounds):
        t, apex, steps = _mujoco_stride(machine, gait)
        mj.append(t)
        for tol in TOLS:
            model[tol].append(_model_stride(p, s0, u, tol, n))
    mj_t = float(np.median(mj))
    print(f"legs {100 * leg:g} %: MuJoCo stride (dt {dt:g} s, {steps} steps) {1e3 * mj_t:.1f} ms")
    exact = dyn.machine_stride(p, s0, u, 1e-12).apex
    loosest = None  # (tol, ratio, its rounds' least and largest): TOLS go loosest first
    for tol in TOLS:
        per = float(np.median(model[tol]))
        ratios = [a / b for a, b in zip(mj, model[tol], strict=True)]
        one = dyn.machine_stride(p, s0, u, tol)
        own = relative_error(one.apex, exact) if one.status == 0 else math.inf
        if own <= AGREEMENT / 10 and loosest is None:
            loosest = (tol, mj_t / per, min(ratios), max(ratios))
        print(
            f"  machine stride tol {tol:g}: {1e3 * per:.2f} ms CPU ({one.steps} steps), "
            f"ratio {mj_t / per:.1f}x (rounds {min(ratios):.0f}-{max(ratios):.0f}x), "
            f"apex vs MuJoCo {relative_error(one.apex, apex):.2e}, vs tol 1e-12 {own:.1e}"
        )
    if loosest is not None:
        tol, ratio, lo, hi = loosest
        print(
            f"  at the agreement (the loosest tol within {AGREEMENT / 10:g} of its own "
            f"converged stride): tol {tol:g}, ratio {ratio:.1f}x (rounds {lo:.0f}-{hi:.0f}x)"
        )


def main():
    gait = template_gait()
    for leg, dt in CASES:
        case(leg, dt, gait)


if __name__ == "__main__":
    main()
