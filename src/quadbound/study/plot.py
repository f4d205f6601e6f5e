"""The paper's study figures: cost heatmaps with their optima, and the locus of optima.

Section 7: "the filled (white) stars denote the optimal value of the variable that lies in the
horizontal axis for a given value of the variable in the vertical axis, while the hollow (black)
stars represent the global minimum of the criterion"; the non-participating parameters are
given in the title.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ParameterError
from .parameters import OUTPUTS, PARAMETERS

COST_VARIABLES = ("mechanical_cost", "ground_cost", "cost_of_locomotion")
PANEL_TITLES = {
    "mechanical_cost": "mechanical cost of locomotion",
    "ground_cost": "ground cost of locomotion",
    "cost_of_locomotion": "overall cost of locomotion",
}

# the marks: the row minima (filled white stars), the global minimum (a hollow black star, its
# size and edge width per figure), the failed or missing points (hatched grey)
_ROW_MINIMUM: dict[str, Any] = {
    "ls": "none",
    "marker": "*",
    "ms": 9,
    "mfc": "white",
    "mec": "black",
    "mew": 0.5,
}
_GLOBAL_MINIMUM: dict[str, Any] = {"ls": "none", "marker": "*", "mfc": "none", "mec": "black"}
_MISSING: dict[str, Any] = {"facecolor": "0.85", "hatch": "///", "edgecolor": "0.6"}


@dataclass(frozen=True)
class Optima:
    """Optima of ``variable`` over ``x`` for each value of ``y``, and its global minimum.

    ``x_opt[i]`` and ``value[i]`` belong to ``y_values[i]`` (NaN where no point of that row is
    ok); the global minimum is at (``global_x``, ``global_y``). Only points with status 0 and a
    finite value count; ties go to the smallest x.
    """

    variable: str
    x: str
    y: str | None
    y_values: np.ndarray
    x_opt: np.ndarray
    value: np.ndarray
    global_x: float
    global_y: float
    global_value: float

    def to_dict(self) -> dict:
        return {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in vars(self).items()}

    def to_xarray(self):
        import xarray as xr

        dim = self.y or "row"
        return xr.Dataset(
            {
                f"{self.x}_opt": ((dim,), self.x_opt),
                f"{self.variable}_min": ((dim,), self.value),
            },
            coords={dim: self.y_values} if self.y else {},
            attrs={
                "variable": self.variable,
                "global_x": self.global_x,
                "global_y": self.global_y,
                "global_value": self.global_value,
            },
        )


def _valid(ds, var: str):
    if var not in ds:
        known = [v for v in ds.data_vars if v != "status"]
        raise ParameterError(f"variable '{var}' is not in the dataset (it has: {', '.join(known)})")
    values = ds[var]
    if "status" in ds:
        values = values.where(ds["status"] == 0)
    return values.where(np.isfinite(values))


def _check_dims(ds, x, y):
    dims = list(ds["status"].dims if "status" in ds else ds.dims)
    if x is None and y is None:
        if len(dims) == 1:
            return dims[0], None
        if len(dims) == 2:
            return dims[1], dims[0]
    for name in (x, y):
        if name is not None and name not in dims:
            raise ParameterError(f"'{name}' is not a dimension of the dataset ({', '.join(dims)})")
    if x is not None and x == y:
        raise ParameterError(f"x and y must differ (both are '{x}')")
    if x is None:
        rest = [d for d in dims if d != y]
        x = rest[-1] if rest else None
    if y is None and len(dims) > 1:
        rest = [d for d in dims if d != x]
        y = rest[-1] if rest else None
    extra = [d for d in dims if d not in (x, y)]
    if extra:
        raise ParameterError(
            f"the dataset has more dimensions than x and y: select {', '.join(extra)} first "
            f"(e.g. ds.sel({extra[0]}=...))"
        )
    return x, y


def optima(ds, var: str = "cost_of_locomotion", x: str | None = None, y: str | None = None):
    """The optimum (minimum) of ``var`` over ``x`` for each ``y``, and the global minimum.

    Defaults follow xarray's 2-d plots: x is the last dimension, y the first.
    """
    x, y = _check_dims(ds, x, y)
    values = _valid(ds, var)
    xv = np.asarray(ds[x].values, float)
    if y is None:
        data = values.transpose(x).values[None, :]
        yv = np.array([np.nan])
    else:
        data = values.transpose(y, x).values
        yv = np.asarray(ds[y].values, float)
    any_ok = np.isfinite(data).any(axis=1)
    filled = np.where(np.isfinite(data), data, np.inf)
    arg = np.argmin(filled, axis=1)
    x_opt = np.where(any_ok, xv[arg], np.nan)
    row_min = np.where(any_ok, filled[np.arange(len(yv)), arg], np.nan)
    if any_ok.any():
        flat = int(np.argmin(filled))
        iy, ix = np.unravel_index(flat, filled.shape)
        gx, gy, gv = float(xv[ix]), float(yv[iy]), float(filled[iy, ix])
    else:
        gx = gy = gv = math.nan
    return Optima(var, x, y, yv if y else np.array([]), x_opt, row_min, gx, gy, gv)


def _edges(v: np.ndarray) -> np.ndarray:
    v = np.asarray(v, float)
    if v.size == 1:
        half = 0.5 * (abs(v[0]) * 0.05 or 0.5)
        return np.array([v[0] - half, v[0] + half])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])


def _symbol(name: str | None) -> str:
    p = PARAMETERS.get(name) if name is not None else None
    return p.symbol if p is not None else str(name)


def _label(name: str) -> str:
    p = PARAMETERS.get(name)
    return p.label if p is not None else name


def _var_title(var: str) -> str:
    if var in PANEL_TITLES:
        return PANEL_TITLES[var]
    o = OUTPUTS.get(var)
    return o.long_name if o else var


def fixed_items(ds, exclude=()) -> list[str]:
    """['$p$ = 0.6', ...] from the dataset's attrs (the non-participating parameters)."""
    names = ds.attrs.get("fixed_parameters")
    if names is None:
        names = [n for n in PARAMETERS if n in ds.attrs]
    parts = []
    for n in names:
        if n in exclude or n not in ds.attrs:
            continue
        sym = PARAMETERS[n].symbol if n in PARAMETERS else n
        parts.append(f"{sym} = {float(ds.attrs[n]):.4g}")
    return parts


def _title(ds, head: str | None, exclude=(), per_line: int = 8) -> str:
    items = fixed_items(ds, exclude)
    lines = [head] if head else []
    if items:
        n_lines = math.ceil(len(items) / per_line)
        size = math.ceil(len(items) / n_lines)
        lines += [", ".join(items[i : i + size]) for i in range(0, len(items), size)]
    evaluator = ds.attrs.get("evaluator")
    if evaluator and "toy" in evaluator:
        lines.append("(toy evaluator: an analytic stand-in, not the gait model)")
    return "\n".join(lines)


def plot_study(
    ds,
    variables=COST_VARIABLES,
    x: str | None = None,
    y: str | None = None,
    *,
    title: str | None = None,
    cmap: str = "viridis",
    stars: bool = True,
    missing: str = "no gait / not computed",
):
    """A figure with one heatmap per variable (default: mechanical, ground and overall cost of
    locomotion side by side), as in the paper's figures 3 to 9.

    x is the horizontal variable (default: the last dimension), y the vertical one (default: the
    first). Filled white stars: the minimum over x for each y; hollow black star: the global
    minimum (``stars=False`` leaves them out); failed or missing points are hatched grey (the
    legend's ``missing`` says what they are). Fixed
    parameters go in the title. A one-dimensional sweep gives line plots with the minimum marked.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.artist import Artist
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch, Rectangle

    if isinstance(variables, str):
        variables = (variables,)
    variables = tuple(variables)
    if not variables:
        raise ParameterError("plot_study: give at least one variable")
    x, y = _check_dims(ds, x, y)
    results = [(v, optima(ds, v, x, y)) for v in variables]
    n = len(variables)
    fig, axes = plt.subplots(
        1, n, figsize=(4.6 * n + 0.6, 4.4), squeeze=False, layout="constrained"
    )
    axes = axes[0]
    any_failed = False
    xv = np.asarray(ds[x].values, float)
    for ax, (var, opt) in zip(axes, results, strict=True):
        values = _valid(ds, var)
        if y is None:
            data = values.transpose(x).values
            any_failed |= bool((~np.isfinite(data)).any())
            ax.plot(xv, data, "-", color="C0")
            for xf in xv[~np.isfinite(data)]:
                ax.axvspan(
                    *_edges(xv)[[np.searchsorted(xv, xf), np.searchsorted(xv, xf) + 1]],
                    **_MISSING,
                    lw=0,
                )
            if stars and np.isfinite(opt.global_value):
                ax.plot([opt.global_x], [opt.global_value], **_GLOBAL_MINIMUM, ms=15, mew=1.4)
            ax.set_xlabel(_label(x))
            ax.set_ylabel(_var_title(var))
            ax.set_title(_var_title(var), fontsize=10)
            continue
        data = values.transpose(y, x).values
        yv = np.asarray(ds[y].values, float)
        xe, ye = _edges(xv), _edges(yv)
        failed = ~np.isfinite(data)
        any_failed |= bool(failed.any())
        ax.add_patch(
            Rectangle(
                (xe[0], ye[0]),
                xe[-1] - xe[0],
                ye[-1] - ye[0],
                **_MISSING,
                lw=0,
                zorder=0,
            )
        )
        mesh = ax.pcolormesh(xe, ye, np.ma.masked_invalid(data), cmap=cmap, zorder=1)
        if not failed.all():  # (no colour scale when nothing succeeded)
            cb = fig.colorbar(mesh, ax=ax, shrink=0.9)
            units = OUTPUTS[var].units if var in OUTPUTS else ""
            cb.set_label(units if units not in ("", "1") else "")
        ok = np.isfinite(opt.x_opt)
        if stars and ok.any():  # (an empty unclipped line would upset the layout)
            ax.plot(opt.x_opt[ok], opt.y_values[ok], **_ROW_MINIMUM, zorder=3, clip_on=False)
        if stars and np.isfinite(opt.global_value):
            ax.plot(
                [opt.global_x],
                [opt.global_y],
                **_GLOBAL_MINIMUM,
                ms=17,
                mew=1.5,
                zorder=4,
                clip_on=False,
            )
        ax.set_xlim(xe[0], xe[-1])
        ax.set_ylim(ye[0], ye[-1])
        ax.set_xlabel(_label(x))
        ax.set_ylabel(_label(y))
        ax.set_title(_var_title(var), fontsize=10)
    handles: list[Artist] = [
        Line2D(
            [],
            [],
            **_ROW_MINIMUM,
            label=f"minimum over {_symbol(x)} for each {_symbol(y)}" if y else "minimum",
        ),
        Line2D([], [], **_GLOBAL_MINIMUM, ms=13, mew=1.4, label="global minimum"),
    ]
    if y is None:
        handles = handles[1:]
    if not stars or all(np.isnan(opt.global_value) for _, opt in results):
        handles = []
    if any_failed:
        handles.append(Patch(**_MISSING, label=missing))
    if handles:
        fig.legend(
            handles=handles,
            loc="outside lower center",
            ncols=len(handles),
            fontsize=9,
            frameon=False,
        )
    fig.suptitle(_title(ds, title), fontsize=10)
    return fig


def plot_locus(
    ds,
    var: str = "cost_of_locomotion",
    x: str = "r",
    y: str = "ground_stiffness",
    line: str = "leg_damping",
    *,
    title: str | None = None,
):
    """The locus of the optima (the white stars of :func:`plot_study`) for each value of
    ``line``: the minimum of ``var`` over ``x`` for each ``y``, one curve per ``line`` value, in
    the (x, y) plane. With the defaults this is the paper's Fig. 5: the optimal leg stiffness
    for each ground stiffness, for several leg friction coefficients b*."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    for name in (x, y, line):
        if name not in ds.dims:
            raise ParameterError(
                f"'{name}' is not a dimension of the dataset ({', '.join(ds.dims)})"
            )
    extra = [d for d in ds["status"].dims if d not in (x, y, line)]
    if extra:
        raise ParameterError(f"select {', '.join(extra)} first: the locus needs x, y and line only")
    fig, ax = plt.subplots(figsize=(6.0, 4.8), layout="constrained")
    values = ds[line].values
    colours = plt.cm.plasma(np.linspace(0.05, 0.85, len(values)))
    for value, colour in zip(values, colours, strict=True):
        opt = optima(ds.sel({line: value}), var, x, y)
        ok = np.isfinite(opt.x_opt)
        sym = PARAMETERS[line].symbol if line in PARAMETERS else line
        ax.plot(
            opt.x_opt[ok], opt.y_values[ok], "-o", ms=3, color=colour, label=f"{sym} = {value:.3g}"
        )
    ax.set_xlim(float(ds[x].min()), float(ds[x].max()))
    ax.set_ylim(float(ds[y].min()), float(ds[y].max()))
    ax.set_xlabel(f"optimal {_label(x)}")
    ax.set_ylabel(_label(y))
    ax.legend(
        title=f"minimum of the {_var_title(var)}\nover {_symbol(x)} for each {_symbol(y)}",
        fontsize=9,
        title_fontsize=9,
        loc="best",
    )
    ax.grid(alpha=0.3)
    fig.suptitle(_title(ds, title, exclude=(line,)), fontsize=10)
    return fig
