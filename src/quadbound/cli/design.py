"""``quadbound design``: the optimal robot for a target mass, its design sheet and report."""

from __future__ import annotations

import time
from contextlib import ExitStack
from functools import partial
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer
from rich.console import Console
from rich.table import Table

from .. import defaults
from ..design.progress import Heartbeat
from ..design.progress import wanted as wanted_lines
from ..errors import ParameterError, check_member
from ..study import SweepProgress
from ..study.grid import parse_values
from .format import columns_table
from .format import console as format_console
from .options import (
    APEX,
    DRIVE,
    RUN,
    ApexHeight,
    BodyDensity,
    Factors,
    LegOptions,
    LossOptions,
    PitchRate,
    TargetMass,
    grouped,
    option,
)

GRID = "Shape grid (START:STOP:COUNT, a comma list, or one value)"
INDEX = "Performance index, eq. (56)"
MACHINE = "A buildable robot: geometry and torque over the stride"
MUJOCO = "MuJoCo in the loop"

# the sweep's --progress/--no-progress (cli.study.Progress), with what it does here
Progress = Annotated[
    bool | None,
    typer.Option(
        "--progress/--no-progress",
        help="progress on stderr: the sweep's bar on a terminal, else a line per stage "
        "every few seconds (default: on)",
        rich_help_panel=RUN,
    ),
]


Catalogue = Annotated[
    Path | None,
    option(
        "a motors or gearheads CSV (the other shipped), or a folder with motors.csv and/or "
        "gearheads.csv (default: the shipped catalogue)",
        DRIVE,
    ),
]
Limits = Annotated[
    str,
    option(
        "drive limits from each pair's catalogue ratings (efficiency, gearhead mass, speed and "
        "torque ratings) or from the scaling factors (the paper's method): catalogue | factors",
        DRIVE,
    ),
]
GridR = Annotated[str, option("relative leg stiffness", GRID, "--r")]
GridP = Annotated[str, option("half hip separation / l0", GRID, "--p")]
GridJ = Annotated[str, option("pitch inertia / (m d^2)", GRID, "--j")]
GridFroude = Annotated[
    str, option("apex speed, Froude number v / sqrt(g l0): one value or a grid as --r", APEX)
]
Cost = Annotated[
    str,
    option(
        "cost measure of the index: specific_resistance (energy per weight and distance) or "
        "paper (e* of eq. 40, speed in body lengths, which favours short bodies)",
        INDEX,
    ),
]
ToeClearance = Annotated[
    float,
    option(
        "least front-to-back toe distance over the stride, in leg lengths (negative: no check)",
        MACHINE,
    ),
]
BodyClearance = Annotated[
    float, option("least hip height over the stride, in leg lengths", MACHINE)
]
HipRange = Annotated[
    float, option("largest hip angle |gamma - theta| over the stride, deg", MACHINE)
]
SafetyFactor = Annotated[float, option("on the hip torque, against the drive's ratings", MACHINE)]
Torque = Annotated[
    str,
    option(
        "torque demand: stride (RMS vs continuous, peak vs peak ratings) or mean (the paper's "
        "mean torque vs the continuous rating)",
        MACHINE,
    ),
]
AllowSensorless = Annotated[
    bool,
    option(
        "admit motors without position sensing (sensorless); by default they are left out, "
        "a hip servo needs the rotor's position",
        MACHINE,
    ),
]
ReportFolder = Annotated[
    Path | None,
    option(
        "report folder (index.html, design.json, figures); default out/design, and with --json "
        "no report unless --out is given",
        RUN,
    ),
]
WriteReport = Annotated[
    bool,
    option(
        "write the report folder (--no-report: write no file at all)", RUN, "--report/--no-report"
    ),
]
DesignJson = Annotated[
    bool,
    option(
        "print design.json to stdout (no report is written unless --out is given)", RUN, "--json"
    ),
]


def grid_text(first: float, last: float, count: int) -> str:
    """A grid option's text of (first, last, count): "10:30:21"."""
    return f"{first:g}:{last:g}:{count}"


# the design's default grid (quadbound.defaults) as the options write it
GRID_R, GRID_P, GRID_J = (
    grid_text(*defaults.GRID_R),
    grid_text(*defaults.GRID_P),
    f"{defaults.GRID_J:g}",
)


def _grid(r: str, p: str, j: str, froude: str) -> tuple[dict[str, np.ndarray], dict]:
    """Varied values (more than one) into the grid, single values into the fixed targets."""
    grid, single = {}, {}
    for name, spec in (("r", r), ("p", p), ("j", j), ("froude", froude)):
        values = parse_values(name, spec)
        if len(values) > 1:
            grid[name] = values
        else:
            single[name] = float(values[0])
    for name in ("r", "p"):
        if name in single:
            grid[name] = np.array([single.pop(name)])
    return grid, single


def _print_cost_optima(console, result) -> None:
    """The optimum under each cost measure, side by side."""
    for measure, row in result.cost_optima.items():
        chosen = " (used)" if measure == result.inputs.cost else ""
        console.print(
            f"  {measure.replace('_', ' ')} optimum{chosen}: r {row['r']:g}, p {row['p']:g}, "
            f"payload {row['payload']:.4g} kg, e* {row['cost_of_locomotion']:.4g}, "
            f"specific resistance {row['specific_resistance']:.4g}, P.I. "
            f"{row['performance_index']:.4g}"
        )


def _sheet_table(sheet, title: str = "Design sheet (Table 4 form)") -> Table:
    table = Table(title=title, title_justify="left")
    for col in ("Parameter", "Symbol", "Value", "Units"):
        table.add_column(col, justify="right" if col == "Value" else "left")
    for row in sheet.rows():
        table.add_row(*row)
    return table


@grouped(loss=LossOptions, leg=LegOptions)
def design(
    *,
    mass: TargetMass = defaults.TARGET_MASS,
    catalogue: Catalogue = None,
    factors: Factors = defaults.FACTORS,
    limits: Limits = defaults.LIMITS,
    rho: BodyDensity = defaults.BODY_DENSITY,
    r: GridR = GRID_R,
    p: GridP = GRID_P,
    j: GridJ = GRID_J,
    apex_height: ApexHeight = defaults.APEX_HEIGHT,
    froude: GridFroude = f"{defaults.FROUDE:g}",
    pitch_rate: PitchRate = defaults.PITCH_RATE,
    loss: LossOptions,
    w_e: Annotated[float, option("weight of the cost term", INDEX)] = defaults.WEIGHTS[0],
    w_p: Annotated[float, option("weight of the payload term", INDEX)] = defaults.WEIGHTS[1],
    cost: Cost = defaults.COST,
    toe_clearance: ToeClearance = defaults.TOE_CLEARANCE,
    body_clearance: BodyClearance = defaults.BODY_CLEARANCE,
    hip_range: HipRange = defaults.HIP_RANGE,
    leg: LegOptions,
    safety_factor: SafetyFactor = defaults.SAFETY_FACTOR,
    torque: Torque = defaults.TORQUE,
    allow_sensorless: AllowSensorless = False,
    out: ReportFolder = None,
    report: WriteReport = True,
    animate: Annotated[
        bool, option("the gait's GIF in the report", RUN, "--animate/--no-animate")
    ] = True,
    workers: Annotated[int, option("local worker processes for the gait sweep", RUN)] = 1,
    candidates: Annotated[
        int,
        option(
            "evaluate the best N shapes on the machine model (their drives sized again on its "
            "orbit's demand), then run the best N designs in MuJoCo (verify, 30 strides) and "
            "keep the best that passes; 0: neither (the template's sheet)",
            MUJOCO,
        ),
    ] = defaults.CANDIDATES,
    scheduler: Annotated[
        str | None,
        option(
            "run the MuJoCo checks on a Dask scheduler, tcp://HOST:PORT (default: local processes)",
            MUJOCO,
        ),
    ] = None,
    as_json: DesignJson = False,
    progress: Progress = None,
):
    """Design the robot for a target mass: the best shape, the motor and gearhead to buy.

    Over a grid of shapes (r, p; j and the Froude number may be varied too) and every compatible
    catalogue motor/gearhead pair: the passive gait and its cost of locomotion, the sizing and
    payload (eqs. 48-55), the performance index of eq. (56) and its optimum, the Pareto front of
    payload against cost, and the optimum's sensitivity to the weights and the body density.
    Writes a report folder (index.html, design.json, PNG and GIF files). Exit 1 when the
    target mass is not reached (the thermal limit of eq. 52 made the robot lighter, or the speed
    limit of eq. 51 heavier): the sheet is then the closest reachable design, labelled so.
    """
    from quadbound.design.checks import CostMeasure, MachineChecks, TorqueDemand
    from quadbound.design.honest import honest_fields, ratings_message
    from quadbound.drive import DriveLimits
    from quadbound.gait import GaitTargets

    t0 = time.perf_counter()
    console = format_console(soft_wrap=True)  # piped: the sheet's cells whole
    err = Console(stderr=True, soft_wrap=True)
    drive_limits = check_member("limits", limits, DriveLimits)
    cost_measure = check_member("cost", cost, CostMeasure)
    grid, single = _grid(r, p, j, froude)
    gait = GaitTargets(apex_height, single.get("froude", defaults.FROUDE), pitch_rate)
    losses = loss.losses()
    leg_model: dict[str, Any] = leg.check_fields()
    checks = MachineChecks(
        toe_clearance,
        body_clearance,
        hip_range,
        safety_factor=safety_factor,
        torque=check_member("torque", torque, TorqueDemand),
        allow_sensorless=allow_sensorless,
        **leg_model,
    )
    # --json prints and writes nothing unless --out is explicit; --no-report writes nothing
    write = report and (out is not None or not as_json)
    out = Path("out/design") if out is None else out
    dims = " x ".join(f"{k} {len(v)}" for k, v in grid.items())
    err.print(f"designing a {mass:g} kg robot: gaits over {dims}, then the drives")
    if isinstance(candidates, bool) or candidates < 0:
        raise ParameterError(f"candidates = {candidates!r} is invalid: it must be >= 0")
    screen = None
    if candidates > 0 and checks.leg_mass_fraction == 0:
        err.print(
            "note: no machine model and no MuJoCo check: massless legs (the paper's "
            "template) have no multibody model; give --leg-mass for one"
        )
    elif candidates > 0:
        from quadbound.machine.loop import mujoco_screen

        screen = mujoco_screen(
            folder=(out / "candidates") if write else None, scheduler=scheduler, progress=err.print
        )
    with ExitStack() as stack:
        beat = stack.enter_context(Heartbeat()) if wanted_lines(progress) else None
        result = _run_design(
            beat,
            mass,
            gait=gait,
            losses=losses,
            catalogue=catalogue,
            weights=(w_e, w_p),
            grid=grid,
            j=single.get("j", 1.0),
            factors=factors,
            limits=drive_limits,
            rho=rho,
            workers=workers,
            progress=progress,
            cost=cost_measure,
            checks=checks,
            screen=screen,
            candidates=max(candidates, 1),
            log=err.print if beat is None else beat.note,
        )
        if beat is not None:
            beat.idle()
        err.print(
            f"design found in {result.timings['total']:.1f} s; "
            f"{result.counts['feasible']} of {sum(result.counts.values())} shape x pair "
            "evaluations feasible"
        )
        honest = honest_fields(result)
        if write:
            from quadbound.machine.mjcf import FILES, write_mjcf  # for `quadbound verify`
            from quadbound.machine.urdf import write_urdf
            from quadbound.report.design_report import write_report

            if beat is not None:
                beat.stage(f"writing the report to {out}/")
            else:
                err.print(f"writing the report to {out}/ ...")
            write_report(result, out, animate=animate, progress=beat or progress)
            if result.robot is not None and result.robot.leg.mass > 0:  # design.json's robot
                for model in ("planar", "3d"):  # robot.xml; robot3d.xml, the four-legged robot
                    write_mjcf(result.robot, out / FILES[model], model=model)
                write_urdf(result.robot, out / "robot.urdf")
            else:
                err.print(
                    "note: no robot.xml: the legs are massless (the paper's template); "
                    "give --leg-mass for a MuJoCo model"
                )
    warning = ratings_message(honest["catalogue_ratings"])
    reached = honest["target_reached"]
    if as_json:
        typer.echo(result.to_json(**honest))
        if write:
            err.print(f"report: {out / 'index.html'}")
        if warning:
            err.print(warning, markup=False, highlight=False)
    else:
        title = "Design sheet (Table 4 form)"
        if not reached:
            title += (
                f": reachable design, not the target: {result.optimum.robot_mass:.4g} kg of the "
                f"{mass:g} kg asked (the best by the P.I.)"
            )
        console.print(_sheet_table(result.optimum, title))
        for reason, count in result.infeasible.items():
            if count:
                console.print(f"  infeasible: {count} evaluations: {reason}")
        o = result.optimum
        console.print(f"  order: motor {o.motor}; gearhead {o.gearhead}")
        _print_cost_optima(console, result)
        for name, (low, high) in result.outside_paper_range.items():
            console.print(
                f"  note: the grid's {name} reaches outside the paper's range "
                f"{low:g}-{high:g} (eq. 33), which the paper did not study"
            )
        for dim, value in result.grid_edges.items():
            console.print(
                f"  note: the optimum lies on the grid's edge {dim} = {value:g}; "
                "a wider grid may hold a better design"
            )
        if warning:
            console.print(warning, markup=False, highlight=False)
        if result.screening:
            _print_screening(console, result)
        where = f"report: {out / 'index.html'}" if write else "no files written (--no-report)"
        console.print(f"{where}  ({time.perf_counter() - t0:.1f} s)")
    if not reached:
        err.print(f"error: {honest['reason']}", markup=False, highlight=False)
        raise typer.Exit(1)
    if result.verified is False:
        why = "; ".join(f"{c.rank}: {'; '.join(r.reasons)}" for c, r in result.screening)
        err.print(
            f"error: none of the {len(result.screening)} best designs passes in MuJoCo ({why})",
            markup=False,
            highlight=False,
        )
        raise typer.Exit(1)


def _mujoco_table(result) -> Table | None:
    """The design's run in MuJoCo beside the sheet's prediction, per physical hip."""
    passed = [(c, r) for c, r in result.screening if r.passed]
    if not passed:
        return None
    c, r = passed[0]
    s, margins = c.sheet, r.record.get("margins") or {}
    model = {
        "torque_rms": s.hip_torque_rms,
        "torque_peak": s.hip_torque_peak,
        "speed_rms": s.hip_speed_rms,
        "speed_peak": s.hip_speed,
    }
    names = {
        "torque_rms": "Hip torque RMS",
        "torque_peak": "Hip torque peak",
        "speed_rms": "Hip speed RMS",
        "speed_peak": "Hip speed peak",
    }
    orbit = r.record.get("machine_demand") or {}
    table = columns_table(
        f"In MuJoCo (candidate {c.rank}, 30 strides): measured, the machine "
        "model's orbit, the sheet's prediction, the rating",
        ("Quantity", "MuJoCo", "Orbit", "Sheet", "Rating", "Margin", "Units"),
        left=("Quantity", "Units"),
    )
    for key, name in names.items():
        m = margins.get(key)
        if m:
            o = f"{orbit[key]:.4g}" if key in orbit else "-"
            table.add_row(
                name,
                f"{m['value']:.4g}",
                o,
                f"{model[key]:.4g}",
                f"{m['limit']:.4g}",
                f"{100 * m['margin']:.0f} %",
                m["unit"],
            )
    return table


def _print_screening(console, result) -> None:
    """The candidates of the MuJoCo check, one line each, and the design's run."""
    table = _mujoco_table(result)
    if table is not None:
        console.print(table)
    for c, r in result.screening:
        s = c.sheet
        what = r.summary if r.passed or not r.run else "failed: " + "; ".join(r.reasons)
        console.print(
            f"  MuJoCo candidate {c.rank}: r {s.r:g}, p {s.p:g}, {s.motor} + "
            f"{s.gearhead}, P.I. {c.performance_index:.4g}: {what}",
            markup=False,
            highlight=False,
        )


def _run_design(beat, mass, *, progress, **kwargs):
    """:func:`design`, with heartbeat lines on stderr when ``beat`` is given: the kernels
    (compiled on a first run), the gaits x/N, then the drives."""
    from quadbound.design.search import design as run

    if beat is None:
        return run(mass, progress=progress, **kwargs)
    # the sweep's preflight loads them before its first line ("solving gaits 0/N")
    beat.stage("loading the gait and energetics kernels, compiled on a first run (about a minute)")

    return run(mass, progress=partial(_sweep_stage, beat), **kwargs)


def _sweep_stage(beat, at: SweepProgress) -> None:
    """The heartbeat's stage for the sweep at ``at``: the gaits solved; once all are, the drives."""
    failed = "" if at.failed is None else f" ({at.failed} without a gait)"
    beat.stage(f"solving gaits {at.done}/{at.total}{failed}")
    if at.done == at.total:
        beat.stage(
            "sizing the catalogue drives at every shape, every shape on the machine model, "
            "the optimum, sensitivities"
        )
