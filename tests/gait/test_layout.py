"""The packed layouts of model/layout.py: slots disjoint and in bounds, the step record's round
trip, and no magic slot numbers left in the kernel."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from numba import njit

from quadbound.gait import _kernel as k
from quadbound.model import dynamics as dyn
from quadbound.model import layout as L

SRC = Path(L.__file__).resolve().parents[1]
KERNEL_MODULES = (
    "_kernel.py",
    "_codes.py",
    "_record.py",
    "_flight.py",
    "_dop853_general.py",
    "_events.py",
    "_stance_models.py",
    "_stance.py",
    "_stride.py",
)


# the layout's helpers have no Python wrapper (numerics.LEAF): called through compiled ones
@njit
def _pack(rec, row, s, F, h, x_end):
    L.pack_step(rec, row, s, F, h, x_end)


@njit
def _unpack(rec, row, s0, F):
    return L.unpack_step(rec, row, s0, F)


@njit
def _end_of_step(s0, F, out):
    k._interpolate(s0, F, 1.0, L.N_BODY, out)


def _cells(slots):
    """Every index a list of (name, first slot, width) covers, as a flat list."""
    return [first + q for _, first, width in slots for q in range(width)]


def _assert_disjoint_within(slots, size):
    cells = _cells(slots)
    assert len(cells) == len(set(cells)), slots
    assert min(cells) >= 0 and max(cells) < size, slots


def test_state_slots():
    body = [(n, getattr(L, n), 1) for n in ("X", "Y", "TH", "XD", "YD", "THD")]
    extra = [(n, getattr(L, n), L.N_LEGS) for n in ("LG", "VISC", "PATH", "GROUND", "HIPWORK")]
    _assert_disjoint_within(body, L.N_BODY)
    _assert_disjoint_within(body + extra, L.N_FULL)
    assert sorted(_cells(body + extra)) == list(range(L.N_FULL))
    assert list(range(L.N_POSITION)) == [L.X, L.Y, L.TH]


def test_parameter_slots():
    slots = [(n, getattr(L, n), 1) for n in ("P_R", "P_P", "P_J", "P_B", "P_FC", "P_RG", "P_TAUG")]
    slots += [("P_TAU", L.P_TAU, L.N_LEGS), ("P_FAX", L.P_FAX, L.N_LEGS)]
    _assert_disjoint_within(slots, L.N_PAR)
    assert sorted(_cells(slots)) == list(range(L.N_PAR))


def test_apex_columns_name_the_state():
    cols = (L.A_Y, L.A_TH, L.A_XD, L.A_THD)
    assert sorted(cols) == list(range(L.N_APEX))
    assert L.APEX_STATE == (L.Y, L.TH, L.XD, L.THD)


def test_info_slots():
    slots = [(n, getattr(L, n), 1) for n in ("I_TIME", "I_DIST", "I_STEPS", "I_RECORD")]
    slots += [(n, getattr(L, n), L.N_LEGS) for n in ("I_TD", "I_LO", "I_GLO", "I_TOE")]
    _assert_disjoint_within(slots, L.N_INFO)


def test_work_slots():
    rows = [("K", L.W_K, L.N_K), ("F", L.W_F, L.N_DENSE)]
    rows += [
        (n, getattr(L, n), 1)
        for n in ("W_YNEW", "W_YTMP", "W_F0", "W_G_OLD", "W_G_NEW", "W_G_TMP", "W_LEGS")
    ]
    _assert_disjoint_within(rows, L.N_WORK)
    legs = [(n, getattr(L, n), L.N_LEGS) for n in ("WL_TOE", "WL_CTD", "WL_T_LEG")]
    _assert_disjoint_within(legs, min(L.N_WL, L.N_FULL))
    assert L.N_EVENTS <= L.N_FULL and L.N_BODY <= L.N_FULL
    islots = [(n, getattr(L, n), L.N_LEGS) for n in ("IW_LEGS", "IW_CONTACT")]
    islots.append(("IW_EV", L.IW_EV, L.N_EVENTS))
    _assert_disjoint_within(islots, L.N_IWORK)
    kinds = (L.EV_LIFTOFF, L.EV_TOUCHDOWN, L.EV_HIP_GROUND, L.EV_COLLAPSE)
    assert sorted(kinds) == list(range(L.N_EV_KINDS))


def test_step_record_slots_and_round_trip():
    first = [(n, getattr(L, n), 1) for n in ("STEP_H", "STEP_X_END")] + [("s", 0, L.N_BODY)]
    _assert_disjoint_within(first, L.N_FULL)
    coef = [L.step_slot(r, i) for r in range(L.N_DENSE) for i in range(L.N_BODY)]
    assert len(set(coef)) == len(coef)
    assert all(1 <= dr < L.STEP_ROWS and 0 <= c < L.N_FULL for dr, c in coef)
    rng = np.random.default_rng(3)
    s, F = rng.normal(size=L.N_BODY), rng.normal(size=(L.N_DENSE, L.N_BODY))
    rec = np.full((2 + 2 * L.STEP_ROWS, L.N_FULL), np.nan)
    _pack(rec, 2, s, F, 0.125, 0.75)
    assert np.isnan(rec[:2]).all() and np.isnan(rec[2 + L.STEP_ROWS :]).all()
    s0, F0 = np.empty(L.N_BODY), np.empty((L.N_DENSE, L.N_BODY))
    assert _unpack(rec, 2, s0, F0) == (0.125, 0.75)
    np.testing.assert_array_equal(s0, s)
    np.testing.assert_array_equal(F0, F)


def test_kernel_records_steps_in_the_layout_format():
    """A recorded stride unpacks to steps whose continuous extension chains: each step's end
    (x_end = 1) is the next step's start."""
    par = dyn.pack_parameters(20.0, 0.6, 1.0)
    apex, gtd = np.array([1.2, 0.0, 1.5, 0.0]), np.radians([19.0, 19.0])
    rows = 4000
    rec = (
        np.empty(rows),
        np.empty((rows, L.N_FULL)),
        np.empty(rows, np.int8),
        np.zeros(1, np.int64),
    )
    info, phases, nph = (
        np.empty((1, L.N_INFO)),
        np.zeros((1, k.MAX_PHASES), np.int8),
        np.zeros(1, np.int64),
    )
    status, done = k.simulate_strides(par, apex, gtd, 1, 1e-10, 1e-10, -1.0, rec, info, phases, nph)
    assert status == k.OK and done == 1
    count = int(rec[3][0])
    assert count > 2 * L.STEP_ROWS and count % L.STEP_ROWS == 0
    s0, F, end = np.empty(L.N_BODY), np.empty((L.N_DENSE, L.N_BODY)), np.empty(L.N_BODY)
    chained = 0
    for row in range(0, count - L.STEP_ROWS, L.STEP_ROWS):
        h, x_end = _unpack(rec[1], row, s0, F)
        assert h > 0 and 0 < x_end <= 1
        if x_end == 1.0 and rec[2][row] == rec[2][row + L.STEP_ROWS]:
            _end_of_step(s0, F, end)
            np.testing.assert_allclose(end, rec[1][row + L.STEP_ROWS, : L.N_BODY], atol=1e-14)
            assert rec[0][row + L.STEP_ROWS] == pytest.approx(rec[0][row] + h, abs=1e-14)
            chained += 1
    assert chained > 0


@pytest.mark.parametrize(
    "pattern",
    [
        r"work\[\d",  # work rows by number
        r"iwork\[\d",
        r"par\[\d",  # a parameter by number where P_* is meant
        r"apex\[e, \d",  # apex columns by number
        r"info\[\d",
    ],
)
def test_no_magic_slots_in_the_kernel(pattern):
    for name in KERNEL_MODULES:
        text = (SRC / "gait" / name).read_text()
        assert not re.findall(pattern, text), name
