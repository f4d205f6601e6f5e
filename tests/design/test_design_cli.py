"""``quadbound design`` through typer's CliRunner: JSON, the printed sheet, one-line errors."""

import json
import os
import subprocess
import sys
from importlib.resources import files
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from quadbound.cli import app
from quadbound.design import design

runner = CliRunner()
SMALL = ["--r", "20,25", "--p", "0.5,0.6", "--no-report", "--no-progress"]


def run(*args):
    """`quadbound design ARGS`, without the MuJoCo check unless ARGS ask for one (its own test)."""
    args = [*map(str, args)]
    if "--candidates" not in args:
        args += ["--candidates", "0"]
    return runner.invoke(app, ["design", *args], env={"COLUMNS": "200"})


def test_json_has_the_design_sheet_in_si(tmp_path):
    res = run(*SMALL, "--out", tmp_path, "--json")
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert data["target_mass"] == 10.0 and data["target_reached"] is True
    # the optimum is the maximum of eq. (56), written out again, over the API's evaluations of
    # the same grid
    shapes = design(10.0, grid={"r": [20.0, 25.0], "p": [0.5, 0.6]}).shapes
    cost, payload = shapes.specific_resistance.values, shapes.payload.values
    ok = np.isfinite(cost) & np.isfinite(payload)
    pi = np.where(ok, 0.5 * cost[ok].min() / cost + 0.5 * payload / payload[ok].max(), np.nan)
    i, k = np.unravel_index(np.nanargmax(pi), pi.shape)
    assert (data["r"], data["p"]) == (shapes.r.values[i], shapes.p.values[k])
    assert data["payload"] == pytest.approx(payload[i, k], rel=1e-12)
    assert data["performance_index"] == pytest.approx(pi[i, k], rel=1e-14)
    assert data["leg_stiffness"] == pytest.approx(
        data["r"] * data["robot_mass"] * 9.81 / (2 * data["leg_length"]), rel=1e-12
    )
    assert data["inertia"] == pytest.approx(
        data["j"] * data["robot_mass"] * (data["p"] * data["leg_length"]) ** 2, rel=1e-12
    )
    assert list(tmp_path.iterdir()) == []  # --no-report: not even design.json


def test_sheet_is_printed_with_the_chosen_drive(tmp_path):
    res = run(*SMALL, "--mass", "12", "--w-e", "0.3", "--w-p", "0.7")
    assert res.exit_code == 0, res.output
    assert "Design sheet" in res.stdout and "Maximum payload" in res.stdout
    assert "not the target" not in res.stdout
    assert "no files written (--no-report)" in res.stdout
    data = json.loads(run(*SMALL, "--mass", "12", "--w-e", "0.3", "--w-p", "0.7", "--json").stdout)
    assert data["inputs"]["w_e"] == 0.3 and data["target_mass"] == 12.0
    assert data["motor"] in res.stdout


def test_unreachable_mass_exits_1_with_the_reachable_design_labelled(tmp_path):
    res = run(*SMALL, "--mass", "300")
    assert res.exit_code == 1, res.output
    errors = [ln for ln in res.stderr.splitlines() if ln.startswith("error:")]
    assert len(errors) == 1, res.stderr
    assert "target mass 300 kg not reached" in errors[0] and "thermal limit (eq. 52)" in errors[0]
    assert "Design sheet (Table 4 form): reachable design, not the target" in res.stdout
    assert "Robot mass" in res.stdout  # the sheet is still printed
    data = json.loads(run(*SMALL, "--mass", "300", "--json").stdout)
    assert data["target_reached"] is False and "not reached" in data["reason"]
    assert data["robot_mass"] < 300 * 0.999 and data["target_mass"] == 300.0
    assert f"the design (max P.I.) is {data['robot_mass']:.4g} kg" in errors[0]


def test_no_report_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the default --out (out/design) too
    for extra in ([], ["--out", "given"], ["--json"], ["--json", "--out", "given"]):
        res = run(*SMALL, *extra)
        assert res.exit_code == 0, res.output
        assert list(tmp_path.iterdir()) == [], extra


def test_json_without_out_writes_no_report(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = run("--r", "20,25", "--p", "0.5,0.6", "--no-progress", "--json")
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["target_mass"] == 10.0
    assert list(tmp_path.iterdir()) == []


def test_json_with_out_writes_the_report(tmp_path):
    out = tmp_path / "report"
    res = run("--r", "20,25", "--p", "0.5", "--no-progress", "--no-animate", "--json",
              "--out", out)  # fmt: skip
    assert res.exit_code == 0, res.output
    printed = json.loads(res.stdout)
    stored = json.loads((out / "design.json").read_text())
    assert (out / "index.html").is_file()
    assert {k: v for k, v in stored.items() if k != "timings"} == printed


def test_limits_factors_states_the_exceeded_catalogue_ratings():
    res = run(*SMALL, "--limits", "factors", "--json")
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    ratings = data["catalogue_ratings"]
    assert ratings["limits"] == "factors"
    assert ratings["motor"] == data["motor"] and ratings["gearhead"] == data["gearhead"]
    assert "continuous torque" in ratings["exceeded"] and ratings["torque_use"] > 1
    assert data["rms_torque_use"] <= 1 + 1e-9  # against the scaling-law limit the sizing used
    assert ratings["torque_use"] == pytest.approx(
        ratings["hip_torque_Nm"] / ratings["hip_torque_rating_Nm"], rel=1e-12
    )
    assert ratings["hip_torque_Nm"] == pytest.approx(
        data["safety_factor"] * data["hip_torque_rms"], rel=1e-12
    )
    warning = [ln for ln in res.stderr.splitlines() if ln.startswith("warning:")]
    assert len(warning) == 1 and "exceeds its own catalogue ratings" in warning[0]
    assert f"{ratings['torque_use']:.3g}x its continuous rating" in warning[0]
    sheet = run(*SMALL, "--limits", "factors")
    assert "exceeds its own catalogue ratings" in sheet.stdout


def test_catalogue_limits_meet_the_ratings_silently():
    res = run(*SMALL, "--json")
    ratings = json.loads(res.stdout)["catalogue_ratings"]
    assert ratings["exceeded"] == [] and ratings["limits"] == "catalogue"
    assert "warning:" not in res.stderr


def test_the_sheets_cells_are_whole_without_a_terminal(tmp_path):
    """In a pipe (CliRunner's output is not a terminal) and with no COLUMNS, each row of the
    sheet is one line, its cells whole: the motor's and the gearhead's long names."""
    args = [*SMALL, "--candidates", "0", "--leg-mass", "0.005"]  # its optimum's motor: ECX 22
    sheet = json.loads(runner.invoke(app, ["design", *args, "--json", "--out", tmp_path]).stdout)
    res = runner.invoke(app, ["design", *args], env={"COLUMNS": None})
    assert res.exit_code == 0, res.output
    assert "…" not in res.stdout
    rows = [ln for ln in res.stdout.splitlines() if ln.startswith("│")]
    assert rows and all(not ln.startswith("│   ") for ln in rows)  # no continuation lines
    names = [f"{sheet[part]} ({sheet[part + '_series']})" for part in ("motor", "gearhead")]
    assert max(map(len, names)) > 40, names  # a cell wider than a narrow terminal's share
    for name in names:
        assert any(f" {name} │" in ln for ln in rows), name


def test_the_sweeps_records_are_the_heartbeats_stages():
    """solving gaits done/total (the failed points from the first chunk on); sizing the drives
    once every gait is solved."""
    from quadbound.cli.design import _sweep_stage
    from quadbound.study import SweepProgress

    class Beat:
        def __init__(self):
            self.stages = []

        def stage(self, text):
            self.stages.append(text)

    beat = Beat()
    for at in (SweepProgress(0, 4), SweepProgress(2, 4, 0), SweepProgress(4, 4, 1)):
        _sweep_stage(beat, at)
    assert beat.stages == [
        "solving gaits 0/4",
        "solving gaits 2/4 (0 without a gait)",
        "solving gaits 4/4 (1 without a gait)",
        "sizing the catalogue drives at every shape, every shape on the machine model, the "
        "optimum, sensitivities",
    ]


def test_progress_lines_on_stderr_without_a_terminal():
    args = [a for a in SMALL if a != "--no-progress"]
    res = run(*args)
    assert res.exit_code == 0, res.output
    lines = [ln for ln in res.stderr.splitlines() if ln.startswith("design [")]
    text = "\n".join(lines)
    assert "loading the gait and energetics kernels" in text
    assert "solving gaits 0/4" in text and "solving gaits 4/4" in text
    assert "sizing the catalogue drives" in text
    quiet = run(*SMALL)
    assert not [ln for ln in quiet.stderr.splitlines() if ln.startswith("design [")]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--mass", "-3"], "error: target_mass = -3.0 is invalid"),
        (["--w-e", "-1"], "error: weight w_e = -1.0 is invalid"),
        (["--r", "10:30:x"], "error: grid r = '10:30:x' is invalid"),
        (["--limits", "loose"], "error: limits = 'loose' is invalid"),
        (["--cost", "speed"], "error: cost = 'speed' is invalid"),
        (["--hip-range", "0"], "error: hip_range = 0.0 is invalid"),
        (["--leg-mass", "0.5"], "error: leg_mass = 0.5 is invalid"),
        (["--leg-inertia", "-0.2"], "error: leg_inertia = -0.2 is invalid"),
        (["--foot-mass", "1.5"], "error: foot_mass = 1.5 is invalid"),
        (["--leg-mass", "0.03", "--leg-inertia", "0.05"], "error: leg_inertia = 0.05 (of"),
        (["--torque", "max"], "error: torque = 'max' is invalid"),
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
    """Piped (no terminal): progress lines on stderr, repeated while a stage lasts; with
    --no-report no file anywhere."""
    args = [a for a in SMALL if a != "--no-progress"]
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "quadbound.cli",
            "design",
            *args,
            "--candidates",
            "0",
            "--out",
            str(tmp_path / "x"),
        ],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=tmp_path,
        env={**os.environ, "QUADBOUND_PROGRESS_INTERVAL": "0.05"},
    )
    assert proc.returncode == 0, proc.stderr
    assert list(tmp_path.iterdir()) == []
    lines = [ln for ln in proc.stderr.splitlines() if ln.startswith("design [")]
    assert any("solving gaits 4/4" in ln for ln in lines), proc.stderr
    assert any("(still, " in ln for ln in lines), proc.stderr


@pytest.mark.slow  # MuJoCo runs (~6-22 s): CI's whole suite runs it, `make test` does not
def test_the_mujoco_check_runs_the_best_candidates_and_says_which_passed(tmp_path):
    """--candidates 2: the two best designs run in MuJoCo (verify, 30 strides) in folders of
    their own; the sheet is the best that passed, or the command exits 1 saying none did."""
    res = run("--r", "20,25", "--p", "0.5,0.6", "--no-progress", "--no-animate", "--candidates",
              "2", "--out", tmp_path)  # fmt: skip
    data = json.loads((tmp_path / "design.json").read_text())
    checks = data["machine_check"]
    # evaluated on the machine model first: every shape screened (a line), the sheet the
    # orbit's, a line per full evaluation (a shape again where its best drive changed),
    # design.json the last of each shape's
    assert data["demand_model"] == "machine model" and data["machine_model"]
    full = data["machine_model"]
    assert res.stderr.count("machine model: r ") >= len(full) > 0
    assert res.stderr.count(" with an orbit (") == 1  # the screen's line
    screen = data["machine_screen"]  # the 2 x 2 grid's shapes, each screened
    assert screen["shapes"] + len({(m["r"], m["p"]) for m in full}) == 4
    assert 1 <= len(checks) <= 2 and [c["rank"] for c in checks] == list(range(1, len(checks) + 1))
    lines = [ln for ln in res.stdout.splitlines() if ln.strip().startswith("MuJoCo candidate")]
    assert len(lines) == len(checks)
    for c, line in zip(checks, lines, strict=True):
        written = Path(c["folder"]) / "verify.json"
        if not c["run"]:  # stopped, never started or set aside: a better one passed
            assert not written.exists() and not c["passed"] and "not needed" in line
            continue
        assert json.loads(written.read_text())["passed"] == c["passed"]
        assert ("passed" if c["passed"] else "failed") in line
    if data["verified"]:
        assert res.exit_code == 0, res.output
        first = next(c for c in checks if c["passed"])
        assert (data["r"], data["p"]) == (first["r"], first["p"])
        assert all(not c["passed"] for c in checks[: checks.index(first)])
        assert all(not c["run"] for c in checks[checks.index(first) + 1 :])  # not needed
    else:
        assert res.exit_code == 1 and "passes in MuJoCo" in res.stderr


def test_every_default_quadbound_design_shows_is_the_apis():
    """What `quadbound design --help` shows as a default is what design(), its grid, its gait,
    its losses and MachineChecks() take when nothing is given (one home: quadbound.defaults)."""
    import inspect

    import typer.main

    from quadbound.cli.design import _grid
    from quadbound.design.checks import MachineChecks
    from quadbound.design.search import DEFAULT_GAIT, DEFAULT_GRID, DEFAULT_LOSSES

    shown = {p.name: p.default for p in typer.main.get_command(app).commands["design"].params}
    api = {name: p.default for name, p in inspect.signature(design).parameters.items()}
    assert shown["mass"] == api["target_mass"]
    for name in ("factors", "limits", "rho", "cost", "candidates"):
        assert shown[name] == api[name], name
    assert (shown["w_e"], shown["w_p"]) == tuple(api["weights"])
    grid, single = _grid(shown["r"], shown["p"], shown["j"], shown["froude"])
    assert set(grid) == set(DEFAULT_GRID)
    for name, values in DEFAULT_GRID.items():
        np.testing.assert_array_equal(grid[name], values)
    assert single["j"] == api["j"]
    gait = (shown["apex_height"], single["froude"], shown["pitch_rate"])
    assert gait == (DEFAULT_GAIT.apex_height, DEFAULT_GAIT.froude, DEFAULT_GAIT.pitch_rate)
    for name in ("leg_damping", "coulomb", "ground_stiffness", "ground_time_constant"):
        assert shown[name] == getattr(DEFAULT_LOSSES, name), name
    checks = MachineChecks()
    for name in ("toe_clearance", "body_clearance", "hip_range", "safety_factor", "torque"):
        assert shown[name] == getattr(checks, name), name
    assert shown["allow_sensorless"] == checks.allow_sensorless


def test_no_feasible_design_is_a_failed_run_exit_1():
    """Valid input with no feasible design: the work failed (exit 1), not the input (2)."""
    res = run(*SMALL, "--mass", "0.002")
    assert res.exit_code == 1, res.output
    lines = [ln for ln in res.stderr.splitlines() if ln.startswith("error:")]
    assert len(lines) == 1 and "no feasible design for target_mass = 0.002 kg" in lines[0]


def test_the_mujoco_table_shows_the_machine_orbit_beside_the_run():
    """The design's MuJoCo check: per quantity the run, the machine model's orbit (- where it
    has none), the sheet and the rating."""
    from types import SimpleNamespace

    from rich.console import Console

    from quadbound.cli.design import _mujoco_table

    run = (("torque_rms", 1.791, "N m"), ("torque_peak", 3.573, "N m"),
           ("speed_rms", 7.052, "rad/s"), ("speed_peak", 16.72, "rad/s"))  # fmt: skip
    margins = {k: {"value": v, "limit": 10.0, "margin": 1 - v / 10.0, "unit": u} for k, v, u in run}
    sheet = SimpleNamespace(hip_torque_rms=1.796, hip_torque_peak=3.255, hip_speed_rms=5.484,
                            hip_speed=12.5)  # fmt: skip
    record = {"margins": margins, "machine_demand": {"torque_rms": 1.787, "torque_peak": 3.5726,
                                                     "speed_peak": 16.76}}  # fmt: skip
    result = SimpleNamespace(screening=[(SimpleNamespace(rank=3, sheet=sheet),
                                         SimpleNamespace(passed=True, record=record))])  # fmt: skip
    console = Console(width=200, record=True)
    console.print(_mujoco_table(result))
    text = console.export_text()
    rows = {ln.split("│")[1].strip(): [c.strip() for c in ln.split("│")[2:-1]]
            for ln in text.splitlines() if ln.startswith("│")}  # fmt: skip
    assert "Orbit" in text
    assert rows["Hip torque RMS"][:3] == ["1.791", "1.787", "1.796"]
    assert rows["Hip torque peak"][:3] == ["3.573", "3.573", "3.255"]
    assert rows["Hip speed RMS"][:3] == ["7.052", "-", "5.484"]
    assert rows["Hip speed peak"][:3] == ["16.72", "16.76", "12.5"]


def test_a_heartbeat_note_prints_once_and_the_stage_goes_on(capsys):
    """The machine model's lines (Heartbeat.note) print once each; the stage's line repeats."""
    import time

    from quadbound.design.progress import Heartbeat

    with Heartbeat(interval=0.05) as beat:
        beat.stage("stage A")
        beat.note("machine model: a line")
        time.sleep(0.3)
    err = capsys.readouterr().err
    assert err.count("machine model: a line") == 1
    assert "stage A (still, " in err and err.index("stage A") < err.index("machine model")
