"""``quadbound verify DIR`` and ``quadbound mjcf``: the default 10 kg design run in MuJoCo, the
result reported (exit 0 within limits, 1 with the reason when it falls or breaks a limit), bad
inputs as one ``error:`` line with exit 2, and the stride law taken from quadbound.control with
the drive's peak torque."""

import dataclasses
import json

import mujoco
import numpy as np
import pytest
from typer.testing import CliRunner

from quadbound.cli import app

from .conftest import VERIFY_JSON_KEYS, write_page

runner = CliRunner()
KEYS = {
    "strides_completed", "fell", "apex_states", "passive_first_stride_error", "hip_torque_peak",
    "hip_torque_rms", "hip_speed_peak", "limits", "within_limits", "energy_per_stride",
    "template_loss_per_stride",
}  # fmt: skip


def invoke(*args):
    return runner.invoke(app, [*map(str, args)], env={"COLUMNS": "200"})


def test_json_is_all_that_is_printed(design_dir):
    """--json: standard output is verify.json alone (the verdict line goes with it only on a
    failure, to standard error), so it parses as it is."""
    res = invoke("verify", design_dir, "--json", "--strides", "6", "--no-figures")
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout) == json.loads((design_dir / "verify.json").read_text())


# the whole 30-stride run with its figures (26 s)
@pytest.mark.slow
def test_default_design_runs_and_reports(design_dir, sheet):
    """What a run must show: every stride, on the designed gait (the machine model's law holds it
    there), the four ratings checked on the commanded torque with their margins, the share of
    steps at a limit per hip, the electrical side beside the model's, and one verdict in the
    exit status, the last line, verify.json, design.json and the report's title and box."""
    write_page(design_dir)
    res = invoke("verify", design_dir)
    data = json.loads((design_dir / "verify.json").read_text())
    assert set(data) >= KEYS
    assert data["strides_requested"] == 30
    # the run itself: all strides, on the design's orbit, on a converged calibration
    assert data["strides_completed"] == 30 and not data["fell"], data["reason"]
    assert data["calibration_ok"] is True and data["law"] == "machine"
    assert data["machine_orbit"]["status"] == "ok"
    assert data["on_designed_gait"] is True, data["gait"]["reason"]
    assert len(data["apex_states"]) == data["strides_completed"]
    lim = data["limits"]
    assert lim["torque_continuous"] == pytest.approx(sheet["hip_torque_limit"], rel=1e-9)
    assert lim["torque_peak"] == pytest.approx(3.5) and lim["speed_peak"] > 14
    # the ratings on the commanded torque: what the drive gave never exceeds its peak, what
    # was asked may (the check can fail), and each margin is value / limit of its rating
    assert data["hip_torque_applied_peak"] <= lim["torque_peak"] * (1 + 1e-9)
    assert data["hip_torque_peak"] >= data["hip_torque_applied_peak"]
    m = data["margins"]
    assert set(m) == {"torque_rms", "torque_peak", "speed_rms", "speed_peak"}
    for check, key in (
        ("torque_rms", "torque_continuous"),
        ("torque_peak", "torque_peak"),
        ("speed_rms", "speed_continuous"),
        ("speed_peak", "speed_peak"),
    ):
        assert m[check]["limit"] == lim[key]
        assert m[check]["use"] == pytest.approx(m[check]["value"] / lim[key])
        assert (m[check]["use"] > 1) == any(
            v.startswith(("rms hip torque", "peak hip torque", "rms hip speed", "peak hip speed")[
                ("torque_rms", "torque_peak", "speed_rms", "speed_peak").index(check)])
            for v in data["limit_violations"])  # fmt: skip
    assert len(data["saturated_fraction"]) == 2
    assert all(0 <= f <= 1 for f in data["saturated_fraction"])
    assert (max(data["saturated_fraction"]) > 0.02) == any(
        r.startswith("saturated") for r in data["reasons"]
    )
    # the electrical side, MuJoCo's and the model's
    run_el, model_el = data["electrical"]["mujoco"], data["electrical"]["model"]
    sides = [run_el] + (
        [model_el]
        if "hip_torque_rms" in json.loads((design_dir / "design.json").read_text())
        else []
    )  # design10.json predates the sheet's
    for side in sides:
        assert side["current_rms"] > 0 and side["current_peak"] >= side["current_rms"]
        assert side["electrical_power"] > 0 and side["run_time_100wh"] > 0
    assert run_el["electrical_power"] > run_el["copper_loss"] > 0
    assert data["electrical"]["motor"]["voltage"] > 0
    # one verdict everywhere
    assert data["passed"] == (not data["reasons"])
    assert res.exit_code == (0 if data["passed"] else 1), res.output
    last = (res.stdout if data["passed"] else res.stderr).strip().splitlines()[-1]
    assert last.startswith("passed in MuJoCo" if data["passed"] else "failed in MuJoCo")
    assert "rms torque" in last and "peak speed" in last  # the margins
    record = json.loads((design_dir / "design.json").read_text())["mujoco"]
    assert record["passed"] == data["passed"] and record["reasons"] == data["reasons"]
    assert record["margins"] == data["margins"]
    for name in ("verify.json", "verify_apex.png", "verify_hip.png", "verify_motor.png",
                 "verify_frames.png"):  # fmt: skip
        assert (design_dir / name).is_file()
    page = (design_dir / "index.html").read_text()
    assert page.count("Run in MuJoCo") == 2 and page.rstrip().endswith("</html>")
    assert page.index("id='mujoco'") < page.index("</body>")
    word = "passed" if data["passed"] else "FAILED"
    assert f"({word} in MuJoCo)</title>" in page
    box = page[page.index("id='verdict'") :]
    assert box.index("MuJoCo") < box.index("</p>") and page.index("id='verdict'") < page.index(
        "id='mujoco'"
    )  # the box is at the top, before the section
    # a second run replaces, not repeats
    invoke("verify", design_dir)
    page = (design_dir / "index.html").read_text()
    assert page.count("id='verdict'") == 1 and page.count("id='mujoco'") == 1
    assert page.count("in MuJoCo)</title>") == 1


@pytest.mark.parametrize(
    "args, message",
    [
        (["verify", "/nonexistent/design"], "does not exist"),
        (["verify", "{dir}", "--strides", "0"], "must be > 0"),
        (["verify", "{dir}", "--strides", "-3"], "must be > 0"),
        (["verify", "{dir}", "--strides", "x"], "error:"),
        (["mjcf", "--design", "/nonexistent/design"], "does not exist"),
    ],
)
def test_bad_input_is_one_error_line(design_dir, args, message):
    res = invoke(*[a.format(dir=design_dir) for a in args])
    assert res.exit_code == 2, res.output
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and message in lines[0]
    assert "Traceback" not in res.output


@pytest.mark.parametrize("text", ["{not json", "[1, 2]", '{"robot_mass": "heavy"}', "{}"])
def test_malformed_design_json(tmp_path, text):
    (tmp_path / "design.json").write_text(text)
    res = invoke("verify", tmp_path)
    assert res.exit_code == 2, res.output
    assert res.stderr.startswith("error:") and len(res.stderr.strip().splitlines()) == 1


def test_mjcf_from_size_options(tmp_path):
    """The robot sized as `quadbound size` does: 10 kg with light legs; with the default legs
    (3 % each) this pair's torque carries a lighter robot (mass ratio at its maximum), and the
    model is the mass the command reports."""
    import re

    out = tmp_path / "robot.xml"
    for legs, mass in (("0.005", 10.0), (None, None)):
        extra = ["--leg-mass", legs] if legs else []
        res = invoke("mjcf", "--motor", "323219", "--gearhead", "370782", "--r", 25, "--p", 0.25,
                     "--pitch-rate", 1, "--out", out, *extra)  # fmt: skip
        assert res.exit_code == 0, res.output
        reported = float(re.search(r": m (\S+) kg", res.output).group(1))
        m = mujoco.MjModel.from_xml_path(str(out))
        assert sum(m.body_mass) == pytest.approx(mass or reported, rel=1e-3)
        assert m.actuator_gear[0, 0] == 88.7885
    assert f"carries {reported:.4g} kg with these legs, not the 10 kg asked" in res.output


def test_the_stride_law_is_quadbound_controls_with_the_drives_peak_torque(design_dir, monkeypatch):
    """verify takes its law from quadbound.control.stride_controller (a stand-in law here, so
    that nothing is calibrated) and hands it the drive's peak hip torque."""
    import quadbound.control
    from quadbound.machine.verify import verify

    calls = []

    class Law:
        def __init__(self, fp, losses, torque_limit):
            self.nominal_inputs = np.array([fp.gamma_back, fp.gamma_front, 0.13])
            self.nominal_apex = fp.apex
            self.spectral_radius = 0.5
            self.status = "ok"
            calls.append(torque_limit)

        def inputs(self, apex):
            return self.nominal_inputs.copy()

    monkeypatch.setattr(
        quadbound.control,
        "stride_controller",
        lambda fp, losses, torque_limit=None, **kw: Law(fp, losses, torque_limit),
    )
    result = verify(design_dir, 2, figures=False, law_kind="calibrated")
    assert result.controller.startswith("quadbound.control.stride_controller")
    assert result.spectral_radius == 0.5
    # the torque limit handed over: the virtual leg's peak hip torque in m g l0
    assert calls[0] == pytest.approx(2 * 3.5 / (10.0 * 9.81 * 0.3584615881488164))


@pytest.mark.slow  # a second full verify (7 s)
def test_an_edited_robot_xml_is_run_and_noted(design_dir):
    import re

    from quadbound.machine.mjcf import write_design_mjcf
    from quadbound.machine.verify import verify

    xml = write_design_mjcf(design_dir)
    xml.write_text(re.sub(r'stiffness="[^"]+"', 'stiffness="5000"', xml.read_text()))
    result = verify(design_dir, 1, figures=False)
    assert any("virtual leg stiffness 5000" in n for n in result.notes)


def test_the_result_is_verify_json(design_dir):
    """verify's result is frozen; its to_dict() is verify.json, key for key in order, and the
    verdict recorded in design.json is the result's."""
    from quadbound.machine.verify import VerifyResult, verify
    from quadbound.machine.verify_records import verdict_record
    from quadbound.serialize import json_safe

    result = verify(design_dir, 2, figures=False)
    written = json.loads((design_dir / "verify.json").read_text())
    assert isinstance(result, VerifyResult) and list(written) == VERIFY_JSON_KEYS
    assert json.loads(json.dumps(json_safe(result.to_dict()))) == written
    assert result.strides_completed == written["strides_completed"] == 2
    sheet = json.loads((design_dir / "design.json").read_text())
    assert sheet["mujoco"] == json.loads(json.dumps(json_safe(verdict_record(result))))
    assert sheet["mujoco"]["passed"] is result.passed
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.passed = not result.passed  # type: ignore[misc]
