"""``quadbound simulate``: strides of the template from an apex state, drawn and animated.

Exit codes: 0 when the strides completed, 1 when a stride failed (the status message is
printed), 2 for bad input.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from ..errors import ParameterError, check_finite, check_interval
from ..gait import StrideStatus
from .format import check_plot_path, columns_table, fmt, save_figure
from .format import console as format_console
from .options import (
    PRONK,
    RUN,
    Animate,
    ApexOptions,
    Json,
    OptionGroup,
    Plot,
    ShapeOptions,
    grouped,
)
from .robot import SIOptions, flag, resolve

ANGLES = "Apex pitch and touchdown angles"
TOUCHDOWN_ANGLE_DEG = 19.0  # the pronk's touchdown angle (back and front)

Theta = Annotated[
    float,
    typer.Option(
        help="apex pitch angle, nose up > 0, deg (rad with --radians)", rich_help_panel=ANGLES
    ),
]
GammaBack = Annotated[
    float,
    typer.Option(
        help="back leg touchdown angle from the vertical, toe ahead > 0, deg (rad with --radians)",
        rich_help_panel=ANGLES,
    ),
]
GammaFront = Annotated[
    float, typer.Option(help="front leg touchdown angle", rich_help_panel=ANGLES)
]
Radians = Annotated[
    bool,
    typer.Option(
        "--radians", help="read the angles and --pitch-rate-si in radians", rich_help_panel=ANGLES
    ),
]


@dataclass(frozen=True)
class AngleOptions(OptionGroup):
    theta: Theta = 0.0
    gamma_back: GammaBack = TOUCHDOWN_ANGLE_DEG
    gamma_front: GammaFront = TOUCHDOWN_ANGLE_DEG
    radians: Radians = False

    def pitch(self) -> float:
        """The apex pitch, rad."""
        return self._rad(check_finite("--theta", self.theta))

    def touchdown(self) -> tuple[float, float]:
        """The touchdown angles (back, front), rad; a default stays 19 deg with --radians."""
        limit = math.pi / 2 if self.radians else 90.0
        back, front = (
            self._rad(check_interval(flag(n), getattr(self, n), -limit, limit))
            if n in self.given
            else math.radians(TOUCHDOWN_ANGLE_DEG)
            for n in ("gamma_back", "gamma_front")
        )
        return back, front

    def _rad(self, angle: float) -> float:
        return angle if self.radians else math.radians(angle)


@grouped(defaults=PRONK, shape=ShapeOptions, apex=ApexOptions, si=SIOptions, angles=AngleOptions)
def simulate(
    *,
    shape: ShapeOptions,
    apex: ApexOptions,
    si: SIOptions,
    angles: AngleOptions,
    strides: Annotated[int, typer.Option(help="number of strides", rich_help_panel=RUN)] = 1,
    dt: Annotated[
        float, typer.Option(help="sampling step, in sqrt(l0/g)", rich_help_panel=RUN)
    ] = 0.005,
    as_json: Json = False,
    plot: Plot = None,
    animate: Animate = None,
):
    """Simulate strides of the passive template from an apex state at fixed touchdown angles.

    Give the robot in dimensionless form (--r --p --j with --apex-height --froude --pitch-rate;
    the default is a pronk) or in SI (--mass --inertia --leg-stiffness --half-hip-separation
    --leg-length with --apex-height-m --speed --pitch-rate-si). Exit code 0 when every stride
    completed, 1 when one failed, 2 for bad input.
    """
    import quadbound
    from quadbound.report import trajectory_summary

    check_outputs(plot, animate)
    gammas = angles.touchdown()
    shape_, robot, state = resolve(shape, apex, si, theta=angles.pitch(), radians=angles.radians)
    traj = quadbound.simulate(shape_, *state, *gammas, strides=strides, dt=dt)
    summary = trajectory_summary(traj, robot)
    summary["strides_requested"] = strides
    if as_json:
        typer.echo(json.dumps(summary, indent=2))
    else:
        print_summary(format_console(), summary, robot)
    draw(traj, robot, plot, animate, quiet=as_json)
    if traj.status != StrideStatus.OK:
        typer.echo(f"stride {traj.strides + 1} failed: {traj.status.message}", err=True)
        raise typer.Exit(1)


def check_outputs(plot: Path | None, animate: Path | None) -> None:
    """Refuse picture names that cannot be written before any work."""
    check_plot_path("--plot", plot)
    if animate is not None and animate.suffix.lower() != ".gif":
        raise ParameterError(f"--animate = '{animate}' is invalid: it must end with .gif")


def draw(traj, robot, plot: Path | None, animate: Path | None, *, quiet: bool) -> None:
    """The time histories into ``plot`` and the animation into ``animate`` (when given)."""
    if plot is None and animate is None:
        return
    if len(traj.time) < 2:
        typer.echo("note: nothing was simulated, so nothing is drawn", err=True)
        return
    from quadbound.report import animate_trajectory, plot_trajectory

    if plot is not None:
        save_figure(plot_trajectory(traj, robot), plot)
        if not quiet:
            typer.echo(f"wrote {plot}")
    if animate is not None:
        try:
            animate_trajectory(traj, animate, robot)
        except OSError as exc:
            raise ParameterError(f"cannot write the picture: {exc}") from None
        if not quiet:
            typer.echo(f"wrote {animate}")


# the stride tables' apex columns (heading, key, an angle in rad) and timing keys
APEX_COLUMNS = (
    ("y", "y", False),
    ("pitch (deg)", "theta", True),
    ("Fr", "xdot", False),
    ("pitch rate", "thetadot", False),
)
APEX_COLUMNS_SI = (
    ("height (m)", "height_m", False),
    ("pitch (deg)", "pitch_rad", True),
    ("speed (m/s)", "speed_m_s", False),
    ("pitch rate (deg/s)", "pitch_rate_rad_s", True),
)
TIMING = ("stride_time", "distance", "touchdown_time", "liftoff_time")
TIMING_SI = ("stride_time_s", "distance_m", "touchdown_time_s", "liftoff_time_s")


def print_summary(console: Console, summary: dict, robot) -> None:
    """The run's shape, robot and start, a table of the apexes and one of the timings."""
    for line in _summary_lines(summary, robot):
        console.print(line)
    if summary["phases"]:
        console.print(_apex_table(summary))
        console.print(_timing_table(summary))
    colour = "green" if summary["status"] == StrideStatus.OK.label else "red"
    console.print(f"status: [{colour}]{summary['status']}[/]: {summary['message']}")


def _summary_lines(summary: dict, robot) -> list[str]:
    shape, start = summary["shape"], summary["start"]
    gb, gf = (math.degrees(summary["gamma_touchdown"][leg]) for leg in ("back", "front"))
    lines = [
        f"shape: r = {shape['r']:.4g}, p = {shape['p']:.4g}, j = {shape['j']:.4g}; "
        f"touchdown angles: back {gb:.2f} deg, front {gf:.2f} deg"
    ]
    if robot is not None:
        lines.append(
            f"robot: m = {robot.mass:g} kg, J = {robot.inertia:g} kg m^2, k = "
            f"{robot.leg_stiffness:g} N/m per leg, d = {robot.half_hip_separation:g} m, "
            f"l0 = {robot.leg_length:g} m, g = {robot.gravity:g} m/s^2"
        )
    if start is not None and robot is not None:
        si_start = summary["si"]["start"]
        lines.append(
            f"start apex: height = {si_start['height_m']:.4g} m ({start['y']:.4g} l0), "
            f"pitch = {math.degrees(start['theta']):.3g} deg, speed = "
            f"{si_start['speed_m_s']:.4g} m/s (Fr {start['xdot']:.4g}), pitch rate = "
            f"{math.degrees(si_start['pitch_rate_rad_s']):.4g} deg/s"
        )
    elif start is not None:
        lines.append(
            f"start apex: y = {start['y']:.4g} l0, pitch = {math.degrees(start['theta']):.3g} deg, "
            f"Fr = {start['xdot']:.4g}, pitch rate = {start['thetadot']:.4g}"
        )
    return lines


def _apex_table(summary: dict) -> Table:
    si = summary.get("si")
    apex, columns = (si["apex"], APEX_COLUMNS_SI) if si else (summary["apex"], APEX_COLUMNS)
    table = columns_table(
        "apex at the end of each stride" + ("" if si else " (dimensionless)"),
        ("stride", "phases", *(c[0] for c in columns)),
        left=("phases",),
    )
    for i, phases in enumerate(summary["phases"]):
        values = (math.degrees(apex[key][i]) if deg else apex[key][i] for _, key, deg in columns)
        table.add_row(str(i + 1), phases, *map(fmt, values))
    return table


def _timing_table(summary: dict) -> Table:
    si = summary.get("si")
    source, keys = (si, TIMING_SI) if si else (summary, TIMING)
    stride_time, distance, td, lo = (source[k] for k in keys)
    time_unit, length_unit = (" (s)", " (m)") if si else ("", "")
    table = Table(title="timing, from the apex that starts each stride")
    for head in ("stride", "duration", "distance", "touchdown", "", "liftoff", ""):
        table.add_column(head, justify="right")
    table.add_row(
        "",
        time_unit,
        length_unit,
        "back" + time_unit,
        "front",
        "back" + time_unit,
        "front",
        style="dim",
    )
    for i in range(len(summary["phases"])):
        table.add_row(
            str(i + 1),
            *map(fmt, (stride_time[i], distance[i], td["back"][i], td["front"][i])),
            *map(fmt, (lo["back"][i], lo["front"][i])),
        )
    return table
