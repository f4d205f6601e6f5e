"""``quadbound control``: the stride-level feedback law of a gait, its closed loop and basin.

Exit codes: 0 the law stabilises the gait, 1 it does not (or no gait / active gait exists: the
reason is printed), 2 bad input (one ``error: ...`` line).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from ..control import APEX_NAMES, INPUT_NAMES, plot_basin, recovery_basin, stride_controller
from ..control._basin import LEVELS, STRIDES, TOLERANCE
from ..control._law import ANGLE_LIMITS, INPUT_WEIGHTS, STATE_WEIGHTS, law_of
from ..control._linear import describe_multipliers
from ..errors import ParameterError
from ..serialize import json_safe
from .format import check_plot_path, columns_table, save_figure
from .format import console as format_console
from .options import PRONK, ApexOptions, Json, LossOptions, ShapeOptions, grouped
from .robot import resolve

LAW = "Feedback law and limits"
RUNS = "Closed-loop runs and output"


def _numbers(name: str, spec: str, n: int) -> tuple[float, ...]:
    try:
        values = tuple(float(v) for v in spec.split(","))
    except ValueError:
        raise ParameterError(
            f"{name} = {spec!r} is invalid: it must be {n} numbers A,B,..."
        ) from None
    if len(values) != n:
        raise ParameterError(
            f"{name} = {spec!r} is invalid: it must be {n} comma-separated numbers"
        )
    return values


def _matrix_table(title: str, rows, matrix, cols) -> Table:
    table = Table(title=title, title_justify="left")
    table.add_column("")
    for c in cols:
        table.add_column(c, justify="right")
    for name, row in zip(rows, matrix, strict=True):
        table.add_row(name, *(f"{v:.4g}" for v in row))
    return table


def _basin_table(basin) -> Table:
    heads = ("perturbation", "range", "starts", "closed loop", "open loop", "saturated")
    table = columns_table(
        f"recovery basin: apex error ||x - x*||_2 <= {basin.tolerance:g} within "
        f"{basin.strides} strides (fraction of starts)",
        (*heads, "failed", "diverged", "slowest"),
        left=("perturbation", "range"),
        title_justify="left",
    )
    for row in basin.table():
        table.add_row(
            row["perturbation"],
            row["range"],
            str(row["starts"]),
            f"{row['recovered']:.2f}",
            f"{row['open_loop_recovered']:.2f}",
            f"{row['saturated']:.2f}",
            f"{row['failed']:.2f}",
            f"{row['diverged']:.2f}",
            str(row["slowest_recovery"]) if row["slowest_recovery"] >= 0 else "-",
        )
    return table


def _print(console: Console, c, basin) -> None:
    lin = c.linearisation
    x, u = lin.nominal_apex, lin.nominal_inputs
    console.print(
        f"operating point: {lin.source} {lin.phases}; x* = (y {x[0]:.4g}, theta "
        f"{math.degrees(x[1]):.4g} deg, xdot {x[2]:.4g}, thetadot {x[3]:.4g}); u* = (gamma_back "
        f"{math.degrees(u[0]):.4g} deg, gamma_front {math.degrees(u[1]):.4g} deg, tau {u[2]:.4g} "
        f"m g l0 per leg pair, signs {lin.torque_sign[0]:+g}/{lin.torque_sign[1]:+g})"
    )
    console.print(_matrix_table("A = dF/dx", APEX_NAMES, lin.A, APEX_NAMES))
    console.print(_matrix_table("B = dF/du", APEX_NAMES, lin.B, INPUT_NAMES))
    console.print(
        f"open-loop multipliers (inputs held): {describe_multipliers(lin.eigenvalues)}; "
        f"radius {lin.open_loop_radius:.4g}"
    )
    console.print(_matrix_table("gain K (u = u* - K (x - x*))", INPUT_NAMES, c.gain, APEX_NAMES))
    console.print(
        f"closed-loop multipliers: {describe_multipliers(c.closed_loop_multipliers)}; "
        f"spectral radius {c.spectral_radius:.4g}"
    )
    console.print(
        f"{c.method}"
        + (
            f": weights Q {list(c.state_weights)}, R {list(c.input_weights)}"
            if c.state_weights
            else ""
        )
        + "; limits: "
        f"|tau| <= "
        f"{c.torque_limit:.4g}, gamma in [{math.degrees(c.angle_limits[0]):.3g}, "
        f"{math.degrees(c.angle_limits[1]):.3g}] deg"
    )
    colour = "green" if c.stable else "red"
    console.print(f"status: [{colour}]{c.status}[/]: {c.message}")
    if basin is not None:
        console.print(_basin_table(basin))


@grouped(defaults=PRONK, shape=ShapeOptions, apex=ApexOptions, loss=LossOptions)
def control(
    *,
    shape: ShapeOptions,
    apex: ApexOptions,
    loss: LossOptions,
    method: Annotated[
        str, typer.Option(help="feedback law: lqr or deadbeat (two strides)", rich_help_panel=LAW)
    ] = "lqr",
    torque_limit: Annotated[
        float,
        typer.Option(
            help="leg-pair hip torque limit, m g l0 (twice one physical hip's)",
            rich_help_panel=LAW,
        ),
    ] = math.inf,
    angle_min: Annotated[
        float, typer.Option(help="smallest touchdown angle, deg", rich_help_panel=LAW)
    ] = math.degrees(ANGLE_LIMITS[0]),
    angle_max: Annotated[
        float, typer.Option(help="largest touchdown angle, deg", rich_help_panel=LAW)
    ] = math.degrees(ANGLE_LIMITS[1]),
    state_weights: Annotated[
        str,
        typer.Option(help="LQR weights Q on y,theta,xdot,thetadot", rich_help_panel=LAW),
    ] = ",".join(f"{v:g}" for v in STATE_WEIGHTS),
    input_weights: Annotated[
        str,
        typer.Option(help="LQR weights R on gamma_back,gamma_front,tau", rich_help_panel=LAW),
    ] = ",".join(f"{v:g}" for v in INPUT_WEIGHTS),
    basin: Annotated[
        bool, typer.Option(help="run the recovery basin", rich_help_panel=RUNS)
    ] = True,
    strides: Annotated[int, typer.Option(help="strides per run", rich_help_panel=RUNS)] = STRIDES,
    tolerance: Annotated[
        float, typer.Option(help="apex error norm counted as recovered", rich_help_panel=RUNS)
    ] = TOLERANCE,
    levels: Annotated[
        int, typer.Option(help="amplitudes per sign of each perturbation", rich_help_panel=RUNS)
    ] = LEVELS,
    plot: Annotated[
        Path | None,
        typer.Option(help="draw the basin's runs to FILE (.png, .pdf, .svg)", rich_help_panel=RUNS),
    ] = None,
    as_json: Json = False,
):
    """A gait's stride-to-stride feedback law (LQR or deadbeat), its closed loop and basin.

    Linearises the stride map of the gait in the apex state and the stride inputs (touchdown
    angles, stance hip torque), designs a discrete LQR (or deadbeat) law and runs it on the
    template from perturbed apex states.

    The gait is the passive gait of the shape (--r --p --j) and targets (--apex-height --froude
    --pitch-rate; defaults as in `quadbound gait`, the design's gait is --r 25 --p 0.25
    --pitch-rate 1); with leg friction (default: the design's losses) the operating point is
    its active gait. Exit code 0 when the law stabilises the gait, 1 when it does not, 2 for
    bad input.
    """
    import quadbound as qb

    check_plot_path("--plot", plot)
    shape_, _, state = resolve(shape, apex)
    losses = loss.losses()
    q = _numbers("--state-weights", state_weights, 4)
    w = _numbers("--input-weights", input_weights, 3)
    limits = (math.radians(angle_min), math.radians(angle_max))
    fp = qb.find_gait(shape_, state.y, state.xdot, state.thetadot)
    if not fp.ok:
        raise RuntimeError(f"no gait found ({fp.status}): {fp.message}")
    weights = {} if method == "deadbeat" else {"state_weights": q, "input_weights": w}
    c = stride_controller(
        fp, losses, law=law_of(method, **weights), torque_limit=torque_limit, angle_limits=limits
    )
    result = None
    if basin and c.stable:
        result = recovery_basin(c, strides=strides, tolerance=tolerance, levels=levels)
    if as_json:
        record = c.to_dict()
        record["basin"] = result.to_dict() if result is not None else None
        typer.echo(json.dumps(json_safe(record), indent=1))
    else:
        _print(format_console(), c, result)
    if plot is not None and result is not None:
        save_figure(plot_basin(result), plot)
        if not as_json:
            typer.echo(f"wrote {plot}")
    if not c.stable:
        typer.echo(f"not stabilised ({c.status}): {c.message}", err=True)
        raise typer.Exit(1)
