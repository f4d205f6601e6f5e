"""Compile in parallel: the kernels a command needs, split over forked processes that write numba's
on-disk cache while this one compiles the rest.

numba compiles one function tree at a time in one process. A sweep (and so the design) needs
four trees over the shared stride kernel: the passive stride under the Newton solver
(``_solver.solve_rows``), the stride with sensitivities under the multipliers
(``_monodromy.monodromy_rows``, the stability of every gait), the batch stride of both models
(``_kernel.run_strides``, under ``simulate`` and ``energetics``) and energetics' own kernels
over its recorded stance steps. :func:`compile_sweep_kernels` (the sweep's preflight, the test
suite's start) forks a child for the multipliers (:func:`warm_exact_kernels`), compiles the
batch stride here (:func:`compile_strides`), forks a child for energetics
(:func:`warm_energetics`), which inherits the batch stride compiled, and compiles the solver
here, which reuses the batch stride's passive stride. A process
loads from the cache what its children compiled once they are joined: the multipliers' join
is also registered in PENDING, awaited before their first call (the ``gait`` command forks
that child and solves meanwhile; ``verify`` forks it and the machine model's). With a warm
cache a child only loads and exits. Where the platform does not fork, nothing is started:
first use compiles.

Compiled on first use only, not here: the cold start's arclength rescue (``_solver.reach_row``,
its continuation with exact Jacobians) and the exact residual Jacobian
(``_solver.residual_jacobian``), which a sweep over the design's grid never calls; warming them
cost ~55 CPU s of a cold start (benchmarks/bench_compile.py).
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import sys
import time
import traceback
from collections.abc import Callable
from multiprocessing.connection import wait
from typing import TypeVar

from .pending import PENDING

T = TypeVar("T")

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


def _warm_up_gait():
    """A made-up (not periodic) bound of the default-like shape, to run kernels on once."""
    import quadbound as qb
    from quadbound.gait.fixedpoint import FixedPoint, GaitStatus, GaitTargets

    return FixedPoint(
        qb.Shape(20.0, 0.6, 1.0),
        GaitTargets(1.2, 1.5, 0.0),
        GaitStatus.OK,
        "jit warm-up",
        theta_apex=0.0,
        gamma_back=0.33,
        gamma_front=0.33,
        stride_time=2.0,
        stance_time=(0.3, 0.3),
    )


def compile_strides() -> None:
    """Run simulate once on a made-up bound: compiles (or loads) the batch stride of both
    models (``_kernel.run_strides``); the numbers are thrown away."""
    import quadbound as qb

    qb.simulate(qb.Shape(20.0, 0.6, 1.0), 1.2, 0.0, 1.5, 0.0, 0.33, 0.33)


def _compile_energetics() -> None:
    """Run energetics once on a made-up bound (its errors swallowed): compiles (or loads) its
    kernels; the numbers are thrown away."""
    import warnings

    import quadbound as qb

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with contextlib.suppress(RuntimeError, ValueError):
            qb.energetics(_warm_up_gait(), qb.Losses(0.1, 0.0, 100.0, 0.01))


def compile_lossy() -> None:
    """energetics and simulate once, here: their kernels compiled (or loaded)."""
    _compile_energetics()
    compile_strides()


def fork(target: Callable[[], None]) -> Callable[[], int | None]:
    """Run ``target`` in a forked process; returns ``join()``, which gives its exit code (None
    where nothing was started or it is still running after JOIN_TIMEOUT)."""
    if not can_fork():
        return lambda: None
    parent = os.getpid()
    child = mp.get_context("fork").Process(target=target, daemon=True)
    child.start()

    def join() -> int | None:
        if os.getpid() != parent:  # inherited by a process forked later: not its child
            return None
        child.join(JOIN_TIMEOUT)
        return child.exitcode

    return join


def cached(dispatcher) -> bool:
    """Whether numba's cache holds a compiled entry of ``dispatcher`` for its source as it is
    (numba's cache index, a private API: False where it cannot tell)."""
    try:
        return bool(dispatcher._cache._cache_file._load_index())
    except Exception:  # noqa: BLE001 (any failure: unknown, so warm up)
        return False


def warm_exact_kernels() -> Callable[[], int | None]:
    """Start compiling the stride with sensitivities (the multipliers' apex Jacobians) in a
    forked process; returns its ``join()``, also registered in PENDING["exact"] (awaited
    before this process first computes multipliers). Nothing is started where the cache holds
    the kernel already (a child would only load it again: ~1 CPU s)."""
    from quadbound.gait._monodromy import monodromy_rows

    if cached(monodromy_rows):
        return lambda: None
    join = fork(_compile_exact)
    PENDING["exact"].append(join)
    return join


def warm_energetics() -> Callable[[], int | None]:
    """Start compiling energetics' kernels in a forked process (after compile_strides, whose
    batch stride the child then inherits); returns its ``join()``, to be called before this
    process first runs energetics. Nothing is started where the cache holds its kernels."""
    from quadbound.energetics._stance import stance_integrals_rows

    return (lambda: None) if cached(stance_integrals_rows) else fork(_compile_energetics)


def _compile_solver() -> None:
    """Solve a made-up point along a sweep's path once (``_solver.solve_path``): compiles (or
    loads) the solver."""
    import numpy as np

    from quadbound.gait import _solver
    from quadbound.gait.fixedpoint import MAX_ITERATIONS, TOLERANCE
    from quadbound.model import dynamics as dyn

    _solver.solve_path(
        dyn.pack_parameters(20.0, 0.6, 1.0)[None],
        np.array([[1.2, 1.5, 0.0]]),
        TOLERANCE,
        MAX_ITERATIONS,
        np.empty((1, 3)),
        np.empty(1, np.int64),
        np.empty(1, np.int64),
    )


def compile_sweep_kernels() -> None:
    """Compile (or load) a sweep's kernels, over two forked processes and this one: the
    multipliers' in a child from the start (both cores busy; it compiles the passive stride
    too), the batch stride here, energetics' in a child forked after it (which inherits it),
    the solver here (which reuses its passive stride); returns once all are in."""
    joins = [warm_exact_kernels()]
    compile_strides()
    joins.append(warm_energetics())
    _compile_solver()
    for join in joins:
        join()


# -- work in forked processes -------------------------------------------------------------


def _child(fn, task, conn, nice: int = 0) -> None:
    try:
        if nice:
            os.nice(nice)
        result = ("ok", fn(task))
    except BaseException as exc:  # noqa: BLE001 - any failure is the candidate's reason
        last = traceback.extract_tb(exc.__traceback__)[-1:]
        where = f" at {last[0].name}:{last[0].lineno}" if last else ""
        result = ("error", f"the run raised {type(exc).__name__}: {exc}{where}")
    conn.send(result)
    conn.close()


NICE_STEP = 5  # run_in_processes' ranked tasks: task k runs NICE_STEP k nicer (19 at most)


def in_background(fn: Callable[[], T], nice: int = 0) -> Callable[[], T]:
    """Start ``fn()`` in a forked process (here where none can be forked) at niceness ``nice``
    above this process's (work with slack: what runs here, and the first of
    :func:`run_in_processes`' ranked tasks, keep their core); returns ``result()``, which
    waits for it and gives its value (pickled back). Where the process raised or died,
    ``result()`` runs ``fn()`` here: its error, if it has one, is raised here."""
    if not can_fork():
        return fn
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(lambda _: fn(), None, child, nice), daemon=True)
    proc.start()
    child.close()

    def result() -> T:
        kind, value = _receive(proc, parent)
        proc.join()
        parent.close()
        return value if kind == "ok" else fn()

    return result


def run_in_processes(
    fn, tasks, workers: int, timeout: float, *, done=None, skipped="not needed", progress=None
):
    """``fn(task)`` for every task, each in a forked process, at most ``workers`` at once, each
    within ``timeout`` s. Returns, in the tasks' order, ("ok", value), ("error", why) for one
    that raised, timed out or whose process died, or ("skipped", ``skipped``).
    ``done(outcome)``: once it holds for a task and for none before it, the tasks after it are
    stopped or never started, and all of them are ("skipped", ``skipped``), those that ended
    before too: the outcomes do not depend on which process finished first.
    ``progress(k, outcome)`` as each task ends. With ``done``, the tasks are ranked: task k
    runs at niceness NICE_STEP k above this process's (19 at most), so a worse one, started
    beside the better in case they fail, takes a core mostly where they leave one free (other
    work of this program, e.g. :func:`in_background`'s, included)."""
    forks = "fork" in mp.get_all_start_methods()
    ctx = mp.get_context("fork") if forks else mp.get_context("spawn")
    outcomes: list = [None] * len(tasks)
    running: dict = {}  # index -> (process, connection, start)
    todo = list(range(len(tasks)))

    def enough() -> bool:
        for k, o in enumerate(outcomes):
            if o is None:
                return False
            if done is not None and done(o):
                return all(outcomes[j] is not None for j in range(k))
        return False

    while todo or running:
        while todo and len(running) < workers and not enough():
            k = todo.pop(0)
            parent, child = ctx.Pipe(duplex=False)
            nice = min(NICE_STEP * k, 19) if done is not None else 0
            proc = ctx.Process(target=_child, args=(fn, tasks[k], child, nice), daemon=True)
            proc.start()
            child.close()
            running[k] = (proc, parent, time.monotonic())
        if enough():
            for proc, conn, _ in running.values():
                proc.terminate()
                proc.join()
                conn.close()
            running.clear()
            break
        now = time.monotonic()
        left = min(start + timeout - now for _, _, start in running.values())
        ready = wait([conn for _, conn, _ in running.values()], timeout=max(left, 0.0))
        for k, (proc, conn, start) in list(running.items()):
            if conn in ready:
                outcomes[k] = _receive(proc, conn)
            elif time.monotonic() - start >= timeout:
                proc.terminate()
                outcomes[k] = ("error", f"the run timed out after {timeout:g} s")
            else:
                continue
            proc.join()
            conn.close()
            del running[k]
            if progress is not None:
                progress(k, outcomes[k])
    return after_the_first(outcomes, done, skipped)


def after_the_first(outcomes: list, done, skipped) -> list:
    """``outcomes`` (None: not run) with every task after the first for which ``done`` holds
    ("skipped", ``skipped``), and those not run: what a run of them gives however its tasks
    were scheduled."""
    first = next((k for k, o in enumerate(outcomes) if o is not None and done and done(o)), None)
    return [
        ("skipped", skipped) if o is None or (first is not None and k > first) else o
        for k, o in enumerate(outcomes)
    ]


def _receive(proc, conn):
    try:
        return conn.recv()
    except EOFError:  # the process ended without a result: it died
        proc.join()
        return ("error", f"its worker died (exit code {proc.exitcode})")
