"""The best designs evaluated on the machine model (design/on_machine.py): the machine's demand
replaces the template's at the shapes evaluated, the drives are sized again on it, a shape
without a machine orbit is infeasible, and the sheet reports the machine's figures."""

import json
import math

import numpy as np
import pytest

from quadbound.design import search
from quadbound.design.on_machine import MachineEvaluation
from quadbound.robot.gait import HipDemand

GRID = {"r": np.array([24.0, 25.0, 26.0]), "p": np.array([0.25, 0.3])}


def _scales(sheet):
    """(torque m g l0 in N m, time sqrt(l0 / g) in s) of a sheet."""
    return sheet.robot_mass * sheet.gravity * sheet.leg_length, math.sqrt(
        sheet.leg_length / sheet.gravity
    )


def _planted(speed_factor=1.0, torque_factor=1.0, fails=()):
    """An evaluation that returns the template's own demand at the shape scaled (no machine
    run), or fails at the flat indices ``fails``."""
    calls = []

    def evaluate(k, drive, point, leg, near=None, screen=False):
        _, _, sheet = point
        e, ts = _scales(sheet)
        calls.append((k, screen))
        where = ((sheet.r, sheet.p, sheet.j), drive, sheet.motor,
                 (sheet.robot_mass, sheet.leg_length, sheet.gravity))  # fmt: skip
        if k in fails:
            return MachineEvaluation(
                k, *where, "no gait (planted)", math.nan, None, 0, 0.0, screened=screen
            )
        demand = HipDemand(
            torque_rms=torque_factor * sheet.hip_torque_rms / e,
            torque_peak=torque_factor * sheet.hip_torque_peak / e,
            speed_peak=speed_factor * sheet.hip_speed * ts,
            speed_rms=sheet.hip_speed_rms * ts,
            power=sheet.mean_power * ts / e,
        )
        return MachineEvaluation(k, *where, "ok", 0.03, demand, 0, 0.0, screened=screen)

    return evaluate, calls


def _with_a_drive(design) -> list[int]:
    """The flat indices of the shapes with a gait and a feasible drive."""
    return np.flatnonzero(design.shapes["feasible_pairs"].values.reshape(-1) > 0).tolist()


@pytest.fixture(autouse=True)
def _screen_here(monkeypatch):
    """The screen in this process (its planted evaluations' calls recorded here)."""
    from quadbound.design import on_machine

    monkeypatch.setattr(on_machine, "SCREEN_PARTS", 1)


@pytest.fixture(scope="module")
def template():
    return search.design(10.0, grid=GRID, on_machine=False, candidates=3)


def test_the_template_demand_unchanged_gives_the_template_design(monkeypatch, template):
    """The machine's demand equal to the template's: the same optimum and drive, the sheet's
    figures the template's (now labelled the machine model's), every count the same."""
    evaluate, calls = _planted()
    monkeypatch.setattr(search, "evaluate_on_machine", evaluate)
    d = search.design(10.0, grid=GRID, on_machine=True, candidates=3)
    screened = [k for k, screen in calls if screen]
    assert sorted(screened) == sorted(set(screened)) == _with_a_drive(template)
    assert len(calls) - len(screened) == 3 and d.optimum_index == template.optimum_index
    o, t = d.optimum, template.optimum
    assert o.demand_model == "machine model" and t.demand_model == "template"
    assert o.hip_torque_rms == pytest.approx(t.hip_torque_rms, rel=1e-12)
    assert o.template_hip_torque_rms == pytest.approx(t.hip_torque_rms, rel=1e-12)
    assert o.payload == pytest.approx(t.payload, rel=1e-12)
    assert d.counts == template.counts
    # the shapes' machine-over-template ratios: 1 where evaluated, NaN elsewhere
    evaluated = sorted(k for k, ev in d.machine.items() if ev.ok)
    for name in ("torque_rms", "torque_peak", "speed_peak"):
        ratio = d.shapes[f"machine_{name}_ratio"].values.reshape(-1)
        assert np.flatnonzero(np.isfinite(ratio)).tolist() == evaluated
        np.testing.assert_allclose(ratio[evaluated], 1.0, rtol=1e-12)


def test_a_faster_swing_resizes_the_drive(monkeypatch, template):
    """The machine's swing 1.6x faster than the template's at every shape evaluated: the sheet
    carries that speed (dimensionless, the gait's), within its drive's speed rating, and the
    drive or the shape changed where the template's drive could not carry it."""
    factor = 1.6
    evaluate, _ = _planted(speed_factor=factor)
    monkeypatch.setattr(search, "evaluate_on_machine", evaluate)
    d = search.design(10.0, grid=GRID, on_machine=True, candidates=3)
    o, t = d.optimum, template.optimum
    _, ts = _scales(o)
    k = int(np.ravel_multi_index(tuple(d.optimum_index[n] for n in ("r", "p")),
                                 (len(GRID["r"]), len(GRID["p"]))))  # fmt: skip
    ev = d.machine[k]
    assert o.hip_speed * ts == pytest.approx(ev.demand.speed_peak, rel=1e-9)
    assert o.speed_use <= 1.0 + 1e-9
    speed = d.shapes["machine_speed_peak_ratio"].values.reshape(-1)
    np.testing.assert_allclose(speed[np.isfinite(speed)], factor, rtol=1e-12)
    assert t.hip_speed * factor > t.peak_speed_limit  # the template's drive could not
    assert (o.motor, o.gearhead, o.r, o.p) != (t.motor, t.gearhead, t.r, t.p)
    assert sum(d.counts.values()) == sum(template.counts.values())
    # the feasible count is the shapes' own after every sizing on the machine's demand
    assert d.counts["feasible"] == int(d.shapes.feasible_pairs.sum())
    assert d.counts["feasible"] != template.counts["feasible"]


def test_a_shape_without_a_machine_orbit_is_infeasible(monkeypatch, template):
    """The template's optimum has no machine orbit (planted): another shape is the design, the
    optimum's feasible pairs are counted under 'no machine gait', the total kept."""
    best = int(np.ravel_multi_index(tuple(template.optimum_index[n] for n in ("r", "p")),
                                    (len(GRID["r"]), len(GRID["p"]))))  # fmt: skip
    evaluate, _ = _planted(fails=(best,))
    monkeypatch.setattr(search, "evaluate_on_machine", evaluate)
    d = search.design(10.0, grid=GRID, on_machine=True, candidates=3)
    assert d.optimum_index != template.optimum_index
    no_machine = [k for k in d.counts if k.startswith("no machine gait")]
    assert len(no_machine) == 1 and d.counts[no_machine[0]] > 0
    assert sum(d.counts.values()) == sum(template.counts.values())
    assert d.machine[best].status == "no gait (planted)"
    o = template.optimum
    written = [m["status"] for m in d.to_dict()["machine_model"] if (m["r"], m["p"]) == (o.r, o.p)]
    assert written == ["no gait (planted)"]


@pytest.mark.slow
def test_the_design_on_the_machine_model_agrees_with_its_mujoco_run(tmp_path):
    """The real evaluation: the sheet's RMS and peak hip torque and peak speed are the machine
    orbit's, and MuJoCo's 30 strides of the design (quadbound verify) measure them within 3 %
    (the machine model's periodic gait against MuJoCo; the sheet against verify is asked within
    5 %; measured on the default design: 0.2 %, 0.1 %, 0.2 %)."""
    from quadbound.machine.verify import verify
    from quadbound.robot.gait import ORBIT_KEY
    from quadbound.serialize import write_json

    d = search.design(10.0, grid={"r": np.array([25.0]), "p": np.array([0.25])},
                      on_machine=True, candidates=1)  # fmt: skip
    o = d.optimum
    assert o.demand_model == "machine model"
    (ev,) = d.machine.values()
    si = ev.demand.si(*ev.si)
    assert o.hip_torque_rms == pytest.approx(si["torque_rms"], rel=1e-9)
    folder = tmp_path / "design"
    folder.mkdir()
    written = d.to_dict()
    assert written[ORBIT_KEY]["state"] == ev.gait.state.tolist()  # verify's start
    write_json(folder / "design.json", written)
    r = verify(folder, 30, figures=False)
    assert r.passed, r.reasons
    # verify's Newton started from the design's orbit (the hips' limits its own): fewer
    # iterations than from the template's start (measured 4 against 10)
    write_json(folder / "design.json", {k: v for k, v in written.items() if k != ORBIT_KEY})
    cold = verify(folder, 1, figures=False).machine_orbit["path"]
    assert r.machine_orbit["path"][0][1] < cold[0][1]
    assert r.hip_torque_rms == pytest.approx(o.hip_torque_rms, rel=0.03)
    assert r.hip_torque_peak == pytest.approx(o.hip_torque_peak, rel=0.03)
    assert r.hip_speed_peak == pytest.approx(o.hip_speed, rel=0.03)
    # the electrical power: the orbit's hip power and its four drives' copper (k_t, R)
    measured = r.to_dict()["electrical"]["mujoco"]["electrical_power"]
    assert measured == pytest.approx(o.electrical_power, rel=0.03)


def test_the_report_lists_the_machine_evaluations(monkeypatch, tmp_path):
    """The report's machine-model section: a row per shape evaluated, the sheet's figures
    named the machine model's with the template's beside them; design.json's machine_model."""
    from quadbound.report.design_report import write_report

    evaluate, calls = _planted(speed_factor=1.2)
    monkeypatch.setattr(search, "evaluate_on_machine", evaluate)
    d = search.design(10.0, grid=GRID, on_machine=True, candidates=2)
    html = (write_report(d, tmp_path, animate=False, progress=False) / "index.html").read_text()
    section = html.split("id='machine-model'")[1].split("</table>")[0]
    full = [k for k, screen in calls if not screen]
    assert (
        section.count("<tr>") - 1 == len(full) == sum(not ev.screened for ev in d.machine.values())
    )
    screened = [ev for ev in d.machine.values() if ev.screened]
    assert f"{sum(ev.ok for ev in screened)} of {len(screened)} with an orbit" in section
    assert len(screened) + len(full) == len({k for k, _ in calls}) > len(full)
    assert "sheet is the machine model" in section
    assert f"{d.optimum.template_hip_speed:.4g} rad/s" in section
    written = d.to_dict()
    assert len(written["machine_model"]) == len(full)  # the screen's totals apart
    assert written["machine_screen"]["shapes"] == len(screened)
    assert "machine_demand.png" in section and (tmp_path / "machine_demand.png").is_file()


def test_the_index_map_marks_the_shapes_evaluated_on_the_machine_model(monkeypatch, template):
    """Fig. 17's panels mark each shape evaluated on the machine model where it is: a square
    with an orbit, a cross without (planted at the template's optimum); the hatching's legend
    names the design's infeasible shapes, not a sweep's 'not computed'."""
    from quadbound.report.design_figures import index_map

    best = int(np.ravel_multi_index(tuple(template.optimum_index[n] for n in ("r", "p")),
                                    (len(GRID["r"]), len(GRID["p"]))))  # fmt: skip
    evaluate, _ = _planted(fails=(best,))
    monkeypatch.setattr(search, "evaluate_on_machine", evaluate)
    d = search.design(10.0, grid=GRID, on_machine=True, candidates=3)
    fig = index_map(d)
    ax = fig.axes[2]
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    o = template.optimum
    crossed = lines["no machine gait"]
    assert list(zip(crossed.get_xdata(), crossed.get_ydata(), strict=True)) == [(o.p, o.r)]
    squares = lines["orbit on the machine model"]
    full = [ev for ev in d.machine.values() if not ev.screened]
    assert len(squares.get_xdata()) == sum(ev.ok for ev in full) > 0
    labels = [t.get_text() for leg in fig.legends for t in leg.get_texts()]
    assert any(text.startswith("infeasible") for text in labels)


def test_a_shape_whose_drive_changed_last_is_evaluated_again_with_its_rotor(monkeypatch):
    """Where the rounds end with a chosen shape's best drive other than the one whose rotor its
    orbit had (planted: the evaluations say another drive), the shape's orbit is found again
    with the drive its sizing chose, and that evaluation is the design's (its sheet's demand)."""
    from dataclasses import replace

    evaluate, _ = _planted()
    calls = []

    def recording(k, drive, point, leg, near=None, screen=False):
        if not screen:
            calls.append((k, drive))
        return evaluate(k, drive, point, leg, near, screen)

    original = search.best_on_machine

    def stale(*args, **kw):
        chosen, done = original(*args, **kw)
        k = chosen[0][0]
        done[k] = replace(done[k], drive=done[k].drive + 1, motor="planted")
        return chosen, done

    monkeypatch.setattr(search, "evaluate_on_machine", recording)
    monkeypatch.setattr(search, "best_on_machine", stale)
    d = search.design(10.0, grid=GRID, on_machine=True, candidates=2)
    k = int(np.ravel_multi_index(tuple(d.optimum_index[n] for n in ("r", "p")),
                                 (len(GRID["r"]), len(GRID["p"]))))  # fmt: skip
    ev = d.machine[k]
    assert ev.motor == d.optimum.motor != "planted"
    assert calls[-1] == (k, ev.drive) and calls.count((k, ev.drive)) == 2


def test_the_screen_visits_every_shape_once_each_after_a_neighbour(template):
    """screen_order: row by row (one p), r up and down by turns: every shape once, each next
    to the one before it on the grid (one step in r, or in p at a row's end)."""
    from quadbound.design.on_machine import screen_order

    grid = {"r": np.arange(20.0, 24.0), "p": np.array([0.25, 0.3, 0.35])}
    n_r, n_p = len(grid["r"]), len(grid["p"])
    r, p = (a.reshape(-1) for a in np.meshgrid(grid["r"], grid["p"], indexing="ij"))
    shapes = np.arange(n_r * n_p)[::-1]  # any order in
    order = screen_order({"r": r, "p": p, "j": np.ones_like(r)}, shapes)
    assert sorted(order) == list(range(n_r * n_p))
    ir, ip = np.unravel_index(order, (n_r, n_p))
    assert np.all(np.abs(np.diff(ir)) + np.abs(np.diff(ip)) == 1)


def test_the_forked_screen_gives_the_screen_run_here(monkeypatch):
    """The screen split over forked processes returns what it returns in this process: the
    same evaluations of the same shapes (planted, so deterministic), and the drives each part
    sized again on them (the shapes' best drives, payloads, the counts per reason) as the one
    sizing here."""
    from quadbound.design import on_machine

    got, sized = {}, {}
    for parts in (1, 2):
        evaluate, _ = _planted(speed_factor=1.2)
        monkeypatch.setattr(search, "evaluate_on_machine", evaluate)
        monkeypatch.setattr(on_machine, "SCREEN_PARTS", parts)
        d = search.design(10.0, grid=GRID, on_machine=True, candidates=2)
        got[parts] = {k: json.dumps(ev.to_dict()) for k, ev in d.machine.items()}  # (NaN too)
        sized[parts] = (dict(d.counts), d.shapes[["drive", "payload", "feasible_pairs"]].to_dict())
    assert got[1] == got[2] and len(got[1]) > 2
    assert sized[1] == sized[2]
