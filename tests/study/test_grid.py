"""Grid parsing and checking, chunking and the snake order."""

import math

import numpy as np
import pytest

from quadbound.errors import ParameterError
from quadbound.study import make_grid, parse_grid, parse_values, snake_order, sweep
from quadbound.study.grid import (
    MAX_CHUNK_POINTS,
    MIN_CHUNK_POINTS,
    choose_chunk_shape,
    chunks,
    parse_fixed,
    resolve_fixed,
)
from quadbound.study.parameters import DEFAULTS, PARAMETERS

CALLS = []


def recording_evaluator(points, fixed, order):
    """Records that it was called: bad grids must be refused before any call."""
    CALLS.append(len(order))
    raise AssertionError("the evaluator must not be called for a bad grid")


EVALUATOR = f"{__name__}:recording_evaluator"


def test_range_spec_includes_both_ends():
    v = parse_values("r", "10:30:41")
    assert len(v) == 41 and v[0] == 10 and v[-1] == 30
    np.testing.assert_allclose(np.diff(v), 0.5, rtol=1e-12)
    np.testing.assert_array_equal(parse_values("r", "10,15,20"), [10, 15, 20])
    np.testing.assert_array_equal(parse_values("r", "20:20:1"), [20])
    np.testing.assert_array_equal(parse_values("pitch_rate", "-2:2:3"), [-2, 0, 2])


def test_parse_grid_keeps_order():
    g = parse_grid(["pitch_rate=-2:2:5", "r=10,20"])
    assert list(g) == ["pitch_rate", "r"]


@pytest.mark.parametrize(
    ("grid", "fixed", "message"),
    [
        ({}, None, "grid is empty"),
        ({"r": []}, None, "grid r is empty"),
        ({"r": ""}, None, "grid r is empty"),
        ({"r": [10, float("nan"), 20]}, None, "not finite"),
        ({"r": "10,nan,20"}, None, "not finite"),
        ({"rr": [10, 20]}, None, "did you mean 'r'"),
        ({"pich_rate": [0, 1]}, None, "did you mean 'pitch_rate'"),
        ({"r": [10, 20], "p": [0.5, 0.6]}, {"p": 0.5}, "p is both varied and fixed"),
        ({"r": [20, 10]}, None, "decrease"),
        ({"r": [10, 20, 20]}, None, "duplicate"),
        ({"r": "30:10:5"}, None, "stop must be larger"),
        ({"r": "10:10:3"}, None, "stop must be larger"),
        ({"r": "10:30:0"}, None, "count must be >= 1"),
        ({"r": "10:30:-2"}, None, "count must be >= 1"),
        ({"r": "10:30:1"}, None, "one value needs start == stop"),
        ({"r": "10:30:2.5"}, None, "not an integer"),
        ({"r": "10:30"}, None, "start:stop:count"),
        ({"r": "10,,20"}, None, "empty item"),
        ({"r": [-5, 10]}, None, "must be > 0"),
        ({"r": [10, 20]}, {"leg_damping": -1}, "fixed leg_damping"),
        ({"r": [10, 20]}, {"pich": 1}, "unknown fixed parameter 'pich'"),
        ({"r": [[10, 20]]}, None, "must be 1-d"),
        ([10, 20], None, "must map parameter names"),
    ],
)
def test_bad_grid_refused_before_work(tmp_path, grid, fixed, message):
    CALLS.clear()
    store = tmp_path / "s.zarr"
    with pytest.raises(ParameterError, match=message):
        sweep(grid, fixed, evaluator=EVALUATOR, store=store, workers=1, progress=False)
    assert CALLS == []
    assert not store.exists()


def test_cli_fixed_parsing():
    assert parse_fixed(["p=0.5", "froude = 2"]) == {"p": 0.5, "froude": 2.0}
    with pytest.raises(ParameterError, match="given twice"):
        parse_fixed(["p=0.5", "p=0.6"])
    with pytest.raises(ParameterError, match="NAME=VALUE"):
        parse_fixed(["p0.5"])
    with pytest.raises(ParameterError, match="not a number"):
        parse_fixed(["p=abc"])
    with pytest.raises(ParameterError, match="given twice"):
        parse_grid(["r=1:2:3", "r=1,2"])


def test_resolve_fixed_fills_defaults():
    g = make_grid({"r": [10, 20]})
    fixed = resolve_fixed(g, {"p": 0.5})
    assert "r" not in fixed and fixed["p"] == 0.5
    assert set(fixed) == set(DEFAULTS) - {"r"}
    assert all(fixed[n] == DEFAULTS[n] for n in fixed if n != "p")


def test_parameter_table_is_consistent():
    names = [
        "r",
        "p",
        "j",
        "apex_height",
        "froude",
        "pitch_rate",
        "leg_damping",
        "coulomb",
        "ground_stiffness",
        "ground_time_constant",
    ]
    assert list(PARAMETERS) == names
    expected = dict(
        r=20,
        p=0.6,
        j=1.0,
        apex_height=1.2,
        froude=1.5,
        pitch_rate=0.0,
        leg_damping=0.1,
        coulomb=0.0,
        ground_stiffness=100.0,
        ground_time_constant=0.01,
    )
    assert expected == DEFAULTS
    for p in PARAMETERS.values():
        assert p.check(p.default) == p.default
        assert p.units and p.long_name and p.description


@pytest.mark.parametrize("shape", [(1,), (7,), (3, 4), (4, 1), (2, 3, 4), (1, 1, 5)])
def test_snake_order_visits_every_point_through_neighbours(shape):
    order = snake_order(shape)
    assert sorted(order) == list(range(math.prod(shape)))
    idx = np.array(np.unravel_index(order, shape)).T
    steps = np.abs(np.diff(idx, axis=0)).sum(axis=1)
    assert (steps == 1).all()


def test_chunk_shape_rule():
    # small grids: one chunk (never below MIN_CHUNK_POINTS)
    assert choose_chunk_shape((10, 10), 8) == (10, 10)
    # large grids: at most MAX_CHUNK_POINTS, more than half of it
    c = choose_chunk_shape((300, 300), 2)
    assert MAX_CHUNK_POINTS / 2 < math.prod(c) <= MAX_CHUNK_POINTS
    # many workers on a mid-size grid: CHUNKS_PER_WORKER per worker, bounded below
    c = choose_chunk_shape((100, 100), 64)
    assert MIN_CHUNK_POINTS / 2 < math.prod(c) <= MIN_CHUNK_POINTS
    assert choose_chunk_shape((10, 10), 1, 30) == (5, 5)
    assert choose_chunk_shape((10, 10), 1, (3, 20)) == (3, 10)
    with pytest.raises(ParameterError):
        choose_chunk_shape((10, 10), 1, 0)
    with pytest.raises(ParameterError):
        choose_chunk_shape((10, 10), 1, (3,))


def test_chunks_tile_the_grid():
    shape = (7, 5)
    seen = np.zeros(shape, int)
    for c in chunks(shape, (3, 2)):
        seen[c.slices] += 1
    assert (seen == 1).all()
