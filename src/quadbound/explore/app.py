"""The explorer's shell: one page per browser session (tabs: gait, map, design) and the server.

Panel (HoloViz) on a Bokeh server: the sliders and figures are Bokeh models whose
ColumnDataSources the server refills after each solve, so only the changed data crosses the
websocket, and xarray / numpy arrays go straight in. The server binds 127.0.0.1 unless a host
is given explicitly.
"""

from __future__ import annotations

import logging
import math
import socket
from pathlib import Path

import panel as pn

from quadbound.errors import ParameterError
from quadbound.model import Shape

from .gait_view import GaitView
from .hosts import LOOPBACK, check_port, is_loopback
from .solve import START, solve_gait

TITLE = "quadbound explore"


class Explorer:
    """One session's page. ``store``: a sweep store (map view); ``design``: a design folder."""

    def __init__(self, store: Path | None = None, design: Path | None = None):
        from .design_view import DesignView
        from .map_view import MapView

        self.robot = None  # (mass kg, leg length m) of the design's robot: SI axes
        self.si = pn.widgets.Checkbox(
            name="SI units (the design's robot)", value=True, visible=design is not None
        )
        self.design = DesignView(design, self._load_design) if design is not None else None
        # with a design the gait view opens at its optimum, in its robot's units
        opening = self.design.optimum() if self.design is not None else None
        self.gait = GaitView(self._robot_of, opening[0] if opening else None)
        self.si.param.watch(lambda _: self.gait.update(self.gait.inputs.values()), "value")
        tabs = [("Gait", pn.Column(self.si, self.gait.layout(), sizing_mode="stretch_width"))]
        self.map = MapView(store, self.load) if store is not None else None
        if self.map is not None:
            tabs.append(("Map", self.map.layout()))
        if self.design is not None:
            s = self.design.sheet
            self.robot = (float(s["robot_mass"]), float(s["leg_length"]))
            tabs.append(("Design", self.design.layout()))
        self.tabs = pn.Tabs(*tabs, dynamic=False, sizing_mode="stretch_width")
        # the first gait goes out with the page
        self.gait.update(self.gait.inputs.values(), opening[1] if opening else None)
        if pn.state.curdoc is not None:  # and its animation starts once the page is up
            pn.state.curdoc.js_on_event("document_ready", self.gait.figures.animate)

    def _robot_of(self, shape: Shape):
        if self.robot is None or not self.si.value:
            return None
        return shape.robot(*self.robot)

    def load(self, values: dict, guess=None) -> None:
        """Open a gait (a map cell) in the gait view."""
        self.tabs.active = 0
        self.gait.load(values, guess)

    def _load_design(self, values: dict, guess, leg_length) -> None:
        if leg_length is not None and self.robot is not None:
            self.robot = (self.robot[0], leg_length)
        self.load(values, guess)

    def page(self):
        header = pn.pane.Markdown(
            f"## {TITLE}: the passive gaits of the bounding template, live",
            margin=(0, 10),
        )
        return pn.Column(header, self.tabs, sizing_mode="stretch_width")


def check_inputs(store: Path | None, design: Path | None) -> None:
    """Open the store and the design once before serving: a bad path is one error line."""
    from quadbound.design.evaluations import read_evaluations
    from quadbound.study import open_sweep

    if store is not None:
        from .map_view import map_dims

        map_dims(open_sweep(store), store)
    if design is not None:
        if not (Path(design) / "design.json").is_file():
            raise ParameterError(f"--design {design} holds no design.json (run quadbound design)")
        read_evaluations(design)


def serve(
    port: int = 5006,
    *,
    store: Path | None = None,
    design: Path | None = None,
    host: str = LOOPBACK,
    show: bool = True,
    ready=None,
):
    """Serve the explorer on ``host:port`` until interrupted (a new page per session).

    ``ready(url)`` is called once the server listens. Warms the solver first so that the first
    page does not wait for the compiled code to load.
    """
    port = check_port(port)
    check_inputs(store, design)
    snap = solve_gait(START)  # loads the compiled kernels from numba's cache
    if snap.fixed_point is None or not math.isfinite(snap.fixed_point.residual):
        raise RuntimeError(f"the start gait failed: {snap.message}")
    if port == 0:
        with socket.socket() as s:
            s.bind((host if host != "localhost" else LOOPBACK, 0))
            port = s.getsockname()[1]
    logging.getLogger("bokeh").setLevel(logging.WARNING)
    origins = [f"{host}:{port}"] + (
        [f"localhost:{port}", f"127.0.0.1:{port}"] if is_loopback(host) else []
    )
    server = pn.serve(
        {"/": lambda: Explorer(store, design).page()},
        port=port,
        address=host,
        websocket_origin=origins,
        show=False,
        start=False,
        title=TITLE,
        verbose=False,
    )
    server.start()
    url = f"http://{host if ':' not in host else f'[{host}]'}:{port}/"
    if ready is not None:
        ready(url)
    if show:
        server.io_loop.add_callback(server.show, "/")
    server.io_loop.start()
