"""Tests of the slow scipy reference stride map itself (tests/reference.py)."""

import math

import numpy as np
import pytest
from reference import (
    INPUT_KEYS,
    random_stride_inputs,
    reference_slip_stride,
    reference_stride,
)
from scipy.optimize import brentq

# r, p, j, y, theta, xdot, thetadot, gamma_back, gamma_front
PRONK = (20.0, 0.5, 1.0, 1.1, 0.0, 1.5, 0.0, 0.3, 0.3)
PHASE_CASES = {
    "fl-bf-fl": PRONK,
    "fl-b-bf-f-fl": (20.0, 0.5, 1.0, 1.1, 1e-6, 1.5, 0.0, 0.3, 0.3),
    "fl-f-bf-b-fl": (20.0, 0.5, 1.0, 1.1, -1e-6, 1.5, 0.0, 0.3, 0.3),
    "fl-b-fl-f-fl": (20.0, 0.5, 1.0, 1.15, 0.0, 1.5, 0.5, 0.3, 0.3),
    "fl-f-fl-b-fl": (20.0, 0.5, 1.0, 1.15, 0.0, 1.5, -0.5, 0.3, 0.3),
}
SWAP = {"b": "f", "f": "b", "bf": "bf", "fl": "fl"}


def _rel_energy_error(res):
    return abs(res["energy_end"] - res["energy_start"]) / res["energy_start"]


def _strides(n, seed):
    inputs = random_stride_inputs(n, seed)
    rows = [tuple(float(inputs[k][i]) for k in INPUT_KEYS) for i in range(n)]
    return rows, [reference_stride(*row) for row in rows]


def _mirror(args):
    """x -> -x: back and front swap, theta, rates and angles change sign."""
    r, p, j, y, th, xd, thd, gb, gf = args
    return r, p, j, y, -th, -xd, -thd, -gf, -gb


def _assert_reversible(args, res, tol):
    """Start at the end apex with reversed velocities, touch down at the liftoff angles."""
    r, p, j, y, th, xd, thd, gb, gf = args
    y1, th1, xd1, thd1 = res["apex"]
    back = reference_stride(r, p, j, y1, th1, -xd1, -thd1, *res["liftoff_angle"])
    assert back["status"] == "ok"
    assert back["phases"] == "-".join(reversed(res["phases"].split("-")))
    np.testing.assert_allclose(back["apex"], [y, th, -xd, -thd], rtol=0, atol=tol)
    np.testing.assert_allclose(back["liftoff_angle"], [gb, gf], rtol=0, atol=tol)
    np.testing.assert_allclose(
        back["touchdown_time"], res["stride_time"] - res["liftoff_time"], atol=tol
    )
    assert back["stride_time"] == pytest.approx(res["stride_time"], abs=tol)
    assert back["distance"] == pytest.approx(-res["distance"], abs=tol)


# ------------------------------------------------------------------------------------------
def test_random_inputs_cover_the_ranges():
    inp = random_stride_inputs(500, seed=1)
    assert set(inp) == set(INPUT_KEYS) and all(len(v) == 500 for v in inp.values())
    for key, lo, hi in [("r", 10, 30), ("p", 0.25, 1), ("j", 0.7, 1.45), ("y", 1, 1.35)]:
        assert lo <= inp[key].min() and inp[key].max() <= hi
    assert np.abs(inp["theta"]).max() <= 0.1 and np.abs(inp["thetadot"]).max() <= 3
    angles = np.abs(np.r_[inp["gamma_back"], inp["gamma_front"]])
    assert angles.min() >= 0.05 and angles.max() <= 0.45
    for s, g in [(-1, inp["gamma_back"]), (1, inp["gamma_front"])]:
        assert np.all(inp["y"] + s * inp["p"] * np.sin(inp["theta"]) > np.cos(g))
    pronk = (inp["theta"] == 0) & (inp["thetadot"] == 0) & (inp["gamma_back"] == inp["gamma_front"])
    crossed = (inp["gamma_back"] < 0) | (inp["gamma_front"] < 0)
    assert 0.12 < pronk.mean() < 0.28 and 0.05 < crossed.mean() < 0.15


def test_energy_conserved_over_random_strides():
    _, results = _strides(40, seed=2)
    ok = [res for res in results if res["status"] == "ok"]
    assert len(ok) >= 0.6 * len(results)
    assert max(_rel_energy_error(res) for res in ok) <= 1e-9


@pytest.mark.slow
def test_energy_conserved_sweep():
    rows, results = _strides(300, seed=3)
    phases = set()
    for row, res in zip(rows, results, strict=True):
        assert res["status"] in {"ok", "hip_ground", "no_apex"}, row
        if res["status"] == "ok":
            assert _rel_energy_error(res) <= 1e-9, row
            assert np.all(res["touchdown_time"] <= res["liftoff_time"])
            assert np.all(res["liftoff_time"] < res["stride_time"])
            phases.add(res["phases"])
    assert set(PHASE_CASES) <= phases


@pytest.mark.parametrize("expected", list(PHASE_CASES))
def test_phase_sequences(expected):
    res = reference_stride(*PHASE_CASES[expected])
    assert res["status"] == "ok" and res["phases"] == expected
    assert _rel_energy_error(res) <= 1e-9


def test_simultaneous_events_fire_together():
    res = reference_stride(*PRONK)
    assert res["touchdown_time"][0] == res["touchdown_time"][1]
    assert res["liftoff_time"][0] == res["liftoff_time"][1]
    assert abs(res["apex"][1]) < 1e-12 and abs(res["apex"][3]) < 1e-12
    # within tolerance (1e-13 pitch -> hip heights differ by 5e-14) still a pronk
    near = reference_stride(20.0, 0.5, 1.0, 1.1, 1e-13, 1.5, 1e-13, 0.3, 0.3)
    assert near["phases"] == "fl-bf-fl"
    np.testing.assert_allclose(near["apex"], res["apex"], atol=1e-9)


def test_pronk_equals_slip_with_double_stiffness():
    rows, results = _strides(60, seed=4)
    pronks = [
        (a, b) for a, b in zip(rows, results, strict=True) if a[4] == a[6] == 0 and a[7] == a[8]
    ]
    pronks.append((PRONK, reference_stride(*PRONK)))
    assert len(pronks) >= 8
    for (r, _p, _j, y, _th, xd, _thd, g, _), res in pronks:
        slip = reference_slip_stride(2 * r, y, xd, g)
        assert res["status"] == slip["status"]
        if slip["status"] != "ok":
            continue
        assert res["phases"] == "fl-bf-fl"
        np.testing.assert_allclose(res["apex"][[0, 2]], slip["apex"], rtol=0, atol=1e-9)
        np.testing.assert_allclose(res["apex"][[1, 3]], 0.0, atol=1e-12)
        for key in ("stride_time", "distance"):
            assert res[key] == pytest.approx(slip[key], abs=1e-9)
        np.testing.assert_allclose(res["touchdown_time"], slip["touchdown_time"], atol=1e-9)
        np.testing.assert_allclose(res["liftoff_time"], slip["liftoff_time"], atol=1e-9)


def test_slip_conserves_energy():
    res = reference_slip_stride(40.0, 1.1, 1.5, 0.3)
    e0, e1 = 0.5 * 1.5**2 + 1.1, 0.5 * res["apex"][1] ** 2 + res["apex"][0]
    assert res["status"] == "ok" and abs(e1 - e0) / e0 <= 1e-9


def test_pronk_fixed_point_is_time_symmetric():
    # touchdown angle returning the apex height: liftoff angle = -touchdown angle, mid-stance at T/2
    def height_error(g):
        return reference_stride(20.0, 0.5, 1.0, 1.1, 0.0, 1.5, 0.0, g, g)["apex"][0] - 1.1

    g = brentq(height_error, 0.3, 0.45, xtol=1e-13)
    res = reference_stride(20.0, 0.5, 1.0, 1.1, 0.0, 1.5, 0.0, g, g)
    np.testing.assert_allclose(res["apex"], [1.1, 0.0, 1.5, 0.0], atol=1e-10)
    np.testing.assert_allclose(res["liftoff_angle"], -g, atol=1e-10)
    mid_stance = 0.5 * (res["touchdown_time"] + res["liftoff_time"])
    np.testing.assert_allclose(mid_stance, 0.5 * res["stride_time"], atol=1e-10)


@pytest.mark.parametrize("expected", list(PHASE_CASES))
def test_time_reversal(expected):
    args = PHASE_CASES[expected]
    _assert_reversible(args, reference_stride(*args), tol=1e-9)


def test_time_reversal_random():
    rows, results = _strides(30, seed=5)
    checked = 0
    for args, res in zip(rows, results, strict=True):
        if res["status"] != "ok":
            continue
        r, p, _, y1, th1, _, _, _, _ = args
        # skip strides whose hip dips below its liftoff height before the apex
        heights = res["apex"][0] + np.array([-p, p]) * math.sin(res["apex"][1])
        if np.any(heights <= np.cos(res["liftoff_angle"])):
            continue
        _assert_reversible(args, res, tol=1e-7)
        checked += 1
    assert checked >= 10


@pytest.mark.parametrize("expected", list(PHASE_CASES))
def test_mirror_symmetry(expected):
    args = PHASE_CASES[expected]
    res, mir = reference_stride(*args), reference_stride(*_mirror(args))
    y, th, xd, thd = res["apex"]
    np.testing.assert_allclose(mir["apex"], [y, -th, -xd, -thd], atol=1e-10)
    assert mir["phases"] == "-".join(SWAP[c] for c in res["phases"].split("-"))
    assert mir["distance"] == pytest.approx(-res["distance"], abs=1e-10)
    np.testing.assert_allclose(mir["liftoff_angle"], -res["liftoff_angle"][::-1], atol=1e-10)


NAN = float("nan")


@pytest.mark.parametrize(
    ("args", "status"),
    [
        ((20, 0.5, 1, 0.9, 0, 1, 0, 0.3, 0.3), "apex_below_touchdown"),
        ((20, 1.0, 1, 1.05, -0.2, 1, 0, 0.1, 0.1), "apex_below_touchdown"),  # front hip low
        ((20, 0.5, 1, 1.1, 0, 1, 0, math.pi / 2, 0.3), "bad_angle"),
        ((20, 0.5, 1, 1.1, 0, 1, 0, 0.3, -2.0), "bad_angle"),
        ((20, 0.5, 1, NAN, 0, 1, 0, 0.3, 0.3), "invalid_input"),
        ((math.inf, 0.5, 1, 1.1, 0, 1, 0, 0.3, 0.3), "invalid_input"),
        ((20, 0.5, 1, 1.1, 0, 1, 0, NAN, 0.3), "invalid_input"),
        ((20, 0.0, 1, 1.1, 0, 1, 0, 0.3, 0.3), "invalid_input"),
        (("a", 0.5, 1, 1.1, 0, 1, 0, 0.3, 0.3), "invalid_input"),
        ((0.3, 0.5, 1, 1.1, 0, 1, 0, 0.2, 0.2), "hip_ground"),  # leg far too soft
        ((20, 0.5, 1, 1.15, 0, 1.5, 2.0, 0.3, 0.3), "hip_ground"),  # pitches into the ground
        ((20, 0.5, 1, 1.1, 0, 2.4, 0, 0.05, 0.05), "no_apex"),
        ((20, 0.5, 1, 2000, 0, 1, 0, 0.3, 0.3), "timeout"),
    ],
)
def test_failure_statuses(args, status):
    res = reference_stride(*args)
    assert res["status"] == status
    assert np.all(np.isnan(res["apex"])) and math.isnan(res["stride_time"])


def test_zero_length_stance_when_touching_down_while_extending():
    # Crossed legs touching down while the hips move away from the toes: each leg lifts off at
    # its touchdown instant (phases stay "fl"), then the body is falling: no apex.
    res = reference_stride(20, 0.5, 1, 0.905, 0, 2.4, 0.5, -0.45, -0.45)
    assert (res["status"], res["phases"]) == ("no_apex", "fl")


@pytest.mark.parametrize(
    ("args", "status"),
    [
        ((40, 0.9, 1, 0.3), "apex_below_touchdown"),
        ((40, 1.1, 1, 1.6), "bad_angle"),
        ((40, NAN, 1, 0.3), "invalid_input"),
        ((40, 1.1, 2.4, 0.05), "no_apex"),
        ((0.6, 1.1, 1, 0.2), "hip_ground"),
    ],
)
def test_slip_failure_statuses(args, status):
    assert reference_slip_stride(*args)["status"] == status
