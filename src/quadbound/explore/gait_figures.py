"""The gait view's Bokeh figures: the robot animated through the stride, the time histories with
the stance phases shaded, and the multipliers in the complex plane.

Every figure reads ColumnDataSources that ``GaitFigures.show`` refills; the animation runs in
the browser (a CustomJS timer over the stride's samples), so the server only sends a new stride
when the gait changes. ``grey`` mutes every renderer: the last good gait, kept when no gait
exists.
"""

from __future__ import annotations

import math

import numpy as np
from bokeh.models import ColumnDataSource, CustomJS, Range1d
from bokeh.plotting import figure

from quadbound.report.trajectory import STANCE_SHADES, stance_intervals

LEG_COLOURS = ("#1f77b4", "#ff7f0e")
GREY = "#9a9a9a"
ANIMATION_SECONDS = 2.5  # one stride, whatever its length
FRAME_MS = 66
TRAJECTORY_NAME = "qb-trajectory"
FRAME = (600, 300)  # pixels of the robot's frame; VIEW (in l0) has the same aspect
VIEW = ((-1.7, 1.7), (-0.1, 1.6))

# the browser animates the robot: body, legs and ground ticks of the sample ``i``
ANIMATE_JS = """
const d = traj.data, n = d.t.length;
const key = 'qbAnimation' + traj.id;
if (window[key]) clearInterval(window[key]);
if (n < 2) return;
const step = Math.max(1, Math.round(n * frame_ms / (1000 * seconds)));
// the columns are replaced in place and announced with change.emit(): nothing is sent back to
// the server (setting source.data would sync every frame over the websocket)
function put(source, columns) {
  for (const name in columns) source.data[name] = columns[name];
  source.change.emit();
}
let i = 0;
function draw() {
  const x0 = d.x[i];
  put(body, {x: [d.hbx[i] - x0, d.hfx[i] - x0], y: [d.hby[i], d.hfy[i]]});
  put(legs, {xs: [[d.hbx[i] - x0, d.fbx[i] - x0], [d.hfx[i] - x0, d.ffx[i] - x0]],
             ys: [[d.hby[i], d.fby[i]], [d.hfy[i], d.ffy[i]]], color: colours});
  put(com, {x: [0], y: [d.y[i]], t: [d.t[i]]});
  const xs = [], ys = [];
  for (let k = Math.floor((x0 - 3) / spacing); k <= Math.ceil((x0 + 3) / spacing); k++) {
    const gx = k * spacing - x0; xs.push([gx, gx - 0.08]); ys.push([0, -0.08]);
  }
  put(ticks, {xs: xs, ys: ys});
  i = (i + step) % n;
}
draw();
window[key] = setInterval(draw, frame_ms);
"""


def _mutable_grey(renderers) -> None:
    """Give each renderer a grey muted glyph (``muted = True`` then greys it)."""
    for r in renderers:
        props: dict[str, str | float] = {
            p: GREY
            for p in ("line_color", "fill_color")
            if hasattr(r.glyph, p) and getattr(r.glyph, p) is not None
        }
        for p in ("line_alpha", "fill_alpha"):
            if hasattr(r.glyph, p):
                props[p] = 0.5
        r.muted_glyph = r.glyph.clone(**props)


def stride_columns(traj, p: float, scale: tuple[float, float]) -> dict:
    """The sampled stride as columns: COM, hips, feet (toe in stance, swing-leg end otherwise),
    pitch, leg forces, scaled by (length, time)."""
    length, time_scale = scale
    s = traj.state
    side = np.array([-1.0, 1.0])
    hx = s[:, :1] + side * p * np.cos(s[:, 2:3])
    hy = s[:, 1:2] + side * p * np.sin(s[:, 2:3])
    angle, leg = traj.leg_angle, traj.leg_length
    fx = np.where(np.isfinite(traj.toe), traj.toe, hx + leg * np.sin(angle))
    fy = np.where(np.isfinite(traj.toe), 0.0, hy - leg * np.cos(angle))
    cols = {
        "t": traj.time * time_scale,
        "x": s[:, 0] * length,
        "y": s[:, 1] * length,
        "pitch": np.degrees(s[:, 2]),
        "force_back": traj.leg_force[:, 0],
        "force_front": traj.leg_force[:, 1],
    }
    for i, leg_name in enumerate("bf"):
        cols[f"h{leg_name}x"], cols[f"h{leg_name}y"] = hx[:, i] * length, hy[:, i] * length
        cols[f"f{leg_name}x"], cols[f"f{leg_name}y"] = fx[:, i] * length, fy[:, i] * length
    return cols


def _cover(time_range, end: float) -> None:
    """Show [0, end], changing the range only when the stride no longer fits it well (a range
    change re-lays the plots out; a drag changes the stride time a little at each step)."""
    if time_range.start != 0.0 or not 0.9 * time_range.end <= end <= time_range.end:
        time_range.start, time_range.end = 0.0, end * 1.04


class GaitFigures:
    """The four figures of the gait view and the sources they draw."""

    def __init__(self):
        self.trajectory = ColumnDataSource(name=TRAJECTORY_NAME, data=self._empty())
        self.body = ColumnDataSource(data={"x": [], "y": []}, name="qb-body")
        self.legs = ColumnDataSource(data={"xs": [], "ys": [], "color": []}, name="qb-legs")
        self.com = ColumnDataSource(data={"x": [], "y": [], "t": []}, name="qb-com")
        self.ticks = ColumnDataSource(data={"xs": [], "ys": []})
        self.shades = ColumnDataSource(data={"x0": [], "x1": [], "color": [], "label": []})
        self.eigen = ColumnDataSource(data={"re": [], "im": [], "mode": []}, name="qb-eigen")
        self.energy = ColumnDataSource(data={"re": [], "im": []})
        self.animation = self._animation()
        self.histories = self._histories()
        self.multipliers = self._multipliers()
        self._renderers = [
            r for f in (self.animation, *self.histories, self.multipliers) for r in f.renderers
        ]
        _mutable_grey(self._renderers)
        self.animate = self._animate_js()
        self.trajectory.js_on_change("data", self.animate)

    @staticmethod
    def _empty() -> dict:
        names = ("t", "x", "y", "pitch", "force_back", "force_front")
        legs = ("hbx", "hby", "hfx", "hfy", "fbx", "fby", "ffx", "ffy")
        return {n: [] for n in names + legs}

    def _animate_js(self) -> CustomJS:
        return CustomJS(
            args=dict(
                traj=self.trajectory,
                body=self.body,
                legs=self.legs,
                com=self.com,
                ticks=self.ticks,
                colours=list(LEG_COLOURS),
                frame_ms=FRAME_MS,
                seconds=ANIMATION_SECONDS,
                spacing=0.25,
            ),
            code=ANIMATE_JS,
        )

    def _animation(self):
        (x0, x1), (y0, y1) = VIEW
        f = figure(
            frame_width=FRAME[0],
            frame_height=FRAME[1],
            title="the stride (true aspect)",
            x_range=Range1d(x0, x1),
            y_range=Range1d(y0, y1),
            tools="",
            toolbar_location=None,
            name="qb-animation",
        )
        f.hspan(y=[0.0], line_color="#555555", line_width=2)
        f.multi_line("xs", "ys", source=self.ticks, line_color="#777777")
        f.multi_line("xs", "ys", source=self.legs, line_color="color", line_width=3)
        f.line("x", "y", source=self.body, line_color="black", line_width=7)
        f.scatter("x", "y", source=self.com, size=10, color="crimson")
        f.xaxis.axis_label = "x - x_COM / l0"
        f.yaxis.axis_label = "height / l0"
        return f

    def _histories(self):
        figs, time_range = [], Range1d(0.0, 1.0)
        rows = (
            ("y", "COM height / l0", ("y",)),
            ("pitch", "pitch (deg)", ("pitch",)),
            ("force", "leg force / (m g)", ("force_back", "force_front")),
        )
        for key, label, columns in rows:
            f = figure(
                height=150,
                sizing_mode="stretch_width",
                tools="",
                toolbar_location=None,
                x_range=time_range,
                name=f"qb-{key}",
            )
            f.vstrip("x0", "x1", source=self.shades, color="color", alpha=0.6, legend_field="label")
            for q, col in enumerate(columns):
                colour = "black" if len(columns) == 1 else LEG_COLOURS[q]
                f.line(
                    "t",
                    col,
                    source=self.trajectory,
                    line_color=colour,
                    line_width=2,
                    line_dash="solid" if q == 0 else "dashed",
                )
            f.yaxis.axis_label = label
            f.legend.location = "top_right"
            f.legend.label_text_font_size = "8pt"
            f.legend.visible = key == "y"
            figs.append(f)
        figs[-1].xaxis.axis_label = "time / sqrt(l0/g)"
        return figs

    def _multipliers(self):
        f = figure(
            height=300,
            width=300,
            match_aspect=True,
            title="multipliers (apex map)",
            x_range=Range1d(-3, 3),
            y_range=Range1d(-3, 3),
            tools="",
            toolbar_location=None,
            name="qb-multipliers",
        )
        a = np.linspace(0, 2 * math.pi, 181)
        f.line(np.cos(a), np.sin(a), line_color="#444444", line_dash="dashed")
        f.scatter("re", "im", source=self.eigen, size=10, color="navy", legend_label="multiplier")
        f.scatter(
            "re",
            "im",
            source=self.energy,
            size=12,
            marker="square_x",
            color="#777777",
            fill_alpha=0.0,
            legend_label="energy mode (= 1)",
        )
        f.xaxis.axis_label, f.yaxis.axis_label = "Re", "Im"
        f.legend.location = "bottom_left"
        f.legend.label_text_font_size = "8pt"
        return f

    def show(self, snapshot, robot=None) -> None:
        """Draw a good snapshot (un-greyed); SI axes when ``robot`` is given."""
        fp, traj = snapshot.fixed_point, snapshot.trajectory
        length = robot.leg_length if robot is not None else 1.0
        time_scale = robot.time_scale if robot is not None else 1.0
        cols = stride_columns(traj, fp.shape.p, (length, time_scale))
        if robot is not None:
            cols["force_back"] = cols["force_back"] * robot.force_scale
            cols["force_front"] = cols["force_front"] * robot.force_scale
        shades = stance_intervals(traj)
        self.shades.data = {
            "x0": [a * time_scale for a, _, _ in shades],
            "x1": [b * time_scale for _, b, _ in shades],
            "color": [STANCE_SHADES[c][0] for _, _, c in shades],
            "label": [STANCE_SHADES[c][1] for _, _, c in shades],
        }
        self.trajectory.data = cols
        _cover(self.histories[0].x_range, float(cols["t"][-1]))
        values = fp.eigenvalues
        others = [v for i, v in enumerate(values) if i != fp.energy_index]
        self.eigen.data = {
            "re": [v.real for v in others],
            "im": [v.imag for v in others],
            "mode": list(range(len(others))),
        }
        energy = [values[fp.energy_index]] if fp.energy_index >= 0 else []
        self.energy.data = {"re": [v.real for v in energy], "im": [v.imag for v in energy]}
        reach = float(math.ceil(max([1.0, *(abs(v) * 1.1 for v in values)])))
        for rng in (self.multipliers.x_range, self.multipliers.y_range):
            if rng.end != reach:  # (whole units: a drag seldom re-lays the plot out)
                rng.start, rng.end = -reach, reach
        self._units(robot)
        self.grey(False)

    def _units(self, robot) -> None:
        si = robot is not None
        self.histories[0].yaxis.axis_label = "COM height (m)" if si else "COM height / l0"
        self.histories[2].yaxis.axis_label = (
            "leg force, leg pair (N)" if si else "leg force / (m g)"
        )
        self.histories[2].xaxis.axis_label = "time (s)" if si else "time / sqrt(l0/g)"
        self.animation.xaxis.axis_label = "x - x_COM (m)" if si else "x - x_COM / l0"
        self.animation.yaxis.axis_label = "height (m)" if si else "height / l0"
        scale = robot.leg_length if si else 1.0
        (x0, x1), (y0, y1) = VIEW
        self.animation.x_range.start, self.animation.x_range.end = x0 * scale, x1 * scale
        self.animation.y_range.start, self.animation.y_range.end = y0 * scale, y1 * scale

    def grey(self, on: bool) -> None:
        for r in self._renderers:
            r.muted = on
