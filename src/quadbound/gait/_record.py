"""Recording a stride: samples of the state, or every accepted stance step (compiled).

``rec`` = (times, states, phases, count). With dt_rec > 0 the kernel samples the trajectory every
dt_rec; with dt_rec < 0 it records every accepted stance step instead: STEP_ROWS rows of the
states per step in the format of model/layout.py (pack_step), the times holding the step's
start time, the phases its phase.
"""

from __future__ import annotations

from numba import njit

from ..model.layout import STEP_ROWS, pack_step
from ..numerics import FAST as _FAST
from ..numerics import LEAF as _LEAF


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def record(t, s, phase, rec_t, rec_s, rec_phase, rec_n):
    """Append the sample (t, s, phase); False where the record is full."""
    k = rec_n[0]
    if k >= rec_t.shape[0]:
        return False
    rec_t[k] = t
    for i in range(rec_s.shape[1]):
        rec_s[k, i] = s[i]
    rec_phase[k] = phase
    rec_n[0] = k + 1
    return True


@njit(cache=True, error_model="numpy", fastmath=_FAST, **_LEAF)
def record_step(t, s, F, h, x_end, phase, rec_t, rec_s, rec_phase, rec_n):
    """Append the step from (t, s) of size h, dense output F, ended at fraction x_end; False
    where the record is full."""
    k = rec_n[0]
    if k + STEP_ROWS > rec_t.shape[0]:
        return False
    pack_step(rec_s, k, s, F, h, x_end)
    for q in range(STEP_ROWS):
        rec_t[k + q] = t
        rec_phase[k + q] = phase
    rec_n[0] = k + STEP_ROWS
    return True
