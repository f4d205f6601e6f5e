"""Sweep grids: parsing and checking, the split into chunks, and the path through a chunk.

A grid is an ordered mapping from varied parameter names to strictly increasing 1-d arrays; the
sweep's dataset has one dimension per entry, in that order (the last one varies fastest). It is
cut into rectangular chunks (blocks of neighbouring grid points); the evaluator walks each
chunk along a boustrophedon ("snake") path so that consecutive points are grid neighbours.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .parameters import DEFAULTS, PARAMETERS, check_fixed, check_name

MAX_POINTS = 10_000_000

# Chunk size rule (see choose_chunk_shape): aim at CHUNKS_PER_WORKER chunks per worker for load
# balance, within [MIN_CHUNK_POINTS, MAX_CHUNK_POINTS] points (a chunk ends up with more than half
# the target). The engine costs ~15-25 ms of worker time per chunk (benchmarks/bench_sweep.py:
# Dask round trip ~10 ms, Zarr write of 15 variables ~17-20 ms, overlapped with the workers'
# compute); a warm-started gait point costs ~1-2 ms (find_gait ~0.8 ms, plus its energetics),
# so chunks of >= 500 points keep the overhead under ~4 %. MAX_CHUNK_POINTS bounds what a kill
# can lose and sets the progress granularity.
CHUNKS_PER_WORKER = 4
MIN_CHUNK_POINTS = 1000
MAX_CHUNK_POINTS = 4096


def parse_values(name: str, spec: str) -> np.ndarray:
    """Values of ``name`` from ``start:stop:count`` (both ends included) or ``a,b,c``."""
    text = spec.strip()
    if not text:
        raise ParameterError(f"grid {name} is empty: give start:stop:count or a comma list")
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise ParameterError(
                f"grid {name} = '{spec}' is invalid: a range is start:stop:count, e.g. 10:30:41"
            )
        start, stop = (_number(name, s, spec) for s in parts[:2])
        try:
            count = int(parts[2])
        except ValueError:
            raise ParameterError(
                f"grid {name} = '{spec}' is invalid: the count '{parts[2]}' is not an integer"
            ) from None
        if count < 1:
            raise ParameterError(f"grid {name} = '{spec}' is invalid: the count must be >= 1")
        if count == 1 and start != stop:
            raise ParameterError(
                f"grid {name} = '{spec}' is invalid: one value needs start == stop "
                f"(or give the single value, {name}={start:g})"
            )
        if count > 1 and not stop > start:
            raise ParameterError(
                f"grid {name} = '{spec}' is invalid: stop must be larger than start"
            )
        return np.linspace(start, stop, count)
    items = text.split(",")
    if any(not s.strip() for s in items):
        raise ParameterError(f"grid {name} = '{spec}' is invalid: it has an empty item")
    return np.array([_number(name, s, spec) for s in items])


def _number(name: str, text: str, spec: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise ParameterError(
            f"grid {name} = '{spec}' is invalid: '{text}' is not a number"
        ) from None
    if not math.isfinite(x):
        raise ParameterError(f"grid {name} = '{spec}' is invalid: '{text.strip()}' is not finite")
    return x


def parse_assignment(text: str, *, option: str = "--vary") -> tuple[str, str]:
    """('r', '10:30:41') from 'r=10:30:41'; the name is checked."""
    name, sep, value = text.partition("=")
    name = name.strip()
    if not sep or not name:
        raise ParameterError(f"{option} '{text}' is invalid: write NAME=VALUES, e.g. r=10:30:41")
    check_name(name)
    return name, value


def parse_grid(specs: Sequence[str]) -> dict[str, np.ndarray]:
    """The grid of CLI specs such as ``["r=10:30:41", "pitch_rate=-2,0,2"]``."""
    grid: dict[str, np.ndarray] = {}
    for text in specs:
        name, value = parse_assignment(text)
        if name in grid:
            raise ParameterError(f"--vary {name} is given twice")
        grid[name] = parse_values(name, value)
    return grid


def parse_fixed(specs: Sequence[str]) -> dict[str, float]:
    """The fixed values of CLI specs such as ``["p=0.5", "froude=2"]``."""
    fixed: dict[str, float] = {}
    for text in specs:
        name, value = parse_assignment(text, option="--set")
        if name in fixed:
            raise ParameterError(f"--set {name} is given twice")
        fixed[name] = PARAMETERS[name].check(value.strip(), what=f"--set {name}")
    return fixed


@dataclass(frozen=True, eq=False)
class Grid:
    """A checked grid: varied names (dataset dimension order) and their values."""

    names: tuple[str, ...]
    values: tuple[np.ndarray, ...]

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(v) for v in self.values)

    @property
    def size(self) -> int:
        return math.prod(self.shape)

    def as_dict(self) -> dict[str, np.ndarray]:
        return dict(zip(self.names, self.values, strict=True))

    def __eq__(self, other):
        return (
            isinstance(other, Grid)
            and self.names == other.names
            and all(np.array_equal(a, b) for a, b in zip(self.values, other.values, strict=True))
        )

    __hash__ = None  # type: ignore[assignment]  # equal grids compare by value: unhashable


def make_grid(grid) -> Grid:
    """Check a grid given as a mapping of names to values (arrays, lists, scalars or spec strings).

    Refused, before any work starts: no varied parameter, an unknown name (with a suggestion),
    empty values, NaN or infinite values, values outside the parameter's allowed range, and
    values that are not strictly increasing (which includes duplicates).
    """
    if isinstance(grid, Grid):
        return grid
    if not isinstance(grid, Mapping):
        raise ParameterError(
            f"grid = {grid!r} is invalid: it must map parameter names to values, "
            "e.g. {'r': np.linspace(10, 30, 41)}"
        )
    if not grid:
        raise ParameterError("the grid is empty: vary at least one parameter")
    names, values = [], []
    for name, raw in grid.items():
        name = check_name(str(name), what="grid parameter")
        v = parse_values(name, raw) if isinstance(raw, str) else _array(name, raw)
        if v.size == 0:
            raise ParameterError(f"grid {name} is empty: give at least one value")
        bad = ~np.isfinite(v)
        if bad.any():
            raise ParameterError(
                f"grid {name} has a value that is not finite ({v[bad][0]!r}): all must be finite"
            )
        steps = np.diff(v)
        if (steps <= 0).any():
            i = int(np.argmax(steps <= 0))
            what = "a duplicate value" if steps[i] == 0 else "values that decrease"
            raise ParameterError(
                f"grid {name} has {what} ({v[i]:g} then {v[i + 1]:g}): values must be "
                "strictly increasing"
            )
        par = PARAMETERS[name]
        for x in (v[0], v[-1]):
            par.check(x, what=f"grid {name} value")
        names.append(name)
        values.append(v)
    out = Grid(tuple(names), tuple(values))
    if out.size > MAX_POINTS:
        raise ParameterError(
            f"the grid has {out.size:,} points ({' x '.join(map(str, out.shape))}); "
            f"the limit is {MAX_POINTS:,}"
        )
    return out


def _array(name: str, raw) -> np.ndarray:
    try:
        v = np.asarray(raw, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"grid {name} = {raw!r} is invalid: it must be numbers") from None
    if v.ndim == 0:
        v = v.reshape(1)
    if v.ndim != 1:
        raise ParameterError(f"grid {name} is invalid: it must be 1-d, got shape {v.shape}")
    return v.copy()


def resolve_fixed(grid: Grid, fixed) -> dict[str, float]:
    """All parameters not varied, with defaults filled in; a parameter both varied and fixed is
    refused."""
    given = check_fixed(fixed)
    both = [n for n in grid.names if n in given]
    if both:
        raise ParameterError(
            f"{', '.join(both)} {'is' if len(both) == 1 else 'are'} both varied and fixed: "
            "give each parameter either in the grid or in fixed"
        )
    return {n: given.get(n, d) for n, d in DEFAULTS.items() if n not in grid.names}


# --- chunks --------------------------------------------------------------------------------------


def choose_chunk_shape(shape: tuple[int, ...], workers: int, chunk_size=None) -> tuple[int, ...]:
    """The chunk shape for a grid of ``shape`` run on ``workers`` workers.

    ``chunk_size`` None: about CHUNKS_PER_WORKER chunks per worker, clamped to
    [MIN_CHUNK_POINTS, MAX_CHUNK_POINTS] points. An int: at most that many points per chunk. A
    sequence: the chunk extent along each dimension. Blocks are cut by halving the longest
    extent until the target is met, so they stay close to square.
    """
    n = math.prod(shape)
    if chunk_size is not None and not isinstance(chunk_size, int | np.integer):
        extents = tuple(chunk_size)
        if len(extents) != len(shape) or not all(
            isinstance(c, int | np.integer) and c >= 1 for c in extents
        ):
            raise ParameterError(
                f"chunk_size = {chunk_size!r} is invalid: give a number of points or one "
                f"positive integer per varied parameter ({len(shape)})"
            )
        return tuple(min(int(c), s) for c, s in zip(extents, shape, strict=True))
    if chunk_size is not None:
        if chunk_size < 1:
            raise ParameterError(f"chunk_size = {chunk_size!r} is invalid: it must be >= 1")
        target = int(chunk_size)
    else:
        target = math.ceil(n / (CHUNKS_PER_WORKER * max(int(workers), 1)))
        target = min(max(target, MIN_CHUNK_POINTS), MAX_CHUNK_POINTS)
    c = list(shape)
    while math.prod(c) > target:
        i = int(np.argmax(c))
        c[i] = math.ceil(c[i] / 2)
    return tuple(c)


@dataclass(frozen=True)
class Chunk:
    """One block of the grid: its index in the chunk grid and its slices."""

    index: tuple[int, ...]
    slices: tuple[slice, ...]

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(s.stop - s.start for s in self.slices)

    @property
    def size(self) -> int:
        return math.prod(self.shape)


def chunk_grid_shape(shape, chunk_shape) -> tuple[int, ...]:
    """How many chunks of ``chunk_shape`` there are along each dimension of ``shape``."""
    return tuple(math.ceil(n / c) for n, c in zip(shape, chunk_shape, strict=True))


def chunks(shape, chunk_shape) -> list[Chunk]:
    """All chunks, in C order of the chunk grid."""
    out = []
    for idx in itertools.product(*(range(m) for m in chunk_grid_shape(shape, chunk_shape))):
        slices = tuple(
            slice(i * c, min((i + 1) * c, n))
            for i, c, n in zip(idx, chunk_shape, shape, strict=True)
        )
        out.append(Chunk(idx, slices))
    return out


def chunk_points(grid: Grid, chunk: Chunk) -> dict[str, np.ndarray]:
    """The chunk's point values per varied name, flattened in C order of the block."""
    blocks = [v[s] for v, s in zip(grid.values, chunk.slices, strict=True)]
    mesh = np.meshgrid(*blocks, indexing="ij")
    return {n: m.ravel() for n, m in zip(grid.names, mesh, strict=True)}


def snake_order(shape: tuple[int, ...]) -> np.ndarray:
    """A path through a block of ``shape`` (indices into its C-order flattening) on which
    consecutive points differ by one step along one dimension: a boustrophedon, generalised to
    any number of dimensions (the reflected mixed-radix Gray code)."""
    shape = tuple(int(s) for s in shape)
    if not shape:
        return np.zeros(1, dtype=np.int64)
    if len(shape) == 1:
        return np.arange(shape[0], dtype=np.int64)
    inner = snake_order(shape[1:])
    stride = math.prod(shape[1:])
    rows = [i * stride + (inner if i % 2 == 0 else inner[::-1]) for i in range(shape[0])]
    return np.concatenate(rows)
