"""Figures and animations of a trajectory, and the per-stride summary behind the CLI."""

from __future__ import annotations

import math

import numpy as np
import pytest
from matplotlib.figure import Figure
from PIL import Image

import quadbound as qb
from quadbound.report import (
    animate_trajectory,
    plot_trajectory,
    stance_intervals,
    stride_table,
    trajectory_summary,
)

SHAPE = qb.Shape(20.0, 0.6, 1.0)
PRONK = math.radians(19.0)


@pytest.fixture(scope="module")
def pronk():
    return qb.simulate(SHAPE, 1.2, 0.0, 1.5, 0.0, PRONK, PRONK, strides=2, dt=0.01)


@pytest.fixture(scope="module")
def bound():
    """A bound: back stance, double stance, front stance; the second stride fails."""
    return qb.simulate(SHAPE, 1.2, 0.05, 1.5, 0.3, 0.35, 0.15, strides=2, dt=0.01)


def test_plot_axes_and_units(pronk):
    fig = plot_trajectory(pronk)
    assert isinstance(fig, Figure)
    axes = fig.axes
    assert len(axes) == 3
    assert "l_0" in axes[0].get_ylabel() and axes[1].get_ylabel() == "pitch (deg)"
    assert "m g" in axes[2].get_ylabel()
    robot = SHAPE.robot(10.0, 0.4)
    fig = plot_trajectory(pronk, robot)
    assert fig.axes[2].get_xlabel() == "time (s)" and "(N)" in fig.axes[2].get_ylabel()
    height = fig.axes[0].lines[0].get_ydata()
    assert height[0] == pytest.approx(1.2 * 0.4)
    force = fig.axes[2].lines[0].get_ydata()
    assert force.max() == pytest.approx(pronk.leg_force[:, 0].max() * robot.force_scale)
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    for label in ("back stance", "front stance", "double stance", "back leg", "front leg"):
        assert label in labels


def test_plot_writes_a_png(tmp_path, bound):
    path = tmp_path / "bound.png"
    plot_trajectory(bound).savefig(path)
    assert path.stat().st_size > 10_000


def test_stance_intervals_follow_the_events(pronk, bound):
    td, lo = pronk.touchdown_time, pronk.liftoff_time
    assert stance_intervals(pronk) == [pytest.approx((td[i, 0], lo[i, 0], 3)) for i in range(2)]
    (tdb, tdf), (lob, lof) = bound.touchdown_time[0], bound.liftoff_time[0]
    assert tdb < tdf < lob < lof  # back leads: back, double, front stance
    assert stance_intervals(bound) == [
        pytest.approx((tdb, tdf, 1)),
        pytest.approx((tdf, lob, 3)),
        pytest.approx((lob, lof, 2)),
    ]


def test_stance_legs_end_on_the_ground_at_the_toe(bound):
    """What the animation draws: hip + leg_length (sin, -cos)(leg_angle) is the toe, on y = 0."""
    x, y, theta = bound.state[:, 0], bound.state[:, 1], bound.state[:, 2]
    side = np.array([-1.0, 1.0])
    hip_x = x[:, None] + side * SHAPE.p * np.cos(theta)[:, None]
    hip_y = y[:, None] + side * SHAPE.p * np.sin(theta)[:, None]
    toe_x = hip_x + bound.leg_length * np.sin(bound.leg_angle)
    toe_y = hip_y - bound.leg_length * np.cos(bound.leg_angle)
    stance = np.isfinite(bound.toe)
    assert stance[:, 0].any() and stance[:, 1].any()
    np.testing.assert_allclose(toe_x[stance], bound.toe[stance], atol=1e-9)
    np.testing.assert_allclose(toe_y[stance], 0.0, atol=1e-9)
    assert (toe_y[~stance] >= -1e-9).all()  # swing legs stay above ground


def test_animation_writes_a_small_gif(tmp_path, bound):
    path = animate_trajectory(bound, tmp_path / "sub" / "bound.gif", min_frames=10, max_frames=20)
    with Image.open(path) as im:
        assert im.format == "GIF" and 10 <= im.n_frames <= 20
        assert im.size == (512, 288)
    assert 0 < path.stat().st_size < 2_000_000


def test_animation_si_is_slowed_to_min_frames(tmp_path, pronk):
    robot = SHAPE.robot(10.0, 0.4)  # a stride lasts 0.38 s: real time would give ~23 frames
    path = animate_trajectory(pronk, tmp_path / "si.gif", robot, min_frames=30, max_frames=40)
    with Image.open(path) as im:
        assert im.n_frames == 30


def test_animation_refuses_an_empty_run(tmp_path):
    empty = qb.simulate(SHAPE, 0.9, 0.0, 1.5, 0.0, PRONK, PRONK)  # apex below touchdown
    assert len(empty.time) == 0
    with pytest.raises(ValueError, match="nothing to animate"):
        animate_trajectory(empty, tmp_path / "x.gif")


def test_stride_table_matches_the_stride_map(pronk):
    table = stride_table(pronk)
    first = qb.stride_map(SHAPE, 1.2, 0.0, 1.5, 0.0, PRONK, PRONK)
    second = qb.stride_map(SHAPE, *first.apex, PRONK, PRONK)
    np.testing.assert_allclose(table["apex"], [first.apex, second.apex], atol=1e-9)
    np.testing.assert_allclose(table["stride_time"], [first.stride_time, second.stride_time])
    np.testing.assert_allclose(table["distance"], [first.distance, second.distance])
    np.testing.assert_allclose(table["touchdown_time"][1], second.touchdown_time)
    np.testing.assert_allclose(table["liftoff_time"][0], first.liftoff_time)


def test_summary_of_a_failed_run(bound):
    summary = trajectory_summary(bound)
    assert summary["status"] == bound.status.label != "ok"
    assert summary["strides_completed"] == 1 == len(summary["apex"]["y"])
    assert summary["start"] == pytest.approx(
        {"y": 1.2, "theta": 0.05, "xdot": 1.5, "thetadot": 0.3}
    )
