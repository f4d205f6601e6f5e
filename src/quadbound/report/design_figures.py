"""Figures of the design report (section 10): the P.I. map of Fig. 17, the energetics maps, the
motor load (Fig. 12), the drive maps (Figs. 15-16), the Pareto front and the sensitivities.

Every function takes a :class:`quadbound.design.Design` (and, where needed, the chosen robot's
gait data) and returns a :class:`matplotlib.figure.Figure`; :func:`save` writes and closes it.
The heatmaps are :func:`quadbound.study.plot_study`'s, with the design's optimum starred.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ..design.details import LoadPoint

STAR: dict[str, Any] = dict(marker="*", ms=20, mfc="red", mec="white", mew=1.2, ls="none", zorder=6)
INDEX_PANELS = {
    "cost_of_locomotion": ("cost of locomotion e* (minimised)", "e*"),
    "payload": ("payload of the best drive (maximised)", "kg"),
    "performance_index": ("performance index P.I., eq. (56)", "P.I."),
}


def save(fig, path, dpi: int = 100) -> None:
    """Write ``fig`` as PNG and release it (pyplot-made figures are closed in pyplot too)."""
    fig.savefig(path, dpi=dpi)
    import matplotlib.pyplot as plt

    if plt.fignum_exists(getattr(fig, "number", -1)):
        plt.close(fig)


def _optimum_xy(design, x: str, y: str) -> tuple[float, float]:
    idx = design.optimum_index
    return float(design.shapes[x].values[idx[x]]), float(design.shapes[y].values[idx[y]])


def _main_axes(fig, n: int):
    """The first ``n`` axes of a plot_study figure (the heatmaps; colorbars come after)."""
    return fig.axes[:n], fig.axes[n:]


def _grid_dims(design) -> tuple[str, str]:
    dims = design.shapes.status.dims
    return ("p", "r") if {"r", "p"} <= set(dims) else (dims[-1], dims[0])


def index_map(design) -> Figure:
    """Fig. 17: e*, the best payload and the P.I. over the shape grid, the optimum starred."""
    w_e, w_p = design.inputs.weights
    m = design.inputs.target_mass
    return _grid_maps(
        design,
        INDEX_PANELS,
        title=f"Fig. 17: performance index, target m = {m:g} kg, w_e = {w_e:g}, w_p = {w_p:g}",
        missing="infeasible: no gait, no drive, or no machine gait",
        marks=_machine_marks,
    )


# each panel's (title, colorbar label)
MACHINE_PANELS = {
    "machine_torque_rms_ratio": ("RMS hip torque, machine / template", "ratio"),
    "machine_torque_peak_ratio": ("peak hip torque, machine / template", "ratio"),
    "machine_speed_peak_ratio": ("peak hip speed, machine / template", "ratio"),
}


def machine_demand_maps(design) -> list[Figure]:
    """The machine model's hip demand over the template's at every shape it evaluated
    (design/on_machine.py: the screen's and the full evaluations'), the optimum starred; none
    where the design did not use the machine model."""
    first = next(iter(MACHINE_PANELS))
    if first not in design.shapes or not np.isfinite(design.shapes[first].values).any():
        return []
    legs = design.inputs.checks.leg_mass_fraction
    return [
        _grid_maps(
            design,
            MACHINE_PANELS,
            title=f"The machine model's hip demand over the template's, legs {legs:.1%} of the "
            "robot each",
            missing="not evaluated on the machine model",
            cmap="magma",
        )
    ]


def _grid_maps(design, panels: dict, *, marks=None, **plot) -> Figure:
    """plot_study's heatmaps of the design's shapes over its grid, a panel per variable of
    ``panels`` ({name: (title, colorbar label)}), the optimum starred on each, ``marks(ax,
    design, x, y)`` drawn on each where given; ``plot`` plot_study's keywords."""
    from ..study import plot_study

    x, y = _grid_dims(design)
    names = tuple(panels)
    fig = plot_study(design.shapes, names, x=x, y=y, stars=False, **plot)
    axes, bars = _main_axes(fig, len(names))
    ox, oy = _optimum_xy(design, x, y)
    for ax, name in zip(axes, names, strict=True):
        ax.plot([ox], [oy], clip_on=False, label="optimum (max P.I.)", **STAR)
        if marks is not None:
            marks(ax, design, x, y)
        ax.set_title(panels[name][0], fontsize=10)
    for bar, name in zip(bars, names, strict=False):
        bar.set_ylabel(panels[name][1])
    axes[-1].legend(loc="upper right", fontsize=8, framealpha=0.9)
    return fig


def _machine_marks(ax, design, x: str, y: str) -> None:
    """The shapes on the machine model (design/on_machine.py): a square where the full
    evaluation has an orbit, a cross where it has none (those shapes infeasible: "no machine
    gait"), a dot where the screen found none (those ranked by the template's demand scaled)."""
    kinds = {
        "full": ({"marker": "s", "mfc": "none", "mec": "darkorange"}, "orbit on the machine model"),
        "none": ({"marker": "x", "color": "crimson"}, "no machine gait"),
        "unscreened": ({"marker": ".", "color": "dimgrey"}, "no screened orbit"),
    }
    found: dict[str, list] = {kind: [] for kind in kinds}
    for ev in design.machine.values():
        at = dict(zip(("r", "p", "j"), ev.shape, strict=True))
        if not (x in at and y in at):  # (a map over a gait target: the shapes are not its axes)
            continue
        if not ev.screened:
            found["full" if ev.ok else "none"].append((at[x], at[y]))
        elif not ev.ok:
            found["unscreened"].append((at[x], at[y]))
    for kind, (style, label) in kinds.items():
        if found[kind]:
            xs, ys = zip(*found[kind], strict=True)
            ax.plot(xs, ys, ls="none", ms=6, mew=1.2, zorder=5, label=label, **style)


def energetics_maps(design) -> Figure:
    """Mechanical, ground and overall cost of locomotion over the grid (Figs. 3-9 style),
    the study's stars plus the design's optimum."""
    from ..study import plot_study

    x, y = _grid_dims(design)
    fig = plot_study(design.shapes, x=x, y=y, title="Energetics over the shape grid")
    axes, _ = _main_axes(fig, 3)
    ox, oy = _optimum_xy(design, x, y)
    for ax in axes:
        ax.plot([ox], [oy], clip_on=False, **{**STAR, "ms": 14})
    return fig


def _star_load(ax, point: LoadPoint, label: str | None = None) -> None:
    for a in (ax, *ax.child_axes):
        a.plot([point.torque_term], [point.speed_term], label=label, **{**STAR, "ms": 16})


def has_fig12(demand) -> bool:
    """Whether Fig. 12 can be drawn: the drive module has it and the demand has a gait."""
    from .. import drive

    return hasattr(drive, "fig12_motor_load") and demand is not None and bool(demand.ok.any())


def motor_load_figure(design, point: LoadPoint, demand=None) -> Figure:
    """Fig. 12 (the optimum gait's load curves over the Froude number, when
    ``quadbound.drive.fig12_motor_load`` and a demand are available) or the optimum's load point
    under the universal motor line; the optimum's own point is starred either way."""
    from .. import drive

    s = design.optimum
    if has_fig12(demand):
        lengths = sorted({5.0, 10.0, 20.0, 40.0, round(s.length_ratio, 2)})
        masses = sorted({25.0, 50.0, 100.0, 200.0, round(s.mass_ratio, 1)})
        fig = drive.fig12_motor_load(
            demand,
            lengths,
            masses,
            mass_ratio=s.mass_ratio,
            length_ratio=s.length_ratio,
            reduction=s.reduction,
            efficiency=s.efficiency,
            factors=design.details.factors,
        )
        for k, ax in enumerate(fig.axes[:2]):
            _star_load(ax, point)
            if k == 0:
                ax.plot(
                    [],
                    [],
                    label=f"optimum, Fr = {s.froude:g}: motor load "
                    f"{point.torque_term + point.speed_term:.3g} (the sheet's)",
                    **{**STAR, "ms": 12},
                )
            ax.legend(fontsize=8, loc="upper right", framealpha=0.95)  # the empty corner
        return fig
    title = f"Optimum's motor load, eq. (46): {s.motor_load:.3g}"
    fig = drive.plot_motor_load((point.speed_term, point.torque_term), title=title)
    _star_load(fig.axes[0], point, label="optimum")
    fig.axes[0].legend(fontsize=8, loc="upper right")
    return fig


def drive_maps(design, point: LoadPoint) -> tuple[Figure, Figure]:
    """Figs. 15 and 16 at the optimum's hip demand over the design's pairs, its drive starred."""
    from ..drive import fig15_mass_ratio, fig16_payload

    s, inputs = design.optimum, design.inputs
    # one pair per class of identical sizing inputs: the same points, ~30x fewer to draw
    reps = design.pairs.take(design.details.drive_classes)
    kw = dict(
        target_mass=inputs.target_mass,
        factors=inputs.factors,
        rho=inputs.rho,
        pairs=reps,
        limits=inputs.limits,
        n=120,
    )
    out = []
    for fn in (fig15_mass_ratio, fig16_payload):
        fig = fn(point.hip_torque, point.hip_speed, **kw)
        fig.axes[1].set_title(
            f"catalogue pairs ({len(design.pairs)}) as {len(reps)} classes of "
            f"identical sizing, limits from {inputs.limits}",
            fontsize=9,
        )
        left, right = fig.axes[:2]
        for c in right.collections:
            c.set_label(c.get_label().replace("feasible pairs", "classes with payload ≥ 0"))
        for ax in (left, right):
            ax.plot(
                [s.motor_size * 1e3],
                [s.reduction],
                label="chosen drive",
                **{**STAR, "ms": 16, "mec": "black"},
            )
        left.legend(fontsize=7, loc="upper right", framealpha=0.9)
        right.legend(
            fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncols=3, frameon=False
        )
        out.append(fig)
    return out[0], out[1]


def pareto_figure(design) -> Figure:
    """Payload against cost over every feasible shape, the front and the optimum, on the cost
    measure the front was computed on (the design's, ``design.inputs.cost``)."""
    from ..design.checks import COSTS

    sh, front, s = design.shapes, design.pareto, design.optimum
    name = COSTS[design.inputs.cost]
    label = {
        "cost_of_locomotion": "cost of locomotion e*, eq. (40)",
        "specific_resistance": "specific resistance E/(m g x)",
    }[name]
    cost = sh[name].values.ravel()
    payload = sh.payload.values.ravel()
    ok = np.isfinite(cost) & np.isfinite(payload)
    fig = Figure(figsize=(6.4, 4.6), layout="constrained")
    ax = fig.add_subplot()
    ax.scatter(cost[ok], payload[ok], s=14, color="0.65", label=f"feasible shapes ({ok.sum()})")
    ax.plot(
        front[name].values,
        front.payload.values,
        "-o",
        color="tab:blue",
        ms=6,
        mec="k",
        label=f"Pareto front ({front.sizes.get('front', 0)})",
    )
    ax.plot([getattr(s, name)], [s.payload], label="optimum (max P.I.)", **STAR)
    ax.set(
        xlabel=f"{label} (lower is better)",
        ylabel="payload of the best drive $m_p$ (kg)",
        title="Payload against cost: each shape with its best drive",
    )
    ax.ticklabel_format(axis="y", useOffset=False)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    return fig


def sensitivity_figure(design) -> Figure:
    """The optimum's shape as w_e varies (left) and its payload and leg length as rho varies."""
    w, d = design.weight_sensitivity, design.density_sensitivity
    fig = Figure(figsize=(10.0, 3.8), layout="constrained")
    left, right = fig.subplots(1, 2)
    left.plot(w.w_e, w.r, "o-", color="tab:blue", label="r")
    left.set(
        xlabel="cost weight $w_e$ (w_p = total - w_e)",
        ylabel="optimal r",
        title="Optimum shape vs the weights",
    )
    left.yaxis.label.set_color("tab:blue")
    twin = left.twinx()
    twin.plot(w.w_e, w.p, "s--", color="tab:red", label="p")
    twin.set_ylabel("optimal p", color="tab:red")
    left.axvline(design.inputs.weights[0], color="0.5", lw=0.8, ls=":")
    left.grid(alpha=0.3)
    right.plot(d.rho, d.payload, "o-", color="tab:green")
    right.set(
        xlabel="body density ρ (kg/m³)",
        ylabel="optimum's payload (kg)",
        title="Optimum vs the body density",
    )
    right.yaxis.label.set_color("tab:green")
    right.ticklabel_format(axis="y", useOffset=False)
    twin2 = right.twinx()
    twin2.plot(d.rho, d.leg_length * 1e3, "s--", color="tab:purple")
    twin2.set_ylabel("leg length $l_0$ (mm)", color="tab:purple")
    right.axvline(design.inputs.rho, color="0.5", lw=0.8, ls=":")
    right.grid(alpha=0.3)
    return fig
