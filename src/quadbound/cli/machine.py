"""``quadbound mjcf`` (the robot as an MJCF model) and ``quadbound verify DIR`` (run it in
MuJoCo)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer

from .. import defaults
from ..errors import ParameterError
from .options import (
    RUN,
    ApexOptions,
    GearheadId,
    Json,
    LossOptions,
    MotorId,
    ShapeOptions,
    TargetMass,
    grouped,
)
from .size import catalogue_drive

MODEL = "Model and output"
CONTROLLERS = "Controllers"

Design = Annotated[
    Path | None,
    typer.Option(help="a design folder: read DIR/design.json (the robot options below are then "
                 "ignored)"),
]  # fmt: skip
LegMass = Annotated[
    float | None,
    typer.Option(help="leg mass per virtual leg / robot mass (default: the design's own leg mass, "
                 "two physical legs to a virtual leg; 0.01 for a sheet without one; the "
                 "template's limit is 0)", rich_help_panel=MODEL),
]  # fmt: skip
FootRadius = Annotated[float, typer.Option(help="toe sphere radius / l0", rich_help_panel=MODEL)]
Timestep = Annotated[float, typer.Option(help="MuJoCo timestep, s", rich_help_panel=MODEL)]
MjcfFile = Annotated[
    Path | None,
    typer.Option(help="the MJCF file (default: DIR/robot.xml with --design, else robot.xml)",
                 rich_help_panel=MODEL),
]  # fmt: skip


@grouped(shape=ShapeOptions, apex=ApexOptions, loss=LossOptions)
def mjcf(
    *,
    design: Design = None,
    mass: TargetMass = defaults.TARGET_MASS,
    motor: MotorId = None,
    gearhead: GearheadId = None,
    shape: ShapeOptions,
    apex: ApexOptions,
    loss: LossOptions,
    leg_mass: LegMass = None,
    foot_radius: FootRadius = 0.005,
    timestep: Timestep = 1e-4,
    out: MjcfFile = None,
):
    """Write the robot as a planar MuJoCo model (MJCF).

    The model: the torso (x, z, pitch), two virtual legs as spring slide joints on hip hinges
    with motors, light feet, the design's ground.

    The robot is a design's (--design DIR) or one sized as `quadbound size` does: for --mass
    with the catalogue pair --motor --gearhead (its ratings), or the paper's Table 4 drive off
    the scaling laws.
    """
    from quadbound.machine.mjcf import read_design, spec_from_sheet, write_mjcf

    options = dict(leg_mass_fraction=leg_mass, foot_radius=foot_radius, timestep=timestep)
    if design is not None:
        sheet = read_design(design)
        path = out or Path(design) / "robot.xml"
    else:
        sheet = _sized_sheet(mass, motor, gearhead, shape, apex, loss)
        path = out or Path("robot.xml")
    spec = spec_from_sheet(sheet, **options)
    write_mjcf(spec, path)
    typer.echo(
        f"wrote {path}: m {spec.mass:.4g} kg, J {spec.inertia:.4g} kg m^2, l0 "
        f"{spec.leg_length:.4g} m, 2k {spec.virtual_leg_stiffness:.4g} N/m, gear "
        f"{spec.drive.reduction:.4g}, rotor inertia {spec.drive.rotor_inertia_source}"
    )


def _sized_sheet(mass, motor, gearhead, shape: ShapeOptions, apex: ApexOptions,
                 loss: LossOptions) -> dict:  # fmt: skip
    """The design sheet of one robot sized as `quadbound size` does."""
    from quadbound.design.search import design_point

    losses = loss.losses()
    if catalogue_drive(motor, gearhead, {}):
        from quadbound.drive.pairs import pair

        drive, limits = pair(motor, gearhead), "catalogue"
    else:
        drive, limits = defaults.TABLE4_DRIVE, "factors"
    _, _, sheet = design_point(shape.shape(), apex.targets(), losses, mass, drive, limits=limits)
    d = sheet.to_dict()
    d["inputs"] = losses.to_dict()
    return d


def verify(
    *,
    folder: Annotated[Path, typer.Argument(help="a design folder (design.json, robot.xml)")],
    strides: Annotated[int, typer.Option(help="strides to run", rich_help_panel=RUN)] = 30,
    timestep: Annotated[
        float | None,
        typer.Option(help="MuJoCo timestep, s (rewrites robot.xml)", rich_help_panel=RUN),
    ] = None,
    figures: Annotated[
        bool,
        typer.Option(
            "--figures/--no-figures", help="figures and the report section", rich_help_panel=RUN
        ),
    ] = True,
    as_json: Json = False,
    law: Annotated[
        str,
        typer.Option(
            help="stride law: calibrated (LQR on MuJoCo's own stride map) or template "
            "(quadbound.control's LQR on the template's map)",
            rich_help_panel=CONTROLLERS,
        ),
    ] = "calibrated",
    swing: Annotated[
        str,
        typer.Option(
            help="flight servo: profile (the design's minimum-jerk swing) or hold "
            "(the leg's absolute touchdown angle held through the flight)",
            rich_help_panel=CONTROLLERS,
        ),
    ] = "profile",
):
    """Run the designed robot in MuJoCo for N strides from its gait's apex.

    The hip servo acts in flight, the stride law at each apex. Exit 0: all strides within the
    drive's limits; 1: it fell or broke a limit (the reason is printed); 2: bad input.
    """
    from quadbound.machine.verify import verify as run

    if strides <= 0:
        raise ParameterError(f"--strides {strides} is invalid: it must be > 0")
    if timestep is not None and not (math.isfinite(timestep) and timestep > 0):
        raise ParameterError(f"--timestep {timestep} is invalid: it must be > 0")
    result = run(folder, strides, timestep=timestep, figures=figures, law_kind=law,
                    swing=swing)  # fmt: skip
    if as_json:
        typer.echo((Path(folder) / "verify.json").read_text())
    else:
        lim = result["limits"]
        typer.echo(f"{result['strides_completed']} of {strides} strides in MuJoCo "
                   f"(dt {result['timestep']:.3g} s, {result['steps_per_second']:.3g} steps/s, "
                   f"{result['controller']})")  # fmt: skip
        typer.echo(f"  passive first stride error {result['passive_first_stride_error']:.3g}, "
                   f"first stride error {result['first_stride_error']:.3g}")  # fmt: skip
        hip = result["hip"]
        el, mot = result["electrical"], result["electrical"]["motor"]
        run_el, mod_el = el["mujoco"], el["model"] or {}
        typer.echo(
            f"  hip torque (commanded) peak {result['hip_torque_peak']:.4g} / "
            f"{lim['torque_peak']:.4g} N m, rms {result['hip_torque_rms']:.4g} / "
            f"{lim['torque_continuous']:.4g} N m; hip speed peak "
            f"{result['hip_speed_peak']:.4g} / {lim['speed_peak']:.4g} rad/s, rms "
            f"{result['hip_speed_rms']:.4g} / {lim['speed_continuous']:.4g} rad/s"
        )
        typer.echo(
            f"  at a drive limit: back hip {hip['saturated_fraction'][0]:.2%}, front "
            f"{hip['saturated_fraction'][1]:.2%} of the steps"
        )
        gait = result["gait"]
        typer.echo("  settled apex (last {n} strides) vs the design: ".format(n=gait["strides"])
                   + ", ".join(f"{k.replace('_', ' ')} {gait['settled'].get(k, math.nan):.4g} / "
                               f"{v:.4g}" for k, v in gait["targets"].items()))  # fmt: skip
        typer.echo(f"  electrical, MuJoCo / model: current rms {run_el['current_rms']:.3g} / "
                   f"{mod_el.get('current_rms', math.nan):.3g} A, peak "
                   f"{run_el['current_peak']:.3g} / {mod_el.get('current_peak', math.nan):.3g} A;"
                   f" voltage needed {run_el['voltage_needed']:.3g} / "
                   f"{mod_el.get('voltage_needed', math.nan):.3g} V (nominal {mot['voltage']:.3g}"
                   f" V); power {run_el['electrical_power']:.3g} / "
                   f"{mod_el.get('electrical_power', math.nan):.3g} W; "
                   f"{run_el['run_time_100wh']:.3g} / {mod_el.get('run_time_100wh', math.nan):.3g}"
                   " min per 100 Wh")  # fmt: skip
        errors = result["apex_error_per_stride"]
        conv = result["converged_after"]
        typer.echo(f"  apex error to the law's fixed point: stride 10 "
                   f"{errors[9] if len(errors) > 9 else float('nan'):.3g}, last "
                   f"{errors[-1] if errors else float('nan'):.3g}; "
                   + (f"within {result['converged_below']:g} from stride {conv}" if conv
                      else f"not within {result['converged_below']:g} at the end"))  # fmt: skip
        for note in result["notes"]:
            typer.echo(f"  note: {note}")
        typer.echo(f"  report: {Path(folder) / 'verify.json'}")
    from quadbound.machine.verdict import summary_line

    line = summary_line(result)
    if not result["passed"]:
        typer.echo(line, err=True)
        raise typer.Exit(1)
    typer.echo(line)
