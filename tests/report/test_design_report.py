"""The design report: files, design.json, and the page as headless Chromium renders it."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import numpy as np
import pytest
from browser import CHROMIUM, CHROMIUM_ARGS, browser_or_skip

from quadbound.page import read_page
from quadbound.report import write_report

PNGS = {
    "pi_map.png",
    "energetics.png",
    "motor_load.png",
    "fig15_mass_ratio.png",
    "fig16_payload.png",
    "pareto.png",
    "sensitivity.png",
    "trajectory.png",
    "control_basin.png",  # the stride-control section (quadbound.control)
}
REQUIRED = (
    "target_mass", "r", "p", "j", "leg_length", "leg_stiffness", "body_length", "inertia",
    "payload", "motor", "gearhead", "reduction", "cost_of_locomotion", "performance_index",
)  # fmt: skip


@pytest.fixture(scope="module")
def report(small_design, tmp_path_factory):
    out = tmp_path_factory.mktemp("design_report")
    lines = []
    folder = write_report(small_design, out, progress=lines.append)
    return small_design, folder, folder / "index.html", lines


def test_files_and_timings(report):
    d, out, index, lines = report
    assert index.is_file()
    names = {p.name for p in out.iterdir()}
    assert PNGS | {"gait.gif", "index.html", "design.json", "evaluations.zarr"} <= names
    for name in PNGS:
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (out / "gait.gif").read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    assert lines and lines[-1].startswith("report: total")
    # the machine model's demand maps only where the design used it (design() without a
    # screen: massless-leg ranking)
    assert ("machine_demand.png" in names) == bool(d.machine)


def test_design_json(report):
    d, out, _, _ = report
    text = (out / "design.json").read_text()
    assert not re.search(r"\bNaN\b|\bInfinity\b", text)
    data = json.loads(text)
    for key in REQUIRED:
        assert data[key] is not None, key
    s = d.optimum
    assert data["r"] == s.r and data["p"] == s.p and data["payload"] == s.payload
    assert data["motor"] == s.motor and data["gearhead"] == s.gearhead
    assert data["target_mass"] == d.inputs.target_mass
    assert data["inputs"]["grid"]["r"] == list(d.inputs.grid["r"])
    assert data["timings"]["report"]["total"] > 0
    assert data["target_reached"] is True and data["reason"] is None
    ratings = data["catalogue_ratings"]
    assert ratings["limits"] == "catalogue" and ratings["exceeded"] == []
    assert ratings["torque_use"] <= 1 + 1e-9 and ratings["speed_use"] <= 1 + 1e-9
    # one torque_use and one speed_use (the held torque; the peak speed vs the intermittent)
    assert data["torque_use"] == pytest.approx(ratings["torque_use"], rel=1e-12)
    assert data["speed_use"] == pytest.approx(ratings["speed_use"], rel=1e-12)
    assert data["speed_use"] == pytest.approx(data["hip_speed"] / data["hip_speed_peak_limit"])
    assert data["rms_speed_use"] == pytest.approx(data["hip_speed_rms"] / data["hip_speed_limit"])
    budget = data["mass_budget"]
    assert budget["legs"] + budget["battery"] + budget["frame_electronics_load"] == pytest.approx(
        data["payload"]
    )
    assert data["sensorless"] is False


def test_the_report_agrees_with_itself(report):
    """The 'Why' text and the weight table follow the cost measure used; 'the smallest p wins'
    only where the optimum is there; one 'Binding limit' row; the verdict box waits for verify."""
    d, out, index, _ = report
    page = index.read_text()
    why = page[page.index("<h3>Why</h3>") : page.index("<h3>Why</h3>") + 5000]
    assert d.inputs.cost == "specific_resistance"
    assert "the specific resistance E/(m g x), the cost measure the index uses" in why
    at_edge = d.optimum.p == float(d.shapes.p.min())
    assert ("Hence the smallest p wins." in why) == at_edge
    weights = page[page.index('id="weight-sensitivity"') :]
    assert "<th>E/(m g x)</th>" in weights[: weights.index("</thead>")]
    assert page.count(">Binding limit<") == 1 and "Binding drive limit" not in page
    assert "Not yet run in MuJoCo" in page and "id='verdict'" in page


def test_fig12_star_is_the_sheets_motor_load(small_design):
    """One motor-load figure in the report: Fig. 12's starred point is the sheet's (the load
    terms with the factors the sizing used, the pair's own under limits='catalogue', at the
    torque the sizing held)."""
    from quadbound.drive import motor_load
    from quadbound.report import design_figures as figs
    from quadbound.report.design_report import chosen_robot

    s = small_design.optimum
    chosen = chosen_robot(small_design)
    point = chosen.load
    assert point.torque_term + point.speed_term == pytest.approx(s.motor_load, rel=1e-9)
    fig = figs.motor_load_figure(small_design, point, chosen.demand)
    stars = [
        line
        for ax in fig.axes[:2]
        for a in (ax, *ax.child_axes)
        for line in a.lines
        if line.get_marker() == "*" and len(line.get_xdata())
    ]
    assert len(stars) >= 2
    for line in stars:  # x: torque term, y: speed term
        x, y = float(line.get_xdata()[0]), float(line.get_ydata()[0])
        assert x + y == pytest.approx(s.motor_load, rel=1e-9)
    # the paper's factors (the old normalisation) would put the star elsewhere
    paper = motor_load(point.hip_torque, point.hip_speed, s.length_ratio, s.mass_ratio,
                       s.reduction, s.efficiency, "paper")  # fmt: skip
    assert float(np.ravel(paper.value)[0]) != pytest.approx(s.motor_load, rel=1e-3)


def test_html_is_self_contained(report):
    _, out, index, _ = report
    page = index.read_text(encoding="utf-8")
    srcs = re.findall(r"<img[^>]*\bsrc='([^']*)'", page)
    assert len(srcs) == len(PNGS) + 1
    assert all(s.startswith(("data:image/png;base64,", "data:image/gif;base64,")) for s in srcs)
    assert not re.search(r"(?:src|href)=['\"]?(?:https?:)?//", page)
    assert "<link" not in page and "<script" not in page
    # the page's model beside it names its figures, never holds them, and renders this page
    stored = (out / "page.json").read_text(encoding="utf-8")
    assert "base64" not in stored and len(stored) < len(page) / 10
    assert read_page(out).render(out) == page


def test_no_animation(small_design, tmp_path):
    folder = write_report(small_design, tmp_path, animate=False, progress=False)
    assert folder == tmp_path
    assert not (tmp_path / "gait.gif").exists()
    assert len(re.findall(r"<img ", (folder / "index.html").read_text())) == len(PNGS)


def test_page_in_chromium(report, tmp_path):
    sync_playwright = browser_or_skip()
    d, out, index, _ = report
    data = json.loads((out / "design.json").read_text())
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 900})
            requests = []
            page.on("request", lambda r: requests.append(r.url))
            page.goto(index.as_uri(), wait_until="load")
            page.wait_for_function(
                "Array.from(document.images).every(i => i.complete)", timeout=20_000
            )
            images = page.eval_on_selector_all(
                "img", "els => els.map(e => [e.getAttribute('data-file'), e.naturalWidth])"
            )
            rows = page.eval_on_selector_all(
                "#design-sheet tbody tr",
                "trs => trs.map(tr => Array.from(tr.cells).map(c => c.innerText.trim()))",
            )
            title = page.inner_text("h1")
            headline = page.inner_text("#headline")
            sections = page.eval_on_selector_all("h2", "hs => hs.map(h => h.innerText)")
            page.screenshot(path=str(tmp_path / "report.png"), full_page=True)
            if os.environ.get("QUADBOUND_SCREENSHOT"):
                target = Path(os.environ["QUADBOUND_SCREENSHOT"])
                target.parent.mkdir(parents=True, exist_ok=True)
                page.screenshot(path=str(target), full_page=True)
        finally:
            browser.close()
    assert [u for u in requests if not u.startswith(("file:", "data:"))] == []
    assert len(images) == len(PNGS) + 1
    assert {name for name, _ in images} == PNGS | {"gait.gif"}
    assert all(width > 0 for _, width in images), images
    assert f"{d.inputs.target_mass:g} kg" in title
    assert f"{data['payload']:.4g} kg" in headline
    table = {r[0]: r for r in rows}
    assert len(rows) == len(d.optimum.rows())
    assert [r[0] for r in rows] == [r[0] for r in d.optimum.rows()]
    expect = {
        "Motor mass": f"{data['motor_mass']:.4g}",
        "Motor characteristic length": f"{data['motor_size'] * 1e3:.4g}",
        "Reduction rate": f"{data['reduction']:.4g}",
        "Maximum payload": f"{data['payload']:.4g}",
        "Leg relative stiffness": f"{data['r']:.4g}",
        "Dimensionless hip separation": f"{data['p']:.4g}",
        "Leg rest length": f"{data['leg_length'] * 1e3:.4g}",
        "Leg spring stiffness (one leg)": f"{data['leg_stiffness']:.4g}",
        "Body pitch inertia": f"{data['inertia']:.4g}",
        "Cost of locomotion": f"{data['cost_of_locomotion']:.4g}",
        "Performance index, eq. (56)": f"{data['performance_index']:.4g}",
    }
    for name, value in expect.items():
        assert table[name][2] == value, (name, table[name], value)
    assert table["Motor"][2].startswith(data["motor"])
    assert sections[:4] == [
        "Design sheet (Table 4)",
        "Two cost measures",
        "How this compares with the paper's Table 4",
        "Performance index map (Fig. 17)",
    ]


def test_report_states_the_rows_excluded_as_not_orderable(report):
    d, _, index, _ = report
    text = index.read_text(encoding="utf-8")
    m = re.search(r"id='not-orderable'>Excluded as not orderable [^:]*: (\d+) motor and (\d+) "
                  r"gearhead catalogue rows, in ([\d,]+) of the ([\d,]+) pairs", text)  # fmt: skip
    assert m, "the not-orderable line is missing"
    pairs = d.pairs
    assert int(m[1]) == np.unique(pairs.motor_index[~pairs.motor_orderable]).size > 0
    assert int(m[2]) == np.unique(pairs.gearhead_index[~pairs.gearhead_orderable]).size
    assert int(m[3].replace(",", "")) == int((~pairs.orderable).sum())
    assert int(m[4].replace(",", "")) == len(pairs)


def _forbid_computations(monkeypatch, allowed):
    """Replace each gait, loss and drive computation under every name it has in a loaded
    quadbound module (the package re-export, the module that defines it, a module's ``from ...
    import``; an import inside a function, or a module loaded later, reads the defining
    module's), so that a call fails whichever way it is reached, unless a function whose code is
    in ``allowed`` is on the stack. Returns the list of the forbidden calls made."""
    import sys

    from quadbound.design.drives import drive_classes
    from quadbound.drive.demand import gait_demand
    from quadbound.drive.sizing import size
    from quadbound.energetics._active import active_gait
    from quadbound.energetics._energetics import energetics
    from quadbound.gait.fixedpoint import find_gait
    from quadbound.gait.stride import simulate, stride_map

    computations = (
        find_gait, simulate, stride_map, energetics, active_gait, gait_demand, size, drive_classes
    )  # fmt: skip
    calls = []

    def forbidden(name, original):
        def call(*args, **kwargs):
            frame = sys._getframe(1)
            while frame is not None:
                if frame.f_code in allowed:
                    return original(*args, **kwargs)
                frame = frame.f_back
            calls.append(name)
            raise AssertionError(f"the report computed what the design should have: {name}")

        return call

    replaced = set()
    for module_name, module in list(sys.modules.items()):
        if not module_name.startswith("quadbound"):
            continue
        for name, value in list(vars(module).items()):
            if any(value is f for f in computations):
                monkeypatch.setattr(module, name, forbidden(f"{module_name}.{name}", value))
                replaced.add(value.__name__)
    assert replaced == {f.__name__ for f in computations}
    return calls


def test_report_draws_and_computes_nothing(small_design, tmp_path, monkeypatch):
    """The report draws what the design computed: no gait is solved or run and no drive class,
    sizing of the Table 4 drive or Froude-number demand is recomputed while it is written.

    One computation is the report's own: the map of Figs. 15-16, the sizing over the (motor
    size, reduction) plane (drive/figures.py), which is the figure."""
    from quadbound.drive.figures import _design_map

    calls = _forbid_computations(monkeypatch, {_design_map.__code__})
    write_report(small_design, tmp_path, animate=False, progress=False)
    assert calls == []
    assert (tmp_path / "index.html").stat().st_size > 0
    details = small_design.details
    assert details.trajectory is not None and len(details.drive_classes) > 0
    assert details.load.torque_term + details.load.speed_term == pytest.approx(
        small_design.optimum.motor_load, rel=1e-9
    )


def test_why_follows_the_cost_measure_and_the_optimum():
    """An interior optimum on the specific resistance is not 'the smallest p wins', and the
    text names the measure used; on e* at the grid's edge it is."""
    from types import SimpleNamespace

    from quadbound.report.html_parts import _why

    facts = dict(n_feasible=10, n_shapes=12, payload_min=9.0, payload_max=9.3,
                 payload_spread=0.03, cost_min=0.026, cost_max=0.055, cost_spread=1.1,
                 cost_term_span=0.27, payload_term_span=0.02, w_e=0.5, w_p=0.5,
                 p_steps=10, p_steps_rising=10, p_low=0.1, p_high=1.0, p_ratio=10.0,
                 cost_ratio_p=1.5, power_ratio_p=1.5, optimum_at_p_edge=False,
                 grid_p_min=0.1, paper_drive_payload=8.6, paper_drive_mass=1.4,
                 paper_drive_load=0.1, drive_mass=0.72, torque_use=0.97, speed_use=0.53,
                 cost_measure="specific_resistance")  # fmt: skip
    optimum = SimpleNamespace(
        p=0.25,
        cost_of_locomotion=0.013,
        specific_resistance=0.0263,
        payload=9.28,
        performance_index=0.99,
        drive_mass=0.72,
    )
    design = SimpleNamespace(optimum=optimum, inputs=SimpleNamespace(limits="catalogue"))
    text = _why(design, {"facts": facts})
    assert "smallest p wins" not in text and "lies inside the grid" in text
    assert "specific resistance E/(m g x), the cost measure the index uses" in text
    edge = _why(
        SimpleNamespace(
            optimum=SimpleNamespace(**{**vars(optimum), "p": 0.1}), inputs=design.inputs
        ),
        {"facts": {**facts, "optimum_at_p_edge": True, "cost_measure": "paper"}},
    )
    assert "Hence the smallest p wins." in edge and "carries the factor 2p" in edge


def test_report_does_not_design_the_controller(small_design, tmp_path, monkeypatch):
    """The stride controller and its basin come with the design (Design.control): the report
    and design.json draw and write them, designing no law and running no basin."""
    from quadbound.control import _design
    from quadbound.drive.figures import _design_map

    for name in ("stride_controller", "recovery_basin"):
        monkeypatch.setattr(_design, name, lambda *a, **k: pytest.fail("a law was designed"))
    calls = _forbid_computations(monkeypatch, {_design_map.__code__})
    write_report(small_design, tmp_path, animate=False, progress=False)
    assert calls == []
    written = json.loads((tmp_path / "design.json").read_text())["control"]
    law = small_design.control.controller
    assert written["closed_loop_radius"] == law.spectral_radius
    assert written["gain"] == np.asarray(law.gain).tolist()
    assert f"closed-loop radius {law.spectral_radius:.3g}" in (tmp_path / "index.html").read_text()
