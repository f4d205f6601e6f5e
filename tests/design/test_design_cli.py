"""``quadbound design`` through typer's CliRunner: JSON, the printed sheet, one-line errors."""

import json
import subprocess
import sys
from importlib.resources import files

import pytest
from typer.testing import CliRunner

from quadbound.cli import app

runner = CliRunner()
SMALL = ["--r", "20,25", "--p", "0.5,0.6", "--no-report", "--no-progress"]


def run(*args):
    return runner.invoke(app, ["design", *map(str, args)], env={"COLUMNS": "200"})


def test_json_has_the_design_sheet_in_si(tmp_path):
    res = run(*SMALL, "--out", tmp_path, "--json")
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["target_mass"] == 10.0
    assert data["r"] in (20.0, 25.0) and data["p"] in (0.5, 0.6)
    assert data["leg_stiffness"] == pytest.approx(
        data["r"] * data["robot_mass"] * 9.81 / (2 * data["leg_length"]), rel=1e-12
    )
    stored = json.loads((tmp_path / "design.json").read_text())
    assert stored == data


def test_sheet_is_printed_with_the_chosen_drive(tmp_path):
    res = run(*SMALL, "--out", tmp_path, "--mass", "12", "--w-e", "0.3", "--w-p", "0.7")
    assert res.exit_code == 0, res.output
    assert "Design sheet" in res.stdout and "Maximum payload" in res.stdout
    data = json.loads((tmp_path / "design.json").read_text())
    assert data["inputs"]["w_e"] == 0.3 and data["target_mass"] == 12.0
    assert data["motor"] in res.stdout


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--mass", "0.002"], "error: no feasible design for target_mass = 0.002 kg"),
        (["--mass", "-3"], "error: target_mass = -3.0 is invalid"),
        (["--w-e", "-1"], "error: weight w_e = -1.0 is invalid"),
        (["--r", "10:30:x"], "error: grid r = '10:30:x' is invalid"),
        (["--limits", "loose"], "error: limits = 'loose' is invalid"),
        (["--catalogue", "/nonexistent/motors.csv"], "is neither a file nor a folder"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(args, message):
    res = run(*SMALL, *args)
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.stderr.splitlines() if ln.startswith("error:")]
    assert len(lines) == 1 and message in lines[0], res.stderr
    assert "Traceback" not in res.output


def test_bad_catalogue_file_is_refused_with_the_row_and_column(tmp_path):
    header, row = (files("quadbound.drive") / "data" / "motors.csv").read_text().splitlines()[:2]
    cells = row.split(",")
    cells[header.split(",").index("mass_kg")] = "-0.1"
    bad = tmp_path / "motors.csv"
    bad.write_text(header + "\n" + ",".join(cells) + "\n")
    res = run(*SMALL, "--catalogue", bad)
    assert res.exit_code == 2
    assert "line 2, column 'mass_kg'" in res.stderr, res.stderr


def test_the_installed_command_runs_as_a_process(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "quadbound.cli", "design", *SMALL, "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "design.json").exists()
