"""Sizing (eqs. 48-55), the motor-load curve (eq. 46) and the Table 4 check."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from quadbound.drive import (
    LIMITS,
    PAPER_FACTORS,
    check_table4,
    combine,
    motor_load,
    pair,
    size,
    size_drive,
    size_pairs,
)
from quadbound.errors import ParameterError

G = 9.81
PAPER = dict(target_mass=10.0, motor_mass=0.190, motor_size=34.08e-3, reduction=43.0)
SHAPE = dict(r=25.0, p=0.7431, j=1.0)
# small enough that neither limit binds: L_min = (43/75.2)^2 = 0.33 << 10.74, M_max ~ 2060 >> 52.6
SMALL = dict(hip_torque=0.01, hip_speed=1.0)


def paper_size(**kw):
    args = {**PAPER, **SHAPE, **SMALL, **kw}
    return size(args.pop("target_mass"), args.pop("motor_mass"), args.pop("motor_size"),
                args.pop("reduction"), **args)  # fmt: skip


# ---- Table 4 ------------------------------------------------------------------------------------
def test_table4_consistent_entries_reproduced():
    res = paper_size()
    assert res.binding_limit.item() == "none"
    assert float(res.payload) == pytest.approx(8.625, abs=0.001)
    assert float(res.leg_length) == pytest.approx(0.3661, abs=0.0001)
    assert float(res.leg_stiffness) == pytest.approx(3349, abs=1)  # per physical leg
    assert float(res.virtual_leg_stiffness) == pytest.approx(2 * float(res.leg_stiffness))
    assert float(res.length_ratio) == pytest.approx(10.743, abs=0.001)
    assert float(res.mass_ratio) == pytest.approx(10 / 0.19)
    assert float(res.body_length) == pytest.approx(0.5441, abs=0.0001)  # 2 p l0
    assert float(res.inertia) == pytest.approx(10 * (0.7431 * 0.36613) ** 2, rel=1e-4)


def test_table4_check_flags_the_inconsistent_entries():
    check = check_table4()
    assert check.binding_limit == "none"
    assert {e.parameter for e in check.inconsistent} == {"motor_mass", "body_length", "inertia"}
    assert check["motor_mass"].computed == pytest.approx(0.190, abs=0.001)
    assert "10x too small" in check["motor_mass"].reason
    assert "2 p l0 = 544.1 mm" in check["body_length"].reason
    assert "m (0.540 m)^2 = 2.916" in check["inertia"].reason
    for name in ("payload", "leg_length", "leg_stiffness", "motor_size", "robot_mass"):
        assert check[name].consistent, name
    assert check.to_xarray().sizes["entry"] == len(check.entries)
    assert "INCONSISTENT" in str(check)


def test_table4_check_reports_unconstrained_values_even_if_limits_bind():
    check = check_table4(hip_torque=1.0, hip_speed=20.0)
    assert check.binding_limit != "none"
    assert check["payload"].consistent and check["leg_length"].consistent


# ---- limits -------------------------------------------------------------------------------------
def test_gearhead_speed_limit_binds_and_lengthens_the_leg():
    res = paper_size(hip_speed=10.0, hip_torque=0.001)
    l_min = (43 * 10.0 / 75.2) ** 2
    assert bool(res.speed_limited) and res.binding_limit.item() == "gearhead_speed"
    assert float(res.length_ratio) == pytest.approx(l_min)
    # M recomputed from eq. (49): heavier than the target
    assert float(res.mass_ratio) == pytest.approx(224.2 * l_min**3 / 5282.0)
    assert float(res.robot_mass) > 10.0
    # the speed constraint holds with equality: i omega* sqrt(g/l0) = omega_g* sqrt(g/s_m)
    motor_speed = 43 * 10.0 * math.sqrt(G / float(res.leg_length))
    assert motor_speed == pytest.approx(75.2 * math.sqrt(G / 34.08e-3))


def test_thermal_limit_binds_and_caps_the_mass():
    res = paper_size(hip_torque=1.0)
    n_g = math.exp(-0.01 * 3)  # 43:1 needs 3 stages at exp(1.4 N)
    assert float(res.efficiency) == pytest.approx(n_g)
    assert res.binding_limit.item() == "thermal"
    m_max = 43 * n_g * 5.3 / (1.0 * float(res.length_ratio))
    assert float(res.mass_ratio) == pytest.approx(m_max)
    assert float(res.robot_mass) < 10.0
    # dimensional check: m g l0 tau* / (i n) = tau_max* m_m g s_m at the limit
    lhs = float(res.robot_mass) * G * float(res.leg_length) * 1.0 / (43 * n_g)
    assert lhs == pytest.approx(5.3 * 0.19 * G * 34.08e-3)


def test_mass_max_equals_printed_form_when_speed_limit_binds():
    """(52) prints L_min^-1: identical to the applicable L whenever L_min binds."""
    res = paper_size(hip_speed=10.0, hip_torque=0.5)
    assert bool(res.speed_limited)
    printed = 43 * float(res.efficiency) * 5.3 / 0.5 / float(res.length_ratio_min)
    assert float(res.mass_ratio_max) == pytest.approx(printed)


def test_payload_negative_flagged():
    res = paper_size(motor_mass=2.0)
    assert float(res.payload) < 0 and res.binding_limit.item() == "payload_negative"
    assert not bool(res.feasible)


def test_constraints_hold_everywhere_on_a_random_batch():
    rng = np.random.default_rng(0)
    n = 5000
    s_m = rng.uniform(0.008, 0.08, n)
    m_m = 5282 * s_m**3 * rng.uniform(0.7, 1.3, n)
    i_g = np.exp(rng.uniform(0, 7, n))
    tau, omega = rng.uniform(0, 0.3, n), rng.uniform(0, 8, n)
    res = size(10.0, m_m, s_m, i_g, hip_torque=tau, hip_speed=omega, **SHAPE)
    assert res.shape == (n,)
    f = PAPER_FACTORS
    motor_speed = i_g * omega * np.sqrt(G / res.leg_length)
    assert np.all(motor_speed <= f.omega_g * np.sqrt(G / s_m) * (1 + 1e-9))
    motor_torque = res.robot_mass * G * res.leg_length * tau / (i_g * res.efficiency)
    assert np.all(motor_torque <= f.tau_max * m_m * G * s_m * (1 + 1e-9))
    assert np.all(res.length_ratio >= res.length_ratio_density)
    assert set(np.unique(res.binding_limit)) <= set(LIMITS)
    assert np.all((res.binding_limit == "payload_negative") == (res.payload < 0))


# ---- broadcasting, speed, validation ------------------------------------------------------------
def test_broadcasting_over_motor_x_reduction_grid():
    s = np.geomspace(0.01, 0.06, 7)[None, :]
    g = np.geomspace(3, 500, 5)[:, None]
    res = size(10.0, 5282 * s**3, s, g, **SHAPE, **SMALL)
    assert res.shape == (5, 7)
    one = size(10.0, 5282 * s[0, 3] ** 3, s[0, 3], g[2, 0], **SHAPE, **SMALL)
    assert float(one.payload) == pytest.approx(res.payload[2, 3])
    ds = res.to_xarray(dims=("reduction", "motor"))
    assert ds["payload"].dims == ("reduction", "motor") and ds["payload"].attrs["units"] == "kg"


def test_vectorised_sizing_is_fast():
    n = 200_000
    s = np.full(n, 0.03)
    start = time.perf_counter()
    size(10.0, 0.15, s, np.linspace(3, 300, n), **SHAPE, **SMALL)
    assert time.perf_counter() - start < 2.0


def test_efficiency_from_stages_or_given():
    from_stages = paper_size(stages=2)
    assert float(from_stages.efficiency) == pytest.approx(math.exp(-0.02))
    given = paper_size(efficiency=0.72)
    assert float(given.efficiency) == 0.72
    refit = paper_size(factors="refit")
    assert float(refit.efficiency) == pytest.approx(math.exp(-0.12388 * 3), rel=1e-3)
    with pytest.raises(ParameterError, match="not both"):
        paper_size(stages=3, efficiency=0.7)


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        (dict(target_mass=-10.0), "target_mass = -10.0 is invalid: it must be finite and > 0"),
        (dict(motor_size=np.array([0.03, np.nan])), "motor_size = nan (at index 1)"),
        (dict(efficiency=1.2), "efficiency = 1.2 is invalid: it must be in (0, 1]"),
        (dict(hip_torque=-0.1), "hip_torque = -0.1 is invalid: it must be finite and >= 0"),
        (dict(rho=0.0), "rho = 0.0 is invalid"),
        (dict(r="stiff"), "r = 'stiff' is not a number"),
        (dict(factors="papr"), "did you mean 'paper'"),
    ],
)
def test_bad_input_names_parameter_value_and_range(kw, message):
    with pytest.raises(ParameterError) as err:
        paper_size(**kw)
    assert message in str(err.value)


def test_to_dict_has_the_documented_keys():
    d = paper_size().to_dict()
    for key in ("mass_ratio", "length_ratio", "leg_length", "leg_stiffness", "body_length",
                "inertia", "payload", "binding_limit", "mass_ratio_target",
                "length_ratio_density", "length_ratio_min", "mass_ratio_max",
                "mass_ratio_density", "motor_load", "feasible"):  # fmt: skip
        assert key in d, key
    assert isinstance(d["payload"], float) and d["binding_limit"] == "none"
    assert d["payload_ratio"] == pytest.approx(8.6257 / 0.19, rel=1e-4)


# ---- catalogue-based sizing ---------------------------------------------------------------------
def test_size_drive_by_catalogue_ids():
    # maxon EC-max 30 40 W (190 g) with a GP 32 C ceramic 51:1, 3 stages (a compatible pair)
    res = size_drive(10.0, "272768", "166939", **SHAPE, **SMALL)
    pairs = pair("272768", "166939")
    assert res.shape == ()
    assert float(res.motor_mass) == pytest.approx(0.190)
    assert float(res.reduction) == pytest.approx(pairs.reduction[0])
    cat = size_drive(10.0, "272768", "166939", limits="catalogue", **SHAPE, **SMALL)
    # catalogue mode uses the real gearhead mass (eq. 53)
    expected = 10.0 - 4 * (0.190 + pairs.gearhead_mass_kg[0])
    assert float(cat.payload) == pytest.approx(expected)
    many = size_drive(10.0, ["272768", "272763"], "166939", **SHAPE, **SMALL)
    assert many.shape == (2,)
    with pytest.raises(ParameterError, match="not in the catalogue"):
        size_drive(10.0, "nope", "166939", **SHAPE, **SMALL)
    with pytest.raises(ParameterError, match="limits"):
        size_drive(10.0, "272768", "166939", limits="both", **SHAPE, **SMALL)


def test_size_pairs_over_all_compatible_pairs():
    pairs = combine()
    res = size_pairs(pairs, 10.0, hip_torque=0.05, hip_speed=3.0, **SHAPE)
    own = size_pairs(pairs, 10.0, hip_torque=0.05, hip_speed=3.0, limits="catalogue", **SHAPE)
    assert res.shape == own.shape == (len(pairs),)
    assert np.all(np.isfinite(res.mass_ratio)) and np.all(np.isfinite(own.mass_ratio))
    # with catalogue limits the real (refit-like) thermal ratings bind far more often
    assert np.mean(own.thermal_limited) > np.mean(res.thermal_limited)


# ---- the motor-load curve -----------------------------------------------------------------------
def test_motor_load_matches_dimensional_torque_speed_line():
    """Eq. (46) derived from (41)-(45): compare with omega/omega_o + tau/tau_stall directly."""
    m, l0, m_m, s_m, i_g, n_g = 10.0, 0.366, 0.19, 0.03408, 43.0, 0.9
    tau_star, omega_star = 0.02, 1.5
    omega_hip = omega_star * math.sqrt(G / l0)  # (42)
    tau_hip = tau_star * m * G * l0  # (41)
    omega_o = 316.9 * math.sqrt(G / s_m)  # (45)
    tau_stall = 33.0 * m_m * G * s_m  # (44)
    direct = i_g * omega_hip / omega_o + tau_hip / (i_g * n_g) / tau_stall  # (43)
    load = motor_load(tau_star, omega_star, l0 / s_m, m / m_m, i_g, n_g, "paper")
    assert float(load.value) == pytest.approx(direct, rel=1e-12)
    assert float(load.speed_term) == pytest.approx(i_g * omega_star / (316.9 * math.sqrt(l0 / s_m)))
    assert bool(load.feasible)


def test_motor_load_broadcasts_and_reports_infeasible():
    load = motor_load([0.01, 0.5], [1.0, 30.0], 10.0, 50.0, 43.0, 0.9)
    assert load.value.shape == (2,)
    assert load.feasible.tolist() == [True, False]
    assert set(load.to_dict()) == {"speed_term", "torque_term", "value", "feasible"}


def test_result_is_frozen_and_does_not_alias_inputs():
    s = np.array([0.02, 0.03])
    res = size(10.0, 5282 * s**3, s, 43.0, **SHAPE, **SMALL)
    s[:] = 1.0
    assert res.motor_size.tolist() == [0.02, 0.03]
    with pytest.raises(ValueError):
        res.payload[0] = 0.0
    with pytest.raises(AttributeError):
        res.payload = res.payload
    ds = res.to_xarray()
    assert ds["limit_code"].attrs["flag_meanings"].split() == list(LIMITS)
    assert ds["target_mass"].shape == (2,)
