"""The ``quadbound`` command line, through typer's CliRunner (in-process)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from PIL import Image
from typer.testing import CliRunner

import quadbound as qb
from quadbound.cli import app
from quadbound.cli.options import PRONK
from quadbound.cli.simulate import TOUCHDOWN_ANGLE_DEG
from quadbound.model import units

runner = CliRunner()
KEYS = {"status", "message", "phases", "apex", "stride_time", "distance", "touchdown_time",
        "liftoff_time"}  # fmt: skip
DEFAULTS = {**PRONK, "gamma_deg": TOUCHDOWN_ANGLE_DEG}
DEFAULT_GAMMA = math.radians(DEFAULTS["gamma_deg"])


def run(*args):
    return runner.invoke(app, ["simulate", *map(str, args)], env={"COLUMNS": "200"})


def run_json(*args):
    res = run("--json", *args)
    return res, json.loads(res.stdout)


def si_options(robot: qb.Robot) -> list:
    return ["--mass", robot.mass, "--inertia", robot.inertia, "--leg-stiffness",
            robot.leg_stiffness, "--half-hip-separation", robot.half_hip_separation,
            "--leg-length", robot.leg_length, "--gravity", robot.gravity]  # fmt: skip


def test_default_simulate_succeeds_and_prints_a_summary():
    res = run()
    assert res.exit_code == 0, res.output
    assert "stride completed" in res.stdout and "fl-bf-fl" in res.stdout
    assert res.stderr == ""


def test_json_has_the_keys_and_agrees_with_the_stride_map():
    res, out = run_json("--strides", 2)
    assert res.exit_code == 0, res.output
    assert out.keys() >= KEYS
    assert out["status"] == "ok" and out["strides_completed"] == out["strides_requested"] == 2
    assert set(out["apex"]) == {"y", "theta", "xdot", "thetadot"}
    assert set(out["touchdown_time"]) == set(out["liftoff_time"]) == {"back", "front"}
    assert out["phases"] == ["fl-bf-fl", "fl-bf-fl"]
    assert "si" not in out
    shape = qb.Shape(DEFAULTS["r"], DEFAULTS["p"], DEFAULTS["j"])
    ref = qb.stride_map(shape, 1.2, 0.0, 1.5, 0.0, DEFAULT_GAMMA, DEFAULT_GAMMA)
    for key in ("y", "theta", "xdot", "thetadot"):
        assert out["apex"][key][0] == pytest.approx(float(getattr(ref, key)), abs=1e-9)
    assert out["stride_time"][0] == pytest.approx(float(ref.stride_time), rel=1e-9)
    assert out["distance"][0] == pytest.approx(float(ref.distance), rel=1e-9)
    assert out["touchdown_time"]["back"][0] == pytest.approx(float(ref.touchdown_time[0]))
    assert out["liftoff_time"]["front"][0] == pytest.approx(float(ref.liftoff_time[1]))
    # the second stride starts from the first one's apex
    ref2 = qb.stride_map(shape, *ref.apex, DEFAULT_GAMMA, DEFAULT_GAMMA)
    assert out["apex"]["y"][1] == pytest.approx(float(ref2.y), abs=1e-9)


def test_angles_in_degrees_by_default_and_radians_on_request():
    _, default = run_json("--radians")  # the defaults do not change with the unit
    assert default["gamma_touchdown"]["back"] == pytest.approx(DEFAULT_GAMMA)
    _, deg = run_json("--gamma-back", 20, "--gamma-front", 15, "--theta", 2)
    _, rad = run_json("--radians", "--gamma-back", math.radians(20), "--gamma-front",
                      math.radians(15), "--theta", math.radians(2))  # fmt: skip
    assert deg["gamma_touchdown"]["back"] == pytest.approx(math.radians(20))
    assert deg["start"]["theta"] == pytest.approx(math.radians(2))
    for key in ("y", "theta", "xdot", "thetadot"):
        assert deg["apex"][key] == pytest.approx(rad["apex"][key], abs=1e-12)


def test_si_robot_round_trips_through_the_dimensionless_run():
    shape = qb.Shape(DEFAULTS["r"], DEFAULTS["p"], DEFAULTS["j"])
    robot = shape.robot(mass=12.0, leg_length=0.35)
    speed = 1.5 * robot.speed_scale
    res, si = run_json(*si_options(robot), "--speed", speed, "--apex-height-m", 1.2 * 0.35,
                       "--pitch-rate-si", 0)  # fmt: skip
    assert res.exit_code == 0, res.output
    _, dim = run_json()
    for name in ("r", "p", "j"):
        assert si["shape"][name] == pytest.approx(getattr(shape, name), rel=1e-12)
    for key in ("y", "theta", "xdot", "thetadot"):
        assert si["start"][key] == pytest.approx(dim["start"][key], abs=1e-12)
        assert si["apex"][key][0] == pytest.approx(dim["apex"][key][0], abs=1e-9)
    conv = si["si"]
    assert conv["robot"] == pytest.approx(robot.to_dict())
    assert conv["start"]["speed_m_s"] == pytest.approx(speed)
    assert conv["stride_time_s"][0] == pytest.approx(dim["stride_time"][0] * robot.time_scale)
    assert conv["distance_m"][0] == pytest.approx(dim["distance"][0] * 0.35)
    assert conv["apex"]["height_m"][0] == pytest.approx(dim["apex"]["y"][0] * 0.35)
    assert conv["apex"]["speed_m_s"][0] == pytest.approx(dim["apex"]["xdot"][0] * robot.speed_scale)
    assert conv["touchdown_time_s"]["back"][0] == pytest.approx(
        dim["touchdown_time"]["back"][0] * robot.time_scale
    )


def test_si_defaults_and_pitch_rate_units():
    robot = qb.Shape(20, 0.6, 1.0).robot(mass=10.0, leg_length=0.4)
    _, out = run_json(*si_options(robot))  # the SI run defaults to the dimensionless state
    assert out["start"]["y"] == pytest.approx(DEFAULTS["apex_height"])
    assert out["start"]["xdot"] == pytest.approx(DEFAULTS["froude"])
    _, out = run_json(*si_options(robot), "--pitch-rate-si", 30, "--strides", 1)
    assert out["start"]["thetadot"] == pytest.approx(math.radians(30) * robot.time_scale)
    assert out["si"]["start"]["pitch_rate_rad_s"] == pytest.approx(math.radians(30))
    _, rad = run_json(*si_options(robot), "--radians", "--pitch-rate-si", math.radians(30))
    assert rad["start"]["thetadot"] == pytest.approx(out["start"]["thetadot"])


def test_units_round_trip():
    robot = qb.Robot(8.0, 0.6, 3000.0, 0.27, 0.37, 9.81)
    apex = units.ApexStateSI(height=0.45, pitch=0.1, speed=2.5, pitch_rate=-0.7)
    dim = units.apex_to_dimensionless(robot, apex)
    assert dim.y == pytest.approx(0.45 / 0.37)
    assert dim.xdot == pytest.approx(2.5 / math.sqrt(9.81 * 0.37))
    assert dim.thetadot == pytest.approx(-0.7 * math.sqrt(0.37 / 9.81))
    assert units.apex_to_si(robot, dim) == pytest.approx(apex)
    assert units.time_to_dimensionless(robot, units.time_to_si(robot, 1.7)) == pytest.approx(1.7)
    assert units.force_to_si(robot, 1.0) == pytest.approx(8.0 * 9.81)


@pytest.mark.parametrize(
    ("args", "text"),
    [
        (["--r", 0], "r = 0.0 is invalid: it must be finite and > 0"),
        (["--r", -1], "r = -1.0 is invalid: it must be finite and > 0"),
        (["--r", "nan"], "r = nan is invalid"),
        (["--p", "inf"], "p = inf is invalid"),
        (["--r", "abc"], "'--r'"),
        (["--apex-height", "nan"], "--apex-height = nan is invalid"),
        (["--froude", "nan"], "--froude = nan is invalid"),
        (["--gamma-back", 90], "--gamma-back = 90.0 is invalid: it must lie in (-90, 90)"),
        (["--radians", "--gamma-front", -1.6], "--gamma-front = -1.6 is invalid"),
        (["--strides", 0], "strides = 0 is invalid"),
        (["--dt", -0.1], "dt = -0.1 is invalid"),
        (["--mass", 10], "missing: --inertia, --leg-stiffness"),
        (["--speed", 3], "an SI robot needs --mass"),
        (["--mass", 10, "--inertia", 0.5, "--leg-stiffness", 2000, "--half-hip-separation", 0.2,
          "--leg-length", 0.4, "--froude", 1.5], "--froude cannot be mixed with the SI options"),
        (["--mass", -10, "--inertia", 0.5, "--leg-stiffness", 2000, "--half-hip-separation", 0.2,
          "--leg-length", 0.4], "mass = -10.0 is invalid"),
        (["--plot", "out.jpeg2000"], "--plot = 'out.jpeg2000' is invalid"),
        (["--animate", "out.png"], "--animate = 'out.png' is invalid: it must end with .gif"),
        (["--no-such-option"], "No such option"),
    ],
)  # fmt: skip
def test_bad_input_gives_one_line_and_exit_2(args, text):
    res = run(*args)
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), res.stderr
    assert text in lines[0]
    assert res.stdout == ""


def test_a_failed_stride_exits_1_with_the_status_message():
    res = run("--apex-height", 0.9)  # below the touchdown height cos(19 deg) = 0.946
    assert res.exit_code == 1
    assert "Traceback" not in res.output
    message = qb.StrideStatus.APEX_BELOW_TOUCHDOWN.message
    assert res.stderr.strip() == f"stride 1 failed: {message}"
    res, out = run_json("--apex-height", 0.9)
    assert res.exit_code == 1
    assert out["status"] == "apex_below_touchdown" and out["message"] == message
    assert out["phases"] == [] and out["strides_completed"] == 0


def test_a_later_failure_keeps_the_completed_strides():
    res, out = run_json("--gamma-back", 22, "--gamma-front", 12, "--theta", 3, "--strides", 3)
    assert res.exit_code == 1
    assert out["strides_completed"] == 1 and len(out["stride_time"]) == 1
    # the first stride's apex pitches the front hip (y + p sin theta) below its touchdown height
    # cos(12 deg): the second stride cannot start
    y, theta = out["apex"]["y"][0], out["apex"]["theta"][0]
    p, gamma_front = out["shape"]["p"], out["gamma_touchdown"]["front"]
    assert y + p * math.sin(theta) < math.cos(gamma_front) < y
    assert out["status"] == "apex_below_touchdown"
    assert res.stderr.strip() == f"stride 2 failed: {qb.StrideStatus.APEX_BELOW_TOUCHDOWN.message}"


def test_range_warning_goes_to_stderr_and_the_run_continues():
    res = run("--r", 35)
    # a warning, not an error: the stride is run and completes (at r 35 the default pronk does)
    assert res.stderr.strip() == (
        "warning: r = 35 lies outside the paper's range, eq. (33) (10 to 30); "
        "results are extrapolated"
    )
    assert res.exit_code == 0, res.output
    assert "status: ok: stride completed" in res.stdout


def test_plot_and_animate_write_files(tmp_path):
    png, gif = tmp_path / "figs" / "stride.png", tmp_path / "stride.gif"
    res = run("--dt", 0.05, "--plot", png, "--animate", gif)
    assert res.exit_code == 0, res.output
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames > 10
    assert gif.stat().st_size < 2_000_000


def test_top_level_help_version_and_drives():
    res = runner.invoke(app, ["--help"], env={"COLUMNS": "200"})
    assert res.exit_code == 0 and "simulate" in res.stdout
    assert "drives" in res.stdout
    res = runner.invoke(app, ["--version"])
    assert res.exit_code == 0 and qb.__version__ in res.stdout


def test_no_such_command_is_one_line():
    res = runner.invoke(app, ["simulat"])
    assert res.exit_code == 2
    assert len(res.stderr.strip().splitlines()) == 1 and "Traceback" not in res.output


def test_json_is_strict_json():
    res = run("--json", "--apex-height", 0.9)
    json.loads(res.stdout, parse_constant=lambda c: pytest.fail(f"{c} in JSON"))
    assert np.isfinite(json.loads(run("--json").stdout)["stride_time"][0])
