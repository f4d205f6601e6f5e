"""The machine's periodic bound as a fixed point of the compiled model's stride map on its
whole apex state: the map's layout, the solvers and the linearisation (robot/gait.py finds the
gait with them: its start, the continuation in leg mass, the design's screen).

The map. One stride of the machine model (dynamics.machine_stride) takes the apex state s (the
torso, the legs' hip angles, lengths and rates, the swing servos' internal states) and the
stride inputs u (the touchdown angles and the stance torque; the swing's nominal timing held) to
the next apex state. Its legs' state carries over from stride to stride: a leg still swinging
at the apex ends its swing from there, so the torso's four apex coordinates alone are not a
state of this map (a leg-swing mode they cannot see).

The fixed point. The torso's apex height, forward speed and pitch rate are the design's targets
(the template's apex; x and the vertical speed are 0 at an apex), so the unknowns are the apex
pitch, the legs' and servos' state (FREE) and the three inputs, and the equations are
s'[STATE] = s[STATE] (the torso's four and FREE less the pitch): as many as the unknowns.
Newton-Picard solves them first: Newton on the pitch and the inputs for the torso's four
equations, the legs' state by Picard iteration (the stride's own output at the apex, corrected
to first order for Newton's step), since the whole map contracts strongly in the legs' and
servos' directions once the torso's equations hold (measured 0.04 at 3 % legs): 5 strides per
Jacobian instead of 26, the strides at a coarse tolerance until the residual is small. Where it
fails, Newton on all the unknowns: its Jacobian by forward differences over one batch of
strides (dynamics.machine_strides), kept with Broyden's update while each step cuts the
residual to 0.7 of its last (numerics.newton's ``broyden``). The map is smooth between the
events of one event sequence, and the stride's own tolerance TOL sets the residual's floor
(~1e-9 at 3e-10).

The linearisation. A = ds'/ds over STATE at the inputs held, B = ds'/du, by central
differences at the fixed point: the multipliers of the whole map (the leg-swing mode among
them) and the full-state law of robot/gait.full_state_lqr.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

import numpy as np

from ..numerics import NewtonResult, newton
from ..serialize import json_safe
from . import _layout as lay
from .dynamics import STATUS_REASONS, MachineStride, machine_strides
from .full_state import APEX

# the apex state's entries Newton moves: pitch; legs' hip angles and slides; their rates; the
# swing servos' progress, low-passed torso acceleration, start angle, nominal time, carry
FREE = np.array([2, 3, 4, 5, 6, 10, 11, 12, 13, *range(lay.Y_SV, lay.S_MODE)])
TORSO = list(APEX)  # the torso's apex entries (y, theta, xdot, thetadot) in the state
STATE = np.array([*TORSO, *FREE[1:]])  # the map's state: the torso's four + FREE less the pitch
AT_APEX_ZERO = [0, lay.NQ + 1]  # x and the vertical speed, 0 at an apex
INPUTS = np.array([lay.I_UB, lay.I_UF, lay.I_UT])
TOL = 3e-10  # the strides' tolerance (against 1e-10: the 3 % solves 4 % cheaper, same strides)
RESIDUAL = 1e-8  # Newton's: max |s'[STATE] - s[STATE]|, 1.5 orders above the strides' floor
FD_STEP = 1e-6  # forward differences (relative to max(1, |z|)): truncation ~1e-6, noise ~1e-4
CENTRAL_STEP = 1e-5  # the linearisation's central differences
MAX_ITERATIONS = 20
# a Newton-Picard step whose stride fails, or a continuation step whose Newton fails, is halved
# at most this often in a row
HALVINGS = 3
# a step that cut the residual to this share of its last keeps the Jacobian with Broyden's
# update (numerics.newton); measured over eight robots from the template's start, 0.5 % to 8 %
# legs: 1504 strides in all at 0.7, 3121 at 0.1, and 0.9999 lost three of the eight
BROYDEN_RATE = 0.7


@dataclass(frozen=True)
class OrbitSolve:
    """Where a fixed-point solve stopped: Newton's result, the state and input rows it ended
    at, the strides it ran; the stride from those rows where the solve ran it at the
    tolerance it ended at (None otherwise), and Newton-Picard's last Jacobian ds'/da (rows
    (pitch, INPUTS); a start for a neighbouring robot's solve; None from full Newton)."""

    result: NewtonResult
    state: np.ndarray
    inputs: np.ndarray
    strides: int
    stride: MachineStride | None = None
    jacobian: np.ndarray | None = None

    @property
    def converged(self) -> bool:
        return self.result.converged

    def to_dict(self) -> dict:
        return json_safe(asdict(self))


def _with(s, u, z):
    """The state and input rows with the unknowns z = (s[FREE], u[INPUTS]) put in."""
    s, u = s.copy(), u.copy()
    s[FREE] = z[: FREE.size]
    u[INPUTS] = z[FREE.size :]
    return s, u


def _residuals(p, s, u, Z):
    """s'[STATE] - s[STATE] for each row of unknowns Z (a batch), NaN where a stride failed;
    and each stride's status (0: it ran)."""
    S, U = np.empty((len(Z), lay.N_S)), np.empty((len(Z), lay.N_I))
    for j, z in enumerate(Z):
        S[j], U[j] = _with(s, u, z)
    s1, out = machine_strides(p, S, U, TOL)
    R = s1[:, STATE] - S[:, STATE]
    status = out[:, lay.O_STATUS].astype(int)
    R[status != 0] = math.nan
    return R, status


def _differences(run, base, h):
    """Forward differences of ``run`` (a diagonal of steps -> (values, statuses), a row per
    step) from ``base`` with the steps ``h``, backward where a forward stride fails (a step
    across an event's edge): (the differences (a row per step), strides run), or why a stride
    failed and the strides run."""
    H = np.diag(h)
    values, status = run(H)
    bad = np.flatnonzero(status)
    if bad.size:
        H[bad] *= -1.0
        values[bad], status[bad] = run(H[bad])
    if np.any(status):
        return _failed(int(status[status != 0][0])), len(h) + bad.size
    return (values - base) / np.diag(H)[:, None], len(h) + bad.size


def _failed(status: int) -> str:
    return f"a stride of the Newton iteration failed: {STATUS_REASONS.get(status, status)}"


def periodic_gait(
    p,
    state,
    inputs,
    *,
    tol: float = RESIDUAL,
    max_iterations: int = MAX_ITERATIONS,
    screen: bool = False,
    jacobian=None,
) -> OrbitSolve:
    """The fixed point from ``state`` and ``inputs`` (rows N_S, N_I; the torso's y, xdot,
    thetadot in ``state`` are the targets, its x and ydot 0): Newton-Picard first (from
    ``jacobian``, a neighbour's, where given), and where it fails Newton on all the unknowns
    from the same start. ``screen``: Newton-Picard alone, its strides at COARSE_TOL to a
    residual of ``tol`` (SCREEN_RESIDUAL: newton_picard)."""
    solve = newton_picard(
        p, state, inputs, tol=tol, max_iterations=max_iterations, screen=screen, jacobian=jacobian
    )
    if solve.converged or screen:
        return solve
    full = full_newton(p, state, inputs, tol=tol, max_iterations=max_iterations)
    return replace(full, strides=solve.strides + full.strides)


def full_newton(p, state, inputs, *, tol: float = RESIDUAL, max_iterations: int = MAX_ITERATIONS):
    """Newton on the whole apex state (FREE and INPUTS: forward differences of every unknown);
    arguments and result as :func:`periodic_gait`'s."""
    s, u = np.asarray(state, float).copy(), np.asarray(inputs, float).copy()
    s[AT_APEX_ZERO] = 0.0
    z0 = np.concatenate([s[FREE], u[INPUTS]])
    count = [0]

    def evaluate(z):
        count[0] += 1
        R, status = _residuals(p, s, u, z[None])
        return _failed(int(status[0])) if status[0] else (R[0], None)

    def jacobian(z, r):
        h = FD_STEP * np.maximum(1.0, np.abs(z))
        D, k = _differences(lambda H: _residuals(p, s, u, z + H), r, h)
        count[0] += k
        return D if isinstance(D, str) else D.T

    res = newton(
        evaluate,
        z0,
        tol=tol,
        max_iterations=max_iterations,
        jacobian=jacobian,
        broyden=BROYDEN_RATE,
    )
    s1, u1 = _with(s, u, res.x)
    return OrbitSolve(res, s1, u1, count[0])


# Newton-Picard: Newton on the pitch and the inputs (the torso's four equations), Picard on the
# legs' and servos' state (the stride's own output, corrected to first order for Newton's step).
# Its rate is the leg block's spectral radius once the torso's equations are solved: 0.04 on the
# default robot at 3 % legs (whose whole map has 5 multipliers of 25 above 0.001)
LEGS = FREE[1:]
PICARD_UNKNOWNS = 1 + INPUTS.size  # the apex pitch and INPUTS
COARSE_TOL = 1e-7  # the strides' tolerance until the residual is below COARSE_RESIDUAL
# then the first step at TOL is taken from the last coarse residual (the coarse stride's own
# error at the switch, against TOL's, 1e-8 to 2.3e-7 at 3 % legs: well below the residual),
# its trial the phase's first stride at TOL; where that trial grows the residual
# PICARD_GROWTH-fold, the point's stride at TOL first (measured over bench_orbit_robots' 25
# robots: the 3 % robots at r 24-26 277 k right-hand sides against 301 k with the point's
# stride at TOL first, 28 / 28 / 28 strides; the 25 3.345 M against 3.384 M, the same
# failures; two 0.5 % robots took the fallback)
COARSE_RESIDUAL = 1e-5
# or until it stalls below NOISE_RESIDUAL (a step that cut it less than to STALL_RATE of its
# last, or the start's own residual below it: a converged orbit's as a guess): the coarse
# strides' own noise (a step more or less in a stride) moves the residual by up to ~2e-5 at
# 3 % legs (measured: round-off changes alone took one robot's coarse phase from 9.9e-6, just
# under COARSE_RESIDUAL, to a two-point cycle at 1.5e-5 and 31 strides to 62; a converged
# orbit's coarse residual 1.6e-5, five Newton-Picard steps from itself)
NOISE_RESIDUAL = 1e-4
STALL_RATE = 0.5
COARSE_FD_STEP = 1e-4  # the forward differences' step there (the strides' noise ~1e-7 / 1e-4)
# before the coarse phase, while the residual is above FAR_RESIDUAL (a far start, as the
# template's: ~0.5), the strides at FAR_TOL and the differences' step FAR_FD_STEP. Measured from
# the template's start over 25 robots (legs 0.5-8 %, r 20-30; each solve best of 3,
# interleaved: benchmarks/bench_orbit_robots.py runs such comparisons): 8 % less CPU for 6 %
# more strides, the same three failures (8 % legs: full Newton's then); FAR_FD_STEP 3e-4 no
# better, FAR_RESIDUAL 1e-3 one more failure. FAR_TOL 3e-6 (1e-6 before the stride's step rule,
# robot/_stride.py): over the 25 the strides' right-hand sides 3.30 M against 3.48 M at 1e-6
# (3.45 at 2e-6, 3.32 at 5e-6; 1e-5 3.25 M but a fourth failure), the same three failures
FAR_TOL, FAR_FD_STEP, FAR_RESIDUAL = 3e-6, 1e-3, 1e-2
LEVELS = ((FAR_TOL, FAR_FD_STEP), (COARSE_TOL, COARSE_FD_STEP), (TOL, FD_STEP))  # (tol, step)
FINEST = len(LEVELS) - 1
# a trial step's stride that fails is run again down to this level at most before the step is
# halved (a fall at a long step is the step's, not the tolerance's): over the 25 robots above
# 4 % less CPU, 2 % fewer strides than down to TOL, the same failures; no retry lost one
TRIAL_FINEST = 1
# the first step from a far start (the template's) is halved this often before it is tried:
# over the 25 robots above the full step fell (10) or grew the residual 6-17-fold (10) in all
# 20 that took it at FAR_TOL (a stride or two lost each); halved first, 4 % fewer strides and
# 3-4 % less CPU over the 25, the same failures (a first step of 0.35 or 0.7 no better)
FAR_FIRST_HALVINGS = 1
# a fresh Jacobian's rate (the residual's cut per full step; measured ~0.1 at 3 % legs): a
# Jacobian is refreshed where the strides it would save at this rate outnumber its cost
FRESH_RATE = 0.1
# a step whose residual grows more than this is halved: over bench_orbit_robots' 25 robots from
# fixed template starts 3.092 M right-hand sides at 4 against 3.345 M at 2 (3.214 at 3, 3.147
# at 6), the same three failures; the 0.5 % and 1 % robots' strides 25-38 against 32-48, the
# 3 % to 8 % robots' the same (a far step that grows the residual up to 4-fold leads on)
PICARD_GROWTH = 4.0
# a screen's residual (strides at COARSE_TOL throughout, whose own error is ~3e-7 at the
# default robot): the orbit's demand to ~3e-4, a ranking's precision (measured over r 20-30 at
# 3 % legs, the peak torque's error the largest: a peak is tracked at the strides' steps)
SCREEN_RESIDUAL = 1e-4


def _picard_rows(p, s, u, H, tol):
    """Strides from (s, u) with a = (pitch, INPUTS) moved by each row of H: (s', statuses)."""
    S, U = np.repeat(s[None], len(H), 0), np.repeat(u[None], len(H), 0)
    S[:, 2] += H[:, 0]
    U[:, INPUTS] += H[:, 1:]
    s1, out = machine_strides(p, S, U, tol)
    return s1, out[:, lay.O_STATUS].astype(int)


def _picard_jacobian(p, s, u, s1, tol, step):
    """(ds'/da at (s, u), a row per unknown a = (pitch, INPUTS), or why a stride failed;
    strides run) by one-sided differences (_differences) from the stride s1 there (at
    ``tol``)."""
    h = step * np.maximum(1.0, np.abs(np.concatenate([s[[2]], u[INPUTS]])))
    return _differences(lambda H: _picard_rows(p, s, u, H, tol), s1, h)


def newton_picard(
    p,
    state,
    inputs,
    *,
    tol: float = RESIDUAL,
    max_iterations: int = MAX_ITERATIONS,
    screen: bool = False,
    jacobian=None,
) -> OrbitSolve:
    """The fixed point by Newton on a = (pitch, INPUTS) for the torso's four equations, the legs'
    state by Picard: each stride's legs at the apex are the next iterate's, plus ds'/da times
    Newton's step in a (the forward differences give both). A step whose stride fails or whose
    residual grows PICARD_GROWTH-fold is halved (HALVINGS times at most); the Jacobian is
    refreshed after a halving, or where a full step's rate would take more strides to the
    phase's residual than a fresh Jacobian (_refresh). The strides run at FAR_TOL until the
    residual is below FAR_RESIDUAL, then at COARSE_TOL until it is below COARSE_RESIDUAL (or
    stalls below NOISE_RESIDUAL, the coarse strides' noise), then at TOL, the first step there
    from the last coarse residual (below COARSE_RESIDUAL; LEVELS; a stride that
    fails, an event its longer steps miss, is run again at the finer levels, and that point's
    Jacobian is taken at the level it ran at; a far Jacobian whose stride fails moves the
    solve to COARSE_TOL; a start from ``jacobian`` begins at COARSE_TOL; a far start's first
    step is tried halved FAR_FIRST_HALVINGS times first); ``screen``: at
    COARSE_TOL from the start to the end
    (its floor ~1e-6: ``tol`` SCREEN_RESIDUAL, a ranking's precision). ``jacobian``: ds'/da to
    start from (a neighbouring robot's solve's), else forward differences at the start.
    Arguments as :func:`periodic_gait`'s; the residual over STATE."""
    s, u = np.asarray(state, float).copy(), np.asarray(inputs, float).copy()
    s[AT_APEX_ZERO] = 0.0
    # the strides' tolerance LEVELS[level] on: a start with a Jacobian (a neighbour's orbit) or
    # a screen's is near, FAR_TOL's noise (~1e-5 at 1e-6, more at 3e-6) would keep it from
    # ending at once
    count, level = 0, 1 if screen or jacobian is not None else 0
    last, used = None, level  # the raw output row of the stride s1 came from; its level

    def stride(s, u, finest=FINEST):
        """s' at (s, u), or why it fails (at the finer levels down to ``finest`` as well, where
        a stride fails: that point's Jacobian then at the level it ran at, the next point's
        strides at the phase's level again)."""
        nonlocal count, last, used
        for k in range(level, max(level, finest) + 1):
            s1, out = machine_strides(p, s, u, LEVELS[k][0])
            count += 1
            if out[0, lay.O_STATUS] == 0:
                last, used = out[0], k
                return s1[0]
        return _failed(int(out[0, lay.O_STATUS]))

    def at_this_point():
        """(s', why it failed or ""): the current point's stride at the phase's level."""
        s1 = stride(s, u)
        return s1, s1 if isinstance(s1, str) else ""

    (s1, reason), history, r = at_this_point(), [], None
    stepped = False  # whether a Newton-Picard step has been tried
    from_coarse = False  # whether this step is the first at TOL, from a coarse residual
    D = None if jacobian is None else np.array(jacobian, float)
    D_last = D  # the last Jacobian computed (or given): a neighbour's start
    for _ in range(max_iterations):
        if reason:
            break
        r = s1[STATE] - s[STATE]
        res = float(np.max(np.abs(r)))
        fine = level == FINEST
        if (fine or screen) and res <= tol:
            history.append(res)
            break
        if level == 0 and res <= FAR_RESIDUAL:
            level = 1  # the next strides at COARSE_TOL
        # at the coarse strides' noise: stalled there, or a first stride already within it
        stalled = res < NOISE_RESIDUAL and (not history or res > STALL_RATE * history[-1])
        if not fine and not screen and (res < COARSE_RESIDUAL or stalled):  # at TOL
            level = FINEST
            D = D_last  # the coarse phase's last Jacobian (a refresh asked by noise not taken)
            # this point's stride at TOL first: at a stall (the coarse noise), at the start (a
            # guess within the coarse noise of its orbit: an orbit's own ends at once) or after
            # a far stride (its noise ~5e-5)
            if res >= COARSE_RESIDUAL or D is None or not history or used == 0:
                s1, reason = at_this_point()
                continue
            fine = from_coarse = True  # the first step at TOL from the coarse residual
        history.append(res)
        if D is None:
            D, k = _picard_jacobian(p, s, u, s1, *LEVELS[used])
            count += k
            if isinstance(D, str) and used == 0:  # a far stride across an event's edge
                level, D = 1, None  # from here at COARSE_TOL, this point's stride again first
                history.pop()
                s1, reason = at_this_point()
                continue
            if isinstance(D, str):
                reason = D
                break
            D_last = D
        torso = D[:, TORSO].T.copy()  # d(s'[TORSO] - s[TORSO])/da: s[theta] is a[0]
        torso[1, 0] -= 1.0
        try:
            da = -np.linalg.solve(torso, r[:4])
        except np.linalg.LinAlgError:
            reason = "Newton-Picard's torso Jacobian is singular"
            break
        d_legs = s1[LEGS] + D[:, LEGS].T @ da - s[LEGS]
        why = ""
        first = FAR_FIRST_HALVINGS if level == 0 and not stepped else 0
        stepped = True
        for halving in range(first, first + 1 if from_coarse else HALVINGS + 1):
            lam = 0.5**halving
            st, ut = s.copy(), u.copy()
            st[LEGS] += lam * d_legs
            st[2] += lam * da[0]
            ut[INPUTS] += lam * da[1:]
            t1 = stride(st, ut, TRIAL_FINEST)
            why = t1 if isinstance(t1, str) else ""
            if not why and np.max(np.abs(t1[STATE] - st[STATE])) < PICARD_GROWTH * res:
                break
        else:
            if from_coarse:  # the coarse residual misled the step: this point at TOL after all
                from_coarse = False
                history.pop()
                s1, reason = at_this_point()
                continue
            reason = f"Newton-Picard's step failed ({why or 'the residual grew'})"
            break
        from_coarse = False
        now = float(np.max(np.abs(t1[STATE] - st[STATE])))
        goal = tol if fine or screen else (FAR_RESIDUAL if level == 0 else COARSE_RESIDUAL)
        s, u, s1 = st, ut, t1
        if lam < 1.0 or _refresh(res, now, goal):
            D_last, D = D, None  # a fresh Jacobian at the next step
    else:
        reason = f"no convergence in {max_iterations} iterations"
    z = np.concatenate([s[FREE], u[INPUTS]])
    result = NewtonResult(z, r, reason == "", tuple(history), reason)
    fine = level == FINEST
    ran = MachineStride.from_rows(s1, last) if not reason and (fine or screen) else None
    return OrbitSolve(result, s, u, count, ran, D_last)


def _refresh(before: float, after: float, goal: float) -> bool:
    """Whether a fresh Jacobian (PICARD_UNKNOWNS strides, then FRESH_RATE a step) reaches
    ``goal`` in fewer strides than steps at the rate after / before the last step had."""
    if after <= goal:
        return False
    if after >= before:
        return True
    decades = math.log(after / goal)
    return decades / math.log(before / after) > PICARD_UNKNOWNS + decades / -math.log(FRESH_RATE)


def linearisation(p, state, inputs):
    """(A, B): ds'/ds over STATE, ds'/du over INPUTS, central differences at (state, inputs)."""
    base = np.concatenate([state[STATE], inputs[INPUTS]])
    n, m = STATE.size, INPUTS.size
    h = CENTRAL_STEP * np.maximum(1.0, np.abs(base))
    S = np.repeat(state[None], 2 * (n + m), 0)
    U = np.repeat(inputs[None], 2 * (n + m), 0)
    for k in range(n + m):
        for sign, row in ((1.0, k), (-1.0, n + m + k)):
            if k < n:
                S[row, STATE[k]] += sign * h[k]
            else:
                U[row, INPUTS[k - n]] += sign * h[k]
    s1, out = machine_strides(p, S, U, TOL)
    D = (s1[: n + m, STATE] - s1[n + m :, STATE]).T / (2.0 * h)
    if np.any(out[:, lay.O_STATUS] != 0):
        return np.full((n, n), math.nan), np.full((n, m), math.nan)
    return D[:, :n], D[:, n:]
