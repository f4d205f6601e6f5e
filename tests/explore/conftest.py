"""Shared inputs of the explorer tests: a small sweep store and a small design folder."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from quadbound.cli import app

LOSS_OPTIONS = {
    "leg_damping": "--leg-damping",
    "coulomb": "--coulomb",
    "ground_stiffness": "--ground-stiffness",
    "ground_time_constant": "--ground-time-constant",
}
TARGET_OPTIONS = {
    "r": "--r",
    "p": "--p",
    "j": "--j",
    "apex_height": "--apex-height",
    "froude": "--froude",
    "pitch_rate": "--pitch-rate",
}


def cli_gait(values: dict) -> dict:
    """``quadbound gait --json`` for the explorer's inputs (the reference of its numbers)."""
    args = ["gait", "--json"]
    for name, flag in {**TARGET_OPTIONS, **LOSS_OPTIONS}.items():
        args += [flag, repr(float(values[name]))]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


@pytest.fixture(scope="session")
def sweep_store(tmp_path_factory):
    path = tmp_path_factory.mktemp("explore") / "sweep.zarr"
    args = ["sweep", "--vary", "r=18:22:3", "--vary", "p=0.5:0.7:3", "--set", "pitch_rate=1",
            "--workers", "1", "--out", str(path), "--no-progress"]  # fmt: skip
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    return path


@pytest.fixture(scope="session")
def design_folder(small_design, tmp_path_factory):
    """design.json and evaluations.zarr (what the design view reads), without the figures."""
    from quadbound.design.evaluations import write_evaluations

    out = tmp_path_factory.mktemp("design")
    (out / "design.json").write_text(small_design.to_json())
    write_evaluations(small_design, out)
    return out
