"""Compile in parallel: the lossy-stride kernels in a forked process while this one compiles
the passive solver.

numba compiles one function tree at a time in one process, and a cold start pays for two
independent trees: the passive stride under the Newton solver, and the kernel's batch entry
(the general, lossy stride and the recording of strides) under ``energetics`` (with its stance
integrals) and ``simulate``; the stride with sensitivities (exact Jacobians) hangs under both
the solver's continuation and the multipliers. :func:`warm_lossy_kernels` compiles the
sensitivities and then the lossy kernels in a forked child, which writes numba's on-disk
cache; once it is joined, the first call here loads from that cache instead of compiling.
With a warm cache the child only loads and exits. Where the platform does not fork, nothing
happens.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import sys
from collections.abc import Callable

JOIN_TIMEOUT = 300.0  # s: far above a cold compile; a hung child is then left to itself


def can_fork() -> bool:
    """Whether worker processes can be forked here (Linux with the fork start method)."""
    return sys.platform.startswith("linux") and "fork" in mp.get_all_start_methods()


def _compile_sensitivities() -> None:
    """Evaluate the exact residual Jacobian and apex Jacobian once (the stride with
    sensitivities): the solver's continuation and the multipliers load them from the cache."""
    import numpy as np

    from quadbound.gait import _newton
    from quadbound.gait.fixedpoint import apex_jacobians
    from quadbound.model import dynamics as dyn

    par = dyn.pack_parameters(20.0, 0.6, 1.0)
    _newton.residual_jacobian(par, np.array([1.2, 1.5, 0.0]), np.array([0.0, 0.33, 0.33]),
                              np.empty(3), np.empty((3, 3)))  # fmt: skip
    apex_jacobians(par[None], np.array([[1.2, 0.0, 1.5, 0.0]]), np.array([[0.33, 0.33]]))


def _compile_lossy() -> None:
    """Run energetics and simulate once on a made-up (not periodic) bound: compiles and caches
    their kernels (after the stride with sensitivities, which the solver reaches late in its
    own compile); the numbers are thrown away."""
    import warnings

    import quadbound as qb
    from quadbound.gait.fixedpoint import FixedPoint, GaitStatus, GaitTargets

    _compile_sensitivities()

    shape = qb.Shape(20.0, 0.6, 1.0)
    gait = FixedPoint(
        shape,
        GaitTargets(1.2, 1.5, 0.0),
        GaitStatus.OK,
        "jit warm-up",
        theta_apex=0.0,
        gamma_back=0.33,
        gamma_front=0.33,
        stride_time=2.0,
        stance_time=(0.3, 0.3),
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with contextlib.suppress(RuntimeError, ValueError):
            qb.energetics(gait, qb.Losses(0.1, 0.0, 100.0, 0.01))
        qb.simulate(shape, 1.2, 0.0, 1.5, 0.0, 0.33, 0.33)


def warm_lossy_kernels() -> Callable[[], int | None]:
    """Start compiling the lossy-stride kernels in a forked process; returns ``join()``, to be
    called before this process first needs them, which gives the child's exit code (None
    where nothing was started or it is still running after JOIN_TIMEOUT)."""
    if not can_fork():
        return lambda: None
    child = mp.get_context("fork").Process(target=_compile_lossy, daemon=True)
    child.start()

    def join() -> int | None:
        child.join(JOIN_TIMEOUT)
        return child.exitcode

    return join
