"""The explorer's computation without the page: the gait it shows is `quadbound gait`'s, a drag
follows the family, failures are statuses, and a design's stored evaluations re-rank to its own
performance index."""

from __future__ import annotations

import math

import numpy as np
import pytest

from quadbound.design.evaluations import read_evaluations
from quadbound.errors import ParameterError
from quadbound.explore import solve_gait
from quadbound.explore.design_view import rank
from quadbound.explore.map_view import cell_inputs
from quadbound.explore.solve import START
from quadbound.study import open_sweep

from .conftest import cli_gait

KEYS = ("theta_apex", "gamma_back", "gamma_front", "stride_time", "cost_of_locomotion",
        "hip_torque", "hip_speed_max", "total_loss")  # fmt: skip


def _flat(snap) -> dict:
    fp, e = snap.fixed_point, snap.energetics
    return {**{k: getattr(fp, k) for k in KEYS[:4]}, **{k: getattr(e, k) for k in KEYS[4:]}}


def test_gait_is_the_cli_gait_after_a_drag():
    """Continued step by step from the start gait (a dragged r slider), the gait at r = 23 is
    the one `quadbound gait` finds from its own cold start, to the solver's tolerance."""
    snap = solve_gait(START)
    assert snap.ok and snap.start == "pronk"
    for r in np.arange(20.5, 23.01, 0.5):
        snap = solve_gait({**START, "r": r}, snap.fixed_point.unknowns)
        assert snap.ok and snap.start == "continued", snap.message
    reference = cli_gait({**START, "r": 23.0})
    for key, value in _flat(snap).items():
        assert value == pytest.approx(reference[key], rel=1e-7, abs=1e-9), key
    assert snap.fixed_point.phases == reference["phases"]
    stride = snap.trajectory
    assert stride.time[-1] == pytest.approx(snap.fixed_point.stride_time, abs=0.011)
    energy = stride.energy  # a passive stride: the sampled energy is conserved
    assert np.ptp(energy) < 1e-6 * abs(energy).max()


def test_no_gait_is_a_status_with_the_solvers_reason():
    snap = solve_gait({**START, "froude": 3.0, "apex_height": 1.0, "r": 5.0})
    assert not snap.ok
    assert snap.status == "no gait"
    assert snap.message == "no pronk at this apex height and speed to start from"
    assert snap.trajectory is None


@pytest.mark.parametrize(
    ("name", "value", "needle"),
    [("r", "abc", "r = 'abc' is not a number"), ("p", -0.2, "p = -0.2 is invalid: it must be > 0"),
     ("leg_damping", "nan", "must be finite")],
)  # fmt: skip
def test_bad_input_names_the_parameter(name, value, needle):
    with pytest.raises(ParameterError, match=needle.replace("(", r"\(")):
        solve_gait({**START, name: value})


def test_map_cell_inputs_are_the_stores(sweep_store):
    ds = open_sweep(sweep_store)
    values, guess = cell_inputs(ds, {"r": 22.0, "p": 0.5})
    assert values["r"] == 22.0 and values["p"] == 0.5 and values["pitch_rate"] == 1.0
    assert values["leg_damping"] == ds.attrs["leg_damping"]
    cell = ds.sel(r=22.0, p=0.5)
    snap = solve_gait(values, guess)
    assert snap.ok and snap.start == "continued"
    assert snap.fixed_point.gamma_back == pytest.approx(float(cell.gamma_back), abs=1e-8)
    assert snap.energetics.cost_of_locomotion == pytest.approx(
        float(cell.cost_of_locomotion), rel=1e-6
    )


def test_stored_evaluations_rerank_to_the_designs_index(small_design, design_folder):
    """At the design's weights and cost the stored evaluations give the design's own P.I. at
    every shape, and its optimum; other weights move the optimum along the front."""
    ev = read_evaluations(design_folder)
    inputs = small_design.inputs
    w_e = inputs.weights[0] / sum(inputs.weights)
    pi = rank(ev, inputs.cost, w_e)
    ours = small_design.shapes.performance_index.values
    both = np.isfinite(ours)
    assert np.array_equal(both, np.isfinite(pi))
    np.testing.assert_allclose(pi[both], ours[both], rtol=1e-12)
    best = np.unravel_index(int(np.nanargmax(pi)), pi.shape)
    assert {d: int(i) for d, i in zip(ev.status.dims, best, strict=True)} == {
        d: i for d, i in small_design.optimum_index.items() if d != "pair"
    }
    payload_only = rank(ev, inputs.cost, 0.0)
    k = int(np.nanargmax(payload_only))
    assert ev.payload.values.reshape(-1)[k] == np.nanmax(ev.payload.values)
    assert set(ev.attrs["drives"]) >= {int(d) for d in ev.drive.values.reshape(-1) if d >= 0}
    assert not math.isnan(ev.attrs["design_inputs"]["w_e"])
