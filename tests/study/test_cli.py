"""The study commands (sweep, plot, study ...), through typer's CliRunner."""

import pytest
import xarray as xr
from typer.testing import CliRunner

from quadbound.cli import app
from quadbound.study import TOY_EVALUATOR, open_sweep, sweep

runner = CliRunner()


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


def test_sweep_then_plot(tmp_path):
    out = tmp_path / "s.zarr"
    args = ("sweep", "--vary", "r=10:30:5", "--vary", "pitch_rate=-2,0,2", "--set", "p=0.5",
            "--out", out, "--workers", 1, "--evaluator", TOY_EVALUATOR)  # fmt: skip
    res = invoke(*args)
    assert res.exit_code == 0, res.output
    assert "15 points (r 5 x pitch_rate 3)" in res.output
    ds = open_sweep(out, complete=True)
    ref = sweep(
        {"r": "10:30:5", "pitch_rate": "-2,0,2"},
        {"p": 0.5},
        evaluator=TOY_EVALUATOR,
        workers=1,
        progress=False,
    )
    xr.testing.assert_allclose(ds, ref, rtol=1e-12, atol=0)
    res = invoke(*args)
    assert res.exit_code == 0 and "nothing to compute" in res.output
    res = invoke("plot", out, "--out", tmp_path / "png")
    assert res.exit_code == 0, res.output
    assert (tmp_path / "png" / "s.png").stat().st_size > 10_000
    res = invoke("plot", out, "--var", "stride_time", "--var", "hip_torque", "--x", "r")
    assert res.exit_code == 0, res.output
    assert (tmp_path / "s.png").exists()


def test_study_figure_command(tmp_path):
    res = invoke(
        "study",
        "fig3",
        "--count",
        5,
        "--out",
        tmp_path,
        "--workers",
        1,
        "--evaluator",
        TOY_EVALUATOR,
    )
    assert res.exit_code == 0, res.output
    assert (tmp_path / "fig3-5.png").exists() and (tmp_path / "fig3-5.zarr").exists()
    res = invoke("study", "list")
    assert res.exit_code == 0 and "fig9" in res.output


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["sweep", "--vary", "rr=10:30:5", "--out", "x.zarr"], "did you mean 'r'"),
        (["sweep", "--vary", "r=30:10:5", "--out", "x.zarr"], "stop must be larger"),
        (["sweep", "--vary", "r=10:30:0", "--out", "x.zarr"], "count must be >= 1"),
        (["sweep", "--vary", "r=10,nan", "--out", "x.zarr"], "not finite"),
        (["sweep", "--vary", "r=", "--out", "x.zarr"], "empty"),
        (["sweep", "--vary", "r=10,10", "--out", "x.zarr"], "duplicate"),
        (["sweep", "--vary", "r=1:2:3", "--set", "r=5", "--out", "x.zarr"], "both varied"),
        (
            ["sweep", "--vary", "r=1:2:3", "--set", "forude=5", "--out", "x.zarr"],
            "did you mean 'froude'",
        ),
        (["sweep", "--vary", "r=1:2:3", "--out", "x.txt"], "must end with .zarr"),
        (
            [
                "sweep",
                "--vary",
                "r=1:2:3",
                "--out",
                "x.zarr",
                "--workers",
                "2",
                "--scheduler",
                "tcp://127.0.0.1:1",
            ],
            "not both",
        ),
        (
            ["sweep", "--vary", "r=1:2:3", "--out", "x.zarr", "--evaluator", "nope"],
            "module:function",
        ),
        (["sweep", "--vary", "r=1:2:3"], "Missing option '--out'"),
        (
            ["sweep", "--vary", "r=1:2:3", "--out", "x.zarr", "--workers", "many"],
            "Invalid value for '--workers'",
        ),
        (["plot", "missing.zarr"], "does not exist"),
        (["study", "fig3", "--count", "1"], "count"),
    ],
)
def test_bad_input_is_one_line_exit_2(tmp_path, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    res = runner.invoke(app, args)
    assert res.exit_code == 2, res.output
    lines = [s for s in res.output.splitlines() if s.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), res.output
    assert message in lines[0]
    assert "Traceback" not in res.output
    assert not (tmp_path / "x.zarr").exists()


def test_store_of_another_sweep_and_default_evaluator(tmp_path):
    out = tmp_path / "s.zarr"
    base = ["sweep", "--vary", "r=10:30:5", "--out", out, "--workers", 1]
    assert invoke(*base, "--evaluator", TOY_EVALUATOR).exit_code == 0
    res = invoke(*base, "--set", "p=0.7", "--evaluator", TOY_EVALUATOR)
    assert res.exit_code == 2 and "the fixed parameter p differs" in res.output
    res = invoke("sweep", "--vary", "r=15:25:3", "--out", tmp_path / "t.zarr", "--workers", 1)
    assert res.exit_code == 0, res.output
    ds = open_sweep(tmp_path / "t.zarr")
    assert ds.attrs["evaluator"] == "quadbound.study.evaluate:gait_evaluate_chunk"
    assert (ds["status"].values == 0).all()


def test_plot_a_slice_of_a_three_dimensional_store(tmp_path):
    out = tmp_path / "three.zarr"
    res = invoke(
        "sweep",
        "--vary",
        "j=0.8,1.2",
        "--vary",
        "r=10:30:4",
        "--vary",
        "pitch_rate=-1:1:3",
        "--out",
        out,
        "--workers",
        1,
        "--evaluator",
        TOY_EVALUATOR,
    )
    assert res.exit_code == 0, res.output
    res = invoke("plot", out)
    assert res.exit_code == 2 and "select j first" in res.output
    res = invoke("plot", out, "--sel", "j=1.2", "--var", "stable", "--no-stars")
    assert res.exit_code == 0, res.output
    assert (tmp_path / "three.png").exists()
    res = invoke("plot", out, "--sel", "froude=1")
    assert res.exit_code == 2 and "not a dimension" in res.output
