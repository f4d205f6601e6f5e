"""The strategies named by type (issue 26): each choice reaches the computation it names, the
API converts an old name once (a ParameterError naming the parameter, its value and the
allowed names), the command line refuses a bad name in one line (exit 2), and the outputs keep
the names as plain strings."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from typer.testing import CliRunner

import quadbound as qb
from quadbound.cli import app
from quadbound.design import design
from quadbound.design.checks import CostMeasure, MachineChecks, TorqueDemand, torque_demand
from quadbound.drive import DriveLimits, combine, get_factors, size, size_pairs
from quadbound.energetics import (
    GROUND_ASYMPTOTIC_BELOW,
    GroundMethod,
    Losses,
    SwingProfile,
    energetics,
)

STRATEGIES = (DriveLimits, TorqueDemand, SwingProfile, GroundMethod, CostMeasure)
DEMAND = dict(hip_torque=0.05, hip_speed=3.0, r=25.0, p=0.7, j=1.0)


@pytest.fixture(scope="module")
def pairs():
    return combine()


@pytest.fixture(scope="module")
def gait():
    return qb.find_gait(qb.Shape(20.0, 0.6, 1.0), 1.2, 1.5, 1.0)


@pytest.mark.parametrize("kind", STRATEGIES)
def test_a_strategy_has_no_parameters_to_leave_unused(kind):
    """Each choice is a bare name, its value the old string: no choice of these has a parameter
    of its own (the factors, the safety factor, the swing fraction serve every choice), so none
    can be given one it would not use."""
    for choice in kind:
        assert isinstance(choice, str) and str(choice) == choice.value
        assert not dataclasses.is_dataclass(choice)


def test_drive_limits_reach_the_sizing(pairs):
    """FACTORS sizes with the scaling laws and the pairs' stage counts, CATALOGUE with each
    pair's own ratings, efficiency and gearhead mass; the two differ."""
    paper = get_factors("paper")
    drive = (pairs.motor_mass_kg, pairs.motor_size_m, pairs.reduction)
    by_laws = size(10.0, *drive, stages=pairs.stages, factors=paper, **DEMAND)
    own = size(
        10.0,
        *drive,
        efficiency=pairs.efficiency,
        gearhead_mass=pairs.gearhead_mass_kg,
        factors=pairs.own_factors(paper),
        **DEMAND,
    )
    for limits, expected in ((DriveLimits.FACTORS, by_laws), (DriveLimits.CATALOGUE, own)):
        got = size_pairs(pairs, 10.0, limits=limits, **DEMAND)
        np.testing.assert_array_equal(got.payload, expected.payload)
        np.testing.assert_array_equal(got.mass_ratio_max, expected.mass_ratio_max)
        assert got.factors == expected.factors
    assert not np.array_equal(by_laws.payload, own.payload)
    assert DriveLimits.CATALOGUE.factors_of(pairs, paper).name.startswith("catalogue")
    assert DriveLimits.FACTORS.factors_of(pairs, paper) is paper


def test_torque_demands_reach_the_held_torque():
    mean, rms, peak, ratio = np.array([1.0, 2.0]), np.array([1.5, 2.5]), np.array([4.0, 3.0]), 0.5
    stride = MachineChecks(safety_factor=1.25)
    paper = MachineChecks(safety_factor=1.25, torque=TorqueDemand.MEAN)
    np.testing.assert_array_equal(torque_demand(mean, rms, peak, ratio, paper), 1.25 * mean)
    np.testing.assert_array_equal(
        torque_demand(mean, rms, peak, ratio, stride), 1.25 * np.array([2.0, 2.5])
    )
    assert MachineChecks.paper().torque is TorqueDemand.MEAN


def test_swing_profiles_reach_the_swing_speed(gait):
    losses = Losses(0.01)
    speeds = {p: energetics(gait, losses, swing=p).hip_speed_swing for p in SwingProfile}
    constant = speeds[SwingProfile.CONSTANT]
    for profile, speed in speeds.items():
        ratio = np.divide(speed, constant)
        np.testing.assert_allclose(ratio, profile.peak_over_mean, rtol=1e-14)
    assert SwingProfile.MINIMUM_JERK.peak_over_mean == 15 / 8


@pytest.mark.parametrize(
    ("cost", "variable"),
    [(CostMeasure.PAPER, "cost_of_locomotion"), ("specific_resistance", "specific_resistance")],
)
def test_cost_measures_reach_the_index(cost, variable):
    """The design's index is eq. (56) on the measure's own variable (named here, not through
    COSTS), recorded as its plain name."""
    d = design(10.0, grid={"r": np.array([20.0, 25.0]), "p": np.array([0.4, 0.6])}, cost=cost)
    ds = d.shapes
    values, payload = ds[variable].values, ds.payload.values
    mass = ds.robot_mass.values
    with np.errstate(invalid="ignore"):
        reaching = np.abs(mass / 10.0 - 1) <= 1e-3
    ok = np.isfinite(values) & np.isfinite(payload) & (reaching if reaching.any() else True)
    pi = np.where(ok, 0.5 * values[ok].min() / values + 0.5 * payload / payload[ok].max(), np.nan)
    np.testing.assert_allclose(ds.performance_index.values, pi, rtol=1e-14, equal_nan=True)
    assert d.inputs.cost is CostMeasure(cost)
    assert type(d.inputs.to_dict()["cost"]) is str and d.inputs.to_dict()["cost"] == str(cost)


def test_ground_methods_reach_the_ground_loss(gait):
    """INTEGRATE and ASYMPTOTIC give their methods; AUTO takes the expansion only below
    GROUND_ASYMPTOTIC_BELOW, and then its loss is the expansion's to the bit."""
    tiny = Losses(0.01, 0.0, 100.0, 0.5 * GROUND_ASYMPTOTIC_BELOW)
    slow = Losses(0.01, 0.0, 100.0, 0.01)
    used = {m: energetics(gait, tiny, ground=m) for m in GroundMethod}
    assert used[GroundMethod.INTEGRATE].ground_method == "integrated"
    assert used[GroundMethod.ASYMPTOTIC].ground_method == "asymptotic"
    assert used[GroundMethod.AUTO].ground_loss == used[GroundMethod.ASYMPTOTIC].ground_loss
    auto, integrated = (energetics(gait, slow, ground=m) for m in ("auto", "integrate"))
    assert auto.ground_method == "integrated" and auto.ground_loss == integrated.ground_loss


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda _: size_pairs(combine(), 10.0, limits="both", **DEMAND), "limits"),
        (lambda _: MachineChecks(torque="max"), "torque"),
        (lambda g: energetics(g, swing="cubic"), "swing"),
        (lambda g: energetics(g, ground="exact"), "ground"),
        (lambda g: qb.active_gait(g, Losses(0.01), ground="exact"), "ground"),
        (lambda _: design(10.0, cost="speed"), "cost"),
    ],
)
def test_an_old_name_is_converted_once_or_refused_by_name(gait, call, name):
    with pytest.raises(qb.ParameterError, match=f"{name} = '[a-z]+' is invalid: it must be one"):
        call(gait)


def test_names_and_types_are_one():
    """The old names give the same objects (the compatibility path), and outputs keep them as
    plain strings (design.json's and energetics' keys and values as before)."""
    assert MachineChecks(torque="mean") == MachineChecks(torque=TorqueDemand.MEAN)
    assert type(MachineChecks().to_dict()["torque"]) is str
    assert MachineChecks().to_dict()["torque"] == "stride"


def test_energetics_records_the_swing_as_its_name(gait):
    e = energetics(gait, Losses(0.01), swing=SwingProfile.CONSTANT)
    assert e.swing is SwingProfile.CONSTANT
    assert type(e.to_dict()["swing"]) is str and e.to_dict()["swing"] == "constant"
    assert type(e.to_xarray().attrs["swing"]) is str


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["design", "--r", "20", "--p", "0.5", "--no-report", "--limits", "loose"],
            "error: limits = 'loose' is invalid: it must be one of 'factors', 'catalogue'",
        ),
        (
            ["design", "--r", "20", "--p", "0.5", "--no-report", "--torque", "max"],
            "error: torque = 'max' is invalid: it must be one of 'stride', 'mean'",
        ),
        (
            ["design", "--r", "20", "--p", "0.5", "--no-report", "--cost", "speed"],
            "error: cost = 'speed' is invalid: it must be one of 'specific_resistance', 'paper'",
        ),
        (
            ["gait", "--active", "--swing", "cubic"],
            "error: --swing = 'cubic' is invalid: it must be one of 'constant', 'minimum_jerk'",
        ),
        (
            ["drives", "maps", "--hip-torque", "0.1", "--hip-speed", "2", "--out", "OUT"]
            + ["--limits", "both"],
            "error: limits = 'both' is invalid: it must be one of 'factors', 'catalogue'",
        ),
    ],
)
def test_a_bad_name_on_the_command_line_is_one_line_and_exit_2(tmp_path, args, message):
    args = [str(tmp_path / "maps") if a == "OUT" else a for a in args]
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.stderr.splitlines() if ln.startswith("error:")]
    assert lines == [message], res.stderr
