"""The machine model against MuJoCo's stride of the same robot (robot.xml from the same
description, run.py's runner and servo, the toe as machine/toe.py has it) from the same apex
and inputs.

Measured (legs 0.5 % per physical leg, the default shape's bound from the template's apex and
inputs): relative apex error 9.3e-4 at dt 5e-5 and 5.5e-4 at 1.25e-5 (MuJoCo converged: its
apex moves 2e-4 between the two). Before the toe's Coulomb stick in MuJoCo (its own friction on
the soft contact, elliptic cone with noslip) it was 1.4e-2: the friction sat on the cone with
the contact point's velocity flipping sign every step. At 3 % both complete the stride and
differ by 5.7e-2 (MuJoCo converged to 1e-3): not diagnosed. At 8 % both fall from this apex
(pitch 57 deg) and the comparison needs another start (not built)."""

import math

import numpy as np
import pytest

from quadbound.machine.mjcf import mjcf_spec
from quadbound.machine.model import Machine, relative_error
from quadbound.machine.run import run
from quadbound.machine.servo import HipLimits
from quadbound.robot import dynamics as dyn

from ._robot import description, machine_start

# the machine model is not yet on any command's path: its ~40 s cold compile stays out of
# `make test` (CI runs it with the slow tests)
pytestmark = pytest.mark.slow


def _both(gait, leg, dt):
    fp, law, timing = gait
    desc = description(leg)
    p, s0, u = machine_start(desc, gait)
    mine = dyn.machine_stride(p, s0, u, 1e-10)
    inf = math.inf
    machine = Machine(mjcf_spec(desc, timestep=dt).compile())
    mj = run(machine, law, 1, HipLimits(inf, inf, inf, inf), law.torque_sign,
             stride_time=fp.stride_time, timing=timing, swing="profile")  # fmt: skip
    return mine, mj


def test_one_stride_within_the_issues_2e_3(gait):
    mine, mj = _both(gait, 0.005, 2.5e-5)
    assert mine.status == 0 and not mj.fell
    assert relative_error(mine.apex, np.asarray(mj.apexes[-1])) < 2e-3
    ts = math.sqrt(0.3585 / 9.81)
    assert mine.time == pytest.approx(mj.apex_times[-1] / ts, rel=2e-3)
    # both toes slid at touchdown, stuck, and slipped before liftoff at the coefficient
    assert mj.pins.ratio == pytest.approx([2.0, 2.0], rel=2e-2)
    assert np.allclose(mine.friction, 2.0)


@pytest.mark.xfail(strict=True, reason="at 3 % legs the model and MuJoCo differ by 5.7e-2 "
                   "(module docstring)")  # fmt: skip
def test_one_stride_at_3_percent_legs(gait):
    mine, mj = _both(gait, 0.03, 5e-5)
    assert mine.status == 0 and not mj.fell
    assert relative_error(mine.apex, np.asarray(mj.apexes[-1])) < 2e-3
