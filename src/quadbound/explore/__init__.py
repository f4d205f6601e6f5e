"""The interactive explorer (``quadbound explore``): a local web page on a Panel/Bokeh server.

Views: the gait (inputs, the live passive gait, its stride, multipliers, cost and hip demand),
the map (a sweep store's heatmaps; a click opens that gait) and the design (the P.I. landscape
and the Pareto front re-ranked live, the chosen drive against its limits). ``solve_gait`` is the
page's computation without the page.
"""

from .solve import GaitSnapshot, solve_gait

__all__ = ["GaitSnapshot", "serve", "solve_gait"]


def __getattr__(name: str):
    if name == "serve":
        from .app import serve

        return serve
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
