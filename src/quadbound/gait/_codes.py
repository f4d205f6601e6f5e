"""The stride kernel's statuses, phases and limits (gait/_kernel.py and the modules it joins).

The statuses are the stride's codes of the one status table (quadbound/status.py); the per-stride
results in ``info`` (I_*), event kinds (EV_*), the work arrays (N_WORK, W_*, IW_*) and the
recorded step (STEP_*) are in model/layout.py.
"""

from __future__ import annotations

from ..status import stage_codes

_STRIDE = stage_codes("stride")
OK = _STRIDE["ok"]
INVALID_INPUT = _STRIDE["invalid_input"]
BAD_ANGLE = _STRIDE["bad_angle"]
APEX_BELOW_TOUCHDOWN = _STRIDE["apex_below_touchdown"]
HIP_GROUND = _STRIDE["hip_ground"]
LEG_COLLAPSED = _STRIDE["leg_collapsed"]
TOUCHDOWN_EXTENDING = _STRIDE["touchdown_extending"]
NO_APEX = _STRIDE["no_apex"]
TOO_MANY_PHASES = _STRIDE["too_many_phases"]
TIMEOUT = _STRIDE["timeout"]
STEP_TOO_SMALL = _STRIDE["step_too_small"]
RECORD_FULL = _STRIDE["record_full"]

# --- phases: bit 0 back leg on the ground, bit 1 front leg ----------------------------------------
FLIGHT, BACK_STANCE, FRONT_STANCE, DOUBLE_STANCE = 0, 1, 2, 3
PENDING, IN_STANCE, DONE = 0, 1, 2  # leg progress through the stride

MAX_PHASES = 8
PHASE_TIME_LIMIT = 50.0
MAX_STEPS = 20000
SIMULTANEOUS = 1e-12  # events closer in time than this fire together
# the stride's default integration tolerance (rtol = atol): the map then agrees with a tight
# (1e-11) scipy reference to about 2e-9 over the paper's ranges (tests/gait/test_stride.py);
# 1e-10 still gives < 1e-8. The solver's Newton (_newton, _monodromy) integrates at it too.
STRIDE_TOL = 3e-11
