"""The parallel JIT warm-up: the forked child compiles (or loads) the lossy kernels cleanly."""

import pytest

from quadbound.jit import can_fork, warm_lossy_kernels


@pytest.mark.skipif(not can_fork(), reason="the warm-up forks (Linux)")
def test_the_warm_up_child_runs_energetics_and_simulate_and_exits_cleanly():
    join = warm_lossy_kernels()
    assert join() == 0
