"""The one status table (quadbound/status.py): codes unique, stage ranges disjoint, every code
with a label and a message, and the enums and the sweep's meanings generated from it."""

from __future__ import annotations

import json
import math
import pickle

import pytest

import quadbound as qb
from quadbound import status as S
from quadbound.control import ControlStatus
from quadbound.energetics import (
    ActiveGait,
    ActiveStatus,
    EnergeticsStatus,
    Losses,
    _energetics,
    _stance,
)
from quadbound.errors import ParameterError
from quadbound.gait import GaitStatus, GaitTargets, _solver
from quadbound.gait import _kernel as k
from quadbound.gait.fixedpoint import OUTCOMES
from quadbound.gait.status import StrideStatus
from quadbound.study import _store
from quadbound.study.evaluate import GAIT_STATUS_MEANINGS


def test_codes_unique_with_labels_and_messages():
    values = [c.value for c in S.CODES]
    assert len(values) == len(set(values))
    labels = [(c.stage, c.label) for c in S.CODES]
    assert len(labels) == len(set(labels))
    for c in S.CODES:
        assert c.label.isidentifier() and c.label == c.label.lower()
        assert c.message.strip()


def test_stage_ranges_disjoint_and_hold_their_codes():
    ranges = list(S.STAGES.values())
    for a in range(len(ranges)):
        for b in range(a + 1, len(ranges)):
            assert not set(ranges[a]) & set(ranges[b])
    assert all(S.OK not in r for r in ranges)
    for c in S.CODES:
        if c.value == S.OK:
            assert c.stage == "all"
        else:
            assert c.value in S.STAGES[c.stage], c


def test_stride_enum_and_kernel_constants_from_the_table():
    assert StrideStatus.OK == k.OK == S.OK
    assert StrideStatus.OK.message == "stride completed"
    for s in list(StrideStatus)[1:]:
        code = S.BY_VALUE[int(s)]
        assert code.stage == "stride" and s.label == code.label and s.message == code.message
        assert getattr(k, s.name) == s
    assert StrideStatus(3).label == "apex_below_touchdown"


def test_solver_energetics_and_sweep_codes_from_the_table():
    assert _solver.CONVERGED == S.OK
    for name in ("NO_PRONK", "START_FAILS", "SINGULAR", "NO_DECREASE", "TOO_MANY"):
        assert S.BY_VALUE[getattr(_solver, name)].stage == "solver"
    assert set(OUTCOMES) == set(S.stage_codes("solver").values())
    assert _energetics.ROW_OK == S.OK
    assert S.BY_VALUE[_energetics.ROW_LOSS_STRIDE].stage == "energetics"
    assert _energetics.ROW_NO_STANCE == _stance.NO_STANCE
    assert S.BY_VALUE[_stance.NO_STANCE].stage == "energetics"
    for code, meaning in GAIT_STATUS_MEANINGS.items():
        assert S.BY_VALUE[code].stage in ("solver", "sweep") and S.message(code) in meaning
    # the sweep's singular (was 3) no longer reads as the stride's apex below touchdown (3)
    assert _solver.SINGULAR in GAIT_STATUS_MEANINGS and 3 not in GAIT_STATUS_MEANINGS


def test_old_sweep_codes_map_onto_the_table():
    assert set(S.OLD_SWEEP_CODES) == {S.OK, *GAIT_STATUS_MEANINGS}
    assert sorted(S.OLD_SWEEP_CODES.values()) == list(range(10))


def test_store_identity_carries_the_scheme():
    assert _store.STATUS_SCHEME == S.SCHEME
    attrs = _store.status_attrs(GAIT_STATUS_MEANINGS)
    assert S.meanings_of(attrs) == {int(c): m for c, m in sorted(GAIT_STATUS_MEANINGS.items())}


@pytest.mark.parametrize(
    ("enum", "stage", "texts"),
    [
        (GaitStatus, "gait", ["ok", "no gait", "not converged"]),
        (ActiveStatus, "active", ["ok", "not converged"]),
        (
            ControlStatus,
            "control",
            ["ok", "not stabilisable", "not stabilised", "no gait", "law failed"],
        ),
        (EnergeticsStatus, "energetics", ["ok", "loss stride", "no stance", "hips still"]),
    ],
)
def test_gait_result_enums_from_the_table(enum, stage, texts):
    """The values are what a result's status has always said; code, label and message are the
    table's, and each failing code lies in its stage's range."""
    assert [m.value for m in enum] == texts
    assert enum.OK.code == S.OK and enum.OK == "ok" and enum.OK.message
    for m in list(enum)[1:]:
        code = S.BY_VALUE[m.code]
        assert code.stage == stage and m.code in S.STAGES[stage]
        assert m.label == code.label == m.value.replace(" ", "_") and m.message == code.message
    assert [m.code for m in enum] == list(S.stage_codes(stage).values())
    assert all(pickle.loads(pickle.dumps(m)) is m for m in enum)  # (results cross processes)


@pytest.mark.parametrize(
    "members",
    [
        {"OK": "ok", "NO_GAIT": "no gait"},  # a code of the table left out
        {"OK": "ok", "NOT_CONVERGED": "not converged", "NO_GAIT": "no gait"},  # out of order
        {"OK": "ok", "NO_GAIT": "no gait", "NOT_CONVERGED": "not converged", "X": "x"},  # extra
    ],
)
def test_a_status_enum_that_disagrees_with_the_table_fails_at_import(members):
    """The enums are written out (so that mypy sees their members) and checked against the
    table: one that leaves out, reorders or adds a code is refused, naming the stage."""
    enum = S.TextStatus("Wrong", members)
    with pytest.raises(TypeError, match="'gait' codes"):
        S.of_stage("gait")(enum)


def test_each_enum_has_its_own_ok_message():
    assert GaitStatus.OK.message == ActiveStatus.OK.message == "converged"
    assert ControlStatus.OK.message == "closed-loop spectral radius < 1"
    assert S.message(S.OK) == "ok"  # the table's own, untouched


def _no_gait(status):
    return qb.FixedPoint(qb.Shape(20.0, 0.6, 1.0), GaitTargets(1.2, 1.5), status, "why")


def test_results_take_the_text_and_give_it_back():
    fp = _no_gait("no gait")
    assert fp.status is GaitStatus.NO_GAIT and not fp.ok and fp.status.code == 601
    d = fp.to_dict()
    assert (
        type(d["status"]) is str and json.loads(json.dumps(d, default=str))["status"] == "no gait"
    )
    assert fp.to_xarray().attrs["status"] == "no gait"
    a = ActiveGait(fp.shape, Losses(0.1, 0.0, 100.0, 0.01), "not converged", "why")
    assert (
        a.status is ActiveStatus.NOT_CONVERGED
        and not a.ok
        and math.isnan(a.to_dict()["torque_error"])
    )
    assert type(a.to_dict()["status"]) is str


def test_a_status_outside_the_table_is_bad_input():
    with pytest.raises(ParameterError, match="status = 'lost' is invalid.*'no gait'"):
        _no_gait("lost")
    with pytest.raises(ParameterError, match="'ok', 'not converged'"):
        ActiveGait(qb.Shape(20.0, 0.6, 1.0), Losses(0.1, 0.0, 100.0, 0.01), "no gait", "why")
