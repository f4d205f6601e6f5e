"""The gait evaluator (the default): sweep values equal single find_gait + energetics calls."""

import math

import numpy as np
import pytest
from polish import fail_polish

import quadbound
from quadbound.gait import _solver
from quadbound.gait.fixedpoint import OUTCOMES
from quadbound.study import DEFAULT_EVALUATOR, DEFAULTS, OUTPUTS, sweep
from quadbound.study.evaluate import (
    GAIT_STATUS_MEANINGS,
    evaluate_points,
    evaluator_attribute,
    gait_evaluate_chunk,
)

ANGLES = ("gamma_back", "gamma_front", "theta_apex", "stride_time")
STABILITY = ("stable", "multipliers_polished")
LOSSES = tuple(name for name in OUTPUTS if name not in ANGLES + STABILITY)


def _reference(r, pitch_rate, d=DEFAULTS):
    shape = quadbound.Shape(r, d["p"], d["j"])
    fp = quadbound.find_gait(shape, d["apex_height"], d["froude"], pitch_rate)
    losses = quadbound.Losses(
        leg_damping=d["leg_damping"],
        coulomb=d["coulomb"],
        ground_stiffness=d["ground_stiffness"],
        ground_time_constant=d["ground_time_constant"],
    )
    return fp, quadbound.energetics(fp, losses)


@pytest.fixture(scope="module")
def swept():
    return sweep(
        {"r": "15:25:3", "pitch_rate": "-0.5:0.5:3"},
        evaluator=DEFAULT_EVALUATOR,
        workers=1,
        progress=False,
    )


def test_sweep_matches_find_gait_and_energetics(swept):
    assert (swept["status"].values == 0).all()
    for r, w in ((15.0, -0.5), (20.0, 0.0), (20.0, 0.5), (25.0, 0.0), (25.0, -0.5)):
        fp, en = _reference(r, w)
        assert fp.ok
        point = swept.sel(r=r, pitch_rate=w)
        for name in ANGLES:
            assert float(point[name]) == pytest.approx(getattr(fp, name), abs=1e-10), name
        # the losses come from the same energetics at unknowns equal to ~1e-11: its own
        # integration of the loss stride is smooth in them, so relative 1e-8 is ample
        scale = 2.0 * fp.shape.p / (en.stride_time * fp.targets.froude)
        expected = {
            **{name: getattr(en, name) for name in LOSSES if hasattr(en, name)},
            "mechanical_cost": en.mechanical_loss * scale,
            "ground_cost": en.ground_loss * scale,
        }
        assert set(expected) == set(LOSSES)
        for name, value in expected.items():
            assert float(point[name]) == pytest.approx(value, rel=1e-8), name
        assert float(point["stable"]) == float(fp.stable)
        assert float(point["multipliers_polished"]) == float(fp.multipliers_polished)
        total = float(point["mechanical_cost"] + point["ground_cost"])
        assert total == pytest.approx(float(point["cost_of_locomotion"]), rel=1e-12)


def test_failure_is_nan_with_a_status():
    fixed = {k: v for k, v in DEFAULTS.items() if k != "apex_height"}
    res = evaluate_points(DEFAULT_EVALUATOR, {"apex_height": np.array([0.5, 1.2])}, fixed)
    assert res["status"][0] == _solver.NO_PRONK and res["status"][1] == 0
    for name in OUTPUTS:
        assert math.isnan(res[name][0]) and math.isfinite(res[name][1]), name


def test_chunk_follows_order_and_indexes_like_points():
    fixed = {k: v for k, v in DEFAULTS.items() if k not in ("r", "pitch_rate")}
    points = {"r": np.array([15.0, 15.0, 20.0, 20.0]), "pitch_rate": np.array([0, 0.5, 0.5, 0])}
    # each point's values are its own, whatever the path: against find_gait at that point, along
    # the identity, the reversal and a cycle (the last not its own inverse)
    pairs = zip(points["r"], points["pitch_rate"], strict=True)
    references = [_reference(r, w)[0] for r, w in pairs]
    assert all(fp.ok for fp in references)
    for order in ([0, 1, 2, 3], [3, 2, 1, 0], [1, 2, 3, 0]):
        out = gait_evaluate_chunk(points, fixed, np.array(order))
        assert (out["status"] == 0).all()
        for name in ANGLES:
            expected = [getattr(fp, name) for fp in references]
            np.testing.assert_allclose(out[name], expected, rtol=0, atol=1e-10, err_msg=name)


def test_status_meanings_match_the_solver():
    meanings = evaluator_attribute(gait_evaluate_chunk, "status_meanings")
    assert meanings is GAIT_STATUS_MEANINGS
    for code, message in OUTCOMES.items():
        if code != _solver.CONVERGED:
            assert meanings[code] == f"no gait: {message}"
    assert 0 not in meanings and all(code > 0 for code in meanings)


def test_off_family_flags_jumps_not_crossed_legs():
    from quadbound.study.evaluate import FAMILY_JUMP, _off_family

    ok = _solver.CONVERGED
    u = np.array(
        [
            [0, 0.30, 0.32],
            [0, 0.31, 0.33],
            [0, 0.31 + 2 * FAMILY_JUMP, 0.33],
            [0, 0.9, 0.3],
            [0, -0.8, 1.0],
        ]
    )
    outcome = np.full(5, ok)
    assert _off_family(u, outcome, 0, ok) == 2  # the jump
    assert _off_family(u, outcome, 2, ok) == 4  # a jump (1.7 rad) from 3 to 4
    u[3:] = [[0, 0.9, 0.1], [0, 0.9, -0.05]]  # a front leg crossing, no jump: one family
    assert _off_family(u, outcome, 2, ok) is None
    outcome[2] = ok + 1  # a failed point is never compared
    assert _off_family(u[:4], outcome[:4], 0, ok) is None


def test_the_sweep_keeps_off_crossed_leg_solutions():
    """Fig. 9's stripe: at j = 1.24375, pitch rate 2, a Newton start from the pronk straight at
    the target converged to a crossed-leg solution (back toe behind the hip, another family).
    The cold start continues in pitch rate from the pronk instead and stays on the family, alone
    and in a sweep, where continuation from the neighbours finds the same solution; no solved
    point has a crossed leg."""
    j, w = 1.24375, 2.0
    fp = quadbound.find_gait(quadbound.Shape(20.0, 0.6, j), 1.2, 1.5, w)
    assert fp.ok and not fp.crossed
    fixed = {"r": 20.0, "p": 0.6}
    alone = sweep({"j": [j], "pitch_rate": [w]}, fixed, workers=1, progress=False)
    assert int(alone.status.squeeze()) == 0
    assert abs(float(alone.gamma_back.squeeze()) - fp.gamma_back) < 1e-10
    ds = sweep({"j": [1.225, j, 1.2625], "pitch_rate": "1.6:2:5"}, fixed, workers=1, progress=False)
    solved = ds.status.values == 0
    assert solved.all()
    assert abs(float(ds.gamma_back.sel(j=j, pitch_rate=w)) - fp.gamma_back) < 1e-9
    assert (ds.gamma_back.values > 0).all() and (ds.gamma_front.values > 0).all()


def test_the_sweep_keeps_the_family_through_a_crossed_leg():
    """Along pitch rate the front touchdown angle of the pronk-connected family passes
    continuously through 0 (near 2.351 at the defaults): the sweep keeps every point, equal to
    find_gait's solution, with the sign of gamma_front as the crossed-leg label (issue 14)."""
    rates = np.linspace(2.30, 2.40, 6)
    ds = sweep({"pitch_rate": rates}, {}, workers=1, progress=False)
    assert (ds.status.values == 0).all()
    front = ds.gamma_front.values
    assert front[0] > 0 > front[-1]
    assert np.max(np.abs(np.diff(front))) < 0.05
    for w, g in zip(rates, front, strict=True):
        fp = quadbound.find_gait(quadbound.Shape(20.0, 0.6, 1.0), 1.2, 1.5, w)
        assert fp.ok and abs(fp.gamma_front - g) < 1e-9
        assert fp.crossed == (g < 0)


def test_the_grid_says_where_the_polish_fell_back(swept, monkeypatch):
    """The store holds multipliers_polished beside stable: 1 where the multipliers are at the
    polished point, 0 where the polish failed and they are at the solver's point."""
    assert swept["multipliers_polished"].attrs["long_name"] == "multipliers polished"
    assert (swept["multipliers_polished"].values == 1).all()
    fixed = {k: v for k, v in DEFAULTS.items() if k not in ("r", "pitch_rate")}
    points = {"r": np.array([15.0, 15.0, 20.0, 20.0]), "pitch_rate": np.array([0, 0.5, 0.5, 0])}
    fail_polish(monkeypatch)  # at every other row of the chunk's one stability_rows call
    out = gait_evaluate_chunk(points, fixed, np.array([3, 2, 1, 0]))
    assert (out["status"] == 0).all()
    # the rows are the chunk's path 3, 2, 1, 0: its second and fourth (points 2, 0) fell back
    np.testing.assert_array_equal(out["multipliers_polished"], [0.0, 1.0, 0.0, 1.0])
