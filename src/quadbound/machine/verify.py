"""``quadbound verify DIR``: run the designed robot in MuJoCo for N strides.

From DIR/design.json (the sheet) and DIR/robot.xml (written from it when missing): the gait is
solved again (find_gait on the sheet's shape and targets), its energetics give the nominal hip
torque, and the stride law is ``quadbound.control.stride_controller`` when that package is
installed (imported lazily), else the open-loop stand-in (the nominal inputs at every apex:
the passive touchdown angles and the design's hip torque). The robot starts at the law's nominal
apex with its touchdown angles and runs ``strides`` strides (run.run). Written: DIR/verify.json,
the figures of verify_figures.py (apexes, hip torque and speed, the motor's torque-speed plane,
the frames drawn and rendered, the run's GIF), and its verdict and "Run in MuJoCo" section on
the report's page (DIR/page.json, index.html rendered again; verify_report.py), or a note where
DIR has no page.

Limits are per PHYSICAL hip at the gearhead output (quadbound.robot.DriveRatings.limits):
continuous torque (the motor's continuous rating x g_p x n_g, at most the gearhead's), peak
torque (stall x g_p x n_g, at most the gearhead's intermittent rating), speed (the gearhead's
max input speed / g_p, at most the motor's no-load speed / g_p). ``within_limits``: peak
|torque| <= peak torque, rms torque <= continuous torque, peak |speed| <= speed limit.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from enum import StrEnum
from pathlib import Path
from typing import Any

import numpy as np

from .. import defaults
from ..errors import ParameterError, check_member
from ..numerics import leg_pair
from ..robot.build import description_of, read_design
from ..robot.build import sheet_number as _float
from ..robot.description import HipLimits
from ..robot.template import template_law, template_swing
from ..serialize import write_json
from . import verdict as vd
from .mjcf import MODELS, TIMESTEP, write_mjcf
from .model import Machine, relative_error
from .model3d import Machine3D, perturbed, snapshot_from_planar
from .run import FlightServo, OpenLoop, run
from .servo import Timing
from .verify3d import (
    LATERAL_KEYS,
    basin_robot,
    basin_starts,
    calibrate_3d,
    compiled_3d,
    lateral_laws,
    lateral_metrics,
    law_gains,
)
from .verify_figures import figures as _figures
from .verify_records import (
    SWING_REFERENCE,
    VERDICT_KEY,
    VERDICT_KEY_3D,
    consistency,
    design_bytes,
    model_side,
    record_in_design,
)
from .verify_report import write_section as _html
from .verify_result import VerifyResult


class VerifyLaw(StrEnum):
    """The stride law verify runs (its ``law_kind``). ``MACHINE``: the whole-state LQR on the
    machine model's orbit at the design's leg mass under the drive's limits (robot/gait.py),
    the run started in the orbit's state (machine/state.py); ``CALIBRATED``: the LQR on
    MuJoCo's own stride map (calibrate.py); ``TEMPLATE``: quadbound.control's law on the
    template's map. Where one fails verify falls back to the next (a reason of the verdict)."""

    MACHINE = "machine"
    CALIBRATED = "calibrated"
    TEMPLATE = "template"


DEFAULT_LAW = VerifyLaw.MACHINE
GIVEN_LAW = "given"  # verify.json's ``law`` for a law object passed as ``law``
CONVERGED_BELOW = 1e-2  # apex error to the law's fixed point (relative, inf-norm)


def nominal_law(fixed_point, losses, energetics) -> OpenLoop:
    """The open-loop stand-in: the template's nominal law (robot.template.template_law) held."""
    law = template_law(fixed_point, losses, energetics)
    return OpenLoop(law.inputs, law.apex, law.spectral_radius, law.torque_sign, law.source)


def _stride_law(fixed_point, losses, energetics, torque_limit: float):
    """quadbound.control's stride law (imported when a run needs it) and the open-loop
    stand-in (the template's nominal law)."""
    from quadbound.control import stride_controller

    stand_in = nominal_law(fixed_point, losses, energetics)
    law = stride_controller(fixed_point, losses, torque_limit=torque_limit)
    status = getattr(law, "status", "ok")
    return law, stand_in, f"quadbound.control.stride_controller ({status})"


def template_timing(shape, apex, inputs, time_scale: float) -> Timing:
    """The template's swing (robot.template.template_swing) in SI."""
    sw = template_swing(shape, apex, inputs)
    return Timing(
        leg_pair(np.array(sw.swing_time) * time_scale),
        sw.theta_touchdown,
        leg_pair(np.array(sw.apex_to_touchdown) * time_scale),
    )


def _machine_law(
    spec, fixed_point, hip: HipLimits, machine: Machine, stride_time: float, start=None
):
    """(orbit, law, Timing, snapshot): the machine model's orbit of ``spec`` at its leg mass
    under the hips' limits ``hip`` (robot/gait.py; Newton from ``start``, the design's orbit
    of this robot, where given), its whole-state LQR, the swing timing of its inputs (SI) and
    MuJoCo's start in the orbit's apex state (machine/state.py)."""
    from ..robot import _layout as lay
    from ..robot.gait import full_state_lqr, machine_gait
    from .state import snapshot_from_state

    orbit = machine_gait(spec, fixed_point, limits=hip, guess=start)
    law = full_state_lqr(orbit) if orbit.ok else None
    ts = machine.ts
    u = orbit.inputs
    timing = Timing(
        leg_pair(u[[lay.I_TSWB, lay.I_TSWF]] * ts), leg_pair(u[[lay.I_THB, lay.I_THF]]), (0.0, 0.0)
    )
    snapshot = snapshot_from_state(machine, orbit.state, stride_time=stride_time) if law else None
    return orbit, law, timing, snapshot


def _orbit_record(orbit, spec) -> dict:
    """The machine model's orbit for verify.json: its record (robot/gait.py, dimensionless,
    per virtual leg) and its stride's demand on a PHYSICAL hip (robot/gait.HipDemand) in N m,
    rad/s and W (``demand_si``)."""
    out = orbit.to_dict()
    if orbit.demand is not None:
        out["demand_si"] = orbit.demand.si(spec.mass, spec.leg_length, spec.gravity)
    return out


def verify(
    folder,
    strides: int = defaults.VERIFY_STRIDES,
    *,
    timestep: float | None = None,
    figures: bool = True,
    law=None,
    law_kind: VerifyLaw | str | None = None,
    swing: FlightServo | str = FlightServo.PROFILE,
    cache: bool = True,
    model: str = "planar",
    perturbation: dict | None = None,
    basin: bool = False,
    abduction: bool = False,
) -> VerifyResult:
    """Run the design in DIR for ``strides`` strides; returns the result, written as verify.json
    (its ``to_dict()``).

    ``model``: "planar" (robot.xml, two virtual legs) or "3d" (robot3d.xml, four legs, roll and
    yaw free: verify3d.json): the 3-D robot runs the planar robot's law (on its planar view,
    Machine3D.planar_view), each pair of legs the virtual leg's inputs (touchdown angle, half its
    stance torque each), started in the state of the planar orbit's or run's apex
    (model3d.snapshot_from_planar) with ``perturbation``
    (its roll, yaw rate, lateral speed) added; its lateral state is measured (roll_max_deg,
    yaw_drift_deg, lateral_drift_m) and |roll|, |yaw drift| <= LATERAL_LIMIT_DEG
    are part of the verdict. ``basin`` (3-D): the run again from each of BASIN's starts
    (``basin`` in verify3d.json; not part of the verdict).

    ``law_kind``: a VerifyLaw or its name; MACHINE by default, CALIBRATED with ``abduction``
    (whose drives the planar machine model does not carry; the 3-D robot's law calibrated
    again on its own map); ignored when a ``law`` is given (verify.json's law "given").
    ``swing``: the flight servo, a run.FlightServo or its name ("profile", the design's
    minimum-jerk swing; "hold", the leg's absolute angle held).
    ``cache``: the calibration is stored in DIR/verify_calibration.json, keyed by a hash of
    robot.xml, design.json and the settings, and reused while they are unchanged."""
    import quadbound as qb

    t_start = time.perf_counter()
    clock = {"start": t_start}

    def lap(name):
        now = time.perf_counter()
        clock[name] = now - clock["start"]
        clock["start"] = now

    if model not in MODELS:
        raise ParameterError(f"model = {model!r} is invalid: it must be one of {MODELS}")
    abducted = model == "3d" and abduction  # the machine model has no abduction drives
    if law_kind is None:
        law_kind = VerifyLaw.CALIBRATED if abducted else DEFAULT_LAW
    kind: VerifyLaw | None = check_member("law", law_kind, VerifyLaw)
    if kind is VerifyLaw.MACHINE and abducted:
        raise ParameterError(
            "law = 'machine' with the abduction drives: the machine model's "
            "orbit is the planar robot's, without their mass at the hips; "
            "use law = 'calibrated'"
        )
    swing = check_member("swing", swing, FlightServo)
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
    notes += consistency(machine, spec)
    three_d = model == "3d"
    if three_d:
        machine_3d = compiled_3d(folder, spec, options, notes, abduction)
    l0, g, m = spec.leg_length, spec.gravity, spec.mass
    ts = math.sqrt(l0 / g)
    energy_scale = m * g * l0
    shape = qb.Shape(_float(sheet, "r"), _float(sheet, "p"), _float(sheet, "j"))
    fp = qb.find_gait(
        shape,
        _float(sheet, "apex_height") / l0,
        _float(sheet, "froude"),
        _float(sheet, "pitch_rate") * ts,
    )
    if not fp.ok:
        raise RuntimeError(f"the design's gait is not found again: {fp.message}")
    losses = spec.losses
    en = qb.energetics(fp, losses)
    lap("model_and_gait")
    limits = spec.drive.limits()
    hip = spec.drive.hip_limits()
    t_law = time.perf_counter()
    torque_limit = hip.peak_torque / energy_scale
    if law is None:
        law, stand_in, law_name = _stride_law(fp, losses, en, torque_limit)
    else:
        stand_in, law_name = nominal_law(fp, losses, en), type(law).__name__
        kind = None  # the given law, run as it is
    template_law = law
    kind_asked = kind
    problems: list[str] = []  # the law's: each a reason of the verdict
    signs = tuple(float(s) for s in (getattr(law, "torque_sign", None) or stand_in.torque_sign))
    T = fp.stride_time
    timing = template_timing(shape, law.nominal_apex, law.nominal_inputs, ts)
    calibration = None
    orbit, resume = None, None
    if kind is VerifyLaw.MACHINE:
        from ..robot.gait import ORBIT_KEY, orbit_from_record

        start_orbit = orbit_from_record(sheet.get(ORBIT_KEY))
        if sheet.get(ORBIT_KEY) is not None and start_orbit is None:
            notes.append(
                f"design.json's {ORBIT_KEY} does not fit this machine model: its orbit "
                "solved from the template's start"
            )
        orbit, full_law, orbit_timing, resume = _machine_law(spec, fp, hip, machine, T, start_orbit)
        if orbit.ok and full_law.spectral_radius < 1.0:
            law, timing, signs = full_law, orbit_timing, full_law.torque_sign
            law_name = (
                f"whole-state LQR on the machine model's orbit at legs "
                f"{orbit.leg_mass:.3g} of the robot each (residual {orbit.residual:.2g},"
                f" closed-loop radius {full_law.spectral_radius:.3g})"
            )
        else:
            why = (
                orbit.status
                if not orbit.ok
                else (f"its whole-state LQR's closed-loop radius is {full_law.spectral_radius:.3g}")
            )
            problems.append(
                f"the machine model's orbit failed ({why}): the calibrated law was run instead"
            )
            kind, resume = VerifyLaw.CALIBRATED, None
            law_name += "; machine model's orbit FAILED"
    if kind is VerifyLaw.CALIBRATED and hasattr(law, "linearisation"):
        from . import calibrate as cb

        key = cb.cache_key(
            SWING_REFERENCE,
            xml.read_bytes(),
            design_bytes(sheet),
            swing,
            list(signs),
            T,
            repr(hip),
        )
        calibration = None
        if cache:
            calibration = cb.load(folder / cb.CACHE, key, law, torque_limit=torque_limit)
        if calibration is None:
            try:
                calibration = cb.calibrate(
                    machine, law, hip, signs, T, timing, torque_limit=torque_limit, swing=swing
                )
            except (RuntimeError, ValueError, np.linalg.LinAlgError) as exc:
                problems.append(
                    f"the calibration on MuJoCo's stride map failed ({exc}): the "
                    "template's law was run instead"
                )
                kind = VerifyLaw.TEMPLATE
                law_name += "; calibration FAILED, the template's law run"
            else:
                if cache:
                    cb.save(calibration, folder / cb.CACHE, key)
    if calibration is not None:
        law, timing = calibration.law, calibration.timing
        converged = bool(np.max(np.abs(calibration.residual)) < 5.0 * cb.TOL)
        if not converged:
            problems.append(
                f"the calibration did not converge: its fixed point's residual "
                f"{np.max(np.abs(calibration.residual)):.3g} is above 5 x its "
                f"tolerance {cb.TOL:g}"
            )
        how = "cached" if calibration.cached else f"{calibration.strides} MuJoCo strides"
        res = float(np.max(np.abs(calibration.residual)))
        law_name = f"LQR on MuJoCo's stride map (residual {res:.2g}, {how}; {law.status})"
        if not converged:
            law_name += "; calibration NOT CONVERGED"
    elif kind is VerifyLaw.CALIBRATED and not problems:
        problems.append(
            "no calibration on MuJoCo's stride map: the stride law has no "
            "linearisation to start from; the open-loop stand-in was run"
        )
        kind = VerifyLaw.TEMPLATE
    t_law = time.perf_counter() - t_law
    lap("stride_law")
    common: dict[str, Any] = dict(stride_time=T, timing=timing, swing=swing)

    if not three_d:  # the first stride, passive (hip torque off) and with the nominal
        # inputs, from the fixed point
        passive = OpenLoop(np.array([fp.gamma_back, fp.gamma_front, 0.0]), fp.apex)
        p1 = run(machine, passive, 1, hip, signs, hip_torque_on=False, **common)
        n1 = run(machine, stand_in, 1, hip, signs, **common)
        lap("first_strides")

    # the template's apex; with the calibrated law the legs, contacts and servos as they are at
    # an apex of MuJoCo's orbit (from rest at the touchdown angles the legs' first swing jolts
    # the body: measured, the run from there falls within three strides)
    start: np.ndarray | None = np.asarray(template_law.nominal_apex, dtype=float)
    if calibration is not None:
        resume = calibration.snapshot
    if kind is VerifyLaw.MACHINE:
        start = None  # the orbit's own apex state, legs and servos included
    basin_rows, lateral_laws_used, calibration_3d = [], {}, None
    robot: Machine | Machine3D = machine  # the robot run: the planar one or the 3-D one
    if three_d:
        if resume is None:  # the planar run's first apex is the state to start from
            resume = run(machine, law, 1, hip, signs, first_apex=start, **common).snapshot
        if resume is None:
            raise RuntimeError(
                "the planar robot's first stride failed: no apex state to start the 3-D robot from"
            )
        resume = snapshot_from_planar(machine, resume, machine_3d)
        robot, hip = machine_3d, spec.drive.hip_limits(drives=1)
        stance_time = T * ts - float(np.mean(timing.swing_time))
        lateral_laws_used = lateral_laws(machine_3d, stance_time, T * ts)
        if calibration is not None:  # the law calibrated again, on the 3-D robot's own map
            calibration_3d = calibrate_3d(
                folder,
                machine_3d,
                law,
                hip,
                signs,
                T,
                timing,
                resume,
                lateral_laws_used,
                torque_limit,
                swing,
                cache,
                sheet,
            )
            law, timing, resume = calibration_3d.law, calibration_3d.timing, calibration_3d.snapshot
            common["timing"] = timing
            res_3d = float(np.max(np.abs(calibration_3d.residual)))
            if not res_3d < 5.0 * cb.TOL:
                problems.append(
                    f"the calibration on the 3-D robot's map did not converge: "
                    f"residual {res_3d:.3g} above 5 x its tolerance "
                    f"{cb.TOL:g}"
                )
            how = "cached" if calibration_3d.cached else f"{calibration_3d.strides} strides"
            law_name += (
                f"; calibrated again on the 3-D robot's map (residual "
                f"{np.max(np.abs(calibration_3d.residual)):.2g}, {how})"
            )
        lap("calibration_3d")
        snapshot_3d = resume
        resume = perturbed(machine_3d, snapshot_3d, **(perturbation or {}))
    out = run(
        robot,
        law,
        strides,
        hip,
        signs,
        first_apex=start,
        resume=resume,
        **common,
        **lateral_laws_used,
    )
    lap("run")
    if three_d and basin:
        for name, push in basin_starts(machine_3d.vs, T * ts).items():
            robot_b, rest = basin_robot(machine_3d, push)
            state = perturbed(robot_b, snapshot_3d, **rest)
            b = run(
                robot_b,
                law,
                strides,
                hip,
                signs,
                first_apex=start,
                resume=state,
                **common,
                **lateral_laws_used,
            )
            metrics = {k: lateral_metrics(b)[k] for k in LATERAL_KEYS}
            basin_rows.append(
                {
                    "start": name,
                    **push,
                    "strides": b.strides,
                    "fell": b.fell,
                    "reason": b.reason,
                    **metrics,
                    "hip_torque_peak": max(b.hip["torque_commanded_peak"]),
                    "hip_torque_applied_peak": max(b.hip["torque_applied_peak"]),
                }
            )
        lap("basin")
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
    saturated = vd.saturation_check(hip_stats, names=robot.legs if three_d else ("back", "front"))
    if saturated:
        reasons.append(saturated)
    gait = vd.gait_check(out.apexes[1:], vd.design_targets(sheet, ts))
    if not gait["on_designed_gait"]:
        reasons.append(gait["reason"])
    reasons += problems
    duration = (out.apex_times[-1] - out.apex_times[0]) if out.strides else 0.0
    motor = {
        k: v for k, v in spec.drive.to_dict().items() if isinstance(v, float) and k in vd.MOTOR_KEYS
    }
    power = vd.electrical(
        out.t,
        out.torque,
        out.speed,
        hip_stats,
        out.work,
        duration,
        motor,
        model_side(sheet),
        motors_per_hip=robot.hips_per_leg,
    )
    if power["reason"]:
        reasons.append(power["reason"])
    lateral = lateral_metrics(out) if three_d else {}
    reasons += lateral.pop("reasons", [])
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
    result = VerifyResult(
        design=str(folder),
        **verdict,
        strides_requested=strides,
        strides_completed=out.strides,
        fell=out.fell,
        reason=out.reason,
        apex_states=[list(map(float, a)) for a in out.apexes[1:]],
        start_apex=list(map(float, out.apexes[0])),
        fixed_point_apex=list(map(float, nominal_apex)),
        template_apex=list(map(float, np.asarray(template_law.nominal_apex, dtype=float))),
        apex_error_per_stride=errors,
        converged_after=converged_after,
        converged_below=CONVERGED_BELOW,
        apex_error_band=vd.error_band(errors),
        law=GIVEN_LAW if kind is None else str(kind),
        swing=str(swing),
        calibration=calibration.to_dict() if calibration is not None else None,
        machine_orbit=_orbit_record(orbit, spec) if orbit is not None else None,
        passive_first_stride_error=None if three_d else _first_error(p1, fp.apex),
        first_stride_error=None if three_d else _first_error(n1, stand_in.nominal_apex),
        hip_torque_peak=peak_t,
        hip_torque_rms=rms_t,
        hip_speed_peak=peak_w,
        hip_speed_rms=margins["speed_rms"]["value"],
        hip_torque_applied_peak=max(hip_stats["torque_applied_peak"]),
        hip=hip_stats,
        saturated_fraction=hip_stats["saturated_fraction"],
        limits=limits,
        within_limits=not violations,
        limit_violations=violations,
        on_designed_gait=gait["on_designed_gait"],
        gait=gait,
        calibration_ok=not problems
        if kind_asked in (VerifyLaw.CALIBRATED, VerifyLaw.MACHINE)
        else None,
        electrical=power,
        model=model_side(sheet),
        energy_per_stride=[float(w) for w in out.work],
        positive_work_per_stride=[float(w) for w in out.positive_work],
        template_loss_per_stride=float(en.total_loss * energy_scale),
        inputs_per_stride=[list(map(float, u)) for u in out.inputs],
        nominal_inputs=list(map(float, np.asarray(law.nominal_inputs, dtype=float))),
        controller=law_name,
        spectral_radius=float(getattr(law, "spectral_radius", math.nan)),
        torque_sign=list(signs),
        timestep=robot.dt,
        steps=out.steps,
        steps_per_second=out.steps / max(out.wall_time, 1e-9),
        steps_per_cpu_second=out.steps / max(out.cpu_time, 1e-9),
        run_time=out.wall_time,
        controller_time=t_law,
        leg_mass=spec.leg.mass,
        leg=spec.leg.to_dict(),
        rotor_inertia="catalogue"
        if math.isfinite(spec.drive.rotor_inertia)
        else "not in catalogue",
        notes=notes,
        robot_model=model,
        lateral=lateral,
        three_d={
            "perturbation": perturbation or {},
            "basin": basin_rows,
            "abduction": abduction,
            "lateral_laws": {k: law_gains(v) for k, v in lateral_laws_used.items()},
            "calibration_3d": calibration_3d.to_dict() if calibration_3d else None,
        }
        if three_d
        else {},
    )
    if figures and three_d:
        from .verify3d_figures import figures as _figures_3d
        from .verify3d_report import write_section as _html_3d

        _figures_3d(folder, out, result.to_dict(), robot)
        result = _noted(result, _html_3d(folder, result.to_dict()))
        lap("figures_and_report")
    elif figures:
        _figures(folder, out, result.to_dict(), machine, spec)
        result = _noted(result, _html(folder, result.to_dict()))
        lap("figures_and_report")
    clock.pop("start")
    result = replace(result, timings=clock, total_time=time.perf_counter() - t_start)
    write_json(folder / RESULTS[model], result.to_dict())
    record_in_design(folder, result, VERDICT_KEY if not three_d else VERDICT_KEY_3D)
    return result


RESULTS = {"planar": "verify.json", "3d": "verify3d.json"}


def _noted(result: VerifyResult, note: str | None) -> VerifyResult:
    """``result`` with ``note`` (the report page's, where it was not updated) among its notes."""
    return result if note is None else replace(result, notes=[*result.notes, note])


def _first_error(r, apex) -> float:
    if r.strides < 1:
        return math.inf
    return relative_error(r.apexes[1], apex)


__all__ = ["TIMESTEP", "VerifyResult", "verify"]
