"""``quadbound size``: a robot sized for a target mass and one drive (paper eqs. 48-55).

Exit codes: 0 a feasible design, 1 no gait or no feasible design (the binding limit is
printed), 2 for bad input.
"""

from __future__ import annotations

import json
from typing import Annotated, Any

import typer
from rich.table import Table

from .. import defaults
from ..errors import ParameterError
from ..serialize import json_safe
from .format import console as format_console
from .format import fmt
from .options import (
    DRIVE,
    ApexOptions,
    Factors,
    GearheadId,
    Json,
    LossOptions,
    MotorId,
    ShapeOptions,
    TargetMass,
    grouped,
    option,
)

MotorMass = Annotated[float | None, option("motor mass m_m, kg (default: Table 4's)", DRIVE)]
MotorSize = Annotated[
    float | None, option("motor characteristic length s_m, m (default: Table 4's)", DRIVE)
]
Reduction = Annotated[float | None, option("gearhead reduction g_p (default: Table 4's)", DRIVE)]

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


def catalogue_drive(motor: str | None, gearhead: str | None, values: dict) -> bool:
    """Whether the drive is a catalogue pair (--motor and --gearhead) rather than ``values``
    (option: value or None); a half-given pair or a mix of the two is refused."""
    by_id = motor is not None or gearhead is not None
    by_value = [n for n, v in values.items() if v is not None]
    if by_id and by_value:
        raise ParameterError(f"--motor/--gearhead cannot be mixed with {', '.join(by_value)}")
    if by_id and (motor is None or gearhead is None):
        raise ParameterError("a catalogue drive needs both --motor and --gearhead")
    return by_id


def paper_drive(motor_mass, motor_size, reduction) -> tuple[float, float, float]:
    """The given drive values, Table 4's where one is not given."""
    given = (motor_mass, motor_size, reduction)
    mass, size, ratio = (
        d if v is None else v for v, d in zip(given, defaults.TABLE4_DRIVE, strict=True)
    )
    return mass, size, ratio


@grouped(shape=ShapeOptions, apex=ApexOptions, loss=LossOptions)
def size(
    *,
    mass: TargetMass = defaults.TARGET_MASS,
    motor_mass: MotorMass = None,
    motor_size: MotorSize = None,
    reduction: Reduction = None,
    motor: MotorId = None,
    gearhead: GearheadId = None,
    factors: Factors = defaults.FACTORS,
    shape: ShapeOptions,
    apex: ApexOptions,
    loss: LossOptions,
    as_json: Json = False,
):
    """Size a robot for a target mass and one motor/gearhead (paper eqs. 48-55).

    The gait's hip demand (constant hip torque and peak hip speed, from the passive gait and its
    losses) sets the drive's load; the sizing gives the mass and length ratios, the robot (l0,
    per-leg k, hip-to-hip body length, J), the payload and which limit binds. Give the drive as
    --motor-mass --motor-size --reduction (Table 4's where one is not given), or as --motor ID
    --gearhead ID from the catalogue.
    """
    import quadbound
    from quadbound import drive

    values = {"--motor-mass": motor_mass, "--motor-size": motor_size, "--reduction": reduction}
    by_id = catalogue_drive(motor, gearhead, values)
    fp = quadbound.find_gait(shape.shape(), apex.apex_height, apex.froude, apex.pitch_rate)
    if not fp.ok:
        typer.echo(f"no gait found ({fp.status}): {fp.message}", err=True)
        raise typer.Exit(1)
    demand = quadbound.energetics(fp, loss.losses())
    common: dict[str, Any] = dict(
        hip_torque=demand.hip_torque,
        hip_speed=demand.hip_speed_max,
        r=shape.r,
        p=shape.p,
        j=shape.j,
        factors=factors,
    )
    if by_id:
        sizing = drive.size_drive(mass, motor, gearhead, **common)
    else:
        sizing = drive.size(mass, *paper_drive(motor_mass, motor_size, reduction), **common)
    record = json_safe(sizing.to_dict())
    record.update(gait=fp.gait, phases=fp.phases, cost_of_locomotion=demand.cost_of_locomotion)
    if as_json:
        typer.echo(json.dumps(record, indent=2, default=str))
    else:
        format_console().print(_table(record, mass, factors))
    if not record.get("feasible", True):
        typer.echo(f"no feasible design: the {record.get('binding_limit')} limit fails", err=True)
        raise typer.Exit(1)


def _table(record: dict, mass: float, factors: str) -> Table:
    table = Table(title=f"robot sized for {mass:g} kg ({factors} factors)", show_header=False)
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_column("unit")
    for key, label, unit in SIZE_ROWS:
        value = record.get(key)
        table.add_row(label, fmt(value) if isinstance(value, float) else str(value), unit)
    return table
