"""The ``quadbound`` command line: simulate strides of the template, draw and animate them.

Thin: parse the options, call the library, print. Exit codes: 0 when the strides completed, 1
when a stride failed (the status message is printed), 2 for bad input (one ``error: ...`` line
on stderr, never a traceback).
"""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

import quadbound
from quadbound._cli import Coulomb, GroundStiffness, GroundTimeConstant, LegDamping, OneLineErrors
from quadbound.errors import ParameterError, check_finite, check_interval, check_positive
from quadbound.gait import StrideStatus
from quadbound.gait.fixedpoint import GAIT_TYPES
from quadbound.model import Robot, Shape, units

# the default robot and apex state: a pronk close to its fixed point (it repeats for ~5 strides)
DEFAULTS = {
    "r": 20.0,
    "p": 0.6,
    "j": 1.0,
    "apex_height": 1.2,
    "froude": 1.5,
    "pitch_rate": 0.0,
    "gamma_deg": 19.0,
}
SI_ROBOT = ("mass", "inertia", "leg_stiffness", "half_hip_separation", "leg_length")
SI_STATE = ("apex_height_m", "speed", "pitch_rate_si")
DIMENSIONLESS = ("r", "p", "j", "apex_height", "froude", "pitch_rate")
PLOT_SUFFIXES = (".png", ".pdf", ".svg")


app = typer.Typer(
    name="quadbound",
    cls=OneLineErrors,
    help="Design electrically driven bounding quadrupeds from a planar template model.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _version(value: bool):
    if value:
        typer.echo(f"quadbound {quadbound.__version__}")
        raise typer.Exit()


@app.callback()
def main(
    version: Annotated[
        bool,
        typer.Option("--version", callback=_version, is_eager=True, help="show the version"),
    ] = False,
):
    """Design electrically driven bounding quadrupeds from a planar template model."""


def _mount_drives() -> None:
    """Add ``quadbound drives ...`` when the drive stage ships its command line."""
    try:
        from quadbound.drive.cli import app as drive_app
    except ModuleNotFoundError as exc:
        if exc.name in ("quadbound.drive", "quadbound.drive.cli"):
            return
        raise
    app.add_typer(drive_app, name="drives")


_mount_drives()


def _mount_study() -> None:
    """Add ``quadbound sweep``, ``quadbound plot`` and ``quadbound study fig3 ... fig9``."""
    from quadbound.study.cli import plot_command, study_app, sweep_command

    app.command("sweep")(sweep_command)
    app.command("plot")(plot_command)
    app.add_typer(study_app, name="study")


_mount_study()


def _mount_design() -> None:
    """Add ``quadbound design``, the main job."""
    from quadbound.design.cli import design_command

    app.command("design")(design_command)


_mount_design()


def _mount_machine() -> None:
    """Add ``quadbound mjcf`` and ``quadbound verify DIR`` (the robot in MuJoCo)."""
    from quadbound.machine.cli import mjcf_command, verify_command

    app.command("mjcf")(mjcf_command)
    app.command("verify")(verify_command)


_mount_machine()

DIM = "Robot, dimensionless"
SI = "Robot, SI (any of these switches to SI)"
STATE = "Apex state and touchdown angles"
RUN = "Run and output"


def _flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def _resolve(given: dict, radians: bool):
    """(shape, robot or None, dimensionless apex, touchdown angles) from the parsed options."""
    si_given = [n for n in (*SI_ROBOT, "gravity", *SI_STATE) if given[n] is not None]
    dim_given = [n for n in DIMENSIONLESS if given[n] is not None]
    if si_given and dim_given:
        raise ParameterError(
            f"{', '.join(map(_flag, dim_given))} cannot be mixed with the SI options "
            f"{', '.join(map(_flag, si_given))}: give the robot either in dimensionless form "
            "(--r --p --j --apex-height --froude --pitch-rate) or in SI"
        )
    to_rad = (lambda a: a) if radians else math.radians
    limit = math.pi / 2 if radians else 90.0
    theta = 0.0 if given["theta"] is None else to_rad(check_finite("--theta", given["theta"]))
    gammas = tuple(
        math.radians(DEFAULTS["gamma_deg"])
        if given[n] is None
        else to_rad(check_interval(_flag(n), given[n], -limit, limit))
        for n in ("gamma_back", "gamma_front")
    )
    if si_given:
        missing = [_flag(n) for n in SI_ROBOT if given[n] is None]
        if missing:
            raise ParameterError(
                f"an SI robot needs {', '.join(map(_flag, SI_ROBOT))} (--gravity is optional); "
                f"missing: {', '.join(missing)}"
            )
        robot = Robot(
            **{n: given[n] for n in SI_ROBOT},
            gravity=given["gravity"] if given["gravity"] is not None else 9.81,
        )
        shape = robot.shape
        apex_si = units.ApexStateSI(
            height=check_positive(
                "--apex-height-m",
                given["apex_height_m"]
                if given["apex_height_m"] is not None
                else units.length_to_si(robot, DEFAULTS["apex_height"]),
            ),
            pitch=theta,
            speed=check_finite(
                "--speed",
                given["speed"]
                if given["speed"] is not None
                else units.froude_to_speed(robot, DEFAULTS["froude"]),
            ),
            pitch_rate=0.0
            if given["pitch_rate_si"] is None
            else to_rad(check_finite("--pitch-rate-si", given["pitch_rate_si"])),
        )
        apex = units.apex_to_dimensionless(robot, apex_si)
    else:
        robot = None
        shape = Shape(*(DEFAULTS[n] if given[n] is None else given[n] for n in ("r", "p", "j")))
        apex = units.ApexState(
            y=check_positive("--apex-height", _default(given, "apex_height")),
            theta=theta,
            xdot=check_finite("--froude", _default(given, "froude")),
            thetadot=check_finite("--pitch-rate", _default(given, "pitch_rate")),
        )
    return shape, robot, apex, gammas


def _default(given: dict, name: str) -> float:
    return DEFAULTS[name] if given[name] is None else given[name]


def _check_outputs(plot: Path | None, animate: Path | None) -> None:
    if plot is not None and plot.suffix.lower() not in PLOT_SUFFIXES:
        raise ParameterError(
            f"--plot = '{plot}' is invalid: it must end with {', '.join(PLOT_SUFFIXES)}"
        )
    if animate is not None and animate.suffix.lower() != ".gif":
        raise ParameterError(f"--animate = '{animate}' is invalid: it must end with .gif")


def _fmt(value, digits: int = 4) -> str:
    if value is None:
        return "-"
    return f"{0.0 if abs(value) < 1e-9 else value:.{digits}g}"


def _print_summary(console: Console, summary: dict, robot: Robot | None) -> None:
    shape = summary["shape"]
    gb, gf = (math.degrees(summary["gamma_touchdown"][leg]) for leg in ("back", "front"))
    console.print(
        f"shape: r = {shape['r']:.4g}, p = {shape['p']:.4g}, j = {shape['j']:.4g}; "
        f"touchdown angles: back {gb:.2f} deg, front {gf:.2f} deg"
    )
    if robot is not None:
        console.print(
            f"robot: m = {robot.mass:g} kg, J = {robot.inertia:g} kg m^2, k = "
            f"{robot.leg_stiffness:g} N/m per leg, d = {robot.half_hip_separation:g} m, "
            f"l0 = {robot.leg_length:g} m, g = {robot.gravity:g} m/s^2"
        )
    start = summary["start"]
    if start is not None and robot is not None:
        si_start = summary["si"]["start"]
        console.print(
            f"start apex: height = {si_start['height_m']:.4g} m ({start['y']:.4g} l0), "
            f"pitch = {math.degrees(start['theta']):.3g} deg, speed = "
            f"{si_start['speed_m_s']:.4g} m/s (Fr {start['xdot']:.4g}), pitch rate = "
            f"{math.degrees(si_start['pitch_rate_rad_s']):.4g} deg/s"
        )
    elif start is not None:
        console.print(
            f"start apex: y = {start['y']:.4g} l0, pitch = {math.degrees(start['theta']):.3g} deg, "
            f"Fr = {start['xdot']:.4g}, pitch rate = {start['thetadot']:.4g}"
        )
    si = summary.get("si")
    source = si if si else summary
    apex = source["apex"]
    if si:
        apex_heads = ("height (m)", "pitch (deg)", "speed (m/s)", "pitch rate (deg/s)")
        apex_cols = (
            apex["height_m"],
            apex["pitch_rad"],
            apex["speed_m_s"],
            apex["pitch_rate_rad_s"],
        )
        degrees = (False, True, False, True)
        timing = (
            si["stride_time_s"],
            si["distance_m"],
            si["touchdown_time_s"],
            si["liftoff_time_s"],
        )
        time_unit, length_unit = " (s)", " (m)"
    else:
        apex_heads = ("y", "pitch (deg)", "Fr", "pitch rate")
        apex_cols = (apex["y"], apex["theta"], apex["xdot"], apex["thetadot"])
        degrees = (False, True, False, False)
        timing = (
            summary["stride_time"],
            summary["distance"],
            summary["touchdown_time"],
            summary["liftoff_time"],
        )
        time_unit, length_unit = "", ""
    n = len(summary["phases"])
    if n:
        table = Table(title="apex at the end of each stride" + ("" if si else " (dimensionless)"))
        for head in ("stride", "phases", *apex_heads):
            table.add_column(head, justify="left" if head == "phases" else "right")
        for i in range(n):
            values = (
                math.degrees(c[i]) if deg else c[i]
                for c, deg in zip(apex_cols, degrees, strict=True)
            )
            table.add_row(str(i + 1), summary["phases"][i], *map(_fmt, values))
        console.print(table)
        stride_time, distance, td, lo = timing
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
        for i in range(n):
            table.add_row(
                str(i + 1),
                *map(_fmt, (stride_time[i], distance[i], td["back"][i], td["front"][i])),
                *map(_fmt, (lo["back"][i], lo["front"][i])),
            )
        console.print(table)
    colour = "green" if summary["status"] == StrideStatus.OK.label else "red"
    console.print(f"status: [{colour}]{summary['status']}[/]: {summary['message']}")


# --- options shared by the commands that take a robot and an apex state -------------------------
ROpt = Annotated[
    float | None,
    typer.Option(
        "--r", help=f"relative leg stiffness (default {DEFAULTS['r']:g})", rich_help_panel=DIM
    ),
]
POpt = Annotated[
    float | None,
    typer.Option(
        "--p",
        help=f"half hip separation / leg length (default {DEFAULTS['p']:g})",
        rich_help_panel=DIM,
    ),
]
JOpt = Annotated[
    float | None,
    typer.Option(
        "--j", help=f"pitch inertia / (m d^2) (default {DEFAULTS['j']:g})", rich_help_panel=DIM
    ),
]
ApexHeightOpt = Annotated[
    float | None,
    typer.Option(
        help=f"apex COM height / l0 (default {DEFAULTS['apex_height']:g})", rich_help_panel=DIM
    ),
]
FroudeOpt = Annotated[
    float | None,
    typer.Option(
        help=f"apex speed, Froude number v / sqrt(g l0) (default {DEFAULTS['froude']:g})",
        rich_help_panel=DIM,
    ),
]
PitchRateOpt = Annotated[
    float | None,
    typer.Option(help="apex pitch rate, rad per sqrt(l0/g) (default 0)", rich_help_panel=DIM),
]
MassOpt = Annotated[float | None, typer.Option(help="body mass, kg", rich_help_panel=SI)]
InertiaOpt = Annotated[
    float | None, typer.Option(help="pitch inertia J, kg m^2", rich_help_panel=SI)
]
LegStiffnessOpt = Annotated[
    float | None, typer.Option(help="stiffness of ONE physical leg, N/m", rich_help_panel=SI)
]
HalfHipOpt = Annotated[
    float | None, typer.Option(help="hip to COM distance d, m", rich_help_panel=SI)
]
LegLengthOpt = Annotated[
    float | None, typer.Option(help="leg rest length l0, m", rich_help_panel=SI)
]
GravityOpt = Annotated[
    float | None, typer.Option(help="gravity, m/s^2 (default 9.81)", rich_help_panel=SI)
]
ApexHeightMOpt = Annotated[
    float | None, typer.Option(help="apex COM height, m (default 1.2 l0)", rich_help_panel=SI)
]
SpeedOpt = Annotated[
    float | None,
    typer.Option(help="apex forward speed, m/s (default Froude 1.5)", rich_help_panel=SI),
]
PitchRateSIOpt = Annotated[
    float | None,
    typer.Option(
        help="apex pitch rate, deg/s (rad/s with --radians) (default 0)", rich_help_panel=SI
    ),
]
RadiansOpt = Annotated[
    bool,
    typer.Option(
        "--radians", help="read angles and --pitch-rate-si in radians", rich_help_panel=STATE
    ),
]
JsonOpt = Annotated[
    bool, typer.Option("--json", help="print the results as JSON", rich_help_panel=RUN)
]
PlotOpt = Annotated[
    Path | None,
    typer.Option(help="draw the time histories to FILE (.png, .pdf, .svg)", rich_help_panel=RUN),
]
AnimateOpt = Annotated[
    Path | None, typer.Option(help="animate the run into FILE.gif", rich_help_panel=RUN)
]

LOSSES = "Losses (gait: energetics of the gait, dimensionless)"
LegDampingOpt = Annotated[
    float | None, typer.Option(help="viscous leg friction b* (default 0)", rich_help_panel=LOSSES)
]
CoulombOpt = Annotated[
    float | None, typer.Option(help="Coulomb leg friction f_c* (default 0)", rich_help_panel=LOSSES)
]
GroundStiffnessOpt = Annotated[
    float | None,
    typer.Option(help="ground relative stiffness r_g (default inf: rigid)", rich_help_panel=LOSSES),
]
GroundTimeConstantOpt = Annotated[
    float | None,
    typer.Option(
        help="ground time constant tau_g* = b_g*/r_g (default 0: a spring)", rich_help_panel=LOSSES
    ),
]
SwingOpt = Annotated[
    str,
    typer.Option(help="hip swing profile: minimum_jerk or constant", rich_help_panel=LOSSES),
]
ActiveOpt = Annotated[
    bool,
    typer.Option(
        "--active",
        help="also solve the active gait (friction, constant hip torques) and compare",
        rich_help_panel=LOSSES,
    ),
]


@app.command()
def simulate(
    r: ROpt = None,
    p: POpt = None,
    j: JOpt = None,
    apex_height: ApexHeightOpt = None,
    froude: FroudeOpt = None,
    pitch_rate: PitchRateOpt = None,
    mass: MassOpt = None,
    inertia: InertiaOpt = None,
    leg_stiffness: LegStiffnessOpt = None,
    half_hip_separation: HalfHipOpt = None,
    leg_length: LegLengthOpt = None,
    gravity: GravityOpt = None,
    apex_height_m: ApexHeightMOpt = None,
    speed: SpeedOpt = None,
    pitch_rate_si: PitchRateSIOpt = None,
    theta: Annotated[
        float | None,
        typer.Option(
            help="apex pitch angle, nose up > 0, deg (rad with --radians) (default 0)",
            rich_help_panel=STATE,
        ),
    ] = None,
    gamma_back: Annotated[
        float | None,
        typer.Option(
            help="back leg touchdown angle from the vertical, toe ahead > 0, deg (rad with "
            f"--radians) (default {DEFAULTS['gamma_deg']:g} deg)",
            rich_help_panel=STATE,
        ),
    ] = None,
    gamma_front: Annotated[
        float | None,
        typer.Option(
            help=f"front leg touchdown angle (default {DEFAULTS['gamma_deg']:g} deg)",
            rich_help_panel=STATE,
        ),
    ] = None,
    radians: RadiansOpt = False,
    strides: Annotated[int, typer.Option(help="number of strides", rich_help_panel=RUN)] = 1,
    dt: Annotated[
        float, typer.Option(help="sampling step, in sqrt(l0/g)", rich_help_panel=RUN)
    ] = 0.005,
    as_json: JsonOpt = False,
    plot: PlotOpt = None,
    animate: AnimateOpt = None,
):
    """Simulate strides of the passive template from an apex state at fixed touchdown angles.

    Give the robot in dimensionless form (--r --p --j with --apex-height --froude --pitch-rate;
    the default is a pronk) or in SI (--mass --inertia --leg-stiffness --half-hip-separation
    --leg-length with --apex-height-m --speed --pitch-rate-si). Exit code 0 when every stride
    completed, 1 when one failed, 2 for bad input.
    """
    given = dict(locals())
    console = Console()
    try:
        _check_outputs(plot, animate)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", quadbound.ParameterRangeWarning)
            shape, robot, apex, gammas = _resolve(given, radians)
        for warning in caught:
            typer.echo(f"warning: {warning.message}", err=True)
        traj = quadbound.simulate(shape, *apex, *gammas, strides=strides, dt=dt)
    except (ParameterError, ValueError) as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from None

    from quadbound.report import trajectory_summary

    summary = trajectory_summary(traj, robot)
    summary["strides_requested"] = strides
    if as_json:
        typer.echo(json.dumps(summary, indent=2))
    else:
        _print_summary(console, summary, robot)
    _draw(traj, robot, plot, animate, quiet=as_json)
    if traj.status != StrideStatus.OK:
        typer.echo(f"stride {traj.strides + 1} failed: {traj.status.message}", err=True)
        raise typer.Exit(1)


def _draw(traj, robot, plot: Path | None, animate: Path | None, *, quiet: bool) -> None:
    if plot is None and animate is None:
        return
    if len(traj.time) < 2:
        typer.echo("note: nothing was simulated, so nothing is drawn", err=True)
        return
    from quadbound.report import animate_trajectory, plot_trajectory

    try:
        if plot is not None:
            plot.parent.mkdir(parents=True, exist_ok=True)
            plot_trajectory(traj, robot).savefig(plot, dpi=120)
            if not quiet:
                typer.echo(f"wrote {plot}")
        if animate is not None:
            animate_trajectory(traj, animate, robot)
            if not quiet:
                typer.echo(f"wrote {animate}")
    except OSError as exc:
        typer.echo(f"error: cannot write the picture: {exc}", err=True)
        raise typer.Exit(2) from None


def _gait_record(fp, robot: Robot | None) -> dict:
    """The JSON form of a gait (keys of the issue; SI equivalents when a robot is given)."""
    record = {
        "status": fp.status,
        "message": fp.message,
        "theta_apex": fp.theta_apex,
        "gamma_back": fp.gamma_back,
        "gamma_front": fp.gamma_front,
        "stride_time": fp.stride_time,
        "stance_time": {"back": fp.stance_time[0], "front": fp.stance_time[1]},
        "liftoff_angle": {"back": fp.liftoff_angle[0], "front": fp.liftoff_angle[1]},
        "phases": fp.phases,
        "gait": fp.gait,
        "crossed": fp.crossed,
        "eigenvalues": [[v.real, v.imag] for v in fp.eigenvalues],
        "spectral_radius": fp.spectral_radius if fp.eigenvalues else None,
        "stable": fp.stable,
        "residual": fp.residual,
        "y_residual": fp.y_residual,
        "iterations": fp.iterations,
    }
    if robot is not None and fp.ok:
        record["si"] = {
            "stride_time_s": units.time_to_si(robot, fp.stride_time),
            "stance_time_s": [units.time_to_si(robot, t) for t in fp.stance_time],
            "speed_m_s": units.froude_to_speed(robot, fp.targets.froude),
            "stride_length_m": units.length_to_si(robot, fp.distance),
        }
    return {
        k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in record.items()
    }


def _print_gait(console: Console, fp, robot: Robot | None, index: int | None = None) -> None:
    title = "passive periodic gait" + (f" {index}" if index is not None else "")
    table = Table(title=title, show_header=False)
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_column("", justify="left")
    table.add_row(
        "gait", GAIT_TYPES.get(fp.gait, fp.gait) + (" (crossed leg)" if fp.crossed else ""), ""
    )
    table.add_row("phases", fp.phases, "")
    for name, value in (
        ("apex pitch", fp.theta_apex),
        ("touchdown angle, back", fp.gamma_back),
        ("touchdown angle, front", fp.gamma_front),
        ("liftoff angle, back", fp.liftoff_angle[0]),
        ("liftoff angle, front", fp.liftoff_angle[1]),
    ):
        table.add_row(name, f"{math.degrees(value):.4f} deg", f"{value:.6f} rad")
    si = robot is not None
    for name, value in (
        ("stride time", fp.stride_time),
        ("stance time, back", fp.stance_time[0]),
        ("stance time, front", fp.stance_time[1]),
    ):
        extra = f"{units.time_to_si(robot, value):.4g} s" if si else ""
        table.add_row(name, f"{value:.5g} sqrt(l0/g)", extra)
    eig = ", ".join(f"{abs(v):.4g}" for i, v in enumerate(fp.eigenvalues) if i != fp.energy_index)
    table.add_row(
        "|eigenvalues| (energy mode = 1 set aside)", eig, "stable" if fp.stable else "unstable"
    )
    table.add_row("residual", f"{fp.residual:.2e}", f"{fp.iterations} Newton iterations")
    console.print(table)


ENERGETICS_KEYS = (
    "mechanical_loss",
    "ground_loss",
    "total_loss",
    "cost_of_locomotion",
    "specific_resistance",
    "hip_torque",
    "hip_speed_max",
)
ACTIVE_KEYS = (
    "status",
    "message",
    "phases",
    "theta_apex",
    "gamma_back",
    "gamma_front",
    "stride_time",
    "hip_torque",
    "hip_torque_estimate",
    "torque_error",
    "hip_work",
    "mechanical_loss",
    "energy_residual",
    "ground_loss",
    "hip_torque_with_ground",
    "d_theta_apex",
    "d_gamma_back",
    "d_gamma_front",
    "d_stride_time",
    "orbit_distance",
)


def _finite(value):
    return None if isinstance(value, float) and not math.isfinite(value) else value


def _losses_record(e, a, robot: Robot | None) -> dict:
    """The JSON keys of the gait's energetics (and active gait); SI values with a robot."""
    record = {key: _finite(getattr(e, key)) for key in ENERGETICS_KEYS}
    record["losses"] = {k: _finite(v) for k, v in e.losses.to_dict().items()}
    record["energetics"] = {k: _finite(v) for k, v in e.to_dict().items()}
    if robot is not None:
        record["energetics_si"] = e.to_si(robot)
    if a is not None:
        active = a.to_dict()
        record["active"] = {key: _finite(active[key]) for key in ACTIVE_KEYS}
    return record


def _print_losses(console: Console, e, a, robot: Robot | None) -> None:
    si = e.to_si(robot) if robot is not None else None
    table = Table(title=f"energetics (swing: {e.swing}, ground: {e.ground_method})")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_column("", justify="left")
    rows = (
        ("mechanical loss (leg friction)", e.mechanical_loss, "m g l0", "mechanical_loss_j", "J"),
        ("ground loss", e.ground_loss, "m g l0", "ground_loss_j", "J"),
        ("total loss per stride", e.total_loss, "m g l0", "total_loss_j", "J"),
        ("cost of locomotion e*, eq. (40)", e.cost_of_locomotion, "", None, ""),
        ("specific resistance E/(m g x)", e.specific_resistance, "", None, ""),
        (
            "hip torque per physical hip (passive gait: replaces friction + ground)",
            e.hip_torque,
            "m g l0",
            "hip_torque_n_m",
            "N m",
        ),
        ("max hip speed", e.hip_speed_max, "rad/sqrt(l0/g)", "hip_speed_max_rad_s", "rad/s"),
    )
    for name, value, unit, si_key, si_unit in rows:
        extra = f"{si[si_key]:.4g} {si_unit}" if si and si_key else ""
        table.add_row(name, f"{_fmt(value)} {unit}".strip(), extra)
    console.print(table)
    if a is None:
        return
    table = Table(title="active gait (friction and constant hip torques fed back)")
    table.add_column("quantity")
    table.add_column("active", justify="right")
    table.add_column("minus passive", justify="right")
    table.add_row("status", a.status, a.message if not a.ok else "")
    if a.ok:
        table.add_row("phases", a.phases, "")
        for name, value, delta in (
            ("apex pitch (deg)", a.theta_apex, a.d_theta_apex),
            ("touchdown angle, back (deg)", a.gamma_back, a.d_gamma_back),
            ("touchdown angle, front (deg)", a.gamma_front, a.d_gamma_front),
        ):
            table.add_row(name, f"{math.degrees(value):.4f}", f"{math.degrees(delta):.3g}")
        table.add_row("stride time", _fmt(a.stride_time), f"{a.d_stride_time:.3g}")
        table.add_row(
            "hip torque per physical hip (active: replaces leg friction only)",
            _fmt(a.hip_torque),
            f"passive estimate E_m/(2 sum|dphi|): {_fmt(a.hip_torque_estimate)}",
        )
        table.add_row(
            "hip torque per physical hip (active: replaces friction + ground)",
            _fmt(a.hip_torque_with_ground),
            f"passive gait (energetics table): {_fmt(e.hip_torque)}",
        )
        table.add_row(
            "hip work - friction losses", f"{a.energy_residual:.2e}", f"of {_fmt(a.hip_work)}"
        )
    console.print(table)
    if a.ok:
        console.print(
            "hip torques (m g l0): the energetics table's replaces every loss of the passive "
            "gait (leg friction and ground); the active gait feeds back a torque replacing "
            "the leg friction only (the ground is not fed back, the paper's approximation); "
            "with the active orbit's ground loss added it compares with the passive one.",
            markup=False,
            highlight=False,
        )


@app.command()
def gait(
    r: ROpt = None,
    p: POpt = None,
    j: JOpt = None,
    apex_height: ApexHeightOpt = None,
    froude: FroudeOpt = None,
    pitch_rate: PitchRateOpt = None,
    mass: MassOpt = None,
    inertia: InertiaOpt = None,
    leg_stiffness: LegStiffnessOpt = None,
    half_hip_separation: HalfHipOpt = None,
    leg_length: LegLengthOpt = None,
    gravity: GravityOpt = None,
    apex_height_m: ApexHeightMOpt = None,
    speed: SpeedOpt = None,
    pitch_rate_si: PitchRateSIOpt = None,
    radians: RadiansOpt = False,
    all_solutions: Annotated[
        bool, typer.Option("--all", help="search many starts for every gait", rich_help_panel=RUN)
    ] = False,
    as_json: JsonOpt = False,
    plot: PlotOpt = None,
    animate: AnimateOpt = None,
    leg_damping: LegDampingOpt = None,
    coulomb: CoulombOpt = None,
    ground_stiffness: GroundStiffnessOpt = None,
    ground_time_constant: GroundTimeConstantOpt = None,
    swing: SwingOpt = "minimum_jerk",
    active: ActiveOpt = False,
):
    """Find the passive periodic gait for apex targets: touchdown angles, apex pitch, stability.

    Give the robot in dimensionless form (--r --p --j, targets --apex-height --froude
    --pitch-rate) or in SI (--mass --inertia --leg-stiffness --half-hip-separation --leg-length,
    targets --apex-height-m --speed --pitch-rate-si). Exit code 0 when a gait was found, 1 when
    none exists or the solver failed (the reason is printed), 2 for bad input. Any loss option
    (or --active) adds the losses per stride, cost of locomotion and hip demand of each gait.
    """
    given = {**locals(), "theta": None, "gamma_back": None, "gamma_front": None}
    loss_options = (leg_damping, coulomb, ground_stiffness, ground_time_constant)
    console = Console()
    try:
        _check_outputs(plot, animate)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", quadbound.ParameterRangeWarning)
            shape, robot, apex, _ = _resolve(given, radians)
        for warning in caught:
            typer.echo(f"warning: {warning.message}", err=True)
        losses = None
        if active or any(v is not None for v in loss_options):
            from quadbound.energetics import SWING_PROFILES, Losses

            if swing not in SWING_PROFILES:
                raise ParameterError(
                    f"--swing = {swing!r} is invalid: it must be one of {tuple(SWING_PROFILES)}"
                )
            losses = Losses(
                leg_damping=leg_damping or 0.0,
                coulomb=coulomb or 0.0,
                ground_stiffness=math.inf if ground_stiffness is None else ground_stiffness,
                ground_time_constant=ground_time_constant or 0.0,
            )
        targets = (apex.y, apex.xdot, apex.thetadot)
        gaits = (
            quadbound.find_gaits(shape, *targets)
            if all_solutions
            else [quadbound.find_gait(shape, *targets)]
        )
    except (ParameterError, ValueError) as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from None
    found = [g for g in gaits if g.ok]
    extras = {}
    if losses is not None:
        from quadbound.energetics import active_gait, energetics

        try:
            for g in found:
                e = energetics(g, losses, swing=swing)
                extras[id(g)] = (e, active_gait(g, losses) if active else None)
        except RuntimeError as exc:
            typer.echo(f"error: {exc}", err=True)
            raise typer.Exit(1) from None
    if as_json:
        records = [_gait_record(g, robot) for g in gaits]
        for g, record in zip(gaits, records, strict=True):
            if id(g) in extras:
                record.update(_losses_record(*extras[id(g)], robot))
        typer.echo(json.dumps(records if all_solutions else records[0], indent=2))
    else:
        for i, g in enumerate(found):
            _print_gait(console, g, robot, i + 1 if all_solutions else None)
            if id(g) in extras:
                _print_losses(console, *extras[id(g)], robot)
    if not found:
        why = gaits[0].message if gaits else "no start converged"
        typer.echo(f"no gait found ({gaits[0].status if gaits else 'no gait'}): {why}", err=True)
        raise typer.Exit(1)
    best = found[0]
    if plot is not None or animate is not None:
        traj = quadbound.simulate(shape, *best.apex, best.gamma_back, best.gamma_front, strides=3)
        _draw(traj, robot, plot, animate, quiet=as_json)


SIZE = "Drive and target"
SIZE_ROWS = (
    ("mass_ratio", "mass ratio M = m / m_m", ""),
    ("length_ratio", "length ratio L = l0 / s_m", ""),
    ("leg_length", "leg rest length l0", "m"),
    ("leg_stiffness", "leg stiffness k, per physical leg", "N/m"),
    ("body_length", "body length, hip to hip (2 p l0)", "m"),
    ("inertia", "pitch inertia J = j m d^2, d = p l0", "kg m^2"),
    ("robot_mass", "robot mass", "kg"),
    ("payload", "payload m_p, eq. (55)", "kg"),
    ("hip_torque", "hip torque demand, per hip", "m g l0"),
    ("hip_speed", "hip speed demand", "rad/sqrt(l0/g)"),
    ("binding_limit", "binding limit", ""),
)


def _scalar_value(v):
    v = v.item() if hasattr(v, "item") else v
    return None if isinstance(v, float) and not math.isfinite(v) else v


@app.command()
def size(
    mass: Annotated[float, typer.Option(help="target robot mass, kg", rich_help_panel=SIZE)] = 10.0,
    motor_mass: Annotated[
        float | None, typer.Option(help="motor mass m_m, kg", rich_help_panel=SIZE)
    ] = None,
    motor_size: Annotated[
        float | None,
        typer.Option(help="motor characteristic length s_m, m", rich_help_panel=SIZE),
    ] = None,
    reduction: Annotated[
        float | None, typer.Option(help="gearhead reduction g_p", rich_help_panel=SIZE)
    ] = None,
    motor: Annotated[
        str | None, typer.Option(help="catalogue motor ID (with --gearhead)", rich_help_panel=SIZE)
    ] = None,
    gearhead: Annotated[
        str | None, typer.Option(help="catalogue gearhead ID", rich_help_panel=SIZE)
    ] = None,
    factors: Annotated[
        str, typer.Option(help="scaling factors: paper (Table 3) or refit", rich_help_panel=SIZE)
    ] = "paper",
    r: Annotated[
        float, typer.Option("--r", help="relative leg stiffness", rich_help_panel=DIM)
    ] = 25.0,
    p: Annotated[
        float, typer.Option("--p", help="half hip separation / l0", rich_help_panel=DIM)
    ] = 0.7431,
    j: Annotated[
        float, typer.Option("--j", help="pitch inertia / (m d^2)", rich_help_panel=DIM)
    ] = 1.0,
    apex_height: Annotated[float, typer.Option(help="apex height / l0", rich_help_panel=DIM)] = 1.2,
    froude: Annotated[float, typer.Option(help="Froude number at apex", rich_help_panel=DIM)] = 1.5,
    pitch_rate: Annotated[float, typer.Option(help="apex pitch rate", rich_help_panel=DIM)] = 0.0,
    leg_damping: LegDamping = 0.1,
    coulomb: Coulomb = 0.0,
    ground_stiffness: GroundStiffness = 100.0,
    ground_time_constant: GroundTimeConstant = 0.01,
    as_json: JsonOpt = False,
):
    """Size a robot for a target mass and one motor/gearhead (paper eqs. 48-55).

    The gait's hip demand (constant hip torque and peak hip speed, from the passive gait and its
    losses) sets the drive's load; the sizing gives the mass and length ratios, the robot (l0,
    per-leg k, hip-to-hip body length, J), the payload and which limit binds. Give the drive as
    --motor-mass --motor-size --reduction, or as --motor ID --gearhead ID from the catalogue.
    """
    from quadbound import drive
    from quadbound.energetics import Losses

    try:
        by_id = motor is not None or gearhead is not None
        by_value = [
            n
            for n, v in (
                ("--motor-mass", motor_mass),
                ("--motor-size", motor_size),
                ("--reduction", reduction),
            )
            if v is not None
        ]
        if by_id and by_value:
            raise ParameterError(f"--motor/--gearhead cannot be mixed with {', '.join(by_value)}")
        if by_id and (motor is None or gearhead is None):
            raise ParameterError("a catalogue drive needs both --motor and --gearhead")
        if not by_id and len(by_value) < 3:
            motor_mass, motor_size, reduction = (
                0.190 if motor_mass is None else motor_mass,
                0.03408 if motor_size is None else motor_size,
                43.0 if reduction is None else reduction,
            )  # the paper's drive, Table 4 (motor mass per docs/errata.md#E9)
        shape = Shape(r=r, p=p, j=j)
        losses = Losses(leg_damping, coulomb, ground_stiffness, ground_time_constant)
        fp = quadbound.find_gait(shape, apex_height, froude, pitch_rate)
        if not fp.ok:
            typer.echo(f"no gait found ({fp.status}): {fp.message}", err=True)
            raise typer.Exit(1)
        demand = quadbound.energetics(fp, losses)
        common = dict(
            hip_torque=demand.hip_torque,
            hip_speed=demand.hip_speed_max,
            r=r,
            p=p,
            j=j,
            factors=factors,
        )
        if by_id:
            sizing = drive.size_drive(mass, motor, gearhead, **common)
        else:
            sizing = drive.size(mass, motor_mass, motor_size, reduction, **common)
    except (ParameterError, ValueError, KeyError) as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from None
    record = {k: _scalar_value(v) for k, v in sizing.to_dict().items()}
    record.update(gait=fp.gait, phases=fp.phases, cost_of_locomotion=demand.cost_of_locomotion)
    if as_json:
        typer.echo(json.dumps(record, indent=2, default=str))
    else:
        table = Table(title=f"robot sized for {mass:g} kg ({factors} factors)", show_header=False)
        table.add_column("quantity")
        table.add_column("value", justify="right")
        table.add_column("unit")
        for key, label, unit in SIZE_ROWS:
            value = record.get(key)
            table.add_row(label, _fmt(value) if isinstance(value, float) else str(value), unit)
        Console().print(table)
    if not record.get("feasible", True):
        typer.echo(f"no feasible design: the {record.get('binding_limit')} limit fails", err=True)
        raise typer.Exit(1)


if __name__ == "__main__":
    app()


def _mount_control() -> None:
    """Add ``quadbound control`` (at the end: its options are the ones declared above)."""
    from quadbound.control.cli import control_command

    app.command("control")(control_command)


_mount_control()


def _mount_explore() -> None:
    """Add ``quadbound explore`` (the interactive explorer in the browser)."""
    from quadbound.explore.cli import explore_command

    app.command("explore")(explore_command)


_mount_explore()
