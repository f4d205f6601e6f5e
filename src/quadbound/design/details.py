"""What the report and the explorer show of the optimum, computed once by the design: the SI
robot and a run of its gait, the eq. (46) load point, Fig. 12's demand over the Froude number,
the drive classes the maps draw, and the paper's Table 4 drive sized at the optimum's demand.

The report only draws these (it solves and sizes nothing itself).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ..gait.fixedpoint import FixedPoint
    from ..gait.stride import Trajectory
    from ..model import Robot

STRIDES = 3  # strides of the optimum's run (the report's animation and trajectory)
DEMAND_FROUDE = np.linspace(0.6, 2.4, 10)  # Fig. 12's Froude numbers (with the optimum's own)


@dataclass(frozen=True)
class LoadPoint:
    """The optimum's dimensionless hip demand and its eq. (46) terms."""

    hip_torque: float
    hip_speed: float
    torque_term: float
    speed_term: float

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class OptimumDetails:
    """The optimum as the report shows it (see the module's docstring)."""

    parameters: dict  # r, p, j, the targets and the gait's unknowns
    robot: Robot  # SI
    trajectory: Trajectory  # STRIDES strides of the passive gait
    load: LoadPoint
    factors: object  # the ScalingFactors the optimum's sizing used (sheet_factors)
    demand: object  # quadbound.drive.GaitDemand over the Froude number (its torque scaled to
    # the torque the sizing held), or None
    drive_classes: np.ndarray  # one pair index per class of identical sizing inputs
    table4_drive: dict  # the paper's drive sized at the optimum's demand

    def to_dict(self) -> dict:
        return {
            "parameters": dict(self.parameters),
            "load": self.load.to_dict(),
            "table4_drive": dict(self.table4_drive),
            "drive_classes": len(self.drive_classes),
        }


def optimum_parameters(shapes, optimum_index, inputs) -> dict[str, float]:
    """r, p, j and the gait targets of the optimum (grid values or the fixed inputs), with its
    unknowns (theta_apex, gamma_back, gamma_front)."""
    point = shapes.isel({k: v for k, v in optimum_index.items() if k in shapes.status.dims})
    g = inputs.gait
    fixed = dict(j=inputs.j, apex_height=g.apex_height, froude=g.froude, pitch_rate=g.pitch_rate)
    out = {}
    for name in ("r", "p", "j", "apex_height", "froude", "pitch_rate"):
        if name in point.coords:
            out[name] = float(point[name])
        else:
            out[name] = float(shapes.attrs.get(name, fixed.get(name, math.nan)))
    for name in ("theta_apex", "gamma_back", "gamma_front"):
        out[name] = float(point[name])
    return out


def sheet_factors(inputs, pairs, pair_index):
    """The scaling factors the optimum's sizing (and so its sheet) used: with the CATALOGUE
    limits the chosen pair's own (no-load speed and stall torque from its data sheet,
    :meth:`DrivePairs.own_factors`), with the FACTORS limits the named set."""
    from ..drive import DriveLimits, get_factors

    if inputs.limits == DriveLimits.CATALOGUE and pair_index is not None:
        own = pairs.take([pair_index]).own_factors(get_factors(inputs.factors), g=inputs.g)
        return replace(own, name="the pair's catalogue")  # a short name for Fig. 12's title
    return get_factors(inputs.factors)


def load_point(sheet, factors, hip_torque: float, hip_speed: float) -> LoadPoint:
    """Eq. (46) terms of the optimum's drive at its hip demand (tau*, omega*), with the factors
    its sizing used: the two terms add up to the sheet's motor load."""
    from ..drive import motor_load

    s = sheet
    load = motor_load(
        hip_torque, hip_speed, s.length_ratio, s.mass_ratio, s.reduction, s.efficiency, factors
    )
    return LoadPoint(
        hip_torque,
        hip_speed,
        float(np.ravel(load.torque_term)[0]),
        float(np.ravel(load.speed_term)[0]),
    )


def _table4_drive(inputs, sheet, shape, load: LoadPoint) -> dict:
    """The paper's drive (Table 4's motor, size and reduction, mass law 54) sized at the
    optimum's demand."""
    from ..drive import TABLE4_PRINTED, size
    from ..drive.table4 import TABLE4_MOTOR_MASS

    t4 = TABLE4_PRINTED
    z = size(
        inputs.target_mass,
        TABLE4_MOTOR_MASS,
        t4["motor_size"],
        t4["reduction"],
        hip_torque=load.hip_torque,
        hip_speed=load.hip_speed,
        r=shape.r,
        p=shape.p,
        j=shape.j,
        factors=inputs.factors,
        rho=inputs.rho,
        g=inputs.g,
    )
    f = {k: float(np.ravel(getattr(z, k))[0]) for k in ("payload", "robot_mass", "motor_load")}
    return dict(
        payload=f["payload"],
        drive_mass=f["robot_mass"] - f["payload"],
        robot_mass=f["robot_mass"],
        motor_load=f["motor_load"],
    )


def optimum_details(
    inputs,
    shapes,
    pairs,
    sheet,
    optimum_index,
    fixed_point: FixedPoint,
    energetics,
    sized_torque: float,
    drive_classes,
) -> OptimumDetails:
    """Everything :class:`OptimumDetails` holds, for the design's optimum."""
    from .. import drive
    from ..errors import ParameterRangeWarning
    from ..gait import simulate
    from ..model import Shape

    v = optimum_parameters(shapes, optimum_index, inputs)
    shape = Shape(v["r"], v["p"], v["j"])
    fp, en = fixed_point, energetics
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ParameterRangeWarning)
        trajectory = simulate(shape, *fp.apex_state, fp.gamma_back, fp.gamma_front, strides=STRIDES)
        froude = np.union1d(DEMAND_FROUDE, [v["froude"]])
        demand = drive.gait_demand(shape, froude, v["apex_height"], v["pitch_rate"], inputs.losses)
    robot = shape.robot(mass=sheet.robot_mass, leg_length=sheet.leg_length, gravity=sheet.gravity)
    sized = sized_torque / (sheet.robot_mass * sheet.gravity * sheet.leg_length)  # in m g l0
    factors = sheet_factors(inputs, pairs, optimum_index.get("pair"))
    load = load_point(sheet, factors, sized, en.hip_speed_max)
    if en.hip_torque > 0:  # Fig. 12's curves at the same demand as the load point
        demand = replace(demand, hip_torque=demand.hip_torque * (sized / en.hip_torque))
    return OptimumDetails(
        parameters=v,
        robot=robot,
        trajectory=trajectory,
        load=load,
        factors=factors,
        demand=demand,
        drive_classes=np.asarray(drive_classes),
        table4_drive=_table4_drive(inputs, sheet, shape, load),
    )
