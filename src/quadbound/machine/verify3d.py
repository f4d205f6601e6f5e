"""verify's 3-D parts (``quadbound verify DIR --model 3d``): the lateral metrics of a run and
their limit, the basin table's starts, the lateral laws (yaw on the hips; roll on the hips, or
on the abduction drives where it has them) with their gains from the robot's inertia, and
robot3d.xml compiled."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from ..robot.machine import SWING_BANDWIDTH
from .mjcf import FILES, add_step, write_mjcf
from .model import leg_parts
from .model3d import Machine3D, RollLaw
from .run import HipRollLaw, YawLaw
from .verify_records import SWING_REFERENCE, design_bytes

LATERAL_KEYS = ("roll_max_deg", "yaw_drift_deg", "lateral_drift_m")


STEP_HEIGHT = 0.01  # m: the basin's step under the left legs (issue 24)


def basin_starts(speed_scale: float, stride_time: float) -> dict:
    """The basin table's starts (model3d.perturbed's perturbations): rolled 3 deg, turning 2
    deg per stride, pushed sideways at 5 % of sqrt(g l0); and the ground under the left legs a
    STEP_HEIGHT step higher from the start on (``step``, m: basin_robot's)."""
    return {
        "roll 3 deg": {"roll": 3.0},
        "yaw rate 2 deg per stride": {"yaw_rate": math.radians(2.0) / stride_time},
        "lateral push 0.05 sqrt(g l0)": {"lateral_speed": 0.05 * speed_scale},
        f"step {100 * STEP_HEIGHT:g} cm under the left legs": {"step": STEP_HEIGHT},
    }


def basin_robot(machine: Machine3D, start: dict) -> tuple[Machine3D, dict]:
    """The robot a basin start runs and the rest of the start (model3d.perturbed's keys): the
    robot itself, or for ``step`` (m) the robot whose left legs' ground is that much higher
    (mjcf.add_step: the start in flight meets it at the first touchdown)."""
    start = dict(start)
    height = start.pop("step", 0.0)
    if not height:
        return machine, start
    import mujoco

    spec = mujoco.MjSpec.from_string(machine.source.decode())
    add_step(spec, height)
    return Machine3D(spec.compile(), machine.g), start


LATERAL_LIMIT_DEG = 5.0  # |roll| and the yaw drift over the run (issue 24)


def lateral_metrics(out) -> dict:
    """The 3-D run's lateral state over its samples (run.Run.lateral): the largest |roll|, the
    yaw's and the lateral position's largest departure from the start, and the reasons where
    roll or the yaw drift exceed LATERAL_LIMIT_DEG."""
    lat = np.asarray(out.lateral, dtype=float).reshape(-1, 3)
    if not len(lat):
        return {
            "roll_max_deg": math.nan,
            "yaw_drift_deg": math.nan,
            "lateral_drift_m": math.nan,
            "reasons": [],
        }
    roll = float(np.degrees(np.max(np.abs(lat[:, 0]))))
    yaw = float(np.degrees(np.max(np.abs(lat[:, 1] - lat[0, 1]))))
    side = float(np.max(np.abs(lat[:, 2] - lat[0, 2])))
    reasons = [
        f"{what} {value:.3g} deg > {LATERAL_LIMIT_DEG:g} deg"
        for what, value in (("|roll|", roll), ("yaw drift", yaw))
        if not value <= LATERAL_LIMIT_DEG
    ]
    return {
        "roll_max_deg": roll,
        "yaw_drift_deg": yaw,
        "lateral_drift_m": side,
        "lateral_limit_deg": LATERAL_LIMIT_DEG,
        "lateral_per_stride": _at_apexes(out, lat),
        "reasons": reasons,
    }


def _at_apexes(out, lat) -> list:
    """(roll deg, yaw deg, lateral m) at each apex (the sample nearest in time)."""
    t = np.asarray(out.t, dtype=float)[: len(lat)]
    picks = np.clip(np.searchsorted(t, out.apex_times), 0, len(lat) - 1)
    return [[math.degrees(lat[k, 0]), math.degrees(lat[k, 1]), float(lat[k, 2])] for k in picks]


ROLL_GAIN = 1.73  # the roll law's bandwidth x the stance time / 2
ROLL_DAMPING = 1.2  # its damping ratio
# of the split that stops the yaw rate within one stance (measured on the default design with
# abduction: 0.5 drifts 9.9 deg over 30 strides, 1.0 0.18 deg, 2 falls after 26)
YAW_GAIN = 1.0
# the hip roll law's (run.HipRollLaw) bandwidth x the stance time / 2, its damping ratio and its
# leg angle (rad): measured on the default design (legs 3 %), the roll 3 deg start: 0.1 holds 30
# strides (|roll| 0.01 deg at the last apex), 0.25 holds (0.08 deg), 0.05 falls at stride 4 and
# 0.15 at 7 (the sagittal law's pitch, disturbed by the pairs' left-right touchdowns); damping
# 0.5 falls at 15, 2 holds; leg angle 0.05 and 0.2 hold
HIP_ROLL_GAIN = 0.1
HIP_ROLL_DAMPING = 1.0
HIP_ROLL_LEG_ANGLE = 0.1


def lateral_laws(machine: Machine3D, stance_time: float, stride_time: float) -> dict:
    """run.run's lateral laws for the 3-D robot (a stance of ``stance_time`` s per pair, a
    stride of ``stride_time`` s): the yaw law (the stance torque split left-right) and the roll
    law, on the abduction drives where the robot has them (model3d.RollLaw), else on the same
    split of the hips (run.HipRollLaw); their gains from the robot's roll and yaw inertia about
    its centre of mass at rest."""
    roll, yaw = _lateral_inertia(machine)
    width = abs(machine.hy[0] - machine.hy[1])
    split = YAW_GAIN * yaw * machine.l0 / (width * stance_time)
    laws: dict[str, object] = {"yaw_law": YawLaw(split, split / stride_time)}
    if not machine.abduction:
        omega = HIP_ROLL_GAIN * 2.0 / stance_time
        laws["hip_roll_law"] = HipRollLaw(
            roll * omega**2,
            2.0 * HIP_ROLL_DAMPING * roll * omega,
            width / machine.l0,
            HIP_ROLL_LEG_ANGLE,
            _peak_torque(machine, f"hip_{machine.legs[0]}"),
        )
    else:
        omega = ROLL_GAIN * 2.0 / stance_time
        leg, arm, _ = leg_parts(machine)
        omega_swing = SWING_BANDWIDTH / stride_time
        laws["roll_law"] = RollLaw(
            machine,
            roll * omega**2,
            2.0 * ROLL_DAMPING * roll * omega,
            (leg + arm) * omega_swing**2,
            2.0 * (leg + arm) * omega_swing,
            _peak_torque(machine, f"abd_{machine.legs[0]}"),
        )
    return laws


def law_gains(law) -> dict:
    """A lateral law's gains (verify3d.json, the cache key)."""
    keep = ("rate_gain", "angle_gain", "k", "b", "ks", "bs", "lever", "leg_angle", "peak")
    return {k: float(getattr(law, k)) for k in keep if hasattr(law, k)}


def _peak_torque(machine, actuator: str) -> float:
    """An actuator's peak torque at its joint (force range x gear), N m."""
    a = machine.m.actuator(actuator)
    return float(a.forcerange[1] * a.gear[0])


def _lateral_inertia(machine: Machine3D) -> tuple[float, float]:
    """(roll, yaw) inertia of the whole robot about its centre of mass, at rest."""
    mj, m = machine.mujoco, machine.m
    d = mj.MjData(m)
    mj.mj_forward(m, d)
    com = d.subtree_com[1]
    roll = yaw = 0.0
    for b in range(1, m.nbody):
        r = d.xipos[b] - com
        roll += m.body_mass[b] * (r[1] ** 2 + r[2] ** 2) + m.body_inertia[b][0]
        yaw += m.body_mass[b] * (r[0] ** 2 + r[1] ** 2) + m.body_inertia[b][2]
    return float(roll), float(yaw)


ABDUCTION_FILE = "robot3d_abduction.xml"  # robot3d.xml with an abduction drive per leg


def compiled_3d(folder: Path, spec, options: dict, notes: list, abduction: bool) -> Machine3D:
    """DIR/robot3d.xml (DIR/robot3d_abduction.xml with ``abduction``) compiled, written from
    design.json when missing (or for a timestep)."""
    xml = folder / (ABDUCTION_FILE if abduction else FILES["3d"])
    if not xml.is_file() or options:
        write_mjcf(spec, xml, model="3d", abduction=abduction, **options)
        notes.append(f"{xml.name} written from design.json")
    try:
        return Machine3D.from_xml(xml)
    except Exception as exc:  # mujoco raises ValueError on a bad file
        raise ParameterError(f"{xml} does not load in MuJoCo: {exc}") from None


CACHE_3D = "verify_calibration3d.json"


def calibrate_3d(
    folder,
    machine,
    planar_law,
    hip,
    signs,
    T,
    timing,
    snapshot,
    laws,
    torque_limit,
    swing,
    cache,
    sheet,
):
    """calibrate.calibrate on the 3-D robot (its lateral laws on), from the planar robot's
    calibrated law and apex state; cached in DIR/verify_calibration3d.json."""
    from . import calibrate as cb

    key = cb.cache_key(
        SWING_REFERENCE,
        "3d, best iterate",
        machine.source,
        design_bytes(sheet),
        swing,
        list(signs),
        T,
        repr(hip),
        {k: law_gains(v) for k, v in laws.items()},
    )
    if cache:
        found = cb.load(folder / CACHE_3D, key, planar_law, torque_limit=torque_limit)
        if found is not None:
            return found
    cal = cb.calibrate(
        machine,
        planar_law,
        hip,
        signs,
        T,
        timing,
        torque_limit=torque_limit,
        swing=swing,
        snapshot=snapshot,
        run_options=laws,
        keep_best=True,
    )
    if cache:
        cb.save(cal, folder / CACHE_3D, key)
    return cal
