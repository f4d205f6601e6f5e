"""Control on the stride map: Jacobians, the LQR law, closed-loop runs, saturation."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from reference import reference_stride

import quadbound as qb
from quadbound.control import (
    linearise,
    plot_basin,
    recovery_basin,
    stride_controller,
)
from quadbound.design.search import DEFAULT_LOSSES
from quadbound.errors import ParameterError

DESIGN = ((25.0, 0.25, 1.0), (1.2, 1.5, 1.0))
OTHERS = {
    "pronk": ((20.0, 0.6, 1.0), (1.2, 1.5, 0.0)),
    "bound_r15_p05": ((15.0, 0.5, 1.0), (1.2, 1.5, 1.0)),
    "bound_r30_p1": ((30.0, 1.0, 1.0), (1.2, 1.5, 1.0)),
}


def _gait(spec):
    shape, targets = spec
    fp = qb.find_gait(qb.Shape(*shape), *targets)
    assert fp.ok, fp.message
    return fp


@pytest.fixture(scope="module")
def design_gait():
    return _gait(DESIGN)


@pytest.fixture(scope="module")
def passive(design_gait):
    return linearise(design_gait)


@pytest.fixture(scope="module")
def lossy(design_gait):
    return linearise(design_gait, DEFAULT_LOSSES)


def test_passive_jacobian_matches_the_scipy_reference(passive):
    # independent: scipy DOP853 strides (tests/reference.py, rtol = atol = 1e-11), central
    # differences at h = 1e-4: truncation ~h^2 |F'''| / 6 ~ 1e-7, noise ~1e-11 / h ~ 1e-7
    x, u = passive.nominal_apex, passive.nominal_inputs
    shape = passive.shape
    z0 = np.r_[x, u[:2]]
    h = 1e-4

    def F(z):
        out = reference_stride(shape.r, shape.p, shape.j, *z)
        assert out["status"] == "ok"
        return out["apex"]

    jac = np.array([(F(z0 + h * e) - F(z0 - h * e)) / (2 * h) for e in np.eye(6)]).T
    np.testing.assert_allclose(passive.A, jac[:, :4], atol=2e-6)
    np.testing.assert_allclose(passive.B[:, :2], jac[:, 4:], atol=2e-6)


def test_torque_column_is_the_energy_injection(design_gait, passive):
    # the hip torques do work sum_i s_i tau dphi_i = tau sum |dphi_i| on the apex energy:
    # grad E . B[:, tau] = sum |dphi| (passive energetics' hip rotations, an independent code)
    e = qb.energetics(design_gait, qb.Losses())
    g = np.array([1.0, 0.0, passive.nominal_apex[2], 0.25**2 * passive.nominal_apex[3]])
    assert g @ passive.B[:, 2] == pytest.approx(np.sum(np.abs(e.hip_rotation)), rel=1e-6)
    # the touchdown angles do not change the energy, and grad E is a left eigenvector (1)
    np.testing.assert_allclose(g @ passive.B[:, :2], 0.0, atol=1e-7)
    np.testing.assert_allclose(g @ passive.A, g, atol=1e-7)


def test_energy_multiplier_of_the_passive_map_is_one(passive):
    assert passive.energy_multiplier == pytest.approx(1.0, abs=1e-7)
    assert passive.source == "passive gait"
    assert passive.nominal_inputs[2] == 0.0
    np.testing.assert_allclose(passive.residual, 0.0, atol=1e-9)


def test_lossy_jacobian_agrees_across_steps_and_tolerances(design_gait, lossy):
    # the lossy stride's liftoff times are noisy at ~5e-7 (module docstring): h = 5e-4 at the
    # default tolerance against h = 1e-3 at rtol = atol = 1e-12, to ~1e-3 (noise 5e-7 / h +
    # truncation h^2 |F'''|); a wrong column or sign would be off by O(1)
    tight = linearise(design_gait, DEFAULT_LOSSES, step=1e-3, rtol=1e-12, atol=1e-12)
    assert lossy.step == 5e-4
    np.testing.assert_allclose(lossy.A, tight.A, atol=2e-3)
    np.testing.assert_allclose(lossy.B, tight.B, atol=2e-3)
    assert lossy.source == "active gait"
    active = qb.active_gait(design_gait, DEFAULT_LOSSES)
    np.testing.assert_allclose(lossy.nominal_inputs, active.unknowns[1:], atol=1e-12)
    np.testing.assert_allclose(lossy.residual, 0.0, atol=1e-8)


def test_design_gait_is_open_loop_unstable(design_gait, passive, lossy):
    assert passive.open_loop_radius == pytest.approx(max(abs(v) for v in design_gait.eigenvalues))
    assert passive.open_loop_radius > 2.5
    assert lossy.open_loop_radius > 2.0


@pytest.mark.parametrize("which", ["design", *OTHERS])
def test_closed_loop_radius_below_one(which, design_gait):
    fp = design_gait if which == "design" else _gait(OTHERS[which])
    c = stride_controller(fp, DEFAULT_LOSSES)
    assert c.status == "ok", c.message
    assert c.stable
    assert c.spectral_radius < 1.0
    assert c.spectral_radius == pytest.approx(max(abs(v) for v in c.closed_loop_multipliers))
    lin = c.linearisation
    np.testing.assert_allclose(
        np.sort(np.abs(np.linalg.eigvals(lin.A - lin.B @ c.gain))),
        np.sort(np.abs(c.closed_loop_multipliers)),
    )
    assert c.gain.shape == (3, 4)
    assert c.nominal_apex.shape == (4,) and c.nominal_inputs.shape == (3,)


def _run(c, x0, strides, closed=True):
    x = np.array(x0, float)
    err = [np.linalg.norm(x - c.nominal_apex)]
    for _ in range(strides):
        x = c.step(x) if closed else c.advance(x, inputs=c.nominal_inputs)[0][0]
        err.append(np.linalg.norm(x - c.nominal_apex))
    return np.array(err)


@pytest.mark.parametrize("losses", [None, DEFAULT_LOSSES])
def test_closed_loop_converges_where_open_loop_diverges(design_gait, losses):
    c = stride_controller(design_gait, losses)
    x0 = c.nominal_apex + np.array([0.0, math.radians(0.5), 0.01, 0.02])
    closed = _run(c, x0, 10)
    open_ = _run(c, x0, 4, closed=False)
    # the error contracts like the closed-loop radius (~0.34) per stride: 0.34^10 ~ 2e-5
    assert closed[-1] < 10 * c.spectral_radius**10 * closed[0]
    assert closed[-1] < 1e-3 * closed[0]
    # open loop the error grows like the largest multiplier (~2.3-2.9) until the robot falls
    assert open_[2] > 3 * open_[0]
    assert not (open_[-1] < 10 * open_[0])  # grown ten times, or NaN: a stride failed


def test_the_law_is_a_type_and_an_unused_weight_is_bad_input(design_gait, passive):
    """A law is an object (LQR with its weights, Deadbeat with none): weights given to the
    deadbeat law, a law given twice and bad LQR weights are refused, naming what is wrong;
    the name and the object give the same law."""
    from quadbound.control import LQR, Deadbeat

    with pytest.raises(ParameterError, match="state_weights is invalid with method 'deadbeat'"):
        stride_controller(design_gait, linearisation=passive, method="deadbeat",
                          state_weights=(1, 1, 1, 1))  # fmt: skip
    with pytest.raises(ParameterError, match="not both"):
        stride_controller(design_gait, linearisation=passive, law=Deadbeat(), method="lqr")
    with pytest.raises(ParameterError, match="input_weights"):
        LQR(input_weights=(1.0, 0.0, 1.0))
    by_name = stride_controller(design_gait, linearisation=passive, method="deadbeat")
    by_type = stride_controller(design_gait, linearisation=passive, law=Deadbeat())
    np.testing.assert_array_equal(by_name.gain, by_type.gain)
    assert by_type.method == "deadbeat" and by_type.state_weights == by_type.input_weights == ()
    weighted = stride_controller(design_gait, linearisation=passive, law=LQR((1, 1, 1, 1)))
    assert weighted.state_weights == (1.0, 1.0, 1.0, 1.0) and weighted.method == "lqr"
    assert not np.allclose(
        weighted.gain, stride_controller(design_gait, linearisation=passive).gain
    )


def test_deadbeat_law_is_nilpotent_and_converges(design_gait):
    c = stride_controller(design_gait, DEFAULT_LOSSES, method="deadbeat")
    assert c.status == "ok" and c.method == "deadbeat"
    M = c.linearisation.A - c.linearisation.B @ c.gain
    np.testing.assert_allclose(M @ M, 0.0, atol=1e-10)
    assert np.abs(M).max() > 0.1  # not zero in one stride: four states, three inputs
    assert c.spectral_radius < 1e-6
    x0 = c.nominal_apex + np.array([0.0, math.radians(0.2), 0.005, 0.01])
    err = _run(c, x0, 4)
    # two strides of the linear map cancel the error; what is left is second order
    assert err[2] < 0.05 * err[0] and err[4] < 1e-3 * err[0]


def test_saturation_is_respected_and_counted(design_gait):
    lin = linearise(design_gait, DEFAULT_LOSSES)
    limit = lin.nominal_inputs[2] + 0.01
    angles = (math.radians(15.0), math.radians(22.0))
    c = stride_controller(design_gait, linearisation=lin, torque_limit=limit, angle_limits=angles)
    rng = np.random.default_rng(0)
    apex = c.nominal_apex + rng.normal(scale=[0.05, 0.1, 0.2, 0.3], size=(200, 4))
    u = c.inputs(apex)
    assert np.all(np.abs(u[:, 2]) <= limit)
    assert np.all((u[:, :2] >= angles[0]) & (u[:, :2] <= angles[1]))
    sat = c.saturated(apex)
    raw = c.unsaturated_inputs(apex)
    free = ~sat.any(axis=1)
    np.testing.assert_array_equal(u[free], raw[free])  # inside the limits: u* - K dx
    assert sat[:, 2].any() and sat[:, :2].any()
    np.testing.assert_array_equal(u[sat[:, 2], 2], np.sign(raw[sat[:, 2], 2]) * limit)
    np.testing.assert_allclose(c.inputs(c.nominal_apex), c.nominal_inputs)
    basin = recovery_basin(c, levels=2)
    assert basin.saturated_strides.sum() > 0
    unlimited = recovery_basin(stride_controller(design_gait, linearisation=lin), levels=2)
    assert unlimited.saturated_strides.sum() == 0


def test_angles_are_reoptimised_when_the_torque_saturates(design_gait):
    # at the drive's continuous limit (0.1302 m g l0, the design's), a speed deficit needs more
    # torque than there is: clipping the torque alone let those runs diverge (measured: 3 of 8
    # speed starts); with the angles re-optimised for the clipped torque none does
    lin = linearise(design_gait, DEFAULT_LOSSES)
    c = stride_controller(design_gait, linearisation=lin, torque_limit=0.1302)
    basin = recovery_basin(c)
    assert basin.saturated_strides[basin.kind == "speed"].sum() > 0
    assert not basin.diverged.any() and not basin.failed.any()
    assert basin.fractions()["speed"] >= 0.75
    # the re-optimised angles minimise the one-stride cost da' R_a da + x+' P x+
    x = c.nominal_apex + np.array([0.0, 0.0, -0.15, 0.0])
    u = c.inputs(x)
    assert c.saturated(x)[2]
    P, A, B = c.riccati, lin.A, lin.B

    def cost(angles):
        du = np.r_[angles, u[2]] - c.nominal_inputs
        xn = A @ (x - c.nominal_apex) + B @ du
        return du[:2] @ np.diag(c.input_weights[:2]) @ du[:2] + xn @ P @ xn

    for d in 1e-3 * np.array([[1, 0], [-1, 0], [0, 1], [0, -1]]):
        assert cost(u[:2] + d) > cost(u[:2])


def test_ground_step_shifts_the_start(design_gait):
    c = stride_controller(design_gait, DEFAULT_LOSSES)
    x = c.nominal_apex
    np.testing.assert_allclose(c.step(x), x, atol=1e-8)
    lower = x - np.array([0.02, 0, 0, 0])
    stepped = c.step(x, ground_step=0.02)
    direct, status, _ = c.advance(lower, inputs=c.nominal_inputs)
    np.testing.assert_allclose(stepped, direct[0])
    assert stepped[0] < x[0] - 0.01


def test_basin_recovers_at_the_design_gait(design_gait):
    c = stride_controller(design_gait, DEFAULT_LOSSES)
    basin = recovery_basin(c)
    fractions = basin.fractions()
    assert all(fractions[k] == 1.0 for k in ("speed", "pitch", "pitch_rate", "ground_step"))
    assert not basin.open_recovered.any()
    assert basin.seconds < 10.0
    # recovery means the error norm reaches the tolerance
    first = basin.recovery_stride[basin.recovered]
    rows = np.flatnonzero(basin.recovered)
    assert np.all(basin.error[rows, first] <= basin.tolerance)
    json.dumps(basin.to_dict())
    ds = basin.to_xarray()
    assert ds.sizes["stride"] == basin.strides + 1
    fig = plot_basin(basin)
    assert len(fig.axes) == 2


def test_not_stabilisable_is_a_status(passive, design_gait):
    # without the torque the energy multiplier (1) cannot be steered
    lin = dataclasses.replace(passive, B=passive.B * np.array([1.0, 1.0, 0.0]))
    c = stride_controller(design_gait, linearisation=lin)
    assert c.status == "not stabilisable"
    assert "PBH" in c.message
    assert not c.stable


def test_results_serialise(design_gait):
    c = stride_controller(design_gait, DEFAULT_LOSSES)
    d = json.loads(json.dumps(c.to_dict()))
    assert d["status"] == "ok"
    assert len(d["gain"]) == 3
    ds = c.to_xarray()
    assert ds["gain"].shape == (3, 4)
    assert ds["A"].shape == (4, 4) and ds["B"].shape == (4, 3)


def test_bad_inputs_raise(design_gait, passive):
    with pytest.raises(ParameterError):
        stride_controller(design_gait, linearisation=passive, torque_limit=-1.0)
    with pytest.raises(ParameterError):
        stride_controller(design_gait, linearisation=passive, state_weights=(1, 1, 1))
    with pytest.raises(ParameterError):
        stride_controller(design_gait, linearisation=passive, angle_limits=(0.5, 0.6))
    with pytest.raises(ParameterError):
        linearise("a gait")
    with pytest.raises(ParameterError):
        stride_controller(design_gait, linearisation=passive, method="pid")
    lossy = linearise(design_gait, DEFAULT_LOSSES)
    with pytest.raises(ParameterError):
        stride_controller(
            design_gait, linearisation=lossy, torque_limit=0.5 * lossy.nominal_inputs[2]
        )


def test_an_active_gait_gives_the_same_linearisation(design_gait, lossy):
    active = qb.active_gait(design_gait, DEFAULT_LOSSES)
    lin = linearise(active, targets=design_gait)
    np.testing.assert_array_equal(lin.A, lossy.A)
    np.testing.assert_array_equal(lin.nominal_inputs, lossy.nominal_inputs)
    with pytest.raises(ParameterError, match="targets"):
        linearise(active)


def test_law_from_another_model_s_jacobians(lossy):
    """linearisation_from_jacobians: the same A, B, x*, u* give the same law (gain, radius);
    another model's (here the lossy map's A, B scaled, at a moved orbit) gives the LQR of
    those, with the operating point's torque sign and shape kept."""
    from quadbound.control import linearisation_from_jacobians

    same = linearisation_from_jacobians(lossy, lossy.A, lossy.B, lossy.nominal_apex,
                                        lossy.nominal_inputs, residual=lossy.residual)  # fmt: skip
    a, b = stride_controller(None, linearisation=lossy), stride_controller(None, linearisation=same)
    assert np.allclose(a.gain, b.gain, rtol=1e-12, atol=1e-12)
    assert b.spectral_radius == pytest.approx(a.spectral_radius, rel=1e-12)
    assert same.eigenvalues == pytest.approx(lossy.eigenvalues, rel=1e-12)
    x = lossy.nominal_apex + np.array([0.0, -0.07, 0.0, 0.0])
    u = lossy.nominal_inputs * np.array([1.15, 1.28, 1.95])
    other = linearisation_from_jacobians(lossy, 1.1 * lossy.A, 0.9 * lossy.B, x, u,
                                         source="MuJoCo stride map")  # fmt: skip
    c = stride_controller(None, linearisation=other)
    assert c.stable and np.allclose(c.nominal_apex, x) and np.allclose(c.nominal_inputs, u)
    assert other.torque_sign == lossy.torque_sign and other.source == "MuJoCo stride map"
    assert np.allclose(c.inputs(x), u)  # at its own orbit the law returns its own inputs
