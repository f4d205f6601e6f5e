"""A compact store of a design's per-shape evaluations, written beside design.json.

design.json keeps the optimum, the Pareto front and the sensitivities; re-ranking every shape
under other weights or the other cost measure (the explorer's design view) needs each shape's
best-drive payload and both costs. ``evaluations.zarr`` holds those (and the shape's gait, so a
shape can be opened as a gait), a few kB for the default grid.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..errors import ParameterError

FILENAME = "evaluations.zarr"
VARIABLES = (
    "status",
    "payload",
    "cost_of_locomotion",
    "specific_resistance",
    "performance_index",
    "drive",
    "feasible_pairs",
    "speed",
    "robot_mass",
    "leg_length",
    "theta_apex",
    "gamma_back",
    "gamma_front",
)


def evaluations_dataset(design):
    """The stored variables of ``design.shapes``, the design's inputs in ``attrs`` and the
    referenced drives' order codes (``drives``: JSON {pair index: [motor, gearhead]})."""
    ds = design.shapes[[v for v in VARIABLES if v in design.shapes]].copy()
    used = np.unique(ds["drive"].values[ds["drive"].values >= 0]).astype(int)
    pairs = design.pairs
    drives = {
        int(i): [str(pairs.motor_order_code[i]), str(pairs.gearhead_order_code[i])] for i in used
    }
    inputs = design.inputs.to_dict()
    ds.attrs = {
        **{k: v for k, v in ds.attrs.items() if isinstance(v, int | float | str)},
        "design_inputs": json.dumps(inputs, default=float),
        "drives": json.dumps(drives),
        "optimum_index": json.dumps(design.optimum_index),
    }
    return ds


def write_evaluations(design, out_dir) -> Path:
    """Write ``evaluations.zarr`` into ``out_dir`` (replacing one there); returns its path."""
    path = Path(out_dir) / FILENAME
    evaluations_dataset(design).to_zarr(path, mode="w", zarr_format=3, consolidated=False)
    return path


def read_evaluations(folder):
    """The evaluations stored in a design folder (loaded), or ParameterError saying why not."""
    import xarray as xr

    path = Path(folder) / FILENAME
    if not path.exists():
        raise ParameterError(
            f"the design folder {folder} has no {FILENAME}: it was written before the "
            "evaluations were stored; run `quadbound design --out "
            f"{folder}` again"
        )
    with xr.open_zarr(path, consolidated=False, zarr_format=3, chunks=None) as ds:
        out = ds.load()
    out.attrs["design_inputs"] = json.loads(out.attrs["design_inputs"])
    out.attrs["drives"] = {int(k): v for k, v in json.loads(out.attrs["drives"]).items()}
    out.attrs["optimum_index"] = json.loads(out.attrs["optimum_index"])
    return out
