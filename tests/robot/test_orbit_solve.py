"""The machine gait's solver parts that need no stride: the prediction along a row of robots
(robot/gait.extrapolated) and Newton-Picard's rule for a fresh Jacobian (robot/orbit._refresh)."""

import math

import numpy as np
import pytest

from quadbound.robot import _layout as lay
from quadbound.robot import gait as G
from quadbound.robot import orbit as O


def _orbit(scale: float) -> G.MachineGait:
    """A made-up orbit whose unknowns and inputs are ``scale`` times a fixed pattern, its mode
    flags a pattern of their own."""
    state = scale * np.linspace(1.0, 2.0, lay.N_S)
    state[lay.S_MODE :] = np.arange(lay.N_MODE) % 2
    inputs = scale * np.linspace(0.5, 1.0, lay.N_I)
    empty = np.zeros((0, 0))
    return G.MachineGait("ok", 0.03, state, inputs, None, 0.0, empty, empty, (), 0, np.eye(4))


def test_the_prediction_extrapolates_the_unknowns_and_keeps_the_rest():
    """Orbits at 1 and 2 (a line of robots): the prediction at 3.5 is the line's value there in
    FREE and INPUTS, the last orbit's elsewhere (its mode flags, the torso's targets, its
    Jacobian); through three orbits on a parabola, the parabola's (two: not)."""
    a, b = _orbit(1.0), _orbit(2.0)
    guess = G.extrapolated([(1.0, a), (2.0, b)], 3.5)
    line = _orbit(3.5)
    np.testing.assert_allclose(guess.state[O.FREE], line.state[O.FREE], rtol=1e-14)
    np.testing.assert_allclose(guess.inputs[O.INPUTS], line.inputs[O.INPUTS], rtol=1e-14)
    rest = np.setdiff1d(np.arange(lay.N_S), O.FREE)
    np.testing.assert_array_equal(guess.state[rest], b.state[rest])
    assert guess.jacobian is b.jacobian and guess.state is not b.state
    parabola = [(x, _orbit(x * x)) for x in (1.0, 2.0, 4.0)]
    at = _orbit(25.0)
    guess = G.extrapolated(parabola, 5.0)
    np.testing.assert_allclose(guess.state[O.FREE], at.state[O.FREE], rtol=1e-13)
    np.testing.assert_allclose(guess.inputs[O.INPUTS], at.inputs[O.INPUTS], rtol=1e-13)
    assert not np.allclose(G.extrapolated(parabola[1:], 5.0).state[O.FREE], at.state[O.FREE])


@pytest.mark.parametrize(
    ("before", "after", "goal", "fresh"),
    [
        (1e-2, 1e-4, 1e-8, False),  # a rate of 0.01: better than a fresh Jacobian's
        (1e-2, 5e-3, 1e-8, True),  # 0.5: ~11 steps to go against 4 strides and 3 steps
        (1e-2, 2e-3, 1e-3, False),  # one step more reaches the goal at 0.2
        (1e-4, 1e-9, 1e-8, False),  # the goal reached
        (1e-3, 2e-3, 1e-8, True),  # the residual grew
    ],
)
def test_a_fresh_jacobian_where_it_saves_strides(before, after, goal, fresh):
    assert O._refresh(before, after, goal) is fresh


def test_the_refresh_rule_is_the_stride_count():
    """_refresh compares the strides to the goal at the step's rate with a fresh Jacobian's
    PICARD_UNKNOWNS strides and steps at FRESH_RATE: at the break-even rate both are equal."""
    decades = math.log(1e-3 / 1e-9)
    fresh = O.PICARD_UNKNOWNS + decades / -math.log(O.FRESH_RATE)
    even = math.exp(-decades / fresh)  # the rate whose steps to the goal are ``fresh``
    assert O._refresh(1e-3 / even * 0.999, 1e-3, 1e-9)
    assert not O._refresh(1e-3 / even * 1.001, 1e-3, 1e-9)
