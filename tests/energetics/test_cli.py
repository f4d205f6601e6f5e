"""`quadbound gait` with loss options: table, JSON keys, SI robot, --active, bad input."""

import json

from cli_json import cli_json
from typer.testing import CliRunner

from quadbound.cli import app
from quadbound.cli.gait import ENERGETICS_KEYS

runner = CliRunner()
KEYS = set(ENERGETICS_KEYS)
LOSSES = ["--leg-damping", "0.01", "--coulomb", "0.004", "--ground-stiffness", "60"]


def test_json_has_the_loss_keys():
    args = ["gait", *LOSSES, "--ground-time-constant", "0.02", "--json"]
    record = cli_json(args)
    assert set(record) >= KEYS
    assert record["total_loss"] == record["mechanical_loss"] + record["ground_loss"]
    assert record["ground_loss"] > 0 and "active" not in record
    assert record["losses"]["ground_stiffness"] == 60


def test_active_adds_the_comparison():
    active = cli_json(["gait", "--pitch-rate", "1", *LOSSES, "--active", "--json"])["active"]
    assert active["status"] == "ok"
    assert abs(active["energy_residual"]) < 1e-7
    assert active["orbit_distance"] < 0.02


def test_table_and_si_robot():
    args = ["gait", "--mass", "20", "--inertia", "0.5", "--leg-stiffness", "3500"]
    args += ["--half-hip-separation", "0.18", "--leg-length", "0.3", "--leg-damping", "0.02"]
    result = runner.invoke(app, [*args, "--active"])
    assert result.exit_code == 0, result.output
    assert "cost of locomotion" in result.output and "N m" in result.output
    assert "active gait" in result.output
    record = json.loads(runner.invoke(app, [*args, "--json"]).output)
    assert record["energetics_si"]["hip_torque_n_m"] > 0


def test_active_labels_each_hip_torque():
    """The passive gait's torque (all losses) and the active gait's (leg friction only, and
    with the ground loss) are labelled as such, per physical hip."""
    result = runner.invoke(
        app, ["gait", "--pitch-rate", "1", *LOSSES, "--active"], env={"COLUMNS": "240"}
    )
    assert result.exit_code == 0, result.output
    out = result.output
    assert "hip torque per physical hip (passive gait: replaces friction + ground)" in out
    assert "hip torque per physical hip (active: replaces leg friction only)" in out
    assert "passive estimate E_m/(2 sum|dphi|)" in out
    assert "hip torque per physical hip (active: replaces friction + ground)" in out
    assert "the ground is not fed back" in out


def test_no_loss_options_no_loss_keys():
    record = json.loads(runner.invoke(app, ["gait", "--json"]).output)
    assert not (KEYS - {"hip_torque"}) & set(record)


def test_bad_loss_options_exit_2():
    for args in (
        ["--leg-damping", "-1"],
        ["--ground-stiffness", "0"],
        ["--swing", "x", "--active"],
    ):
        result = runner.invoke(app, ["gait", *args])
        assert result.exit_code == 2
        assert "error:" in result.output
