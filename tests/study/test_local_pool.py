"""The local backend: chunks on processes forked from the sweeping one."""

import functools
import os
from pathlib import Path

import numpy as np
import pytest

from quadbound.jit import can_fork
from quadbound.study import run, toy_evaluate_chunk

pytestmark = pytest.mark.skipif(not can_fork(), reason="the forked pool needs Linux")
GRID = {"r": "10:30:12", "pitch_rate": "-2:2:10"}
TOY = "quadbound.study.evaluate:toy_evaluate_chunk"


def dying_toy(points, fixed, order, *, marker: str, times: int = 1):
    """The toy evaluator, except that the first ``times`` calls end their process abruptly
    (each death leaves a file ``marker.N``, created atomically)."""
    for n in range(times):
        try:
            os.close(os.open(f"{marker}.{n}", os.O_CREAT | os.O_EXCL))
        except FileExistsError:
            continue
        os._exit(1)
    return toy_evaluate_chunk(points, fixed, order)


def _deaths(marker) -> int:
    return len(list(Path(marker).parent.glob(Path(marker).name + ".*")))


def _same(a, b):
    for name in a.data_vars:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)


def _run(evaluator=TOY, workers=2, **kwargs):
    return run(
        GRID, evaluator=evaluator, workers=workers, chunk_size=(3, 5), progress=False, **kwargs
    )


def test_forked_pool_equals_serial():
    out = _run()
    assert out.stats.backend == "local" and out.stats.workers == 2
    _same(out.dataset, _run(workers=1).dataset)


def test_a_lost_process_loses_nothing(tmp_path):
    evaluator = functools.partial(dying_toy, marker=str(tmp_path / "deaths"))
    store = tmp_path / "s.zarr"
    out = _run(evaluator, store=store)
    assert _deaths(tmp_path / "deaths") == 1
    assert out.stats.resubmitted > 0
    assert int((out.dataset.status == -1).sum()) == 0
    serial = _run(workers=1).dataset
    _same(out.dataset[list(serial.data_vars)], serial)


def test_processes_dying_every_time_give_a_clear_error(tmp_path):
    evaluator = functools.partial(dying_toy, marker=str(tmp_path / "deaths"), times=100)
    with pytest.raises(RuntimeError, match="local worker processes died"):
        _run(evaluator)


def failing_toy(points, fixed, order):
    raise ValueError("the evaluator broke")


def test_an_evaluator_error_names_the_chunk():
    with pytest.raises(RuntimeError, match=r"chunk \(.*\) \(points r .*\) failed: ValueError"):
        _run(failing_toy)
