"""The designed robot as a planar MuJoCo model (MJCF), built with ``mujoco.MjSpec`` from its
description (quadbound.robot.RobotDescription: the one the design sizes and design.json carries).

Bodies and joints (qpos order):

    torso    slide x, slide z (the COM's height), hinge pitch (axis -y: theta > 0 nose up)
    thigh_b  hinge hip_b at (-d, 0, 0) in the torso (axis -y: phi = gamma - theta, the hip angle)
    foot_b   slide leg_b along the leg (qpos s: leg length l = l0 + s, limited to s <= 0)
    thigh_f, foot_f: the same at (+d, 0, 0)

so qpos = (x, y, theta, phi_b, s_b, phi_f, s_f). Each leg is a VIRTUAL leg (a pair of physical
legs, RobotDescription.virtual_leg): the thigh is the pair's upper legs (their mass at their
centre of mass along the leg, their own inertia), the foot the pair's unsprung feet (a sphere
whose lowest point is the toe: l0 from the hip when the leg is straight down); its slide joint
has the stiffness 2k of the pair and the damping b = b* m / t_s of the pair, its hip one motor
actuator standing for the pair's two drives: gear = the reduction g_p, ctrl = the two motors'
torque times the gearhead efficiency n_g, ctrlrange from the stall torque and forcerange from the
peak rating (DriveRatings at the output, / g_p); armature = 2 I_r g_p^2 when the catalogue has
the rotor inertia, else 0. The torso has the rest: m - 4 m_leg and J - 4 m_leg d^2, so that with
the legs' mass at the hips the model has the sheet's m and J. The ground contact maps (r_g,
tau_g*) through ground.py; friction is elliptic with noslip iterations (what a viewer sees), but
the runner (run.py) switches it off and holds each toe by Coulomb's law with a
hard stick instead (machine/toe.py: a tendon pin from the toe's tip, ``pin_b`` / ``pin_f``,
inactive in the file), as the compiled model has it (robot/_multibody.py); the 3-D robot's
toes the same with two pins each, along x and y (``pin_bl_x``, ``pin_bl_y``, ...).
MuJoCo's moving bodies need mass and inertia: a massless-leg description (the paper's template)
is refused, and an inertia below 1e-9 m_leg l0^2 (a point mass) is raised to it.
"""

from __future__ import annotations

import math
from pathlib import Path

from .. import defaults
from ..errors import ParameterError
from ..robot import RobotDescription
from ..robot.build import description_of, read_design
from ..robot.machine import LEAST_INERTIA
from .ground import contact_parameters

TIMESTEP = defaults.MUJOCO_TIMESTEP  # s
NOSLIP_ITERATIONS = 10
NOT_IN_CATALOGUE = "not in catalogue"
PIN_REACH = 1e3  # m, the toe pin's tendon (_add_toe_pin): its vertical pull is 1e-3 / PIN_REACH
PIN_IMPEDANCE = 0.9999  # the toe pin's (MuJoCo's most rigid)
# the 3-D toes' sideways pins': without abduction a toe cannot move sideways on the body, so the
# four y pins hold three of its freedoms (y, roll, yaw) and their left-right squeeze is the pins'
# regularisation's: at 0.9999 a nanometre's change of the toes' width (a roll of 1e-4 rad) pulls
# tens of N to kN; at 0.9 a few N, the tip held within 1e-5 l0 (tests/machine/test_toe.py)
PIN_IMPEDANCE_Y = 0.9
VISUAL = 0.012  # of l0: the drawn legs' radius (no mass, no contact)


MODELS = ("planar", "3d")
LEGS_3D = (("bl", -1, 1), ("br", -1, -1), ("fl", 1, 1), ("fr", 1, -1))  # (name, x side, y side)


def _inertia(value: float, floor: float) -> list[float]:
    v = max(value, floor)
    return [v, v, v]


def _new_spec(desc: RobotDescription, what: str, timestep: float, noslip_iterations: int):
    """An MjSpec with the options, the ground plane and a comment naming the robot."""
    import mujoco

    if desc.leg.mass <= 0.0 or desc.leg.foot_mass <= 0.0 or desc.leg.upper_mass <= 0.0:
        raise ParameterError(
            f"leg mass = {desc.leg.mass:.6g} kg with a foot of {desc.leg.foot_mass:.6g} kg: "
            "MuJoCo's legs need mass in both parts (leg_mass > 0 and 0 < foot_mass < 1; the "
            "massless legs are the template's)"
        )
    dr, l0 = desc.drive, desc.leg_length
    spec = mujoco.MjSpec()
    spec.modelname = "quadbound"
    spec.comment = (
        f"written by quadbound.machine.mjcf from the robot description: {what}; SI units. m "
        f"{desc.mass:.6g} kg, J {desc.inertia:.6g} kg m^2, d {desc.half_hip_separation:.6g} m, "
        f"l0 {l0:.6g} m, one physical leg {desc.leg.mass:.6g} kg ({desc.leg.inertia:.6g} kg "
        f"m^2 about the hip, foot {desc.leg.foot_mass:.6g} kg), motor {dr.motor} gearhead "
        f"{dr.gearhead} g_p {dr.reduction:.6g} n_g {dr.efficiency:.6g}, rotor inertia "
        f"{'catalogue' if math.isfinite(dr.rotor_inertia) else NOT_IN_CATALOGUE}"
    )
    spec.compiler.degree = False
    spec.compiler.saveinertial = True  # to_xml writes every body's inertial
    spec.compiler.autolimits = True
    opt = spec.option
    opt.timestep = timestep
    opt.gravity = [0.0, 0.0, -desc.gravity]
    opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    opt.noslip_iterations = noslip_iterations
    spec.visual.global_.offwidth, spec.visual.global_.offheight = 640, 360
    # the scene's scale is the robot's, whatever sites the world holds (MuJoCo sets the
    # clipping planes from it: a toe pin's anchor PIN_REACH away hid the robot)
    spec.stat.extent, spec.stat.center = 2.0 * l0, [0.0, 0.0, l0]
    # what MuJoCo's renderer shows: a checkered ground (the run's speed at a glance), a light
    # from above and a side camera following the robot, slightly from above
    spec.add_texture(
        name="grid",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        width=256,
        height=256,
        rgb1=[0.82, 0.82, 0.78],
        rgb2=[0.68, 0.68, 0.64],
    )
    spec.add_texture(
        name="sky",
        type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        width=256,
        height=1536,
        rgb1=[0.75, 0.82, 0.9],
        rgb2=[1.0, 1.0, 1.0],
    )
    spec.add_material(
        name="grid", textures=["", "grid"], texrepeat=[1.0 / l0, 1.0 / l0], texuniform=True
    )
    world = spec.worldbody
    world.add_geom(
        name="ground",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[0, 0, 1],
        material="grid",
        contype=0,
        conaffinity=0,
    )
    world.add_light(
        name="sun",
        pos=[0, 0, 6 * l0],
        dir=[0, 0.3, -1],
        diffuse=[0.8, 0.8, 0.8],
        mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
    )
    tilt = math.radians(75.0)  # the camera's axis 15 deg below the horizontal
    world.add_camera(
        name="side",
        mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
        pos=[0, -2.6 * l0, 2.6 * l0 * math.tan(math.pi / 2 - tilt)],
        quat=[math.cos(tilt / 2), math.sin(tilt / 2), 0, 0],
    )
    return spec


def _add_leg(
    spec,
    torso,
    name: str,
    pos,
    desc: RobotDescription,
    legs: int,
    timestep: float,
    abduction: bool = False,
):
    """Leg ``name`` on ``torso`` at ``pos``: ``legs`` physical legs side by side (2 a virtual
    leg, 1 a leg of the 3-D robot) with their drives, spring, damper and ground contact;
    ``abduction``: a hinge about the body's x axis at the hip first (its drive added by
    _add_abduction_drive)."""
    import mujoco

    l0, dr = desc.leg_length, desc.drive
    leg = desc.leg.scaled(float(legs))
    rho, floor = leg.foot_radius, LEAST_INERTIA * leg.mass * l0 * l0
    thigh = torso.add_body(
        name=f"thigh_{name}",
        pos=list(pos),
        mass=leg.upper_mass,
        ipos=[0, 0, -leg.upper_com],
        explicitinertial=True,
        inertia=_inertia(leg.upper_inertia, floor),
    )
    if abduction:
        thigh.add_joint(
            name=f"abd_{name}",
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=[1, 0, 0],
            armature=legs * dr.armature,
        )
    thigh.add_joint(
        name=f"hip_{name}",
        type=mujoco.mjtJoint.mjJNT_HINGE,
        axis=[0, -1, 0],
        armature=legs * dr.armature,
    )
    thigh.add_geom(
        name=f"shank_{name}",
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        fromto=[0, 0, 0, 0, 0, -(l0 - rho)],
        size=[VISUAL * l0, 0, 0],
        rgba=[0.2, 0.2, 0.2, 1],
        contype=0,
        conaffinity=0,
        mass=0,
    )
    foot = thigh.add_body(
        name=f"foot_{name}",
        pos=[0, 0, -leg.foot_center],
        mass=leg.foot_mass,
        ipos=[0, 0, 0],
        explicitinertial=True,
        inertia=_inertia(leg.foot_own_inertia, floor),
    )
    foot.add_joint(
        name=f"leg_{name}",
        type=mujoco.mjtJoint.mjJNT_SLIDE,
        axis=[0, 0, -1],
        range=[-0.9 * l0, 0],
        limited=mujoco.mjtLimited.mjLIMITED_TRUE,
        stiffness=[legs * desc.leg_stiffness, 0.0, 0.0],
        springref=0.0,
        damping=[legs * desc.virtual_leg_damping / 2.0, 0.0, 0.0],
        solref_limit=[2.0 * timestep, 1.0],
        solimp_limit=[0.99, 0.99, 0.001, 0.5, 2.0],
    )
    foot.add_geom(
        name=f"toe_{name}",
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        size=[rho, 0, 0],
        rgba=[0.8, 0.3, 0.1, 1],
        contype=0,
        conaffinity=0,
        mass=0,
    )
    foot.add_geom(
        name=f"foot_{name}",
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        group=1,
        size=[max(rho, 1.5 * VISUAL * l0), 0, 0],
        rgba=[0.8, 0.3, 0.1, 1],
        contype=0,
        conaffinity=0,
        mass=0,
    )  # fmt: skip (drawn only)
    _add_drive(spec, f"hip_{name}", dr, legs)
    f = desc.friction
    spec.add_pair(
        name=f"ground_{name}",
        geomname1=f"toe_{name}",
        geomname2="ground",
        condim=3,
        friction=[f, f, 0.005, 0.0001, 0.0001],
    )


def _add_drive(spec, joint: str, dr, legs: int) -> None:
    """A motor actuator named as its joint: ``legs`` drives' gear and limits."""
    import mujoco

    act = spec.add_actuator(name=joint, target=joint, trntype=mujoco.mjtTrn.mjTRN_JOINT)
    act.set_to_motor()
    act.gear = [dr.reduction, 0, 0, 0, 0, 0]
    ctrl_max = legs * dr.stall_torque / dr.reduction
    force_max = legs * dr.peak_torque / dr.reduction
    if math.isfinite(force_max):
        act.ctrllimited = act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        ctrl_max = ctrl_max if math.isfinite(ctrl_max) else force_max
        act.ctrlrange, act.forcerange = [-ctrl_max, ctrl_max], [-force_max, force_max]


def _planar(desc: RobotDescription, timestep: float, noslip_iterations: int):
    """The planar robot: the torso on x, z and pitch, a virtual leg (two physical legs) at each
    hip."""
    import mujoco

    spec = _new_spec(desc, "planar, two virtual legs", timestep, noslip_iterations)
    d, l0 = desc.half_hip_separation, desc.leg_length
    torso = spec.worldbody.add_body(
        name="torso",
        mass=desc.torso_mass,
        ipos=[0, 0, 0],
        inertia=_inertia(desc.torso_inertia, 0.0),
        explicitinertial=True,
    )
    slide, hinge = mujoco.mjtJoint.mjJNT_SLIDE, mujoco.mjtJoint.mjJNT_HINGE
    torso.add_joint(name="x", type=slide, axis=[1, 0, 0])
    torso.add_joint(name="z", type=slide, axis=[0, 0, 1])
    torso.add_joint(name="pitch", type=hinge, axis=[0, -1, 0])
    torso.add_geom(
        name="body",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[d, 0.08 * l0, 0.06 * l0],
        rgba=[0.3, 0.45, 0.7, 1],
        contype=0,
        conaffinity=0,
        mass=0,
    )
    for name, x in (("b", -d), ("f", d)):
        _add_leg(spec, torso, name, (x, 0, 0), desc, 2, timestep)
        _add_toe_pin(spec, name, desc, timestep)
    return spec


def _add_toe_pin(
    spec,
    name: str,
    desc: RobotDescription,
    timestep: float,
    axes: tuple[tuple[str, float], ...] = (("", PIN_IMPEDANCE),),
):
    """The toe's horizontal pin in stance (run.py switches it, machine/toe.py): a spatial tendon
    from the toe's tip (a site at the leg's end, l0 + s from the hip) to a world site PIN_REACH
    ahead of it at its height, held at its length by an equality; the pin is horizontal to
    (toe height change) / PIN_REACH, so the normal stays the ground's spring-damper. Inactive
    until a touchdown. ``axes``: the pins' name suffixes and impedances, one pin each (the
    planar robot's one, "": along x; the 3-D robot's two, "_x" and "_y", the anchors PIN_REACH
    along x and y)."""
    import mujoco

    foot = spec.body(f"foot_{name}")
    foot.add_site(name=f"tip_{name}", pos=[0, 0, -desc.leg.foot_radius])
    for axis, impedance in axes:
        pin = f"pin_{name}{axis}"
        # the runner places the world's end at each stick (toe.py); near the origin in the file,
        # so that the model's extent (the renderer's clipping planes) stays the robot's, but not
        # at it (a site at its body's frame is compiled as that frame: its pos is never read)
        spec.worldbody.add_site(name=f"anchor_{name}{axis}", pos=[0, 0, -desc.leg_length])
        tendon = spec.add_tendon(name=pin, rgba=[0, 0, 0, 0], group=5)
        tendon.wrap_site(f"tip_{name}")
        tendon.wrap_site(f"anchor_{name}{axis}")
        spec.add_equality(
            name=pin,
            type=mujoco.mjtEq.mjEQ_TENDON,
            name1=pin,
            active=False,
            solref=[2.0 * timestep, 1.0],
            solimp=[impedance, impedance, 0.001, 0.5, 2.0],
        )


def torso_inertia_3d(desc: RobotDescription) -> tuple[float, float, float]:
    """(roll, pitch, yaw) inertia of the 3-D robot's torso about its centre of mass, kg m^2.

    Pitch is the description's (J less the four legs' mass at the hips). Roll and yaw are
    stated from a body of the torso's mass less its drives, a box of the body length 2d, the hip
    width w and the body height h, with the four drives (motor and gearhead) as points at the
    hips (+-d, +-w/2): roll = m_box (w^2 + h^2) / 12 + 4 m_drive (w/2)^2, and yaw from the same
    body's perpendicular axes, yaw = roll + pitch - m_box h^2 / 6 (exact for the box and the
    points; it keeps the three a valid inertia)."""
    drive = desc.drive.mass if math.isfinite(desc.drive.mass) else 0.0
    drive = min(drive, 0.25 * desc.torso_mass)
    box = desc.torso_mass - 4.0 * drive
    w, h = desc.hip_width, desc.body_height
    roll = box * (w * w + h * h) / 12.0 + 4.0 * drive * (0.5 * w) ** 2
    pitch = desc.torso_inertia
    return roll, pitch, max(roll + pitch - box * h * h / 6.0, abs(roll - pitch))


def _three_d(
    desc: RobotDescription, timestep: float, noslip_iterations: int, abduction: bool = False
):
    """The 3-D robot: a free-floating torso, four physical legs at (+-d, +-w/2) with one hip
    pitch drive each (and with ``abduction`` an abduction hinge and drive each, its actuators
    after the four hip actuators, the four drives' mass added to the torso at the hips)."""
    import mujoco

    spec = _new_spec(desc, "3-D, four legs", timestep, noslip_iterations)
    d, w, h = desc.half_hip_separation, desc.hip_width, desc.body_height
    mass, inertia = desc.torso_mass, list(torso_inertia_3d(desc))
    if abduction:  # four more drives at the hips (+-d, +-w/2)
        extra = 4.0 * desc.drive.mass if math.isfinite(desc.drive.mass) else 0.0
        mass += extra
        inertia = [
            inertia[0] + extra * (0.5 * w) ** 2,
            inertia[1] + extra * d * d,
            inertia[2] + extra * (d * d + (0.5 * w) ** 2),
        ]
    torso = spec.worldbody.add_body(
        name="torso", mass=mass, ipos=[0, 0, 0], inertia=inertia, explicitinertial=True
    )
    torso.add_freejoint(name="root")
    torso.add_geom(
        name="body",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[d, 0.5 * w, 0.5 * h],
        rgba=[0.3, 0.45, 0.7, 1],
        contype=0,
        conaffinity=0,
        mass=0,
    )
    for name, sx, sy in LEGS_3D:
        _add_leg(spec, torso, name, (sx * d, sy * 0.5 * w, 0), desc, 1, timestep, abduction)
        _add_toe_pin(spec, name, desc, timestep, (("_x", PIN_IMPEDANCE), ("_y", PIN_IMPEDANCE_Y)))
    if abduction:
        for name, _, _ in LEGS_3D:
            _add_drive(spec, f"abd_{name}", desc.drive, 1)
    return spec


def mjcf_spec(
    desc: RobotDescription,
    *,
    model: str = "planar",
    timestep: float = TIMESTEP,
    noslip_iterations: int = NOSLIP_ITERATIONS,
    abduction: bool = False,
):
    """The robot's MjSpec, ``model`` "planar" (robot.xml) or "3d" (robot3d.xml); the ground's
    solref from the feet's compiled ``body_invweight0`` (ground.py), so the spec is compiled
    once before the contact is set. The ground under a toe is the virtual leg's (r_g, tau_g*)
    shared by its legs."""
    if model not in MODELS:
        raise ParameterError(f"model = {model!r} is invalid: it must be one of {MODELS}")
    if model == "planar":
        spec = _planar(desc, timestep, noslip_iterations)
    else:
        spec = _three_d(desc, timestep, noslip_iterations, abduction)
    probe = spec.compile()
    legs = 2.0 if model == "planar" else 1.0
    k_g, b_g = desc.virtual_ground
    for pair in spec.pairs:
        foot = probe.body("foot_" + pair.name.split("_", 1)[1]).id
        invweight = float(probe.body_invweight0[foot, 0])
        solref, solimp = contact_parameters(
            k_g * legs / 2.0, b_g * legs / 2.0, invweight, timestep=timestep
        )
        pair.solref, pair.solimp = list(solref), list(solimp)
    return spec


STEP = "step"  # the basin's raised ground: a plane geom the toes of one side stand on


def add_step(spec, height: float, side: float = 1.0) -> None:
    """The ground under one side of a 3-D robot's spec ``height`` m higher (``side`` +1: the
    left legs, y > 0; -1: the right): a second ground plane at that height, the side's toes'
    contact pairs (ground_LEG: their solref, solimp, friction kept) on it instead of the floor.
    A run started in flight meets it at its first touchdown: a step under one side."""
    import mujoco

    spec.worldbody.add_geom(
        name=STEP,
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[0, 0, 1],
        pos=[0.0, 0.0, height],
        contype=0,
        conaffinity=0,
        rgba=[0.55, 0.55, 0.6, 0.5],
    )
    for p in spec.pairs:
        if p.name.startswith("ground_") and spec.body("thigh_" + p.name[7:]).pos[1] * side > 0:
            if p.geomname1 == "ground":  # (the compiler orders a pair plane first)
                p.geomname1 = STEP
            else:
                p.geomname2 = STEP


def mjcf_string(desc: RobotDescription, **options) -> str:
    """The MJCF text of :func:`mjcf_spec`."""
    spec = mjcf_spec(desc, **options)
    spec.compile()
    return spec.to_xml()


def write_mjcf(desc: RobotDescription, path, **options) -> Path:
    """Write the MJCF model of ``desc`` to ``path`` (folders made as needed); the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(mjcf_string(desc, **options))
    return path


FILES = {"planar": "robot.xml", "3d": "robot3d.xml"}


def write_design_mjcf(
    folder,
    *,
    model: str = "planar",
    timestep: float = TIMESTEP,
    hip_width: float | None = None,
    **leg,
) -> Path:
    """DIR/robot.xml (DIR/robot3d.xml for ``model`` "3d") from DIR/design.json's robot (leg
    ratios and a hip width over l0 given here replace its own)."""
    folder = Path(folder)
    desc = description_of(read_design(folder), hip_width=hip_width, **leg)
    return write_mjcf(desc, folder / FILES[model], model=model, timestep=timestep)


__all__ = [
    "add_step",
    "mjcf_spec",
    "mjcf_string",
    "read_design",
    "torso_inertia_3d",
    "write_design_mjcf",
    "write_mjcf",
]
