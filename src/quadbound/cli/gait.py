"""``quadbound gait``: the passive periodic gait for apex targets, its stability and energetics.

Exit codes: 0 when a gait was found, 1 when none exists or the solver failed (the reason is
printed), 2 for bad input.
"""

from __future__ import annotations

import json
import math
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.table import Table

from .. import defaults
from ..errors import check_member
from ..gait.fixedpoint import GAIT_TYPES, GaitStatus
from ..model import units
from ..serialize import json_safe
from .format import console as format_console
from .format import fmt
from .options import (
    NO_LOSSES,
    PRONK,
    RUN,
    SI,
    Animate,
    ApexOptions,
    Json,
    LossOptions,
    Plot,
    ShapeOptions,
    grouped,
)
from .robot import SIOptions, resolve
from .simulate import check_outputs, draw

ENERGETICS = "Energetics (with any loss option)"

Swing = Annotated[
    str,
    typer.Option(help="hip swing profile: minimum_jerk or constant", rich_help_panel=ENERGETICS),
]
Active = Annotated[
    bool,
    typer.Option(
        "--active",
        help="also solve the active gait (friction, constant hip torques) and compare",
        rich_help_panel=ENERGETICS,
    ),
]
Radians = Annotated[
    bool, typer.Option("--radians", help="read --pitch-rate-si in rad/s", rich_help_panel=SI)
]
AllSolutions = Annotated[
    bool, typer.Option("--all", help="search many starts for every gait", rich_help_panel=RUN)
]


@grouped(
    defaults={**PRONK, **NO_LOSSES},
    shape=ShapeOptions,
    apex=ApexOptions,
    si=SIOptions,
    loss=LossOptions,
)
def gait(
    *,
    shape: ShapeOptions,
    apex: ApexOptions,
    si: SIOptions,
    radians: Radians = False,
    all_solutions: AllSolutions = False,
    as_json: Json = False,
    plot: Plot = None,
    animate: Animate = None,
    loss: LossOptions,
    swing: Swing = defaults.SWING,
    active: Active = False,
):
    """Find the passive periodic gait for apex targets: touchdown angles, apex pitch, stability.

    Give the robot in dimensionless form (--r --p --j, targets --apex-height --froude
    --pitch-rate) or in SI (--mass --inertia --leg-stiffness --half-hip-separation --leg-length,
    targets --apex-height-m --speed --pitch-rate-si). Exit code 0 when a gait was found, 1 when
    none exists or the solver failed (the reason is printed), 2 for bad input. Any loss option
    (or --active) adds the losses per stride, cost of locomotion and hip demand of each gait;
    the losses not given are then none (a rigid ground).
    """
    import quadbound
    from quadbound.jit import warm_exact_kernels

    check_outputs(plot, animate)
    shape_, robot, state = resolve(shape, apex, si, radians=radians)
    losses, profile = _losses(loss, swing) if active or loss.given else (None, None)
    warm_exact_kernels()  # the multipliers' kernels compile in a child while the solver does here
    targets = (state.y, state.xdot, state.thetadot)
    gaits = (
        quadbound.find_gaits(shape_, *targets)
        if all_solutions
        else [quadbound.find_gait(shape_, *targets)]
    )
    found = [g for g in gaits if g.ok]
    extras = {} if losses is None else _energetics(found, losses, profile, active)
    if as_json:
        records = [gait_record(g, robot) for g in gaits]
        for g, record in zip(gaits, records, strict=True):
            if id(g) in extras:
                record.update(losses_record(*extras[id(g)], robot))
        typer.echo(json.dumps(records if all_solutions else records[0], indent=2))
    else:
        console = format_console()
        for i, g in enumerate(found):
            print_gait(console, g, robot, i + 1 if all_solutions else None)
            if id(g) in extras:
                print_losses(console, *extras[id(g)], robot)
    if not found:
        why = gaits[0].message if gaits else "no start converged"
        status = gaits[0].status if gaits else GaitStatus.NO_GAIT
        typer.echo(f"no gait found ({status}): {why}", err=True)
        raise typer.Exit(1)
    if plot is not None or animate is not None:
        best = found[0]
        traj = quadbound.simulate(
            shape_, *best.apex_state, best.gamma_back, best.gamma_front, strides=3
        )
        draw(traj, robot, plot, animate, quiet=as_json)


def _losses(loss: LossOptions, swing: str):
    """The options' losses and swing profile (ParameterError naming --swing)."""
    from quadbound.energetics import SwingProfile

    profile = check_member("--swing", swing, SwingProfile)
    return loss.losses(), profile


def _energetics(found, losses, swing, active: bool) -> dict[int, tuple[Any, Any]]:
    """{id(gait): (its energetics, its active gait or None)}."""
    from quadbound.energetics import active_gait, energetics

    return {
        id(g): (energetics(g, losses, swing=swing), active_gait(g, losses) if active else None)
        for g in found
    }


def gait_record(fp, robot) -> dict:
    """The JSON form of a gait (keys of the issue; SI equivalents when a robot is given)."""
    record = {
        "status": str(fp.status),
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
    return json_safe(record)


def print_gait(console: Console, fp, robot, index: int | None = None) -> None:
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


def losses_record(e, a, robot) -> dict:
    """The JSON keys of the gait's energetics (and active gait); SI values with a robot."""
    record = {key: json_safe(getattr(e, key)) for key in ENERGETICS_KEYS}
    record["losses"] = {k: json_safe(v) for k, v in e.losses.to_dict().items()}
    record["energetics"] = {k: json_safe(v) for k, v in e.to_dict().items()}
    if robot is not None:
        record["energetics_si"] = e.to_si(robot)
    if a is not None:
        active = a.to_dict()
        record["active"] = {key: json_safe(active[key]) for key in ACTIVE_KEYS}
    return record


def print_losses(console: Console, e, a, robot) -> None:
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
        table.add_row(name, f"{fmt(value)} {unit}".strip(), extra)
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
        table.add_row("stride time", fmt(a.stride_time), f"{a.d_stride_time:.3g}")
        table.add_row(
            "hip torque per physical hip (active: replaces leg friction only)",
            fmt(a.hip_torque),
            f"passive estimate E_m/(2 sum|dphi|): {fmt(a.hip_torque_estimate)}",
        )
        table.add_row(
            "hip torque per physical hip (active: replaces friction + ground)",
            fmt(a.hip_torque_with_ground),
            f"passive gait (energetics table): {fmt(e.hip_torque)}",
        )
        table.add_row(
            "hip work - friction losses", f"{a.energy_residual:.2e}", f"of {fmt(a.hip_work)}"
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
