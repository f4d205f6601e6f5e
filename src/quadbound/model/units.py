"""Conversions between SI quantities of a physical robot and the template's dimensionless units.

Lengths are in units of the leg rest length l0, time in sqrt(l0 / g), speed in sqrt(g l0) (the
Froude number), forces in m g (the force of a leg PAIR, the virtual leg) and energies in m g l0.
Angles are the same in both systems (radians). Every function takes the ``Robot`` whose scales
define the conversion.
"""

from __future__ import annotations

from typing import NamedTuple

from .params import Robot


class ApexState(NamedTuple):
    """Dimensionless apex state: height y / l0, pitch (rad), Froude number, pitch rate."""

    y: float
    theta: float
    xdot: float
    thetadot: float


class ApexStateSI(NamedTuple):
    """Apex state in SI: COM height (m), pitch (rad), forward speed (m/s), pitch rate (rad/s)."""

    height: float
    pitch: float
    speed: float
    pitch_rate: float


def length_to_dimensionless(robot: Robot, length_m):
    """A length in m as a multiple of the leg rest length."""
    return length_m / robot.leg_length


def length_to_si(robot: Robot, length):
    """A dimensionless length in m."""
    return length * robot.leg_length


def speed_to_froude(robot: Robot, speed_m_s):
    """A speed in m/s as a Froude number v / sqrt(g l0), eq. (13)."""
    return speed_m_s / robot.speed_scale


def froude_to_speed(robot: Robot, froude):
    """A Froude number as a speed in m/s."""
    return froude * robot.speed_scale


def rate_to_dimensionless(robot: Robot, rate_per_s):
    """A rate in 1/s (e.g. a pitch rate in rad/s) in dimensionless units, times sqrt(l0 / g)."""
    return rate_per_s * robot.time_scale


def rate_to_si(robot: Robot, rate):
    """A dimensionless rate in 1/s."""
    return rate / robot.time_scale


def time_to_si(robot: Robot, time):
    """A dimensionless time in s."""
    return time * robot.time_scale


def time_to_dimensionless(robot: Robot, time_s):
    """A time in s in units of sqrt(l0 / g)."""
    return time_s / robot.time_scale


def force_to_si(robot: Robot, force):
    """A dimensionless force (of the virtual leg, i.e. a leg pair) in N."""
    return force * robot.force_scale


def energy_to_si(robot: Robot, energy):
    """A dimensionless energy in J."""
    return energy * robot.energy_scale


def apex_to_dimensionless(robot: Robot, apex: ApexStateSI) -> ApexState:
    """An SI apex state (m, rad, m/s, rad/s) in the template's units."""
    height, pitch, speed, pitch_rate = apex
    return ApexState(
        y=length_to_dimensionless(robot, height),
        theta=pitch,
        xdot=speed_to_froude(robot, speed),
        thetadot=rate_to_dimensionless(robot, pitch_rate),
    )


def apex_to_si(robot: Robot, apex: ApexState) -> ApexStateSI:
    """A dimensionless apex state in SI (m, rad, m/s, rad/s)."""
    y, theta, xdot, thetadot = apex
    return ApexStateSI(
        height=length_to_si(robot, y),
        pitch=theta,
        speed=froude_to_speed(robot, xdot),
        pitch_rate=rate_to_si(robot, thetadot),
    )
