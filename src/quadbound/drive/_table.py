"""The catalogues' shared table (catalogue.py's catalogues are its subclasses): a frozen
dataclass of equal-length, read-only numpy arrays, one per CSV column, its schema from the
fields' column metadata (_columns.py), its rows, files and checks; a bad file raises
:class:`CatalogueError` naming the line and column of every problem."""

from __future__ import annotations

import csv
import difflib
import io
import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar, Self

import numpy as np

if TYPE_CHECKING:
    import xarray

from quadbound.errors import ParameterError

from ._columns import IGNORED_COLUMNS, IGNORED_PREFIX, ColumnSpec, match_column, spec_of

MAX_PROBLEMS = 50


@dataclass(frozen=True)
class Problem:
    """One defect of a catalogue file; ``line`` is the file's line number (header = 1)."""

    line: int | None
    column: str | None
    message: str

    def __str__(self) -> str:
        where = []
        if self.line is not None:
            where.append(f"line {self.line}")
        if self.column is not None:
            where.append(f"column {self.column!r}")
        return f"{', '.join(where)}: {self.message}" if where else self.message


class CatalogueError(ParameterError):
    """A catalogue file was refused; ``problems`` lists every defect found (line and column)."""

    def __init__(self, path: str | Path, problems: list[Problem]):
        self.path = str(path)
        self.problems = list(problems)
        more = len(self.problems) - 1
        tail = f" (and {more} more problem{'s' * (more > 1)})" if more > 0 else ""
        super().__init__(f"{self.path}: {self.problems[0]}{tail}")


class _Catalogue:
    """Shared behaviour of the catalogue dataclasses (all fields are columns)."""

    kind: ClassVar[str] = "catalogue"
    key: ClassVar[str] = "id"
    __dataclass_fields__: ClassVar[dict[str, Any]]  # every subclass is a dataclass

    def __post_init__(self) -> None:
        n = None
        given = [getattr(self, f.name) for f in fields(self) if getattr(self, f.name) is not None]
        rows = len(np.asarray(given[0])) if given else 0
        for f in fields(self):
            a = getattr(self, f.name)
            spec = self.column_spec(f.name)
            if a is None:  # an optional column left out when built in code: empty cells
                a = np.full(rows, "" if spec.kind == "str" else math.nan, dtype=object)
            a = np.asarray(a)
            a = a.astype(str) if spec.kind == "str" else a.astype(float)
            if spec.kind == "int":
                a = a.astype(np.int64)
            if a.ndim != 1:
                raise ParameterError(f"{self.kind} column {f.name!r} must be one-dimensional")
            if n is not None and len(a) != n:
                raise ParameterError(
                    f"{self.kind} column {f.name!r} has {len(a)} rows, expected {n}"
                )
            n = len(a)
            a = a.copy()
            a.setflags(write=False)
            object.__setattr__(self, f.name, a)

    # ---- schema -------------------------------------------------------------------------------
    @classmethod
    def column_specs(cls) -> list[ColumnSpec]:
        return [spec_of(f.name, f.metadata["column"]) for f in fields(cls)]

    @classmethod
    def column_spec(cls, name: str) -> ColumnSpec:
        for f in fields(cls):
            if f.name == name:
                return spec_of(f.name, f.metadata["column"])
        raise KeyError(name)

    @classmethod
    def _derive(cls, cols: dict[str, np.ndarray], lines: list[int], problems: list[Problem]):
        """Fill derived columns in place (overridden by catalogues that have any)."""

    # ---- access -------------------------------------------------------------------------------
    def __len__(self) -> int:
        return len(getattr(self, self.key))

    def index(self, ids) -> np.ndarray:
        """Row indices of the given IDs (a str or a sequence of str); unknown IDs are refused."""
        keys = getattr(self, self.key)
        lookup = {k: i for i, k in enumerate(keys)}
        wanted = [ids] if isinstance(ids, str) else list(ids)
        out = []
        for w in wanted:
            if w not in lookup:
                close = difflib.get_close_matches(str(w), list(lookup), n=3)
                hint = f" (did you mean {', '.join(map(repr, close))}?)" if close else ""
                raise ParameterError(f"{self.kind} id {w!r} is not in the catalogue{hint}")
            out.append(lookup[w])
        return np.asarray(out, dtype=np.int64)

    def take(self, index) -> Self:
        """A new catalogue of the rows ``index`` (integer indices or a boolean mask)."""
        idx = np.asarray(index)
        return type(self)(**{f.name: getattr(self, f.name)[idx] for f in fields(self)})

    def where(self, **equal) -> Self:
        """Rows whose text columns equal the given values (case-insensitive), e.g.
        ``motors.where(manufacturer="maxon")``; a tuple value means any of them."""
        mask = np.ones(len(self), dtype=bool)
        for name, value in equal.items():
            values = (value,) if isinstance(value, str) else tuple(value)
            column = np.char.lower(getattr(self, name).astype(str))
            mask &= np.isin(column, [v.lower() for v in values])
        return self.take(mask)

    def row(self, i: int) -> dict:
        """One row as a plain dict of Python scalars."""
        return {f.name: getattr(self, f.name)[i].item() for f in fields(self)}

    def to_dict(self) -> dict[str, np.ndarray]:
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def to_xarray(self) -> xarray.Dataset:
        """Dataset with dimension ``row`` (coordinate = the ID); units in each variable's attrs."""
        import xarray as xr

        data = {}
        for s in self.column_specs():
            if s.name == self.key:
                continue
            attrs = {"units": s.unit or "1", "description": s.doc}
            data[s.name] = ("row", getattr(self, s.name), attrs)
        return xr.Dataset(data, coords={"row": getattr(self, self.key)}, attrs={"kind": self.kind})

    # ---- files --------------------------------------------------------------------------------
    def to_csv(self, path: str | Path) -> Path:
        """Write the catalogue in its canonical form (readable back with ``from_csv``)."""
        path = Path(path)
        specs = self.column_specs()
        with path.open("w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh, lineterminator="\n")
            w.writerow([s.name for s in specs])
            for i in range(len(self)):
                w.writerow([_format_cell(getattr(self, s.name)[i], s) for s in specs])
        return path

    @classmethod
    def from_csv(cls, path: str | Path) -> Self:
        """Read and check a catalogue file; raise :class:`CatalogueError` listing its problems."""
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8-sig")
        except (OSError, UnicodeDecodeError) as exc:
            problem = Problem(None, None, f"cannot read the file: {exc}")
            raise CatalogueError(path, [problem]) from None
        return cls._from_text(text, path)

    @classmethod
    def _from_text(cls, text: str, path: str | Path) -> Self:
        specs = cls.column_specs()
        problems: list[Problem] = []
        reader = csv.reader(io.StringIO(text))
        header = next(reader, None)
        if not header or not any(h.strip() for h in header):
            raise CatalogueError(path, [Problem(1, None, "the file has no header row")])
        mapping: dict[int, tuple[ColumnSpec, float]] = {}
        seen: dict[str, str] = {}
        for k, raw in enumerate(header):
            h = raw.strip()
            if h in IGNORED_COLUMNS or h.startswith(IGNORED_PREFIX):
                continue
            spec, factor, error = match_column(h, specs)
            if spec is None:
                if not error:
                    close = difflib.get_close_matches(h, [s.name for s in specs], n=1)
                    hint = f" (did you mean {close[0]!r}?)" if close else ""
                    error = f"unknown column {h!r}{hint}"
                problems.append(Problem(1, h, error))
            elif spec.name in seen:
                problems.append(Problem(1, h, f"duplicates column {seen[spec.name]!r}"))
            else:
                seen[spec.name] = h
                mapping[k] = (spec, factor)
        for s in specs:
            if s.required and s.name not in seen:
                problems.append(Problem(1, s.name, "required column is missing"))
        if problems:
            raise CatalogueError(path, problems)

        cells: dict[str, list] = {s.name: [] for s in specs}
        lines: list[int] = []
        for row in reader:
            line = reader.line_num
            if not any(c.strip() for c in row):
                continue
            if len(row) != len(header):
                problems.append(
                    Problem(line, None, f"has {len(row)} cells, the header has {len(header)}")
                )
                continue
            lines.append(line)
            for k, (spec, factor) in mapping.items():
                value, error = _parse_cell(row[k].strip(), spec, factor)
                if error:
                    problems.append(Problem(line, seen[spec.name], error))
                cells[spec.name].append(value)
            if len(problems) >= MAX_PROBLEMS:
                break
        if not lines and not problems:
            problems.append(Problem(None, None, "the file has no data rows"))
        if problems:
            raise CatalogueError(path, problems)

        n = len(lines)
        cols: dict[str, np.ndarray] = {}
        for s in specs:
            if s.name in seen:
                cols[s.name] = np.asarray(cells[s.name], dtype=object)
            else:
                cols[s.name] = np.full(n, "" if s.kind == "str" else math.nan, dtype=object)
        keys = cols[cls.key]
        first: dict[str, int] = {}
        for line, k in zip(lines, keys, strict=True):
            if k in first:
                problems.append(Problem(line, cls.key, f"{k!r} repeats line {first[k]}"))
            first.setdefault(k, line)
        cls._derive(cols, lines, problems)
        if problems:
            raise CatalogueError(path, problems)
        try:
            return cls(**cols)
        except (TypeError, ValueError) as exc:  # pragma: no cover - checked above
            raise CatalogueError(path, [Problem(None, None, str(exc))]) from None


def _parse_cell(text: str, spec: ColumnSpec, factor: float):
    """Return (value, error message) for one cell."""
    if spec.kind == "str":
        if not text and not spec.nullable:
            return "", "empty cell (a value is required)"
        if text and spec.choices and text not in spec.choices:
            return text, f"{text!r} is not one of {', '.join(spec.choices)}"
        return text, ""
    if not text:
        return math.nan, "" if spec.nullable else "empty cell (a value is required)"
    try:
        x = float(text)
    except ValueError:
        return math.nan, f"{text!r} is not a number"
    if not math.isfinite(x):
        return math.nan, f"{text!r} is not a finite number"
    x *= factor
    if spec.kind == "int" and (x != round(x) or x < 1):
        return math.nan, f"{text!r} must be a whole number >= 1"
    if spec.check == "positive" and not x > 0:
        return x, f"{text!r} must be > 0"
    if spec.check == "nonneg" and x < 0:
        return x, f"{text!r} is negative (must be >= 0)"
    if spec.check == "fraction" and not 0 < x <= 1:
        return x, f"{text!r} must lie in (0, 1] after conversion to a fraction"
    return x, ""


def _format_cell(value, spec: ColumnSpec) -> str:
    if spec.kind == "str":
        return str(value)
    if spec.kind == "int":
        return str(int(value))
    return "" if not math.isfinite(value) else format(float(value), ".15g")
