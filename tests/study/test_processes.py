"""Killing things mid-sweep: a Dask worker (nothing is lost) and the sweep itself (resume).

Both start real processes on 127.0.0.1 only, each in its own session so that it and its
children can be ended by its process group id in ``finally``; every wait is bounded.
"""

import contextlib
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import zarr

from quadbound.study import run, sweep

from .conftest import slow_toy

pytestmark = pytest.mark.slow
ROOT = Path(__file__).resolve().parents[2]
LOOPBACK = "127.0.0.1"


def _start(args, **kwargs) -> subprocess.Popen:
    env = {**os.environ, "NUMBA_NUM_THREADS": "1", "PYTHONUNBUFFERED": "1"}
    return subprocess.Popen(
        args,
        cwd=ROOT,
        env=env,
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        **kwargs,
    )


def _end(proc: subprocess.Popen) -> None:
    """End a process started by _start and its children (its process group), by id."""
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, signal.SIGTERM)
            proc.wait(timeout=10)
        except (ProcessLookupError, subprocess.TimeoutExpired):
            pass
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=10)


def _wait(predicate, timeout: float, what: str, procs=()):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return
        for p in procs:
            if p.poll() is not None:
                err = p.stderr.read().decode(errors="replace")[-2000:] if p.stderr else ""
                raise AssertionError(f"process {p.args} exited ({p.returncode}) {what}:\n{err}")
        time.sleep(0.05)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


def _chunks_done(store: Path) -> int:
    try:
        return int(zarr.open_array(store / "engine" / "chunk_done", mode="r")[...].sum())
    except Exception:  # not created yet
        return 0


def _same(a, b):
    xr.testing.assert_allclose(a, b, rtol=1e-12, atol=0)
    np.testing.assert_array_equal(a["status"].values, b["status"].values)
    assert a.attrs == b.attrs


def test_losing_a_dask_worker_loses_nothing(tmp_path):
    from distributed import Client

    grid = {"r": "10:30:10", "pitch_rate": "-2:2:12"}  # 120 points
    evaluator = slow_toy(0.05)  # 0.6 s per chunk of 12 points: ~3 s on two workers
    serial = sweep(grid, evaluator=evaluator, workers=1, chunk_size=(2, 6), progress=False)

    scheduler_file = tmp_path / "scheduler.json"
    dask = [sys.executable, "-m", "dask"]
    procs, client, outcome, failure = [], None, {}, []
    try:
        procs.append(
            _start(
                [
                    *dask,
                    "scheduler",
                    "--host",
                    LOOPBACK,
                    "--port",
                    "0",
                    "--dashboard-address",
                    f"{LOOPBACK}:0",
                    "--no-dashboard",
                    "--scheduler-file",
                    str(scheduler_file),
                ]
            )
        )
        _wait(scheduler_file.exists, 60, "the scheduler file", procs)
        for _ in range(2):
            procs.append(
                _start(
                    [
                        *dask,
                        "worker",
                        "--nthreads",
                        "1",
                        "--no-nanny",
                        "--host",
                        LOOPBACK,
                        "--dashboard-address",
                        f"{LOOPBACK}:0",
                        "--no-dashboard",
                        "--scheduler-file",
                        str(scheduler_file),
                    ]
                )
            )
        client = Client(scheduler_file=str(scheduler_file), timeout="30s", set_as_default=False)
        client.wait_for_workers(2, timeout=60)
        pids = client.run(os.getpid)  # worker address -> pid
        assert set(pids.values()) == {p.pid for p in procs[1:]}
        store = tmp_path / "dist.zarr"

        def target():
            try:
                outcome["run"] = run(
                    grid,
                    evaluator=evaluator,
                    scheduler=client,
                    store=store,
                    chunk_size=(2, 6),
                    progress=False,
                )
            except BaseException as exc:  # reported by the main thread
                failure.append(exc)

        thread = threading.Thread(target=target, daemon=True)
        thread.start()
        _wait(lambda: _chunks_done(store) >= 1 or failure, 60, "the first chunk", procs)
        assert not failure, failure

        def busy_worker():
            busy = [w for w, keys in client.processing().items() if keys]
            return busy[0] if busy else None

        _wait(lambda: busy_worker() is not None, 30, "a busy worker")
        victim = busy_worker()
        done_before = _chunks_done(store)
        os.kill(pids[victim], signal.SIGKILL)
        thread.join(timeout=120)
        assert not thread.is_alive(), "the sweep did not finish after a worker was lost"
        assert not failure, failure
        assert done_before < 10, "the sweep ended before the worker was killed"
        victim_proc = next(p for p in procs if p.pid == pids[victim])
        assert victim_proc.wait(timeout=10) == -signal.SIGKILL
        assert len(client.scheduler_info()["workers"]) == 1
        result = outcome["run"]
        assert result.stats.points_computed == 120
        assert (result.dataset["status"] != -1).all()
        _same(result.dataset, serial)
    finally:
        if client is not None:
            client.close()
        for p in procs:
            _end(p)


SWEEP_CODE = textwrap.dedent(
    """
    import functools, sys
    from quadbound.study import sweep, toy_evaluate_chunk
    if __name__ == "__main__":
        sweep({{"r": "10:30:12", "pitch_rate": "-1:1:10"}},
              evaluator=functools.partial(toy_evaluate_chunk, sleep={sleep}),
              store=sys.argv[1], workers={workers}, chunk_size=(3, 5), progress=False)
    """
)


@pytest.mark.parametrize("workers", [1, 2])
def test_killed_sweep_resumes_to_the_same_result(tmp_path, workers):
    grid = {"r": "10:30:12", "pitch_rate": "-1:1:10"}  # 120 points, 8 chunks of 15
    sleep = 0.03  # 0.45 s per chunk
    evaluator = slow_toy(sleep)
    store = tmp_path / "killed.zarr"
    script = tmp_path / "run_sweep.py"
    script.write_text(SWEEP_CODE.format(sleep=sleep, workers=workers))
    proc = _start([sys.executable, str(script), str(store)])
    try:
        _wait(lambda: _chunks_done(store) >= 2, 120, "two finished chunks", [proc])
        os.killpg(proc.pid, signal.SIGKILL)  # the sweep and its worker processes, mid-run
        assert proc.wait(timeout=10) == -signal.SIGKILL
    finally:
        _end(proc)
    done = _chunks_done(store)
    assert 2 <= done < 8, f"{done} chunks were done when the sweep was killed"

    resumed = run(grid, evaluator=evaluator, store=store, workers=1, progress=False)
    assert resumed.stats.points_computed == 120 - 15 * done < 120
    uninterrupted = sweep(grid, evaluator=evaluator, workers=1, chunk_size=(3, 5), progress=False)
    _same(resumed.dataset, uninterrupted)
