"""`quadbound drives ...`, through typer's CliRunner."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from quadbound.cli import app

runner = CliRunner()


def run(*args):
    return runner.invoke(app, ["drives", *args], env={"COLUMNS": "200"})


def test_list_summary_and_filters():
    res = run("list")
    assert res.exit_code == 0 and "faulhaber" in res.output and "2159" in res.output
    res = run("list", "--family", "EC-max 30")
    assert res.exit_code == 0 and "272768" in res.output
    assert run("list", "--family", "gearheads").exit_code == 0


def test_fit_prints_factors_and_draws(tmp_path):
    res = run("fit", "--out", str(tmp_path / "figs"))
    assert res.exit_code == 0, res.output
    for text in ("tau_stall", "316.9", "c2", "rho_all"):
        assert text in res.output
    for name in ("fig10_stall_torque", "fig11_gearhead_speed", "fig13_body_density",
                 "fig14_gear_mass"):  # fmt: skip
        assert (tmp_path / "figs" / f"{name}.png").stat().st_size > 10_000


def test_check_table4_command():
    res = run("check-table4")
    assert res.exit_code == 0 and "inconsistent" in res.output


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("list", "--family", "xyz"), "matches no catalogue"),
        (("maps", "--hip-torque", "-1", "--hip-speed", "2", "--out", "OUT"), "--hip-torque"),
        (("maps", "--hip-torque", "0.1", "--hip-speed", "2", "--out", "OUT", "--factors", "x"),
         "factors = 'x' is invalid"),
        (("list", "--motors", "BAD"), "line 2, column 'mass_kg'"),
        (("fit", "--out", "FILE"), "is not a directory"),
    ],
)  # fmt: skip
def test_bad_input_one_line_no_traceback(tmp_path, args, message):
    bad = tmp_path / "bad.csv"
    bad.write_text("id,mass_kg,no_load_speed_rad_s,stall_torque_Nm\nA,-1,900,0.1\n")
    afile = tmp_path / "file.txt"
    afile.write_text("x")
    subs = {"BAD": str(bad), "OUT": str(tmp_path / "o"), "FILE": str(afile)}
    res = run(*[subs.get(a, a) for a in args])
    assert res.exit_code == 2
    out = res.output.strip()
    assert out.startswith("error:") and message in out and len(out.splitlines()) == 1
    assert "Traceback" not in res.output


def test_maps_draws_figures_15_and_16(tmp_path):
    res = run("maps", "--hip-torque", "0.05", "--hip-speed", "3", "--out", str(tmp_path))
    assert res.exit_code == 0, res.output
    assert (tmp_path / "fig15_mass_ratio.png").exists() and (
        tmp_path / "fig16_payload.png"
    ).exists()
