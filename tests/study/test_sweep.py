"""The sweep engine: values, resume, stores of other sweeps, local and distributed execution."""

import functools
import json
import shutil

import numpy as np
import pytest
import xarray as xr
import zarr

import quadbound
from quadbound.errors import ParameterError
from quadbound.study import (
    DEFAULT_EVALUATOR,
    OUTPUTS,
    SweepProgress,
    make_grid,
    open_sweep,
    run,
    sweep,
    toy_evaluate_chunk,
)
from quadbound.study.evaluate import evaluate_points, resolve_evaluator
from quadbound.study.grid import resolve_fixed

from .conftest import slow_toy


def assert_same(a, b, rtol=1e-12):
    xr.testing.assert_allclose(a, b, rtol=rtol, atol=0)
    assert a.attrs == b.attrs
    np.testing.assert_array_equal(a["status"].values, b["status"].values)


def test_dataset_layout(toy, grid2):
    ds = sweep(grid2, {"p": 0.5}, evaluator=toy, workers=1, progress=False)
    assert ds["status"].dims == ("r", "pitch_rate")
    assert ds.sizes == {"r": 9, "pitch_rate": 7}
    assert set(ds.data_vars) == {*OUTPUTS, "status"}
    for name in OUTPUTS:
        assert ds[name].attrs["units"] and ds[name].attrs["long_name"]
        assert ds[name].dtype == np.float64
    assert ds["status"].dtype == np.int32
    assert ds["r"].attrs["long_name"] == "relative leg stiffness"
    assert ds.attrs["p"] == 0.5 and ds.attrs["froude"] == 1.5 and "r" not in ds.attrs
    assert ds.attrs["evaluator"] == toy
    assert ds.attrs["quadbound_version"] == quadbound.__version__
    # the toy fails at large pitch rates; failed points are NaN
    failed = ds["status"].values != 0
    assert failed.any() and (~failed).any()
    assert np.isnan(ds["cost_of_locomotion"].values[failed]).all()
    assert np.isfinite(ds["cost_of_locomotion"].values[~failed]).all()


def test_values_equal_single_point_evaluations(toy):
    grid = {"r": "10:30:5", "pitch_rate": "-2:2:5", "j": "0.7,1.0,1.45"}
    fixed = {"froude": 1.8, "leg_damping": 0.2}
    ds = sweep(grid, fixed, evaluator=toy, workers=1, chunk_size=(2, 3, 2), progress=False)
    g = make_grid(grid)
    mesh = np.meshgrid(*g.values, indexing="ij")
    points = {n: m.ravel() for n, m in zip(g.names, mesh, strict=True)}
    single = evaluate_points(toy, points, resolve_fixed(g, fixed))
    for name, values in single.items():
        np.testing.assert_allclose(ds[name].values.ravel(), values, rtol=1e-12, atol=0)


def test_chunking_does_not_change_toy_values(toy, grid2):
    a = sweep(grid2, evaluator=toy, workers=1, chunk_size=(2, 3), progress=False)
    b = sweep(grid2, evaluator=toy, workers=1, chunk_size=(9, 7), progress=False)
    xr.testing.assert_allclose(a, b, rtol=1e-12, atol=0)
    assert a.attrs["chunk_shape"] == [2, 3] and b.attrs["chunk_shape"] == [9, 7]


def test_one_dimensional_grid(toy):
    ds = sweep({"froude": [1.0, 1.5, 2.0]}, evaluator=toy, workers=1, progress=False)
    assert ds["status"].dims == ("froude",)
    assert (ds["status"] == 0).all()


def test_store_equals_memory_and_rerun_computes_nothing(tmp_path, toy, grid2):
    memory = sweep(grid2, evaluator=toy, workers=1, chunk_size=10, progress=False)
    store = tmp_path / "a.zarr"
    first = run(grid2, evaluator=toy, store=store, workers=1, chunk_size=10, progress=False)
    assert first.stats.points_computed == first.stats.points_total == 63
    assert_same(first.dataset, memory)
    again = run(grid2, evaluator=toy, store=store, workers=1, chunk_size=10, progress=False)
    assert again.stats.points_computed == 0
    assert_same(again.dataset, first.dataset)
    assert_same(open_sweep(store, complete=True), memory)


def test_half_written_chunk_is_recomputed(tmp_path, toy, grid2):
    store = tmp_path / "a.zarr"
    ref = run(grid2, evaluator=toy, store=store, workers=1, chunk_size=(3, 3), progress=False)
    n_chunks = ref.stats.chunks_total
    g = zarr.open_group(store, mode="r+")
    # a chunk whose results were (partly) written but whose flag was not: garbage, flag unset
    g["engine/chunk_done"][1, 1] = 0
    g["cost_of_locomotion"][3:6, 3:6] = -99.0
    g["status"][3:6, 3:4] = 7
    # a chunk never written at all
    g["engine/chunk_done"][2, 0] = 0
    for name in (*OUTPUTS, "status"):
        g[name][6:9, 0:3] = g[name].fill_value
    part = open_sweep(store)
    assert (part["status"].values[6:9, 0:3] == -1).all()
    with pytest.raises(ParameterError, match="incomplete: 2 of"):
        open_sweep(store, complete=True)
    again = run(grid2, evaluator=toy, store=store, workers=1, chunk_size=(3, 3), progress=False)
    assert again.stats.chunks_computed == 2 and again.stats.chunks_total == n_chunks
    assert again.stats.points_computed == 18
    assert_same(again.dataset, ref.dataset)


def test_resume_adopts_the_store_chunk_shape(tmp_path, toy):
    grid = {"r": "10:30:41", "pitch_rate": "-2:2:41"}
    store = tmp_path / "a.zarr"
    first = run(grid, evaluator=toy, store=store, workers=1, progress=False)
    # another worker count would choose other chunks; the store's are kept
    again = run(grid, evaluator=toy, store=store, workers=8, progress=False)
    assert again.stats.chunk_shape == first.stats.chunk_shape
    assert again.stats.points_computed == 0


def test_interrupted_creation_is_started_again(tmp_path, toy, grid2):
    store = tmp_path / "a.zarr"
    zarr.open_group(store, mode="w", zarr_format=3, attributes={"sweep_state": "creating"})
    ds = sweep(grid2, evaluator=toy, store=store, workers=1, progress=False)
    assert (ds["status"] != -1).all()
    (tmp_path / "empty.zarr").mkdir()
    sweep(grid2, evaluator=toy, store=tmp_path / "empty.zarr", workers=1, progress=False)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (dict(grid={"r": "10:30:9", "pitch_rate": "-2:2:9"}), "the grid of pitch_rate differs"),
        (dict(grid={"r": "10:30:9"}), "the varied parameters differ"),
        (dict(grid={"pitch_rate": "-2:2:7", "r": "10:30:9"}), "the varied parameters differ"),
        (dict(fixed={"p": 0.7}), "the fixed parameter p differs: store 0.5, asked 0.7"),
        (dict(evaluator=functools.partial(toy_evaluate_chunk, sleep=0.0)), "the evaluator"),
        (dict(chunk_size=(3, 3)), "the chunk shape differs"),
        (dict(version="9.9.9"), "the quadbound version differs: store '"),
    ],
)
def test_store_of_another_sweep_is_refused(tmp_path, toy, grid2, monkeypatch, change, message):
    store = tmp_path / "a.zarr"
    sweep(grid2, {"p": 0.5}, evaluator=toy, store=store, workers=1, progress=False)
    before = (store / "zarr.json").read_bytes()
    if "version" in change:
        monkeypatch.setattr(quadbound, "__version__", change["version"])
    kwargs = dict(evaluator=change.get("evaluator", toy), store=store, workers=1, progress=False)
    if "chunk_size" in change:
        kwargs["chunk_size"] = change["chunk_size"]
    with pytest.raises(ParameterError, match=message) as err:
        sweep(change.get("grid", grid2), change.get("fixed", {"p": 0.5}), **kwargs)
    assert str(store) in str(err.value)
    assert (store / "zarr.json").read_bytes() == before  # untouched


def test_path_that_is_not_a_sweep_store_is_refused(tmp_path, toy, grid2):
    other = tmp_path / "other.zarr"
    zarr.open_group(other, mode="w", zarr_format=3, attributes={"something": 1})
    with pytest.raises(ParameterError, match="not a quadbound sweep store"):
        sweep(grid2, evaluator=toy, store=other, workers=1, progress=False)
    (tmp_path / "file.zarr").write_text("x")
    with pytest.raises(ParameterError, match="not a folder"):
        sweep(grid2, evaluator=toy, store=tmp_path / "file.zarr", workers=1, progress=False)


def test_store_identity_is_recorded(tmp_path, toy, grid2):
    store = tmp_path / "a.zarr"
    sweep(grid2, {"p": 0.5}, evaluator=toy, store=store, workers=1, progress=False)
    ident = json.loads(zarr.open_group(store, mode="r").attrs["sweep_identity"])
    assert ident["fixed"]["p"] == 0.5 and ident["evaluator"] == toy
    assert ident["grid"]["pitch_rate"] == np.linspace(-2, 2, 7).tolist()  # exact


def test_default_evaluator_is_the_gait_evaluator(tmp_path):
    store = tmp_path / "a.zarr"
    ds = sweep({"r": "15:25:3"}, store=store, workers=1, progress=False)
    assert DEFAULT_EVALUATOR == "quadbound.study.evaluate:gait_evaluate_chunk"
    assert ds.attrs["evaluator"] == DEFAULT_EVALUATOR and (ds["status"].values == 0).all()
    assert store.exists()


def test_evaluator_resolution():
    fn, name = resolve_evaluator(toy_evaluate_chunk)
    assert fn is toy_evaluate_chunk and name == "quadbound.study.evaluate:toy_evaluate_chunk"
    _, name = resolve_evaluator(functools.partial(toy_evaluate_chunk, sleep=0.5))
    assert name == "quadbound.study.evaluate:toy_evaluate_chunk(sleep=0.5)"
    for bad, message in [
        ("quadbound.study.evaluate", "package.module:function"),
        ("quadbound.nothing_here:f", "cannot import"),
        ("quadbound.study.evaluate:nothing", "has no attribute"),
        (lambda points, fixed, order: {}, "module-level"),
        (functools.partial(toy_evaluate_chunk, {}), "keyword arguments only"),
        (42, "give 'module:function'"),
    ]:
        with pytest.raises(ParameterError, match=message):
            resolve_evaluator(bad)


def missing_output(points, fixed, order):
    out = toy_evaluate_chunk(points, fixed, order)
    del out["hip_torque"]
    return out


def wrong_length(points, fixed, order):
    out = toy_evaluate_chunk(points, fixed, order)
    out["hip_torque"] = out["hip_torque"][:-1]
    return out


def float_status(points, fixed, order):
    out = toy_evaluate_chunk(points, fixed, order)
    out["status"] = out["status"].astype(float)
    return out


def negative_status(points, fixed, order):
    out = toy_evaluate_chunk(points, fixed, order)
    out["status"][:] = -1
    return out


def extra_output(points, fixed, order):
    return {**toy_evaluate_chunk(points, fixed, order), "bonus": np.zeros(len(order))}


def few_outputs(points, fixed, order):
    out = toy_evaluate_chunk(points, fixed, order)
    return {"cost_of_locomotion": out["cost_of_locomotion"], "status": out["status"]}


few_outputs.outputs = ("cost_of_locomotion",)


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("missing_output", "missing \\['hip_torque'\\]"),
        ("wrong_length", "shape"),
        ("float_status", "status must be integers"),
        ("negative_status", "status must be >= 0"),
        ("extra_output", "unexpected \\['bonus'\\]"),
    ],
)
def test_evaluator_contract_is_checked(name, message, grid2):
    with pytest.raises((ValueError, TypeError), match=message):
        sweep(grid2, evaluator=f"{__name__}:{name}", workers=1, progress=False)


def test_evaluator_may_declare_its_outputs(grid2):
    ds = sweep(grid2, evaluator=f"{__name__}:few_outputs", workers=1, progress=False)
    assert set(ds.data_vars) == {"cost_of_locomotion", "status"}


def test_workers_and_scheduler_are_checked(toy, grid2, monkeypatch):
    monkeypatch.setattr("quadbound.study._engine.CONNECT_TIMEOUT", "1s")
    with pytest.raises(ParameterError, match="not both"):
        sweep(grid2, evaluator=toy, workers=2, scheduler="tcp://127.0.0.1:1")
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ParameterError, match="workers"):
            sweep(grid2, evaluator=toy, workers=bad)
    with pytest.raises(ParameterError, match="cannot connect"):
        sweep(grid2, evaluator=toy, scheduler="tcp://127.0.0.1:1", progress=False)


def test_progress_bar_runs(toy, grid2, capsys):
    ds = sweep(grid2, evaluator=toy, workers=1, progress=True, chunk_size=10)
    assert "points" in capsys.readouterr().err  # on stderr, so that stdout stays clean
    assert ds.sizes == {"r": 9, "pitch_rate": 7}


def test_progress_callable_gets_a_record_per_chunk(toy, grid2):
    """One SweepProgress as the sweep starts (no failures counted yet), one per chunk; the last
    counts the points whose status is a failure."""
    seen = []
    ds = sweep(grid2, evaluator=toy, workers=1, progress=seen.append, chunk_size=21)
    assert seen[0] == SweepProgress(0, 63) and str(seen[0]) == "sweep 0/63 points"
    done = [p.done for p in seen]
    assert done == sorted(done) and done[-1] == 63 and len(seen) > 2
    assert {p.total for p in seen} == {63}
    failed = int((ds.status != 0).sum())
    assert seen[-1] == SweepProgress(63, 63, failed)
    assert str(seen[-1]) == f"sweep 63/63 points ({failed} failed)"


@pytest.fixture(scope="module")
def cluster():
    import logging

    from distributed import Client, LocalCluster

    with (
        LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address="127.0.0.1:0",
            worker_dashboard_address=None,
            silence_logs=logging.ERROR,
        ) as c,
        Client(c, set_as_default=False) as client,
    ):
        yield client


def test_distributed_run_equals_serial(tmp_path, toy, cluster):
    grid = {"r": "10:30:12", "pitch_rate": "-2:2:10", "p": "0.4,0.8"}
    serial = sweep(grid, evaluator=toy, workers=1, chunk_size=16, progress=False)
    dist = run(
        grid,
        evaluator=toy,
        scheduler=cluster,
        chunk_size=16,
        store=tmp_path / "d.zarr",
        progress=False,
    )
    assert dist.stats.backend == "dask" and dist.stats.workers == 2
    assert dist.stats.chunks_computed > 2
    assert_same(dist.dataset, serial)


def test_distributed_task_error_is_reported(toy, cluster, grid2):
    with pytest.raises(RuntimeError, match="missing"):
        sweep(grid2, evaluator=f"{__name__}:missing_output", scheduler=cluster, progress=False)


def test_local_worker_processes_equal_serial(tmp_path, toy):
    grid = {"r": "10:30:12", "pitch_rate": "-2:2:10"}
    serial = sweep(grid, evaluator=toy, workers=1, chunk_size=20, progress=False)
    local = run(grid, evaluator=slow_toy(0.0), workers=2, chunk_size=20, progress=False)
    assert local.stats.backend == "local" and local.stats.workers == 2
    serial_named = serial.assign_attrs(evaluator=local.dataset.attrs["evaluator"])
    assert_same(local.dataset, serial_named)


def test_store_works_where_an_event_loop_runs(tmp_path, toy, grid2):
    """As in a Jupyter notebook: sweep() called while an asyncio loop runs in the thread."""
    import asyncio

    async def main():
        return sweep(grid2, evaluator=toy, store=tmp_path / "a.zarr", workers=1, progress=False)

    ds = asyncio.run(main())
    assert (ds["status"] != -1).all()


def test_store_of_the_old_status_codes_reads_but_does_not_resume(tmp_path, toy, grid2):
    """A store written before the one status table (quadbound/status.py; its identity has no
    ``status_codes``, its status attrs the old codes): open_sweep reads it with the meanings its
    own attrs give; resuming it is refused (its codes would mix with the new ones)."""
    from quadbound.status import meanings_of

    store = tmp_path / "old.zarr"
    sweep(grid2, {"p": 0.5}, evaluator=toy, store=store, workers=1, progress=False)
    _as_first_layout(store)
    group = zarr.open_group(store, mode="r+")
    ident = json.loads(group.attrs["sweep_identity"])
    del ident["status_codes"]
    group.attrs["sweep_identity"] = json.dumps(ident)
    old = {1: "no gait: no pronk at this apex height and speed to start from", 3: "singular"}
    status = zarr.open_array(store / "status", mode="r+")
    status.attrs.update(flag_values=list(old), flag_meanings=list(old.values()))
    ds = open_sweep(store)
    assert meanings_of(ds["status"].attrs) == old
    assert (ds["status"] != -1).all()
    with pytest.raises(ParameterError, match="status codes are of scheme 1"):
        sweep(grid2, {"p": 0.5}, evaluator=toy, store=store, workers=1, progress=False)


def _as_first_layout(store):
    """Turn a store into the first layout: no consolidated metadata, the chunk-done flags
    beside the results instead of in the ``engine`` subgroup."""
    root = json.loads((store / "zarr.json").read_text())
    root.pop("consolidated_metadata", None)
    (store / "zarr.json").write_text(json.dumps(root))
    (store / "engine" / "chunk_done").rename(store / "chunk_done")
    shutil.rmtree(store / "engine")


def test_store_opens_with_xarray_alone_and_without_a_warning(tmp_path, toy, grid2):
    """``xr.open_zarr(path)`` with its defaults opens a sweep store with no warning (the metadata
    is consolidated) and shows the results alone (the engine's flags are in a subgroup)."""
    import warnings

    import xarray as xr

    store = tmp_path / "a.zarr"
    ref = sweep(grid2, evaluator=toy, store=store, workers=1, chunk_size=10, progress=False)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ds = xr.open_zarr(store).load()
    assert "chunk_done" not in ds.variables
    assert set(ds.data_vars) == set(ref.data_vars)
    assert_same(ds.drop_attrs(deep=False), ref.drop_attrs(deep=False))


def test_store_of_the_first_layout_reads_and_resumes(tmp_path, toy, grid2):
    """A store of the first layout (flags beside the results, no consolidated metadata) is read
    as before and resumed: its unset chunks are computed, the rest is kept."""
    store = tmp_path / "old.zarr"
    ref = run(grid2, evaluator=toy, store=store, workers=1, chunk_size=(3, 3), progress=False)
    _as_first_layout(store)
    g = zarr.open_group(store, mode="r+")
    g["chunk_done"][0, 0] = 0
    assert_same(open_sweep(store), ref.dataset)
    again = run(grid2, evaluator=toy, store=store, workers=1, chunk_size=(3, 3), progress=False)
    assert again.stats.chunks_computed == 1
    assert_same(open_sweep(store, complete=True), ref.dataset)
