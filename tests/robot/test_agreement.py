"""The machine model against MuJoCo's stride of the same robot (robot.xml from the same
description, run.py's runner and servo, the toe as machine/toe.py has it) from the same apex
and inputs.

Measured (relative apex error, MuJoCo at dt 2.5e-5 / 1.25e-5 / 6.25e-6): legs 0.5 % per physical
leg 1.1e-3 / 3.4e-4 / -; 3 % 2.7e-3 / 1.6e-3 / 6.5e-4 (first order: MuJoCo's toe switches act
a step late); 8 % (from a start that completes a stride: the template's own falls, in both)
- / 1.3e-3 / 8.0e-4. Before the toe's Coulomb stick in MuJoCo (its own friction on the soft
contact, elliptic cone with noslip) it was 1.4e-2 at 0.5 %: the friction sat on the cone with
the contact point's velocity flipping sign every step; before the model's impacts reached the
swing servo's low-passed acceleration (as run.py's filter on MuJoCo's qacc does) 8 % stayed
at ~2e-3 for every dt."""

import math

import numpy as np
import pytest

from quadbound.machine.mjcf import mjcf_spec
from quadbound.machine.model import Machine, relative_error
from quadbound.machine.run import OpenLoop, run
from quadbound.robot import dynamics as dyn
from quadbound.robot.description import HipLimits

from ._robot import description, machine_start

# the machine model's ~40 s cold compile stays out of `make test`; CI runs these with the
# slow tests
pytestmark = pytest.mark.slow


def _both(gait, leg, dt, law=None):
    fp, template_law, timing = gait
    law = law or template_law
    desc = description(leg)
    p, s0, u = machine_start(desc, (fp, law, timing))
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
    # both toes slid at touchdown, stuck, and slipped before liftoff at the coefficient (the
    # largest |f_t| / f_n while stuck, one step before the slip, is 1.96-1.99 in MuJoCo: near
    # liftoff the ratio climbs ~2 % per step)
    for leg in range(2):
        kinds = [k for _, i, k in mj.pins.events if i == leg]
        assert kinds == ["slip", "stick", "slip"], mj.pins.events
    assert max(mj.pins.ratio) <= 2.0 and min(mj.pins.ratio) > 1.9
    assert np.allclose(mine.friction, 2.0)


def test_one_stride_at_3_percent_legs(gait):
    """MuJoCo's error is first order in dt here (its toe's switches lag a step)."""
    mine, mj = _both(gait, 0.03, 1.25e-5)
    assert mine.status == 0 and not mj.fell
    assert relative_error(mine.apex, np.asarray(mj.apexes[-1])) < 2e-3


def test_one_stride_at_8_percent_legs(gait):
    """From the template's apex with the pitch rate 0.3 lower and both touchdowns 0.1 and 0.05
    rad steeper (the template's own start falls at 8 %, in both)."""
    _, law, _ = gait
    apex = np.asarray(law.nominal_apex) - [0.0, 0.0, 0.0, 0.3]
    inputs = np.asarray(law.nominal_inputs) - [0.1, 0.05, 0.0]
    start = OpenLoop(inputs, apex, torque_sign=law.torque_sign)
    mine, mj = _both(gait, 0.08, 1.25e-5, start)
    assert mine.status == 0 and not mj.fell
    assert relative_error(mine.apex, np.asarray(mj.apexes[-1])) < 2e-3
