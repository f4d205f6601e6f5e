"""Fig. 12: the gait's hip demand over the Froude number, its load points (eq. 46), the figure."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.collections import PathCollection
from typer.testing import CliRunner

import quadbound as qb
from quadbound import drive
from quadbound.cli import app
from quadbound.drive import demand as demand_module
from quadbound.drive import figures, get_factors, motor_load
from quadbound.gait.fixedpoint import GaitTargets

SHAPE = qb.Shape(r=25.0, p=0.7431, j=1.0)
LOSSES = qb.Losses(leg_damping=0.1, ground_stiffness=100.0, ground_time_constant=0.01)
FROUDE = np.array([0.6, 1.5, 2.4])


@pytest.fixture(scope="module")
def demand():
    return drive.gait_demand(SHAPE, FROUDE, apex_height=1.2, pitch_rate=0.0, losses=LOSSES)


def test_demand_equals_direct_find_gait_and_energetics(demand):
    assert demand.ok.all() and list(demand.method) == ["direct"] * 3
    assert set(demand.gait) == {"pronk"}
    fp = qb.find_gait(SHAPE, 1.2, 1.5, 0.0)
    e = qb.energetics(fp, LOSSES)
    assert demand.hip_torque[1] == pytest.approx(e.hip_torque, rel=1e-12)
    assert demand.hip_speed[1] == pytest.approx(e.hip_speed_max, rel=1e-12)
    assert demand.gamma_back[1] == pytest.approx(fp.gamma_back, rel=1e-12)
    # a pronk's peak hip speed grows with the forward speed
    assert np.all(np.diff(demand.hip_speed) > 0)


def test_demand_is_frozen_and_converts(demand):
    with pytest.raises(ValueError, match="read-only"):
        demand.hip_torque[0] = 1.0
    ds = demand.to_xarray()
    assert list(ds.froude.values) == list(FROUDE)
    assert ds.hip_speed.attrs["units"] and ds.attrs["apex_height"] == 1.2
    assert ds.attrs["losses_leg_damping"] == 0.1
    d = demand.to_dict()
    assert d["status"] == ["ok"] * 3 and d["shape"]["r"] == 25.0


def test_failures_are_statuses_with_reasons(monkeypatch):
    real = qb.find_gait

    def failing(shape, apex_height, froude, pitch_rate=0.0, **kw):
        if kw.get("guess") is None and froude > 2.0:  # the search from no guess fails
            return qb.FixedPoint(shape, GaitTargets(apex_height, froude, pitch_rate), "no gait",
                                 "injected")  # fmt: skip
        return real(shape, apex_height, froude, pitch_rate, **kw)

    monkeypatch.setattr(demand_module, "find_gait", failing)
    fr = [1.5, 2.2, 2.4]
    d = drive.gait_demand(SHAPE, fr, losses=LOSSES)
    # continued from Fr = 1.5 along the Froude number: the same gait as found directly
    assert list(d.method) == ["direct", "continued", "continued"] and d.ok.all()
    ref = drive.gait_demand(SHAPE, fr, losses=LOSSES, continuation=False)
    assert list(ref.status) == ["ok", "no gait", "no gait"]
    assert np.isnan(ref.hip_torque[1:]).all() and list(ref.message[1:]) == ["injected"] * 2
    assert ref.failures()[0] == "Fr = 2.2: no gait (injected)"
    monkeypatch.setattr(demand_module, "find_gait", real)
    direct = drive.gait_demand(SHAPE, fr, losses=LOSSES)
    np.testing.assert_allclose(d.hip_torque, direct.hip_torque, rtol=1e-8)

    def broken(fp, losses, **kw):
        raise qb.EnergeticsError(
            qb.EnergeticsStatus.LOSS_STRIDE, "the loss stride failed: injected"
        )

    monkeypatch.setattr(demand_module, "energetics", broken)
    e = drive.gait_demand(SHAPE, [1.5], losses=LOSSES)
    assert e.status[0] == "loss stride" and "injected" in e.message[0]
    assert np.isnan(e.hip_speed[0]) and e.gait[0] == "pronk"


def test_load_points_follow_eq46(demand):
    """speed term = i_g w* / (w_o* sqrt L): independent of M, x 1/sqrt(L);
    torque term = M L tau* / (i_g n_g tau_stall*): proportional to M L."""
    L = np.array([5.0, 20.0])[:, None]
    load = demand.load(L, 50.0, 43.0)
    f = get_factors("paper")
    n_g = np.exp(-f.c2 * 3)  # ln 43 / C1 = 2.69 -> 3 stages, as size() takes it
    direct = motor_load(demand.hip_torque, demand.hip_speed, L, 50.0, 43.0, n_g)
    np.testing.assert_allclose(load.torque_term, direct.torque_term, rtol=1e-14)
    expected = np.broadcast_to(demand.hip_speed * 43 / f.omega_o, (2, 3))
    np.testing.assert_allclose(load.speed_term * np.sqrt(L), expected, rtol=1e-14)
    assert load.speed_term[1] == pytest.approx(load.speed_term[0] / 2)  # 4x L: speed / 2
    assert load.torque_term[1] == pytest.approx(load.torque_term[0] * 4)  # 4x L: torque x 4
    by_mass = demand.load(10.0, np.array([25.0, 100.0])[:, None], 43.0)
    assert by_mass.speed_term.shape == (2, 3)
    np.testing.assert_array_equal(by_mass.speed_term[0], by_mass.speed_term[1])
    assert by_mass.torque_term[1] == pytest.approx(by_mass.torque_term[0] * 4)
    # the same mapping as the sizing at a design point
    s = drive.size(10.0, 0.19, 0.03408, 43.0, hip_torque=demand.hip_torque[1],
                   hip_speed=demand.hip_speed[1], r=25.0, p=0.7431, j=1.0)  # fmt: skip
    at = demand.load(s.length_ratio, s.mass_ratio, 43.0)
    assert at.speed_term[1] == pytest.approx(float(s.motor_speed_term))
    assert at.torque_term[1] == pytest.approx(float(s.motor_torque_term))


def _markers(ax):
    return [c for c in ax.collections if isinstance(c, PathCollection) and len(c.get_offsets())]


def test_fig12_markers_colorbars_and_titles(tmp_path, demand):
    fig = drive.fig12_motor_load(demand, lengths=(5, 10, 20), masses=(25, 50),
                                 mass_ratio=52.6, length_ratio=10.74)  # fmt: skip
    upper, lower, *bars = fig.axes
    assert len(bars) == 2 and all("Froude" in b.get_ylabel() for b in bars)
    for ax, n_curves in ((upper, 3), (lower, 2)):
        markers = _markers(ax)
        assert len(markers) == n_curves and all(len(m.get_offsets()) == 3 for m in markers)
        assert any("universal motor curve" in t.get_text() for t in ax.get_legend().texts)
        # colours carry the Froude number
        np.testing.assert_allclose(markers[0].get_array(), FROUDE)
    assert [t.get_text() for t in upper.get_legend().texts][-3:] == ["L = 5", "L = 10", "L = 20"]
    assert "M = 52.6" in upper.get_title() and "L = 10.74" in lower.get_title()
    assert "r = 25" in fig._suptitle.get_text() and "b* = 0.1" in fig._suptitle.get_text()
    # markers sit at (torque term, speed term)
    load = demand.load(10.74, np.array([25.0, 50.0])[:, None], 43.0)
    off = _markers(lower)[1].get_offsets()
    np.testing.assert_allclose(off[:, 0], load.torque_term[1])
    np.testing.assert_allclose(off[:, 1], load.speed_term[1])
    fig.savefig(tmp_path / "fig12.png")
    assert (tmp_path / "fig12.png").stat().st_size > 20_000


def test_fig12_leaves_out_failed_points(demand, monkeypatch):
    def broken(fp, losses, **kw):
        raise qb.EnergeticsError(qb.EnergeticsStatus.LOSS_STRIDE, "injected")

    fr = [0.6, 1.5]
    partial = drive.gait_demand(SHAPE, fr, losses=LOSSES)
    monkeypatch.setattr(demand_module, "energetics", broken)
    failed = drive.gait_demand(SHAPE, [1.0], losses=LOSSES)
    with pytest.raises(qb.ParameterError, match="no Froude number with a gait: Fr = 1"):
        drive.fig12_motor_load(failed)
    status = np.array(["ok", "loss stride"])
    fields = {**vars(partial), "status": status}
    one_bad = drive.GaitDemand(**fields)
    fig = drive.fig12_motor_load(one_bad, lengths=[10], masses=[50], zoom=False)
    assert all(len(m.get_offsets()) == 1 for m in _markers(fig.axes[0]))
    assert "1 of 2 Froude numbers without a gait" in fig._suptitle.get_text()


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda d: drive.gait_demand(SHAPE, []), "froude is empty"),
        (lambda d: drive.gait_demand(SHAPE, [1.0, -1.0]), "at index 1"),
        (lambda d: drive.gait_demand("shape", [1.0]), "quadbound.Shape"),
        (lambda d: drive.gait_demand(SHAPE, [1.0], losses=0.1), "quadbound.Losses"),
        (lambda d: drive.gait_demand(SHAPE, [1.0], apex_height=-1), "apex_height"),
        (lambda d: drive.fig12_motor_load(d, lengths=[]), "lengths"),
        (lambda d: drive.fig12_motor_load(d, masses=[10, -1]), "masses = -1.0"),
        (lambda d: drive.fig12_motor_load(d, reduction=0), "reduction"),
        (lambda d: drive.fig12_motor_load(d, reduction=-1, efficiency=0.9), "reduction = -1"),
        (lambda d: drive.fig12_motor_load(d, efficiency=1.5), "efficiency"),
        (lambda d: drive.fig12_motor_load(d, factors="x"), "factors = 'x'"),
        (lambda d: drive.fig12_motor_load(d.to_xarray()), "must be a GaitDemand"),
    ],
)
def test_bad_input_errors(demand, call, match):
    with pytest.raises(qb.ParameterError, match=match):
        call(demand)


def test_lazy_reexport():
    assert drive.fig12_motor_load is figures.fig12_motor_load
    assert "fig12_motor_load" in drive.__all__ and "gait_demand" in drive.__all__


runner = CliRunner()


def test_cli_fig12(tmp_path):
    out = tmp_path / "sub" / "f12.png"
    args = ["drives", "fig12", "--out", str(out), "--points", "3", "--lengths", "5,20",
            "--masses", "50", "--leg-damping", "0.2"]  # fmt: skip
    res = runner.invoke(app, args, env={"COLUMNS": "200"})
    assert res.exit_code == 0, res.output
    assert out.stat().st_size > 20_000 and "pronk" in res.output and "wrote" in res.output


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--lengths", "a,b"), "--lengths 'a,b' is invalid"),
        (("--masses", "10,-1"), "--masses '10,-1' is invalid"),
        (("--froude-min", "2", "--froude-max", "1"), "--froude-max 1 is below"),
        (("--points", "0"), "--points 0"),
        (("--factors", "pap"), "did you mean 'paper'"),
        (("--efficiency", "2"), "efficiency = 2.0"),
        (("--out", "DIR"), "is a directory"),
        (("--r", "-1"), "r = -1.0"),
        (("--leg-damping", "-1"), "leg_damping"),
    ],
)
def test_cli_fig12_bad_input_one_line(tmp_path, args, message):
    args = [str(tmp_path) if a == "DIR" else a for a in args]
    res = runner.invoke(app, ["drives", "fig12", "--out", str(tmp_path / "f.png"), *args])
    assert res.exit_code == 2, res.output
    out = res.output.strip()
    assert out.startswith("error:") and message in out and len(out.splitlines()) == 1
