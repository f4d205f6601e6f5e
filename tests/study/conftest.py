"""Shared fixtures of the study tests: the toy evaluator and small grids."""

import functools

import pytest

from quadbound.study import TOY_EVALUATOR, toy_evaluate_chunk


@pytest.fixture
def toy():
    return TOY_EVALUATOR


def slow_toy(sleep: float):
    """The toy evaluator spending ``sleep`` seconds per point."""
    return functools.partial(toy_evaluate_chunk, sleep=sleep)


@pytest.fixture
def grid2():
    """A small 2-d grid crossing the toy's failure region (|pitch_rate| large)."""
    return {"r": "10:30:9", "pitch_rate": "-2:2:7"}
