"""Where a sweep's results go: memory, or a Zarr store that a later run resumes.

Layout of a store (Zarr format 3, one group): a coordinate array per varied parameter, one array
per output plus ``status`` (int32, -1 where not computed), all chunked exactly like the sweep's
chunks so that each chunk is written to its own region (its own files), and in the subgroup
``engine`` the engine's bookkeeping ``chunk_done`` (uint8, one element per chunk, each in its
own file), set for a chunk only after all its results are written; ``xr.open_zarr`` of the store
shows the results alone. A chunk whose flag is not set is recomputed on resume, so a chunk
half-written when the process died is never trusted. Zarr's local store writes each file to a
temporary name and renames it, so a flag file is either there or not. The metadata is
consolidated once the store is created (writing chunks leaves it unchanged), so
``xr.open_zarr(path)`` opens it without a warning. Stores of the first layout (the flags beside
the results, no consolidated metadata) are read and resumed as well.

The group attribute ``sweep_identity`` (JSON) holds what the results depend on: the grid, the
fixed parameters, the evaluator, the quadbound version, the chunk shape, the outputs. It is
written last when the store is created (until then ``sweep_state`` is "creating", and such a
store is simply created again); a run whose identity differs is refused, naming the difference.
"""

from __future__ import annotations

import json
import shutil
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..status import SCHEME
from .grid import Grid, chunk_grid_shape
from .parameters import NOT_COMPUTED, OUTPUTS, PARAMETERS, STATUS_ATTRS

IDENTITY_KEY = "sweep_identity"
STATE_KEY = "sweep_state"
DONE = "chunk_done"
ENGINE = "engine"  # the subgroup of the engine's bookkeeping (not opened with the results)
FORMAT = 1
STATUS_SCHEME = SCHEME  # the status codes the store's status holds (stores without: 1)


def identity(grid: Grid, fixed: dict, evaluator: str, version: str, chunk_shape, outputs) -> dict:
    return {
        "format": FORMAT,
        "grid": {n: [float(x) for x in v] for n, v in zip(grid.names, grid.values, strict=True)},
        "fixed": {n: float(x) for n, x in fixed.items()},
        "evaluator": evaluator,
        "quadbound_version": version,
        "chunk_shape": [int(c) for c in chunk_shape],
        "outputs": list(outputs),
        "status_codes": STATUS_SCHEME,
    }


def dataset_attrs(ident: dict) -> dict:
    """The dataset's attrs: the fixed parameters (one attr each), the evaluator, the version."""
    return {
        "title": "quadbound parametric study",
        "varied_parameters": list(ident["grid"]),
        "fixed_parameters": list(ident["fixed"]),
        **ident["fixed"],
        "evaluator": ident["evaluator"],
        "quadbound_version": ident["quadbound_version"],
        "chunk_shape": list(ident["chunk_shape"]),
    }


def status_attrs(status_meanings: dict | None) -> dict:
    attrs: dict[str, Any] = dict(STATUS_ATTRS)
    if status_meanings:
        attrs["flag_values"] = [int(k) for k in sorted(status_meanings)]
        attrs["flag_meanings"] = [str(status_meanings[k]) for k in sorted(status_meanings)]
    return attrs


def variable_attrs(name: str) -> dict:
    out = OUTPUTS.get(name)
    return out.attrs() if out is not None else {"long_name": name}


def describe_difference(stored: dict, wanted: dict) -> str | None:
    """A sentence naming how two identities differ, None if they are the same."""
    if stored.get("format") != wanted["format"]:
        return f"the store has layout format {stored.get('format')}, this tool writes {FORMAT}"
    sg, wg = stored.get("grid", {}), wanted["grid"]
    if list(sg) != list(wg):
        return f"the varied parameters differ: store {list(sg)}, asked {list(wg)}"
    for n in wg:
        if sg[n] != wg[n]:
            return f"the grid of {n} differs: store {_values(sg[n])}, asked {_values(wg[n])}"
    sf, wf = stored.get("fixed", {}), wanted["fixed"]
    for n in wf:
        if n not in sf:
            return f"the fixed parameter {n} = {wf[n]:g} is not in the store"
        if sf[n] != wf[n]:
            return f"the fixed parameter {n} differs: store {sf[n]!r}, asked {wf[n]!r}"
    extra = [n for n in sf if n not in wf]
    if extra:
        return f"the store fixes {', '.join(extra)}, which this run does not"
    if stored.get("status_codes") != wanted["status_codes"]:
        return (
            f"the store's status codes are of scheme {stored.get('status_codes', 1)}, this tool "
            f"writes scheme {wanted['status_codes']} (quadbound/status.py); the store stays "
            "readable (its status attrs give its codes' meanings): sweep into a new store"
        )
    for key, what in (
        ("evaluator", "the evaluator"),
        ("quadbound_version", "the quadbound version"),
        ("outputs", "the outputs"),
    ):
        if stored.get(key) != wanted[key]:
            return f"{what} differs: store {stored.get(key)!r}, asked {wanted[key]!r}"
    if stored.get("chunk_shape") != wanted["chunk_shape"]:
        return (
            f"the chunk shape differs: store {stored.get('chunk_shape')}, asked "
            f"{wanted['chunk_shape']}"
        )
    return None


def _values(v: list) -> str:
    if len(v) <= 4:
        return "[" + ", ".join(f"{x:.10g}" for x in v) + "]"
    return f"{len(v)} values {v[0]:.10g} .. {v[-1]:.10g}"


# --- sinks ----------------------------------------------------------------------------------------


class MemorySink:
    """Results kept in numpy arrays."""

    def __init__(self, grid: Grid, outputs, chunk_shape):
        self.grid = grid
        self.outputs = tuple(outputs)
        self.data = {n: np.full(grid.shape, np.nan) for n in self.outputs}
        self.data["status"] = np.full(grid.shape, NOT_COMPUTED, dtype=np.int32)
        self.done = np.zeros(chunk_grid_shape(grid.shape, chunk_shape), dtype=bool)

    def write(self, chunk, results: dict) -> None:
        for n, block in results.items():
            self.data[n][chunk.slices] = block
        self.done[chunk.index] = True

    def close(self) -> None:
        pass


class ZarrSink:
    """Results streamed into a Zarr store, one region per chunk, the done flag last."""

    def __init__(self, path, ident: dict, grid: Grid, attrs: dict, status_meta: dict):

        self.path = Path(path)
        self.grid = grid
        self.outputs = tuple(ident["outputs"])
        self.chunk_shape = tuple(ident["chunk_shape"])
        group = _open_existing(self.path)
        if group is None:
            group = _create(self.path, ident, grid, attrs, status_meta)
        else:
            stored = _stored_identity(group, self.path)
            why = describe_difference(stored, ident)
            if why is not None:
                raise ParameterError(
                    f"the store {self.path} holds a different sweep: {why}; give another --out "
                    "path (or delete the store to start again)"
                )
        self._group = group
        self._arrays = {n: group[n] for n in (*self.outputs, "status")}
        self._arrays[DONE] = _done_flags(group)
        self.done = np.asarray(self._arrays[DONE][...], dtype=bool)

    def write(self, chunk, results: dict) -> None:
        # plain synchronous writes: they also work where an event loop already runs (Jupyter);
        # writing the 15 regions concurrently would save only ~25 %
        for n in (*self.outputs, "status"):
            self._arrays[n][chunk.slices] = results[n]
        # only now is the chunk complete: set its flag
        flag = tuple(slice(i, i + 1) for i in chunk.index)
        self._arrays[DONE][flag] = np.ones((1,) * len(chunk.index), dtype=np.uint8)
        self.done[chunk.index] = True

    def close(self) -> None:
        self._arrays = {}


def _open_existing(path: Path):
    """The store's group, or None when there is nothing to resume (no store, an empty folder,
    or a store whose creation was interrupted)."""
    import zarr

    if not path.exists():
        return None
    if not path.is_dir():
        raise ParameterError(f"the store {path} exists and is not a folder (a Zarr store)")
    entries = [p for p in path.iterdir() if not p.name.endswith(".partial")]
    if not entries:
        return None
    try:
        group = zarr.open_group(path, mode="r+")
    except Exception as exc:  # zarr raises several kinds for "not a group"
        raise ParameterError(
            f"the store {path} exists and is not a Zarr group ({type(exc).__name__}); "
            "give another path"
        ) from None
    state = group.attrs.get(STATE_KEY)
    if state == "creating":
        return None
    if IDENTITY_KEY not in group.attrs:
        raise ParameterError(f"the store {path} is not a quadbound sweep store; give another path")
    return group


def _stored_identity(group, path) -> dict:
    try:
        return json.loads(group.attrs[IDENTITY_KEY])
    except (TypeError, ValueError):
        raise ParameterError(f"the store {path} has an unreadable sweep identity") from None


def _create(path: Path, ident: dict, grid: Grid, attrs: dict, status_meta: dict):
    import zarr

    if path.exists():
        shutil.rmtree(path)
    group = zarr.open_group(path, mode="w", zarr_format=3, attributes={STATE_KEY: "creating"})
    dims = list(grid.names)
    for name, values in zip(grid.names, grid.values, strict=True):
        a = group.create_array(
            name,
            shape=values.shape,
            chunks=values.shape,
            dtype="float64",
            fill_value=np.nan,
            dimension_names=[name],
            attributes=PARAMETERS[name].attrs(),
        )
        a[...] = values
    chunks = tuple(ident["chunk_shape"])
    for name in ident["outputs"]:
        group.create_array(
            name,
            shape=grid.shape,
            chunks=chunks,
            dtype="float64",
            fill_value=np.nan,
            dimension_names=dims,
            attributes=variable_attrs(name),
        )
    group.create_array(
        "status",
        shape=grid.shape,
        chunks=chunks,
        dtype="int32",
        fill_value=NOT_COMPUTED,
        dimension_names=dims,
        attributes=status_meta,
    )
    group.create_group(ENGINE).create_array(
        DONE,
        shape=chunk_grid_shape(grid.shape, chunks),
        chunks=(1,) * len(dims),
        dtype="uint8",
        fill_value=0,
        dimension_names=[f"chunk_{n}" for n in dims],
        attributes={
            "long_name": "chunk finished",
            "description": "1 once every result of the chunk is written; chunk extents in "
            "the chunk_shape attribute of the group",
        },
    )
    group.attrs.update({**attrs, IDENTITY_KEY: json.dumps(ident), STATE_KEY: "ready"})
    with warnings.catch_warnings():  # consolidated metadata is zarr-python's v3 extension,
        warnings.filterwarnings("ignore", "Consolidated metadata", UserWarning)  # as xarray's
        zarr.consolidate_metadata(path, zarr_format=3)  # chunk writes leave the metadata as is
    return zarr.open_group(path, mode="r+")


def _done_flags(group):
    """The chunk-done flags: in the engine's subgroup (stores before that: beside the results)."""
    return group[f"{ENGINE}/{DONE}"] if ENGINE in group else group[DONE]


def open_sweep(path, *, complete: bool = False):
    """The sweep dataset stored at ``path`` (loaded into memory).

    Points not computed yet (an interrupted sweep) have status -1 and NaN outputs; with
    ``complete`` such a store raises ParameterError instead.
    """
    import xarray as xr

    path = Path(path)
    if not path.exists():
        raise ParameterError(f"the store {path} does not exist")
    group = _open_existing(path)
    if group is None:
        raise ParameterError(f"the store {path} holds no sweep (its creation was interrupted)")
    done = np.asarray(_done_flags(group)[...], dtype=bool)
    consolidated = group.metadata.consolidated_metadata is not None  # older stores: without
    ds = xr.open_zarr(path, consolidated=consolidated, zarr_format=3, chunks=None)
    ds = ds.drop_vars(DONE, errors="ignore").load()  # older stores hold the flags beside
    ds.close()
    for key in (IDENTITY_KEY, STATE_KEY):
        ds.attrs.pop(key, None)
    if complete and not done.all():
        missing = int((~done).sum())
        raise ParameterError(
            f"the store {path} is incomplete: {missing} of {done.size} chunks are not computed; "
            "run the same sweep again to finish it"
        )
    return ds
