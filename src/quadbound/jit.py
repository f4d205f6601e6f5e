"""Compile in parallel: the exact-Jacobian trees in a forked process while this one compiles the
solver and the lossy kernels.

numba compiles one function tree at a time in one process. A cold start pays for four trees
over the shared stride kernel: the passive stride under the Newton solver (``_solver.solve_rows``),
the general, lossy stride under ``energetics`` and ``simulate``, the stride with sensitivities
(exact Jacobians) under the multipliers, and the arclength continuation over it, the cold
start's rescue (``_solver.reach_row``). :func:`warm_exact_kernels` compiles the last two in a
forked child, which writes numba's on-disk cache, while this process compiles the first two
(:func:`compile_lossy` after the solver); once the child is joined, their first call here loads
from that cache instead of compiling. With a warm cache the child only loads and exits. Where
the platform does not fork, nothing happens.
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
    """Evaluate the exact residual Jacobian, the apex Jacobians and the cold start's arclength
    rescue once, on made-up (not periodic) states: the numbers are thrown away."""
    import numpy as np

    from quadbound.gait import _newton, _solver
    from quadbound.gait.fixedpoint import MAX_ITERATIONS, TOLERANCE, apex_jacobians
    from quadbound.model import dynamics as dyn

    par = dyn.pack_parameters(20.0, 0.6, 1.0)
    _newton.residual_jacobian(par, np.array([1.2, 1.5, 0.0]), np.array([0.0, 0.33, 0.33]),
                              np.empty(3), np.empty((3, 3)))  # fmt: skip
    apex_jacobians(par[None], np.array([[1.2, 0.0, 1.5, 0.0]]), np.array([[0.33, 0.33]]))
    rescue = np.zeros(_solver.N_RESCUE)
    rescue[_solver.R_PREV : _solver.R_PREV + 3] = 0.0, 0.33, 0.33
    _solver.reach_row(par, np.array([1.2, 1.5, 0.05]), TOLERANCE, MAX_ITERATIONS,
                      np.empty(MAX_ITERATIONS + 1), np.array([0.0, 0.33, 0.33]), np.empty(3),
                      rescue)  # fmt: skip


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
    """Start compiling the exact-Jacobian kernels (sensitivities, multipliers, the arclength
    rescue) in a forked process; returns ``join()``, to be called before this process first
    needs them, which gives the child's exit code (None where nothing was started or it is
    still running after JOIN_TIMEOUT)."""
    if not can_fork():
        return lambda: None
    child = mp.get_context("fork").Process(target=_compile_exact, daemon=True)
    child.start()

    def join() -> int | None:
        child.join(JOIN_TIMEOUT)
        return child.exitcode

    return join
