"""The paper's values that the library and the command line take as defaults, in one place.

Plain numbers (no imports), so that every stage can read them: the gravity, the losses and
gait targets of the design, the body density of Fig. 13 and the paper's worked example
(Table 4: its shape and its drive, with the motor mass of docs/errata.md#E9).
"""

from __future__ import annotations

from types import MappingProxyType

GRAVITY = 9.81  # m/s^2, the value that reproduces Table 4 (docs/conventions.md)
BODY_DENSITY = 224.2  # kg/m^3, the robot equivalent density of Section 9 / Fig. 13
TARGET_MASS = 10.0  # kg, the robot of Table 4

# losses of the design's gait (dimensionless): viscous and Coulomb leg friction b*, f_c*,
# ground relative stiffness r_g and time constant tau_g* = b_g*/r_g (eq. 37)
LEG_DAMPING = 0.1
COULOMB = 0.0
GROUND_STIFFNESS = 100.0
GROUND_TIME_CONSTANT = 0.01
LOSSES = MappingProxyType(
    dict(
        leg_damping=LEG_DAMPING,
        coulomb=COULOMB,
        ground_stiffness=GROUND_STIFFNESS,
        ground_time_constant=GROUND_TIME_CONSTANT,
    )
)

# apex targets of the design's gait (dimensionless): height / l0, Froude number, pitch rate
# (the design's bound; 0 is a pronk)
APEX_HEIGHT = 1.2
FROUDE = 1.5
PITCH_RATE = 1.0

# Table 4: the shape of the paper's example and its drive (motor mass per docs/errata.md#E9)
TABLE4_SHAPE = MappingProxyType(dict(r=25.0, p=0.7431, j=1.0))
TABLE4_MOTOR_MASS = 0.190  # kg
TABLE4_MOTOR_SIZE = 0.03408  # m, the motor's characteristic length s_m
TABLE4_REDUCTION = 43.0  # gearhead reduction g_p
TABLE4_DRIVE = (TABLE4_MOTOR_MASS, TABLE4_MOTOR_SIZE, TABLE4_REDUCTION)

# the leg of the machine, per PHYSICAL leg (quadbound.robot.description gives the sources: public
# models of electric quadrupeds put 5-10 % of the robot in each distal leg, 0.15-0.21 m_leg l^2
# about the hip; this is the light end): mass of the robot's, inertia about the hip of
# m_leg l0^2, centre of mass from the hip of l0, the unsprung foot of the leg's mass, its
# radius of l0
LEG_MASS = 0.03
LEG_INERTIA = 0.2
LEG_COM = 0.35
FOOT_MASS = 0.1
FOOT_RADIUS = 0.005
# the design's leg: LEG_MASS per leg (its MuJoCo check runs the machine model's orbit with it)
DESIGN_LEG_MASS = LEG_MASS

# the 3-D robot (robot3d.xml, robot.urdf): the lateral distance between a left and a right leg
# over l0, from public models with one hip pitch motor per leg: Unitree A1 2 x 0.132 m over legs
# of 0.4 m (0.66; mujoco_menagerie unitree_a1/a1.xml: hips at y 0.047 m, thighs 0.08505 m out,
# thigh and calf 0.2 m each), Go2 2 x 0.142 m over 0.426 m (0.67; unitree_go2/go2.xml: 0.0465 +
# 0.0955 m, 0.213 m each); the body's height over l0 (A1's trunk box 0.114 m: 0.29)
HIP_WIDTH = 0.66
BODY_HEIGHT = 0.25

# the design's search (quadbound.design.design and `quadbound design`): the shape grid as
# (first, last, count) of r and p (p from 0.1: with the specific resistance the optimum is inside
# the grid, the toe check and the swing torque close it from below; the paper's figures span
# 0.25-1), j where it is not varied, the weights (w_e, w_p) of eq. (56), the scaling factors
# (Table 3), each pair's own ratings as the limits, the cost measure of the P.I., and how many
# of the best designs are run in MuJoCo
GRID_R = (10.0, 30.0, 21)
GRID_P = (0.1, 1.0, 19)
GRID_J = 1.0
WEIGHTS = (0.5, 0.5)
FACTORS = "paper"
LIMITS = "catalogue"
COST = "specific_resistance"
CANDIDATES = 5

# the limits a buildable robot keeps (quadbound.design.MachineChecks): the least toe gap and hip
# height over l0, the largest |hip angle| in degrees, the margin on the drive's torque ratings,
# and the torque measured over the stride (peak and RMS; "mean": the paper's mean torque)
TOE_CLEARANCE = 0.05
BODY_CLEARANCE = 0.2
HIP_RANGE = 60.0
SAFETY_FACTOR = 1.25
TORQUE = "stride"

# the swing leg's profile between liftoff and touchdown (quadbound.energetics) and the strides
# the MuJoCo check runs (quadbound verify, the design's screening)
SWING = "minimum_jerk"
VERIFY_STRIDES = 30
MUJOCO_TIMESTEP = 1e-4  # s, robot.xml's (the agreement tests of the machine model use smaller)
