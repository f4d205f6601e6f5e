"""The findings checks: on synthetic maps with known answers (every verdict branch), and one
small real run through the CLI."""

import json
import math

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

from quadbound.cli import app
from quadbound.errors import ParameterError
from quadbound.study.figures import FIGURES
from quadbound.study.findings import (
    FINDINGS,
    REL_TOL,
    VERDICTS,
    Check,
    FindingResult,
    branch_jumps,
    branch_note,
    check_findings,
    combine,
    curvature,
    evaluate,
    fraction_verdict,
    gait_jump,
    monotonicity,
    results_to_dataset,
    row_minimum,
)

VARS = ("mechanical_cost", "ground_cost", "cost_of_locomotion")


def make_map(n, fn, count=9, *, holes=None, mech=None, ground=None, **fixed):
    """A synthetic map of figure ``n``: ``fn(y, x)`` (or ``fn(b, y, x)`` for Fig. 5) as the cost,
    ``mech`` / ``ground`` as its parts (default: half of it each); NaN and status 3 where
    ``holes(y, x)`` is true. The fixed values are the figure's, updated by ``fixed``."""
    fig = FIGURES[n]
    grid = fig.grid(count)
    names = list(grid)
    mesh = np.meshgrid(*grid.values(), indexing="ij")
    cost = fn(*mesh)
    parts = {
        "cost_of_locomotion": cost,
        "mechanical_cost": mech(*mesh) if mech else cost / 2,
        "ground_cost": ground(*mesh) if ground else cost / 2,
    }
    status = np.zeros(cost.shape, np.int32)
    if holes is not None:
        status[holes(*mesh)] = 3
    data = {k: (names, np.where(status == 0, v, np.nan)) for k, v in parts.items()}
    data["status"] = (names, status)
    return xr.Dataset(data, coords=grid, attrs={**fig.fixed, **fixed})


def by_key(results):
    return {r.key: r for r in results}


# --- building blocks ------------------------------------------------------------------------


def test_row_minimum_places():
    x = np.linspace(0, 1, 11)
    m = row_minimum(x, (x - 0.43) ** 2)
    assert m.where == "interior" and m.x == pytest.approx(0.4)
    assert m.refined == pytest.approx(0.43)  # the parabola is exact for a parabola
    assert m.local_minima == 1
    assert row_minimum(x, x).where == "edge"
    assert row_minimum(x, -x).x == 1.0
    row = (x - 0.43) ** 2
    row[5:] = np.nan  # the minimum would be at 0.4, next to the hole
    assert row_minimum(x, row).where == "fold edge"
    assert row_minimum(x, np.full(11, np.nan)).where == "no gait"
    assert row_minimum(x, np.cos(6 * np.pi * x)).local_minima == 3  # (ends are not minima here)


def test_monotonicity_with_tolerance_and_holes():
    x = np.linspace(0, 1, 9)
    assert monotonicity(1 + x) == "increasing"
    assert monotonicity(1 - x) == "decreasing"
    assert monotonicity(np.ones(9)) == "constant"
    flat = np.ones(9)
    flat[4] += 0.1 * REL_TOL  # solver noise: no change
    assert monotonicity(flat) == "constant"
    flat[4] += 10 * REL_TOL  # above the tolerance: a bump
    assert monotonicity(flat) == "mixed"
    assert monotonicity((x - 0.5) ** 2) == "mixed"
    # a hole: differences are never taken across it
    row = np.array([1.0, 2.0, np.nan, 0.5, 0.6])
    assert monotonicity(row) == "increasing"
    assert monotonicity(np.full(4, np.nan)) == "undetermined"


def test_curvature_kinds():
    x = np.linspace(-2, 2, 21)
    assert curvature(x, x**2)[0] == "convex"
    assert curvature(x, -(x**2))[0] == "concave"
    assert curvature(x, 3 * x + 1)[0] == "linear"
    kind, pos, neg, _ = curvature(x, x**3)
    assert kind == "mixed" and pos > 0 and neg > 0
    assert curvature(x, np.abs(x))[0] == "convex"  # a V: convex (one kink)
    # triples across a hole are skipped: concave on each side is concave
    row = -(x**2)
    row[10] = np.nan
    assert curvature(x, row)[0] == "concave"


def test_gait_jump_tells_a_new_branch_from_a_smooth_family():
    x = np.linspace(0, 1, 11)
    smooth = 2 + x
    jump, typical = gait_jump(x, smooth, 3)
    assert jump == pytest.approx(typical, rel=0.2)
    jumped = smooth.copy()
    jumped[0] = 4.0  # the end point belongs to another family
    jump, typical = gait_jump(x, jumped, 0)
    assert jump > 10 * typical
    assert all(math.isnan(v) for v in gait_jump(x, np.full(11, np.nan), 0))


def test_branch_jumps_on_a_map():
    ds = make_map(9, lambda j, w: 1 + w**2)
    t = 2 + 0.1 * ds["pitch_rate"] ** 2 + 0 * ds["j"]
    ds["stride_time"] = t.transpose("j", "pitch_rate")
    assert branch_note(FIGURES[9], ds) is None
    ds["stride_time"][4, 6:] = 5.0  # one row on another branch from pitch rate 1 on
    b = branch_jumps(ds, "pitch_rate", "j")
    assert b["along_x"] == 1 and b["along_y"] == 2 * 3
    assert b["pitch_rate"] == [0.5, 2.0]
    assert "another gait family" in branch_note(FIGURES[9], ds)


def test_verdict_rules():
    assert fraction_verdict(5, 5) == "agree"
    assert fraction_verdict(0, 5) == "disagree"
    assert fraction_verdict(2, 5) == "partly"
    assert fraction_verdict(0, 0) == "inconclusive"
    c = lambda v, core=True: Check("c", v, "", core=core)  # noqa: E731
    assert combine([c("agree"), c("agree"), c("disagree", core=False)]) == "agree"
    assert combine([c("agree"), c("disagree")]) == "partly"
    assert combine([c("disagree"), c("inconclusive")]) == "disagree"
    assert combine([c("inconclusive")]) == "inconclusive"
    with pytest.raises(ValueError):
        Check("c", "maybe", "")


# --- the findings on synthetic maps ----------------------------------------------------------


def fig3_paper_like(w_opt=0.0, r_opt=20.0):
    """MDSR falls and GDSR rises with r, both smallest at pitch rate w_opt: an optimal r."""

    def mech(r, w):
        return 1.0 / r + 0.01 * (w - w_opt) ** 2

    def ground(r, w):
        return r / r_opt**2 + 0.01 * (w - w_opt) ** 2

    return make_map(3, lambda r, w: mech(r, w) + ground(r, w), mech=mech, ground=ground)


def test_finding1_and_2_agree_on_a_paper_like_map():
    res = by_key(evaluate({3: fig3_paper_like()}))
    f1 = res["Finding 1"]
    assert f1.verdict == "agree"
    assert "optimal r = 20" in f1.model_shows
    f2 = res["Finding 2"]
    checks = {c.claim: c for c in f2.checks}
    assert checks["optimal pitch rate 0 for every r (Fig. 3)"].verdict == "agree"
    assert "at 9 of 9 rows" in f2.model_shows
    # Figs. 7 and 9 were not given: those checks are inconclusive, the verdict rests on Fig. 3
    assert checks["optimal pitch rate 0 for every p (Fig. 7)"].verdict == "inconclusive"
    assert f2.verdict == "agree"
    # the parts are convex in pitch rate: the MDSR claim holds, the GDSR (concave) one fails
    assert checks["MDSR is convex in pitch rate (text before Finding 2)"].verdict == "agree"
    assert checks["GDSR is concave in pitch rate (text before Finding 2)"].verdict == "disagree"
    assert "GDSR concave in pitch rate at 0 of 9" in f2.supporting


def test_finding1_disagrees_when_the_optimum_is_at_the_range_end():
    ds = make_map(3, lambda r, w: 1.0 / r + w**2)  # the cost falls all the way to r = 30
    f1 = by_key(evaluate({3: ds}))["Finding 1"]
    assert f1.verdict == "disagree"
    assert "edge" in f1.model_shows


def test_finding2_optimum_off_zero_and_next_to_a_hole():
    # pitch rate 1 is optimal where r > 20; pitch rate 0 elsewhere
    ds = make_map(3, lambda r, w: 1 + np.where(r > 20, (w - 1) ** 2, w**2))
    f2 = by_key(evaluate({3: ds}))["Finding 2"]
    assert f2.verdict == "partly"
    assert "optimal pitch rate 0 at 5 of 9 rows" in f2.model_shows
    # no gait for pitch rate < -0.5 and the cost falls towards that boundary: the optimum sits
    # next to the no-gait region at every row, never at 0
    ds = make_map(3, lambda r, w: 3 + w, holes=lambda r, w: w < -0.6)
    f2 = by_key(evaluate({3: ds}))["Finding 2"]
    assert f2.verdict == "disagree"
    assert "fold edge" in f2.model_shows
    ev = f2.evidence["optimal pitch rate 0 for every r (Fig. 3)"]
    assert ev["at_zero"] == 0 and ev["rows"] == 9


def test_finding2_rows_without_a_gait_do_not_count():
    ds = make_map(3, lambda r, w: 1 + w**2, holes=lambda r, w: r < 15)
    f2 = by_key(evaluate({3: ds}))["Finding 2"]
    assert "at 7 of 7 rows, r 15 to 30" in f2.model_shows and f2.verdict == "agree"
    everything = make_map(3, lambda r, w: 1 + w**2, holes=lambda r, w: r > 0)
    assert by_key(evaluate({3: everything}))["Finding 2"].verdict == "inconclusive"


def test_finding3_moving_and_fixed_optimum():
    # the optimal r = r_g / 10 moves with r_g (a fixed ratio); with b*: to the right
    def cost(rg, r):
        return (r - rg / 10) ** 2

    def cost5(b, rg, r):
        return (r - (8 + rg / 25 + 20 * b)) ** 2

    res = by_key(evaluate({4: make_map(4, cost), 5: make_map(5, cost5)}))
    f3 = res["Finding 3"]
    assert f3.verdict == "agree"
    checks = {c.claim: c.verdict for c in f3.checks}
    ratio = "a leg-to-ground stiffness ratio: the optimal r proportional to r_g (Fig. 4)"
    assert checks[ratio] == "agree"
    assert checks["the optimal r moves right when b* increases (Fig. 5)"] == "agree"
    # an optimal r = 10 + r_g / 25: it moves with r_g, but not as a ratio (the affine law wins)
    affine = by_key(evaluate({4: make_map(4, lambda rg, r: (r - (10 + rg / 25)) ** 2)}))
    f3 = affine["Finding 3"]
    assert f3.verdict == "partly"
    check = next(c for c in f3.checks if c.claim == ratio)
    assert check.verdict == "disagree" and check.evidence["winner"] == "affine"
    # an optimal r that ignores the ground stiffness
    fixed = by_key(evaluate({4: make_map(4, lambda rg, r: (r - 20) ** 2)}))["Finding 3"]
    assert fixed.verdict == "disagree"
    # b* moving the locus left instead
    left = by_key(evaluate({5: make_map(5, lambda b, rg, r: (r - (26 + rg / 100 - 40 * b)) ** 2)}))
    shift = {c.claim: c for c in left["Finding 3"].checks}
    assert shift["the optimal r moves right when b* increases (Fig. 5)"].verdict == "disagree"


def test_guideline1_and_edge_optima():
    ds4 = make_map(4, lambda rg, r: (r - (10 + rg / 10)) ** 2)  # leaves the r range at r_g > 200
    g1 = by_key(evaluate({3: fig3_paper_like(), 4: ds4}))["Guideline 1"]
    assert g1.verdict == "partly"
    assert "at the end of the r range" in g1.model_shows


def test_finding4_and_guideline2():
    # an optimal speed Fr = 1.6 + r / 50 (1.8-2.2, inside the text's 1.5-2.4); flat (Guideline 2)
    ds = make_map(6, lambda r, fr: 1 + 0.1 * (fr - 1.6 - r / 50) ** 2, count=19)
    res = by_key(evaluate({6: ds}))
    assert res["Finding 4"].verdict == "agree"
    assert res["Guideline 2"].verdict == "agree"
    # the cost falls with speed: no optimal speed in the range; a sharp valley: no band
    res = by_key(evaluate({6: make_map(6, lambda r, fr: 1 / fr)}))
    assert res["Finding 4"].verdict == "disagree"
    sharp = make_map(6, lambda r, fr: 1 + 100 * (fr - 1.5) ** 2, count=19)
    assert by_key(evaluate({6: sharp}))["Guideline 2"].verdict == "disagree"


def test_finding4_is_not_agree_when_no_optimum_lies_in_the_claimed_range():
    # an interior optimal speed at every r, but at Fr 1.0-1.4: below the text's 1.5-2.4
    ds = make_map(6, lambda r, fr: 1 + 0.1 * (fr - 0.8 - r / 50) ** 2, count=19)
    f4 = by_key(evaluate({6: ds}))["Finding 4"]
    assert f4.verdict != "agree"
    in_range = next(c for c in f4.checks if "1.5 and 2.4" in c.claim)
    assert in_range.core and in_range.verdict == "disagree"
    assert in_range.evidence["in_range"] == 0


def test_a_fold_edge_optimum_is_flagged_not_counted():
    # no gait below Fr 1.6; the cost falls towards that fold: every row's minimum sits next to
    # it, at a grid point inside 1.5-2.4, but it is the fold's minimum, not an optimal speed
    ds = make_map(6, lambda r, fr: 1 + fr, count=19, holes=lambda r, fr: fr < 1.6)
    mins = [row_minimum(ds["froude"].values, row) for row in ds["cost_of_locomotion"].values]
    assert {m.where for m in mins} == {"fold edge"}
    f4 = by_key(evaluate({6: ds}))["Finding 4"]
    assert f4.verdict == "disagree"
    in_range = next(c for c in f4.checks if "1.5 and 2.4" in c.claim)
    assert in_range.evidence["in_range"] == 0
    assert in_range.evidence["not_counted"] == {"fold edge": 19}
    assert "fold edge" in f4.model_shows


def test_an_optimum_at_a_jump_to_another_branch_is_flagged():
    x = np.linspace(0, 1, 11)
    row = (x - 0.5) ** 2 + 0.1
    row[7] = 0.0  # the least cost ...
    t = 2.0 + 0.01 * x
    t[7] = 3.0  # ... where the stride time jumps: another gait family
    assert row_minimum(x, row, t).where == "other branch"
    assert row_minimum(x, row).where == "interior"  # (without the stride time: not told)
    t[7] = 2.0 + 0.01 * x[7]
    assert row_minimum(x, row, t).where == "interior"


def test_an_even_count_keeps_pitch_rate_zero():
    for count in (4, 10, 20, 21):
        w = FIGURES[3].grid(count)["pitch_rate"]
        assert 0.0 in w and len(w) == count + (count % 2 == 0)
        assert np.all(np.diff(w) > 0)
    assert 0.0 not in FIGURES[3].grid(20)["r"]  # (only an axis whose definition holds 0)
    assert len(FIGURES[6].grid(20)["froude"]) == 20


def test_no_pitch_rate_zero_on_the_grid_is_inconclusive():
    ds = make_map(3, lambda r, w: 1 + w**2 + (r - 20) ** 2 / 100, count=9)
    ds = ds.isel(pitch_rate=[0, 1, 2, 3, 5, 6, 7, 8])  # 0 dropped: -0.5 is not the pronk
    f1 = by_key(evaluate({3: ds}))["Finding 1"]
    pronk = next(c for c in f1.checks if "pronk" in c.claim)
    assert pronk.verdict == "inconclusive" and "no 0" in pronk.shows


def test_finding5_6_guideline3_on_a_map_proportional_to_p():
    # as the model's pronk: losses per time independent of p, cost = c(r) p
    def cost8(r, p):
        return (1 / r + r / 400) * p

    def cost4(rg, r):
        return (1 / r + r / 400) * 0.75

    maps = {4: make_map(4, cost4), 7: make_map(7, lambda p, w: p * (1 + w**2)),
            8: make_map(8, cost8)}  # fmt: skip
    res = by_key(evaluate(maps))
    f5 = res["Finding 5"]
    assert f5.verdict == "disagree"
    assert "cost / p varies by at most" in f5.supporting
    assert res["Finding 6"].verdict == "disagree"
    assert "linear" in res["Finding 6"].supporting
    assert res["Guideline 3"].verdict == "disagree"


def test_finding5_6_guideline3_agree_on_an_interior_optimum():
    def cost8(r, p):
        return 1 + (r - 20) ** 2 / 100 + (p - r / 40 - 0.1) ** 2  # optimal p = r / 40 + 0.1

    def cost4(rg, r):
        return 1 + (r - 20) ** 2 / 100 + (0.75 - r / 40 - 0.1) ** 2

    def cost7(p, w):
        return 1 + (p - 0.6) ** 2 + w**2

    maps = {4: make_map(4, cost4), 7: make_map(7, cost7), 8: make_map(8, cost8, count=31)}
    res = by_key(evaluate(maps))
    assert res["Finding 5"].verdict == "agree"
    assert res["Finding 6"].verdict == "agree"
    g3 = res["Guideline 3"]
    assert g3.verdict == "agree"
    # Guideline 1 picks r from Fig. 4 at p = 0.75 (r = 20.4, on the grid 20): the consecutive
    # choice lands on Fig. 8's joint optimum
    gap = {c.claim: c for c in g3.checks}[
        "the consecutive choice (r, then p) reaches the joint optimum of Fig. 8"
    ]
    assert gap.verdict == "agree" and gap.evidence["gap"] == pytest.approx(0)


@pytest.mark.parametrize("scale, verdict", [(1.0, "agree"), (1.01, "disagree")])
def test_guideline3_cross_checks_fig4_and_fig8_where_they_share_a_line(scale, verdict):
    """With Fig. 4 at p = 0.75 (its fixed value, on Fig. 8's p grid) and Fig. 8 at r_g = 150
    (on Fig. 4's r_g grid), the rest of their fixed values equal, the two maps share the line
    (r, p 0.75, r_g 150): the consistency check compares them there."""

    def cost8(r, p):
        return 1 + (r - 20) ** 2 / 100 + (p - 0.5) ** 2 + 0.001 * r * p

    def cost4(rg, r):
        return scale * cost8(r, 0.75) + (rg - 150) ** 2 * 1e-4

    maps = {4: make_map(4, cost4, count=31), 8: make_map(8, cost8, count=31, ground_stiffness=150)}
    checks = {c.claim: c for c in by_key(evaluate(maps))["Guideline 3"].checks}
    check = checks["(consistency) Fig. 4 and Fig. 8 agree where they overlap"]
    assert check.verdict == verdict
    assert check.evidence["max_relative_difference"] == pytest.approx(scale - 1, abs=1e-12)


def test_guideline3_makes_no_cross_check_where_fig8s_ground_is_off_fig4s_grid():
    def cost8(r, p):
        return 1 + (r - 20) ** 2 / 100 + (p - 0.5) ** 2

    def cost4(rg, r):
        return cost8(r, 0.75)

    maps = {4: make_map(4, cost4, count=31), 8: make_map(8, cost8, count=31, ground_stiffness=153)}
    claims = {c.claim for c in by_key(evaluate(maps))["Guideline 3"].checks}
    assert "(consistency) Fig. 4 and Fig. 8 agree where they overlap" not in claims


def test_missing_maps_are_inconclusive_and_results_convert():
    results = evaluate({})
    assert [r.key for r in results] == [f.key for f in FINDINGS]
    assert all(r.verdict == "inconclusive" for r in results)
    res = evaluate({3: fig3_paper_like()})
    d = res[0].to_dict()
    json.dumps(d)  # plain JSON
    assert d["key"] == "Finding 1" and d["verdict"] == "agree" and d["checks"]
    ds = results_to_dataset(res)
    assert list(ds["finding"].values) == [f.key for f in FINDINGS]
    assert ds["verdict"].values[0] == "agree"
    assert isinstance(json.loads(str(ds["evidence"].values[0])), dict)
    assert isinstance(res[0], FindingResult)


def test_nan_in_evidence_is_null():
    ds = make_map(3, lambda r, w: 1 + w**2, holes=lambda r, w: r < 15)
    d = evaluate({3: ds})[0].to_dict()
    text = json.dumps(d)
    assert "NaN" not in text


def test_check_findings_rejects_a_bad_count():
    with pytest.raises(ParameterError):
        check_findings(count=2)


# --- one small real run -------------------------------------------------------------------------


def test_cli_findings_real_run(tmp_path):
    runner = CliRunner()
    res = runner.invoke(
        app, ["study", "findings", "--count", "5", "--workers", "1", "--out", str(tmp_path)]
    )
    assert res.exit_code == 0, res.output
    for f in FINDINGS:
        assert f.key in res.output
    assert "9 claims:" in res.output
    printed = res.output
    assert (tmp_path / "fig3-5.zarr").exists()
    # again, as JSON, from the stores (nothing to compute)
    res = runner.invoke(
        app,
        ["study", "findings", "--count", "5", "--workers", "1", "--out", str(tmp_path), "--json"],
    )
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    assert [d["key"] for d in data] == [f.key for f in FINDINGS]
    # each verdict is its core checks' by the stated rule (all agree, all disagree, else
    # partly; inconclusive checks count only when every one is), written out again here
    for d in data:
        core = [c["verdict"] for c in d["checks"] if c["core"]]
        decided = [v for v in core if v != "inconclusive"]
        expected = (
            "inconclusive" if not decided else decided[0] if len(set(decided)) == 1 else "partly"
        )
        assert core and d["verdict"] == expected, d["key"]
    # and the stores give what the run printed
    counts = {v: sum(d["verdict"] == v for d in data) for v in VERDICTS}
    tally = ", ".join(f"{n} {v}" for v, n in counts.items() if n)
    assert f"9 claims: {tally}" in printed
    assert data[0]["fixed"]["fig3"]["leg_damping"] == 0.1  # (each figure's own)
    # other fixed values: their own stores, and the results say what was held
    args = ["study", "findings", "--count", "5", "--workers", "1", "--out", str(tmp_path)]
    res = runner.invoke(app, [*args, "--leg-damping", "0.2", "--set", "froude=1.6"])
    assert res.exit_code == 0, res.output
    assert "set here: froude = 1.6, leg_damping = 0.2" in res.output
    assert "b* 0.2 (set)" in res.output
    assert (tmp_path / "fig3-5-froude1.6-leg_damping0.2.zarr").exists()
    assert (tmp_path / "fig5-5-froude1.6.zarr").exists()  # (Fig. 5 varies b*: it keeps its axis)


def test_fixed_values_apply_where_a_figure_holds_them_fixed():
    from quadbound.study.findings import figure_store, with_fixed

    f3 = with_fixed(FIGURES[3], {"leg_damping": 0.2, "r": 12.0})
    assert f3.fixed["leg_damping"] == 0.2 and "r" not in f3.fixed  # (Fig. 3 varies r)
    assert figure_store(f3, 21, "o").name == "fig3-21-leg_damping0.2.zarr"
    assert with_fixed(FIGURES[5], {"leg_damping": 0.2}) is FIGURES[5]
    assert figure_store(FIGURES[4], 21, "o").name == "fig4-21.zarr"
    with pytest.raises(ParameterError):
        check_findings(5, fixed={"leg_damping": -1.0})


@pytest.mark.parametrize("spec", ["leg_damping=0.2", "nonsense=1"])
def test_cli_findings_set_takes_shape_and_target_only(tmp_path, spec):
    res = CliRunner().invoke(app, ["study", "findings", "--set", spec, "--out", str(tmp_path)])
    assert res.exit_code == 2
    assert res.output.strip().startswith("error:") and len(res.output.strip().splitlines()) == 1


def test_cli_findings_bad_count(tmp_path):
    res = CliRunner().invoke(app, ["study", "findings", "--count", "2", "--out", str(tmp_path)])
    assert res.exit_code == 2
    assert res.output.strip().startswith("error:") and len(res.output.strip().splitlines()) == 1


@pytest.mark.parametrize(
    ("law", "locus", "verdict"),
    [
        ("proportional", lambda g: 0.15 * g, "agree"),
        ("square root", lambda g: 2.2 * np.sqrt(g), "disagree"),
        ("affine", lambda g: 0.08 * g + 12.0, "disagree"),
    ],
)
def test_finding3_tells_the_ratio_law_from_square_root_and_affine(law, locus, verdict):
    # the optimal r at locus(r_g) exactly (a parabola in r: the refined optimum is exact), on
    # r_g 50-180 (inside r 10-30 for every law); the fits must pick the law the map was made of
    ds = make_map(4, lambda g, r: 1 + (r - locus(g)) ** 2 / 100, count=21)
    ds = ds.sel(ground_stiffness=slice(60, 180))
    f3 = by_key(evaluate({4: ds}))["Finding 3"]
    check = next(c for c in f3.checks if "ratio" in c.claim)
    assert check.core
    assert check.evidence["winner"] == law
    assert check.verdict == verdict
    assert f"the {law} law wins" in check.shows


def test_fit_laws_on_noisy_points_and_too_few_rows():
    from quadbound.study.checks import best_law, fit_laws

    rng = np.random.default_rng(1)
    g = np.linspace(50, 250, 12)
    noisy = 1.9 * np.sqrt(g) + rng.normal(0, 0.05, g.size)
    assert best_law(fit_laws(g, noisy))[0] == "square root"
    ds = make_map(4, lambda g, r: 1 + (r - 0.15 * g) ** 2 / 100, count=21)
    few = by_key(evaluate({4: ds.sel(ground_stiffness=slice(60, 100))}))["Finding 3"]
    check = next(c for c in few.checks if "ratio" in c.claim)
    assert check.verdict == "inconclusive"


def test_finding3_law_on_each_locus_of_fig5():
    # b* 0.05 and 0.1: a square-root locus; b* 0.15 and 0.2: a fixed ratio
    def cost5(b, g, r):
        locus = np.where(b < 0.12, 1.8 * np.sqrt(g), 0.1 * g)
        return 1 + (r - locus) ** 2 / 100

    f3 = by_key(evaluate({5: make_map(5, cost5, count=21)}))["Finding 3"]
    check = next(c for c in f3.checks if "every locus" in c.claim)
    winners = {k: v["winner"] for k, v in check.evidence.items()}
    assert winners == {"b*=0.05": "square root", "b*=0.1": "square root",
                       "b*=0.15": "proportional", "b*=0.2": "proportional"}  # fmt: skip
    assert check.verdict == "partly" and not check.core
