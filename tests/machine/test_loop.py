"""MuJoCo in the design loop: the candidates' runner keeps going past a candidate that raises,
hangs or whose worker dies, and stops the worse ones once the best that passes is known; the
design keeps the best candidate that passes, or says that none did."""

import os
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from quadbound.design import design
from quadbound.design.result import Screening
from quadbound.jit import after_the_first, run_in_processes
from quadbound.machine.loop import NOT_NEEDED

GRID = {"r": np.array([20.0, 25.0]), "p": np.array([0.4, 0.6])}


def _task(kind):
    if kind == "raise":
        raise ValueError("a planted failure")
    if kind == "hang":
        time.sleep(60)
    if kind == "die":
        os._exit(3)
    if kind == "slow pass":
        time.sleep(1.0)
    return {
        "passed": kind in ("pass", "slow pass"),
        "reasons": [] if kind == "pass" else ["planted"],
    }


def _passed(outcome):
    return outcome[0] == "ok" and outcome[1]["passed"]


def test_faults_are_reasons_and_the_others_go_on():
    t0 = time.monotonic()
    out = run_in_processes(_task, ["raise", "hang", "die", "fail", "fail"], 2, 2.0, done=_passed)
    assert time.monotonic() - t0 < 20
    assert out[0][0] == "error" and "ValueError: a planted failure" in out[0][1]
    assert out[1] == ("error", "the run timed out after 2 s")
    assert out[2] == ("error", "its worker died (exit code 3)")
    assert out[3][0] == out[4][0] == "ok" and not out[3][1]["passed"]


def test_once_the_best_passing_is_known_the_worse_are_not_run():
    tasks = ["fail", "pass", "hang", "pass", "pass"]
    out = run_in_processes(_task, tasks, 2, 30.0, done=_passed, skipped=NOT_NEEDED)
    assert out[0][0] == "ok" and out[1][1]["passed"]
    assert out[2:] == [("skipped", NOT_NEEDED)] * 3  # the hanging one stopped, not waited on


def test_a_worse_candidate_that_ended_first_is_not_needed_either():
    """The second candidate passes while the first still runs, then the first passes: the
    second is not needed, as when the first had ended first (the outcome is the schedule's)."""
    out = run_in_processes(
        _task, ["slow pass", "pass", "fail"], 3, 30.0, done=_passed, skipped=NOT_NEEDED
    )
    assert out[0][0] == "ok" and out[0][1]["passed"]
    assert out[1:] == [("skipped", NOT_NEEDED)] * 2
    assert after_the_first([("ok", {"passed": False}), ("ok", {"passed": True}), None],
                           _passed, "x") == [("ok", {"passed": False}), ("ok", {"passed": True}),
                                             ("skipped", "x")]  # fmt: skip


def test_ranked_tasks_run_the_worse_at_lower_priority():
    """With ``done`` (ranked candidates), task k runs at niceness NICE_STEP k above this
    process's (the better candidates keep the cores); without, all alike."""
    from quadbound.jit import NICE_STEP

    base = os.nice(0)
    ranked = run_in_processes(lambda _: os.nice(0), [0, 1, 2], 3, 30.0, done=lambda o: False)
    assert [v for _, v in ranked] == [min(base + NICE_STEP * k, 19) for k in range(3)]
    alike = run_in_processes(lambda _: os.nice(0), [0, 1, 2], 3, 30.0)
    assert [v for _, v in alike] == [base] * 3


def test_a_passed_candidate_waits_for_the_better_ones():
    out = run_in_processes(_task, ["hang", "pass"], 2, 1.5, done=_passed)
    assert out[0] == ("error", "the run timed out after 1.5 s") and out[1][1]["passed"]


def _rejecting(first_n):
    def screen(candidates):
        return [Screening(c.rank > first_n, () if c.rank > first_n else ("planted",))
                for c in candidates]  # fmt: skip

    return screen


def test_the_design_is_the_best_candidate_that_passes():
    plain = design(10.0, grid=GRID)
    kept = design(10.0, grid=GRID, screen=_rejecting(1), candidates=3, on_machine=False)
    assert kept.verified is True
    (c1, r1), (c2, r2) = kept.screening[:2]
    assert (c1.sheet.r, c1.sheet.p) == (plain.optimum.r, plain.optimum.p)  # the P.I. optimum
    assert not r1.passed and r2.passed
    assert (kept.optimum.r, kept.optimum.p) == (c2.sheet.r, c2.sheet.p)
    assert (kept.optimum.r, kept.optimum.p) != (plain.optimum.r, plain.optimum.p)
    assert kept.optimum.performance_index <= plain.optimum.performance_index
    assert [c.rank for c, _ in kept.screening] == [1, 2, 3]
    pis = [c.performance_index for c, _ in kept.screening]
    assert pis == sorted(pis, reverse=True)
    data = kept.to_dict()
    assert data["verified"] is True and data["machine_check"][0]["reasons"] == ["planted"]
    # the trade-offs apply the design's MuJoCo rejection too: at the design's weights the
    # weight table names the design, not the rejected optimum
    row = kept.weight_sensitivity.sel(w_e=0.5)
    assert (float(row.r), float(row.p)) == (kept.optimum.r, kept.optimum.p)


def test_a_candidate_not_run_is_neither_passed_nor_rejected():
    from quadbound.machine.loop import _screening

    skipped = _screening(("skipped", NOT_NEEDED), "x")
    assert not skipped.run and not skipped.passed and not skipped.rejected
    died = _screening(("error", "its worker died (exit code 3)"), "x")
    assert died.run and died.rejected


def test_no_candidate_passing_keeps_the_best_and_says_so():
    none = design(10.0, grid=GRID, screen=_rejecting(9), candidates=2, on_machine=False)
    plain = design(10.0, grid=GRID)
    assert none.verified is False and len(none.screening) == 2
    assert (none.optimum.r, none.optimum.p) == (plain.optimum.r, plain.optimum.p)
    assert design(10.0, grid=GRID).verified is None


@pytest.mark.parametrize("bad", [0, -1, 2.5, True])
def test_a_bad_candidate_count_is_refused(bad):
    from quadbound.errors import ParameterError

    with pytest.raises(ParameterError, match="candidates"):
        design(10.0, grid=GRID, screen=_rejecting(0), candidates=bad)


def test_on_a_dask_cluster_a_raise_is_a_reason_and_the_others_come_back():
    from dask.distributed import Client, LocalCluster

    from quadbound.machine.loop import run_on_dask

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                      dashboard_address=None) as cluster, Client(cluster) as client:  # fmt: skip
        out = run_on_dask(client, _task, ["pass", "raise", "fail"], 30.0)
    assert out[0] == ("ok", {"passed": True, "reasons": []})
    assert out[1][0] == "error" and "a planted failure" in out[1][1]
    assert out[2][0] == "ok" and not out[2][1]["passed"]


def _writes_then(task):
    """A candidate's run that writes its verify.json (as verify does) before it is done."""
    folder, _ = task
    (Path(folder) / "verify.json").write_text('{"passed": true}')
    time.sleep(0.5 if folder.endswith("rank_1") else 60)
    return {"passed": True, "reasons": [], "summary": "", "record": {}}


def test_a_stopped_candidate_leaves_no_verdict_behind(tmp_path, monkeypatch):
    """The worse candidate wrote its verify.json and was stopped before its verdict came back:
    its folder must not show a verdict the screening does not have."""
    from quadbound.machine import loop

    monkeypatch.setattr(loop, "_check", _writes_then)
    monkeypatch.setattr(
        loop, "_write_candidate", lambda c, folder: (folder.mkdir(parents=True), str(folder))[1]
    )
    ranked = [SimpleNamespace(rank=k) for k in (1, 2)]
    out = loop.mujoco_screen(workers=2, folder=tmp_path)(ranked)
    assert out[0].passed and not out[1].run
    assert (tmp_path / "rank_1" / "verify.json").is_file()
    assert not (tmp_path / "rank_2" / "verify.json").exists()
