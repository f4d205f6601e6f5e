"""The design search: the optimum is the maximum of eq. (56) over what was evaluated, the sheet
is consistent, Table 4 is reproduced, infeasible targets fail clearly."""

import json
import math
import re
from dataclasses import replace

import numpy as np
import pytest

import quadbound as qb
from quadbound import defaults
from quadbound.design import REASONS, design, design_sheet, pareto_mask, performance_index
from quadbound.design.checks import COSTS, MachineChecks, reflected_inertia, torque_demand
from quadbound.design.drives import continuous_over_peak
from quadbound.drive import (
    TABLE4_PRINTED,
    DriveLimits,
    check_table4,
    combine,
    get_factors,
    load_gearheads,
    load_motors,
    size_pairs,
)
from quadbound.energetics import stride_profile
from quadbound.energetics._profile import stride_torques
from quadbound.errors import ParameterError
from quadbound.gait import GaitTargets

GRID = {"r": np.array([15.0, 20.0, 25.0, 30.0]), "p": np.array([0.4, 0.6, 0.8])}
G = 9.81
# what a recommended maxon drive is ordered by: an order number or a designation (PROVENANCE.md)
ORDERABLE = re.compile(
    r"\d{6}"  # a maxon part number
    r"|maxon GPX? (\d+), \1 mm, \d+(\.\d+)?:1, [1-9]-stage, [A-Za-z][A-Za-z ,]*"  # gearhead
    r"|maxon ECX SPEED (\d+) [LM], \3 mm(, [A-Za-z ]+)+, \d+ V, \d+ rpm/V"  # motor
)


MODES = {
    "paper, catalogue limits": dict(limits="catalogue", cost="paper", checks=MachineChecks.paper()),
    "paper, factor limits": dict(limits="factors", cost="paper", checks=MachineChecks.paper()),
    "machine checks": dict(),  # the defaults: specific resistance, stride torque, geometry
}


@pytest.fixture(scope="module", params=list(MODES))
def result(request):
    return design(10.0, grid=GRID, **MODES[request.param])


def _cost(result):
    return result.shapes[COSTS[result.inputs.cost]]


def _reaching(result) -> np.ndarray:
    """The shapes whose robot weighs the target mass within 0.1 % (all, when none does)."""
    mass = result.shapes.robot_mass.values
    with np.errstate(invalid="ignore"):
        ok = np.abs(mass / result.inputs.target_mass - 1) <= 1e-3
    return ok if ok.any() else np.isfinite(mass)


def test_optimum_is_the_maximum_of_the_index_over_the_stored_evaluations(result):
    ds = result.shapes
    cost, payload = _cost(result).values, ds.payload.values
    ok = np.isfinite(cost) & np.isfinite(payload) & _reaching(result)
    # eq. (56) written out again: w_e min(e*)/e* + w_p m_p/max(m_p) over the feasible shapes
    # that reach the target mass (a design is for its target)
    pi = np.where(ok, 0.5 * cost[ok].min() / cost + 0.5 * payload / payload[ok].max(), np.nan)
    np.testing.assert_allclose(ds.performance_index.values, pi, rtol=1e-14, equal_nan=True)
    i, k = np.unravel_index(np.nanargmax(pi), pi.shape)
    assert (result.optimum_index["r"], result.optimum_index["p"]) == (i, k)
    o = result.optimum
    assert (o.r, o.p) == (ds.r.values[i], ds.p.values[k])
    assert o.performance_index == pytest.approx(np.nanmax(pi), rel=1e-14)
    assert o.payload == pytest.approx(payload[i, k], rel=1e-12)
    assert getattr(o, COSTS[result.inputs.cost]) == pytest.approx(cost[i, k], rel=1e-9)


def test_best_drive_per_shape_is_the_best_over_all_pairs(result):
    """The drive classes give the same best payload as sizing every one of the orderable pairs;
    the feasible count is over all pairs (the design's: those with position sensing)."""
    pairs, ds, checks = result.pairs, result.shapes, result.inputs.checks
    assert len(pairs) == int((~combine().motor_sensorless).sum())
    ratio = continuous_over_peak(pairs, get_factors("paper"), result.inputs.limits)
    for i, k in ((0, 0), (2, 1), (3, 2)):
        pt = ds.isel(r=i, p=k)
        profile = stride_profile(qb.Shape(float(pt.r), float(pt.p), 1.0),
                                 (1.2, float(pt.theta_apex), 1.5, 1.0),
                                 (float(pt.gamma_back), float(pt.gamma_front)))  # fmt: skip
        c = reflected_inertia(pairs.rotor_inertia_kg_m2, pairs.reduction, 10.0, 224.2, checks)
        peak, rms = stride_torques(profile.arrays(), float(pt.hip_torque),
                                   checks.leg_mass_fraction, c)  # fmt: skip
        tau = torque_demand(float(pt.hip_torque), rms, peak, ratio, checks)
        s = size_pairs(
            pairs,
            10.0,
            limits=result.inputs.limits,
            hip_torque=tau,
            r=float(pt.r),
            hip_speed=float(pt.hip_speed_max),
            p=float(pt.p),
            j=1.0,
        )
        ok = (s.payload >= 0) & (s.motor_load < 1) & (s.robot_mass <= 10.0 * (1 + 1e-9))
        assert int(ok.sum()) == int(pt.feasible_pairs)
        best = np.max(np.where(ok & pairs.orderable, s.payload, -np.inf))
        assert float(pt.payload) == pytest.approx(best, rel=1e-14)
        assert s.payload[int(pt.drive)] == pytest.approx(best, rel=1e-14)


def test_evaluations_are_all_counted(result):
    assert sum(result.counts.values()) == len(result.pairs) * result.shapes.status.size
    assert set(result.counts) == set(REASONS.values())
    assert result.counts["feasible"] == int(result.shapes.feasible_pairs.sum())


def test_sheet_entries_are_consistent(result):
    o = result.optimum
    m, l0 = o.robot_mass, o.leg_length
    assert o.leg_stiffness == pytest.approx(o.r * m * G / (2 * l0), rel=1e-12)
    assert o.half_hip_separation == pytest.approx(o.p * l0, rel=1e-12)
    assert o.body_length == pytest.approx(2 * o.p * l0, rel=1e-12)
    assert o.inertia == pytest.approx(o.j * m * (o.p * l0) ** 2, rel=1e-12)
    assert l0 == pytest.approx(o.length_ratio * o.motor_size, rel=1e-12)
    assert m == pytest.approx(o.mass_ratio * o.motor_mass, rel=1e-12)
    pair = result.pairs.take([result.optimum_index["pair"]])
    assert (o.motor, o.gearhead) == (pair.motor_order_code[0], pair.gearhead_order_code[0])
    if result.inputs.limits == "factors":  # eq. (54)-(55) with the paper's gear mass law
        gear = (o.reduction / 124.6) ** 0.2
    else:  # eq. (53) with the catalogue's gearhead mass
        gear = pair.gearhead_mass_kg[0] / pair.motor_mass_kg[0]
        assert o.efficiency == pair.efficiency[0]
    assert o.payload == pytest.approx(o.motor_mass * (o.mass_ratio - 4 * (1 + gear)), rel=1e-12)
    assert o.drive_mass + o.payload == pytest.approx(m, rel=1e-12)
    assert o.speed == pytest.approx(o.froude * math.sqrt(G * l0), rel=1e-12)
    gait = qb.find_gait(qb.Shape(o.r, o.p, o.j), 1.2, o.froude, 1.0)
    assert o.stride_time == pytest.approx(gait.stride_time * math.sqrt(l0 / G), rel=1e-8)
    e = qb.energetics(gait, qb.Losses(0.1, 0.0, 100.0, 0.01))
    assert o.hip_torque == pytest.approx(e.hip_torque * m * G * l0, rel=1e-8)
    assert o.hip_speed == pytest.approx(e.hip_speed_max * math.sqrt(G / l0), rel=1e-8)
    assert o.speed_use <= 1 + 1e-12
    if result.inputs.checks.torque == "mean":
        assert o.torque_use <= 1 + 1e-12
    else:  # the safety factor times the RMS and the peak within their ratings
        assert o.rms_torque_use <= 1 + 1e-12 and o.peak_torque_use <= 1 + 1e-12
        assert max(o.rms_torque_use, o.peak_torque_use) == pytest.approx(1.0, rel=1e-9) or (
            o.binding_limit == "none"
        )
    # the motor's continuous torque through the gearhead: tau_max* m_m g s_m i_g n_g (Table 3),
    # or the pair's rating: min(motor, gearhead / (i_g n_g)) at the motor, times i_g n_g
    if result.inputs.limits == "factors":
        f = get_factors("paper")
        limit = f.tau_max * o.motor_mass * G * o.motor_size * o.reduction * o.efficiency
    else:
        limit = pair.output_cont_torque_Nm[0]
    assert o.hip_torque_limit == pytest.approx(limit, rel=1e-12)


def test_every_recommended_drive_can_be_ordered(result):
    """The optimum, the best pair of every shape and the sensitivity studies' picks: orderable
    catalogue rows, named by a part number or a designation, never by a scraped page name."""
    pairs, ds = result.pairs, result.shapes
    best = ds.drive.values[ds.drive.values >= 0]
    assert best.size > 0 and pairs.orderable[best].all()
    for code in (*pairs.motor_order_code[best], *pairs.gearhead_order_code[best]):
        assert ORDERABLE.fullmatch(code), code
    o = result.optimum
    assert ORDERABLE.fullmatch(o.motor) and ORDERABLE.fullmatch(o.gearhead)
    assert pairs.orderable[result.optimum_index["pair"]]
    for picks in (result.weight_sensitivity.motor, result.density_sensitivity.motor):
        assert all(ORDERABLE.fullmatch(str(m)) for m in picks.values if m)


def test_drive_class_representative_is_orderable_where_one_is():
    from quadbound.design.drives import drive_classes

    pairs = combine()
    reps, cls, sizes = drive_classes(pairs, DriveLimits.FACTORS)
    k = int(np.flatnonzero(sizes > 1)[0])
    members = np.flatnonzero(cls == k)
    rep = int(reps[k])
    assert rep in members
    # the representative made unorderable: another member of its class represents it
    flag = pairs.gearhead_orderable.copy()
    flag[rep] = False
    reps2, cls2, _ = drive_classes(replace(pairs, gearhead_orderable=flag), DriveLimits.FACTORS)
    np.testing.assert_array_equal(cls2, cls)
    assert reps2[k] != rep and reps2[k] in members
    # a class with no orderable member keeps a representative (it is counted, never chosen)
    flag[members] = False
    reps3, _, _ = drive_classes(replace(pairs, gearhead_orderable=flag), DriveLimits.FACTORS)
    assert reps3[k] in members and len(reps3) == len(reps)


def test_unorderable_best_pairs_are_never_recommended_but_still_counted(result):
    """A catalogue in which the best gearhead of every shape cannot be ordered: other (orderable)
    drives are recommended, the evaluation counts and feasible pairs are those of before."""
    motors, gears = load_motors(), load_gearheads()
    best = np.unique(result.shapes.drive.values[result.shapes.drive.values >= 0])
    hidden = np.unique(result.pairs.gearhead_index[best])
    kind = gears.id_kind.copy()
    kind[hidden] = "none"
    blocked = replace(gears, id_kind=kind)
    i = result.inputs
    d = design(10.0, grid=GRID, catalogue=(motors, blocked), limits=i.limits, cost=i.cost,
               checks=i.checks)  # fmt: skip
    assert d.counts == result.counts
    np.testing.assert_array_equal(d.shapes.feasible_pairs.values, result.shapes.feasible_pairs)
    assert (~d.pairs.orderable).sum() > (~result.pairs.orderable).sum()
    chosen = d.shapes.drive.values[d.shapes.drive.values >= 0]
    assert not np.isin(d.pairs.gearhead_index[chosen], hidden).any()
    assert d.pairs.orderable[chosen].all()
    assert d.pairs.gearhead_index[d.optimum_index["pair"]] not in hidden
    # the hidden pairs were the best: no shape's payload grew, the optimum's gearhead changed
    old, new = result.shapes.payload.values, d.shapes.payload.values
    had = np.isfinite(old)
    assert np.isnan(new[~had]).all()
    assert np.all(np.nan_to_num(new[had], nan=-1.0) <= old[had] * (1 + 1e-12))
    assert d.optimum.gearhead != result.optimum.gearhead


def test_table4_from_the_papers_drive_and_shape():
    """The paper's motor (0.190 kg, 34.08 mm, 43:1), shape and Table 3 factors: every entry
    the table check calls consistent is reproduced to its printed digits."""
    sheet = design_sheet(
        qb.Shape(25.0, 0.7431, 1.0),
        GaitTargets(1.2, 1.5, 0.0),
        qb.Losses(0.1, 0.0, 100.0, 0.01),
        10.0,
        (0.190, 0.03408, 43.0),
        checks=MachineChecks.paper(),
    )
    assert sheet.binding_limit == "none"
    check = check_table4()
    names = {
        "payload": "payload",
        "leg_length": "leg_length",
        "leg_stiffness": "leg_stiffness",
        "robot_mass": "robot_mass",
        "body_length": "body_length",
    }
    compared = 0
    for entry in check.entries:
        if entry.parameter in names and entry.consistent:
            value = getattr(sheet, names[entry.parameter])
            assert value == pytest.approx(TABLE4_PRINTED[entry.parameter], rel=1e-3)
            compared += 1
    assert compared >= 3  # payload, leg length, stiffness (and the robot mass)
    assert sheet.payload == pytest.approx(8.625, abs=1.5e-3)
    assert sheet.leg_length == pytest.approx(0.3661, abs=1e-4)
    assert sheet.leg_stiffness == pytest.approx(3349, rel=1e-3)
    # docs/errata.md, E11-E12: Table 4's "body length 540 mm" is 2 p l0 = 544 mm, its "j" is
    # m (2 p l0)^2
    assert sheet.body_length == pytest.approx(0.544, abs=1e-3)
    assert sheet.inertia == pytest.approx(10.0 * (0.7431 * 0.36613) ** 2, rel=1e-4)  # J = j m d^2


def test_weights_at_the_ends_pick_the_cheapest_and_the_heaviest_payload(result):
    ds, w = result.shapes, result.weight_sensitivity
    name = COSTS[result.inputs.cost]
    payload = np.where(_reaching(result), ds.payload, np.nan)
    cost = np.where(np.isfinite(payload), ds[name], np.nan)
    assert w[name].values[-1] == pytest.approx(np.nanmin(cost), rel=1e-14)  # w_e 1
    assert w.payload.values[0] == pytest.approx(np.nanmax(payload), rel=1e-14)  # w_e 0


def test_the_optimum_is_on_the_pareto_front(result):
    front = result.pareto
    assert len(front.front) >= 1
    o = result.optimum
    on = (front.r.values == o.r) & (front.p.values == o.p)
    assert on.sum() == 1
    # no front point dominates another
    x = np.stack([front.payload.values, -front[COSTS[result.inputs.cost]].values], axis=1)
    assert pareto_mask(x).all()


def test_pareto_mask_and_index_on_known_points():
    pts = np.array([[1.0, 1.0], [2.0, 0.5], [0.5, 2.0], [0.9, 0.9], [np.nan, 5.0], [2.0, 0.5]])
    np.testing.assert_array_equal(pareto_mask(pts), [True, True, True, False, False, True])
    pi = performance_index([1.0, 2.0, np.nan], [5.0, 10.0, 1.0], (0.5, 0.5))
    np.testing.assert_allclose(pi, [0.5 + 0.25, 0.25 + 0.5, np.nan])
    # an infeasible shape (no payload) has no index and sets neither the least cost nor the
    # largest payload, whatever its cost: the search ranks costs without masking them first
    pi = performance_index([1.0, 2.0, 0.5], [5.0, 10.0, np.nan], (0.5, 0.5))
    np.testing.assert_allclose(pi, [0.5 + 0.25, 0.25 + 0.5, np.nan])


def test_density_sensitivity_moves_the_leg_length_as_the_density_law_says(result):
    d = result.density_sensitivity
    assert d.rho.values[2] == pytest.approx(224.2)
    # where the density law sets l0 (no speed limit), eqs. (49)-(50): rho l0^3 = rho_m s_m^3 M,
    # and M m_m is the target mass; the catalogue's maxon motors have s_m^3 = m_m / rho_size
    # (their size from the fitted motor density), so l0 rho^(1/3) = cbrt(m rho_m / rho_size)
    # at every density, whatever drive the optimum takes there
    from quadbound.drive.catalogue import motor_density_used

    l0 = d.leg_length.values
    assert np.all(np.diff(l0) < 0)
    rho_m = get_factors("paper").rho_m
    law = np.cbrt(result.inputs.target_mass * rho_m / motor_density_used())
    np.testing.assert_allclose(l0 * np.cbrt(d.rho.values), law, rtol=1e-12)


def test_design_json_is_strict_json(result):
    text = result.to_json()
    data = json.loads(text)
    for key in (
        "target_mass",
        "r",
        "p",
        "j",
        "leg_length",
        "leg_stiffness",
        "body_length",
        "inertia",
        "payload",
        "motor",
        "gearhead",
        "reduction",
        "cost_of_locomotion",
        "performance_index",
    ):
        assert key in data
    assert "NaN" not in text and "Infinity" not in text


def test_no_feasible_drive_names_the_limits():
    with pytest.raises(qb.NoSolution, match="no feasible design for target_mass = 0.002 kg"):
        design(0.002, grid={"r": [20.0, 25.0], "p": [0.5, 0.6]})


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"target_mass": -1.0}, "target_mass = -1.0"),
        ({"target_mass": math.nan}, "target_mass = nan"),
        ({"weights": (-0.5, 0.5)}, "weight w_e = -0.5"),
        ({"weights": (0.0, 0.0)}, "at least one must be > 0"),
        ({"grid": {"q": [1.0, 2.0]}}, "grid parameter 'q' is unknown"),
        ({"limits": "nope"}, "limits = 'nope'"),
        ({"gait": {"speed": 2.0}}, "gait key 'speed' is unknown"),
        ({"rho": 0.0}, "rho = 0.0"),
    ],
)
def test_bad_input_is_refused_with_the_parameter_named(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        design(**{"target_mass": 10.0, "grid": GRID, **kwargs})


@pytest.mark.parametrize("rho", [112.1, 448.4])
def test_pruned_drive_search_finds_the_exhaustive_optimum(result, rho):
    from quadbound.design import drives, search

    inputs = result.inputs
    fixed = {"j": inputs.j, "apex_height": 1.2, "froude": 1.5, "pitch_rate": 1.0}
    flat = search._flat_inputs(result.shapes, fixed)
    demand, _ = drives._demand(result.shapes, flat, inputs.checks)
    idx, _, sizes = drives.drive_classes(result.pairs, inputs.limits)
    args = (demand, result.pairs.take(idx), sizes, 10.0, get_factors("paper"), inputs.limits)
    full = drives._evaluate_drives(*args, rho, G, inputs.checks)
    pruned = drives._evaluate_drives(*args, rho, G, inputs.checks, exhaustive=False)
    np.testing.assert_array_equal(pruned.payload, full.payload)
    np.testing.assert_array_equal(pruned.leg_length, full.leg_length)


def test_varied_speed_is_a_third_pareto_objective():
    d = design(10.0, grid={"r": [20.0, 25.0], "p": [0.4, 0.6], "froude": [1.2, 1.5]})
    assert d.shapes.status.dims == ("r", "p", "froude")
    assert "speed max" in d.pareto.attrs["objectives"]
    speed = d.shapes.speed.values
    l0 = d.shapes.leg_length.values
    froude = d.shapes.froude.values[None, None, :]
    np.testing.assert_allclose(speed, froude * np.sqrt(G * l0), rtol=1e-12)
    x = np.stack([d.pareto.payload, -d.pareto.specific_resistance, d.pareto.speed], axis=1)
    assert pareto_mask(x).all()
    # the optimum is the maximum of eq. (56), written out again, over all three grid axes
    cost, payload = d.shapes.specific_resistance.values, d.shapes.payload.values
    ok = np.isfinite(cost) & np.isfinite(payload)
    pi = np.where(ok, 0.5 * cost[ok].min() / cost + 0.5 * payload / payload[ok].max(), np.nan)
    i, k, f = np.unravel_index(np.nanargmax(pi), pi.shape)
    o = d.optimum
    assert (o.r, o.p, o.froude) == (d.shapes.r.values[i], d.shapes.p.values[k], froude[0, 0, f])
    assert o.payload == pytest.approx(payload[i, k, f], rel=1e-12)
    assert o.performance_index == pytest.approx(pi[i, k, f], rel=1e-14)


def test_design_sheet_on_the_optimum_reproduces_it(result):
    """design_sheet at the optimum's shape, gait and pair (Newton started from the optimum's
    gait) gives the optimum's sheet; with the defaults nothing needs passing, as design() and
    design_sheet() read the same ones (quadbound.defaults)."""
    from quadbound.design import design_sheet

    inputs = result.inputs
    given = dict(limits=inputs.limits, cost=inputs.cost, checks=inputs.checks)
    if inputs.checks == MachineChecks() and (inputs.limits, inputs.cost) == (
        defaults.LIMITS,
        defaults.COST,
    ):
        given = {}
    fp, pair = result.fixed_point, result.optimum_index["pair"]
    args = (fp.shape, fp.targets, inputs.losses, inputs.target_mass, result.pairs.take([pair]))
    sheet = design_sheet(*args, guess=tuple(fp.unknowns), **given)
    optimum = result.optimum
    assert (sheet.motor, sheet.gearhead) == (optimum.motor, optimum.gearhead)
    for name in ("payload", "robot_mass", "leg_length", "hip_torque_rms", "motor_load"):
        assert getattr(sheet, name) == pytest.approx(getattr(optimum, name), rel=1e-12), name
    assert sheet.active_hip_torque == pytest.approx(optimum.active_hip_torque, rel=1e-12)
    # without the premise check (the screen's robot): the same sizing, no active gait
    bare = design_sheet(*args, guess=tuple(fp.unknowns), premise=False, **given)
    assert math.isnan(bare.active_hip_torque) and math.isfinite(sheet.active_hip_torque)
    for name in ("payload", "robot_mass", "leg_length", "hip_torque_rms", "motor_load"):
        assert getattr(bare, name) == getattr(sheet, name), name
