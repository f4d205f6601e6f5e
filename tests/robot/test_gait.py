"""The machine's periodic bound on its whole apex state (robot/gait.py): a fixed point of the
compiled model's map at 3 % legs reached by continuation in leg mass, and the whole-state law
that holds the leg-swing mode a law on the torso's four apex entries cannot."""

import numpy as np
import pytest

import quadbound as qb
from quadbound.robot import dynamics as dyn
from quadbound.robot.gait import full_state_lqr, machine_gait
from quadbound.robot.orbit import INPUTS, RESIDUAL, STATE

from ._robot import description

pytestmark = pytest.mark.slow  # the machine model's compile (~40 s cold) and ~600 strides

LEGS = 0.03


@pytest.fixture(scope="module")
def gait3(gait):
    return machine_gait(description(LEGS), gait[0], step=0.0125)


def _parameters(gait):
    return dyn.parameters(description(LEGS), gait[0].stride_time)


def _closed_loop(g, p, law, strides, kick=1e-3):
    """max |s - s*| over STATE after each stride of the model under ``law`` from s* kicked in
    pitch and the back hip's rate."""
    s = g.state.copy()
    s[2] += kick
    s[11] += kick
    out = []
    for _ in range(strides):
        u = g.inputs.copy()
        u[INPUTS] = law.inputs_from_state(s)
        r = dyn.machine_stride(p, s, u, 1e-8)
        if r.status != 0:
            break
        s = r.state.copy()
        out.append(float(np.max(np.abs(s[STATE] - g.state[STATE]))))
    return out


def test_the_gait_at_3_percent_legs_is_a_fixed_point_of_the_whole_map(gait, gait3):
    g = gait3
    assert g.ok and g.leg_mass == pytest.approx(LEGS)
    assert [m for m, _, _ in g.path] == pytest.approx([0.03])  # Newton at 3 % directly
    assert g.residual < RESIDUAL
    p = _parameters(gait)
    # the orbit is the model's, not its tolerance's: at 1e-12 the stride still returns to it
    tight = dyn.machine_stride(p, g.state, g.inputs, 1e-12)
    assert np.max(np.abs(tight.state[STATE] - g.state[STATE])) < 1e-7
    # the torso at the design's targets, the legs' torque and speed the stride's own
    assert g.apex[[0, 2, 3]] == pytest.approx([1.2, 1.5, 1.0], abs=1e-12)
    assert np.all(g.stride.torque_peak >= g.stride.torque_rms)


def test_the_whole_state_law_holds_the_leg_swing_mode(gait, gait3):
    g, p = gait3, _parameters(gait)
    law = full_state_lqr(g)
    assert law.spectral_radius < 1.0
    assert np.max(np.abs(g.multipliers)) > 1.0  # the open loop is not stable
    dev = _closed_loop(g, p, law, 12)
    assert len(dev) == 12 and dev[-1] < 1e-3 * dev[0]  # measured 5.4e-5 (radius 0.31)
    # the legs' own state at apex moves the next apex's torso: a map on the torso's four
    # entries alone is not this one (measured: the torso's next apex moves up to 87x a change
    # of the legs' and servos' entries; with the servo's blended re-aim the same gains on the
    # torso's four entries alone also hold this orbit, radius 0.72, where before the blend the
    # leg-swing mode grew 13x in 25 strides under them)
    assert float(np.max(np.abs(g.A[:4, 4:]))) > 1.0


def _mujoco(desc, dt):
    from quadbound.machine.mjcf import mjcf_spec
    from quadbound.machine.model import Machine

    return Machine(mjcf_spec(desc, timestep=dt).compile())


def test_the_orbit_state_as_mujocos_snapshot_and_back(gait, gait3):
    """The round trip is the identity but for a foot at its slide limit (s = 0, s' = 0), which
    reads back locked; the compiled stride from either gives the same apex."""
    from quadbound.machine.state import snapshot_from_state, state_from_snapshot
    from quadbound.robot import _layout as lay

    g = gait3
    machine = _mujoco(description(LEGS), 1e-4)
    back = state_from_snapshot(machine, snapshot_from_state(machine, g.state))
    lock = [lay.S_MODE + lay.M_LOCK + i for i in range(2)]
    rest = np.setdiff1d(np.arange(lay.N_S), lock)
    assert np.max(np.abs(back[rest] - g.state[rest])) < 1e-12
    p = _parameters(gait)
    a = dyn.machine_stride(p, g.state, g.inputs, 1e-10).state
    b = dyn.machine_stride(p, back, g.inputs, 1e-10).state
    assert np.max(np.abs(a[STATE] - b[STATE])) < 1e-8


def test_mujoco_from_the_orbit_agrees_and_its_law_holds_30_strides(gait, gait3):
    """MuJoCo started in the orbit's apex state (machine/state.py): one stride at the orbit's
    inputs returns within the issue's 2e-3 at dt 1.25e-5 (measured 6e-4), and under the
    whole-state LQR robot.xml at its own dt 1e-4 bounds 30 strides, where the template's gait
    fell: their apexes' RMS deviation from the orbit within 2e-2 (measured 1.2e-2, the largest
    0.016), none beyond 3e-2. The strides after the third wander in a band (the model's
    agreement at that dt) whose largest entry is not reproducible: a build of the model whose
    gains differed by 2e-6 gave 1.3e-2 and 0.020."""
    import math

    from quadbound.machine.model import relative_error
    from quadbound.machine.run import OpenLoop, run
    from quadbound.machine.servo import Timing
    from quadbound.machine.state import snapshot_from_state
    from quadbound.robot import _layout as lay
    from quadbound.robot.description import HipLimits

    g, desc = gait3, description(LEGS)
    T, inf = gait[0].stride_time, math.inf
    free = HipLimits(inf, inf, inf, inf)
    law = full_state_lqr(g)
    open_loop = OpenLoop(law.nominal_inputs, law.nominal_apex, torque_sign=law.torque_sign)
    errors = []
    for dt, strides, stride_law in ((1.25e-5, 1, open_loop), (1e-4, 30, law)):
        machine = _mujoco(desc, dt)
        u = g.inputs
        timing = Timing(
            tuple(u[[lay.I_TSWB, lay.I_TSWF]] * machine.ts),
            tuple(u[[lay.I_THB, lay.I_THF]]),
            (0, 0),
        )
        start = snapshot_from_state(machine, g.state, stride_time=T)
        out = run(machine, stride_law, strides, free, law.torque_sign, stride_time=T,
                  timing=timing, resume=start)  # fmt: skip
        assert not out.fell and out.strides == strides
        errors.append(np.array([relative_error(a, g.apex) for a in out.apexes[1:]]))
    assert errors[0][0] < 2e-3
    assert np.sqrt(np.mean(errors[1] ** 2)) < 2e-2 and np.max(errors[1]) < 3e-2


def test_a_start_that_falls_is_a_status(gait, gait3):
    from quadbound.robot.gait import continue_in_leg_mass

    low = gait3.state.copy()
    low[1] = 0.5  # the torso's apex below the legs' length: the first stride cannot run
    p = _parameters(gait)
    g = continue_in_leg_mass(lambda m: p, [LEGS], low, gait3.inputs)
    assert not g.ok and g.status.startswith(f"no gait at {LEGS:g} per leg: ")
    assert "a stride of the Newton iteration failed: " in g.status  # with the stride's reason
    assert g.stride is None and np.isnan(g.path[0][2])


def test_where_newton_at_the_target_fails_the_continuation_runs(gait, monkeypatch):
    from dataclasses import replace

    from quadbound.robot import gait as G

    original = G.continue_in_leg_mass

    def direct_fails(parameters_at, leg_masses, state, inputs, **kw):
        g = original(parameters_at, leg_masses, state, inputs, **kw)
        return replace(g, status="planted") if len(leg_masses) == 1 else g

    monkeypatch.setattr(G, "continue_in_leg_mass", direct_fails)
    g = G.machine_gait(description(LEGS), gait[0], step=0.0125)
    assert g.ok and [m for m, _, _ in g.path] == pytest.approx([0.03, 0.005, 0.0175, 0.03])
    assert g.residual < RESIDUAL


def test_a_failed_continuation_step_is_halved(gait):
    """Legs of 10 % per leg: the fixed steps of 1 % stopped at 2.4 % (Newton's line search at
    3.35 %); halving a failed step carries the orbit to 8.66 %, where the strides beyond fall
    (measured: 8.664 % reached, the next try at 8.668 % falls), and the status says between
    which masses it ends."""
    g = machine_gait(description(0.10), gait[0], step=0.01)
    assert not g.ok and g.status.startswith("the gait ends between ")
    assert 0.08 < g.leg_mass < 0.10
    assert np.isfinite(g.residual) and g.residual < RESIDUAL


def test_a_neighbours_orbit_starts_newton_at_the_same_orbit(gait, gait3):
    """Newton from another robot's orbit (``guess``): tried first, its torso put at this
    robot's targets; the robot's own orbit as a guess ends at once (no Newton step: a stride at
    the coarse tolerance, the same at TOL, then the gait's stride), a neighbouring shape's (r 26
    from r 25) reaches the orbit the template's start reaches; a guess that is not an orbit (its
    status failed) is not used."""
    from dataclasses import replace

    desc = description(LEGS)
    again = machine_gait(desc, gait[0], guess=gait3, linearise=False)
    assert again.ok and len(again.path) == 1 and again.path[0][1] == 0 and again.strides <= 3
    assert np.max(np.abs(again.state[STATE] - gait3.state[STATE])) < 1e-12
    r26 = replace(desc, leg_stiffness=desc.leg_stiffness * 26.0 / 25.0)
    fp26 = qb.find_gait(replace(gait[0].shape, r=26.0), 1.2, 1.5, 1.0)
    near = machine_gait(r26, fp26, guess=gait3, linearise=False)
    far = machine_gait(r26, fp26, linearise=False)
    assert near.ok and far.ok
    assert np.max(np.abs(near.state[STATE] - far.state[STATE])) < 1e-6
    assert np.max(np.abs(near.inputs[INPUTS] - far.inputs[INPUTS])) < 1e-6
    unused = machine_gait(r26, fp26, guess=replace(gait3, status="lost"), linearise=False)
    assert unused.strides == far.strides
    assert near.A.size == 0 and near.multipliers.size == 0  # linearise=False: no (A, B)


def test_the_first_stride_at_tol_is_a_step_from_the_coarse_residual(gait, monkeypatch):
    """From the template's start the solve's strides at TOL come after those at COARSE_TOL,
    the first of them a Newton-Picard step's trial from the coarse phase's last point (not that
    point again: its coarse residual, below COARSE_RESIDUAL, is the step's); where that trial
    fails (forced here), the point itself is run at TOL next and the solve reaches the same
    orbit."""
    from quadbound.robot import _layout as lay
    from quadbound.robot import gait as G
    from quadbound.robot import orbit as O
    from quadbound.robot.template import template_law, template_swing

    desc = description(LEGS)
    law = template_law(gait[0], desc.losses)
    p = _parameters(gait)
    s, u = G.machine_start(p, law, template_swing(desc.shape, law.apex, law.inputs))
    runs, strides = [], O.machine_strides

    def logged(p, S, U, tol):
        s1, out = strides(p, S, U, tol)
        if fail and tol == O.TOL and not any(t == O.TOL for t, _ in runs):
            out[:, lay.O_STATUS] = lay.ST_RAISED  # the first trial at TOL fails
        runs.append((tol, np.atleast_2d(S)[0].copy()))
        return s1, out

    monkeypatch.setattr(O, "machine_strides", logged)
    for fail in (False, True):
        runs.clear()
        solve = O.newton_picard(p, s, u)
        tols = [t for t, _ in runs]
        first = tols.index(O.TOL)
        assert solve.converged and tols[first - 1] == O.COARSE_TOL
        assert set(tols[first:]) == {O.TOL}
        last_coarse, trial, after = (runs[k][1] for k in (first - 1, first, first + 1))
        assert np.max(np.abs(trial - last_coarse)) > 1e-9  # a step, not the point again
        if not fail:
            stepped = solve
            continue
        assert np.array_equal(after, last_coarse)  # the fallback: the point itself at TOL
        assert np.max(np.abs(solve.state[STATE] - stepped.state[STATE])) < 1e-6


def test_newton_picard_reaches_full_newtons_orbit_in_fewer_strides(gait, gait3):
    """Newton on the pitch and the inputs with the legs' state by Picard (robot/gait.
    newton_picard) converges by itself from the template's start (not by periodic_gait's
    fallback to Newton on every unknown) to the orbit full Newton reaches, with fewer strides
    (measured at 3 % legs: 31 against 65); the map's leg block, with the torso's equations
    solved, contracts (measured 0.04)."""
    from quadbound.robot import gait as G
    from quadbound.robot import orbit as O
    from quadbound.robot.template import template_law, template_swing

    desc = description(LEGS)
    law = template_law(gait[0], desc.losses)
    s, u = G.machine_start(_parameters(gait), law, template_swing(desc.shape, law.apex, law.inputs))
    p = _parameters(gait)
    picard, full = O.newton_picard(p, s, u), O.full_newton(p, s, u)
    assert picard.converged and full.converged and picard.strides < full.strides
    assert np.max(np.abs(picard.state[STATE] - full.state[STATE])) < 1e-6
    assert np.max(np.abs(picard.inputs[INPUTS] - full.inputs[INPUTS])) < 1e-6
    assert np.max(np.abs(picard.state[STATE] - gait3.state[STATE])) < 1e-6
    # the contraction its Picard half rests on, from the whole map's linearisation
    A, B = gait3.A, gait3.B
    J = np.hstack([A - np.eye(len(A)), B])
    a, legs = [1, *range(len(A), len(A) + 3)], list(range(4, len(A)))
    G_legs = A[np.ix_(legs, legs)] - J[np.ix_(legs, a)] @ np.linalg.solve(
        J[np.ix_(range(4), a)], J[np.ix_(range(4), legs)])  # fmt: skip
    assert np.max(np.abs(np.linalg.eigvals(G_legs))) < 0.2


def test_where_newton_picard_fails_full_newton_runs(gait, gait3, monkeypatch):
    from dataclasses import replace

    from quadbound.robot import orbit as O

    original = O.newton_picard

    def fails(*args, **kw):
        solve = original(*args, **kw)
        return replace(solve, result=replace(solve.result, converged=False, reason="planted"))

    monkeypatch.setattr(O, "newton_picard", fails)
    solve = O.periodic_gait(_parameters(gait), gait3.state, gait3.inputs)
    assert solve.converged and np.max(np.abs(solve.state[STATE] - gait3.state[STATE])) < 1e-7
    assert solve.jacobian is None  # full Newton's


def test_a_screened_orbit_is_the_orbit_to_a_rankings_precision(gait, gait3, monkeypatch):
    """machine_gait's screen (strides at the coarse tolerance, the residual to SCREEN_RESIDUAL,
    Newton-Picard alone) from a neighbouring shape's orbit: the same orbit as the full solve
    to well within its residual, and its stride's demand to 5e-4 (the design ranks on it:
    measured ~3e-4 at most, the peak torque, tracked at the coarse strides' steps),
    in fewer strides; the neighbour's Jacobian starts Newton-Picard."""
    from dataclasses import replace

    from quadbound.robot import orbit as O

    desc = description(LEGS)
    r26 = replace(desc, leg_stiffness=desc.leg_stiffness * 26.0 / 25.0)
    fp26 = qb.find_gait(replace(gait[0].shape, r=26.0), 1.2, 1.5, 1.0)
    full = machine_gait(r26, fp26, guess=gait3, linearise=False)
    seen = []
    original = O.newton_picard

    def recording(*args, **kw):
        seen.append(kw.get("jacobian"))
        return original(*args, **kw)

    monkeypatch.setattr(O, "newton_picard", recording)
    screened = machine_gait(r26, fp26, guess=gait3, screen=True)
    assert screened.ok and screened.screened and screened.A.size == 0
    assert screened.residual <= O.SCREEN_RESIDUAL and screened.strides < full.strides
    assert seen[0] is not None and np.array_equal(seen[0], gait3.jacobian)
    assert np.max(np.abs(screened.state[STATE] - full.state[STATE])) < 10 * O.SCREEN_RESIDUAL
    a, b = screened.demand, full.demand
    for name in ("torque_rms", "torque_peak", "speed_peak", "speed_rms"):
        assert getattr(a, name) == pytest.approx(getattr(b, name), rel=5e-4)
