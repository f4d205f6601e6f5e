"""The explorer as a person uses it: the real server, headless Chromium through playwright.

Moves the r slider and checks the drawn stride and the numbers against `quadbound gait`, clicks
a heatmap cell and sees that gait, types bad values and sees the message (the server keeps
serving), re-weights the design; and the server listens on 127.0.0.1 only.
"""

from __future__ import annotations

import math
import socket
from pathlib import Path

import pytest
from browser import CHROMIUM, CHROMIUM_ARGS, browser_or_skip
from typer.testing import CliRunner

from quadbound.cli import app
from quadbound.explore.launch import start_server, stop_server
from quadbound.explore.solve import START
from quadbound.study import open_sweep

from .conftest import cli_gait

pytestmark = pytest.mark.slow

SOURCE_JS = """([name, column]) => {
  for (const doc of Bokeh.documents) {
    const m = doc.get_model_by_name(name);
    if (m) return Array.from(m.data[column]);
  }
  return null;
}"""
CELL_JS = """([name, x, y]) => {
  for (const doc of Bokeh.documents) {
    const m = doc.get_model_by_name(name);
    if (!m) continue;
    const v = Bokeh.index.find_one(m);
    const box = v.canvas_view.el.getBoundingClientRect();
    return [box.left + v.frame.x_scale.compute(x), box.top + v.frame.y_scale.compute(y)];
  }
  return null;
}"""


@pytest.fixture(scope="module")
def server(sweep_store, design_folder):
    proc, url = start_server(["--port", "0", "--store", str(sweep_store),
                              "--design", str(design_folder)])  # fmt: skip
    yield proc, url
    stop_server(proc)


@pytest.fixture(scope="module")
def page(server):
    sync_playwright = browser_or_skip()
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        page = browser.new_page(viewport={"width": 1500, "height": 1100})
        errors = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto(server[1], wait_until="load")
        page.wait_for_selector(".qb-num[data-key=gamma_back]", timeout=60_000)
        yield page
        browser.close()
        assert not errors, errors


def _value(page, key: str) -> float:
    return float(page.locator(f".qb-num[data-key={key}]").get_attribute("data-value"))


def _until(page, condition, what: str, timeout: float = 20.0) -> None:
    for _ in range(int(timeout / 0.1)):
        if condition():
            return
        page.wait_for_timeout(100)
    raise AssertionError(f"timed out waiting for {what}")


def _wait_value_change(page, key: str, old: float) -> float:
    page.locator(f".qb-num[data-key={key}]:not([data-value='{old!r}'])").wait_for(timeout=20_000)
    return _value(page, key)


def _text(page, name: str) -> str:
    return page.locator(f".qb-text-{name} input").input_value()


def _check_gait(page, values: dict, time_scale: float) -> None:
    """The numbers on the page and the drawn stride are `quadbound gait`'s for ``values``."""
    ref = cli_gait(values)
    for key in ("theta_apex", "gamma_back", "gamma_front", "stride_time"):
        assert _value(page, key) == pytest.approx(ref[key], rel=1e-7, abs=1e-9), key
    for key in ("cost_of_locomotion", "hip_torque", "total_loss"):
        assert _value(page, key) == pytest.approx(ref[key], rel=1e-7), key
    t = page.evaluate(SOURCE_JS, ["qb-trajectory", "t"])
    assert t[-1] / time_scale == pytest.approx(ref["stride_time"], abs=0.0101)


def _opened(design_folder) -> dict:
    """The gait view's inputs as the page opens with ``--design``: the design's optimum (its
    shape, targets and losses), not the explorer's own start."""
    from quadbound.explore.design_view import DesignView

    return {**START, **DesignView(design_folder, lambda *a: None).optimum()[0]}


def test_the_page_opens_at_the_designs_optimum(page, design_folder):
    import json

    sheet = json.loads((design_folder / "design.json").read_text())
    opened = _opened(design_folder)
    assert (opened["r"], opened["p"]) == (sheet["r"], sheet["p"]) != (START["r"], START["p"])
    assert (_text(page, "r"), _text(page, "p")) == (f"{sheet['r']:g}", f"{sheet['p']:g}")


def test_slider_moves_the_gait_and_the_animation(page, design_folder):
    import json

    sheet = json.loads((design_folder / "design.json").read_text())
    time_scale = math.sqrt(sheet["leg_length"] / 9.81)  # SI axes: the design's robot
    opened = _opened(design_folder)
    old = _value(page, "gamma_back")
    _check_gait(page, opened, time_scale)
    handle = page.locator(".qb-slider-r .noUi-handle")
    handle.focus()
    r = opened["r"] - 2.0
    for _ in range(4):  # r down by 2 in steps of 0.5, each solved from the last
        handle.press("ArrowLeft")
    _until(page, lambda: _text(page, "r") == f"{r:g}", f"r = {r:g} in the text box")
    new = _wait_value_change(page, "gamma_back", old)
    assert new != old
    page.wait_for_timeout(1500)  # the last change's numbers are in
    assert _text(page, "r") == f"{r:g}"
    _check_gait(page, {**opened, "r": r}, time_scale)
    before = page.evaluate(SOURCE_JS, ["qb-body", "y"])
    page.wait_for_timeout(300)
    assert page.evaluate(SOURCE_JS, ["qb-body", "y"]) != before, "the robot is not animated"


def test_bad_values_show_a_message_and_the_server_keeps_serving(page, design_folder):
    message = page.locator(".qb-input-error")
    box = page.locator(".qb-text-p input")
    for typed, needle in (("abc", "p = 'abc' is not a number"),
                          ("-1", "p = '-1' is invalid: it must be > 0")):  # fmt: skip
        box.fill(typed)
        box.press("Enter")
        message.get_by_text(needle).wait_for(timeout=10_000)
    old = _value(page, "gamma_back")
    box.fill("0.65")
    box.press("Enter")
    _wait_value_change(page, "gamma_back", old)
    assert not message.is_visible()
    page.wait_for_timeout(500)
    values = {**_opened(design_folder), "r": float(_text(page, "r")), "p": 0.65}
    ref = cli_gait(values)
    assert _value(page, "gamma_back") == pytest.approx(ref["gamma_back"], abs=1e-9)


def test_clicking_a_map_cell_opens_that_gait(page, sweep_store):
    page.locator(".bk-tab", has_text="Map").click()
    page.wait_for_timeout(800)
    old = _value(page, "gamma_back")
    x, y = page.evaluate(CELL_JS, ["qb-map", 0.6, 18.0])
    page.mouse.click(x, y)
    _wait_value_change(page, "gamma_back", old)
    page.wait_for_timeout(500)
    assert _text(page, "r") == "18" and _text(page, "p") == "0.6"
    cell = open_sweep(sweep_store).sel(r=18.0, p=0.6)
    assert _value(page, "gamma_back") == pytest.approx(float(cell.gamma_back), abs=1e-8)
    assert _value(page, "cost_of_locomotion") == pytest.approx(
        float(cell.cost_of_locomotion), rel=1e-6
    )


def test_design_weights_rerank_live(page, small_design):
    page.locator(".bk-tab", has_text="Design").click()
    page.wait_for_timeout(800)
    first = page.locator(".qb-ranking-table tr[data-rank='1'] td").nth(2)
    best = small_design.optimum.payload
    assert first.inner_text() == f"{best:.3f} kg"
    handle = page.locator(".qb-w-e .noUi-handle")
    handle.focus()
    for _ in range(10):  # w_e 0.5 -> 0: payload only
        handle.press("ArrowLeft")
    heaviest = float(small_design.shapes.payload.max())
    page.get_by_text(f"{heaviest:.3f} kg").first.wait_for(timeout=10_000)
    page.wait_for_timeout(800)
    assert first.inner_text() == f"{heaviest:.3f} kg"


def _listening(port: int) -> list[str]:
    """Local addresses of the sockets listening on ``port`` (from /proc/net/tcp, tcp6)."""
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            local, state = line.split()[1], line.split()[3]
            address, hex_port = local.rsplit(":", 1)
            if int(hex_port, 16) == port and state == "0A":  # LISTEN
                found.append(address)
    return found


def test_listens_on_loopback_only(server):
    port = int(server[1].rstrip("/").rsplit(":", 1)[1])
    assert _listening(port) == ["0100007F"]  # 127.0.0.1, no wildcard, no IPv6
    with socket.create_connection(("127.0.0.1", port), timeout=5):
        pass
    # another address of this machine (loopback range, so no traffic leaves it) is refused
    with pytest.raises(ConnectionRefusedError):
        socket.create_connection(("127.0.0.2", port), timeout=5).close()


def test_cli_warns_for_an_exposed_host_and_checks_the_port():
    result = CliRunner().invoke(app, ["explore", "--host", "0.0.0.0", "--port", "70000"])
    assert result.exit_code == 2
    assert "warning: --host 0.0.0.0 exposes the explorer" in result.stderr
    assert "error: --port = 70000 is invalid: it must be in [0, 65535]" in result.stderr
    result = CliRunner().invoke(app, ["explore", "--store", "missing.zarr", "--no-show"])
    assert result.exit_code == 2 and "error: the store missing.zarr does not exist" in result.stderr


def test_cli_refuses_a_design_without_evaluations_and_a_one_dimensional_store(
    design_folder, tmp_path
):
    (tmp_path / "design.json").write_text((design_folder / "design.json").read_text())
    result = CliRunner().invoke(app, ["explore", "--design", str(tmp_path), "--no-show"])
    assert result.exit_code == 2 and "has no evaluations.zarr" in result.stderr
    line = tmp_path / "line.zarr"
    sweep = ["sweep", "--vary", "r=18:20:2", "--workers", "1", "--out", str(line), "--no-progress"]
    assert CliRunner().invoke(app, sweep).exit_code == 0
    result = CliRunner().invoke(app, ["explore", "--store", str(line), "--no-show"])
    assert result.exit_code == 2 and "has 1 dimension(s): a map needs two" in result.stderr
