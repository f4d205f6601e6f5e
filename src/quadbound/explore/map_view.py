"""The map view: a sweep store's heatmaps (any variable, any two of its dimensions), optima
starred as in ``quadbound plot``; a click on a cell loads that gait into the gait view."""

from __future__ import annotations

import math

import numpy as np
import panel as pn

from quadbound.errors import ParameterError
from quadbound.study import open_sweep, optima
from quadbound.study.parameters import OUTPUTS, PARAMETERS
from quadbound.study.plot import _valid

from .heatmap import Heatmap
from .solve import NAMES

UNKNOWNS = ("theta_apex", "gamma_back", "gamma_front")


def _title(var: str) -> str:
    o = OUTPUTS.get(var)
    return f"{o.long_name} ({var})" if o else var


def cell_inputs(ds, point: dict) -> tuple[dict, tuple | None]:
    """The gait inputs at a grid point (its coordinates over the store's fixed parameters) and
    the stored solution there as a Newton guess (None when the point has none)."""
    values = {n: float(ds.attrs[n]) for n in NAMES if n in ds.attrs}
    values.update({k: float(v) for k, v in point.items() if k in NAMES})
    cell = ds.sel(point, method="nearest")
    guess = None
    if all(u in cell for u in UNKNOWNS):
        g = tuple(float(cell[u]) for u in UNKNOWNS)
        guess = g if all(math.isfinite(v) for v in g) else None
    return values, guess


def map_dims(ds, store) -> list[str]:
    """The store's grid dimensions; ParameterError when it has fewer than a map needs."""
    dims = list(ds["status"].dims if "status" in ds else ds.dims)
    if len(dims) < 2:
        raise ParameterError(f"the store {store} has {len(dims)} dimension(s): a map needs two")
    return dims


class MapView:
    """The map view of one session; ``on_load(values, guess)`` shows a gait."""

    def __init__(self, store, on_load):
        self.ds = open_sweep(store)
        self.store, self._on_load = str(store), on_load
        dims = map_dims(self.ds, store)
        names = [v for v in self.ds.data_vars if v != "status" and self.ds[v].dtype.kind in "fiu"]
        default = "cost_of_locomotion" if "cost_of_locomotion" in names else names[0]
        self.variable = pn.widgets.Select(
            name="variable",
            options=names,
            value=default,
            css_classes=["qb-map-variable"],
            width=240,
        )
        self.x = pn.widgets.Select(name="x", options=dims, value=dims[-1], width=240)
        self.y = pn.widgets.Select(name="y", options=dims, value=dims[0], width=240)
        self.others = {
            d: pn.widgets.Select(name=d, options=[float(v) for v in self.ds[d].values])
            for d in dims
        }
        self.heatmap = Heatmap("qb-map", self._picked)
        self.note = pn.pane.Markdown("", css_classes=["qb-map-note"])
        for w in (self.variable, self.x, self.y, *self.others.values()):
            w.param.watch(lambda _: self.redraw(), "value")
        self.redraw()

    def _selection(self) -> dict:
        axes = (self.x.value, self.y.value)
        return {d: w.value for d, w in self.others.items() if d not in axes}

    def redraw(self) -> None:
        x, y, var = self.x.value, self.y.value, self.variable.value
        for d, w in self.others.items():
            w.visible = d not in (x, y)
        if x == y:
            self.note.object = f"**x and y must differ** (both are {x})"
            return
        sub = self.ds.sel(self._selection()) if self._selection() else self.ds
        data = _valid(sub, var).transpose(y, x).values
        opt = optima(sub, var, x, y)
        stars = [(a, b) for a, b in zip(opt.x_opt, opt.y_values, strict=True) if np.isfinite(a)]
        best = (opt.global_x, opt.global_y) if np.isfinite(opt.global_value) else None
        labels = tuple(
            PARAMETERS[d].long_name + f" ({d})" if d in PARAMETERS else d for d in (x, y)
        )
        self.heatmap.show(
            data,
            sub[x].values,
            sub[y].values,
            labels=labels,
            title=_title(var),
            row_stars=stars,
            best=best,
        )
        failed = int((~np.isfinite(data)).sum())
        self.note.object = (
            f"store `{self.store}`: white stars the minimum over {x} for each {y}, the hollow "
            f"star the global minimum ({opt.global_value:.4g}); {failed} of {data.size} cells "
            "without a value (grey). Click a cell to open its gait."
        )

    def _picked(self, xv: float, yv: float) -> None:
        point = {**self._selection(), self.x.value: xv, self.y.value: yv}
        values, guess = cell_inputs(self.ds, point)
        self._on_load(values, guess)

    def layout(self):
        controls = pn.Column(self.variable, self.x, self.y, *self.others.values(), width=260)
        return pn.Row(
            controls,
            pn.Column(self.note, self.heatmap.figure, sizing_mode="stretch_width"),
            sizing_mode="stretch_width",
        )
