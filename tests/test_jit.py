"""The parallel JIT warm-up: the forked child compiles (or loads) the exact-Jacobian kernels
cleanly, and the lossy warm-up runs here."""

import pytest

from quadbound.jit import can_fork, compile_lossy, warm_exact_kernels


@pytest.mark.skipif(not can_fork(), reason="the warm-up forks (Linux)")
def test_the_warm_up_child_runs_the_apex_jacobians_and_exits_cleanly():
    join = warm_exact_kernels()
    assert join() == 0


def test_the_lossy_warm_up_runs_energetics_and_simulate():
    compile_lossy()
