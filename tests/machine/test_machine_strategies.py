"""verify's strategies by type (issue 26): its stride law (VerifyLaw) and flight servo
(run.FlightServo) each reach the computation they name; a bad name is refused by name, on
the command line in one line with exit 2; verify.json keeps the plain names."""

from __future__ import annotations

import numpy as np
import pytest
from typer.testing import CliRunner

import quadbound as qb
from quadbound.cli import app
from quadbound.machine.model import HIPS, Machine
from quadbound.machine.run import FlightServo, OpenLoop, run
from quadbound.machine.servo import Timing
from quadbound.machine.verify import VerifyLaw
from quadbound.robot.description import HipLimits

APEX = np.array([1.2, 0.0, 1.5, 1.0])
GAMMAS = (0.35, 0.3)


@pytest.fixture
def machine(design_dir):
    from quadbound.machine.mjcf import write_design_mjcf

    return Machine.from_xml(write_design_mjcf(design_dir))


@pytest.mark.parametrize("servo", [*FlightServo, "hold"])
def test_flight_servos_place_the_legs_as_they_name(machine, servo):
    """PROFILE starts each leg at the end of its swing (its touchdown hip angle, the angle to the
    ground less the body's pitch at touchdown); HOLD at its absolute touchdown angle at the
    apex's pitch."""
    timing = Timing((0.2, 0.2), (0.1, -0.1), (0.1, 0.1))
    law = OpenLoop(np.array([*GAMMAS, 0.0]), APEX)
    free = HipLimits(np.inf, np.inf, np.inf, np.inf)
    out = run(machine, law, 1, free, swing=servo, timing=timing, stride_time=3.0)
    hips = np.array([out.frames[0][1][h] for h in HIPS])
    pitch = timing.theta_touchdown if FlightServo(servo) is FlightServo.PROFILE else (0.0, 0.0)
    np.testing.assert_allclose(hips, np.subtract(GAMMAS, pitch), atol=2e-3)


class Reached(Exception):  # noqa: N818 (a marker, not an error)
    """Raised by the computation a choice names (not caught by verify's fallbacks)."""


class StandInLaw:
    """quadbound.control's law stood in (nothing solved): the nominal inputs at every apex."""

    linearisation = None  # a law the calibration would start from

    def __init__(self, fp, losses, torque_limit=None, **kw):
        self.nominal_inputs = np.array([fp.gamma_back, fp.gamma_front, 0.13])
        self.nominal_apex = fp.apex
        self.spectral_radius = 0.5
        self.status = "ok"

    def inputs(self, apex):
        return self.nominal_inputs.copy()


@pytest.mark.parametrize("law", [*VerifyLaw, "template"])
def test_each_stride_law_reaches_its_computation(design_dir, monkeypatch, law):
    """MACHINE solves the machine model's orbit, CALIBRATED calibrates on MuJoCo's map, TEMPLATE
    runs quadbound.control's law as it is (neither of the others)."""
    import quadbound.control
    from quadbound.machine import calibrate
    from quadbound.machine import verify as v

    def reached(name):
        def call(*args, **kwargs):
            raise Reached(name)

        return call

    monkeypatch.setattr(quadbound.control, "stride_controller", StandInLaw)
    monkeypatch.setattr(v, "_machine_law", reached("machine"))
    monkeypatch.setattr(calibrate, "calibrate", reached("calibrated"))
    kind = VerifyLaw(law)
    if kind is VerifyLaw.TEMPLATE:
        result = v.verify(design_dir, 1, figures=False, cache=False, law_kind=law)
        assert result.law == "template" and type(result.law) is str
        assert type(result.to_dict()["swing"]) is str and result.swing == "profile"
        assert result.calibration is None and result.machine_orbit is None
        assert result.controller.startswith("quadbound.control.stride_controller")
    else:
        with pytest.raises(Reached, match=f"^{kind.value}$"):
            v.verify(design_dir, 1, figures=False, cache=False, law_kind=law)


@pytest.mark.parametrize(
    ("options", "name"), [({"law_kind": "orbit"}, "law"), ({"swing": "stiff"}, "swing")]
)
def test_a_bad_name_is_refused_by_name(design_dir, options, name):
    from quadbound.machine.verify import verify

    with pytest.raises(qb.ParameterError, match=f"{name} = '[a-z]+' is invalid: it must be one"):
        verify(design_dir, 1, figures=False, **options)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["--law", "orbit"],
            "error: --law = 'orbit' is invalid: it must be one of 'machine', 'calibrated', "
            "'template'",
        ),
        (
            ["--swing", "stiff"],
            "error: --swing = 'stiff' is invalid: it must be one of 'profile', 'hold'",
        ),  # fmt: skip
    ],
)
def test_a_bad_name_on_the_command_line_is_one_line_and_exit_2(design_dir, args, message):
    res = CliRunner().invoke(app, ["verify", str(design_dir), *args])
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.stderr.splitlines() if ln.startswith("error:")]
    assert lines == [message], res.stderr
