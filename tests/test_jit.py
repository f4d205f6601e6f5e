"""The parallel JIT warm-up: the forked child compiles (or loads) the exact-Jacobian kernels
cleanly, and the lossy warm-up runs here."""

import pytest

from quadbound.jit import can_fork, compile_lossy, warm_exact_kernels


@pytest.mark.skipif(not can_fork(), reason="the warm-up forks (Linux)")
def test_the_warm_up_child_runs_the_apex_jacobians_and_exits_cleanly():
    join = warm_exact_kernels()
    assert join() == 0


def test_the_lossy_warm_up_runs_energetics_and_simulate(monkeypatch):
    """compile_lossy swallows RuntimeError and ValueError from energetics (its gait is made up):
    that both calls ran, and ran through (the ground integrated, the stride completed), is
    what says their kernels were compiled or loaded."""
    import math

    import quadbound as qb

    outcomes = {}

    def spy(name, function):
        def call(*args, **kwargs):
            try:
                outcomes[name] = function(*args, **kwargs)
            except Exception as exc:
                outcomes[name] = exc
                raise
            return outcomes[name]

        return call

    monkeypatch.setattr(qb, "energetics", spy("energetics", qb.energetics))
    monkeypatch.setattr(qb, "simulate", spy("simulate", qb.simulate))
    compile_lossy()
    assert set(outcomes) == {"energetics", "simulate"}
    e = outcomes["energetics"]
    assert isinstance(e, qb.Energetics), e
    assert e.ground_method == "integrated"  # the lossy stride with the ground as extra states
    assert math.isfinite(e.mechanical_loss) and e.mechanical_loss > 0
    assert math.isfinite(e.ground_loss) and e.ground_loss > 0
    trajectory = outcomes["simulate"]
    assert trajectory.status == qb.StrideStatus.OK and len(trajectory.time) > 1
