"""The designed robot as a URDF (robot.urdf) for ROS, pinocchio or Isaac users: the bodies,
joints, limits, masses and inertias of robot3d.xml (mjcf.py's 3-D model), from the same robot
description.

Links: ``torso`` (the floating base: no joint to the world), per leg (bl, br, fl, fr) ``thigh_*``
on a continuous hip joint ``hip_*`` (axis -y, as robot3d.xml's hinge; effort the drive's peak
torque, velocity its intermittent speed, N m and rad/s at the gearhead output) and ``foot_*`` on
a prismatic joint ``leg_*`` (axis -z, from -0.9 l0 to 0: the leg shortens from its rest length;
damping the leg's). URDF has no joint spring and no soft ground: the leg spring's stiffness and
the ground's (k_g, b_g) per toe are given in a comment and in ``<quadbound>`` elements, which URDF
readers ignore. The rotor's reflected inertia I_r g_p^2 is left to the reader's actuator model
(robot3d.xml has it as the hip's armature).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

from ..robot import RobotDescription
from ..robot.build import description_of, read_design
from .mjcf import LEAST_INERTIA, LEGS_3D, torso_inertia_3d


def _v(*xs: float) -> str:
    return " ".join(f"{x:.17g}" for x in xs)


def _link(robot, name: str, mass: float, com_z: float, inertia, geometry=None) -> None:
    link = ET.SubElement(robot, "link", name=name)
    inertial = ET.SubElement(link, "inertial")
    ET.SubElement(inertial, "origin", xyz=_v(0, 0, com_z), rpy="0 0 0")
    ET.SubElement(inertial, "mass", value=f"{mass:.17g}")
    ixx, iyy, izz = inertia
    ET.SubElement(
        inertial,
        "inertia",
        ixx=f"{ixx:.17g}",
        iyy=f"{iyy:.17g}",
        izz=f"{izz:.17g}",
        ixy="0",
        ixz="0",
        iyz="0",
    )
    if geometry is not None:
        for kind in ("visual", "collision"):
            shape = ET.SubElement(ET.SubElement(link, kind), "geometry")
            ET.SubElement(shape, geometry[0], **geometry[1])


def _joint(robot, name, kind, parent, child, xyz, axis, **limit) -> ET.Element:
    joint = ET.SubElement(robot, "joint", name=name, type=kind)
    ET.SubElement(joint, "parent", link=parent)
    ET.SubElement(joint, "child", link=child)
    ET.SubElement(joint, "origin", xyz=_v(*xyz), rpy="0 0 0")
    ET.SubElement(joint, "axis", xyz=_v(*axis))
    ET.SubElement(joint, "limit", {k: f"{v:.17g}" for k, v in limit.items()})
    return joint


def urdf_string(desc: RobotDescription) -> str:
    """The URDF text of ``desc`` (module docstring)."""
    l0, leg, dr = desc.leg_length, desc.leg, desc.drive
    d, w, h = desc.half_hip_separation, desc.hip_width, desc.body_height
    floor = LEAST_INERTIA * leg.mass * l0 * l0
    k_g, b_g = desc.virtual_ground
    robot = ET.Element("robot", name="quadbound")
    robot.append(
        ET.Comment(
            f" written by quadbound.machine.urdf from the robot description (SI). Leg spring "
            f"{desc.leg_stiffness:.6g} N/m per leg (rest at leg_* = 0), ground per toe k_g "
            f"{k_g / 2:.6g} N/m, b_g {b_g / 2:.6g} N s/m, friction {desc.friction:g}; hip drive: "
            f"{dr.motor} with gearhead {dr.gearhead}, g_p {dr.reduction:.6g}, rotor inertia "
            f"{dr.rotor_inertia:.6g} kg m^2 "
        )
    )
    # MuJoCo's URDF import: keep the floating base as a body of its own (other readers skip it)
    ET.SubElement(
        ET.SubElement(robot, "mujoco"),
        "compiler",
        fusestatic="false",
        discardvisual="false",
        angle="radian",
    )
    ET.SubElement(
        robot,
        "quadbound",
        leg_stiffness=f"{desc.leg_stiffness:.17g}",
        ground_stiffness=f"{k_g / 2:.17g}",
        ground_damping=f"{b_g / 2:.17g}",
        armature=f"{dr.armature:.17g}",
    )
    _link(
        robot,
        "torso",
        desc.torso_mass,
        0.0,
        torso_inertia_3d(desc),
        ("box", {"size": _v(2 * d, w, h)}),
    )
    unlimited = 1e9  # URDF needs an effort and a velocity: a drive without ratings has none
    peak = dr.peak_torque if math.isfinite(dr.peak_torque) else unlimited
    speed = dr.peak_speed if math.isfinite(dr.peak_speed) else unlimited
    own = max(leg.upper_inertia, floor)
    for name, sx, sy in LEGS_3D:
        _link(robot, f"thigh_{name}", leg.upper_mass, -leg.upper_com, (own, own, own))
        foot = max(leg.foot_own_inertia, floor)
        _link(
            robot,
            f"foot_{name}",
            leg.foot_mass,
            0.0,
            (foot, foot, foot),
            ("sphere", {"radius": f"{leg.foot_radius:.17g}"}),
        )
        _joint(
            robot,
            f"hip_{name}",
            "continuous",
            "torso",
            f"thigh_{name}",
            (sx * d, sy * 0.5 * w, 0),
            (0, -1, 0),
            effort=peak,
            velocity=speed,
        )
        slide = _joint(
            robot,
            f"leg_{name}",
            "prismatic",
            f"thigh_{name}",
            f"foot_{name}",
            (0, 0, -leg.foot_center),
            (0, 0, -1),
            lower=-0.9 * l0,
            upper=0.0,
            effort=0.9 * l0 * desc.leg_stiffness,
            velocity=10.0 * desc.speed_scale,
        )  # fmt: skip (a bound, not a rating)
        ET.SubElement(
            slide, "dynamics", damping=f"{desc.virtual_leg_damping / 2:.17g}", friction="0"
        )
    ET.indent(robot)
    return '<?xml version="1.0"?>\n' + ET.tostring(robot, encoding="unicode") + "\n"


def write_urdf(desc: RobotDescription, path) -> Path:
    """Write the URDF of ``desc`` to ``path`` (folders made as needed); the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(urdf_string(desc))
    return path


def write_design_urdf(folder, *, hip_width: float | None = None) -> Path:
    """DIR/robot.urdf from DIR/design.json's robot (``hip_width`` over l0 replaces its own)."""
    folder = Path(folder)
    desc = description_of(read_design(folder), hip_width=hip_width)
    return write_urdf(desc, folder / "robot.urdf")
