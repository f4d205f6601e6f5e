"""The studies of the paper's section 7 (figures 3 to 9), as data.

The paper gives each figure's varied pair and says the fixed ("non-participating") values are in
the figure titles, "fairly changed" from figure to figure; those titles are lost from the text we
have. The fixed values below are therefore our choice: representative values inside the ranges
the paper states (r 10-30, p 0.25-1.00, j 0.70-1.45, eq. 33; Froude number 0.6-2.4, section 9),
varied a little between figures as the paper does, and written in every figure's title. The
ranges of pitch rate (+-2, in rad per sqrt(l0/g)), ground stiffness (50-250) and leg friction
b* (0.05-0.2, i.e. damping ratios ~0.006-0.022 at r = 20 by eq. 17) are likewise our choice.

Orientation: the paper's white stars mark "the optimal value of the variable that lies in the
horizontal axis for a given value of the variable in the vertical axis"; its text reads which
optimum each figure shows (the optimal pitch rate is zero, Figs. 3, 7, 9; the optimal speed for
each stiffness lies on a steep line, Fig. 6; the optimal body length, Fig. 8; the optimal leg
stiffness moves right with b*, Figs. 4-5), and ``x`` (horizontal) is chosen accordingly.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError
from .plot import COST_VARIABLES, plot_locus, plot_study


@dataclass(frozen=True)
class Axis:
    """A varied parameter and its values."""

    name: str
    values: tuple[float, ...]

    @classmethod
    def span(cls, name: str, start: float, stop: float, count: int) -> Axis:
        return cls(name, tuple(float(v) for v in np.linspace(start, stop, count)))

    def with_count(self, count: int) -> Axis:
        """``count`` evenly spaced values over the same range; an axis whose values hold 0 (the
        pitch rate: 0 is the pronk) keeps 0, added as one more value when ``count`` misses it
        (an even count over -2..2 would otherwise take -0.1 or so for the pronk)."""
        lo, hi = self.values[0], self.values[-1]
        tiny = 1e-9 * (abs(hi - lo) or 1.0)
        values = [0.0 if abs(v) <= tiny else v for v in np.linspace(lo, hi, count)]
        if any(abs(v) <= tiny for v in self.values) and 0.0 not in values:
            values = sorted((*values, 0.0))
        return Axis(self.name, tuple(float(v) for v in values))

    @property
    def spec(self) -> str:
        """The CLI form, e.g. 'r=10:30:41' (a comma list when the values are not evenly spaced)."""
        v = np.asarray(self.values)
        if len(v) > 2 and np.allclose(v, np.linspace(v[0], v[-1], len(v)), rtol=0, atol=1e-12):
            return f"{self.name}={v[0]:g}:{v[-1]:g}:{len(v)}"
        return f"{self.name}=" + ",".join(f"{x:g}" for x in v)


@dataclass(frozen=True)
class StudyFigure:
    """One figure of section 7: a sweep over (``y``, ``x``) (and ``lines`` for a locus plot) with
    the ``fixed`` values, drawn as cost heatmaps or as the locus of the optima."""

    number: int
    caption: str  # the paper's caption
    x: Axis  # horizontal: the white stars give its optimum for each y
    y: Axis
    fixed: dict = field(default_factory=dict)
    lines: Axis | None = None  # one locus curve per value (Fig. 5)
    kind: str = "heatmap"  # or "locus"
    variables: tuple[str, ...] = COST_VARIABLES

    @property
    def name(self) -> str:
        return f"fig{self.number}"

    def grid(self, count: int | None = None) -> dict[str, np.ndarray]:
        """The sweep grid, outer to inner: (lines,) y, x; ``count`` resamples x and y."""
        if count is not None and (isinstance(count, bool) or count < 2):
            raise ParameterError(f"count = {count!r} is invalid: it must be an integer >= 2")
        axes = [self.y, self.x]
        if count is not None:
            axes = [a.with_count(count) for a in axes]
        if self.lines is not None:
            axes.insert(0, self.lines)
        return {a.name: np.asarray(a.values) for a in axes}

    @property
    def title(self) -> str:
        return f"Fig. {self.number}: {self.caption}"

    def plot(self, ds):
        if self.kind == "locus":
            return plot_locus(
                ds,
                "cost_of_locomotion",
                x=self.x.name,
                y=self.y.name,
                line=self.lines.name,
                title=self.title,
            )
        return plot_study(ds, self.variables, x=self.x.name, y=self.y.name, title=self.title)


_GROUND = {"coulomb": 0.0, "ground_time_constant": 0.01}
_FIG4_FIXED = {"p": 0.75, "j": 1.0, "apex_height": 1.2, "froude": 1.8, "pitch_rate": 0.0, **_GROUND}

FIGURES: dict[int, StudyFigure] = {
    f.number: f
    for f in (
        StudyFigure(
            3,
            "relative stiffness and pitch rate",
            x=Axis.span("pitch_rate", -2.0, 2.0, 41),
            y=Axis.span("r", 10.0, 30.0, 41),
            fixed={
                "p": 0.6,
                "j": 1.0,
                "apex_height": 1.2,
                "froude": 1.5,
                "leg_damping": 0.1,
                "ground_stiffness": 100.0,
                **_GROUND,
            },
        ),
        StudyFigure(
            4,
            "leg and ground relative stiffness (pronk)",
            x=Axis.span("r", 10.0, 30.0, 41),
            y=Axis.span("ground_stiffness", 50.0, 250.0, 41),
            fixed={**_FIG4_FIXED, "leg_damping": 0.1},
        ),
        StudyFigure(
            5,
            "leg friction b* and the locus of the optimal leg and ground stiffness (pronk)",
            x=Axis.span("r", 10.0, 30.0, 41),
            y=Axis.span("ground_stiffness", 50.0, 250.0, 21),
            lines=Axis("leg_damping", (0.05, 0.1, 0.15, 0.2)),
            fixed=dict(_FIG4_FIXED),
            kind="locus",
        ),
        StudyFigure(
            6,
            "relative stiffness and Froude number (pronk)",
            x=Axis.span("froude", 0.6, 2.4, 37),
            y=Axis.span("r", 10.0, 30.0, 41),
            fixed={
                "p": 0.6,
                "j": 1.0,
                "apex_height": 1.2,
                "pitch_rate": 0.0,
                "leg_damping": 0.1,
                "ground_stiffness": 150.0,
                **_GROUND,
            },
        ),
        StudyFigure(
            7,
            "half hip separation and pitch rate",
            x=Axis.span("pitch_rate", -2.0, 2.0, 41),
            y=Axis.span("p", 0.25, 1.0, 31),
            fixed={
                "r": 25.0,
                "j": 1.0,
                "apex_height": 1.2,
                "froude": 1.5,
                "leg_damping": 0.15,
                "ground_stiffness": 100.0,
                **_GROUND,
            },
        ),
        StudyFigure(
            8,
            "relative stiffness and half hip separation (pronk)",
            x=Axis.span("p", 0.25, 1.0, 31),
            y=Axis.span("r", 10.0, 30.0, 41),
            fixed={
                "j": 1.0,
                "apex_height": 1.2,
                "froude": 1.8,
                "pitch_rate": 0.0,
                "leg_damping": 0.1,
                "ground_stiffness": 120.0,
                **_GROUND,
            },
        ),
        StudyFigure(
            9,
            "pitch inertia and pitch rate",
            x=Axis.span("pitch_rate", -2.0, 2.0, 41),
            y=Axis.span("j", 0.70, 1.45, 31),
            fixed={
                "r": 20.0,
                "p": 0.6,
                "apex_height": 1.2,
                "froude": 1.5,
                "leg_damping": 0.1,
                "ground_stiffness": 100.0,
                **_GROUND,
            },
        ),
    )
}


def figure(number_or_name) -> StudyFigure:
    """The definition of a figure by number (3) or name ('fig3')."""
    key = str(number_or_name).lower().removeprefix("fig")
    try:
        return FIGURES[int(key)]
    except (ValueError, KeyError):
        known = ", ".join(f.name for f in FIGURES.values())
        raise ParameterError(
            f"there is no study figure '{number_or_name}' (known: {known})"
        ) from None
