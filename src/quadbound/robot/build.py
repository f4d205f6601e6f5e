"""The robot description from a design sheet (design.json's keys) and the drive catalogue.

:func:`describe` is the one place a sheet becomes a :class:`RobotDescription`: the design calls
it on its optimum (and design.json then carries the result under ``"robot"``); a design.json
written before that key existed is described the same way by :func:`description_of`.
"""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..defaults import (
    DESIGN_LEG_MASS,
    FOOT_MASS,
    FOOT_RADIUS,
    GRAVITY,
    HIP_WIDTH,
    LEG_COM,
    LEG_INERTIA,
    LOSSES,
)
from ..energetics import Losses
from ..errors import ParameterError
from .description import DriveRatings, LegModel, RobotDescription


def sheet_number(sheet: dict, key: str) -> float:
    """``sheet[key]`` as a float; ParameterError naming the key when missing or not a number."""
    try:
        v = sheet[key]
    except KeyError:
        raise ParameterError(f"design.json has no {key!r}") from None
    if v is None or isinstance(v, bool) or not isinstance(v, int | float):
        raise ParameterError(f"design.json: {key} = {v!r} is invalid: it must be a number")
    return float(v)


def read_design(folder) -> dict:
    """DIR/design.json as a dict (ParameterError when missing or malformed)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ParameterError(f"design folder {str(folder)!r} does not exist")
    path = folder / "design.json"
    if not path.is_file():
        raise ParameterError(f"{path} does not exist (write it with `quadbound design --out DIR`)")
    try:
        data = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ParameterError(f"{path} is not valid JSON: {exc}") from None
    if not isinstance(data, dict):
        raise ParameterError(f"{path} is not a design sheet (a JSON object)")
    return data


def _catalogue_row(load, folders: list[Path], name: str, key: str):
    """(catalogue, row) of the first of the folders' ``name`` files (read by the drive layer's
    ``load``) with a row whose id or order code (what the sheet names) is ``key``; (None, None)
    where none has it."""
    from ..drive.catalogue import DATA_DIR

    for folder in folders:
        path = folder / name
        if not path.is_file():
            continue
        catalogue = load(None if folder == DATA_DIR else path)  # the shipped one read once
        hits = np.flatnonzero((catalogue.id == key) | (catalogue.order_codes == key))
        if len(hits):
            return catalogue, int(hits[0])
    return None, None


def _num(catalogue, row: int | None, col: str) -> float:
    """A number of a catalogue row; NaN without the row or the value."""
    if catalogue is None or row is None:
        return math.nan
    value = getattr(catalogue, col)[row]
    return math.nan if value is None else float(value)


def _min(*xs: float) -> float:
    finite = [x for x in xs if math.isfinite(x)]
    return min(finite) if finite else math.nan


def drive_ratings(sheet: dict) -> DriveRatings:
    """The drive's ratings at the output: the sheet's motor and gearhead looked up in the
    design's catalogue (``inputs.catalogue`` when a file or folder, else the shipped one).

    Continuous torque: the motor's continuous rating x g_p x n_g, at most the gearhead's; peak:
    the stall torque x g_p x n_g, at most the gearhead's intermittent rating; continuous speed:
    the gearhead's max input speed / g_p, at most the motor's no-load speed / g_p; peak speed the
    same with the gearhead's intermittent input speed. A rating the catalogue lacks falls back
    on the sheet's own limit (``hip_torque_limit``, ``hip_speed_limit``)."""
    from ..drive.catalogue import DATA_DIR, load_gearheads, load_motors

    folders = [DATA_DIR]
    given = (sheet.get("inputs") or {}).get("catalogue")
    if isinstance(given, str) and given and Path(given).exists():
        p = Path(given)
        folders.insert(0, p if p.is_dir() else p.parent)
    motor_id, gear_id = str(sheet.get("motor", "custom")), str(sheet.get("gearhead", "custom"))
    motors, m = _catalogue_row(load_motors, folders, "motors.csv", motor_id)
    gears, i = _catalogue_row(load_gearheads, folders, "gearheads.csv", gear_id)

    def motor(col: str) -> float:
        return _num(motors, m, col)

    def gear(col: str) -> float:
        return _num(gears, i, col)

    g, n = sheet_number(sheet, "reduction"), sheet_number(sheet, "efficiency")
    stall = motor("stall_torque_Nm") * g * n
    no_load = motor("no_load_speed_rad_s") / g
    cont = _min(motor("max_cont_torque_Nm") * g * n, gear("max_cont_torque_Nm"))
    peak = _min(stall, gear("max_int_torque_Nm"))
    speed = _min(no_load, gear("max_input_speed_rad_s") / g)
    peak_speed = _min(no_load, gear("max_int_input_speed_rad_s") / g)
    if not math.isfinite(cont):
        cont = float(sheet.get("hip_torque_limit") or math.nan)
    if not math.isfinite(peak):
        peak = cont
    if not math.isfinite(speed):
        speed = float(sheet.get("hip_speed_limit") or math.nan)
    if not math.isfinite(peak_speed):
        peak_speed = speed
    return DriveRatings(
        motor=motor_id,
        gearhead=gear_id,
        reduction=g,
        efficiency=n,
        continuous_torque=cont,
        peak_torque=peak,
        continuous_speed=speed,
        peak_speed=peak_speed,
        stall_torque=stall,
        no_load_speed=no_load,
        rotor_inertia=motor("rotor_inertia_kg_m2"),
        torque_constant=motor("torque_constant_Nm_per_A"),
        resistance=motor("terminal_resistance_ohm"),
        voltage=motor("nominal_voltage_V"),
        mass=float(sheet.get("drive_mass") or math.nan) / 4.0,
        sensorless=motors is not None and bool(motors.sensorless[m]),
        safety_factor=float(sheet.get("safety_factor") or 1.0),
    )


def _losses(sheet: dict) -> Losses:
    inputs = sheet.get("inputs") or {}
    values = {}
    for key, default in LOSSES.items():
        v = sheet.get(key, inputs.get(key, default))
        if v is None:  # JSON null: an infinite (rigid) ground
            v = math.inf if key == "ground_stiffness" else default
        values[key] = float(v)
    return Losses(**values)


def describe(
    sheet: dict,
    *,
    leg_mass: float | None = None,
    leg_inertia: float | None = None,
    leg_com: float | None = None,
    foot_mass: float | None = None,
    foot_radius: float | None = None,
    hip_width: float | None = None,
) -> RobotDescription:
    """The description of the robot a design sheet sizes (design.json's keys); ``hip_width``
    over l0 (default ``defaults.HIP_WIDTH``).

    The leg: the given ratios (:meth:`LegModel.of_robot`), else the sheet's (its ``inputs``:
    ``leg_mass_fraction``, ``leg_inertia``, ``leg_com``, ``foot_mass``, ``foot_radius``; the
    sheet's ``leg_mass`` in kg per physical leg), else the defaults (a sheet with no leg mass
    at all: the design's default, ``defaults.DESIGN_LEG_MASS``)."""
    m, l0 = sheet_number(sheet, "robot_mass"), sheet_number(sheet, "leg_length")
    inputs = sheet.get("inputs") or {}

    def ratio(given, key, default):
        if given is not None:
            return float(given)
        v = inputs.get(key)
        return default if v is None else float(v)

    if leg_mass is None:
        kg = sheet.get("leg_mass")
        leg_mass = float(kg) / m if isinstance(kg, int | float) else None
    leg = LegModel.of_robot(
        m,
        l0,
        mass=ratio(leg_mass, "leg_mass_fraction", DESIGN_LEG_MASS),
        inertia=ratio(leg_inertia, "leg_inertia", LEG_INERTIA),
        com=ratio(leg_com, "leg_com", LEG_COM),
        foot_mass=ratio(foot_mass, "foot_mass", FOOT_MASS),
        foot_radius=ratio(foot_radius, "foot_radius", FOOT_RADIUS),
    )
    ts = math.sqrt(l0 / float(sheet.get("gravity", GRAVITY)))
    return RobotDescription(
        mass=m,
        inertia=sheet_number(sheet, "inertia"),
        half_hip_separation=sheet_number(sheet, "half_hip_separation"),
        leg_length=l0,
        leg_stiffness=sheet_number(sheet, "leg_stiffness"),
        leg=leg,
        drive=drive_ratings(sheet),
        losses=_losses(sheet),
        apex_height=sheet_number(sheet, "apex_height") / l0,
        froude=sheet_number(sheet, "froude"),
        pitch_rate=sheet_number(sheet, "pitch_rate") * ts,
        gravity=float(sheet.get("gravity", GRAVITY)),
        hip_width=ratio(hip_width, "hip_width", HIP_WIDTH) * l0,
    )


# the leg's ratios by describe's (and the CLI's) names -> LegModel.of_robot's parameter names
LEG_RATIO_NAMES = {
    "leg_mass": "mass",
    "leg_inertia": "inertia",
    "leg_com": "com",
    "foot_mass": "foot_mass",
    "foot_radius": "foot_radius",
}


def of_robot_ratios(given: dict) -> dict[str, float]:
    """Leg ratios ``given`` by describe's names (leg_mass, ...) as LegModel.of_robot's keywords."""
    return {LEG_RATIO_NAMES[k]: float(v) for k, v in given.items()}


def description_of(sheet: dict, *, hip_width: float | None = None, **leg) -> RobotDescription:
    """design.json's robot: its ``"robot"`` entry, else (an older file) :func:`describe`;
    leg ratios and a hip width (over l0) given here replace the file's."""
    robot = sheet.get("robot")
    if robot is None:
        return describe(sheet, hip_width=hip_width, **leg)
    desc = RobotDescription.from_dict(robot)
    if hip_width is not None:
        desc = replace(desc, hip_width=float(hip_width) * desc.leg_length)
    given = {k: v for k, v in leg.items() if v is not None}
    if not given:
        return desc
    lg = desc.leg
    current = dict(
        mass=lg.mass / desc.mass,
        inertia=lg.inertia / max(lg.mass * desc.leg_length**2, 1e-300),
        com=lg.com / desc.leg_length,
        foot_mass=lg.foot_mass / max(lg.mass, 1e-300),
        foot_radius=lg.foot_radius / desc.leg_length,
    )
    if lg.mass == 0.0:
        current.update(inertia=LEG_INERTIA, com=LEG_COM, foot_mass=FOOT_MASS)
    current.update(of_robot_ratios(given))
    return desc.with_leg(**current)


def describe_shape(
    shape, robot_mass: float, leg_length: float, losses=None, **leg
) -> RobotDescription:
    """A robot of the template's ``shape`` (no drive ratings: unlimited hips) for tests and
    studies; ``leg``: :meth:`LegModel.of_robot`'s ratios (default leg otherwise)."""
    robot = shape.robot(robot_mass, leg_length)
    return RobotDescription(
        mass=robot.mass,
        inertia=robot.inertia,
        half_hip_separation=robot.half_hip_separation,
        leg_length=robot.leg_length,
        leg_stiffness=robot.leg_stiffness,
        leg=LegModel.of_robot(robot.mass, robot.leg_length, **leg),
        losses=losses or Losses(0.0, 0.0, math.inf, 0.0),
        gravity=robot.gravity,
    )
