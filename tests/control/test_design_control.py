"""The control summary of a design: design.json's "control" key and the report's section."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from quadbound.control import design_control
from quadbound.control._design import design_torque_limit
from quadbound.design import design
from quadbound.report import write_report


@pytest.fixture(scope="module")
def one_shape():
    return design(grid={"r": np.array([25.0]), "p": np.array([0.25])})


def test_design_control_summary(one_shape):
    c = design_control(one_shape)
    assert c["stabilised"] is True
    assert c["stable_open_loop"] is False
    assert c["open_loop_radius"] > 1.0 > c["closed_loop_radius"]
    assert np.shape(c["gain"]) == (3, 4)
    s = one_shape.optimum
    # the sheet's limits are per physical hip: the leg pair has twice the peak rating over
    # the safety factor
    peak = s.hip_torque_peak_limit / s.safety_factor
    limit = 2 * peak / (s.robot_mass * s.gravity * s.leg_length)
    assert peak > s.hip_torque_limit
    assert design_torque_limit(s) == pytest.approx(limit)
    assert c["torque_limit"] == pytest.approx(limit)
    assert c["nominal_inputs"][2] < limit
    assert set(c["basin"]) >= {"speed", "pitch", "pitch_rate", "ground_step", "combined"}
    assert design_control(one_shape) is not c  # a fresh dict, from the memoised controller
    d = json.loads(one_shape.to_json())
    assert d["control"]["stabilised"] is True
    assert math.isfinite(d["control"]["closed_loop_radius"])


def test_report_has_the_control_section(one_shape, tmp_path):
    out = write_report(one_shape, tmp_path / "r", animate=False, progress=False)
    page = (out / "index.html").read_text()
    assert "Stride control" in page
    assert "stable open loop: no; stabilised with feedback: yes" in page
    assert (out / "control_basin.png").stat().st_size > 1000
    assert "control" in json.loads((out / "design.json").read_text())
