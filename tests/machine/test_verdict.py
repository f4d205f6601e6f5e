"""The verdict of a MuJoCo run (machine/verdict.py): the drive's four ratings on the commanded
torque, saturation, the designed gait, the electrical side, and a failed calibration as a
reason. Each check is shown failing where it must."""

import json
import math

import numpy as np
import pytest

from quadbound.machine import verdict as vd
from quadbound.machine.mjcf import write_design_mjcf
from quadbound.machine.model import Machine
from quadbound.machine.run import OpenLoop, run
from quadbound.machine.verify import verify
from quadbound.robot.build import description_of, read_design

from .conftest import write_page

LIMITS = {"torque_continuous": 1.4, "torque_peak": 3.5, "speed_continuous": 13.0,
          "speed_peak": 23.6}  # fmt: skip


def stats(rms=1.0, peak=2.0, speed_rms=5.0, speed_peak=15.0, saturated=(0.0, 0.0)):
    return {
        "steps": 1000,
        "saturated_fraction": list(saturated),
        "torque_commanded_peak": [peak, 0.5 * peak],
        "torque_commanded_rms": [rms, 0.5 * rms],
        "torque_applied_peak": [min(peak, 3.5), 0.5 * peak],
        "torque_applied_rms": [rms, 0.5 * rms],
        "speed_peak": [0.5 * speed_peak, speed_peak],
        "speed_rms": [0.5 * speed_rms, speed_rms],
    }


def test_within_the_four_ratings():
    margins, violations = vd.drive_checks(stats(), LIMITS)
    assert violations == []
    assert margins["torque_rms"]["use"] == pytest.approx(1.0 / 1.4)
    assert margins["torque_peak"]["margin"] == pytest.approx(1 - 2.0 / 3.5)
    assert margins["speed_rms"]["value"] == 5.0 and margins["speed_peak"]["value"] == 15.0


@pytest.mark.parametrize(
    "change, check, words",
    [
        (dict(rms=1.5), "torque_rms", "rms hip torque 1.5 N m > continuous limit 1.4"),
        (dict(peak=9.9), "torque_peak", "peak hip torque 9.9 N m > peak limit 3.5"),
        (dict(speed_rms=13.5), "speed_rms", "rms hip speed 13.5 rad/s > continuous speed"),
        (dict(speed_peak=24.0), "speed_peak", "peak hip speed 24 rad/s > intermittent speed"),
    ],
)
def test_each_rating_can_fail(change, check, words):
    margins, violations = vd.drive_checks(stats(**change), LIMITS)
    assert len(violations) == 1 and violations[0].startswith(words), violations
    assert margins[check]["margin"] < 0


def test_the_peak_speed_goes_against_the_intermittent_speed_the_rms_against_the_continuous():
    # 15 rad/s peak is over the continuous 13 and within the intermittent 23.6: passes
    _, violations = vd.drive_checks(stats(speed_peak=15.0, speed_rms=12.0), LIMITS)
    assert violations == []


def test_an_unknown_rating_is_not_checked_and_missing_keys_are_refused():
    margins, violations = vd.drive_checks(stats(rms=5.0), {**LIMITS, "torque_continuous": math.nan})
    assert violations == [] and math.isnan(margins["torque_rms"]["use"])
    with pytest.raises(KeyError, match="speed_continuous"):
        vd.drive_checks(stats(), {k: v for k, v in LIMITS.items() if k != "speed_continuous"})


def test_saturation():
    assert vd.saturation_check(stats(saturated=(0.0, 0.019))) == ""
    reason = vd.saturation_check(stats(saturated=(0.0, 0.046)))
    assert reason.startswith("saturated") and "front hip's in 4.6%" in reason
    assert "back" not in reason


TARGETS = {"apex_height": 1.2, "froude": 1.5, "pitch_rate": 1.0}


def apexes(y=1.2, xdot=1.5, thetadot=1.0, n=8):
    return [[y, 0.05, xdot, thetadot]] * n


def test_on_the_designed_gait():
    g = vd.gait_check(apexes(1.201, 1.502, 0.997), TARGETS)
    assert g["on_designed_gait"] and g["reason"] == ""
    assert g["settled"]["apex_height"] == pytest.approx(1.201)


@pytest.mark.parametrize(
    "orbit, words",
    [  # the 20 kg run of issue 23: another orbit, each of its numbers off
        (dict(y=1.088), "apex height 1.088 against the design's 1.2"),
        (dict(xdot=1.60), "froude 1.6 against the design's 1.5"),
        (dict(thetadot=0.78), "pitch rate 0.78 against the design's 1"),
    ],
)
def test_another_orbit_fails(orbit, words):
    g = vd.gait_check(apexes(**orbit), TARGETS)
    assert not g["on_designed_gait"]
    assert g["reason"].startswith("off the designed gait") and words in g["reason"]


def test_a_settled_mean_on_target_is_not_enough():
    # alternating apexes whose mean is the target: not on the gait
    a = [[1.2 + (0.1 if k % 2 else -0.1), 0.0, 1.5, 1.0] for k in range(10)]
    assert not vd.gait_check(a, TARGETS)["on_designed_gait"]
    assert not vd.gait_check(apexes(n=3), TARGETS)["on_designed_gait"]  # too few strides


def test_the_apex_errors_band_from_stride_10():
    errors = [0.5] * 9 + [0.03, 0.04, 0.0]  # strides 1-9 before the band
    band = vd.error_band(errors)
    assert band == {
        "from_stride": 10,
        "to_stride": 12,
        "rms": pytest.approx(math.sqrt((0.03**2 + 0.04**2) / 3)),
        "max": 0.04,
    }
    assert vd.band_words(band) == "strides 10-12 RMS 0.0289, max 0.04"
    assert vd.error_band(errors[:9]) is None  # the run stopped before stride 10
    assert "stopped before stride 10" in vd.band_words(None)


def test_electrical_by_hand():
    motor = {"reduction": 100.0, "efficiency": 0.8, "torque_constant": 0.01, "resistance": 0.5,
             "voltage": 12.0}  # fmt: skip
    hip = stats()
    hip["torque_applied_rms"] = [1.6, 0.8]  # N m at the hip: 2 A and 1 A
    hip["torque_applied_peak"] = [3.2, 1.6]  # 4 A
    t = [0.0, 0.1]
    torque = [[3.2, 0.0], [0.0, 0.0]]
    speed = [[5.0, 0.0], [0.0, -8.0]]  # motor 500 rad/s: 5 V + 0.5 x 4 A; 800 rad/s: 8 V
    out = vd.electrical(t, torque, speed, hip, work=[2.0, 2.0], duration=1.0, motor=motor,
                        model={"hip_torque_rms": 0.8, "hip_torque_peak": 1.6, "hip_speed": 10.0,
                               "electrical_power": 20.0})  # fmt: skip
    run_el = out["mujoco"]
    assert run_el["current_rms"] == pytest.approx(2.0)
    assert run_el["current_peak"] == pytest.approx(4.0)
    assert run_el["voltage_needed"] == pytest.approx(8.0)
    assert run_el["copper_loss"] == pytest.approx(2 * 0.5 * (2.0**2 + 1.0**2))  # four motors
    assert run_el["electrical_power"] == pytest.approx(4.0 / 0.8 + 5.0)
    assert run_el["run_time_100wh"] == pytest.approx(6000.0 / 10.0)
    mod = out["model"]
    assert mod["current_rms"] == pytest.approx(1.0) and mod["current_peak"] == pytest.approx(2.0)
    assert mod["voltage_needed"] == pytest.approx(10.0 + 0.5 * 2.0)
    assert mod["run_time_100wh"] == pytest.approx(300.0)
    assert out["reason"] == ""
    low = vd.electrical(t, torque, speed, hip, [2.0], 1.0, {**motor, "voltage": 6.0})
    assert low["reason"].startswith("supply: the motor needs 8 V")


def test_verdict_and_its_line():
    margins, violations = vd.drive_checks(stats(peak=9.9), LIMITS)
    v = vd.verdict(violations, margins)
    assert not v["passed"] and v["binding"] == "torque_peak"
    line = vd.summary_line({**v, "strides_completed": 30})
    assert line.startswith("failed in MuJoCo: peak hip torque 9.9") and "183% over" in line
    ok = vd.verdict([], vd.drive_checks(stats(), LIMITS)[0])
    assert ok["passed"]
    line = vd.summary_line({**ok, "strides_completed": 30})
    assert line.startswith("passed in MuJoCo (30 strides): margins rms torque 1 / 1.4 N m")


def test_the_runner_measures_a_torque_beyond_the_peak(design_dir):
    """The peak check can fail: a stance torque the drive cannot give is clipped in MuJoCo, and
    the runner reports what was commanded, so verify's peak check sees it (one stride of the
    template's law from its apex, as verify starts it, with the stance torque 3x the peak)."""
    import quadbound as qb
    from quadbound.machine.verify import nominal_law, template_timing

    sheet = read_design(design_dir)
    spec = description_of(sheet)
    machine = Machine.from_xml(write_design_mjcf(design_dir))
    limits = spec.drive.limits()
    hip = spec.drive.hip_limits()
    e = spec.mass * spec.gravity * spec.leg_length
    ts = math.sqrt(spec.leg_length / spec.gravity)
    shape = qb.Shape(sheet["r"], sheet["p"], sheet["j"])
    fp = qb.find_gait(shape, sheet["apex_height"] / spec.leg_length, sheet["froude"],
                      sheet["pitch_rate"] * ts)  # fmt: skip
    law = nominal_law(fp, spec.losses, qb.energetics(fp, spec.losses))
    inputs = np.array(law.nominal_inputs)
    inputs[2] = 3.0 * hip.peak_torque / e  # the virtual leg's torque: 3 x the peak rating
    out = run(machine, OpenLoop(inputs, law.nominal_apex), 1, hip, law.torque_sign,
              stride_time=fp.stride_time,
              timing=template_timing(shape, law.nominal_apex, inputs, ts))  # fmt: skip
    assert not out.fell and np.all(np.asarray(out.stance).any(axis=0)), out.reason
    h = out.hip
    assert max(h["torque_applied_peak"]) <= limits["torque_peak"] * (1 + 1e-9)
    assert min(h["torque_commanded_peak"]) > 2.9 * limits["torque_peak"]  # both stances
    assert max(h["saturated_fraction"]) > 0.05
    commanded = np.abs(np.asarray(out.torque_commanded))
    applied = np.abs(np.asarray(out.torque))
    assert commanded.max() > applied.max() and np.all(commanded >= applied - 1e-12)
    _, violations = vd.drive_checks(h, limits)
    assert any(v.startswith("peak hip torque") for v in violations)


@pytest.mark.slow  # MuJoCo runs (~6-22 s): CI's whole suite runs it, `make test` does not
def test_a_failed_calibration_is_a_reason(design_dir, monkeypatch):
    from quadbound.machine import calibrate

    def fail(*args, **kwargs):
        raise RuntimeError("Newton stalled (planted)")

    monkeypatch.setattr(calibrate, "calibrate", fail)
    write_page(design_dir)
    result = verify(design_dir, 2, cache=False, law_kind="calibrated")
    assert not result.passed and result.calibration_ok is False
    assert any("calibration on MuJoCo's stride map failed (Newton stalled (planted))" in r
               for r in result.reasons)  # fmt: skip
    assert "calibration FAILED" in result.controller and "(ok)" not in result.controller[-5:]
    page = (design_dir / "index.html").read_text()
    assert "calibration FAILED" in page and "Newton stalled (planted)" in page
    assert "(FAILED in MuJoCo)</title>" in page
    assert json.loads((design_dir / "design.json").read_text())["mujoco"]["passed"] is False


# a calibrated fallback run (9 s); the default test of both reasons fails an orbit too
@pytest.mark.slow
def test_a_failed_machine_orbit_is_a_reason(design_dir, monkeypatch):
    """No orbit of the machine model: the calibrated law runs and the verdict fails, saying
    why (a fallback is a status the user reads)."""
    from dataclasses import replace

    from quadbound.robot import gait

    found = gait.machine_gait

    def lost(*args, **kwargs):
        return replace(found(*args, **kwargs), status="no gait at 0.005 per leg (planted)")

    monkeypatch.setattr(gait, "machine_gait", lost)
    result = verify(design_dir, 2, figures=False)
    assert not result.passed and result.calibration_ok is False
    assert result.law == "calibrated" and result.machine_orbit["status"].endswith("(planted)")
    assert any("machine model's orbit failed (no gait at 0.005 per leg (planted))" in r
               for r in result.reasons)  # fmt: skip


def test_a_failed_orbit_and_a_failed_calibration_are_both_reasons(design_dir, monkeypatch):
    """The fallback's own failure does not hide why it ran."""
    from dataclasses import replace

    from quadbound.machine import calibrate
    from quadbound.robot import gait

    found = gait.machine_gait

    def lost(*a, **k):
        return replace(found(*a, **k), status="lost (planted)")

    monkeypatch.setattr(gait, "machine_gait", lost)

    def fail(*args, **kwargs):
        raise RuntimeError("Newton stalled (planted)")

    monkeypatch.setattr(calibrate, "calibrate", fail)
    result = verify(design_dir, 1, figures=False, cache=False)
    assert not result.passed and result.calibration_ok is False
    assert any("machine model's orbit failed (lost (planted))" in r for r in result.reasons)
    assert any("Newton stalled (planted)" in r for r in result.reasons)


def test_the_machine_orbit_predicts_mujocos_hip_demand(design_dir):
    """The machine model's orbit (its stride's RMS and peak hip torque and peak speed per
    physical hip, and RMS speed) against MuJoCo's run of it on the default design: within 3 %
    (measured 0.7 %, 1.8 %, 0.0 %)."""
    result = verify(design_dir, 6, figures=False)
    orbit = result.machine_orbit
    assert result.law == "machine" and orbit["status"] == "ok"
    demand = result.machine_demand  # the design's MuJoCo check prints it (its Orbit column)
    assert demand["torque_rms"] == pytest.approx(result.hip_torque_rms, rel=3e-2)
    assert demand["torque_peak"] == pytest.approx(result.hip_torque_peak, rel=3e-2)
    assert demand["speed_peak"] == pytest.approx(result.hip_speed_peak, rel=3e-2)
    assert demand["speed_rms"] == pytest.approx(result.hip_speed_rms, rel=3e-2)


def test_verify_starts_from_the_designs_orbit(design_dir):
    """design.json's machine_orbit_start (the design's orbit of this robot): verify's Newton
    starts there and needs no iteration; the same orbit as from the template's start (to
    Newton's tolerance); a record that does not fit the model is said, and the template's
    start taken."""
    from quadbound.robot.gait import ORBIT_KEY, RESIDUAL

    cold = verify(design_dir, 1, figures=False)
    cold_orbit = cold.machine_orbit
    assert cold_orbit["status"] == "ok" and cold_orbit["path"][0][1] > 0  # Newton iterated
    sheet = json.loads((design_dir / "design.json").read_text())
    record = _orbit_start(design_dir, sheet)
    (design_dir / "design.json").write_text(json.dumps({**sheet, ORBIT_KEY: record}))
    warm = verify(design_dir, 1, figures=False)
    path = warm.machine_orbit["path"]
    assert warm.machine_orbit["status"] == "ok" and [p[1] for p in path] == [0]
    assert warm.machine_orbit["strides"] < cold_orbit["strides"]
    apart = np.max(np.abs(np.subtract(warm.machine_orbit["inputs"], cold_orbit["inputs"])))
    assert apart < 10 * RESIDUAL
    assert not any(ORBIT_KEY in n for n in warm.notes)
    bad = {**record, "state": record["state"][:-1]}  # another version's layout
    (design_dir / "design.json").write_text(json.dumps({**sheet, ORBIT_KEY: bad}))
    again = verify(design_dir, 1, figures=False)
    assert any(f"design.json's {ORBIT_KEY} does not fit" in n for n in again.notes)
    assert again.machine_orbit["strides"] == cold_orbit["strides"]


def _orbit_start(folder, sheet) -> dict:
    """The machine orbit's start record of the design in ``folder``, solved as verify does."""
    import quadbound as qb
    from quadbound.robot.gait import machine_gait

    spec = description_of(sheet)
    ts = math.sqrt(spec.leg_length / spec.gravity)
    shape = qb.Shape(sheet["r"], sheet["p"], sheet["j"])
    fp = qb.find_gait(
        shape, sheet["apex_height"] / spec.leg_length, sheet["froude"], sheet["pitch_rate"] * ts
    )
    orbit = machine_gait(spec, fp, limits=spec.drive.hip_limits(), linearise=False)
    assert orbit.ok, orbit.status
    return orbit.start_record()
