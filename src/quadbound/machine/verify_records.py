"""What verify keeps and compares beside its run: its verdict's record in design.json
(``verdict_record``, ``record_in_design``), design.json's content as the calibration caches'
key (``design_bytes``, ``SWING_REFERENCE``), the design model's side of the electrical table
(``model_side``) and the notes where robot.xml is not design.json's robot (``consistency``)."""

from __future__ import annotations

import json
import math
from pathlib import Path

from ..serialize import write_json
from . import verdict as vd
from .model import Machine
from .verify_result import VerifyResult

# the swing servo's reference, part of the calibration's cache key (a change recalibrates)
SWING_REFERENCE = (
    "minimum jerk, the liftoff speed carried over half the swing, the ballistic "
    "prediction blended in from the switch"
)


VERDICT_KEY = "mujoco"  # design.json's entry for verify's verdict
VERDICT_KEY_3D = "mujoco_3d"  # and for the 3-D robot's


def design_bytes(sheet: dict) -> bytes:
    """design.json's content without verify's own verdict (the calibration cache's key must not
    change when verify records its result there)."""
    rest = {k: v for k, v in sheet.items() if k not in (VERDICT_KEY, VERDICT_KEY_3D)}
    return json.dumps(rest, sort_keys=True).encode()


def verdict_record(result: VerifyResult) -> dict:
    """What design.json keeps of a verify run: the verdict, its margins and the electrical side."""
    keys = (
        "passed",
        "reasons",
        "margins",
        "binding",
        "strides_requested",
        "strides_completed",
        "fell",
        "within_limits",
        "on_designed_gait",
        "saturated_fraction",
        "calibration_ok",
        "law",
        "swing",
        "controller",
    )
    record = {k: getattr(result, k) for k in keys}
    record["electrical"] = {k: result.electrical[k] for k in ("mujoco", "model")}
    record["summary"] = vd.summary_line(result.to_dict())
    return record


def record_in_design(folder: Path, result: VerifyResult, key: str = VERDICT_KEY) -> None:
    """Write the verdict into DIR/design.json (``key``), the rest of the file unchanged."""
    path = folder / "design.json"
    sheet = json.loads(path.read_text())
    sheet[key] = verdict_record(result)
    write_json(path, sheet)


def model_side(sheet: dict) -> dict:
    """The design model's prediction of what the run measures (design.json's sheet)."""
    keys = (
        "hip_torque_rms",
        "hip_torque_peak",
        "hip_speed",
        "hip_speed_rms",
        "electrical_power",
        "run_time_100wh",
    )
    out = {}
    for k in keys:
        v = sheet.get(k)
        out[k] = float(v) if isinstance(v, int | float) and not isinstance(v, bool) else math.nan
    return out


def consistency(machine: Machine, spec) -> list[str]:
    """Notes where robot.xml is not the model design.json gives (it may have been edited)."""
    m = machine.m
    pairs = (
        ("mass", float(sum(m.body_mass)), spec.mass, "kg"),
        (
            "virtual leg stiffness",
            float(m.jnt_stiffness[m.joint("leg_b").id]),
            spec.virtual_leg_stiffness,
            "N/m",
        ),
        ("leg length", machine.l0, spec.leg_length, "m"),
        ("gear", float(machine.gear[0]), spec.drive.reduction, ""),
    )
    return [
        f"robot.xml's {name} {got:.6g} {unit} is not design.json's {want:.6g} {unit} "
        "(`quadbound mjcf --design DIR` rewrites it)"
        for name, got, want, unit in pairs
        if abs(got - want) > 1e-5 * abs(want)  # robot.xml holds 6 significant digits
    ]
