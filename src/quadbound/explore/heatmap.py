"""A clickable Bokeh heatmap of one variable over two grid dimensions, with starred optima.

Shared by the map view (a sweep store) and the design view (the P.I. landscape). Cells are
rectangles (failed or missing points grey), so a click selects one cell; ``on_pick`` receives
that cell's (x, y) grid values.
"""

from __future__ import annotations

import numpy as np
from bokeh.models import (
    ColorBar,
    ColumnDataSource,
    HoverTool,
    LinearColorMapper,
    Range1d,
    TapTool,
)
from bokeh.palettes import Viridis256
from bokeh.plotting import figure

from quadbound.study.plot import _edges

MISSING = "#d0d0d0"
CELL_COLUMNS = ("x", "y", "width", "height", "value", "text", "ok")


def cell_columns(data: np.ndarray, xv: np.ndarray, yv: np.ndarray) -> dict:
    """Rectangle columns of a (len(yv), len(xv)) array: centres, sizes, value, finite flag."""
    xe, ye = _edges(xv), _edges(yv)
    grid_x, grid_y = np.meshgrid(np.arange(len(xv)), np.arange(len(yv)))
    gx, gy = grid_x.ravel(), grid_y.ravel()
    value = np.asarray(data, float).ravel()
    ok = np.isfinite(value)
    return {
        "x": xv[gx],
        "y": yv[gy],
        "width": xe[gx + 1] - xe[gx],
        "height": ye[gy + 1] - ye[gy],
        "value": np.where(ok, value, np.nan),
        "text": [
            f"{v:.4g}" if o else "no gait / not computed" for v, o in zip(value, ok, strict=True)
        ],
        "ok": ok.astype(int),
    }


class Heatmap:
    """One heatmap figure; ``show`` redraws it, ``on_pick(x, y)`` runs on a click."""

    def __init__(
        self,
        name: str,
        on_pick=None,
        *,
        height: int = 430,
        best="global optimum",
        rows="row optimum",
    ):
        self.cells = ColumnDataSource(data={k: [] for k in CELL_COLUMNS}, name=f"{name}-cells")
        self.missing = ColumnDataSource(data={k: [] for k in ("x", "y", "width", "height")})
        self.row_stars = ColumnDataSource(data={"x": [], "y": []})
        self.best = ColumnDataSource(data={"x": [], "y": []})
        self.mapper = LinearColorMapper(palette=Viridis256, nan_color=MISSING)
        self._on_pick = on_pick
        f = figure(
            height=height,
            sizing_mode="stretch_width",
            tools="",
            toolbar_location=None,
            name=name,
            x_range=Range1d(0, 1),
            y_range=Range1d(0, 1),
        )
        f.rect(
            "x",
            "y",
            "width",
            "height",
            source=self.missing,
            fill_color=MISSING,
            line_color=None,
            hatch_pattern="/",
            hatch_color="#999999",
        )
        rects = f.rect(
            "x",
            "y",
            "width",
            "height",
            source=self.cells,
            line_color=None,
            fill_color={"field": "value", "transform": self.mapper},
            selection_line_color="red",
            selection_line_width=3,
            nonselection_fill_alpha=1.0,
        )
        if rows:
            f.scatter(
                "x",
                "y",
                source=self.row_stars,
                marker="star",
                size=13,
                fill_color="white",
                line_color="black",
                legend_label=rows,
            )
        f.scatter(
            "x",
            "y",
            source=self.best,
            marker="star",
            size=24,
            fill_color=None,
            line_color="black",
            line_width=2,
            legend_label=best,
        )
        f.add_tools(
            TapTool(renderers=[rects]),
            HoverTool(
                renderers=[rects],
                tooltips=[("x", "@x{0.[000]}"), ("y", "@y{0.[000]}"), ("value", "@text")],
            ),
        )
        f.add_layout(ColorBar(color_mapper=self.mapper, width=12), "right")
        legend = f.legend[0]
        legend.orientation, legend.label_text_font_size = "horizontal", "8pt"
        f.add_layout(legend, "below")
        self.figure = f
        self.cells.selected.on_change("indices", self._picked)

    def show(self, data, xv, yv, *, labels=("", ""), title="", row_stars=None, best=None):
        """Draw ``data`` (len(yv), len(xv)); stars at ``row_stars`` [(x, y)] and ``best``."""
        xv, yv = np.asarray(xv, float), np.asarray(yv, float)
        cols = cell_columns(data, xv, yv)
        self.cells.selected.indices = []
        self.cells.data = cols
        bad = cols["ok"] == 0
        self.missing.data = {k: cols[k][bad] for k in ("x", "y", "width", "height")}
        finite = cols["value"][~bad]
        if finite.size:
            low, high = float(finite.min()), float(finite.max())
            self.mapper.low, self.mapper.high = low, high if high > low else low + 1e-12
        stars = row_stars or []
        self.row_stars.data = {"x": [s[0] for s in stars], "y": [s[1] for s in stars]}
        self.best.data = {"x": [best[0]] if best else [], "y": [best[1]] if best else []}
        f = self.figure
        xe, ye = _edges(xv), _edges(yv)
        f.x_range.start, f.x_range.end = float(xe[0]), float(xe[-1])
        f.y_range.start, f.y_range.end = float(ye[0]), float(ye[-1])
        f.xaxis.axis_label, f.yaxis.axis_label = labels
        f.title.text = title

    def _picked(self, attr, old, new) -> None:
        if not new or self._on_pick is None:
            return
        i = new[0]
        self._on_pick(float(self.cells.data["x"][i]), float(self.cells.data["y"][i]))
