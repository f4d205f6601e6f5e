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
worse ones are not needed: those still running are stopped, the rest are not started, and a
worse one that had already ended is not needed either (their screenings say so: the outcome
does not depend on which run finished first, nor on the scheduler).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from .. import defaults
from ..design.result import Candidate, Screening
from ..errors import ParameterError
from ..jit import after_the_first, run_in_processes
from ..robot.gait import ORBIT_KEY
from ..serialize import write_json

TIMEOUT = 600.0  # s per candidate (a 30-stride run with its calibration takes ~30 s)
NOT_NEEDED = "not needed: a better candidate passed"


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
        if scheduler is not None:  # every candidate runs; the same outcomes as forked
            outcomes = run_on_dask(scheduler, _check, [(t, strides) for t in tasks], timeout)
            outcomes = after_the_first(outcomes, _passed, NOT_NEEDED)
        else:
            outcomes = run_in_processes(
                _check,
                [(t, strides) for t in tasks],
                workers,
                timeout,
                done=_passed,
                skipped=NOT_NEEDED,
                progress=None if progress is None else _progress_lines(progress, len(tasks)),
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
        ORBIT_KEY: candidate.orbit,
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


def _progress_lines(progress, n: int):
    """run_in_processes' ``progress(k, outcome)`` as a line per candidate for ``progress``."""
    return lambda k, outcome: progress(f"MuJoCo check {k + 1}/{n}: {_outcome_text(outcome)}")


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
