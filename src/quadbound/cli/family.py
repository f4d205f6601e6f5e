"""``quadbound family``: a gait family as a curve, its events and a bifurcation diagram.

Exit codes: 0 the family was traced, 1 no gait at the start targets, 2 bad input (one
``error: ...`` line).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict
from pathlib import Path
from typing import Annotated

import numpy as np
import typer
from rich.table import Table

from ..errors import ParameterError
from ..gait.family import MAX_POINTS, PARAMETERS, GaitCurve, trace_family
from ..gait.family_output import plot_curve, write_curve
from ..gait.fixedpoint import find_gait
from .format import columns_table
from .format import console as format_console
from .options import PRONK, ApexOptions, Json, ShapeOptions, grouped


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


def _events_table(curve: GaitCurve) -> Table:
    table = columns_table(
        f"{len(curve)} points; events",
        ("event", curve.parameter, "theta* (deg)", "gamma_b (deg)", "gamma_f (deg)", "detail"),
        left=("event", "detail"),
        title_justify="left",
    )
    for e in curve.events:
        table.add_row(
            e.kind, f"{e.value:.10g}", *(f"{math.degrees(v):.5g}" for v in e.unknowns), e.detail
        )
    return table


@grouped(defaults=PRONK, shape=ShapeOptions, apex=ApexOptions)
def family(
    *,
    vary: Annotated[str, typer.Option(help=f"NAME=LO:HI, NAME one of {', '.join(PARAMETERS)}")],
    shape: ShapeOptions,
    apex: ApexOptions,
    out: Annotated[Path | None, typer.Option(help="the curve: .json, .nc or .zarr")] = None,
    plot: Annotated[Path | None, typer.Option(help="bifurcation diagram (.png)")] = None,
    step: Annotated[float | None, typer.Option(help="initial arclength step")] = None,
    max_points: Annotated[int, typer.Option(help="points per direction, at most")] = MAX_POINTS,
    as_json: Json = False,
) -> None:
    """Trace the gait family through the start targets in one parameter (pseudo-arclength:
    through folds), with its folds, branch points, period doublings and crossed legs."""
    name, lo, hi = parse_vary(vary)
    q = {**asdict(shape), **asdict(apex)}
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
    start = find_gait(shape.shape(), apex.apex_height, apex.froude, apex.pitch_rate)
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
    console = format_console()
    console.print(_events_table(curve))
    console.print(f"ends: backward {curve.end_message[0]}; forward {curve.end_message[1]}")
    fell_back = int(np.sum(curve.multipliers_polished == 0))
    if fell_back:
        console.print(
            f"multipliers at the solver's point (the polish fell back) at {fell_back} of "
            f"{len(curve)} points: less exact there (multipliers_polished 0 in --out)"
        )
