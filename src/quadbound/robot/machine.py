"""The machine's modelling constants, one home for robot.xml (machine/mjcf.py, ground.py), the
MuJoCo runner (machine/run.py) and the compiled model (robot/dynamics.py), which must agree."""

IMPEDANCE = 0.1  # d: the constant impedance of the ground contacts (machine/ground.py)
LEAST_INERTIA = 1e-9  # of m_leg l0^2: a part's own inertia at least (MuJoCo's bodies need one)
SWING_BANDWIDTH = 25.0  # omega_n of the swing servo's PD x the stride time (feedforward does most)
ACCELERATION_FILTER = 3e-3  # s, the swing feedforward's low-pass on the body's acceleration
CLEARANCE_ANGLE = 0.02  # rad: a swinging leg's contact is back within this of its angle
EXTENDED, COMPRESSED = -2e-3, -1e-2  # of l0: liftoff is back above EXTENDED after COMPRESSED
