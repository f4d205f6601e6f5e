"""Slow, independent reference for the apex-to-apex stride map (used only by the tests).

Planar bounding quadruped template, dimensionless (lengths / l0, time / sqrt(l0 / g), mass m = 1).
Conventions: docs/conventions.md. State z = (x, y, th, xd, yd, thd). Leg 0 is the back leg
(s = -1), leg 1 the front leg (s = +1). Every phase, flight included, is integrated numerically with
scipy's DOP853 and terminal events; nothing here shares code with the compiled implementation.

Simultaneous events: after a terminal event at time te, every candidate event of the new
configuration is evaluated at te; one that is heading across in its own direction and is within
VALUE_TOL in value, or within TIME_TOL in (linearly extrapolated) time, fires at te as well. This is
repeated until nothing else fires, so a pronk goes flight -> double stance -> flight, and a leg that
touches down while already extending (ldot > 0) lifts off at once (a zero-length stance).
"""

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

SIGN = (-1.0, 1.0)  # back, front
PHASE_CODE = {(): "fl", (0,): "b", (1,): "f", (0, 1): "bf"}
PHASE_LIMIT = 50.0  # longest allowed phase ("timeout")
MAX_STEP = 0.05  # keeps events from hiding inside one long (exact) ballistic step
VALUE_TOL = 1e-10  # simultaneity in event-function value ...
TIME_TOL = 1e-10  # ... or in time
FD_STEP = 1e-7  # finite-difference step for event-function rates


# --------------------------------------------------------------------------------------------
# Quadruped kinematics, dynamics, energy
# --------------------------------------------------------------------------------------------
def _hip(z, s, p):
    """Hip position (x, y)."""
    return z[0] + s * p * math.cos(z[2]), z[1] + s * p * math.sin(z[2])


def _hip_velocity(z, s, p):
    return z[3] - s * p * math.sin(z[2]) * z[5], z[4] + s * p * math.cos(z[2]) * z[5]


def _leg(z, s, p, x_toe):
    """Length l, absolute angle gamma and rate ldot of a leg whose toe is at (x_toe, 0)."""
    xh, yh = _hip(z, s, p)
    vx, vy = _hip_velocity(z, s, p)
    dx = x_toe - xh  # toe - hip = l (sin gamma, -cos gamma)
    length = math.hypot(dx, yh)
    return length, math.atan2(dx, yh), (-dx * vx + yh * vy) / length


def _rhs(z, r, p, j, toes):
    """Passive EOM; toes maps stance leg -> toe x."""
    xdd, ydd, thdd = 0.0, -1.0, 0.0
    for leg, x_toe in toes.items():
        s = SIGN[leg]
        length, gamma, _ = _leg(z, s, p, x_toe)
        force = r * (1.0 - length)  # along toe -> hip
        xdd -= force * math.sin(gamma)
        ydd += force * math.cos(gamma)
        thdd += s * force * math.cos(gamma - z[2]) / (j * p)
    return np.array([z[3], z[4], z[5], xdd, ydd, thdd])


def _energy(z, r, p, j, toes):
    e = 0.5 * (z[3] ** 2 + z[4] ** 2) + 0.5 * j * p * p * z[5] ** 2 + z[1]
    for leg, x_toe in toes.items():
        e += 0.5 * r * (1.0 - _leg(z, SIGN[leg], p, x_toe)[0]) ** 2
    return e


# --------------------------------------------------------------------------------------------
# Events
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Event:
    kind: str  # "touchdown", "liftoff", "hip_ground", "apex"
    leg: int  # 0 back, 1 front, -1 body
    fun: object  # g(z)
    direction: float

    def for_scipy(self):
        def g(t, z):
            return self.fun(z)

        g.terminal = True
        g.direction = self.direction
        return g


def _candidates(p, gtd, toes, done):
    """Events that can end the current phase."""
    events = []
    for leg in (0, 1):
        s = SIGN[leg]
        events.append(_Event("hip_ground", leg, lambda z, s=s: _hip(z, s, p)[1], -1.0))
        if leg in toes:
            xt = toes[leg]
            events.append(
                _Event("liftoff", leg, lambda z, s=s, xt=xt: _leg(z, s, p, xt)[0] - 1, 1.0)
            )
        elif leg not in done:
            c = math.cos(gtd[leg])
            events.append(_Event("touchdown", leg, lambda z, s=s, c=c: _hip(z, s, p)[1] - c, -1.0))
    if len(done) == 2 and not toes:
        events.append(_Event("apex", -1, lambda z: z[4], -1.0))
    return events


def _fires_now(ev, z, zdot):
    """Is event ev (heading across in its direction) within tolerance of firing at state z?"""
    g = ev.fun(z)
    rate = (ev.fun(z + FD_STEP * zdot) - g) / FD_STEP
    if rate * ev.direction <= 0.0:
        return False
    return abs(g) <= VALUE_TOL or abs(g) <= TIME_TOL * abs(rate)


# --------------------------------------------------------------------------------------------
# Stride map
# --------------------------------------------------------------------------------------------
def _nan_result(status, energy_start=math.nan, phases=""):
    nan2 = np.full(2, np.nan)
    return {
        "status": status,
        "apex": np.full(4, np.nan),
        "stride_time": math.nan,
        "distance": math.nan,
        "phases": phases,
        "touchdown_time": nan2.copy(),
        "liftoff_time": nan2.copy(),
        "liftoff_angle": nan2.copy(),
        "energy_start": energy_start,
        "energy_end": math.nan,
    }


def _input_status(r, p, j, y, theta, xdot, thetadot, gamma_back, gamma_front):
    values = (r, p, j, y, theta, xdot, thetadot, gamma_back, gamma_front)
    if not all(math.isfinite(v) for v in values) or min(r, p, j) <= 0.0:
        return "invalid_input"
    if max(abs(gamma_back), abs(gamma_front)) >= 0.5 * math.pi:
        return "bad_angle"
    for s, g in zip(SIGN, (gamma_back, gamma_front), strict=True):
        if y + s * p * math.sin(theta) <= math.cos(g):
            return "apex_below_touchdown"
    return None


def reference_stride(
    r, p, j, y, theta, xdot, thetadot, gamma_back, gamma_front, rtol=1e-11, atol=1e-11
):
    """One apex-to-apex stride from the apex (x = 0, y, theta, xdot, ydot = 0, thetadot).

    Returns a dict: status ("ok" or a failure string), apex = [y, theta, xdot, thetadot] at the
    next apex, stride_time, distance (x at the next apex), phases (e.g. "fl-b-bf-f-fl"),
    touchdown_time, liftoff_time, liftoff_angle (absolute gamma) as [back, front], energy_start,
    energy_end. On failure every number is NaN except energy_start (once the inputs are valid);
    phases then holds the sequence reached so far. Never raises.
    """
    try:
        args = [float(v) for v in (r, p, j, y, theta, xdot, thetadot, gamma_back, gamma_front)]
    except (TypeError, ValueError):
        return _nan_result("invalid_input")
    r, p, j, y, theta, xdot, thetadot, gamma_back, gamma_front = args
    status = _input_status(*args)
    if status:
        return _nan_result(status)

    gtd = (gamma_back, gamma_front)
    z = np.array([0.0, y, theta, xdot, 0.0, thetadot])
    e_start = float(_energy(z, r, p, j, {}))
    toes, done, t, phases = {}, set(), 0.0, ["fl"]
    td, lo, lo_angle = np.full(2, np.nan), np.full(2, np.nan), np.full(2, np.nan)

    def fail(status):
        return _nan_result(status, e_start, "-".join(phases))

    for _ in range(6):  # at most 4 leg events and the apex, some possibly simultaneous
        events = _candidates(p, gtd, toes, done)
        sol = solve_ivp(
            lambda t, z, tt=dict(toes): _rhs(z, r, p, j, tt),
            (t, t + PHASE_LIMIT),
            z,
            method="DOP853",
            rtol=rtol,
            atol=atol,
            max_step=MAX_STEP,
            events=[ev.for_scipy() for ev in events],
        )
        if sol.status == 0:
            return fail("timeout")
        if sol.status < 0:
            return fail("integration_failed")
        k = next(i for i, te in enumerate(sol.t_events) if len(te))
        t, z = float(sol.t_events[k][0]), np.array(sol.y_events[k][0])

        # Fire the event that stopped the integration, then everything simultaneous with it.
        fired, queue = set(), [events[k]]
        while queue:
            kinds = {ev.kind for ev in queue}
            if "hip_ground" in kinds:
                return fail("hip_ground")
            if "apex" in kinds:
                return {
                    "status": "ok",
                    "apex": z[[1, 2, 3, 5]].copy(),
                    "stride_time": t,
                    "distance": float(z[0]),
                    "phases": "-".join(phases),
                    "touchdown_time": td,
                    "liftoff_time": lo,
                    "liftoff_angle": lo_angle,
                    "energy_start": e_start,
                    "energy_end": float(_energy(z, r, p, j, {})),
                }
            for ev in queue:  # touchdowns and liftoffs
                fired.add((ev.kind, ev.leg))
                s = SIGN[ev.leg]
                if ev.kind == "touchdown":
                    toes[ev.leg] = _hip(z, s, p)[0] + math.sin(gtd[ev.leg])
                    td[ev.leg] = t
                else:
                    lo_angle[ev.leg] = _leg(z, s, p, toes.pop(ev.leg))[1]
                    lo[ev.leg] = t
                    done.add(ev.leg)
            if len(done) == 2 and not toes and z[4] <= 0.0:
                return fail("no_apex")
            zdot = _rhs(z, r, p, j, toes)
            queue = [
                ev
                for ev in _candidates(p, gtd, toes, done)
                if (ev.kind, ev.leg) not in fired and _fires_now(ev, z, zdot)
            ]

        code = PHASE_CODE[tuple(sorted(toes))]
        if code != phases[-1]:
            phases.append(code)
        if min(_hip(z, s, p)[1] for s in SIGN) <= 0.0:
            return fail("hip_ground")
    return fail("integration_failed")  # unreachable: every pass fires at least one event


# --------------------------------------------------------------------------------------------
# Separately written point-mass SLIP (the quadruped pronk must equal it with k = 2 r)
# --------------------------------------------------------------------------------------------
def _slip_rhs(w, k, x_toe):
    """w = (x, y, xd, yd); x_toe None in flight."""
    ax, ay = 0.0, -1.0
    if x_toe is not None:
        dx = x_toe - w[0]
        length = math.hypot(dx, w[1])
        force = k * (1.0 - length)
        ax -= force * dx / length  # sin g = dx / l
        ay += force * w[1] / length  # cos g = y / l
    return [w[2], w[3], ax, ay]


def _slip_event(fun, direction):
    fun.terminal = True
    fun.direction = direction
    return fun


def _slip_phase(w, t, k, x_toe, event, rtol, atol):
    """Integrate one SLIP phase until `event`; returns (t, w) or a failure string."""
    ground = _slip_event(lambda t, w: w[1], -1.0)
    sol = solve_ivp(
        lambda t, w: _slip_rhs(w, k, x_toe),
        (t, t + PHASE_LIMIT),
        w,
        method="DOP853",
        rtol=rtol,
        atol=atol,
        max_step=MAX_STEP,
        events=[event, ground],
    )
    if sol.status == 0:
        return "timeout"
    if sol.status < 0:
        return "integration_failed"
    if len(sol.t_events[1]):
        return "hip_ground"
    return float(sol.t_events[0][0]), np.array(sol.y_events[0][0])


def reference_slip_stride(k, y, xdot, gamma_td, rtol=1e-11, atol=1e-11):
    """Apex-to-apex stride of a point-mass spring-mass hopper (leg stiffness k).

    Returns a dict: status, apex = [y, xdot], stride_time, distance, touchdown_time, liftoff_time.
    """
    out = {
        "status": "ok",
        "apex": np.full(2, np.nan),
        "stride_time": math.nan,
        "distance": math.nan,
        "touchdown_time": math.nan,
        "liftoff_time": math.nan,
    }
    try:
        k, y, xdot, gamma_td = (float(v) for v in (k, y, xdot, gamma_td))
    except (TypeError, ValueError):
        return out | {"status": "invalid_input"}
    if not all(math.isfinite(v) for v in (k, y, xdot, gamma_td)) or k <= 0:
        return out | {"status": "invalid_input"}
    if abs(gamma_td) >= 0.5 * math.pi:
        return out | {"status": "bad_angle"}
    if y <= math.cos(gamma_td):
        return out | {"status": "apex_below_touchdown"}

    c = math.cos(gamma_td)
    res = _slip_phase(
        [0.0, y, xdot, 0.0], 0.0, k, None, _slip_event(lambda t, w: w[1] - c, -1), rtol, atol
    )
    if isinstance(res, str):
        return out | {"status": res}
    t_td, w = res
    x_toe = w[0] + math.sin(gamma_td)

    def length(t, w):
        return math.hypot(x_toe - w[0], w[1]) - 1.0

    ldot = (-(x_toe - w[0]) * w[2] + w[1] * w[3]) / math.hypot(x_toe - w[0], w[1])
    if ldot > 0.0:  # touches down while extending: zero-length stance
        t_lo = t_td
    else:
        res = _slip_phase(w, t_td, k, x_toe, _slip_event(length, +1), rtol, atol)
        if isinstance(res, str):
            return out | {"status": res}
        t_lo, w = res
    out |= {"touchdown_time": t_td, "liftoff_time": t_lo}
    if w[3] <= 0.0:
        return out | {"status": "no_apex"}
    res = _slip_phase(w, t_lo, k, None, _slip_event(lambda t, w: w[3], -1), rtol, atol)
    if isinstance(res, str):
        return out | {"status": res}
    t_end, w = res
    return out | {"apex": np.array([w[1], w[2]]), "stride_time": t_end, "distance": float(w[0])}


# --------------------------------------------------------------------------------------------
# Random inputs over the paper's ranges
# --------------------------------------------------------------------------------------------
INPUT_KEYS = ("r", "p", "j", "y", "theta", "xdot", "thetadot", "gamma_back", "gamma_front")


def random_stride_inputs(n, seed=0):
    """Plausible stride inputs over the paper's ranges (dict of arrays keyed by INPUT_KEYS).

    ~20 % exact pronks (theta = thetadot = 0, equal angles), ~10 % with one crossed (negative) leg
    angle; touchdown angles within 0.05..0.45 rad in magnitude.

    Every apex is above the touchdown height of both hips (resampled otherwise).
    """
    rng = np.random.default_rng(seed)
    out = {key: np.empty(n) for key in INPUT_KEYS}
    for i in range(n):
        kind = rng.random()
        while True:
            v = {
                "r": rng.uniform(10.0, 30.0),
                "p": rng.uniform(0.25, 1.0),
                "j": rng.uniform(0.7, 1.45),
                "y": rng.uniform(1.0, 1.35),
                "theta": rng.uniform(-0.1, 0.1),
                "xdot": rng.uniform(0.6, 2.4),
                "thetadot": rng.uniform(-3.0, 3.0),
            }
            # Touchdown angles near the spring-mass neutral angle, sin(g) ~ xd * Ts / 2 with stance
            # time Ts ~ pi / sqrt(1.5 r), so that most strides have a next apex.
            neutral = math.asin(min(0.9, v["xdot"] * math.pi / (2.0 * math.sqrt(1.5 * v["r"]))))
            for leg in ("gamma_back", "gamma_front"):
                v[leg] = float(np.clip(neutral * rng.uniform(0.9, 1.3), 0.05, 0.45))
            if kind < 0.2:  # exact pronk
                v["theta"] = v["thetadot"] = 0.0
                v["gamma_front"] = v["gamma_back"]
            elif kind < 0.3:  # one crossed leg
                leg = "gamma_back" if rng.random() < 0.5 else "gamma_front"
                v[leg] = -v[leg]
            if _input_status(*(v[key] for key in INPUT_KEYS)) is None:
                break
        for key in INPUT_KEYS:
            out[key][i] = v[key]
    return out
