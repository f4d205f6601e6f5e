"""``quadbound mjcf`` (the robot as an MJCF model) and ``quadbound verify DIR`` (run it in
MuJoCo)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from .. import defaults
from ..errors import ParameterError, check_member
from .options import (
    RUN,
    ApexOptions,
    GearheadId,
    Json,
    LegOptions,
    LossOptions,
    MotorId,
    ShapeOptions,
    TargetMass,
    grouped,
)
from .size import catalogue_drive

if TYPE_CHECKING:
    from ..machine.verify_result import VerifyResult

MODEL = "Model and output"
CONTROLLERS = "Controllers"

Design = Annotated[
    Path | None,
    typer.Option(
        help="a design folder: read DIR/design.json (the robot options below are then ignored)"
    ),
]
Timestep = Annotated[float, typer.Option(help="MuJoCo timestep, s", rich_help_panel=MODEL)]
MjcfFile = Annotated[
    Path | None,
    typer.Option(
        help="the MJCF file (default: DIR/robot.xml, or DIR/robot3d.xml with --model "
        "3d, with --design; else robot.xml or robot3d.xml)",
        rich_help_panel=MODEL,
    ),
]
Model = Annotated[
    str,
    typer.Option(
        help="planar (torso on x, z, pitch; two virtual legs) or 3d (free torso, four legs)",
        rich_help_panel=MODEL,
    ),
]
HipWidth = Annotated[
    float | None,
    typer.Option(
        help="3-D: the distance between a left and a right leg over l0 (default "
        f"{defaults.HIP_WIDTH:g}, from Unitree A1 and Go2)",
        rich_help_panel=MODEL,
    ),
]


@grouped(shape=ShapeOptions, apex=ApexOptions, loss=LossOptions, leg=LegOptions)
def mjcf(
    *,
    design: Design = None,
    mass: TargetMass = defaults.TARGET_MASS,
    motor: MotorId = None,
    gearhead: GearheadId = None,
    shape: ShapeOptions,
    apex: ApexOptions,
    loss: LossOptions,
    leg: LegOptions,
    model: Model = "planar",
    hip_width: HipWidth = None,
    timestep: Timestep = defaults.MUJOCO_TIMESTEP,
    out: MjcfFile = None,
):
    """Write the robot as a MuJoCo model (MJCF), planar or 3-D.

    Planar: the torso (x, z, pitch), two virtual legs as spring slide joints on hip hinges with
    motors, the legs' upper parts and unsprung feet, the design's ground. 3-D (--model 3d): a
    free torso with four such legs, one hip pitch drive each.

    The robot is a design's (--design DIR) or one sized as `quadbound size` does: for --mass
    with the catalogue pair --motor --gearhead (its ratings), or the paper's Table 4 drive off
    the scaling laws.
    """
    from quadbound.machine.mjcf import FILES, MODELS, write_mjcf
    from quadbound.robot.build import description_of, read_design

    if model not in MODELS:
        raise ParameterError(f"model = {model!r} is invalid: it must be one of {MODELS}")
    ratios = leg.checked()
    if design is not None:
        sheet = read_design(design)
        path = out or Path(design) / FILES[model]
    else:
        sheet = _sized_sheet(mass, motor, gearhead, shape, apex, loss, leg)
        path = out or Path(FILES[model])
    desc = description_of(sheet, hip_width=hip_width, **ratios)
    write_mjcf(desc, path, model=model, timestep=timestep)
    target = sheet.get("target_mass")
    if design is None and isinstance(target, float) and desc.mass < target * (1 - 1e-9):
        typer.echo(
            f"note: the drive carries {desc.mass:.4g} kg with these legs, not the "
            f"{target:g} kg asked (its mass ratio at its maximum, "
            f"{sheet.get('mass_ratio_max', math.nan):.4g})",
            err=True,
        )
    rotor = "catalogue" if math.isfinite(desc.drive.rotor_inertia) else "not in catalogue"
    typer.echo(
        f"wrote {path}: m {desc.mass:.4g} kg, J {desc.inertia:.4g} kg m^2, l0 "
        f"{desc.leg_length:.4g} m, k {desc.leg_stiffness:.4g} N/m per leg, leg "
        f"{desc.leg.mass:.4g} kg ({desc.leg.inertia:.4g} kg m^2 about the hip, foot "
        f"{desc.leg.foot_mass:.4g} kg), gear {desc.drive.reduction:.4g}, rotor inertia {rotor}"
    )


def urdf(
    *,
    folder: Annotated[Path, typer.Argument(help="a design folder (design.json)")],
    hip_width: HipWidth = None,
):
    """Write DIR/robot.urdf: the 3-D robot's bodies, joints, limits, masses and inertias for
    ROS, pinocchio or Isaac (robot3d.xml's, from the same description)."""
    from quadbound.machine.urdf import write_design_urdf

    path = write_design_urdf(folder, hip_width=hip_width)
    typer.echo(f"wrote {path}")


def _sized_sheet(
    mass,
    motor,
    gearhead,
    shape: ShapeOptions,
    apex: ApexOptions,
    loss: LossOptions,
    leg: LegOptions,
) -> dict:
    """The design sheet of one robot sized as the design sizes it (its swing torque with the
    given leg)."""
    from quadbound.design.checks import MachineChecks
    from quadbound.design.point import design_point
    from quadbound.drive import DriveLimits

    losses = loss.losses()
    if catalogue_drive(motor, gearhead, {}):
        from quadbound.drive.pairs import pair

        drive: Any = pair(motor, gearhead)
        limits = DriveLimits.CATALOGUE
    else:
        drive, limits = defaults.TABLE4_DRIVE, DriveLimits.FACTORS
    checks = MachineChecks(**leg.check_fields())
    _, _, sheet = design_point(
        shape.shape(), apex.targets(), losses, mass, drive, limits=limits, checks=checks
    )
    d = sheet.to_dict()
    d["inputs"] = losses.to_dict()
    return d


def _hip_names(result: VerifyResult) -> tuple:
    return ("bl", "br", "fl", "fr") if result.robot_model == "3d" else ("back", "front")


def verify(
    *,
    folder: Annotated[Path, typer.Argument(help="a design folder (design.json, robot.xml)")],
    strides: Annotated[
        int, typer.Option(help="strides to run", rich_help_panel=RUN)
    ] = defaults.VERIFY_STRIDES,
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
        str | None,
        typer.Option(
            help="stride law: machine (the default: the whole-state LQR on the machine "
            "model's orbit at the design's leg mass), calibrated (LQR on MuJoCo's own stride "
            "map) or template (quadbound.control's LQR on the template's map)",
            rich_help_panel=CONTROLLERS,
        ),
    ] = None,
    swing: Annotated[
        str,
        typer.Option(
            help="flight servo: profile (the design's minimum-jerk swing) or hold "
            "(the leg's absolute touchdown angle held through the flight)",
            rich_help_panel=CONTROLLERS,
        ),
    ] = "profile",
    model: Annotated[
        str,
        typer.Option(
            help="planar (robot.xml, two virtual legs) or 3d (robot3d.xml, four legs, roll and "
            "yaw free, the planar robot's calibrated law per pair of legs: verify3d.json)",
            rich_help_panel=RUN,
        ),
    ] = "planar",
    basin: Annotated[
        bool,
        typer.Option(
            "--basin/--no-basin",
            help="3d: the run again from rolled, turning and pushed starts (the basin table)",
            rich_help_panel=RUN,
        ),
    ] = False,
    abduction: Annotated[
        bool,
        typer.Option(
            "--abduction/--no-abduction",
            help="3d: an abduction drive per leg (robot3d_abduction.xml) and the roll law on it",
            rich_help_panel=RUN,
        ),
    ] = False,
):
    """Run the designed robot in MuJoCo for N strides from its gait's apex.

    The hip servo acts in flight, the stride law at each apex. Exit 0: all strides within the
    drive's limits (and, 3-D, |roll| and the yaw drift within 5 deg); 1: it fell or broke a
    limit (the reason is printed); 2: bad input.
    """
    from quadbound.machine.run import FlightServo
    from quadbound.machine.verdict import band_words
    from quadbound.machine.verify import VerifyLaw
    from quadbound.machine.verify import verify as run

    law_kind = None if law is None else check_member("--law", law, VerifyLaw)
    flight_servo = check_member("--swing", swing, FlightServo)
    if strides <= 0:
        raise ParameterError(f"--strides {strides} is invalid: it must be > 0")
    if timestep is not None and not (math.isfinite(timestep) and timestep > 0):
        raise ParameterError(f"--timestep {timestep} is invalid: it must be > 0")
    from quadbound.jit import warm_exact_kernels
    from quadbound.machine.verify import RESULTS
    from quadbound.robot.dynamics import warm_machine_model

    # on a cold cache the machine model's kernels and the multipliers' compile in children
    # while this process compiles the template's (each awaited before its first use)
    warm_machine_model()
    warm_exact_kernels()
    result = run(
        folder,
        strides,
        timestep=timestep,
        figures=figures,
        law_kind=law_kind,
        swing=flight_servo,
        model=model,
        basin=basin,
        abduction=abduction,
    )
    report = Path(folder) / RESULTS.get(model, "verify.json")
    if as_json:
        typer.echo(report.read_text())
    else:
        lim = result.limits
        typer.echo(
            f"{result.strides_completed} of {strides} strides in MuJoCo "
            f"(dt {result.timestep:.3g} s, {result.steps_per_second:.3g} steps/s, "
            f"{result.controller})"
        )
        if result.first_stride_error is not None:
            typer.echo(
                f"  passive first stride error {result.passive_first_stride_error:.3g}"
                f", first stride error {result.first_stride_error:.3g}"
            )
        hip = result.hip
        el, mot = result.electrical, result.electrical["motor"]
        run_el, mod_el = el["mujoco"], el["model"] or {}
        typer.echo(
            f"  hip torque (commanded) peak {result.hip_torque_peak:.4g} / "
            f"{lim['torque_peak']:.4g} N m, rms {result.hip_torque_rms:.4g} / "
            f"{lim['torque_continuous']:.4g} N m; hip speed peak "
            f"{result.hip_speed_peak:.4g} / {lim['speed_peak']:.4g} rad/s, rms "
            f"{result.hip_speed_rms:.4g} / {lim['speed_continuous']:.4g} rad/s"
        )
        typer.echo(
            "  at a drive limit: "
            + ", ".join(
                f"{name} hip {f:.2%}"
                for name, f in zip(_hip_names(result), hip["saturated_fraction"], strict=True)
            )
            + " of the steps"
        )
        gait = result.gait
        typer.echo(
            "  settled apex (last {n} strides) vs the design: ".format(n=gait["strides"])
            + ", ".join(
                f"{k.replace('_', ' ')} {gait['settled'].get(k, math.nan):.4g} / {v:.4g}"
                for k, v in gait["targets"].items()
            )
        )
        typer.echo(
            f"  electrical, MuJoCo / model: current rms {run_el['current_rms']:.3g} / "
            f"{mod_el.get('current_rms', math.nan):.3g} A, peak "
            f"{run_el['current_peak']:.3g} / {mod_el.get('current_peak', math.nan):.3g} A;"
            f" voltage needed {run_el['voltage_needed']:.3g} / "
            f"{mod_el.get('voltage_needed', math.nan):.3g} V (nominal {mot['voltage']:.3g}"
            f" V); power {run_el['electrical_power']:.3g} / "
            f"{mod_el.get('electrical_power', math.nan):.3g} W; "
            f"{run_el['run_time_100wh']:.3g} / {mod_el.get('run_time_100wh', math.nan):.3g}"
            " min per 100 Wh"
        )
        errors = result.apex_error_per_stride
        typer.echo(
            f"  apex error to the law's fixed point: stride 10 "
            f"{errors[9] if len(errors) > 9 else float('nan'):.3g}, last "
            f"{errors[-1] if errors else float('nan'):.3g}; " + band_words(result.apex_error_band)
        )
        for note in result.notes:
            typer.echo(f"  note: {note}")
        if model == "3d":
            lat = result.lateral
            typer.echo(
                f"  3-D: |roll| max {lat['roll_max_deg']:.3g} deg, yaw drift "
                f"{lat['yaw_drift_deg']:.3g} deg, lateral drift "
                f"{lat['lateral_drift_m']:.3g} m (limit {lat['lateral_limit_deg']:g}"
                " deg)"
            )
            for b in result.three_d.get("basin") or []:
                typer.echo(
                    f"  basin, {b['start']}: {b['strides']} strides"
                    f"{' (fell)' if b['fell'] else ''}, |roll| max "
                    f"{b['roll_max_deg']:.3g} deg, yaw drift {b['yaw_drift_deg']:.3g} deg, "
                    f"lateral drift {b['lateral_drift_m']:.3g} m, hip torque peak "
                    f"{b['hip_torque_applied_peak']:.3g} N m applied "
                    f"({b['hip_torque_peak']:.3g} commanded)"
                )
        typer.echo(f"  report: {report}")
    from quadbound.machine.verdict import summary_line

    line = summary_line(result.to_dict())
    if not result.passed:
        typer.echo(line, err=True)
        raise typer.Exit(1)
    if not as_json:  # the JSON alone on stdout
        typer.echo(line)
