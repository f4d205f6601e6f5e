"""What a MuJoCo run must show, and whether it did: the verdict of ``quadbound verify``.

The checks, each a reason when it fails (``verdict``):

* **The drive's four ratings** (``drive_checks``), per physical hip at the gearhead output, the
  worse hip of the two: the RMS torque against the continuous rating, the peak torque against
  the peak rating, the RMS speed against the continuous speed, the peak speed against the
  intermittent one. The torques are those COMMANDED (the servo's and the stride law's, before
  the runner clips them to the drive's torque-speed line), so a torque the drive cannot give
  shows as a broken limit instead of being cut off before it is measured. ``limits`` is the
  dict of ``DriveRatings.limits()`` (robot/description.py): ``torque_continuous``,
  ``torque_peak``, ``speed_continuous``, ``speed_peak``.
* **Saturation** (``saturation_check``): the share of the run's steps at which the drive's
  limits clipped a hip's commanded torque, per hip, at most SATURATED_MAX.
* **The designed gait** (``gait_check``): the last SETTLED_STRIDES apexes each within
  GAIT_TOLERANCE of the design's targets (apex height y/l0 and Froude number relative, pitch
  rate absolute in sqrt(l0/g)); a robot that runs on another orbit did not run the design.
* **The stride law** (verify.py): a calibration on MuJoCo's stride map that failed or did not
  converge is a reason.
* **The supply** (``electrical``): the voltage the motor needs at the run's worst instant, k_e
  omega_motor + R I, against its nominal voltage.

``electrical`` also gives the motor current (RMS, peak: hip torque / (g_p n_g k_t)), the
electrical power (the hips' net mechanical power through the gearhead efficiency, plus I^2 R of
the four motors) and the run time per 100 Wh, from the run and from the design's model (the
sheet's RMS and peak torque, peak speed, electrical power) side by side.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

SATURATED_MAX = 0.02  # share of the run's steps a hip's torque may be clipped by the drive
SETTLED_STRIDES = 5  # the last strides held against the design's targets
GAIT_TOLERANCE = {"apex_height": 0.05, "froude": 0.05, "pitch_rate": 0.1}
GAIT_RELATIVE = {"apex_height": True, "froude": True, "pitch_rate": False}
APEX_INDEX = {"apex_height": 0, "froude": 2, "pitch_rate": 3}  # in (y, theta, xdot, thetadot)
BATTERY_WH = 100.0
BAND_FROM = 10  # the apex error's band: strides from this one to the run's end

# (check, run statistic, limit key, unit, words)
RATINGS = (
    (
        "torque_rms",
        "torque_commanded_rms",
        "torque_continuous",
        "N m",
        "rms hip torque",
        "continuous",
    ),
    ("torque_peak", "torque_commanded_peak", "torque_peak", "N m", "peak hip torque", "peak"),
    ("speed_rms", "speed_rms", "speed_continuous", "rad/s", "rms hip speed", "continuous speed"),
    ("speed_peak", "speed_peak", "speed_peak", "rad/s", "peak hip speed", "intermittent speed"),
)
LIMIT_KEYS = ("torque_continuous", "torque_peak", "speed_continuous", "speed_peak")


def drive_checks(hip: dict, limits: dict) -> tuple[dict, list[str]]:
    """(margins, violations) of the run's hip statistics (run.Run.hip) against ``limits``.

    margins[check] = value (the worse hip's), limit, use = value / limit and margin = 1 - use
    (the share of the rating left; negative: over it). A limit that is not known (NaN) is not
    checked (its use is NaN)."""
    missing = [k for k in LIMIT_KEYS if k not in limits]
    if missing:
        raise KeyError(f"limits has no {', '.join(missing)}")
    margins, violations = {}, []
    for check, stat, key, unit, what, name in RATINGS:
        value = float(max(hip[stat]))
        lim = float(limits[key])
        use = value / lim if math.isfinite(lim) and lim > 0 else math.nan
        margins[check] = {
            "value": value,
            "limit": lim,
            "use": use,
            "margin": 1.0 - use,
            "unit": unit,
        }
        if math.isfinite(use) and use > 1.0 + 1e-9:
            violations.append(
                f"{what} {value:.4g} {unit} > {name} limit {lim:.4g} {unit} (x{use:.3g})"
            )
    return margins, violations


def saturation_check(hip: dict, most: float = SATURATED_MAX, names=("back", "front")) -> str:
    """A reason when the drive's limits clipped any hip's torque in more than ``most`` of
    the steps, else ''."""
    over = [(name, f) for name, f in zip(names, hip["saturated_fraction"], strict=True) if f > most]
    if not over:
        return ""
    which = ", ".join(f"the {name} hip's in {f:.1%}" for name, f in over)
    return (
        f"saturated: the drive's limits clipped the commanded torque, {which} of the steps "
        f"(at most {most:.0%})"
    )


def design_targets(sheet: dict, time_scale: float) -> dict:
    """The design's gait targets, dimensionless: apex height y/l0, Froude number, pitch rate
    in sqrt(l0/g) (design.json's SI fields)."""
    return {
        "apex_height": float(sheet["apex_height"]) / float(sheet["leg_length"]),
        "froude": float(sheet["froude"]),
        "pitch_rate": float(sheet["pitch_rate"]) * time_scale,
    }


def gait_check(
    apexes, targets: dict, strides: int = SETTLED_STRIDES, tolerance: dict | None = None
) -> dict:
    """Whether the last ``strides`` apexes (dimensionless (y, theta, xdot, thetadot) each) all
    lie within ``tolerance`` of the design's ``targets`` (GAIT_TOLERANCE by default)."""
    tol = dict(GAIT_TOLERANCE if tolerance is None else tolerance)
    a = np.asarray(apexes, dtype=float).reshape(-1, 4)
    out: dict[str, Any] = {
        "targets": dict(targets),
        "tolerance": tol,
        "strides": strides,
        "settled": {},
        "worst": {},
        "on_designed_gait": False,
        "reason": "",
    }
    if len(a) < strides:
        out["reason"] = (
            f"off the designed gait: {len(a)} apexes, fewer than the {strides} "
            "held against the design's targets"
        )
        return out
    last = a[-strides:]
    off = []
    for name, k in APEX_INDEX.items():
        target = float(targets[name])
        values = last[:, k]
        dev = values - target
        if GAIT_RELATIVE[name]:
            dev = dev / abs(target)
        worst = float(dev[np.argmax(np.abs(dev))])
        out["settled"][name] = float(values.mean())
        out["worst"][name] = worst
        if not abs(worst) <= tol[name]:
            unit = " (relative)" if GAIT_RELATIVE[name] else ""
            off.append(
                f"{name.replace('_', ' ')} {values.mean():.4g} against the design's "
                f"{target:.4g} (worst {worst:+.3g}{unit}, tolerance {tol[name]:g})"
            )
    out["on_designed_gait"] = not off
    if off:
        out["reason"] = f"off the designed gait over the last {strides} strides: " + "; ".join(off)
    return out


def error_band(errors, first: int = BAND_FROM) -> dict | None:
    """The apex error's band over strides ``first``.. of a run (``errors`` per stride, the
    first stride's first): its RMS and largest value, or None for a run that stopped before
    stride ``first``. (A band: the law's closed loop holds the apex near its fixed point, not
    on it, and where in the band the last stride falls varies from run to run.)"""
    band = np.asarray(errors[first - 1 :], dtype=float)
    if first < 1 or not band.size:
        return None
    return {
        "from_stride": first,
        "to_stride": len(errors),
        "rms": float(np.sqrt(np.mean(band**2))),
        "max": float(np.max(band)),
    }


def band_words(band: dict | None) -> str:
    """The band of :func:`error_band` in words (terminal and report)."""
    if band is None:
        return f"no band (the run stopped before stride {BAND_FROM})"
    return (
        f"strides {band['from_stride']}-{band['to_stride']} RMS {band['rms']:.3g}, "
        f"max {band['max']:.3g}"
    )


# the drive's figures electrical() reads (quadbound.robot.DriveRatings' names)
MOTOR_KEYS = (
    "reduction",
    "efficiency",
    "torque_constant",
    "resistance",
    "voltage",
    "stall_torque",
    "no_load_speed",
)


def electrical(
    t,
    torque,
    speed,
    hip: dict,
    work,
    duration: float,
    motor: dict,
    model: dict | None = None,
    motors_per_hip: int = 2,
) -> dict:
    """The electrical side of a run (module docstring); per motor unless said.

    ``t``, ``torque``, ``speed``: the run's samples ((n, 2) per physical hip, N m applied and
    rad/s at the hip); ``hip``: its every-step statistics; ``work``: the four drives' net hip
    work per stride (J) over ``duration`` s; ``motor``: reduction, efficiency, torque_constant
    (N m/A, k_e = k_t in SI), resistance (ohm), voltage (V). ``model``: the sheet's
    hip_torque_rms, hip_torque_peak, hip_speed (peak), electrical_power (W), for the model's
    side. ``motors_per_hip``: the motors each of the run's hips stands for (2: a virtual leg of
    the plane; 1: a leg of the 3-D robot)."""
    g, n = float(motor["reduction"]), float(motor["efficiency"])
    kt, r_ohm = (
        float(motor.get("torque_constant", math.nan)),
        float(motor.get("resistance", math.nan)),
    )
    v_nom = float(motor.get("voltage", math.nan))
    gear = g * n * kt  # hip torque per ampere
    tq = np.asarray(torque, dtype=float).reshape(-1, 2)
    sp = np.asarray(speed, dtype=float).reshape(-1, 2)
    current = tq / gear
    volts = kt * g * sp + r_ohm * current
    i_rms = [float(x) / gear for x in hip["torque_applied_rms"]]
    i_peak = [float(x) / gear for x in hip["torque_applied_peak"]]
    k = int(np.argmax(np.abs(volts))) if volts.size else 0
    v_need = float(np.abs(volts).reshape(-1)[k]) if volts.size else math.nan
    mech = float(np.sum(work)) / duration if duration > 0 else math.nan
    copper = motors_per_hip * r_ohm * sum(i * i for i in i_rms)
    power = mech / n + copper
    mujoco = {
        "current_rms": max(i_rms) if i_rms else math.nan,
        "current_peak": max(i_peak) if i_peak else math.nan,
        "voltage_needed": v_need,
        "voltage_needed_speed": float(np.abs(sp).reshape(-1)[k]) if sp.size else math.nan,
        "mechanical_power": mech,
        "copper_loss": copper,
        "electrical_power": power,
        "run_time_100wh": _run_time(power),
    }
    out = {
        "motor": {
            **{k: float(v) for k, v in motor.items()},
            "torque_constant": kt,
            "resistance": r_ohm,
            "voltage": v_nom,
        },
        "mujoco": mujoco,
        "model": {},
        "reason": "",
    }
    if model:
        tau_rms, tau_pk = float(model["hip_torque_rms"]), float(model["hip_torque_peak"])
        w_pk = float(model["hip_speed"])
        p_model = float(model.get("electrical_power", math.nan))
        out["model"] = {
            "current_rms": tau_rms / gear,
            "current_peak": tau_pk / gear,
            "voltage_needed": kt * g * w_pk + r_ohm * tau_pk / gear,  # both peaks at once
            "electrical_power": p_model,
            "run_time_100wh": _run_time(p_model),
        }
    if math.isfinite(v_need) and math.isfinite(v_nom) and v_need > v_nom * (1 + 1e-9):
        out["reason"] = (
            f"supply: the motor needs {v_need:.3g} V (k_e omega + R I at "
            f"{mujoco['voltage_needed_speed']:.3g} rad/s at the hip), more than its "
            f"nominal {v_nom:.3g} V"
        )
    return out


def _run_time(power: float) -> float:
    return BATTERY_WH * 60.0 / power if math.isfinite(power) and power > 0 else math.nan


def verdict(reasons: list[str], margins: dict) -> dict:
    """``passed`` (no reason), the reasons, the margins and the binding rating (least margin)."""
    finite = {k: v["margin"] for k, v in margins.items() if math.isfinite(v["margin"])}
    binding = min(finite, key=finite.__getitem__) if finite else ""
    return {"passed": not reasons, "reasons": list(reasons), "margins": margins, "binding": binding}


def margins_text(margins: dict) -> str:
    """'rms torque 1.09 / 1.41 N m (23% left), ...' for the terminal and the report."""
    parts = []
    for check, m in margins.items():
        name = check.replace("_", " ").replace("torque ", "torque ").split()
        label = f"{name[1]} {name[0]}"  # "rms torque", "peak speed"
        left = m["margin"]
        how = (
            "n/a"
            if not math.isfinite(left)
            else (f"{left:.0%} left" if left >= 0 else f"{-left:.0%} over")
        )
        parts.append(f"{label} {m['value']:.4g} / {m['limit']:.4g} {m['unit']} ({how})")
    return ", ".join(parts)


def summary_line(result: dict) -> str:
    """The verdict in one line: 'passed in MuJoCo: ...' or 'failed in MuJoCo: reasons; ...'."""
    text = margins_text(result.get("margins") or {})
    if result.get("passed"):
        return f"passed in MuJoCo ({result['strides_completed']} strides): margins {text}"
    return f"failed in MuJoCo: {'; '.join(result.get('reasons') or [])}; margins {text}"
