"""Figures: each function returns a Figure with the data, the refit and the paper's law."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure

from quadbound.drive import combine, figures, motor_load, shipped_fit_report


@pytest.fixture(scope="module")
def small_pairs():
    p = combine()
    return p.take(np.arange(0, len(p), 50))


def labels(fig):
    return [t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().texts]


@pytest.mark.parametrize(
    ("func", "paper_text"),
    [
        (figures.fig10_stall_torque, "paper C = 33"),
        (figures.fig11_gearhead_speed, "paper C = 75.2"),
        (figures.fig13_body_density, "paper: ρ = 224.2"),
    ],
)
def test_law_figures(tmp_path, func, paper_text):
    fig = func()
    assert isinstance(fig, Figure)
    text = labels(fig)
    assert any(paper_text in t for t in text) and any(t.startswith(("refit", "fit")) for t in text)
    fig.savefig(tmp_path / "f.png")
    assert (tmp_path / "f.png").stat().st_size > 10_000


def test_fig14(tmp_path, small_pairs):
    fig = figures.fig14_gear_mass(small_pairs, shipped_fit_report())
    assert any("124.6" in t for t in labels(fig))
    fig.savefig(tmp_path / "f14.png")


@pytest.mark.parametrize("func", [figures.fig15_mass_ratio, figures.fig16_payload])
def test_design_maps(tmp_path, func, small_pairs):
    fig = func(0.05, 3.0, pairs=small_pairs, n=30, limits="catalogue", factors="refit")
    assert len(fig.axes) == 3  # continuous, discrete, colorbar
    fig.savefig(tmp_path / "map.png")
    with pytest.raises(TypeError, match="unknown keyword"):
        func(0.05, 3.0, colour="red")


def test_plot_motor_load_accepts_points_in_several_forms(tmp_path):
    fr = np.linspace(0.6, 2.4, 5)
    load = motor_load(0.02 * fr, 1.5 * fr, 10.0, 50.0, 43.0, 0.97)
    for points in (load, (load.speed_term, load.torque_term),
                   np.column_stack([load.speed_term, load.torque_term])):  # fmt: skip
        fig = figures.plot_motor_load(points, fr)
        ax = fig.axes[0]
        xy = ax.collections[-1].get_offsets()
        np.testing.assert_allclose(xy[:, 0], load.torque_term)  # x: torque term
        np.testing.assert_allclose(xy[:, 1], load.speed_term)  # y: speed term
    assert len(fig.axes) == 2  # with a Froude colorbar
    fig.savefig(tmp_path / "load.png")


def test_the_pairs_map_draws_each_point_once_the_marker_on_top():
    """Figs. 15/16's catalogue scatter: of the pairs sharing a point (motor size, reduction) the
    last one, whose marker is the one seen; the points in their order."""
    from types import SimpleNamespace

    from quadbound.drive.figures import _on_top

    pairs = SimpleNamespace(
        motor_size_m=np.array([1.0, 2.0, 1.0, 3.0, 2.0, 1.0]),
        reduction=np.array([5.0, 5.0, 5.0, 5.0, 5.0, 7.0]),
    )
    rows = np.array([True, True, True, True, True, True])
    assert _on_top(pairs, rows).tolist() == [2, 3, 4, 5]
    rows[2] = False  # a pair not in this scatter is not drawn
    assert _on_top(pairs, rows).tolist() == [0, 3, 4, 5]
