"""``quadbound verify DIR``: run the designed robot in MuJoCo for N strides.

From DIR/design.json (the sheet) and DIR/robot.xml (written from it when missing): the gait is
solved again (find_gait on the sheet's shape and targets), its energetics give the nominal hip
torque, and the stride law is ``quadbound.control.stride_controller`` when that package is
installed (imported lazily), else the open-loop stand-in (the nominal inputs at every apex:
the passive touchdown angles and the design's hip torque). The robot starts at the law's nominal
apex with its touchdown angles and runs ``strides`` strides (run.run). Written: DIR/verify.json,
DIR/verify_apex.png, DIR/verify_hip.png, DIR/verify_frames.png, and a "Run in MuJoCo" section in
DIR/index.html when the report exists.

Limits are per PHYSICAL hip at the gearhead output (quadbound.robot.DriveRatings.limits):
continuous torque (the motor's continuous rating x g_p x n_g, at most the gearhead's), peak
torque (stall x g_p x n_g, at most the gearhead's intermittent rating), speed (the gearhead's
max input speed / g_p, at most the motor's no-load speed / g_p). ``within_limits``: peak
|torque| <= peak torque, rms torque <= continuous torque, peak |speed| <= speed limit.
"""

from __future__ import annotations

import base64
import html
import json
import math
import re
import time
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from ..page import (
    TITLE_END,
    TITLE_START,
    VERDICT_CSS,
    VERDICT_END,
    VERDICT_START,
    between,
    title_verdict,
    verdict_box,
)
from ..robot.build import description_of, read_design
from ..robot.build import sheet_number as _float
from ..serialize import json_safe
from . import verdict as vd
from .mjcf import TIMESTEP, write_mjcf
from .model import Machine, relative_error
from .run import SWINGS, OpenLoop, run
from .servo import HipLimits, Timing

# the swing servo's reference, part of the calibration's cache key (a change recalibrates)
SWING_REFERENCE = "minimum jerk, the liftoff speed carried over half the swing"
FIGURES = ("verify_apex.png", "verify_hip.png", "verify_motor.png", "verify_frames.png",
           "verify_render.png")  # fmt: skip
ANIMATION = "verify_run.gif"  # the last strides by MuJoCo's renderer
LAWS = ("calibrated", "template")
CONVERGED_BELOW = 1e-2  # apex error to the law's fixed point (relative, inf-norm)
SECTION_START = "<!-- quadbound verify: start -->"
SECTION_END = "<!-- quadbound verify: end -->"


def nominal_law(fixed_point, losses, energetics) -> OpenLoop:
    """The open-loop stand-in: the ACTIVE gait's inputs (energetics.active_gait: its touchdown
    angles, apex pitch and the constant hip torque that replaces the leg friction and, since
    MuJoCo's ground dissipates too, the ground loss), or the passive gait's angles with the
    energetics' torque when the active orbit is not found."""
    from quadbound.energetics import active_gait

    fp = fixed_point
    ag = active_gait(fp, losses)
    if ag.ok and math.isfinite(ag.virtual_hip_torque):
        tau = 2.0 * ag.hip_torque_with_ground
        if not math.isfinite(tau):
            tau = ag.virtual_hip_torque
        apex = np.array([fp.apex[0], ag.theta_apex, fp.apex[2], fp.apex[3]])
        inputs = np.array([ag.gamma_back, ag.gamma_front, tau])
        return OpenLoop(inputs, apex, fp.spectral_radius, tuple(ag.hip_torque_sign),
                        "the active gait")  # fmt: skip
    nominal = np.array([fp.gamma_back, fp.gamma_front, energetics.virtual_hip_torque])
    return OpenLoop(nominal, fp.apex, fp.spectral_radius, tuple(energetics.hip_torque_sign),
                    "the passive gait (no active orbit found)")  # fmt: skip


def _stride_law(fixed_point, losses, energetics, torque_limit: float):
    """quadbound.control's law when present (imported here, lazily), else the stand-in."""
    stand_in = nominal_law(fixed_point, losses, energetics)
    try:
        from quadbound.control import stride_controller
    except ImportError:
        return (
            stand_in,
            stand_in,
            (
                f"open loop: the nominal inputs of {stand_in.source} at every apex "
                "(quadbound.control not installed)"
            ),
        )
    law = stride_controller(fixed_point, losses, torque_limit=torque_limit)
    status = getattr(law, "status", "ok")
    return law, stand_in, f"quadbound.control.stride_controller ({status})"


def template_timing(shape, apex, inputs, time_scale: float) -> Timing:
    """The template's swing (passive stride from ``apex`` at the inputs' touchdown angles):
    swing times, pitch at touchdown, apex-to-touchdown times (SI)."""
    import quadbound as qb

    traj = qb.simulate(shape, *apex, inputs[0], inputs[1], strides=1, dt=1e-3)
    td, lo = traj.touchdown_time[0], traj.liftoff_time[0]
    period = float(traj.stride_end[0])
    theta = [float(np.interp(td[i], traj.time, traj.state[:, 2])) for i in range(2)]
    return Timing(
        tuple(float(period - (lo[i] - td[i])) * time_scale for i in range(2)),
        tuple(theta),
        tuple(float(td[i]) * time_scale for i in range(2)),
    )


def _hip_limits(drive) -> HipLimits:
    """The virtual leg's (two drives') torque-speed line and peaks at the hip."""
    stall, omega0 = 2.0 * drive.stall_torque, drive.no_load_speed
    return HipLimits(
        stall_torque=stall if math.isfinite(stall) else math.inf,
        no_load_speed=omega0 if math.isfinite(omega0) else math.inf,
        peak_torque=2.0 * drive.peak_torque,
        speed=drive.peak_speed,
    )


def verify(
    folder,
    strides: int = 30,
    *,
    timestep: float | None = None,
    figures: bool = True,
    law=None,
    law_kind: str = "calibrated",
    swing: str = "profile",
    cache: bool = True,
) -> dict:
    """Run the design in DIR for ``strides`` strides; returns (and writes) verify.json.

    ``law_kind``: "calibrated" (the LQR on MuJoCo's own stride map, calibrate.py) or
    "template" (quadbound.control's law on the template's map); ``swing``: the flight servo,
    "profile" (the design's minimum-jerk swing) or "hold" (the leg's absolute angle held).
    ``cache``: the calibration is stored in DIR/verify_calibration.json, keyed by a hash of
    robot.xml, design.json and the settings, and reused while they are unchanged."""
    import quadbound as qb

    t_start = time.perf_counter()
    clock = {"start": t_start}

    def lap(name):
        now = time.perf_counter()
        clock[name] = now - clock["start"]
        clock["start"] = now

    if law_kind not in LAWS:
        raise ParameterError(f"law = {law_kind!r} is invalid: it must be one of {LAWS}")
    if swing not in SWINGS:
        raise ParameterError(f"swing = {swing!r} is invalid: it must be one of {SWINGS}")
    if isinstance(strides, bool) or not isinstance(strides, int) or strides <= 0:
        raise ParameterError(f"strides = {strides!r} is invalid: it must be an integer > 0")
    folder = Path(folder)
    sheet = read_design(folder)
    options = {} if timestep is None else {"timestep": float(timestep)}
    spec = description_of(sheet)
    xml = folder / "robot.xml"
    notes = []
    if not xml.is_file() or timestep is not None:
        write_mjcf(spec, xml, **options)
        notes.append("robot.xml written from design.json")
    try:
        machine = Machine.from_xml(xml)
    except Exception as exc:  # mujoco raises ValueError on a bad file
        raise ParameterError(f"{xml} does not load in MuJoCo: {exc}") from None
    notes += _consistency(machine, spec)
    l0, g, m = spec.leg_length, spec.gravity, spec.mass
    ts = math.sqrt(l0 / g)
    energy_scale = m * g * l0
    shape = qb.Shape(_float(sheet, "r"), _float(sheet, "p"), _float(sheet, "j"))
    fp = qb.find_gait(shape, _float(sheet, "apex_height") / l0, _float(sheet, "froude"),
                      _float(sheet, "pitch_rate") * ts)  # fmt: skip
    if not fp.ok:
        raise RuntimeError(f"the design's gait is not found again: {fp.message}")
    losses = spec.losses
    en = qb.energetics(fp, losses)
    lap("model_and_gait")
    limits = spec.drive.limits()
    hip = _hip_limits(spec.drive)
    t_law = time.perf_counter()
    torque_limit = hip.peak_torque / energy_scale
    if law is None:
        law, stand_in, law_name = _stride_law(fp, losses, en, torque_limit)
    else:
        stand_in, law_name = nominal_law(fp, losses, en), type(law).__name__
        law_kind = "given"
    template_law = law
    law_kind_asked = law_kind
    calibration_problem = ""
    signs = tuple(float(s) for s in (getattr(law, "torque_sign", None) or stand_in.torque_sign))
    T = fp.stride_time
    timing = template_timing(shape, law.nominal_apex, law.nominal_inputs, ts)
    calibration = None
    if law_kind == "calibrated" and hasattr(law, "linearisation"):
        from . import calibrate as cb

        key = cb.cache_key(SWING_REFERENCE, xml.read_bytes(), _design_bytes(sheet), swing,
                           list(signs), T, repr(hip))  # fmt: skip
        calibration = None
        if cache:
            calibration = cb.load(folder / cb.CACHE, key, law, torque_limit=torque_limit)
        if calibration is None:
            try:
                calibration = cb.calibrate(machine, law, hip, signs, T, timing,
                                           torque_limit=torque_limit, swing=swing)  # fmt: skip
            except (RuntimeError, ValueError, np.linalg.LinAlgError) as exc:
                calibration_problem = (f"the calibration on MuJoCo's stride map failed ({exc}): "
                                       "the template's law was run instead")  # fmt: skip
                law_kind = "template"
                law_name += "; calibration FAILED, the template's law run"
            else:
                if cache:
                    cb.save(calibration, folder / cb.CACHE, key)
    if calibration is not None:
        law, timing = calibration.law, calibration.timing
        if not np.max(np.abs(calibration.residual)) < 5.0 * cb.TOL:
            calibration_problem = (f"the calibration did not converge: its fixed point's "
                                   f"residual {np.max(np.abs(calibration.residual)):.3g} is "
                                   f"above 5 x its tolerance {cb.TOL:g}")  # fmt: skip
        how = "cached" if calibration.cached else f"{calibration.strides} MuJoCo strides"
        res = float(np.max(np.abs(calibration.residual)))
        law_name = f"LQR on MuJoCo's stride map (residual {res:.2g}, {how}; {law.status})"
        if calibration_problem:
            law_name += "; calibration NOT CONVERGED"
    elif law_kind == "calibrated" and not calibration_problem:
        calibration_problem = (
            "no calibration on MuJoCo's stride map: the stride law has no "
            "linearisation to start from; the open-loop stand-in was run"
        )
        law_kind = "template"
    t_law = time.perf_counter() - t_law
    lap("stride_law")
    common = dict(stride_time=T, timing=timing, swing=swing)

    # the first stride, passive (hip torque off) and with the nominal inputs, from the fixed point
    passive = OpenLoop(np.array([fp.gamma_back, fp.gamma_front, 0.0]), fp.apex)
    p1 = run(machine, passive, 1, hip, signs, hip_torque_on=False, **common)
    n1 = run(machine, stand_in, 1, hip, signs, **common)
    lap("first_strides")

    # the template's apex; with the calibrated law the legs, contacts and servos as they are at
    # an apex of MuJoCo's orbit (from rest at the touchdown angles the legs' first swing jolts
    # the body: measured, the run from there falls within three strides)
    start = np.asarray(template_law.nominal_apex, dtype=float)
    resume = calibration.snapshot if calibration is not None else None
    out = run(machine, law, strides, hip, signs, first_apex=start, resume=resume, **common)
    lap("run")
    # the verdict: the drive's four ratings on the commanded torque, saturation, the designed
    # gait, the stride law, the supply (verdict.py)
    hip_stats = out.hip
    margins, violations = vd.drive_checks(hip_stats, limits)
    reasons = []
    if out.fell:
        reasons.append(f"fell after {out.strides} of {strides} strides: {out.reason}")
    elif out.strides < strides:
        reasons.append(f"ran {out.strides} of {strides} strides")
    reasons += violations
    saturated = vd.saturation_check(hip_stats)
    if saturated:
        reasons.append(saturated)
    gait = vd.gait_check(out.apexes[1:], vd.design_targets(sheet, ts))
    if not gait["on_designed_gait"]:
        reasons.append(gait["reason"])
    if calibration_problem:
        reasons.append(calibration_problem)
    duration = (out.apex_times[-1] - out.apex_times[0]) if out.strides else 0.0
    motor = {k: v for k, v in spec.drive.to_dict().items()
             if isinstance(v, float) and k in vd.MOTOR_KEYS}  # fmt: skip
    power = vd.electrical(out.t, out.torque, out.speed, hip_stats, out.work, duration, motor,
                          _model_side(sheet))  # fmt: skip
    if power["reason"]:
        reasons.append(power["reason"])
    verdict = vd.verdict(reasons, margins)
    peak_t = margins["torque_peak"]["value"]
    rms_t = margins["torque_rms"]["value"]
    peak_w = margins["speed_peak"]["value"]
    nominal_apex = np.asarray(law.nominal_apex, dtype=float)
    errors = [relative_error(a, nominal_apex) for a in out.apexes[1:]]
    converged_after = None  # the first stride from which every apex is within the bound
    if errors and errors[-1] < CONVERGED_BELOW:
        converged_after = len(errors)
        while converged_after > 1 and errors[converged_after - 2] < CONVERGED_BELOW:
            converged_after -= 1
    result = {
        "design": str(folder),
        **verdict,
        "strides_requested": strides,
        "strides_completed": out.strides,
        "fell": out.fell,
        "reason": out.reason,
        "apex_states": [list(map(float, a)) for a in out.apexes[1:]],
        "start_apex": list(map(float, out.apexes[0])),
        "fixed_point_apex": list(map(float, nominal_apex)),
        "template_apex": list(map(float, np.asarray(template_law.nominal_apex, dtype=float))),
        "apex_error_per_stride": errors,
        "converged_after": converged_after,
        "converged_below": CONVERGED_BELOW,
        "law": law_kind,
        "swing": swing,
        "calibration": calibration.to_dict() if calibration is not None else None,
        "passive_first_stride_error": _first_error(p1, fp.apex),
        "first_stride_error": _first_error(n1, stand_in.nominal_apex),
        "hip_torque_peak": peak_t,
        "hip_torque_rms": rms_t,
        "hip_speed_peak": peak_w,
        "hip_speed_rms": margins["speed_rms"]["value"],
        "hip_torque_applied_peak": max(hip_stats["torque_applied_peak"]),
        "hip": hip_stats,
        "saturated_fraction": hip_stats["saturated_fraction"],
        "limits": limits,
        "within_limits": not violations,
        "limit_violations": violations,
        "on_designed_gait": gait["on_designed_gait"],
        "gait": gait,
        "calibration_ok": not calibration_problem if law_kind_asked == "calibrated" else None,
        "electrical": power,
        "model": _model_side(sheet),
        "energy_per_stride": [float(w) for w in out.work],
        "positive_work_per_stride": [float(w) for w in out.positive_work],
        "template_loss_per_stride": float(en.total_loss * energy_scale),
        "inputs_per_stride": [list(map(float, u)) for u in out.inputs],
        "nominal_inputs": list(map(float, np.asarray(law.nominal_inputs, dtype=float))),
        "controller": law_name,
        "spectral_radius": float(getattr(law, "spectral_radius", math.nan)),
        "torque_sign": list(signs),
        "timestep": machine.dt,
        "steps": out.steps,
        "steps_per_second": out.steps / max(out.wall_time, 1e-9),
        "steps_per_cpu_second": out.steps / max(out.cpu_time, 1e-9),
        "run_time": out.wall_time,
        "controller_time": t_law,
        "leg_mass": spec.leg.mass,
        "leg": spec.leg.to_dict(),
        "rotor_inertia": "catalogue"
        if math.isfinite(spec.drive.rotor_inertia)
        else "not in catalogue",
        "notes": notes,
        "units": "apex states dimensionless (y/l0, theta rad, xdot/sqrt(g l0), thetadot "
        "sqrt(l0/g)); hip torque N m and speed rad/s per physical hip; energy J per stride "
        "(net hip work of the four drives)",
    }
    if figures:
        _figures(folder, out, result, machine, spec)
        _html(folder, result)
        lap("figures_and_report")
    clock.pop("start")
    result["timings"] = clock
    result["total_time"] = time.perf_counter() - t_start
    (folder / "verify.json").write_text(json.dumps(json_safe(result), indent=1, allow_nan=False))
    _record_in_design(folder, result)
    return result


VERDICT_KEY = "mujoco"  # design.json's entry for verify's verdict


def _design_bytes(sheet: dict) -> bytes:
    """design.json's content without verify's own verdict (the calibration cache's key must not
    change when verify records its result there)."""
    rest = {k: v for k, v in sheet.items() if k != VERDICT_KEY}
    return json.dumps(rest, sort_keys=True).encode()


def verdict_record(result: dict) -> dict:
    """What design.json keeps of a verify run: the verdict, its margins and the electrical side."""
    keys = ("passed", "reasons", "margins", "binding", "strides_requested", "strides_completed",
            "fell", "within_limits", "on_designed_gait", "saturated_fraction", "calibration_ok",
            "law", "swing", "controller")  # fmt: skip
    record = {k: result.get(k) for k in keys}
    record["electrical"] = {k: result["electrical"][k] for k in ("mujoco", "model")}
    record["summary"] = vd.summary_line(result)
    return record


def _record_in_design(folder: Path, result: dict) -> None:
    """Write the verdict into DIR/design.json (key ``mujoco``), the rest of the file unchanged."""
    path = folder / "design.json"
    sheet = json.loads(path.read_text())
    sheet[VERDICT_KEY] = verdict_record(result)
    path.write_text(json.dumps(json_safe(sheet), indent=1, allow_nan=False))


def _model_side(sheet: dict) -> dict:
    """The design model's prediction of what the run measures (design.json's sheet)."""
    keys = ("hip_torque_rms", "hip_torque_peak", "hip_speed", "hip_speed_rms",
            "electrical_power", "run_time_100wh")  # fmt: skip
    out = {}
    for k in keys:
        v = sheet.get(k)
        out[k] = float(v) if isinstance(v, int | float) and not isinstance(v, bool) else math.nan
    return out


def _consistency(machine: Machine, spec) -> list[str]:
    """Notes where robot.xml is not the model design.json gives (it may have been edited)."""
    m = machine.m
    pairs = (
        ("mass", float(sum(m.body_mass)), spec.mass, "kg"),
        ("virtual leg stiffness", float(m.jnt_stiffness[m.joint("leg_b").id]),
         spec.virtual_leg_stiffness, "N/m"),
        ("leg length", machine.l0, spec.leg_length, "m"),
        ("gear", float(machine.gear[0]), spec.drive.reduction, ""),
    )  # fmt: skip
    return [
        f"robot.xml's {name} {got:.6g} {unit} is not design.json's {want:.6g} {unit} "
        "(`quadbound mjcf --design DIR` rewrites it)"
        for name, got, want, unit in pairs
        if abs(got - want) > 1e-5 * abs(want)  # robot.xml holds 6 significant digits
    ]


def _first_error(r, apex) -> float:
    if r.strides < 1:
        return math.inf
    return relative_error(r.apexes[1], apex)


# -- figures -----------------------------------------------------------------------------------
def _figures(folder: Path, out, result: dict, machine: Machine, spec) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = ("height y / l0", "pitch theta (rad)", "speed xdot / sqrt(g l0)",
             "pitch rate thetadot sqrt(l0/g)")  # fmt: skip
    apexes = np.asarray(out.apexes, dtype=float).reshape(-1, 4)
    nominal = np.asarray(result["template_apex"])
    fixed = np.asarray(result["fixed_point_apex"])
    mujoco_fp = result.get("calibration") is not None
    fig, axes = plt.subplots(2, 2, figsize=(9, 5.5), sharex=True)
    for k, ax in enumerate(axes.flat):
        ax.plot(np.arange(len(apexes)), apexes[:, k], "o-", ms=3, label="MuJoCo")
        ax.axhline(nominal[k], color="k", ls="--", lw=1, label="template fixed point")
        if mujoco_fp:
            ax.axhline(fixed[k], color="tab:red", ls=":", lw=1.2,
                       label="MuJoCo fixed point (the law's)")  # fmt: skip
        ax.set_ylabel(names[k])
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("apex (stride)")
    axes[0, 0].legend(fontsize=8)
    status = "fell: " + result["reason"] if result["fell"] else "ran all strides"
    fig.suptitle(f"Apex states per stride ({result['strides_completed']} strides, {status}; "
                 f"law: {result['law']}, swing: {result['swing']})", fontsize=10)  # fmt: skip
    fig.tight_layout()
    fig.savefig(folder / FIGURES[0], dpi=90)
    plt.close(fig)

    t = np.asarray(out.t)
    tq = np.asarray(out.torque, dtype=float).reshape(-1, 2)
    sp = np.asarray(out.speed, dtype=float).reshape(-1, 2)
    stance = np.asarray(out.stance, dtype=bool).reshape(-1, 2)
    # the last three strides (the whole run is too dense to read); the peaks are the run's
    times = out.apex_times
    t0 = times[-4] if len(times) > 3 else 0.0
    keep = t >= t0
    t, tq, sp, stance = t[keep], tq[keep], sp[keep], stance[keep]
    lim = result["limits"]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True)
    cmd = np.asarray(out.torque_commanded, dtype=float).reshape(-1, 2)[keep]
    for i, name in enumerate(("back", "front")):
        a1.plot(t, cmd[:, i], lw=1.0, ls="-.", color=("navy", "darkred")[i],
                label=f"{name} commanded")  # fmt: skip
        a1.plot(t, tq[:, i], lw=0.9, color=f"C{i}", label=f"{name} hip")
        line = a2.plot(t, sp[:, i], lw=0.9, color=f"C{i}", label=f"{name} hip")[0]
        a2.fill_between(t, -0.5, 0.5, where=stance[:, i], color=line.get_color(), alpha=0.5,
                        lw=0, label=f"{name} stance")  # fmt: skip
    pairs = ((a1, lim["torque_continuous"], lim["torque_peak"], "N m"),
             (a2, lim["speed_continuous"], lim["speed_peak"], "rad/s"))  # fmt: skip
    for a, cont, peak, unit in pairs:
        for sgn in (1, -1):
            a.axhline(sgn * cont, color="tab:orange", ls="--", lw=1,
                      label=f"continuous {cont:.3g} {unit}" if sgn > 0 else None)  # fmt: skip
            a.axhline(sgn * peak, color="tab:red", ls=":", lw=1.2,
                      label=f"peak {peak:.3g} {unit}" if sgn > 0 else None)  # fmt: skip
        a.grid(alpha=0.3)
        a.legend(fontsize=7, ncol=6, loc="upper center", bbox_to_anchor=(0.5, 1.02))
    a1.set_ylabel("hip torque per physical hip (N m)")
    peak_cmd = max(lim["torque_peak"] * 1.6, 1e-9) if math.isfinite(lim["torque_peak"]) else None
    if peak_cmd is not None and np.abs(cmd).max() > peak_cmd:  # a spike would flatten the rest
        a1.set_ylim(-peak_cmd, peak_cmd)
    a2.set_ylabel("hip speed (rad/s)")
    a2.set_xlabel("time (s)")
    fig.suptitle(f"Hip torque (applied; dash-dot: commanded) and speed per physical hip, the last "
                 f"strides\n(whole run, commanded: peak {result['hip_torque_peak']:.3g} N m, rms "
                 f"{result['hip_torque_rms']:.3g} N m; speed peak {result['hip_speed_peak']:.3g}, "
                 f"rms {result['hip_speed_rms']:.3g} rad/s)", fontsize=10)  # fmt: skip
    fig.tight_layout()
    fig.savefig(folder / FIGURES[1], dpi=90)
    plt.close(fig)

    motor_figure(folder / FIGURES[2], out, result, plt)
    _strip(folder / FIGURES[3], out, machine, plt)
    why = _rendered(folder, out, machine)
    if why:
        result["notes"].append(f"MuJoCo's renderer: {why}; verify_frames.png draws the frames "
                               "from the body poses instead")  # fmt: skip


def _last_strides(out, strides: float = 1.5) -> list:
    """The run's frames (t, qpos) over its last ``strides`` stride times."""
    frames = out.frames
    if not frames:
        return []
    span = (strides * (out.apex_times[-1] - out.apex_times[-2]) if len(out.apex_times) > 1
            else 0.5)  # fmt: skip
    return [f for f in frames if f[0] >= frames[-1][0] - span] or frames


def _rendered(folder: Path, out, machine: Machine) -> str:
    """verify_render.png (10 frames of the last stride and a half) and verify_run.gif (the
    last three strides) by MuJoCo's renderer; "" or why there are none (no headless GL)."""
    from .render import render_frames, save_gif, save_strip

    images, why = render_frames(machine.m, _last_strides(out), count=10)
    if images is None:
        return why
    save_strip(images, folder / FIGURES[4])
    movie, _ = render_frames(machine.m, _last_strides(out, 3.0))
    save_gif(movie, folder / ANIMATION, fps=15.0)  # half speed
    return ""


def motor_figure(path: Path, out, result: dict, plt) -> None:
    """The motor's torque-speed plane (SI, at the motor shaft): the continuous region (the
    continuous torque and speed ratings), the intermittent one (the peak torque under the
    torque-speed line, the intermittent speed), the run's operating points (every sample of the
    last strides, applied; commanded beyond the drive's reach in red) and the RMS and peak
    points of MuJoCo's run and of the design model."""
    mot, lim, model = result["electrical"]["motor"], result["limits"], result.get("model") or {}
    g, n = mot["reduction"], mot["efficiency"]
    to_motor = 1.0 / (g * n)  # hip torque -> motor torque
    tc, tp = lim["torque_continuous"] * to_motor, lim["torque_peak"] * to_motor
    wc, wp = lim["speed_continuous"] * g, lim["speed_peak"] * g
    stall, w0 = mot.get("stall_torque", math.nan) * to_motor, mot.get("no_load_speed", math.nan) * g
    t = np.asarray(out.t)
    times = out.apex_times
    keep = t >= (times[-4] if len(times) > 3 else 0.0)
    tq = np.abs(np.asarray(out.torque, dtype=float).reshape(-1, 2)[keep]) * to_motor
    cmd = np.abs(np.asarray(out.torque_commanded, dtype=float).reshape(-1, 2)[keep]) * to_motor
    sp = np.abs(np.asarray(out.speed, dtype=float).reshape(-1, 2)[keep]) * g
    fig, ax = plt.subplots(figsize=(11, 5.2))
    w_top = np.nanmax([wp, wc, sp.max() if sp.size else 0.0]) * 1.1
    w = np.linspace(0.0, w_top, 400)
    known = math.isfinite(stall) and math.isfinite(w0)
    line = stall * (1.0 - w / w0) if known else np.full_like(w, np.inf)
    inter = np.where(w <= wp, np.minimum(tp, np.maximum(line, 0.0)), 0.0)
    ax.fill_between(w, 0.0, inter, color="tab:orange", alpha=0.18, lw=0,
                    label=f"intermittent: peak {tp:.3g} N m under the motor line, "
                    f"<= {wp:.4g} rad/s")  # fmt: skip
    cont = np.where(w <= wc, np.minimum(tc, inter), 0.0)
    ax.fill_between(w, 0.0, cont, color="tab:green", alpha=0.3, lw=0,
                    label=f"continuous: {tc:.3g} N m, <= {wc:.4g} rad/s")  # fmt: skip
    if np.isfinite(line).any():
        ax.plot(w, line, color="0.4", lw=0.8, ls="--", label="motor torque-speed line")
    ax.plot(sp.ravel(), tq.ravel(), ".", ms=1.5, color="tab:blue", alpha=0.5,
            label="MuJoCo, applied (last strides)")  # fmt: skip
    beyond = cmd > tq + 1e-12
    if beyond.any():
        ax.plot(sp[beyond], cmd[beyond], ".", ms=2.5, color="tab:red",
                label="MuJoCo, commanded beyond the drive")  # fmt: skip
    m = result["margins"]
    ax.plot([m["speed_rms"]["value"] * g], [m["torque_rms"]["value"] * to_motor], "*", ms=13,
            color="tab:blue", mec="k", label="MuJoCo RMS point (commanded torque)")  # fmt: skip
    ax.plot([m["speed_peak"]["value"] * g], [result["hip_torque_applied_peak"] * to_motor], "^",
            ms=9, color="tab:blue", mec="k", label="MuJoCo peaks (applied)")  # fmt: skip
    if math.isfinite(model.get("hip_torque_rms", math.nan)):
        ax.plot([model.get("hip_speed_rms", math.nan) * g], [model["hip_torque_rms"] * to_motor],
                "*", ms=13, color="tab:purple", mec="k", label="model RMS point")  # fmt: skip
        ax.plot([model["hip_speed"] * g], [model["hip_torque_peak"] * to_motor], "^", ms=9,
                color="tab:purple", mec="k", label="model peaks")  # fmt: skip
    top = np.nanmax([tp, tc]) * 1.5
    ax.set_xlim(0.0, w_top)
    ax.set_ylim(0.0, top)
    ax.set_xlabel("motor speed |omega_m| (rad/s)")
    ax.set_ylabel("motor torque |tau_m| (N m)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title(f"The motor's operating points (SI, at the motor shaft): hip torque / (g_p n_g), "
                 f"hip speed x g_p (g_p {g:.4g}, n_g {n:.3g})", fontsize=10)  # fmt: skip
    fig.tight_layout()
    fig.savefig(path, dpi=90, bbox_inches="tight")
    plt.close(fig)


def _strip(path: Path, out, machine: Machine, plt, count: int = 10) -> None:
    """Frames of the last simulated stride(s), drawn from the MuJoCo states."""
    chosen = _last_strides(out)
    if not chosen:
        return
    idx = np.linspace(0, len(chosen) - 1, min(count, len(chosen))).astype(int)
    l0 = machine.l0
    fig, ax = plt.subplots(figsize=(11, 2.8))
    xs = []
    for k, j in enumerate(idx):
        tt, q = chosen[j]
        shade = 0.25 + 0.75 * k / max(len(idx) - 1, 1)
        x, z, th = q[0], q[1], q[2]
        hips = [(x + h * math.cos(th), z + h * math.sin(th)) for h in machine.hx]
        ax.plot([hips[0][0], hips[1][0]], [hips[0][1], hips[1][1]], "-", lw=4,
                color=(0.2, 0.35, 0.7, shade))  # fmt: skip
        for i, (hx, hz) in enumerate(hips):
            gam = q[3 + 2 * i] + th
            lc = machine.l_center + q[4 + 2 * i]
            tx, tz = hx + lc * math.sin(gam), hz - lc * math.cos(gam)
            ax.plot([hx, tx], [hz, tz], "-", lw=1.5, color=(0.1, 0.1, 0.1, shade))
            ax.plot([tx], [tz], "o", ms=3, color=(0.8, 0.3, 0.1, shade))
        xs.append(x)
    ax.axhline(0.0, color="0.4", lw=1)
    ax.set_aspect("equal")
    ax.set_xlim(min(xs) - 1.2 * l0, max(xs) + 1.2 * l0)
    ax.set_ylim(-0.1 * l0, 1.6 * l0)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_title("The robot in MuJoCo: frames of its last stride(s), light to dark in time "
                 "(a swinging toe below the ground: its contact is off, as a folded leg)",
                 fontsize=9)  # fmt: skip
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


# -- report --------------------------------------------------------------------------------
def _row_value(x, unit="", digits=4) -> str:
    try:
        x = float(x)
    except (TypeError, ValueError):
        return str(x)
    return "n/a" if not math.isfinite(x) else f"{x:.{digits}g}{' ' + unit if unit else ''}"


def _left(use) -> str:
    if not (isinstance(use, int | float) and math.isfinite(use)):
        return "n/a"
    return f"{1 - use:.0%} left" if use <= 1 else f"{use - 1:.0%} OVER"


def verdict_rows(result: dict) -> list[tuple[str, str, str, str]]:
    """(quantity, MuJoCo, the design model's prediction, rating) for the report's table."""
    r, m, model = result, result["margins"], result.get("model") or {}
    el = result["electrical"]
    run_el, mod_el, mot = el["mujoco"], el.get("model") or {}, el["motor"]
    rows = []
    names = {"torque_rms": ("RMS hip torque (commanded)", "hip_torque_rms"),
             "torque_peak": ("Peak hip torque (commanded)", "hip_torque_peak"),
             "speed_rms": ("RMS hip speed", "hip_speed_rms"),
             "speed_peak": ("Peak hip speed", "hip_speed")}  # fmt: skip
    for check, (label, key) in names.items():
        g = m[check]
        rows.append((label, f"{_row_value(g['value'], g['unit'])} ({_left(g['use'])})",
                     _row_value(model.get(key), g["unit"]),
                     f"{_row_value(g['limit'], g['unit'])} "
                     f"({'continuous' if 'rms' in check else 'peak'})"))  # fmt: skip
    sat = r["saturated_fraction"]
    rows.append(("Steps at a drive limit (back / front hip)",
                 f"{sat[0]:.2%} / {sat[1]:.2%}", "0 (the model is not clipped)",
                 f"at most {vd.SATURATED_MAX:.0%}"))  # fmt: skip
    gait = r["gait"]
    for name, label in (("apex_height", "Apex height y/l0"), ("froude", "Froude number"),
                        ("pitch_rate", "Apex pitch rate (sqrt(l0/g))")):  # fmt: skip
        tol = gait["tolerance"][name]
        rows.append(
            (
                f"{label}, last {gait['strides']} strides",
                _row_value(gait["settled"].get(name)),
                f"{_row_value(gait['targets'][name])} (the design's target)",
                f"within {tol:.0%}" if vd.GAIT_RELATIVE[name] else f"within {tol:g}",
            )
        )
    rows += [
        ("Motor current RMS / peak", f"{_row_value(run_el['current_rms'])} / "
         f"{_row_value(run_el['current_peak'], 'A')}",
         f"{_row_value(mod_el.get('current_rms'))} / {_row_value(mod_el.get('current_peak'), 'A')}",
         f"k_t {_row_value(mot['torque_constant'], 'N m/A')}"),
        ("Voltage needed (k_e omega + R I)", _row_value(run_el["voltage_needed"], "V"),
         _row_value(mod_el.get("voltage_needed"), "V") + " (both peaks at once)",
         f"{_row_value(mot['voltage'], 'V')} nominal"),
        ("Electrical power, four motors", _row_value(run_el["electrical_power"], "W")
         + f" (mech. {_row_value(run_el['mechanical_power'], 'W')}, I^2R "
           f"{_row_value(run_el['copper_loss'], 'W')})",
         _row_value(mod_el.get("electrical_power"), "W"), ""),
        ("Run time per 100 Wh", _row_value(run_el["run_time_100wh"], "min"),
         _row_value(mod_el.get("run_time_100wh"), "min"), ""),
    ]  # fmt: skip
    return rows


def section_html(folder: Path, result: dict) -> str:
    """The report's "Run in MuJoCo" section for the verify ``result`` in ``folder``."""
    r = result
    verdict = vd.summary_line(r)
    loss = r["template_loss_per_stride"]
    work = r["energy_per_stride"]
    rows = [
        ("Stride law", r["controller"]),
        ("Stride law; swing servo", f"{r.get('law', '')}; {r.get('swing', '')}"),
        ("Strides run", f"{r['strides_completed']} of {r['strides_requested']}"
         + (f" (fell: {r['reason']})" if r["fell"] else "")),
        ("Apex error to the law's fixed point, stride 10 / last",
         f"{_at(r['apex_error_per_stride'], 9):.3g} / {_at(r['apex_error_per_stride'], -1):.3g}"
         + (f" (within {r['converged_below']:g} from stride {r['converged_after']})"
            if r.get("converged_after") else "")),
        ("Timestep", f"{r['timestep']:.3g} s ({r['steps_per_second']:.3g} steps/s)"),
        ("Passive first stride, error vs the template", f"{r['passive_first_stride_error']:.3g}"),
        ("First stride with the nominal inputs, error", f"{r['first_stride_error']:.3g}"),
        ("Hip work per stride (mean) / template loss",
         f"{np.mean(work) if work else float('nan'):.4g} / {loss:.4g} J"),
        ("Leg mass per virtual leg; rotor inertia",
         f"{r['leg_mass']:.3g} kg; {r['rotor_inertia']}"),
    ]  # fmt: skip
    table = "".join(f"<tr><th>{html.escape(a)}</th><td>{html.escape(b)}</td></tr>" for a, b in rows)
    checks = "".join(
        "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>"
        for row in verdict_rows(r)
    )
    checks = ("<table id='mujoco-checks'><thead><tr><th>quantity</th><th>MuJoCo</th>"
              "<th>design model (the sheet)</th><th>rating / target</th></tr></thead>"
              f"<tbody>{checks}</tbody></table>")  # fmt: skip
    reasons = "".join(f"<li>{html.escape(x)}</li>" for x in r["reasons"])
    reasons = f"<ul id='mujoco-reasons'>{reasons}</ul>" if reasons else ""
    imgs = []
    for name in (*FIGURES, ANIMATION):
        p = folder / name
        if p.is_file():
            data = base64.b64encode(p.read_bytes()).decode()
            kind = "gif" if name.endswith(".gif") else "png"
            imgs.append(
                f"<figure><img src='data:image/{kind};base64,{data}' alt='{name}' "
                f"style='max-width:100%'><figcaption>{name}</figcaption></figure>"
            )
    cls = "passed" if r["passed"] else "failed"
    return (
        f"{SECTION_START}\n<section id='mujoco'><h2>Run in MuJoCo</h2>"
        f"<p class='verdict {cls}'><b>{html.escape(verdict)}.</b></p>{reasons}"
        "<p>The robot of robot.xml (MJCF) from the template's "
        "apex, the swing servo in flight (the design's minimum-jerk swing), the stride law at "
        "each apex (by default the LQR calibrated on MuJoCo's own stride map) "
        "(<code>quadbound verify</code>; numbers in verify.json). The torques are those "
        "commanded, before the drive's limits clip them.</p>"
        f"{checks}<table>{table}</table>{''.join(imgs)}</section>\n{SECTION_END}\n"
    )


def _at(xs, k) -> float:
    try:
        return float(xs[k])
    except IndexError:
        return math.nan


def _html(folder: Path, result: dict) -> None:
    """Splice the run into DIR/index.html: its section (before </body>), the verdict in the
    summary box and in the title (between the report's markers; a page without them gets the
    box after its first heading)."""
    index = folder / "index.html"
    if not index.is_file():
        return
    text = index.read_text()
    a, b = text.find(SECTION_START), text.find(SECTION_END)
    if a >= 0 and b > a:  # replace an earlier run's section
        text = text[:a] + text[b + len(SECTION_END) :].lstrip("\n")
    section = section_html(folder, result)
    k = text.lower().rfind("</body>")
    text = text[:k] + section + text[k:] if k >= 0 else text + section
    box = verdict_box(vd.summary_line(result), result["passed"])
    text, found = between(text, VERDICT_START, VERDICT_END, box)
    if not found:  # an older page: the box after its first heading
        h = text.find("</h1>")
        at = h + len("</h1>") if h >= 0 else text.lower().find("<body>") + len("<body>")
        text = text[:at] + box + text[at:]
    text, _ = between(text, TITLE_START, TITLE_END, title_verdict(result["passed"]))
    text = re.sub(r"<title>(.*?)(?: \((?:passed|FAILED) in MuJoCo\))?</title>",
                  lambda mt: f"<title>{mt.group(1)} ("
                  f"{'passed' if result['passed'] else 'FAILED'} in MuJoCo)</title>",
                  text, count=1, flags=re.S)  # fmt: skip
    if "verdict.passed{" not in text:
        h = text.lower().find("</head>")
        text = text[:h] + VERDICT_CSS + text[h:] if h >= 0 else VERDICT_CSS + text
    index.write_text(text)


__all__ = ["TIMESTEP", "section_html", "title_verdict", "verdict_box", "verify"]
