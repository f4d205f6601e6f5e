"""The template's ground (r_g, tau_g*) as MuJoCo contact parameters (solref, solimp).

The template's ground under a virtual leg's toe is a spring-damper, F = k_g u + b_g u' for a
penetration u >= 0 (``energetics/_losses.py``: k_g = r_g m g / l0, b_g = tau_g* r_g m / t_s with
t_s = sqrt(l0 / g); per virtual leg, ``Losses.to_si(robot, per="pair")``).

MuJoCo's soft contact is not a spring in N/m. For one active normal row with position residual r
(r < 0 when penetrating), velocity v, unconstrained acceleration a0, true inverse effective mass
A = J M^-1 J^T and constant impedance d (solimp = (d, d, ...)), the solver returns the force
f = (a_ref - a0) / (A + R) with

    a_ref = -B v - K d r,    R = Ahat (1 - d) / d,
    K = -solref[0] / d^2,    B = -solref[1] / d          (the direct, negative solref form),

where Ahat is MuJoCo's approximation of A: ``body_invweight0`` of the foot's body (its mean
translational inverse inertia at qpos0; the world adds nothing). With a = a0 + A f the row's
acceleration, (A + R) a = R a0 + A a_ref; dividing by A R:

    (1/A + d / ((1 - d) Ahat)) a = a0 / A - [d^2 K / ((1 - d) Ahat)] r - [d B / ((1 - d) Ahat)] v.

a0 / A is the applied force along the normal (gravity, the leg spring, ...), so the contact IS a
linear spring-damper on the foot, for any A, with

    k_contact = -solref[0] / ((1 - d) Ahat)          [N/m]
    b_contact = -solref[1] / ((1 - d) Ahat)          [N s/m]
    an added normal mass  m_add = d / ((1 - d) Ahat)  [kg]

hence the mapping used here: solref = (-k_g (1 - d) Ahat, -b_g (1 - d) Ahat), solimp = (d, d, w,
0.5, 2) with d = IMPEDANCE = 0.1: m_add = 0.11 / Ahat, ~8 g on the default design's 50 g foot
(0.1 % of the robot). Smaller d shrinks m_add but, measured on the default design, d = 0.01 made
the stance chatter (the hip speed jumping ~2 rad/s per step with the noslip pass) and the stride
converge only at dt ~ 2.5e-5 s; d = 0.1 has the same stride from dt 2e-4 to 2.5e-5 s (apex
height 1.0862 - 1.0868 l0) and no chatter. The force on the foot never pulls: the contact
holds while k u + b u' >= -m_add a0 (a0 the foot's unconstrained normal acceleration), which is
the template's F >= 0 as m_add -> 0. A rigid ground (r_g = inf) gets MuJoCo's usual stiff
contact instead: solref = (2 dt, 1) (time constant and damping ratio), solimp = (RIGID, RIGID,
...).

``Ahat`` is read from the compiled model, so the writer compiles twice (see mjcf.write_mjcf).
Checked in tests/machine/test_ground.py: the static penetration of a loaded foot is m g / k_g
and its rebound from a drop matches (to 3e-4) the Kelvin-Voigt contact with m_add above.
"""

from __future__ import annotations

import math

from ..robot.machine import IMPEDANCE  # d: the ground's impedance (module docstring)

IMPEDANCE_WIDTH = 1e-3  # m, irrelevant with dmin = dmax
RIGID = 0.99  # the impedance of a rigid ground (0.9999 measures worse: the feet sink deeper)


def ground_si(
    ground_stiffness: float, ground_time_constant: float, mass: float, leg_length: float, g: float
) -> tuple[float, float]:
    """(k_g N/m, b_g N s/m) under one VIRTUAL leg's toe from r_g and tau_g* (Losses' definition)."""
    if math.isinf(ground_stiffness):
        return math.inf, 0.0
    k = ground_stiffness * mass * g / leg_length
    ts = math.sqrt(leg_length / g)
    return k, ground_time_constant * ts * k


def contact_parameters(
    stiffness: float,
    damping: float,
    invweight: float,
    *,
    impedance: float = IMPEDANCE,
    timestep: float = 1e-4,
) -> tuple[tuple[float, float], tuple[float, float, float, float, float]]:
    """(solref, solimp) giving a contact of ``stiffness`` N/m and ``damping`` N s/m for a body
    whose ``body_invweight0`` (translational) is ``invweight`` 1/kg; see the module docstring."""
    if math.isinf(stiffness):
        return (2.0 * timestep, 1.0), (RIGID, RIGID, IMPEDANCE_WIDTH, 0.5, 2.0)
    if not (0.0 < impedance < 1.0):
        raise ValueError(f"impedance = {impedance!r} must be in (0, 1)")
    s = (1.0 - impedance) * invweight
    solref = (-stiffness * s, -max(damping, 0.0) * s)
    return solref, (impedance, impedance, IMPEDANCE_WIDTH, 0.5, 2.0)


def contact_law(solref, solimp, invweight: float) -> tuple[float, float, float]:
    """The inverse: (k N/m, b N s/m, added normal mass kg) of a direct-form contact."""
    d = float(solimp[1])
    s = (1.0 - d) * invweight
    return -solref[0] / s, -solref[1] / s, d / s
