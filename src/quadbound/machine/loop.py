"""MuJoCo in the design loop: the best candidate designs run in MuJoCo, the best that passes kept.

:func:`mujoco_screen` gives :func:`quadbound.design.design` its ``screen``: each candidate (the
design's sheet and robot description, best first by eq. 56) is written to a folder of its own
(design.json with its robot) and run by :func:`quadbound.machine.verify.verify` under its
default law (the machine model's orbit and whole-state LQR), ``strides`` strides; its verdict
(passed, reasons, margins) is the candidate's :class:`~quadbound.design.Screening`.

Candidates run in parallel, each in a process of its own forked from this one (at most
``workers`` at once), or on a Dask cluster (``scheduler``: an address or a Client). A candidate
whose run raises, outlives ``timeout`` seconds or whose process dies is rejected with that
reason; the others go on. Once a candidate has passed and every better one has failed, the
worse ones are not needed: those still running are stopped and the rest are not started (their
screening says so).
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import tempfile
import time
import traceback
from multiprocessing.connection import wait
from pathlib import Path

from .. import defaults
from ..design.result import Candidate, Screening
from ..errors import ParameterError
from ..serialize import write_json

TIMEOUT = 600.0  # s per candidate (a 30-stride run with its calibration takes ~30 s)
NOT_NEEDED = "not run: a better candidate passed"


def mujoco_screen(
    *,
    strides: int = defaults.VERIFY_STRIDES,
    workers: int | None = None,
    timeout: float = TIMEOUT,
    folder=None,
    scheduler=None,
    progress=None,
):
    """A ``screen`` for :func:`quadbound.design.design` (module docstring): ``folder`` holds the
    candidates' folders (rank_1, rank_2, ...; default a temporary folder); ``progress`` gets a
    line per candidate done."""
    if isinstance(strides, bool) or not isinstance(strides, int) or strides < 1:
        raise ParameterError(f"strides = {strides!r} is invalid: it must be an integer >= 1")
    workers = workers or min(os.cpu_count() or 1, 4)
    if not (timeout > 0):
        raise ParameterError(f"timeout = {timeout!r} is invalid: it must be > 0 s")

    def screen(candidates: list[Candidate]) -> list[Screening]:
        base = Path(folder) if folder is not None else Path(tempfile.mkdtemp(prefix="qb-"))
        tasks = [_write_candidate(c, base / f"rank_{c.rank}") for c in candidates]
        if scheduler is not None:
            outcomes = run_on_dask(scheduler, _check, [(t, strides) for t in tasks], timeout)
        else:
            outcomes = run_in_processes(
                _check,
                [(t, strides) for t in tasks],
                workers,
                timeout,
                done=_passed,
                progress=progress,
            )
        for outcome, task in zip(outcomes, tasks, strict=True):
            if outcome[0] == "skipped":  # stopped: a verdict it wrote was not received
                (Path(task) / "verify.json").unlink(missing_ok=True)
        return [_screening(o, t) for o, t in zip(outcomes, tasks, strict=True)]

    return screen


def _write_candidate(candidate: Candidate, folder: Path) -> str:
    folder.mkdir(parents=True, exist_ok=True)
    sheet = {
        **candidate.sheet.to_dict(),
        "robot": candidate.robot.to_dict(),
        "rank": candidate.rank,
    }
    write_json(folder / "design.json", sheet)
    for stale in ("robot.xml", "verify.json"):
        (folder / stale).unlink(missing_ok=True)
    return str(folder)


def _check(task) -> dict:
    """One candidate's MuJoCo run (in a worker): its verdict, small enough to send back."""
    from . import verdict as vd
    from .verify import verify

    folder, strides = task
    r = verify(folder, strides, figures=False)
    return {
        "passed": bool(r.passed),
        "reasons": list(r.reasons),
        "summary": vd.summary_line(r.to_dict()),
        "record": {
            **{
                k: getattr(r, k)
                for k in (
                    "margins",
                    "on_designed_gait",
                    "saturated_fraction",
                    "strides_completed",
                    "fell",
                    "controller",
                )
            },
            "machine_demand": r.machine_demand,
        },
    }


def _passed(outcome) -> bool:
    kind, value = outcome
    return kind == "ok" and value["passed"]


def _screening(outcome, folder: str) -> Screening:
    kind, value = outcome
    if kind != "ok":
        return Screening(False, (value,), value, {"folder": folder}, run=kind != "skipped")
    return Screening(
        value["passed"],
        tuple(value["reasons"]),
        value["summary"],
        {**value["record"], "folder": folder},
    )


def _child(fn, task, conn) -> None:
    try:
        result = ("ok", fn(task))
    except BaseException as exc:  # noqa: BLE001 - any failure is the candidate's reason
        last = traceback.extract_tb(exc.__traceback__)[-1:]
        where = f" at {last[0].name}:{last[0].lineno}" if last else ""
        result = ("error", f"the run raised {type(exc).__name__}: {exc}{where}")
    conn.send(result)
    conn.close()


def run_in_processes(fn, tasks, workers: int, timeout: float, *, done=None, progress=None):
    """``fn(task)`` for every task, each in a forked process, at most ``workers`` at once, each
    within ``timeout`` s. Returns, in the tasks' order, ("ok", value), ("error", why) for one
    that raised, timed out or whose process died, or ("skipped", NOT_NEEDED). ``done(outcome)``:
    once it holds for a task and for none before it, the tasks after it are stopped or never
    started."""
    forks = "fork" in multiprocessing.get_all_start_methods()
    ctx = multiprocessing.get_context("fork") if forks else multiprocessing.get_context("spawn")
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
            proc = ctx.Process(target=_child, args=(fn, tasks[k], child), daemon=True)
            proc.start()
            child.close()
            running[k] = (proc, parent, time.monotonic())
        if enough():
            for k, (proc, conn, _) in running.items():
                # a result already in is kept; the others are stopped
                outcomes[k] = _receive(proc, conn) if conn.poll() else ("skipped", NOT_NEEDED)
                proc.terminate()
                proc.join()
                conn.close()
            running.clear()
            for k in todo:
                outcomes[k] = ("skipped", NOT_NEEDED)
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
                progress(f"MuJoCo check {k + 1}/{len(tasks)}: {_outcome_text(outcomes[k])}")
    return outcomes


def _receive(proc, conn):
    try:
        return conn.recv()
    except EOFError:  # the process ended without a result: it died
        proc.join()
        return ("error", f"its worker died (exit code {proc.exitcode})")


def _outcome_text(outcome) -> str:
    kind, value = outcome
    if kind == "ok":
        return "passed" if value["passed"] else "failed: " + "; ".join(value["reasons"])
    return value


def run_on_dask(scheduler, fn, tasks, timeout: float) -> list:
    """``fn(task)`` for every task on a Dask cluster (an address or a Client): ("ok", value) or
    ("error", why) per task, in the tasks' order; ``timeout`` s per task, all in parallel."""
    from dask.distributed import Client
    from dask.distributed import wait as dask_wait

    client = scheduler if isinstance(scheduler, Client) else Client(scheduler, timeout="10s")
    try:
        futures = [client.submit(fn, t, pure=False) for t in tasks]
        with contextlib.suppress(TimeoutError):  # the unfinished ones are reported below
            dask_wait(futures, timeout=timeout * len(tasks))
        outcomes = []
        for f in futures:
            if f.status == "finished":
                outcomes.append(("ok", f.result()))
            elif f.status == "error":
                outcomes.append(("error", f"the run raised {f.exception()!r}"))
            else:
                f.cancel()
                outcomes.append(("error", f"the run did not finish ({f.status})"))
        return outcomes
    finally:
        if not isinstance(scheduler, Client):
            client.close()
