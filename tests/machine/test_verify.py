"""``quadbound verify DIR`` and ``quadbound mjcf``: the default 10 kg design run in MuJoCo, the
result reported (exit 0 within limits, 1 with the reason when it falls or breaks a limit), bad
inputs as one ``error:`` line with exit 2, and the stride law taken from quadbound.control with
the drive's peak torque."""

import json

import mujoco
import numpy as np
import pytest
from typer.testing import CliRunner

from quadbound.cli import app

runner = CliRunner()
KEYS = {
    "strides_completed", "fell", "apex_states", "passive_first_stride_error", "hip_torque_peak",
    "hip_torque_rms", "hip_speed_peak", "limits", "within_limits", "energy_per_stride",
    "template_loss_per_stride",
}  # fmt: skip


def invoke(*args):
    return runner.invoke(app, [*map(str, args)], env={"COLUMNS": "200"})


def test_default_design_runs_and_reports(design_dir, sheet):
    (design_dir / "index.html").write_text("<html><body><h1>report</h1></body></html>")
    res = invoke("verify", design_dir, "--json")
    data = json.loads(res.stdout)
    assert set(data) >= KEYS
    assert data["strides_requested"] == 30
    assert len(data["apex_states"]) == data["strides_completed"]
    assert all(len(a) == 4 for a in data["apex_states"])
    lim = data["limits"]
    assert lim["torque_continuous"] == pytest.approx(sheet["hip_torque_limit"], rel=1e-9)
    assert lim["torque_peak"] == pytest.approx(3.5) and lim["speed_peak"] > 14
    ok = data["strides_completed"] == 30 and not data["fell"] and data["within_limits"]
    assert res.exit_code == (0 if ok else 1), res.output
    if not ok:  # a finding: the reason is printed and stored
        assert "failed:" in res.stderr
        assert data["reason"] or data["limit_violations"]
    for name in ("verify.json", "verify_apex.png", "verify_hip.png", "verify_frames.png"):
        assert (design_dir / name).is_file()
    page = (design_dir / "index.html").read_text()
    assert page.count("Run in MuJoCo") == 1 and page.rstrip().endswith("</html>")
    assert page.index("Run in MuJoCo") < page.index("</body>")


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
    out = tmp_path / "robot.xml"
    res = invoke("mjcf", "--motor", "323219", "--gearhead", "370782", "--r", 25, "--p", 0.25,
                 "--pitch-rate", 1, "--out", out)  # fmt: skip
    assert res.exit_code == 0, res.output
    m = mujoco.MjModel.from_xml_path(str(out))
    assert sum(m.body_mass) == pytest.approx(10.0) and m.actuator_gear[0, 0] == 88.7885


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
    result = verify(design_dir, 2, figures=False)
    assert result["controller"].startswith("quadbound.control.stride_controller")
    assert result["spectral_radius"] == 0.5
    # the torque limit handed over: the virtual leg's peak hip torque in m g l0
    assert calls[0] == pytest.approx(2 * 3.5 / (10.0 * 9.81 * 0.3584615881488164))


def test_an_edited_robot_xml_is_run_and_noted(design_dir):
    import re

    from quadbound.machine.mjcf import write_design_mjcf
    from quadbound.machine.verify import verify

    xml = write_design_mjcf(design_dir)
    xml.write_text(re.sub(r'stiffness="[^"]+"', 'stiffness="5000"', xml.read_text()))
    result = verify(design_dir, 1, figures=False)
    assert any("virtual leg stiffness 5000" in n for n in result["notes"])
