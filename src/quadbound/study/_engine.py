"""The sweep engine: chunks, execution (serial, local processes, a Dask cluster), resume.

Execution backends:
- serial (``workers=1``): chunks run one after another in this process;
- local processes (``workers`` > 1, default: all cores): where the platform forks (Linux), a
  pool of processes forked from this one after the evaluator's preflight, so that they start
  with its compiled kernels loaded (no start-up import or JIT); a pool that loses a process is
  made anew and the unfinished chunks are submitted again. Elsewhere a
  ``dask.distributed.LocalCluster`` of worker processes with one thread each and
  ``NUMBA_NUM_THREADS=1``, on 127.0.0.1;
- a Dask cluster (``scheduler="tcp://host:port"``, a ``Client`` or a cluster object).

Every chunk is a task; this process writes each result as it arrives (workers need no access
to the store). Tasks are submitted with ``retries`` (an exception in a task is retried), and a
task whose worker dies is rescheduled by the scheduler on another worker; a task that still
fails for lost workers is resubmitted here, up to RESUBMISSIONS times. Results depend only on
the grid, the fixed values, the evaluator and the chunk shape, never on where or in which
order chunks run.
"""

from __future__ import annotations

import logging
import os
import time
import uuid
from dataclasses import asdict, dataclass, field
from pathlib import Path
from types import SimpleNamespace
from typing import TYPE_CHECKING

import numpy as np

import quadbound

from ..errors import ParameterError
from ..jit import can_fork
from . import _store
from .evaluate import (
    DEFAULT_EVALUATOR,
    evaluator_attribute,
    output_names,
    resolve_evaluator,
)
from .grid import Chunk, Grid, choose_chunk_shape, chunk_points, chunks, make_grid, resolve_fixed
from .grid import snake_order as _snake

if TYPE_CHECKING:
    import xarray as xr
from .parameters import PARAMETERS, STATUS_ATTRS
from .progress import progress_bar

TASK_RETRIES = 2
RESUBMISSIONS = 3
CONNECT_TIMEOUT = "10s"
WORKER_ENV = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


@dataclass(frozen=True)
class SweepStats:
    """What a run did and what it cost (seconds). The run counts into a mutable copy
    (:func:`_tally`) and freezes it at its end."""

    points_total: int = 0
    points_computed: int = 0
    points_failed: int = 0  # among those computed in this run
    chunks_total: int = 0
    chunks_computed: int = 0
    chunk_shape: tuple[int, ...] = ()
    workers: int = 1
    backend: str = "serial"
    wall: float = 0.0  # from the first submission to the last write
    startup: float = 0.0  # starting a local cluster or connecting to one
    compute: float = 0.0  # sum over chunks of the evaluator's own time, on the workers
    write: float = 0.0  # sum of the time spent storing results, in this process
    resubmitted: int = 0
    chunk_times: tuple[float, ...] = field(default=(), repr=False)

    @property
    def overhead_fraction(self) -> float:
        """1 - evaluator time / (wall time x workers): what the engine costs on top."""
        busy = self.wall * max(self.workers, 1)
        return float("nan") if busy <= 0 else 1.0 - self.compute / busy

    @property
    def overhead_per_chunk(self) -> float:
        n = max(self.chunks_computed, 1)
        return (self.wall * max(self.workers, 1) - self.compute) / n

    def to_dict(self) -> dict:
        return {
            **asdict(self),
            "chunk_shape": list(self.chunk_shape),
            "chunk_times": list(self.chunk_times),
        }


def _tally(points_total: int) -> SimpleNamespace:
    """A run's counters, SweepStats' fields as mutable attributes."""
    tally = SimpleNamespace(**asdict(SweepStats(points_total=points_total)))
    tally.chunk_times = []
    return tally


def _frozen(tally: SimpleNamespace) -> SweepStats:
    return SweepStats(**{**vars(tally), "chunk_times": tuple(tally.chunk_times)})


@dataclass(frozen=True)
class SweepOutcome:
    """The sweep's Dataset and what the run did."""

    dataset: xr.Dataset
    stats: SweepStats

    def to_xarray(self):
        return self.dataset

    def to_dict(self) -> dict:
        return {"stats": self.stats.to_dict(), "dims": dict(self.dataset.sizes)}


def _evaluate_task(evaluator, points, fixed, order, outputs):
    """Run on a worker: call the evaluator on one chunk and check what it returns.

    Returns (results, seconds spent in the evaluator, the worker's quadbound version)."""
    t0 = time.perf_counter()
    result = evaluator(points, fixed, order)
    elapsed = time.perf_counter() - t0
    return _checked(result, outputs, len(order)), elapsed, quadbound.__version__


def _checked(result, outputs, n) -> dict:
    if not isinstance(result, dict):
        raise TypeError(f"the evaluator returned {type(result).__name__}, not a dict of arrays")
    missing = [k for k in (*outputs, "status") if k not in result]
    extra = [k for k in result if k not in outputs and k != "status"]
    problems = [f"missing {missing}"] if missing else []
    if extra:
        problems.append(f"unexpected {extra} (declare them in its `outputs` attribute)")
    if problems:
        raise ValueError(f"the evaluator's outputs do not match: {'; '.join(problems)}")
    out = {}
    for k in (*outputs, "status"):
        a = np.asarray(result[k])
        if a.shape != (n,):
            raise ValueError(f"the evaluator's {k} has shape {a.shape}, expected ({n},)")
        if k == "status":
            if not np.issubdtype(a.dtype, np.integer):
                raise TypeError(f"the evaluator's status must be integers, got {a.dtype}")
            if (a < 0).any():
                raise ValueError("the evaluator's status must be >= 0 (-1 means not computed)")
            out[k] = a.astype(np.int32)
        else:
            out[k] = a.astype(np.float64)
    return out


def _task_args(grid: Grid, chunk: Chunk, fixed: dict):
    return chunk_points(grid, chunk), dict(fixed), _snake(chunk.shape)


def _blocks(result: dict, chunk: Chunk) -> dict:
    return {k: v.reshape(chunk.shape) for k, v in result.items()}


def run(
    grid,
    fixed=None,
    *,
    evaluator=DEFAULT_EVALUATOR,
    store=None,
    scheduler=None,
    workers=None,
    chunk_size=None,
    progress=None,
) -> SweepOutcome:
    """:func:`quadbound.study.sweep` with the run's statistics (for benchmarks and tests)."""
    g = make_grid(grid)
    fixed_all = resolve_fixed(g, fixed)
    fn, name = resolve_evaluator(evaluator)
    outputs = output_names(fn)
    if workers is not None and scheduler is not None:
        raise ParameterError("give either workers (local processes) or scheduler, not both")
    if workers is not None:
        if isinstance(workers, bool) or not isinstance(workers, int | np.integer) or workers < 1:
            raise ParameterError(f"workers = {workers!r} is invalid: it must be an integer >= 1")
        workers = int(workers)
    if store is not None:
        store = Path(store)
    preflight = evaluator_attribute(fn, "preflight")
    if preflight is not None:
        preflight()
    meanings = evaluator_attribute(fn, "status_meanings")
    status_meta = _store.status_attrs(meanings)

    stats = _tally(g.size)
    client, cleanup = None, []
    try:
        if scheduler is not None:
            t0 = time.perf_counter()
            client, cleanup = _connect(scheduler)
            n_workers = max(len(client.scheduler_info()["workers"]), 1)
            stats.startup = time.perf_counter() - t0
            stats.backend = "dask"
        else:
            n_workers = workers if workers is not None else (os.cpu_count() or 1)
            stats.backend = "serial" if n_workers == 1 else "local"
        stats.workers = n_workers

        chunk_shape = choose_chunk_shape(g.shape, n_workers, chunk_size)
        sink, chunk_shape = _open_sink(
            store, g, fixed_all, name, outputs, chunk_shape, chunk_size, status_meta
        )
        cleanup.insert(0, sink.close)
        stats.chunk_shape = chunk_shape
        todo = [c for c in chunks(g.shape, chunk_shape) if not sink.done[c.index]]
        stats.chunks_total = int(sink.done.size)
        done_points = g.size - sum(c.size for c in todo)

        if stats.backend == "local" and len(todo) == 1:  # a cluster would only cost time
            stats.backend, stats.workers = "serial", 1
        with progress_bar(progress, g.size, done_points, store) as bar:
            if not todo:
                pass
            elif stats.backend == "serial":
                _run_serial(fn, g, fixed_all, outputs, todo, sink, stats, bar)
            elif client is None and can_fork():
                _run_forked(n_workers, fn, g, fixed_all, outputs, todo, sink, stats, bar)
            else:
                if client is None:
                    t0 = time.perf_counter()
                    client, more = _local_cluster(n_workers)
                    cleanup.extend(more)
                    stats.startup = time.perf_counter() - t0
                _run_distributed(client, fn, g, fixed_all, outputs, todo, sink, stats, bar)
        ident = _store.identity(g, fixed_all, name, quadbound.__version__, chunk_shape, outputs)
        attrs = _store.dataset_attrs(ident)
        if store is None:
            ds = _dataset(g, sink.data, outputs, attrs, status_meta)
        else:
            sink.close()
            ds = _store.open_sweep(store)
    finally:
        for fn_close in reversed(cleanup):
            try:
                fn_close()
            except Exception:  # closing must never hide the real error
                logging.getLogger(__name__).debug("cleanup failed", exc_info=True)
    return SweepOutcome(ds, _frozen(stats))


def sweep(
    grid,
    fixed=None,
    *,
    evaluator=DEFAULT_EVALUATOR,
    store=None,
    scheduler=None,
    workers=None,
    chunk_size=None,
    progress=None,
):
    """Evaluate a point evaluator over a grid of parameters; an ``xarray.Dataset``.

    grid: mapping of varied parameter names (see ``quadbound.study.PARAMETERS``) to strictly
        increasing values (arrays, lists, or spec strings ``"10:30:41"`` / ``"10,15,20"``). The
        dataset has one dimension per entry, in this order.
    fixed: values of other parameters (defaults: ``quadbound.study.DEFAULTS``).
    evaluator: ``"module:function"`` or a module-level function following the contract of
        :mod:`quadbound.study.evaluate`; default: the gait evaluator.
    store: a Zarr store path (``*.zarr``). Results are written as chunks finish; running the same
        call again computes only what is missing. A store of another sweep is refused.
    scheduler: a Dask scheduler address ``"tcp://host:port"``, a ``distributed.Client`` or a
        cluster object. Not together with ``workers``. Its workers need the same quadbound
        version (checked) and should run one thread each with ``NUMBA_NUM_THREADS=1``
        (``dask worker --nthreads 1``); the store is written by this process only.
    workers: number of local worker processes (default: all cores); 1 runs in this process.
    chunk_size: points per chunk (int) or the chunk extent per dimension (sequence); default:
        chosen from the grid size and the number of workers (adopted from the store on resume).
    progress: show a progress bar; default: only when the output is a terminal. A callable
        receives a :class:`SweepProgress` as the sweep starts and one per finished chunk
        instead (str() of one: "sweep 120/336 points (3 failed)").

    Returns a Dataset with every output as a variable and ``status`` (0 ok, -1 not computed,
    other: the evaluator's failure code), with units and meanings in ``attrs``; the dataset's
    attrs hold the fixed parameters, the evaluator name, the quadbound version and the chunk
    shape. Bad input raises ParameterError before any work starts.
    """
    return run(
        grid,
        fixed,
        evaluator=evaluator,
        store=store,
        scheduler=scheduler,
        workers=workers,
        chunk_size=chunk_size,
        progress=progress,
    ).dataset


def _open_sink(store, g, fixed_all, name, outputs, chunk_shape, chunk_size, status_meta):
    if store is None:
        return _store.MemorySink(g, outputs, chunk_shape), chunk_shape
    # on resume, the store's chunk shape wins over the automatic one (results depend on it)
    if chunk_size is None and store.exists():
        stored = _peek_identity(store)
        if stored is not None and stored.get("grid") and list(stored["grid"]) == list(g.names):
            shape = tuple(stored.get("chunk_shape", chunk_shape))
            if len(shape) == len(chunk_shape):
                chunk_shape = shape
    ident = _store.identity(g, fixed_all, name, quadbound.__version__, chunk_shape, outputs)
    sink = _store.ZarrSink(store, ident, g, _store.dataset_attrs(ident), status_meta)
    return sink, chunk_shape


def _peek_identity(store: Path):
    import json

    try:
        group = _store._open_existing(store)
    except ParameterError:
        return None
    if group is None:
        return None
    try:
        return json.loads(group.attrs[_store.IDENTITY_KEY])
    except (KeyError, TypeError, ValueError):
        return None


def _dataset(g: Grid, data: dict, outputs, attrs: dict, status_meta: dict):
    import xarray as xr

    dims = g.names
    coords = {
        n: xr.Variable((n,), v, attrs=PARAMETERS[n].attrs())
        for n, v in zip(g.names, g.values, strict=True)
    }
    variables = {n: xr.Variable(dims, data[n], attrs=_store.variable_attrs(n)) for n in outputs}
    variables["status"] = xr.Variable(dims, data["status"], attrs=status_meta)
    return xr.Dataset(variables, coords=coords, attrs=attrs)


# --- execution ------------------------------------------------------------------------------------


def _record(sink, chunk, result, elapsed, stats, bar):
    t0 = time.perf_counter()
    sink.write(chunk, _blocks(result, chunk))
    stats.write += time.perf_counter() - t0
    stats.compute += elapsed
    stats.chunk_times.append(elapsed)
    stats.chunks_computed += 1
    stats.points_computed += chunk.size
    failed = int((result["status"] != 0).sum())
    stats.points_failed += failed
    bar.advance(chunk.size, failed)


def _run_serial(fn, g, fixed_all, outputs, todo, sink, stats, bar):
    t_start = time.perf_counter()
    for chunk in todo:
        result, elapsed, _ = _evaluate_task(fn, *_task_args(g, chunk, fixed_all), outputs)
        _record(sink, chunk, result, elapsed, stats, bar)
    stats.wall = time.perf_counter() - t_start


def _run_distributed(client, fn, g, fixed_all, outputs, todo, sink, stats, bar):
    from distributed import as_completed

    run_id = uuid.uuid4().hex[:8]
    attempts = {}

    def submit(i, chunk):
        attempts[i] = attempts.get(i, 0) + 1
        fut = client.submit(
            _evaluate_task,
            fn,
            *_task_args(g, chunk, fixed_all),
            outputs,
            key=f"quadbound-chunk-{run_id}-{i}-{attempts[i]}",
            retries=TASK_RETRIES,
            pure=False,
        )
        owner[fut.key] = i
        return fut

    owner: dict[str, int] = {}
    t_start = time.perf_counter()
    futures = [submit(i, c) for i, c in enumerate(todo)]
    # results are gathered in the background as tasks finish, not one round trip each here
    pending = as_completed(futures, loop=client.loop, with_results=True, raise_errors=False)
    for fut, payload in pending:
        i = owner.pop(fut.key)
        chunk = todo[i]
        state = fut.status
        fut.release()
        if state != "finished":
            exc = payload[1] if isinstance(payload, tuple) and len(payload) == 3 else payload
            if _worker_lost(exc) and attempts[i] <= RESUBMISSIONS:
                stats.resubmitted += 1
                pending.add(submit(i, chunk))
                continue
            raise RuntimeError(
                f"chunk {chunk.index} (points {_chunk_text(g, chunk)}) failed: "
                f"{type(exc).__name__}: {exc}"
            ) from (exc if isinstance(exc, BaseException) else None)
        result, elapsed, version = payload
        if version != quadbound.__version__:
            raise RuntimeError(
                f"a Dask worker runs quadbound {version}, this process {quadbound.__version__}: "
                "results would mix versions; install the same version on every worker"
            )
        _record(sink, chunk, result, elapsed, stats, bar)
    stats.wall = time.perf_counter() - t_start


def _run_forked(n_workers, fn, g, fixed_all, outputs, todo, sink, stats, bar):
    """Chunks on a pool of forked processes; a pool broken by a lost process is replaced and
    what had not finished is submitted again (up to RESUBMISSIONS times)."""
    import multiprocessing as mp
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    t_start = time.perf_counter()
    left = dict(enumerate(todo))
    for attempt in range(RESUBMISSIONS + 1):
        t0 = time.perf_counter()
        pool = ProcessPoolExecutor(
            n_workers,
            mp_context=mp.get_context("fork"),
            initializer=os.environ.update,
            initargs=(WORKER_ENV,),
        )
        stats.startup += time.perf_counter() - t0
        try:
            futures = {
                pool.submit(_evaluate_task, fn, *_task_args(g, c, fixed_all), outputs): i
                for i, c in left.items()
            }
            while futures:
                done, _ = wait(futures, return_when=FIRST_COMPLETED)
                for fut in done:
                    i = futures.pop(fut)
                    exc = fut.exception()
                    if exc is not None and not isinstance(exc, BrokenProcessPool):
                        raise RuntimeError(
                            f"chunk {left[i].index} (points {_chunk_text(g, left[i])}) failed: "
                            f"{type(exc).__name__}: {exc}"
                        ) from exc
                    result, elapsed, _ = fut.result()
                    _record(sink, left.pop(i), result, elapsed, stats, bar)
            break
        except BrokenProcessPool:
            if attempt == RESUBMISSIONS:
                raise RuntimeError(
                    f"the local worker processes died {attempt + 1} times; {len(left)} chunks "
                    "were not computed (run again to resume from the store)"
                ) from None
            stats.resubmitted += len(left)
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
    stats.wall = time.perf_counter() - t_start


def _worker_lost(exc) -> bool:
    from distributed.comm.core import CommClosedError
    from distributed.scheduler import KilledWorker

    return isinstance(exc, KilledWorker | CommClosedError)


def _chunk_text(g: Grid, chunk: Chunk) -> str:
    parts = []
    for n, v, s in zip(g.names, g.values, chunk.slices, strict=True):
        parts.append(f"{n} {v[s.start]:g}..{v[s.stop - 1]:g}")
    return ", ".join(parts)


def _connect(scheduler):
    """(client, cleanups) for an address, a Client or a cluster object."""
    from distributed import Client

    if isinstance(scheduler, Client):
        return scheduler, []
    if isinstance(scheduler, str):
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT, set_as_default=False)
        except (OSError, TimeoutError) as exc:
            raise ParameterError(
                f"cannot connect to the Dask scheduler at {scheduler}: {exc}"
            ) from None
        return client, [client.close]
    if hasattr(scheduler, "scheduler_address"):
        client = Client(scheduler, set_as_default=False)
        return client, [client.close]
    raise ParameterError(
        f"scheduler = {scheduler!r} is invalid: give an address 'tcp://host:port', a "
        "distributed.Client or a cluster"
    )


def _local_cluster(n_workers: int):
    from distributed import Client, LocalCluster

    cluster = LocalCluster(
        n_workers=n_workers,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address="127.0.0.1:0",  # the scheduler's HTTP server (health, metrics)
        worker_dashboard_address=None,
        silence_logs=logging.ERROR,
        env=dict(WORKER_ENV),
    )
    client = Client(cluster, set_as_default=False)
    return client, [cluster.close, client.close]


__all__ = ["STATUS_ATTRS", "SweepOutcome", "SweepStats", "run", "sweep"]
