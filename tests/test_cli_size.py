"""`quadbound size`: the paper's drive reproduces Table 4; catalogue drives; bad input."""

import pytest
from cli_json import cli_json
from typer.testing import CliRunner

from quadbound.cli import app

runner = CliRunner()
KEYS = {
    "mass_ratio",
    "length_ratio",
    "leg_length",
    "leg_stiffness",
    "body_length",
    "inertia",
    "payload",
    "binding_limit",
}


def test_paper_drive_reproduces_table_4():
    """Table 4: m_p 8.625 kg, l0 0.3661 m, k 3349 N/m per leg, 2 p l0 = 0.544 m
    (docs/errata.md, E9-E11)."""
    args = [
        "size",
        "--mass",
        "10",
        "--motor-mass",
        "0.190",
        "--motor-size",
        "0.03408",
        "--reduction",
        "43",
        "--r",
        "25",
        "--p",
        "0.7431",
        "--json",
    ]
    record = cli_json(args)
    assert set(record) >= KEYS
    assert record["binding_limit"] == "none"
    assert record["payload"] == pytest.approx(8.625, abs=1e-3)
    assert record["leg_length"] == pytest.approx(0.3661, abs=1e-4)
    assert record["leg_stiffness"] == pytest.approx(3349, abs=1)
    assert record["body_length"] == pytest.approx(0.544, abs=1e-3)


def test_catalogue_drive():
    # this pair carries the 10 kg robot
    record = cli_json(["size", "--motor", "496651", "--gearhead", "203120", "--json"])
    assert set(record) >= KEYS


@pytest.mark.parametrize(
    "args",
    [
        ["--mass", "-1"],
        ["--motor", "496651"],
        ["--motor", "x", "--gearhead", "y"],
        ["--motor", "496651", "--gearhead", "203120", "--reduction", "43"],
        ["--factors", "nope"],
    ],
)
def test_bad_input_is_one_line(args):
    result = runner.invoke(app, ["size", *args])
    assert result.exit_code == 2, result.output
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error:"), result.output
