"""Results as strict JSON: the one conversion every writer of JSON uses (design.json, the
command line's --json, verify.json)."""

from __future__ import annotations

import math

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
