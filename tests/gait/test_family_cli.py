"""``quadbound family``: the curve's files, the diagram, one-line errors."""

import json

import pytest
import xarray as xr
from polish import fail_polish
from typer.testing import CliRunner

from quadbound.cli import app

runner = CliRunner()


@pytest.mark.parametrize(
    ("vary", "what"),
    [
        ("speed=0:1", "NAME one of"),
        ("pitch_rate=3:1", "LO < HI"),
        ("pitch_rate=a:b", "two numbers"),
        ("pitch_rate", "NAME=LO:HI"),
        ("pitch_rate=1:2", "must lie in"),  # the start's pitch rate 0 is outside
    ],
)
def test_bad_vary_is_one_line_and_exit_2(vary, what):
    result = runner.invoke(app, ["family", "--vary", vary])
    assert result.exit_code == 2
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: --") and what in lines[0]


def test_family_writes_the_curve_and_the_diagram(tmp_path):
    png, nc, js = tmp_path / "f.png", tmp_path / "f.nc", tmp_path / "f.json"
    args = ["family", "--vary", "froude=1.2:1.8", "--pitch-rate", "1.0", "--plot", str(png)]
    result = runner.invoke(app, [*args, "--out", str(nc)])
    assert result.exit_code == 0, result.output
    assert png.stat().st_size > 10_000
    ds = xr.open_dataset(nc)
    assert ds.attrs["parameter"] == "froude" and ds["froude"].min() == pytest.approx(1.2)
    assert float(ds["froude"].max()) == pytest.approx(1.8)
    result = runner.invoke(app, [*args[:5], "--out", str(js), "--json"])
    assert result.exit_code == 0
    printed, written = json.loads(result.output), json.loads(js.read_text())
    assert printed["values"] == written["values"] and printed["parameter"] == "froude"


def test_the_events_are_whole_without_a_terminal():
    """In a pipe (CliRunner's output is not a terminal) and with no COLUMNS, no cell is cut:
    rich's default 80 columns read "multiplie..." and "crossed_l..." for the event names."""
    args = ["family", "--vary", "pitch_rate=-0.5:0.5", "--max-points", "60"]
    result = runner.invoke(app, args, env={"COLUMNS": None})
    assert result.exit_code == 0, result.output
    assert "…" not in result.output
    assert result.output.count("│ multiplier_plus_one │") == 3
    ends = "ends: backward the range's end was reached; forward the range's end was reached"
    assert ends in result.output.splitlines()  # one line, not wrapped at 80


def test_the_cli_counts_the_points_whose_polish_fell_back(monkeypatch):
    fail_polish(monkeypatch, rows=slice(0, 2))  # the first two rows of each call
    args = ["family", "--vary", "pitch_rate=-0.2:0.2", "--max-points", "20"]
    result = runner.invoke(app, args, env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    assert "(the polish fell back) at 2 of " in result.output
