"""`quadbound control`: output, JSON, exit codes."""

from __future__ import annotations

import dataclasses

import pytest
from cli_json import cli_json
from typer.testing import CliRunner

from quadbound.cli import app

runner = CliRunner()
DESIGN = ["control", "--r", "25", "--p", "0.25", "--pitch-rate", "1"]


def test_prints_linearisation_multipliers_and_basin():
    result = runner.invoke(app, DESIGN)
    assert result.exit_code == 0, result.output
    for text in ("A = dF/dx", "B = dF/du", "closed-loop multipliers", "recovery basin", "ok"):
        assert text in result.output


def test_deadbeat():
    record = cli_json([*DESIGN, "--method", "deadbeat", "--no-basin", "--json"])
    assert record["method"] == "deadbeat" and record["spectral_radius"] < 1e-6
    assert record["basin"] is None


def test_json(tmp_path):
    plot = tmp_path / "basin.png"
    record = cli_json([*DESIGN, "--json", "--levels", "1", "--plot", str(plot)])
    assert record["stable"] is True and record["spectral_radius"] < 1.0
    assert len(record["gain"]) == 3 and len(record["linearisation"]["A"]) == 4
    assert record["basin"]["starts"] == 2 * 4 + 16
    assert plot.stat().st_size > 1000


@pytest.mark.parametrize(
    "args",
    [
        ["--r", "-1"],
        ["--leg-damping", "-0.1"],
        ["--state-weights", "1,2"],
        ["--input-weights", "a,b,c"],
        ["--torque-limit", "0"],
        ["--angle-min", "30", "--angle-max", "10"],
        ["--strides", "0"],
        ["--plot", "x.txt"],
        ["--froude", "fast"],
        ["--method", "pid"],
    ],
)
def test_bad_input_is_one_line_and_exit_2(args):
    result = runner.invoke(app, ["control", *args])
    assert result.exit_code == 2, result.output
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: ")


def test_exit_1_when_the_law_does_not_stabilise(monkeypatch):
    import quadbound.cli.control as cli

    real = cli.stride_controller

    def unstable(*args, **kwargs):
        c = real(*args, **kwargs)
        return dataclasses.replace(c, status="not stabilised", message="forced", spectral_radius=2)

    monkeypatch.setattr(cli, "stride_controller", unstable)
    result = runner.invoke(app, DESIGN)
    assert result.exit_code == 1
    assert "not stabilised" in result.output


def test_the_basin_table_is_whole_without_a_terminal():
    """In a pipe (CliRunner's output is not a terminal) and with no COLUMNS, no cell is cut:
    at rich's default 80 columns the perturbations read "pitch..." and "groun..."."""
    result = runner.invoke(app, DESIGN, env={"COLUMNS": None})
    assert result.exit_code == 0, result.output
    assert "…" not in result.output
    for name in ("speed", "pitch", "pitch_rate", "ground_step", "combined"):
        assert any(line.startswith(f"│ {name} ") for line in result.output.splitlines()), name
    # a width the user asks for is kept
    narrow = runner.invoke(app, DESIGN, env={"COLUMNS": "80"})
    assert max(len(line) for line in narrow.output.splitlines()) <= 80
