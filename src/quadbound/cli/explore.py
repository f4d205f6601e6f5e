"""``quadbound explore``: the interactive explorer in the browser.

Exit codes: 0 when stopped (Ctrl-C), 2 bad input (a missing store or design folder, a bad port:
one ``error: ...`` line).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ..explore.hosts import LOOPBACK, is_loopback


def explore(
    *,
    port: Annotated[int, typer.Option(help="port to serve on (0: a free one)")] = 5006,
    store: Annotated[
        Path | None, typer.Option(help="a sweep store, X.zarr (quadbound sweep): the map view")
    ] = None,
    design: Annotated[
        Path | None,
        typer.Option(help="a design folder (quadbound design --out DIR): the design view"),
    ] = None,
    host: Annotated[
        str,
        typer.Option(help="address to bind; anything but loopback exposes the explorer"),
    ] = LOOPBACK,
    show: Annotated[
        bool, typer.Option("--show/--no-show", help="open the page in the browser")
    ] = True,
):
    """Explore the template in the browser: live gaits, sweep maps and a design's trade-offs.

    Serves a local web page (127.0.0.1 unless --host is given) and opens it. The gait view solves
    the passive gait on every slider move; --store adds a sweep store's heatmaps (a click opens
    that gait), --design a design folder's P.I. landscape and Pareto front, re-ranked live.
    """
    if design is None and Path("out/design/evaluations.zarr").exists():
        design = Path("out/design")  # the last design run
    if not is_loopback(host):
        typer.echo(
            f"warning: --host {host} exposes the explorer to every machine that reaches this "
            "address; it has no authentication",
            err=True,
        )

    def ready(url: str) -> None:
        typer.echo(f"quadbound explore: serving {url} (Ctrl-C stops)", err=True)

    from ..explore.app import serve  # (panel loads only for this command)

    try:
        serve(port, store=store, design=design, host=host, show=show, ready=ready)
    except KeyboardInterrupt:
        typer.echo("stopped", err=True)
