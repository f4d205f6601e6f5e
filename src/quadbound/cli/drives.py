"""``quadbound drives ...``: list the catalogues, fit the scaling laws, draw the drive figures.

Exit codes: 0 done, 1 no gait to draw (fig12), 2 for bad input (one ``error: ...`` line).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
import typer
from rich.console import Console
from rich.table import Table

from .. import defaults
from ..drive.catalogue import load_actuators, load_bodies, load_gearheads, load_motors
from ..drive.limits import DriveLimits
from ..errors import ParameterError, check_member, check_positive
from .format import add, columns_table
from .format import console as format_console
from .options import (
    APEX,
    ApexHeight,
    BodyDensity,
    Factors,
    J,
    LossOptions,
    P,
    PitchRate,
    R,
    grouped,
)
from .options import DRIVE as MASS_AND_DRIVE


def console() -> Console:
    """A console made per call, so that the terminal width (COLUMNS) is read when printing."""
    return format_console()


KINDS = ("motors", "gearheads", "actuators", "bodies")
MotorsOption = Annotated[Path | None, typer.Option("--motors", help="your motor catalogue (CSV)")]
GearheadsOption = Annotated[
    Path | None, typer.Option("--gearheads", help="your gearhead catalogue (CSV)")
]


def _catalogues(motors: Path | None, gearheads: Path | None) -> dict:
    return dict(
        motors=load_motors(motors),
        gearheads=load_gearheads(gearheads),
        actuators=load_actuators(),
        bodies=load_bodies(),
    )


def _range(values: np.ndarray, scale: float = 1.0, fmt: str = ".3g") -> str:
    v = values[np.isfinite(values)] * scale
    return "-" if v.size == 0 else f"{v.min():{fmt}} - {v.max():{fmt}}"


def _summary(cats: dict, kinds) -> Table:
    table = Table(title="drive catalogues (quadbound/drive/data, see PROVENANCE.md)")
    for c in ("catalogue", "manufacturer", "rows", "series", "mass (g)", "size s_m (mm)"):
        table.add_column(c, justify="right" if c in ("rows", "series") else "left")
    for kind in kinds:
        cat = cats[kind]
        groups = cat.manufacturer if hasattr(cat, "manufacturer") else cat.group
        for name in np.unique(groups):
            sub = cat.take(groups == name)
            series = len(np.unique(sub.series)) if hasattr(sub, "series") else len(sub)
            size = _range(sub.size_m, 1e3) if hasattr(sub, "size_m") else "-"
            table.add_row(
                kind, name or "?", str(len(sub)), str(series), _range(sub.mass_kg, 1e3), size
            )
    return table


def _series_table(kind: str, cat) -> Table:
    table = Table(title=f"{kind}: per series")
    for c in ("manufacturer", "series", "rows", "mass (g)", "size s_m (mm)"):
        table.add_column(c)
    keys = sorted(set(zip(cat.manufacturer, cat.series, strict=True)))
    for maker, series in keys:
        sub = cat.take((cat.manufacturer == maker) & (cat.series == series))
        table.add_row(
            maker, series, str(len(sub)), _range(sub.mass_kg, 1e3), _range(sub.size_m, 1e3)
        )
    return table


MOTOR_COLUMNS = (
    ("id", "id", 1, "s"),
    ("series", "series", 1, "s"),
    ("mass_kg", "mass g", 1e3, ".4g"),
    ("size_m", "s_m mm", 1e3, ".4g"),
    ("size_source", "s_m from", 1, "s"),
    ("stall_torque_Nm", "stall mNm", 1e3, ".4g"),
    ("max_cont_torque_Nm", "cont mNm", 1e3, ".4g"),
    ("no_load_speed_rad_s", "no-load rpm", 30 / np.pi, ".5g"),
)
GEAR_COLUMNS = (
    ("id", "id", 1, "s"),
    ("series", "series", 1, "s"),
    ("version", "version", 1, "s"),
    ("reduction", "ratio", 1, ".4g"),
    ("stages", "N", 1, "d"),
    ("efficiency", "eff %", 100, ".3g"),
    ("mass_kg", "mass g", 1e3, ".4g"),
    ("max_cont_torque_Nm", "cont Nm", 1, ".3g"),
    ("max_input_speed_rad_s", "max in rpm", 30 / np.pi, ".5g"),
)


def _rows_table(title: str, cat, columns, limit: int) -> Table:
    table = Table(
        title=f"{title} ({len(cat)} rows{', first ' + str(limit) if len(cat) > limit else ''})"
    )
    for _, head, _, _ in columns:
        table.add_column(head)
    for i in range(min(len(cat), limit)):
        cells = []
        for name, _, scale, fmt in columns:
            v = getattr(cat, name)[i]
            if fmt == "s":
                cells.append(str(v))
            elif fmt == "d":
                cells.append(str(int(v)))
            else:
                cells.append("-" if not np.isfinite(v) else format(v * scale, fmt))
        table.add_row(*cells)
    return table


def _match(cat, text: str) -> np.ndarray:
    t = text.lower()
    mask = np.zeros(len(cat), dtype=bool)
    for name in ("manufacturer", "series", "gear_type", "id"):
        if hasattr(cat, name):
            col = np.char.lower(getattr(cat, name).astype(str))
            mask |= (col == t) | np.char.startswith(col, t)
    return mask


def list_(
    *,
    family: Annotated[
        str | None,
        typer.Option(
            "--family",
            "-f",
            help="a catalogue (motors, gearheads, actuators, bodies) or a manufacturer, series or "
            "gear type prefix: maxon, faulhaber, tmotor, 'EC-max 30', GPX, 'GP 32'",
        ),
    ] = None,
    motors: MotorsOption = None,
    gearheads: GearheadsOption = None,
    limit: Annotated[int, typer.Option("--limit", min=1, help="rows to show")] = 40,
) -> None:
    """Show what the catalogues hold (summary, per series, or matching rows)."""
    cats = _catalogues(motors, gearheads)
    if family is None:
        console().print(_summary(cats, KINDS))
        return
    if family.lower() in KINDS:
        kind = family.lower()
        if kind in ("motors", "gearheads"):
            console().print(_series_table(kind, cats[kind]))
        else:
            console().print(_summary(cats, [kind]))
        return
    shown = 0
    for kind, columns in (("motors", MOTOR_COLUMNS), ("gearheads", GEAR_COLUMNS)):
        sub = cats[kind].take(_match(cats[kind], family))
        if len(sub):
            console().print(_rows_table(f"{kind} matching {family!r}", sub, columns, limit))
            shown += 1
    if not shown:
        makers = sorted(set(cats["motors"].manufacturer) | set(cats["gearheads"].manufacturer))
        raise ParameterError(
            f"--family {family!r} matches no catalogue, manufacturer, series or gear type "
            f"(catalogues: {', '.join(KINDS)}; manufacturers: {', '.join(makers)})"
        )


def _out_dir(out: Path) -> Path:
    if out.exists() and not out.is_dir():
        raise ParameterError(f"--out {str(out)!r} exists and is not a directory")
    out.mkdir(parents=True, exist_ok=True)
    return out


def fit(
    *,
    out: Annotated[
        Path | None, typer.Option("--out", help="draw Figs. 10, 11, 13, 14 here")
    ] = None,
    motors: MotorsOption = None,
    gearheads: GearheadsOption = None,
) -> None:
    """Fit the scaling laws (log-space least squares) and print them beside the paper's."""
    from quadbound.drive.scaling import fit_report, shipped_fit_report

    out = None if out is None else _out_dir(out)  # refuse a bad --out before any work
    if motors is None and gearheads is None:
        report = shipped_fit_report()
    else:
        report = fit_report(load_motors(motors) if motors else None, load_gearheads(gearheads))
    table = columns_table(
        "scaling factors: refit vs paper (Table 3, eq. 54, Fig. 13)",
        ("factor", "law", "refit", "95% CI", "paper", "refit/paper", "R² log", "n", "scatter ×/÷"),
        left=("factor", "law"),
    )
    for f in report.fits:
        table.add_row(
            f.name,
            f.law,
            f"{f.factor:.4g}",
            f"{f.ci95_low:.4g} - {f.ci95_high:.4g}",
            f"{f.paper:.4g}",
            f"{f.ratio_to_paper:.3g}",
            f"{f.r2_log:.3f}",
            str(f.n),
            f"{f.scatter:.3g}",
        )
    console().print(table)
    if out is not None:
        from quadbound.drive import figures

        drawn = dict(
            fig10_stall_torque=figures.fig10_stall_torque(
                load_motors(motors) if motors else None, report
            ),
            fig11_gearhead_speed=figures.fig11_gearhead_speed(
                load_gearheads(gearheads) if gearheads else None, report
            ),
            fig13_body_density=figures.fig13_body_density(None, report),
            fig14_gear_mass=figures.fig14_gear_mass(None, report),
        )
        for name, fig in drawn.items():
            fig.savefig(out / f"{name}.png", dpi=120)
            console().print(f"wrote {out / (name + '.png')}")


def maps(
    *,
    hip_torque: Annotated[float, typer.Option("--hip-torque", help="tau* per physical hip")],
    hip_speed: Annotated[float, typer.Option("--hip-speed", help="omega* per physical hip")],
    out: Annotated[Path, typer.Option("--out", help="folder for fig15/fig16 PNGs")],
    target_mass: Annotated[
        float, typer.Option(help="target robot mass, kg", rich_help_panel=MASS_AND_DRIVE)
    ] = defaults.TARGET_MASS,
    factors: Factors = defaults.FACTORS,
    limits: Annotated[
        str,
        typer.Option(
            help="drive limits: factors (the scaling laws) or catalogue (pairs)",
            rich_help_panel=MASS_AND_DRIVE,
        ),
    ] = DriveLimits.FACTORS.value,
    rho: BodyDensity = defaults.BODY_DENSITY,
) -> None:
    """Draw Figs. 15 and 16 (max mass ratio, payload) for a hip demand."""
    from quadbound.drive import figures

    check_positive("--hip-torque", hip_torque, allow_zero=True)
    check_positive("--hip-speed", hip_speed, allow_zero=True)
    check_positive("--target-mass", target_mass)
    out = _out_dir(out)
    drive_limits = check_member("limits", limits, DriveLimits)
    kw = dict(target_mass=target_mass, factors=factors, limits=drive_limits, rho=rho)
    for name, func in (
        ("fig15_mass_ratio", figures.fig15_mass_ratio),
        ("fig16_payload", figures.fig16_payload),
    ):
        func(hip_torque, hip_speed, **kw).savefig(out / f"{name}.png", dpi=120)
        console().print(f"wrote {out / (name + '.png')}")


def check_table4() -> None:
    """Re-derive the paper's Table 4 and flag the inconsistent entries (docs/errata.md, E9-E12)."""
    from quadbound.drive.table4 import check_table4 as run

    check = run()
    table = Table(title=f"Table 4 check (limits binding: {check.binding_limit})")
    for c in ("entry", "printed", "computed", "verdict", "reason"):
        table.add_column(c)
    for e in check.entries:
        verdict = "[green]consistent[/]" if e.consistent else "[red]inconsistent[/]"
        table.add_row(e.parameter, f"{e.printed:.4g}", f"{e.computed:.4g}", verdict, e.reason)
    console().print(table)


def _numbers(option: str, text: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise ParameterError(
            f"{option} {text!r} is invalid: give numbers separated by commas"
        ) from None
    if not values or not all(np.isfinite(v) and v > 0 for v in values):
        raise ParameterError(f"{option} {text!r} is invalid: give numbers > 0, e.g. 5,10,20")
    return values


def _out_file(out: Path) -> Path:
    if out.is_dir():
        raise ParameterError(f"--out {str(out)!r} is a directory: give a file name (.png)")
    out.parent.mkdir(parents=True, exist_ok=True)
    return out


DRIVE = "Drive (eq. 46)"


def _opt(text: str, panel: str, *names: str):
    return typer.Option(*names, help=text, rich_help_panel=panel)


@grouped(loss=LossOptions)
def fig12(
    *,
    out: Annotated[Path, typer.Option("--out", help="PNG file to write")] = Path(
        "fig12_motor_load.png"
    ),
    r: R = defaults.TABLE4_SHAPE["r"],
    p: P = defaults.TABLE4_SHAPE["p"],
    j: J = defaults.TABLE4_SHAPE["j"],
    apex_height: ApexHeight = defaults.APEX_HEIGHT,
    pitch_rate: PitchRate = 0.0,
    froude_min: Annotated[float, _opt("lowest Froude number", APEX)] = 0.6,
    froude_max: Annotated[float, _opt("highest Froude number", APEX)] = 2.4,
    points: Annotated[int, _opt("Froude numbers, evenly spaced", APEX)] = 10,
    loss: LossOptions,
    lengths: Annotated[str, _opt("length ratios L, upper panel", DRIVE)] = "5,10,20,40",
    masses: Annotated[str, _opt("mass ratios M, lower panel", DRIVE)] = "25,50,100,200",
    mass_ratio: Annotated[float, _opt("M fixed in the upper panel", DRIVE)] = 50.0,
    length_ratio: Annotated[float, _opt("L fixed in the lower panel", DRIVE)] = 10.0,
    reduction: Annotated[float, _opt("gearhead reduction i_g", DRIVE)] = defaults.TABLE4_REDUCTION,
    efficiency: Annotated[
        float | None, _opt("gearhead efficiency n_g (default: exp(-C2 N))", DRIVE)
    ] = None,
    factors: Annotated[
        str, _opt("scaling factors: paper (Table 3) or refit", DRIVE)
    ] = defaults.FACTORS,
) -> None:
    """Draw Fig. 12: the universal motor curve and the load curves of a gait over Fr.

    The passive gait (a pronk at pitch rate 0) and its energetics give the hip demand at each
    Froude number; eq. (46) maps it to motor coordinates for each length ratio (upper panel) and
    mass ratio (lower panel). Exit 1 when no Froude number has a gait."""
    from quadbound.drive import figures
    from quadbound.drive.demand import gait_demand
    from quadbound.drive.scaling import get_factors
    from quadbound.drive.sizing import gearhead_efficiency
    from quadbound.model import Shape

    check_positive("--froude-min", froude_min)
    check_positive("--froude-max", froude_max)
    if froude_max < froude_min:
        raise ParameterError(f"--froude-max {froude_max:g} is below --froude-min {froude_min:g}")
    if points < 1:
        raise ParameterError(f"--points {points} is invalid: it must be >= 1")
    length_list, mass_list = _numbers("--lengths", lengths), _numbers("--masses", masses)
    check_positive("--mass-ratio", mass_ratio)
    check_positive("--length-ratio", length_ratio)
    get_factors(factors)  # refuse bad drive options before the gait work
    gearhead_efficiency(reduction, efficiency=efficiency, factors=factors)
    out = _out_file(out)
    shape = Shape(r=r, p=p, j=j)
    losses = loss.losses()
    froude = np.linspace(froude_min, froude_max, points)
    demand = gait_demand(shape, froude, apex_height, pitch_rate, losses)
    table = columns_table(
        f"hip demand per physical hip (r {r:g}, p {p:g}, j {j:g}, y* "
        f"{apex_height:g}, pitch rate {pitch_rate:g})",
        ("Fr", "gait", "tau*", "omega*", "status"),
        left=("gait", "status"),
    )
    for i, fr in enumerate(demand.froude):
        ok = demand.ok[i]
        table.add_row(
            f"{fr:.4g}",
            demand.gait[i] or "-",
            f"{demand.hip_torque[i]:.4g}" if ok else "-",
            f"{demand.hip_speed[i]:.4g}" if ok else "-",
            "ok" if ok else f"{demand.status[i]}: {demand.message[i]}",
        )
    console().print(table)
    if not demand.ok.any():
        typer.echo("no gait at any Froude number: nothing to draw", err=True)
        raise typer.Exit(1)
    fig = figures.fig12_motor_load(
        demand,
        length_list,
        mass_list,
        mass_ratio=mass_ratio,
        length_ratio=length_ratio,
        reduction=reduction,
        efficiency=efficiency,
        factors=factors,
    )
    fig.savefig(out, dpi=120)
    console().print(f"wrote {out}")


def drives_group() -> typer.Typer:
    """``quadbound drives``: list, fit, maps, check-table4, fig12."""
    group = typer.Typer(
        help="Electric drives: motor and gearhead catalogues, scaling-law fits, drive figures.",
        no_args_is_help=True,
        add_completion=False,
    )
    for name, func in (
        ("list", list_),
        ("fit", fit),
        ("maps", maps),
        ("check-table4", check_table4),
        ("fig12", fig12),
    ):
        add(group, name, func)
    return group
