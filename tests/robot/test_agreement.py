"""The machine model against MuJoCo's stride of the same robot (robot.xml from the same
description, run.py's runner and servo) from the same apex and inputs.

Measured (this session, legs 0.5 % per physical leg, the default shape's bound): relative apex
error 2.3e-2 at dt 1e-4, 1.6e-2 at 5e-5, 1.4e-2 at 2.5e-5; MuJoCo itself converges (its apex
moves 6e-3 from 1e-4 to 5e-5 and 1.2e-3 from 5e-5 to 2.5e-5), so ~1.4e-2 is a modelling
difference, not MuJoCo's step: its toe contact (elliptic cone, noslip) sits on the friction
cone at every stance step with the contact point's tangential velocity flipping sign each step
(+-0.8 m/s), while the model's toe sticks between Coulomb slips at touchdown and liftoff. The
issue's 2e-3 is not met (xfail, strict: it fails loudly once it passes)."""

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


def test_one_stride_near_mujocos(gait):
    mine, mj = _both(gait, 0.005, 1e-4)
    assert mine.status == 0 and not mj.fell
    err = relative_error(mine.apex, np.asarray(mj.apexes[-1]))
    assert err < 3e-2, err  # measured 2.26e-2
    ts = math.sqrt(0.3585 / 9.81)
    assert mine.time == pytest.approx(mj.apex_times[-1] / ts, rel=1e-2)


@pytest.mark.xfail(strict=True, reason="MuJoCo's toe contact chatters on its friction cone "
                   "(module docstring): 1.4e-2 at dt 2.5e-5, not 2e-3")  # fmt: skip
def test_one_stride_within_the_issues_2e_3(gait):
    mine, mj = _both(gait, 0.005, 2.5e-5)
    assert relative_error(mine.apex, np.asarray(mj.apexes[-1])) < 2e-3
