"""Heatmaps, optima and the figure definitions."""

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
import xarray as xr

from quadbound.errors import ParameterError
from quadbound.study import PARAMETERS, sweep
from quadbound.study.figures import FIGURES, figure
from quadbound.study.plot import COST_VARIABLES, optima, plot_locus, plot_study


def _synthetic():
    """cost = (x - y)^2 + y / 10 on a grid, failed where x + y > 6.5."""
    x = np.arange(5.0)
    y = np.arange(4.0)
    xx, yy = np.meshgrid(x, y)
    cost = (xx - yy) ** 2 + yy / 10
    status = np.where(xx + yy > 6.5, 3, 0).astype(np.int32)
    cost = np.where(status == 0, cost, np.nan)
    return xr.Dataset(
        {"cost_of_locomotion": (("j", "r"), cost), "status": (("j", "r"), status)},
        coords={"j": y, "r": x},
    )


def test_optima_per_row_and_global():
    ds = _synthetic()
    opt = optima(ds, "cost_of_locomotion", x="r", y="j")
    np.testing.assert_array_equal(opt.y_values, [0, 1, 2, 3])
    np.testing.assert_array_equal(opt.x_opt, [0, 1, 2, 3])
    np.testing.assert_allclose(opt.value, [0, 0.1, 0.2, 0.3])
    assert (opt.global_x, opt.global_y, opt.global_value) == (0.0, 0.0, 0.0)
    # defaults: x is the last dimension, y the first
    assert optima(ds).x == "r" and optima(ds).y == "j"
    # swapped axes: the optimum over j for each r
    swapped = optima(ds, "cost_of_locomotion", x="j", y="r")
    np.testing.assert_array_equal(swapped.x_opt, [0, 1, 2, 3, 2])  # (4, 3) failed
    out = opt.to_xarray()
    assert list(out["r_opt"].values) == [0, 1, 2, 3]


def test_optima_ignore_failed_points_even_if_they_have_values():
    ds = _synthetic()
    ds["cost_of_locomotion"][0, 4] = -100.0  # a value at a point that did not succeed
    ds["status"][0, 4] = 5
    opt = optima(ds, "cost_of_locomotion", "r", "j")
    assert opt.global_value == 0.0
    all_failed = ds.assign(status=ds["status"] * 0 + 1)
    opt = optima(all_failed, "cost_of_locomotion", "r", "j")
    assert np.isnan(opt.x_opt).all() and np.isnan(opt.global_value)


def test_optima_checks_names():
    ds = _synthetic()
    with pytest.raises(ParameterError, match="not in the dataset"):
        optima(ds, "nothing")
    with pytest.raises(ParameterError, match="not a dimension"):
        optima(ds, "cost_of_locomotion", x="p")
    with pytest.raises(ParameterError, match="must differ"):
        optima(ds, "cost_of_locomotion", x="r", y="r")


def test_plot_study_panels_stars_and_hatching(toy):
    ds = sweep(
        {"r": "10:30:11", "pitch_rate": "-2:2:9"},
        {"p": 0.5},
        evaluator=toy,
        workers=1,
        progress=False,
    )
    fig = plot_study(ds, x="pitch_rate", y="r")
    panels = [a for a in fig.axes if a.get_label() != "<colorbar>"]
    assert len(panels) == 3 and len(fig.axes) == 6  # three panels, three colorbars
    assert [a.get_title() for a in panels] == [
        "mechanical cost of locomotion",
        "ground cost of locomotion",
        "overall cost of locomotion",
    ]
    for ax, var in zip(panels, COST_VARIABLES, strict=True):
        opt = optima(ds, var, "pitch_rate", "r")
        white, hollow = ax.lines[0], ax.lines[1]
        assert white.get_markerfacecolor() == "white"
        np.testing.assert_allclose(white.get_xdata(), opt.x_opt[np.isfinite(opt.x_opt)])
        assert hollow.get_markerfacecolor() == "none"
        assert (hollow.get_xdata()[0], hollow.get_ydata()[0]) == (opt.global_x, opt.global_y)
        assert any(p.get_hatch() == "///" for p in ax.patches)  # failed points show through
    title = fig._suptitle.get_text()
    assert "$p$ = 0.5" in title and "toy evaluator" in title
    # the toy's optimal pitch rate is zero for every r (the paper's Finding 2)
    assert (optima(ds, "cost_of_locomotion", "pitch_rate", "r").x_opt == 0).all()


def test_plot_study_one_dimensional_and_errors(toy):
    ds = sweep({"froude": "0.6:2.4:10"}, evaluator=toy, workers=1, progress=False)
    fig = plot_study(ds, ("cost_of_locomotion",))
    assert len(fig.axes) == 1
    three = sweep(
        {"r": [10, 20], "p": [0.5, 0.6], "j": [1.0, 1.2]}, evaluator=toy, workers=1, progress=False
    )
    with pytest.raises(ParameterError, match="select j first"):
        plot_study(three, x="p", y="r")
    plot_study(three.sel(j=1.0), x="p", y="r")


def test_figure_definitions_are_inside_the_paper_ranges():
    assert sorted(FIGURES) == [3, 4, 5, 6, 7, 8, 9]
    pairs = {n: {f.x.name, f.y.name} for n, f in FIGURES.items()}
    assert pairs == {
        3: {"r", "pitch_rate"},
        4: {"r", "ground_stiffness"},
        5: {"r", "ground_stiffness"},
        6: {"r", "froude"},
        7: {"p", "pitch_rate"},
        8: {"r", "p"},
        9: {"j", "pitch_rate"},
    }
    assert FIGURES[5].lines.name == "leg_damping" and len(FIGURES[5].lines.values) >= 3
    for f in FIGURES.values():
        grid = f.grid()
        assert not set(grid) & set(f.fixed)
        for name, values in {**grid, **{k: [v] for k, v in f.fixed.items()}}.items():
            studied = PARAMETERS[name].studied
            if studied:
                assert studied[0] <= min(values) and max(values) <= studied[1], (f.name, name)
        if f.number in (4, 5, 6, 8):
            assert f.fixed["pitch_rate"] == 0.0  # pronk
    assert figure("fig3") is FIGURES[3] and figure(9) is FIGURES[9]
    with pytest.raises(ParameterError, match="no study figure"):
        figure("fig10")


def test_fig5_locus(toy):
    f = FIGURES[5]
    ds = sweep(f.grid(count=9), f.fixed, evaluator=toy, workers=1, progress=False)
    fig = f.plot(ds)
    ax = fig.axes[0]
    assert len(ax.lines) == len(f.lines.values)
    # the toy's optimal r (for the lowest ground stiffness) grows with b*, as in the paper
    first_r = [line.get_xdata()[0] for line in ax.lines]
    assert first_r == sorted(first_r)
    with pytest.raises(ParameterError, match="not a dimension"):
        plot_locus(ds.sel(leg_damping=0.1))
