"""Compile in parallel: the lossy-stride kernels in a forked process while this one compiles
the passive solver.

numba compiles one function tree at a time in one process, and a cold start pays for two
independent trees: the passive stride under the Newton solver, and the kernel's batch entry
(the general, lossy stride and the recording of strides) under ``energetics`` (with its stance
integrals) and ``simulate``. :func:`warm_lossy_kernels` compiles the
second in a forked child, which writes numba's on-disk cache; once it is joined, the first
call here loads from that cache instead of compiling. With a warm cache the child only loads
and exits. Where the platform does not fork, nothing happens.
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


def _compile_lossy() -> None:
    """Run energetics and simulate once on a made-up (not periodic) bound: compiles and caches
    their kernels; the numbers are thrown away."""
    import warnings

    import quadbound as qb
    from quadbound.gait.fixedpoint import FixedPoint, GaitStatus, GaitTargets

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
