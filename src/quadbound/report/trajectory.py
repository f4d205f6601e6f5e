"""Pictures of a simulated trajectory: time histories and a GIF of the running template.

Both take a ``Trajectory`` from ``quadbound.simulate``; with a ``Robot`` the axes are in SI units
(s, m, N), otherwise in the template's dimensionless units. Figures are built without pyplot on
the Agg canvas, so they work headless and do not touch the user's matplotlib backend.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.artist import Artist
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.ticker import MaxNLocator

from ..gait import Trajectory
from ..gait.status import PHASE_NAMES, StrideStatus
from ..model import Robot

LEG_NAMES = ("back", "front")
LEG_COLOURS = ("tab:blue", "tab:orange")
# shading of the stance phases: back only, front only, both legs
STANCE_SHADES = {
    1: ("#9ecae1", "back stance"),
    2: ("#fdd0a2", "front stance"),
    3: ("#bcbddc", "double stance"),
}


class _Units:
    """Scale factors and axis labels for one unit system."""

    def __init__(self, robot: Robot | None):
        self.si = robot is not None
        if robot is None:
            self.time, self.length, self.force = 1.0, 1.0, 1.0
            self.time_label, self.length_label = r"time / $\sqrt{l_0/g}$", r"/ $l_0$"
            self.force_label = "leg force / (m g)"
        else:
            self.time, self.length = robot.time_scale, robot.leg_length
            self.force = robot.force_scale
            self.time_label, self.length_label = "time (s)", "(m)"
            self.force_label = "leg force, leg pair (N)"


def stance_intervals(traj: Trajectory) -> list[tuple[float, float, int]]:
    """(start, end, phase code) of each stance phase (1 back, 2 front, 3 double), in model time.

    Built from the located touchdown and liftoff events, not from the samples, so the shading is
    exact; a stance cut short by a failed stride ends at the last sample.
    """
    if len(traj.time) == 0:
        return []
    t_end = float(traj.time[-1])
    legs = []
    for i in range(2):
        spans = []
        for td, lo in zip(traj.touchdown_time[:, i], traj.liftoff_time[:, i], strict=True):
            if np.isfinite(td):
                spans.append((float(td), float(lo) if np.isfinite(lo) else t_end))
        legs.append(spans)
    edges = sorted({t for spans in legs for span in spans for t in span})
    pieces: list[tuple[float, float, int]] = []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        mid = 0.5 * (a + b)
        code = sum(1 << i for i in range(2) if any(s <= mid <= e for s, e in legs[i]))
        if code == 0 or b <= a:
            continue
        if pieces and pieces[-1][2] == code and pieces[-1][1] == a:
            pieces[-1] = (pieces[-1][0], b, code)
        else:
            pieces.append((a, b, code))
    return pieces


def _describe(traj: Trajectory, *, wrap: bool = False) -> str:
    s = traj.shape
    gb, gf = np.degrees(traj.gamma_touchdown)
    n = traj.strides
    run = f"{n} stride{'s' if n != 1 else ''} completed"
    if traj.status != StrideStatus.OK:
        run += f"; stride {n + 1} failed: {traj.status.message}"
    return (
        f"r = {s.r:g}, p = {s.p:g}, j = {s.j:g}, touchdown angles back "
        f"{gb:.1f}\N{DEGREE SIGN}, front {gf:.1f}\N{DEGREE SIGN}"
        f"{chr(10) if wrap else '; '}{run}"
    )


def plot_trajectory(traj: Trajectory, robot: Robot | None = None) -> Figure:
    """COM height, pitch and leg forces against time, with the stance phases shaded.

    Shading: back stance, front stance and double stance; dashed lines mark the apexes that end
    each stride. SI axes (s, m, N; the force is that of a leg pair) when ``robot`` is given.
    """
    u = _Units(robot)
    fig = Figure(figsize=(8.0, 7.0), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(3, 1, sharex=True)
    t = traj.time * u.time
    y = traj.state[:, 1] * u.length
    pitch = np.degrees(traj.state[:, 2])

    axes[0].plot(t, y, color="k", lw=1.5)
    axes[0].set_ylabel(f"COM height {u.length_label}")
    axes[1].plot(t, pitch, color="k", lw=1.5)
    axes[1].set_ylabel("pitch (deg)")
    for i in range(2):
        axes[2].plot(
            t,
            traj.leg_force[:, i] * u.force,
            color=LEG_COLOURS[i],
            lw=2.5 if i == 0 else 1.5,
            ls="-" if i == 0 else "--",  # a pronk's equal forces stay visible
            label=f"{LEG_NAMES[i]} leg",
        )
    axes[2].set_ylabel(u.force_label)
    axes[2].set_xlabel(u.time_label)

    for start, end, code in stance_intervals(traj):
        for ax in axes:
            ax.axvspan(start * u.time, end * u.time, color=STANCE_SHADES[code][0], lw=0, zorder=0)
    for end in traj.stride_end:
        for ax in axes:
            ax.axvline(end * u.time, color="0.35", ls="--", lw=1.0, zorder=1)
    for ax in axes:
        ax.grid(True, alpha=0.3)
        if len(t):
            ax.set_xlim(t[0], t[-1])

    if len(pitch) and np.ptp(pitch) < 2.0:  # a pronk: show round-off as flat, not as a wiggle
        middle = 0.5 * (pitch.max() + pitch.min())
        axes[1].set_ylim(middle - 1.0, middle + 1.0)

    handles: list[Artist] = [
        Patch(color=colour, label=label) for colour, label in STANCE_SHADES.values()
    ]
    handles += axes[2].get_legend_handles_labels()[0]
    if traj.strides:
        handles.append(Line2D([], [], color="0.35", ls="--", lw=1.0, label="apex, end of stride"))
    fig.legend(handles=handles, loc="outside lower center", ncols=3, fontsize="small")
    fig.suptitle(_describe(traj, wrap=True), fontsize="medium")
    return fig


def _spring(hip, toe, coils: int = 5, width: float = 0.06):
    """Polyline of a coil spring from hip to toe (straight ends, zigzag in the middle)."""
    hip, toe = np.asarray(hip, float), np.asarray(toe, float)
    axis = toe - hip
    length = np.hypot(*axis)
    if length < 1e-9:
        return np.array([hip, toe]).T
    along = axis / length
    normal = np.array([-along[1], along[0]])
    s = np.concatenate(
        [[0.0, 0.25], 0.25 + 0.5 * (np.arange(2 * coils) + 0.5) / (2 * coils), [0.75, 1.0]]
    )
    offset = np.zeros_like(s)
    offset[2:-2] = width * np.where(np.arange(2 * coils) % 2 == 0, 1.0, -1.0)
    points = hip + np.outer(s * length, along) + np.outer(offset, normal)
    return points.T


def animate_trajectory(
    traj: Trajectory,
    path,
    robot: Robot | None = None,
    fps: int = 30,
    *,
    speed: float = 1.0,
    min_frames: int = 60,
    max_frames: int = 300,
    dpi: int = 80,
) -> Path:
    """Write a GIF of the run: ground, body bar between the hips with the COM, springy legs.

    Stance legs go from hip to toe, drawn as springs coloured by their compression; swing legs
    are drawn at their ``leg_angle`` and ``leg_length``. The camera follows x. Playback shows
    ``speed`` units of time (s with a robot, sqrt(l0/g) without) per second of GIF, at ``fps``
    frames per second. Short runs (a small robot's stride lasts a fraction of a second) are
    slowed down to at least ``min_frames`` frames and long runs sped up to at most
    ``max_frames``; the label then shows the playback rate.
    """
    from matplotlib.animation import PillowWriter

    if len(traj.time) < 2:
        raise ValueError("the trajectory has fewer than two samples: nothing to animate")
    u = _Units(robot)
    path = Path(path)
    t = traj.time * u.time
    duration = t[-1] - t[0]
    if fps <= 0 or speed <= 0 or not 2 <= min_frames <= max_frames:
        raise ValueError("fps and speed must be > 0 and 2 <= min_frames <= max_frames")
    step = min(max(speed / fps, duration / (max_frames - 1)), duration / (min_frames - 1))
    playback = step * fps  # time units shown per second of GIF
    frame_times = np.arange(t[0], t[-1] + 0.5 * step, step)
    frame_times[-1] = min(frame_times[-1], t[-1])
    index = np.clip(np.searchsorted(t, frame_times), 0, len(t) - 1)

    L = u.length
    x, y, theta = traj.state[:, 0] * L, traj.state[:, 1] * L, traj.state[:, 2]
    p = traj.shape.p * L
    side = np.array([-1.0, 1.0])
    hip_x = x[:, None] + side * p * np.cos(theta)[:, None]
    hip_y = y[:, None] + side * p * np.sin(theta)[:, None]
    length = traj.leg_length * L
    toe_x = hip_x + length * np.sin(traj.leg_angle)
    toe_y = hip_y - length * np.cos(traj.leg_angle)
    stance = np.stack([(traj.phase >> i) & 1 == 1 for i in range(2)], axis=1)
    compression = np.where(stance, 1.0 - traj.leg_length, 0.0)
    max_compression = max(float(compression.max()), 1e-6)

    width, height, scene = 6.4, 3.6, 0.86  # inches; the scene fills the figure below the title
    fig = Figure(figsize=(width, height), dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.0, 0.0, 1.0, scene))
    top = max(float(np.nanmax(hip_y)), float(np.nanmax(y))) + 0.35 * L
    half_width = 0.5 * (top + 0.3 * L) * width / (height * scene)
    # no axes (redrawing moving tick labels every frame is slow): the ground carries the scale
    ax.set_axis_off()
    ax.set_aspect("equal")
    ax.set_ylim(-0.3 * L, top)
    x_lo, x_hi = x.min() - half_width - L, x.max() + half_width + L
    ax.fill_between([x_lo, x_hi], -0.3 * L, 0.0, color="0.9", lw=0, zorder=0)
    ax.plot([x_lo, x_hi], [0.0, 0.0], color="k", lw=1.5, zorder=1)
    hatch = np.arange(np.floor(x_lo / (0.25 * L)), np.ceil(x_hi / (0.25 * L)) + 1) * 0.25 * L
    ax.add_collection(
        LineCollection(  # fixed marks on the ground make the forward motion visible
            [[(h, 0.0), (h - 0.06 * L, -0.08 * L)] for h in hatch], colors="0.5", lw=0.8
        )
    )
    spacing = float(
        np.diff(MaxNLocator(nbins=5, steps=[1, 2, 5, 10]).tick_values(0, 2 * half_width))[0]
    )
    for mark in np.arange(np.ceil(x_lo / spacing), np.floor(x_hi / spacing) + 1) * spacing:
        ax.plot([mark, mark], [0.0, -0.12 * L], color="k", lw=1.0, zorder=1)
        ax.text(
            mark,
            -0.16 * L,
            f"{mark:g}{' m' if u.si else ''}",
            ha="center",
            va="top",
            fontsize="x-small",
            clip_on=True,
        )

    cmap = matplotlib.colormaps["plasma"]
    legs = [ax.plot([], [], lw=2.0, solid_capstyle="round", zorder=3)[0] for _ in range(2)]
    toes = ax.plot([], [], "o", color="k", ms=3, zorder=4)[0]
    (body,) = ax.plot([], [], color="0.2", lw=6.0, solid_capstyle="round", zorder=5)
    (com,) = ax.plot([], [], "o", color="crimson", ms=7, mec="k", zorder=6)
    (hips,) = ax.plot([], [], "o", color="w", ms=4, mec="k", zorder=6)
    label = ax.text(
        0.02, 0.96, "", transform=ax.transAxes, va="top", fontsize="small", family="monospace"
    )
    time_unit = "s" if u.si else ""
    rate = ""
    if not np.isclose(playback, 1.0, rtol=0.1):
        rate = f"  ({playback:.2g}x real time)" if u.si else f"  ({playback:.2g} time units per s)"
    fig.suptitle(_describe(traj, wrap=True), fontsize="x-small")

    def draw(frame: int):
        k = index[frame]
        for i in range(2):
            hip = (hip_x[k, i], hip_y[k, i])
            toe = (toe_x[k, i], toe_y[k, i])
            if stance[k, i]:
                legs[i].set_data(*_spring(hip, toe, width=0.05 * L))
                legs[i].set_color(cmap(0.15 + 0.75 * compression[k, i] / max_compression))
                legs[i].set_linewidth(1.6)
            else:
                legs[i].set_data([hip[0], toe[0]], [hip[1], toe[1]])
                legs[i].set_color("0.55")
                legs[i].set_linewidth(2.0)
        down = stance[k]
        toes.set_data(toe_x[k][down], toe_y[k][down])
        body.set_data(hip_x[k], hip_y[k])
        hips.set_data(hip_x[k], hip_y[k])
        com.set_data([x[k]], [y[k]])
        ax.set_xlim(x[k] - half_width, x[k] + half_width)
        stride = min(
            int(np.searchsorted(traj.stride_end, traj.time[k], side="right")) + 1,
            traj.strides + (traj.status != StrideStatus.OK),
        )
        label.set_text(
            f"t = {t[k]:6.3f} {time_unit}  stride {stride}{rate}\n{PHASE_NAMES[int(traj.phase[k])]}"
        )

    path.parent.mkdir(parents=True, exist_ok=True)
    writer = PillowWriter(fps=fps)
    with writer.saving(fig, path, dpi):
        for frame in range(len(index)):
            draw(frame)
            writer.grab_frame()
    return path
