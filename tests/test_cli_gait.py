"""`quadbound gait`: tables, JSON keys, SI robots, exit codes."""

from cli_json import cli_json
from typer.testing import CliRunner

from quadbound.cli import app

runner = CliRunner()
JSON_KEYS = {
    "theta_apex",
    "gamma_back",
    "gamma_front",
    "stride_time",
    "phases",
    "gait",
    "eigenvalues",
    "stable",
    "residual",
    "status",
}


def test_default_gait_is_found():
    result = runner.invoke(app, ["gait"])
    assert result.exit_code == 0, result.output
    assert "pronk" in result.output and "touchdown angle" in result.output


def test_json_has_the_documented_keys():
    record = cli_json(["gait", "--pitch-rate", "1.0", "--json"])
    assert set(record) >= JSON_KEYS
    assert record["phases"] == "fl-b-fl-f-fl" and len(record["eigenvalues"]) == 4
    assert all(len(v) == 2 for v in record["eigenvalues"])


def test_si_robot_scout_ii():
    args = [
        "gait",
        "--mass",
        "20.865",
        "--inertia",
        "1.3",
        "--leg-stiffness",
        "3520",
        "--half-hip-separation",
        "0.276",
        "--leg-length",
        "0.323",
        "--gravity",
        "9.8",
        "--apex-height-m",
        "0.35",
        "--speed",
        "1.0",
        "--pitch-rate-si",
        "150",
        "--json",
    ]
    record = cli_json(args)
    assert abs(record["si"]["speed_m_s"] - 1.0) < 1e-12 and record["si"]["stride_time_s"] > 0


def test_all_solutions_is_a_list():
    assert isinstance(cli_json(["gait", "--pitch-rate", "1.0", "--all", "--json"]), list)


def test_no_gait_exits_1_with_reason():
    result = runner.invoke(app, ["gait", "--apex-height", "0.3"])
    assert result.exit_code == 1
    assert "no gait" in result.output and "Traceback" not in result.output


def test_bad_input_exits_2_in_one_line():
    for args in (["--r", "-1"], ["--froude", "nan"], ["--r", "2", "--mass", "3"]):
        result = runner.invoke(app, ["gait", *args])
        assert result.exit_code == 2, (args, result.output)
        lines = [line for line in result.output.splitlines() if line.strip()]
        assert len(lines) == 1 and lines[0].startswith("error:"), result.output


def test_plot_and_animate(tmp_path):
    png, gif = tmp_path / "gait.png", tmp_path / "gait.gif"
    result = runner.invoke(app, ["gait", "--plot", str(png), "--animate", str(gif)])
    assert result.exit_code == 0, result.output
    assert png.stat().st_size > 1000 and gif.stat().st_size > 1000
