"""The design view: the P.I. landscape and the Pareto front of a design folder, re-ranked live as
the weights and the cost measure move (from its stored evaluations, ``evaluations.zarr``), and
the chosen drive against its limits (design.json)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import panel as pn
from bokeh.models import ColumnDataSource, Range1d, Span
from bokeh.plotting import figure

from quadbound.design.checks import COSTS
from quadbound.design.evaluations import read_evaluations
from quadbound.design.index import pareto_mask, performance_index
from quadbound.errors import ParameterError
from quadbound.gait.fixedpoint import TARGET_PARAMETERS

from .heatmap import Heatmap
from .solve import LOSSES

COST_LABELS = {"specific_resistance": "specific resistance E/(m g x)", "paper": "e*, eq. (40)"}
LIMITS = (  # design.json: (use, demand, limit, unit, label)
    ("rms_torque_use", "hip_torque_rms", "hip_torque_limit", "N m", "RMS hip torque"),
    ("peak_torque_use", "hip_torque_peak", "hip_torque_peak_limit", "N m", "peak hip torque"),
    ("speed_use", "hip_speed", "hip_speed_peak_limit", "rad/s", "peak hip speed"),
    ("rms_speed_use", "hip_speed_rms", "hip_speed_limit", "rad/s", "RMS hip speed"),
)


def rank(ev, cost: str, w_e: float):
    """P.I. of every shape (eq. 56) for the weights (w_e, 1 - w_e) and the cost measure."""
    payload = ev["payload"].values
    values = ev[COSTS[cost]].values
    return performance_index(
        np.where(np.isfinite(payload), values, np.nan), payload, (w_e, 1.0 - w_e)
    )


class DesignView:
    """The design view of one session; ``on_load(values, guess, leg_length, mass)`` opens a
    shape's gait."""

    def __init__(self, folder, on_load):
        folder = Path(folder)
        if not (folder / "design.json").is_file():
            raise ParameterError(f"--design {folder} holds no design.json (run quadbound design)")
        self.sheet = json.loads((folder / "design.json").read_text())
        self.ev = read_evaluations(folder)
        self.folder, self._on_load = folder, on_load
        inputs = self.ev.attrs["design_inputs"]
        self.inputs = inputs
        total = inputs["w_e"] + inputs["w_p"]
        self.w_e = pn.widgets.FloatSlider(
            name="w_e: weight of the cost (w_p = 1 - w_e)",
            start=0.0,
            end=1.0,
            step=0.05,
            value=round(inputs["w_e"] / total, 2),
            css_classes=["qb-w-e"],
        )
        self.cost = pn.widgets.Select(
            name="cost measure", value=inputs["cost"], options={COST_LABELS[k]: k for k in COSTS}
        )
        self.dims = list(self.ev["status"].dims)
        self.extra = {  # dimensions beyond the landscape's (y, x): the first and the last
            d: pn.widgets.Select(name=d, options=[float(v) for v in self.ev[d].values])
            for d in self.dims[1:-1]
        }
        self.landscape = Heatmap(
            "qb-pi", self._picked, height=400, best="best P.I. at these weights", rows=None
        )
        self.front_all = ColumnDataSource(data={"cost": [], "payload": []})
        self.front = ColumnDataSource(data={"cost": [], "payload": []})
        self.best = ColumnDataSource(data={"cost": [], "payload": []})
        self.pareto = self._pareto_figure()
        self.ranking = pn.pane.HTML("", css_classes=["qb-ranking"])
        for w in (self.w_e, self.cost, *self.extra.values()):
            w.param.watch(lambda _: self.redraw(), "value")
        self.redraw()

    def _pareto_figure(self):
        f = figure(
            height=380,
            sizing_mode="stretch_width",
            tools="",
            toolbar_location=None,
            title="Pareto front: payload against cost",
            name="qb-pareto",
        )
        f.scatter(
            "cost",
            "payload",
            source=self.front_all,
            color="#bbbbbb",
            size=6,
            legend_label="feasible shapes",
        )
        f.line("cost", "payload", source=self.front, color="crimson", line_width=2)
        f.scatter(
            "cost",
            "payload",
            source=self.front,
            color="crimson",
            size=7,
            legend_label="Pareto front",
        )
        f.scatter(
            "cost",
            "payload",
            source=self.best,
            marker="star",
            size=22,
            color="gold",
            line_color="black",
            legend_label="best P.I. at these weights",
        )
        f.yaxis.axis_label = "payload (kg)"
        f.legend.location = "bottom_right"
        f.legend.label_text_font_size = "8pt"
        return f

    def _grid(self):
        """The (y, x) dims of the landscape and the selection of any further dimension."""
        y, x = self.dims[0], self.dims[-1]
        return y, x, {d: w.value for d, w in self.extra.items()}

    def redraw(self) -> None:
        cost, w_e = self.cost.value, float(self.w_e.value)
        pi = self.ev["status"].copy(data=rank(self.ev, cost, w_e))
        y, x, sel = self._grid()
        pi_sel = pi.sel(sel) if sel else pi
        data = pi_sel.transpose(y, x).values
        flat = pi.values.reshape(-1)
        k = None if not np.isfinite(flat).any() else int(np.nanargmax(flat))
        best_point = None
        if k is not None:
            idx = dict(zip(self.dims, np.unravel_index(k, pi.shape), strict=True))
            best_point = {d: float(self.ev[d].values[i]) for d, i in idx.items()}
        star = (
            (best_point[x], best_point[y])
            if best_point and all(best_point[d] == v for d, v in sel.items())
            else None
        )
        self.landscape.show(
            data,
            self.ev[x].values,
            self.ev[y].values,
            labels=(x, y),
            title=f"P.I., eq. (56): w_e {w_e:.2f}, w_p {1 - w_e:.2f}, cost {COST_LABELS[cost]}",
            best=star,
        )
        self._front(cost, k)
        self.ranking.object = self._ranking_html(pi, cost)

    def _front(self, cost: str, k) -> None:
        payload = self.ev["payload"].values.reshape(-1)
        values = self.ev[COSTS[cost]].values.reshape(-1)
        ok = np.isfinite(payload) & np.isfinite(values)
        on = np.flatnonzero(pareto_mask(np.stack([payload, -values], axis=1)))
        on = on[np.argsort(values[on])]
        self.front_all.data = {"cost": values[ok], "payload": payload[ok]}
        self.front.data = {"cost": values[on], "payload": payload[on]}
        self.best.data = {
            "cost": [values[k]] if k is not None else [],
            "payload": [payload[k]] if k is not None else [],
        }
        self.pareto.xaxis.axis_label = COST_LABELS[cost]

    def _ranking_html(self, pi, cost: str) -> str:
        flat = pi.values.reshape(-1)
        order = [
            i
            for i in np.argsort(-np.where(np.isfinite(flat), flat, -np.inf))
            if np.isfinite(flat[i])
        ][:5]
        rows = []
        drives = self.ev.attrs["drives"]
        for n, i in enumerate(order):
            idx = dict(zip(self.dims, np.unravel_index(i, pi.shape), strict=True))
            cell = self.ev.isel(idx)
            coords = ", ".join(f"{d} {float(cell[d]):.4g}" for d in self.dims)
            motor, gear = drives.get(int(cell["drive"]), ["?", "?"])
            rows.append(
                f'<tr data-rank="{n + 1}"><td>{n + 1}</td><td>{coords}</td>'
                f"<td>{float(cell['payload']):.3f} kg</td>"
                f"<td>{float(cell[COSTS[cost]]):.4g}</td><td>{flat[i]:.4f}</td>"
                f"<td>{motor} + {gear}</td></tr>"
            )
        head = "<tr><th>#</th><th>shape</th><th>payload</th><th>cost</th><th>P.I.</th>"
        return (
            f'<table class="qb-ranking-table" style="font-size:12px">{head}'
            "<th>drive</th></tr>" + "".join(rows) + "</table>"
            "<div style='font-size:11px;color:#555'>Re-ranked from the stored evaluations; "
            "the design's check that the optimum also runs as an active gait was made for "
            "its own optimum only. Click a cell of the landscape to open its gait."
            "</div>"
        )

    def limits_figure(self):
        """The chosen drive's use of each rating (demand x safety factor / rating)."""
        s = self.sheet
        rows = [(label, s.get(use)) for use, _, _, _, label in LIMITS]
        rows.append(("motor load, eq. (46)", s.get("motor_load")))
        rows = [(label, v) for label, v in rows if v is not None and math.isfinite(v)]
        f = figure(
            height=220,
            width=520,
            y_range=[r[0] for r in rows][::-1],
            x_range=Range1d(0, max(1.2, *(v * 1.1 for _, v in rows))),
            tools="",
            toolbar_location=None,
            name="qb-limits",
            title="the chosen drive's use of its ratings",
        )
        colour = ["crimson" if v > 1 else "seagreen" for _, v in rows]
        f.hbar(y=[r[0] for r in rows], right=[r[1] for r in rows], height=0.6, color=colour)
        f.add_layout(Span(location=1.0, dimension="height", line_dash="dashed"))
        f.xaxis.axis_label = f"use of the rating (x safety factor {s.get('safety_factor')})"
        f.title.text_font_size = "9pt"
        return f

    def _limits_text(self) -> str:
        s = self.sheet
        parts = [
            f"{label}: {s[d]:.3g} / {s[lim]:.3g} {unit}"
            for _, d, lim, unit, label in LIMITS
            if s.get(d) is not None and s.get(lim) is not None
        ]
        drive = f"**chosen drive:** {s.get('motor')} + gearhead {s.get('gearhead')}"
        return drive + "\n\n" + "; ".join(parts) + f"; binding: {s.get('binding_use')}"

    def _picked(self, xv: float, yv: float) -> None:
        y, x, sel = self._grid()
        self._on_load(*self.at({**sel, x: xv, y: yv}))

    def at(self, point: dict) -> tuple[dict, tuple, float | None]:
        """The gait view's inputs at the grid cell nearest ``point`` (the design's targets and
        losses, the cell's shape), its gait's (theta, gamma_b, gamma_f) as Newton's guess and
        its robot's leg length (None where the cell has no drive)."""
        cell = self.ev.sel(point, method="nearest")
        inp = self.inputs
        values = {n: inp[n] for n in (*TARGET_PARAMETERS, *LOSSES)}
        values.update(j=inp["j"], **{d: float(cell[d]) for d in point})
        guess = tuple(float(cell[u]) for u in ("theta_apex", "gamma_back", "gamma_front"))
        leg = float(cell["leg_length"])
        return values, guess, leg if math.isfinite(leg) else None

    def optimum(self) -> tuple[dict, tuple, float | None]:
        """:meth:`at` the design's optimum (design.json's ``optimum_index`` on the grid; a
        dimension it does not name at the view's selection, else its first value): where the
        explorer opens."""
        index = self.sheet.get("optimum_index", {})
        _, _, sel = self._grid()
        point = {d: float(self.ev[d].values[int(index.get(d, 0))]) for d in self.dims}
        point.update({d: v for d, v in sel.items() if d not in index})
        return self.at(point)

    def layout(self):
        controls = pn.Column(
            f"**design** `{self.folder}`: {self.sheet.get('target_mass')} kg, "
            f"optimum r {self.sheet.get('r')}, p {self.sheet.get('p')}",
            self.w_e,
            self.cost,
            *self.extra.values(),
            self.limits_figure(),
            pn.pane.Markdown(self._limits_text(), width=520),
            width=540,
        )
        return pn.Row(
            controls,
            pn.Column(
                pn.Row(self.landscape.figure, self.pareto, sizing_mode="stretch_width"),
                self.ranking,
                sizing_mode="stretch_width",
            ),
            sizing_mode="stretch_width",
        )
