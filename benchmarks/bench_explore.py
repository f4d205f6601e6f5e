"""Benchmark: the explorer in headless Chromium: slider change to the new gait drawn, first page.

Starts `quadbound explore --port 0 --no-show` (with --store / --design when given), opens the
page in Chromium through playwright and measures in the browser:

- slider to draw: a timestamp at the keydown that moves the r slider one step (the slider's
  own keyboard handling), and one at the second animation frame after the stride's data source
  changed (the figures have redrawn by then); the median and 90th percentile over ``--changes``
  steps (r walks up and back). The server's own solve time for each change (the page's status
  line) is the reference measured in the same run: the ratio latency / solve is what the page
  costs on top of the computation.
- reference: the same measurement on a bare page served in this process (one slider, one
  line of as many points as the stride, no solve), the floor of a Bokeh-server round trip on
  this machine at this moment (the 2 cores are shared); the ratio explorer / bare says what the
  explorer adds to it.
- first page load, warm: after one load (the server and the browser cache warm), each of
  ``--loads`` fresh pages timed from navigation to the gait's numbers on the page and the
  stride drawn.

Targets (issue 15): slider to draw < 300 ms median; the first page load < 5 s warm.

Run: uv run python benchmarks/bench_explore.py [--changes 20] [--loads 5] [--store X.zarr]
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import sys
import time
from pathlib import Path

from quadbound.explore.launch import start_server, stop_server

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from browser import CHROMIUM, CHROMIUM_ARGS  # noqa: E402

HOOK_JS = """() => {
  window.qbLatency = [];
  document.addEventListener('keydown', () => { window.qbKey = performance.now(); }, true);
  for (const doc of Bokeh.documents) {
    const m = doc.get_model_by_name('qb-trajectory');
    if (!m) continue;
    m.properties.data.change.connect(() => {
      const t0 = window.qbKey;
      requestAnimationFrame(() => requestAnimationFrame(() => {
        window.qbLatency.push(performance.now() - t0);
      }));
    });
    return true;
  }
  return false;
}"""
READY = ".qb-num[data-key=gamma_back]"


def _load(page, url: str, *, drawn: bool = True) -> float:
    t0 = time.perf_counter()
    page.goto(url, wait_until="load")
    page.wait_for_selector(READY, timeout=60_000)
    if drawn:
        page.wait_for_function(
            "() => Bokeh.documents.some(d => { const m = d.get_model_by_name('qb-body');"
            " return m && m.data.x.length > 0; })"
        )
    return time.perf_counter() - t0


def _bare_page():
    """One slider and one line of a stride's size (the reference page)."""
    import numpy as np
    import panel as pn
    from bokeh.models import ColumnDataSource, Div
    from bokeh.plotting import figure

    t = np.linspace(0.0, 2.5, 251)
    slider = pn.widgets.FloatSlider(
        start=5, end=40, step=0.5, value=20, css_classes=["qb-slider-r"]
    )
    source = ColumnDataSource(name="qb-trajectory", data={"t": t, "y": np.sin(t)})
    plot = figure(height=300, sizing_mode="stretch_width")
    plot.line("t", "y", source=source)
    ready = Div(text='<span class="qb-num" data-key="gamma_back">bare</span>')

    def moved(event):
        source.data = {"t": t, "y": np.sin(t * event.new / 20)}

    slider.param.watch(moved, "value")
    return pn.Column(slider, ready, plot)


def _serve_bare() -> tuple[object, str]:
    import socket

    import panel as pn

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    server = pn.serve(_bare_page, port=port, address="127.0.0.1", show=False, threaded=True,
                      verbose=False, websocket_origin=[f"127.0.0.1:{port}"])  # fmt: skip
    time.sleep(2.0)
    return server, f"http://127.0.0.1:{port}/"


def _solve_ms(page) -> float:
    text = page.locator(".qb-gait-found").inner_text()
    m = re.search(r"\((\d+(?:\.\d+)?) ms\)", text)
    return float(m.group(1)) if m else float("nan")


def _changes(page, n: int, with_solve: bool = True) -> tuple[list[float], list[float]]:
    assert page.evaluate(HOOK_JS), "no trajectory source on the page"
    handle = page.locator(".qb-slider-r .noUi-handle")
    handle.focus()
    latencies, solves = [], []
    for i in range(n):
        key = "ArrowRight" if (i // 5) % 2 == 0 else "ArrowLeft"  # r walks 20 -> 22.5 and back
        count = page.evaluate("() => window.qbLatency.length")
        handle.press(key)
        page.wait_for_function(f"() => window.qbLatency.length > {count}", timeout=20_000)
        page.wait_for_timeout(150)  # let the page settle before the next change
        latencies.append(page.evaluate("() => window.qbLatency[window.qbLatency.length - 1]"))
        solves.append(_solve_ms(page) if with_solve else float("nan"))
    return latencies, solves


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--changes", type=int, default=20)
    ap.add_argument("--loads", type=int, default=5)
    ap.add_argument("--store", type=Path)
    ap.add_argument("--design", type=Path)
    args = ap.parse_args()
    extra = ["--port", "0"]
    for flag in ("store", "design"):
        if getattr(args, flag) is not None:
            extra += [f"--{flag}", str(getattr(args, flag))]
    from playwright.sync_api import sync_playwright

    t0 = time.perf_counter()
    proc, url = start_server(extra)
    print(f"server up in {time.perf_counter() - t0:.1f} s: {url}")
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
            loads = []
            for _ in range(1 + args.loads):  # one page at a time, closed after its load
                page = browser.new_page(viewport={"width": 1500, "height": 1100})
                loads.append(_load(page, url))
                page.close()
            cold, loads = loads[0], loads[1:]
            page = browser.new_page(viewport={"width": 1500, "height": 1100})
            _load(page, url)
            latencies, solves = _changes(page, args.changes)
            page.close()
            bare_server, bare_url = _serve_bare()
            bare_loads = []
            for _ in range(1 + args.loads):
                page = browser.new_page(viewport={"width": 1500, "height": 1100})
                bare_loads.append(_load(page, bare_url, drawn=False))
                page.close()
            page = browser.new_page(viewport={"width": 1500, "height": 1100})
            _load(page, bare_url, drawn=False)
            bare, _ = _changes(page, args.changes, with_solve=False)
            bare_server.stop()
            browser.close()
    finally:
        stop_server(proc)
    med = statistics.median(latencies)
    p90 = sorted(latencies)[int(0.9 * (len(latencies) - 1))]
    solve = statistics.median(solves)
    print(f"first page load: first {cold:.2f} s; warm median {statistics.median(loads):.2f} s "
          f"(max {max(loads):.2f} s) over {len(loads)} loads (target < 5 s)")  # fmt: skip
    print(f"slider to draw: median {med:.0f} ms, p90 {p90:.0f} ms, max {max(latencies):.0f} ms "
          f"over {len(latencies)} changes (target < 300 ms median)")  # fmt: skip
    print(f"server solve per change (reference, same run): median {solve:.1f} ms; "
          f"latency / solve = {med / solve:.1f}")  # fmt: skip
    bare_med = statistics.median(bare)
    bare_load = statistics.median(bare_loads[1:])
    print(f"bare page (reference, same run): slider to draw median {bare_med:.0f} ms, explorer "
          f"/ bare = {med / bare_med:.2f}; warm load median {bare_load:.2f} s, explorer / bare = "
          f"{statistics.median(loads) / bare_load:.2f}")  # fmt: skip
    load = os.getloadavg()
    print(f"load average during the run: {load[0]:.1f} (1 min), {load[1]:.1f} (5 min) on "
          f"{os.cpu_count()} cores")  # fmt: skip
    ok = med < 300 and statistics.median(loads) < 5
    print("targets met" if ok else "TARGET MISSED")


if __name__ == "__main__":
    main()
