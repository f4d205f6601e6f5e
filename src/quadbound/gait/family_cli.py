"""``quadbound family``: a gait family as a curve, its events and a bifurcation diagram.

Exit codes: 0 the family was traced, 1 no gait at the start targets, 2 bad input (one
``error: ...`` line).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated

import numpy as np
import typer
from rich.console import Console
from rich.table import Table

from quadbound._cli import friendly
from quadbound.cli import (
    DEFAULTS,
    ApexHeightOpt,
    FroudeOpt,
    JOpt,
    JsonOpt,
    PitchRateOpt,
    POpt,
    ROpt,
)
from quadbound.errors import ParameterError

from .family import EVENT_KINDS, MAX_POINTS, PARAMETERS, GaitCurve, trace_family
from .fixedpoint import find_gait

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


def parse_vary(spec: str) -> tuple[str, float, float]:
    """NAME=LO:HI -> (name, lo, hi), with a one-line error naming what is wrong."""
    name, sep, interval = spec.partition("=")
    name = name.strip()
    if not sep or name not in PARAMETERS:
        raise ParameterError(
            f"--vary = {spec!r} is invalid: it must be NAME=LO:HI with NAME one of "
            f"{', '.join(PARAMETERS)}"
        )
    try:
        lo, hi = (float(v) for v in interval.split(":"))
    except ValueError:
        raise ParameterError(
            f"--vary = {spec!r} is invalid: the range must be two numbers LO:HI"
        ) from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ParameterError(f"--vary = {spec!r} is invalid: it needs finite LO < HI")
    return name, lo, hi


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


def _events_table(curve: GaitCurve) -> Table:
    table = Table(title=f"{len(curve)} points; events", title_justify="left")
    for head in (
        "event",
        curve.parameter,
        "theta* (deg)",
        "gamma_b (deg)",
        "gamma_f (deg)",
        "detail",
    ):
        table.add_column(head, justify="left" if head in ("event", "detail") else "right")
    for e in curve.events:
        table.add_row(
            e.kind, f"{e.value:.10g}", *(f"{math.degrees(v):.5g}" for v in e.unknowns), e.detail
        )
    return table


@friendly
def family_command(
    vary: Annotated[str, typer.Option(help=f"NAME=LO:HI, NAME one of {', '.join(PARAMETERS)}")],
    r: ROpt = None,
    p: POpt = None,
    j: JOpt = None,
    apex_height: ApexHeightOpt = None,
    froude: FroudeOpt = None,
    pitch_rate: PitchRateOpt = None,
    out: Annotated[Path | None, typer.Option(help="the curve: .json, .nc or .zarr")] = None,
    plot: Annotated[Path | None, typer.Option(help="bifurcation diagram (.png)")] = None,
    step: Annotated[float | None, typer.Option(help="initial arclength step")] = None,
    max_points: Annotated[int, typer.Option(help="points per direction, at most")] = MAX_POINTS,
    as_json: JsonOpt = False,
) -> None:
    """Trace the gait family through the start targets in one parameter (pseudo-arclength:
    through folds), with its folds, branch points, period doublings and crossed legs."""
    from quadbound.model.params import Shape

    name, lo, hi = parse_vary(vary)
    given = {
        "r": r,
        "p": p,
        "j": j,
        "apex_height": apex_height,
        "froude": froude,
        "pitch_rate": pitch_rate,
    }
    q = {k: (DEFAULTS[k] if v is None else v) for k, v in given.items()}
    if not lo <= q[name] <= hi:
        raise ParameterError(
            f"--{name.replace('_', '-')} = {q[name]:g} is invalid: it must lie in --vary's"
            f" {lo:g}:{hi:g}"
        )
    if out is not None and out.suffix not in (".json", ".nc", ".zarr"):
        raise ParameterError(f"--out = '{out}' is invalid: it must end with .json, .nc or .zarr")
    if plot is not None and plot.suffix != ".png":
        raise ParameterError(f"--plot = '{plot}' is invalid: it must end with .png")
    if step is not None and not step > 0:
        raise ParameterError(f"--step = {step} is invalid: it must be > 0")
    shape = Shape(r=q["r"], p=q["p"], j=q["j"])
    start = find_gait(shape, q["apex_height"], q["froude"], q["pitch_rate"])
    if not start.ok:
        typer.echo(f"no gait at the start targets: {start.message}", err=True)
        raise typer.Exit(1)
    curve = trace_family(start, name, lo, hi, step=step, max_points=max_points)
    if out is not None:
        write_curve(curve, out)
    if plot is not None:
        plot_curve(curve, plot)
    if as_json:
        typer.echo(json.dumps(curve.to_dict()))
        return
    console = Console()
    console.print(_events_table(curve))
    console.print(f"ends: backward {curve.end_message[0]}; forward {curve.end_message[1]}")
