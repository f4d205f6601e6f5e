"""A gait family's curve on disk (JSON, netCDF, zarr) and its bifurcation diagram."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from .family import EVENT_KINDS, GaitCurve

MARKERS = {
    "fold": ("o", "black"),
    "branch_point": ("s", "tab:red"),
    "multiplier_plus_one": ("^", "tab:purple"),
    "period_doubling": ("D", "tab:orange"),
    "crossed_leg": ("x", "tab:gray"),
}
GAIT_COLOURS = {
    "pronk": "tab:green",
    "bound_back_first": "tab:blue",
    "bound_front_first": "tab:cyan",
    "bound_double_stance": "tab:brown",
    "": "tab:gray",
}


def write_curve(curve: GaitCurve, path: Path) -> None:
    """The curve as JSON (.json), netCDF (.nc) or a zarr store (.zarr)."""
    if path.suffix == ".json":
        path.write_text(json.dumps(curve.to_dict(), indent=1))
    elif path.suffix == ".nc":
        curve.to_xarray().to_netcdf(path)
    elif path.suffix == ".zarr":
        curve.to_xarray().to_zarr(path, mode="w")
    else:
        raise ParameterError(f"--out = '{path}' is invalid: it must end with .json, .nc or .zarr")


def plot_curve(curve: GaitCurve, path: Path) -> None:
    """Bifurcation diagram: the parameter against each unknown (deg); stable arcs solid,
    unstable dashed, coloured by gait type; events marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = (
        "apex pitch theta* (deg)",
        "back touchdown gamma_b (deg)",
        "front touchdown gamma_f (deg)",
    )
    fig, axes = plt.subplots(3, 1, figsize=(7, 8.5), sharex=True)
    lam, deg = curve.values, np.degrees(curve.unknowns)
    for ax, col, label in zip(axes, range(3), names, strict=True):
        for a, b in _runs(curve):
            style = "-" if curve.stable[a] else "--"
            colour = GAIT_COLOURS.get(curve.gait[a], "tab:gray")
            ax.plot(lam[a : b + 1], deg[a : b + 1, col], style, color=colour, lw=1.6)
        for e in curve.events:
            marker, colour = MARKERS[e.kind]
            ax.plot(e.value, math.degrees(e.unknowns[col]), marker, color=colour, ms=6, mfc="none")
        if np.ptp(deg[:, col]) < 1e-3:  # constant (a symmetric family): no noise magnified
            ax.set_ylim(np.median(deg[:, col]) - 1.0, np.median(deg[:, col]) + 1.0)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    handles = [
        plt.Line2D([], [], color=GAIT_COLOURS[g], label=g or "other")
        for g in sorted(set(curve.gait))
        if g in GAIT_COLOURS
    ]
    handles += [
        plt.Line2D([], [], color="k", ls="-", label="stable"),
        plt.Line2D([], [], color="k", ls="--", label="unstable"),
    ]
    handles += [
        plt.Line2D(
            [],
            [],
            ls="",
            marker=MARKERS[k][0],
            color=MARKERS[k][1],
            mfc="none",
            label=k.replace("_", " "),
        )
        for k in EVENT_KINDS
        if curve.events_of(k)
    ]
    axes[0].legend(handles=handles, fontsize=7, ncol=3, loc="best")
    axes[-1].set_xlabel(curve.parameter)
    s, t = curve.shape, curve.targets
    axes[0].set_title(
        f"gait family in {curve.parameter}: r {s.r:g}, p {s.p:g}, j {s.j:g}, y* {t.apex_height:g}, "
        f"Fr {t.froude:g}, pitch rate {t.pitch_rate:g}",
        fontsize=9,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _runs(curve: GaitCurve):
    """(first, last) index of the runs of equal stability and gait type (sharing end points)."""
    key = [(bool(s), g) for s, g in zip(curve.stable, curve.gait, strict=True)]
    start = 0
    for q in range(1, len(key) + 1):
        if q == len(key) or key[q] != key[start]:
            yield start, min(q, len(key) - 1)
            start = q
