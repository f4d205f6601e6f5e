"""Compile in parallel: the stride with sensitivities in a forked process while this one compiles
the solver and the lossy kernels.

numba compiles one function tree at a time in one process. A sweep (and so the design) needs
three trees over the shared stride kernel: the passive stride under the Newton solver
(``_solver.solve_rows``), the general, lossy stride under ``energetics`` and ``simulate``, and
the stride with sensitivities under the multipliers (``_monodromy.monodromy_rows``, the
stability of every gait). :func:`warm_exact_kernels` compiles the last in a forked child, which
writes numba's on-disk cache, while this process compiles the first two (:func:`compile_lossy`
after the solver); once the child is joined, the first call here loads from that cache instead
of compiling. With a warm cache the child only loads and exits. Where the platform does not
fork, nothing happens.

Compiled on first use only, not here: the cold start's arclength rescue (``_solver.reach_row``,
its continuation with exact Jacobians) and the exact residual Jacobian
(``_solver.residual_jacobian``), which a sweep over the design's grid never calls; warming them
cost ~55 CPU s of a cold start (benchmarks/bench_compile.py).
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


def _compile_exact() -> None:
    """Evaluate the apex Jacobians (the stride with sensitivities) once, on a made-up (not
    periodic) state: the numbers are thrown away."""
    import numpy as np

    from quadbound.gait.fixedpoint import apex_jacobians
    from quadbound.model import dynamics as dyn

    par = dyn.pack_parameters(20.0, 0.6, 1.0)
    apex_jacobians(par[None], np.array([[1.2, 0.0, 1.5, 0.0]]), np.array([[0.33, 0.33]]))


def compile_lossy() -> None:
    """Run energetics and simulate once on a made-up (not periodic) bound: compiles (or loads)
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


def warm_exact_kernels() -> Callable[[], int | None]:
    """Start compiling the stride with sensitivities (the multipliers' apex Jacobians) in a
    forked process; returns ``join()``, to be called before this process first needs them,
    which gives the child's exit code (None where nothing was started or it is still running
    after JOIN_TIMEOUT)."""
    if not can_fork():
        return lambda: None
    child = mp.get_context("fork").Process(target=_compile_exact, daemon=True)
    child.start()

    def join() -> int | None:
        child.join(JOIN_TIMEOUT)
        return child.exitcode

    return join
