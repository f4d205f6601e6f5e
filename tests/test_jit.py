"""The parallel JIT warm-up: the forked children compile (or load) the exact-Jacobian kernels
and energetics' cleanly, the multipliers await theirs, and the lossy warm-up runs here."""

import multiprocessing as mp

import numpy as np
import pytest

from quadbound.energetics._stance import stance_integrals_rows
from quadbound.gait import fixedpoint
from quadbound.gait._monodromy import monodromy_rows
from quadbound.jit import (
    _compile_energetics,
    _compile_exact,
    cached,
    can_fork,
    compile_lossy,
    fork,
    in_background,
    warm_energetics,
    warm_exact_kernels,
)
from quadbound.pending import PENDING


@pytest.mark.skipif(not can_fork(), reason="the warm-up forks (Linux)")
def test_the_warm_up_child_runs_the_apex_jacobians_and_exits_cleanly():
    assert fork(_compile_exact)() == 0


@pytest.mark.skipif(not can_fork(), reason="the warm-up forks (Linux)")
def test_the_energetics_warm_up_child_exits_cleanly():
    assert fork(_compile_energetics)() == 0


@pytest.mark.skipif(not can_fork(), reason="the warm-up forks (Linux)")
def test_nothing_is_forked_where_the_cache_holds_the_kernels():
    """After the kernels ran here (cache=True wrote them), the warm-ups start no child."""
    PENDING["exact"].clear()
    compile_lossy()
    par = fixedpoint.dyn.pack_parameters(20.0, 0.6, 1.0)
    fixedpoint.apex_jacobians(par[None], np.array([[1.2, 0.0, 1.5, 0.0]]), np.array([[0.33, 0.33]]))
    assert cached(monodromy_rows) and cached(stance_integrals_rows)
    assert warm_exact_kernels()() is None and warm_energetics()() is None
    assert PENDING["exact"] == []


@pytest.mark.skipif(not can_fork(), reason="the warm-up forks (Linux)")
def test_the_multipliers_await_the_warm_up_child_before_their_first_call():
    """The child's join is registered in pending.PENDING and taken (called) by the first
    computation of multipliers, which then loads what the child compiled."""
    PENDING["exact"].clear()
    calls = []
    join = fork(_compile_exact)
    PENDING["exact"].append(lambda: calls.append(join()))
    par = fixedpoint.dyn.pack_parameters(20.0, 0.6, 1.0)
    jac = fixedpoint.apex_jacobians(
        par[None], np.array([[1.2, 0.0, 1.5, 0.0]]), np.array([[0.33, 0.33]])
    )
    assert calls == [0] and not PENDING["exact"]
    assert np.isfinite(jac).all()


def _join_in_a_grandchild(join):
    raise SystemExit(0 if join() is None else 3)


@pytest.mark.skipif(not can_fork(), reason="the warm-up forks (Linux)")
def test_a_join_inherited_by_a_later_fork_does_nothing_there():
    """A sweep worker forked after the warm-up inherits its joins: called there (not the
    child's parent) they return None instead of failing."""
    join = fork(lambda: None)
    other = mp.get_context("fork").Process(target=_join_in_a_grandchild, args=(join,))
    other.start()
    other.join(60)
    assert other.exitcode == 0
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


@pytest.mark.skipif(not can_fork(), reason="the warm-up forks (Linux)")
def test_the_machine_models_warm_up_child_exits_cleanly_and_is_skipped_when_cached(monkeypatch):
    """The design forks the machine model's compile at its start (robot.dynamics.
    warm_machine_model): the child runs its made-up stride and exits 0; once the kernels ran
    here no child is started."""
    from quadbound.robot import _stride
    from quadbound.robot import dynamics as dyn

    assert fork(dyn.compile_machine_model)() == 0
    dyn.compile_machine_model()
    assert cached(_stride.strides) and dyn.warm_machine_model()() is None
    started = []
    monkeypatch.setattr("quadbound.jit.cached", lambda d: False)
    monkeypatch.setattr("quadbound.jit.fork", lambda target: started.append(target) or (lambda: 0))
    monkeypatch.setitem(PENDING, "machine", [])
    assert dyn.warm_machine_model()() == 0 and started == [dyn.compile_machine_model]
    assert len(PENDING["machine"]) == 1  # registered: the first machine stride awaits it


# compiled twice on purpose: the upper leg's and the foot's body (their flag and rows literal)
MACHINE_TWICE = {"quadbound.robot._multibody._point": 2}
COUNT_SPECIALISATIONS = """
import json
from numba.core.dispatcher import Dispatcher
from quadbound.robot import _factor, _hybrid, _impact, _multibody, _servo, _stride
from quadbound.robot import dynamics as dyn

dyn.compile_machine_model()
print(json.dumps({
    f"{m.__name__}.{d.py_func.__name__}": len(d.overloads)
    for m in (_factor, _servo, _multibody, _hybrid, _impact, _stride)
    for d in vars(m).values()
    if isinstance(d, Dispatcher) and d.py_func.__module__ == m.__name__
}))
"""


@pytest.mark.slow  # a cold compile of the machine model (~20 CPU s)
def test_each_machine_model_kernel_is_compiled_once_per_specialisation(tmp_path):
    """numba compiles a callee once more for each literal argument value it is first typed
    with (a row count starting at 0 compiled the constraint solve twice): the machine model's
    warm-up stride, compiled from an empty cache in a fresh process, compiles each of its
    kernels once per specialisation."""
    import json
    import os
    import subprocess
    import sys

    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    run = subprocess.run(
        [sys.executable, "-c", COUNT_SPECIALISATIONS], env=env, capture_output=True, text=True
    )
    assert run.returncode == 0, run.stderr
    compiled = json.loads(run.stdout.strip().splitlines()[-1])
    for kernel in ("_factor._solve", "_impact._impact_rows", "_stride.strides"):
        assert compiled[f"quadbound.robot.{kernel}"] == 1  # (compiled here, not loaded)
    more = {k: n for k, n in compiled.items() if n > MACHINE_TWICE.get(k, 1)}
    assert more == {}


@pytest.mark.skipif(not can_fork(), reason="the warm-up forks (Linux)")
def test_the_machine_stride_awaits_the_warm_up_child_before_its_first_call(monkeypatch):
    """The machine model's warm-up join (pending.PENDING["machine"]) is taken by the first
    machine stride of this process, batch or single."""
    from quadbound.robot import dynamics as mdyn

    for run in (mdyn.machine_stride, mdyn.machine_strides):
        monkeypatch.setitem(PENDING, "machine", [])
        calls: list[int] = []
        PENDING["machine"].append(lambda calls=calls: calls.append(0))
        run(*mdyn.made_up_stride(), 1e-4)
        assert calls == [0] and not PENDING["machine"]


def test_work_in_the_background_runs_in_a_child_and_its_error_is_raised_here():
    """in_background: the value computed in a forked process (another pid) and pickled back;
    where the child raises, result() runs the work here and its error is raised here."""
    import os

    assert in_background(os.getpid)() != os.getpid()
    assert in_background(lambda: {"a": np.arange(3)})()["a"].tolist() == [0, 1, 2]

    def broken():
        raise ValueError("the work's own error")

    with pytest.raises(ValueError, match="the work's own error"):
        in_background(broken)()


def test_work_in_the_background_runs_at_the_niceness_asked():
    """in_background(fn, nice): the child runs ``nice`` above this process's niceness (the
    design's density sizing beside the MuJoCo check's first candidate)."""
    import os

    here = os.nice(0)
    assert in_background(lambda: os.nice(0), nice=5)() == min(here + 5, 19)
    assert in_background(lambda: os.nice(0))() == here
