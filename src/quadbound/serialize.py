"""Results as strict JSON: the one conversion every writer of JSON uses (design.json, the
command line's --json, verify.json)."""

from __future__ import annotations

import json
import math
import os
from dataclasses import asdict
from pathlib import Path

import numpy as np


def json_safe(x):
    """NaN and infinities -> None, numpy scalars and arrays -> Python, recursively: strict JSON."""
    if isinstance(x, dict):
        return {str(k): json_safe(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [json_safe(v) for v in x]
    if isinstance(x, np.ndarray):
        return json_safe(x.tolist())
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def record_dict(record, **entries) -> dict:
    """A result record's to_dict: the dataclass's fields (dataclasses.asdict) with ``entries``
    put over them (a field keeps its place, a new key comes last), tuples as lists."""
    d = {**asdict(record), **entries}
    return {key: list(v) if isinstance(v, tuple) else v for key, v in d.items()}


def write_json(path, obj, *, indent: int | None = 1) -> None:
    """``obj`` as strict JSON in ``path``, written whole or not at all (a temporary file renamed
    into place): a process stopped while it writes leaves no half file."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(json_safe(obj), indent=indent, allow_nan=False))
    os.replace(tmp, path)
