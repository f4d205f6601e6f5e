"""Figures 10-16: the scaling laws, the universal motor-load curve with a gait's load curves (12)
and the design maps; ``plot_motor_load`` draws any load points under the universal curve.

Every function returns a :class:`matplotlib.figure.Figure` built without pyplot (no global
state, Agg-safe); save it with ``fig.savefig(path)``. Catalogue arguments default to the shipped
data, fit reports to :func:`quadbound.drive.scaling.shipped_fit_report`.
"""

from __future__ import annotations

import numpy as np
from matplotlib.colors import LogNorm, Normalize
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

from quadbound.defaults import GRAVITY as G
from quadbound.defaults import TABLE4_REDUCTION
from quadbound.errors import ParameterError, check_member, check_positive

from .. import defaults
from .catalogue import (
    BodyCatalogue,
    GearheadCatalogue,
    MotorCatalogue,
    load_bodies,
    load_gearheads,
    load_motors,
)
from .demand import GaitDemand
from .factors import ScalingFactors
from .limits import DriveLimits
from .motor_load import MotorLoad
from .pairs import DrivePairs, combine
from .scaling import PAPER_BODY_DENSITY, PLANETARY, FitReport, get_factors, shipped_fit_report
from .sizing import gearhead_efficiency, size, size_pairs

COLORS = {"maxon": "tab:blue", "faulhaber": "tab:orange", "tmotor": "tab:gray"}


def _plain_log(axis) -> None:
    """Log axis with 1-2-5 ticks labelled as plain numbers (10, 20, 50 rather than 2x10^1)."""
    axis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    axis.set_minor_formatter(NullFormatter())


def _report(report: FitReport | None) -> FitReport:
    return shipped_fit_report() if report is None else report


def _fit_label(fit, unit: str = "") -> str:
    return f"refit C = {fit.factor:.4g}{unit} (R²log {fit.r2_log:.2f}, ×/÷{fit.scatter:.2f})"


def _fit_lines(ax, xs, law, fit, x_scale: float = 1.0) -> None:
    """The one-factor law C law(x) with the refit C (solid black) and the paper's (dashed red),
    drawn at ``xs * x_scale``."""
    ax.plot(xs * x_scale, fit.factor * law(xs), "k-", lw=2, label=_fit_label(fit))
    ax.plot(xs * x_scale, fit.paper * law(xs), "r--", lw=2, label=f"paper C = {fit.paper:g}")


def _log_axes(ax, **labels) -> None:
    """Log-log axes with ``labels`` (xlabel, ylabel, title) and a grid at every tick."""
    ax.set(xscale="log", yscale="log", **labels)
    ax.grid(True, which="both", alpha=0.3)


def fig10_stall_torque(
    motors: MotorCatalogue | None = None, report: FitReport | None = None
) -> Figure:
    """Motor size m_m g s_m vs stall torque: data by manufacturer, refit and paper's law."""
    motors = load_motors() if motors is None else motors
    fit = _report(report)["tau_stall"]
    fig = Figure(figsize=(6.4, 4.8), layout="constrained")
    ax = fig.add_subplot()
    x = motors.mass_kg * G * motors.size_m
    for maker in np.unique(motors.manufacturer):
        sel = motors.manufacturer == maker
        fitted = maker in fit.data
        ax.scatter(
            x[sel],
            motors.stall_torque_Nm[sel],
            s=10,
            alpha=0.6,
            marker="o" if fitted else "x",
            color=COLORS.get(maker, "k"),
            label=f"{maker} ({sel.sum()}){'' if fitted else ', not fitted'}",
        )
    xs = np.geomspace(x.min(), x.max(), 50)
    _fit_lines(ax, xs, lambda v: v, fit)
    _log_axes(
        ax,
        xlabel="motor size $m_m g s_m$ (N m)",
        ylabel=r"stall torque $\tau_{stall}$ (N m)",
        title=r"Fig. 10: $\tau_{stall} = C\, m_m g s_m$",
    )
    ax.legend(fontsize=8)
    return fig


def fig11_gearhead_speed(
    gearheads: GearheadCatalogue | None = None, report: FitReport | None = None
) -> Figure:
    """Gearhead size cbrt(pi r^2 L1) vs max continuous input speed, refit and paper's law."""
    gearheads = load_gearheads() if gearheads is None else gearheads
    gearheads = gearheads.where(gear_type=PLANETARY)
    fit = _report(report)["omega_g"]
    fig = Figure(figsize=(6.4, 4.8), layout="constrained")
    ax = fig.add_subplot()
    s = gearheads.size_m
    for kind, color in (("GP", "tab:blue"), ("GPX", "tab:green")):
        sel = gearheads.gear_type == kind
        ax.scatter(
            s[sel] * 1e3,
            gearheads.max_input_speed_rad_s[sel],
            s=12,
            alpha=0.3,
            color=color,
            label=f"maxon {kind} ({sel.sum()})",
        )
    xs = np.geomspace(s.min(), s.max(), 50)
    _fit_lines(ax, xs, lambda v: np.sqrt(G / v), fit, x_scale=1e3)
    _log_axes(
        ax,
        xlabel="gearhead size $s = (\\pi r^2 L_1)^{1/3}$ (mm)",
        ylabel=r"max continuous input speed $\omega_g$ (rad/s)",
        title=r"Fig. 11: $\omega_g = C \sqrt{g/s}$",
    )
    _plain_log(ax.xaxis)
    ax.legend(fontsize=8)
    return fig


def fig13_body_density(
    bodies: BodyCatalogue | None = None, report: FitReport | None = None
) -> Figure:
    """Leg length vs body mass of animals and robots with m = rho l0^3 lines."""
    bodies = load_bodies() if bodies is None else bodies
    report = _report(report)
    fig = Figure(figsize=(6.4, 4.8), layout="constrained")
    ax = fig.add_subplot()
    # label offsets by mass rank (points, alignment), chosen so the shipped labels do not overlap
    offsets = dict(
        robot=[
            (-6, -4, "right"),
            (-6, 8, "right"),
            (6, -11, "left"),
            (6, -4, "left"),
            (-6, 4, "right"),
            (6, -11, "left"),
        ],
        animal=[
            (6, -3, "left"),
            (6, -8, "left"),
            (-6, 6, "right"),
            (6, -9, "left"),
            (6, -8, "left"),
            (-6, 5, "right"),
        ],
    )
    for group, marker, color in (("animal", "o", "tab:brown"), ("robot", "s", "tab:blue")):
        sel = np.flatnonzero(bodies.group == group)
        ax.scatter(
            bodies.mass_kg[sel],
            bodies.leg_length_m[sel],
            marker=marker,
            color=color,
            s=36,
            label=f"{group}s ({len(sel)})",
            zorder=3,
        )
        for rank, i in enumerate(sel[np.argsort(bodies.mass_kg[sel])]):
            dx, dy, ha = offsets[group][rank % len(offsets[group])]
            ax.annotate(
                bodies.id[i],
                (bodies.mass_kg[i], bodies.leg_length_m[i]),
                xytext=(dx, dy),
                textcoords="offset points",
                fontsize=7,
                color=color,
                ha=ha,
            )
    ms = np.geomspace(bodies.mass_kg.min() / 2, bodies.mass_kg.max() * 2, 50)
    styles = {
        "rho_all": ("-", "k", "all"),
        "rho_animals": ("-.", "tab:brown", "animals"),
        "rho_robots": (":", "tab:blue", "robots"),
    }
    for name, (style, color, label) in styles.items():
        if name in report.names:
            fit = report[name]
            text = f"fit {label}: ρ = {fit.factor:.0f} kg/m³ (n {fit.n}, ×/÷{fit.scatter:.2f})"
            ax.plot(ms, np.cbrt(ms / fit.factor), ls=style, color=color, lw=1.5, label=text)
    ax.plot(
        ms,
        np.cbrt(ms / PAPER_BODY_DENSITY),
        "r--",
        lw=2,
        label=f"paper: ρ = {PAPER_BODY_DENSITY} kg/m³",
    )
    _log_axes(
        ax,
        xlabel="body mass m (kg)",
        ylabel="leg length $l_0$ (m)",
        title=r"Fig. 13: $m = \rho\, l_0^3$",
    )
    ax.legend(fontsize=7, loc="upper left")
    return fig


def fig14_gear_mass(pairs: DrivePairs | None = None, report: FitReport | None = None) -> Figure:
    """Unit mass increase m_g / m_m vs reduction over compatible pairs, eq. (54)."""
    pairs = combine() if pairs is None else pairs
    report = _report(report)
    ref, exp = report["gear_mass_ref"], report["gear_mass_exp"]
    fig = Figure(figsize=(6.4, 4.8), layout="constrained")
    ax = fig.add_subplot()
    ax.scatter(
        pairs.reduction,
        pairs.unit_mass_increase,
        s=3,
        alpha=0.05,
        color="tab:blue",
        rasterized=True,
        label=f"compatible maxon pairs ({len(pairs)})",
    )
    # median per stage count, to show the trend under the cloud
    for n in np.unique(pairs.stages):
        sel = pairs.stages == n
        label = "median per stage count" if n == pairs.stages.min() else None
        ax.plot(
            np.median(pairs.reduction[sel]),
            np.median(pairs.unit_mass_increase[sel]),
            "o",
            color="navy",
            ms=7,
            mec="w",
            label=label,
        )
    gs = np.geomspace(pairs.reduction.min(), pairs.reduction.max(), 100)
    text = f"refit $(g_p/{ref.factor:.4g})^{{{exp.factor:.3f}}}$ (R²log {exp.r2_log:.2f})"
    ax.plot(gs, (gs / ref.factor) ** exp.factor, "k-", lw=2, label=text)
    ax.plot(gs, (gs / ref.paper) ** exp.paper, "r--", lw=2, label="paper $(g_p/124.6)^{1/5}$")
    _log_axes(
        ax,
        xlabel="reduction ratio $g_p$",
        ylabel="unit mass increase $m_g / m_m$",
        title="Fig. 14: gearhead mass relative to motor mass, eq. (54)",
    )
    legend = ax.legend(fontsize=8, loc="upper left")
    handle = legend.legend_handles[0]
    if handle is not None:
        handle.set_alpha(1.0)
    return fig


def _design_map(
    quantity: str,
    hip_torque: float,
    hip_speed: float,
    *,
    target_mass: float,
    factors: ScalingFactors | str,
    rho: float,
    pairs: DrivePairs | None,
    limits: DriveLimits | str,
    size_range: tuple[float, float] | None,
    reduction_range: tuple[float, float] | None,
    n: int,
) -> Figure:
    f = get_factors(factors)
    limits = check_member("limits", limits, DriveLimits)
    pairs = combine() if pairs is None else pairs
    if size_range is None:
        size_range = (pairs.motor_size_m.min() / 1.2, pairs.motor_size_m.max() * 1.2)
    if reduction_range is None:
        reduction_range = (1.0, pairs.reduction.max() * 1.2)
    s = np.geomspace(*size_range, n)
    gp = np.geomspace(*reduction_range, n)
    S, GP = np.meshgrid(s, gp)
    # r, p, j do not enter M or m_p; any valid values will do
    common = dict(hip_torque=hip_torque, hip_speed=hip_speed, r=20.0, p=0.75, j=1.0, rho=rho)
    cont = size(target_mass, f.rho_m * S**3, S, GP, factors=f, **common)
    disc = size_pairs(pairs, target_mass, factors=f, limits=limits, **common)
    if quantity == "mass_ratio":
        zc, zd, label = cont.mass_ratio, disc.mass_ratio, "max mass ratio M"
        good_c, good_d = zc > 0, zd > 0
        norm: Normalize = LogNorm(vmin=max(np.nanmin(zc), 1.0), vmax=np.nanmax(zc))
    else:
        # above the target mass only where the speed limit made the robot heavier (eq. 49)
        zc, zd, label = cont.payload, disc.payload, "max payload $m_p$ (kg)"
        good_c, good_d = zc >= 0, zd >= 0
        norm = Normalize(vmin=0.0, vmax=target_mass)
    bad_c = (cont.payload < 0) & np.isfinite(zc)
    fig = Figure(figsize=(11, 4.6), layout="constrained")
    left, right = fig.subplots(1, 2, sharex=True, sharey=True)
    mesh = left.pcolormesh(
        S * 1e3,
        GP,
        np.where(good_c & ~bad_c, zc, np.nan),
        norm=norm,
        cmap="viridis",
        shading="auto",
    )
    left.contourf(
        S * 1e3, GP, bad_c.astype(float), levels=[0.5, 1.5], colors="none", hatches=["///"]
    )
    for flag, color, text in (
        (cont.speed_limited, "orange", "gearhead speed"),
        (cont.thermal_limited, "r", "thermal"),
    ):
        if flag.any() and not flag.all():
            left.contour(
                S * 1e3, GP, flag.astype(float), levels=[0.5], colors=color, linewidths=1.5
            )
            left.plot([], [], color=color, label=f"{text} limit boundary")
    left.plot([], [], " ", label="hatched: payload < 0")
    left.set_title(f"continuous: $m_m = \\rho_m s_m^3$, {f.name} factors")
    ok = good_d & (disc.payload >= 0)
    bad, shown = _on_top(pairs, ~ok), _on_top(pairs, ok)  # the markers one sees
    right.scatter(
        pairs.motor_size_m[bad] * 1e3,
        pairs.reduction[bad],
        s=8,
        marker="x",
        color="0.6",
        label=f"payload < 0 ({(~ok).sum()})",
    )
    right.scatter(
        pairs.motor_size_m[shown] * 1e3,
        pairs.reduction[shown],
        c=zd[shown],
        norm=norm,
        cmap="viridis",
        s=14,
        edgecolors="k",
        linewidths=0.2,
        label=f"feasible pairs ({ok.sum()})",
    )
    right.set_title(f"catalogue pairs ({len(pairs)}), limits from {limits}")
    for ax in (left, right):
        ax.set(
            xscale="log",
            yscale="log",
            xlabel="motor size $s_m$ (mm)",
            xlim=np.array(size_range) * 1e3,
            ylim=reduction_range,
        )
        _plain_log(ax.xaxis)
        ax.legend(fontsize=7, loc="upper right", framealpha=0.9)
    left.set_ylabel("reduction $g_p$")
    extend = "max" if quantity == "payload" else "neither"
    fig.colorbar(mesh, ax=[left, right], label=label, extend=extend)
    fig.suptitle(
        f"m = {target_mass:g} kg, τ* = {hip_torque:g}, ω* = {hip_speed:g}, ρ = {rho:g} kg/m³"
    )
    return fig


def _on_top(pairs: DrivePairs, rows: np.ndarray) -> np.ndarray:
    """The indices of ``rows`` (a mask over the pairs) whose marker is drawn last at its point
    (motor size, reduction), in their order: the others would lie under an identical marker
    (many pairs share a motor and a ratio): the same points and colours, each drawn once (their
    stacked edges no longer darken), 25 % less rendering for the report's Figs. 15 and 16."""
    idx = np.flatnonzero(rows)
    points = np.stack([pairs.motor_size_m[idx], pairs.reduction[idx]], axis=1)
    _, first_from_end = np.unique(points[::-1], axis=0, return_index=True)
    return idx[np.sort(len(idx) - 1 - first_from_end)]


def fig15_mass_ratio(hip_torque: float, hip_speed: float, **kwargs) -> Figure:
    """Fig. 15: max mass ratio over motor size x reduction (continuous map and catalogue pairs).

    Keywords: ``target_mass`` (10 kg), ``factors`` ("paper"), ``rho`` (224.2), ``pairs``
    (compatible shipped pairs), ``limits`` (DriveLimits.FACTORS), ``size_range`` (m) and
    ``reduction_range`` (default: the pairs' span), ``n`` (grid points per axis). The payload
    colour scale stops at the target mass: larger payloads occur only where the gearhead speed
    limit lengthened the legs and eq. (49) made the robot heavier than the target."""
    return _design_map("mass_ratio", hip_torque, hip_speed, **_map_defaults(kwargs))


def fig16_payload(hip_torque: float, hip_speed: float, **kwargs) -> Figure:
    """Fig. 16: payload over motor size x reduction (continuous map and catalogue pairs);
    keywords as :func:`fig15_mass_ratio`."""
    return _design_map("payload", hip_torque, hip_speed, **_map_defaults(kwargs))


def _map_defaults(kwargs: dict) -> dict:
    d = dict(
        target_mass=10.0,
        factors="paper",
        rho=PAPER_BODY_DENSITY,
        pairs=None,
        limits=DriveLimits.FACTORS,
        size_range=None,
        reduction_range=None,
        n=200,
    )
    unknown = set(kwargs) - set(d)
    if unknown:
        raise TypeError(f"unknown keyword(s) {', '.join(sorted(unknown))}; allowed: {', '.join(d)}")
    d.update(kwargs)
    return d


def _universal_curve(ax, top: float) -> None:
    """The feasible triangle under the universal motor line speed + torque = 1, eq. (46)."""
    ax.fill_between([0, 1], [1, 0], color="tab:green", alpha=0.08, label="feasible")
    ax.plot([0, 1], [1, 0], "k-", lw=2, label="universal motor curve: speed + torque = 1")
    ax.set(
        xlim=(0, top),
        ylim=(0, top),
        aspect="equal",
        xlabel=r"torque term $M L \tau^* / (i_g n_g \tau^*_{stall})$",
        ylabel=r"speed term $i_g \omega^* / (\omega^*_o \sqrt{L})$",
    )
    ax.grid(True, alpha=0.3)


def plot_motor_load(points, froude=None, *, title: str | None = None) -> Figure:
    """Dimensionless load points under the universal motor line speed + torque = 1 (Fig. 12).

    ``points``: a :class:`MotorLoad`, a pair ``(speed_terms, torque_terms)`` or an (n, 2) array of
    (speed term, torque term); ``froude`` colours the points (colorbar)."""
    if isinstance(points, MotorLoad):
        speed, torque = np.ravel(points.speed_term), np.ravel(points.torque_term)
    else:
        arr = np.asarray(points, dtype=float)
        if arr.ndim == 2 and arr.shape[1] == 2 and arr.shape[0] != 2:
            arr = arr.T
        speed, torque = np.ravel(arr[0]), np.ravel(arr[1])
    fig = Figure(figsize=(5.6, 4.8), layout="constrained")
    ax = fig.add_subplot()
    top = max(1.1, float(np.nanmax(np.r_[speed, torque], initial=0)) * 1.1)
    _universal_curve(ax, top)
    if froude is None:
        ax.scatter(torque, speed, s=30, color="tab:blue", edgecolors="k", zorder=3)
    else:
        sc = ax.scatter(
            torque, speed, c=np.ravel(froude), cmap="plasma", s=30, edgecolors="k", zorder=3
        )
        fig.colorbar(sc, ax=ax, label="Froude number Fr")
    ax.set_title(title or "Universal motor-load curve, eq. (46)")
    ax.legend(fontsize=8, loc="upper right")
    return fig


FIG12_LENGTHS = (5.0, 10.0, 20.0, 40.0)
FIG12_MASSES = (25.0, 50.0, 100.0, 200.0)
_MARKERS = ("o", "s", "^", "D", "v", "P", "X", "h", "<", ">")


def _ratios(name: str, values) -> np.ndarray:
    try:
        x = np.array(values, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ParameterError(f"{name} = {values!r} is not a number (or list of numbers)") from None
    if x.size == 0 or x.size > len(_MARKERS):
        raise ParameterError(f"{name} = {values!r} is invalid: give 1 to {len(_MARKERS)} values")
    bad = ~(np.isfinite(x) & (x > 0))
    if bad.any():
        raise ParameterError(f"{name} = {float(x[bad][0])!r} is invalid: it must be finite and > 0")
    return x


def _gait_title(demand: GaitDemand, factors: ScalingFactors) -> str:
    sh, lo = demand.shape, demand.losses
    gait = "pronk" if demand.pitch_rate == 0 else "bound"
    return (
        f"r = {sh.r:g}, p = {sh.p:g}, j = {sh.j:g}, y* = {demand.apex_height:g}, "
        rf"$\dot\theta^*$ = {demand.pitch_rate:g} ({gait})"
        "\n"
        f"losses b* = {lo.leg_damping:g}, f_c* = {lo.coulomb:g}, r_g = {lo.ground_stiffness:g},"
        f" τ_g* = {lo.ground_time_constant:g}; {factors.name} factors "
        f"ω_o* = {np.ravel(factors.omega_o)[0]:.4g}, "
        f"τ_stall* = {np.ravel(factors.tau_stall)[0]:.4g}"
    )


def fig12_motor_load(
    demand: GaitDemand,
    lengths=FIG12_LENGTHS,
    masses=FIG12_MASSES,
    *,
    mass_ratio: float = 50.0,
    length_ratio: float = 10.0,
    reduction: float = TABLE4_REDUCTION,
    efficiency: float | None = None,
    factors: ScalingFactors | str = defaults.FACTORS,
    zoom: bool = True,
) -> Figure:
    """Fig. 12: the universal motor curve and the load curves of a gait over the Froude number.

    ``demand``: a :class:`quadbound.drive.GaitDemand` (:func:`quadbound.drive.gait_demand`). Upper
    panel: one load curve per length ratio L in ``lengths`` at the fixed ``mass_ratio`` M; lower
    panel: one per mass ratio in ``masses`` at the fixed ``length_ratio``. The points are
    :meth:`GaitDemand.load` (eq. 46 as :func:`motor_load` computes it) for the gearhead
    ``reduction`` i_g and ``efficiency`` n_g (default exp(-C2 N) as in :func:`size`); markers are
    coloured by the Froude number. ``zoom``: an inset magnifies the load points when they all lie
    in a small corner of the feasible triangle. Froude numbers without a gait are left out and
    counted in the title."""
    if not isinstance(demand, GaitDemand):
        raise ParameterError(
            f"demand = {type(demand).__name__} is invalid: it must be a GaitDemand "
            "(quadbound.drive.gait_demand)"
        )
    if not demand.ok.any():
        raise ParameterError(
            "the demand has no Froude number with a gait: " + "; ".join(demand.failures())
        )
    L = _ratios("lengths", lengths)
    M = _ratios("masses", masses)
    m_fixed = float(_ratios("mass_ratio", mass_ratio)[0])
    l_fixed = float(_ratios("length_ratio", length_ratio)[0])
    f = get_factors(factors)
    i_g = check_positive("reduction", reduction)
    n_g = float(gearhead_efficiency(i_g, efficiency=efficiency, factors=f))
    ok = demand.ok
    fr = demand.froude[ok]
    norm = Normalize(vmin=fr.min(), vmax=fr.max() if fr.max() > fr.min() else fr.min() + 1.0)
    panels = (
        (
            "L",
            L,
            demand.load(L[:, None], m_fixed, i_g, efficiency=n_g, factors=f),
            f"increasing length ratio L, M = {m_fixed:g}",
        ),
        (
            "M",
            M,
            demand.load(l_fixed, M[:, None], i_g, efficiency=n_g, factors=f),
            f"increasing mass ratio M, L = {l_fixed:g}",
        ),
    )
    fig = Figure(figsize=(7.6, 11.0), layout="constrained")
    axes = fig.subplots(2, 1)
    for ax, (symbol, values, load, text) in zip(axes, panels, strict=True):
        speed, torque = load.speed_term[:, ok], load.torque_term[:, ok]
        _universal_curve(ax, 1.05)
        targets = [ax]
        span = float(max(speed.max(), torque.max()))
        if zoom and span < 0.45:
            inset = ax.inset_axes([0.42, 0.42, 0.56, 0.56])
            top = span * 1.08
            inset.plot([0, 1], [1, 0], "k-", lw=2)
            inset.set(xlim=(0, top), ylim=(0, top), aspect="equal")
            inset.grid(True, alpha=0.3)
            inset.tick_params(labelsize=7)
            ax.indicate_inset_zoom(inset, edgecolor="0.4")
            targets.append(inset)
        for k, v in enumerate(values):
            for t in targets:
                t.plot(torque[k], speed[k], "-", color="0.55", lw=0.8, zorder=2)
                sc = t.scatter(
                    torque[k],
                    speed[k],
                    c=fr,
                    cmap="plasma",
                    norm=norm,
                    s=34,
                    marker=_MARKERS[k],
                    edgecolors="k",
                    linewidths=0.6,
                    zorder=3,
                )
            ax.scatter(
                [],
                [],
                marker=_MARKERS[k],
                facecolors="w",
                edgecolors="k",
                label=f"{symbol} = {v:g}",
            )
        ax.legend(fontsize=8, loc="lower right", framealpha=0.95)
        ax.set_title(f"{text}, $i_g$ = {i_g:g}, $n_g$ = {n_g:.3g}", fontsize=10)
        fig.colorbar(sc, ax=ax, label="Froude number Fr", shrink=0.85)
    missing = (~ok).sum()
    note = f"; {missing} of {len(ok)} Froude numbers without a gait" if missing else ""
    fig.suptitle(
        f"Fig. 12: universal motor curve and load curves, Fr = {fr.min():g} to "
        f"{fr.max():g}{note}\n{_gait_title(demand, f)}",
        fontsize=9,
    )
    return fig
