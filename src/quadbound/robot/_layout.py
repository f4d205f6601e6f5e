"""The machine model's flat arrays, laid out: the indices of the parameter row ``p`` (P_*), the
stride's input row (I_*), the ODE state y (Y_*), the machine state at an apex (S_*, its mode
flags M_*), the events (E_*), the aux outputs of an evaluation (A_*), the statuses (ST_*), the
right-hand side's workspace rows (W_*) and the stride's output row (O_*). The compiled model
(_multibody.py, _impact.py, _hybrid.py, _stride.py) and its Python side (dynamics.py, which
documents the model; orbit.py; machine/state.py) read them from here."""

# -- parameters (dimensionless) ---------------------------------------------------------------
P_MT, P_JT, P_D, P_L0 = 0, 1, 2, 3  # torso mass, torso pitch inertia, half hip separation, l0
P_MU, P_CU, P_IU = 4, 5, 6  # upper leg (virtual): mass, COM from the hip, own inertia
P_MF, P_RHO, P_IF = 7, 8, 9  # foot (virtual): mass, radius, own inertia
P_IA = 10  # hip armature (virtual: two rotors)
P_K, P_B = 11, 12  # virtual leg spring 2k, damping b
P_KG, P_BG, P_MADD, P_RIGID = 13, 14, 15, 16  # ground under a virtual toe; MuJoCo's added mass
P_G = 17  # gravity (1)
P_SVI, P_SVA, P_SVM, P_WSW = 18, 19, 20, 21  # servo: leg inertia, armature, first moment, omega_n
P_STALL, P_W0, P_PEAK = 22, 23, 24  # HipLimits (virtual leg), inf when unlimited
P_EXT, P_CMP, P_CLR, P_TF = 25, 26, 27, 28  # run.py: extended, compressed, clearance, filter
P_HIPON = 29  # stance torque on (1) or off (0)
P_FRIC = 30  # toe friction coefficient (inf: the toe sticks; reported, not enforced yet)
P_PLACE = 31  # 1: the template's swing (the leg placed at its touchdown angle, held there)
N_P = 32

# -- stride inputs ----------------------------------------------------------------------------
I_UB, I_UF, I_UT, I_SB, I_SF = 0, 1, 2, 3, 4  # touchdown angles, stance torque, its signs
I_TSWB, I_TSWF, I_THB, I_THF = 5, 6, 7, 8  # Timing: swing times, pitch at touchdown
I_TMAX = 9  # the stride's time budget
N_I = 10

# -- ODE state --------------------------------------------------------------------------------
NQ = 7
Y_SV = 14  # servo progress (2)
Y_AF = 16  # filtered torso acceleration (xdd, zdd, thdd)
Y_W = 19  # integrals: hip work b, f; torque^2 b, f; leg damping loss; ground work b, f;
N_INT = 9  # hip speed^2 b, f
NY = Y_W + N_INT
# the step's error control: the mechanical state, servos, filter and the energy integrals; the
# hip speed's squares (a quadrature read at the end, fed back nowhere) are integrated with the
# same steps but do not choose them
N_CONTROLLED = Y_W + 7

# -- machine state (the map's state at an apex) -----------------------------------------------
# y[:Y_W] (the mechanical state, servos and filter), then the discrete state
S_PHILO = 19  # servo start angle (2)
S_TNOM = 21  # servo nominal touchdown time, from now (2)
S_CARRY = 23  # servo: the liftoff speed x the nominal swing time (2)
S_SWITCH = 25  # servo: when its flight turned ballistic (the other leg's liftoff), from now (2)
S_MODE = 27  # flags (N_MODE): below
M_GROUND, M_LOCK, M_RST, M_LOADED, M_ARMED, M_BALL, M_HAD = 0, 2, 4, 6, 8, 10, 12
M_RISING = 14
M_SLIP = 15  # the toe's slip direction (sign of its horizontal velocity), 0 while it sticks
N_MODE = 17
N_S = S_MODE + N_MODE

# -- events (all fire when their value falls through zero); per leg 8, then global -----------
E_CONTACT, E_OFF, E_LOADED, E_RLIFT, E_ARM, E_UNLOCK, E_LOCK, E_SERVO, E_STICK, E_SLIP = range(10)
N_EL = 10
E_APEX = 2 * N_EL
E_FALL_Y, E_FALL_TH, E_FALL_BODY = E_APEX + 1, E_APEX + 2, E_APEX + 3
N_E = E_APEX + 4

# -- aux outputs of a dynamics evaluation -----------------------------------------------------
A_TAU, A_FN, A_FLIM, A_LAW, A_FT, A_TTD, A_RATE, A_DIST, A_UD = 0, 2, 4, 6, 8, 10, 12, 14, 16
A_VT = 18  # the contact point's horizontal velocity
A_AN = 20  # the foot centre's vertical acceleration
A_SINGULAR = 22  # 1: the evaluation's constraint matrix was singular (its accelerations NaN)
N_AUX = 23

# -- status -----------------------------------------------------------------------------------
ST_OK, ST_FELL, ST_TIMEOUT, ST_STEP, ST_STEPS, ST_INPUT, ST_SINGULAR = 0, 1, 2, 3, 4, 5, 6
ST_RAISED = 7  # the stride's arithmetic raised (a division by zero): a status, not an exception


# -- the evaluation's workspace: one array of rows of NQ (views of it would cost numba two atomic
# reference counts each, per call: a large share of a stride's time when the right-hand side
# sliced it)
W_M, W_L, W_J, W_W, W_X = 0, 7, 14, 20, 27  # mass matrix, its Cholesky factor, rows J, W, X
W_Q = W_W + 6  # the applied forces (W's last row)
W_JXF, W_JZF, W_VPF = 33, 35, 37  # the feet's COM Jacobian rows (2 each), velocity terms
W_BIAS, W_RR, W_RHS, W_JU, W_QD, W_QDD = 39, 40, 41, 42, 44, 45  # W_JU: upper legs' (unwritten)
W_TRIG = 46  # sin, cos of the pitch, then of each leg's absolute angle (_mass_bias's)
W_PIVOT = 47  # the reciprocals of the Cholesky factor's diagonal (_cholesky's)
N_WS = 48


# the stride's output row (dynamics.py names them)
O_STATUS, O_TIME, O_STEPS, O_EVENTS = 0, 1, 2, 3
O_TD, O_LO = 4, 6  # touchdown and (runner) liftoff times per leg
O_LOSS_TD, O_LOSS_LOCK = 8, 9  # impact losses: toe stops, foot on the slide limit
O_PEAK_TAU, O_PEAK_W, O_FRIC = 10, 12, 14  # per leg; O_FRIC the largest |f_t| / f_n
O_INT = 16  # the integrals (N_INT)
O_E0, O_E1 = O_INT + N_INT, O_INT + N_INT + 1  # mechanical energy at the start and the end
# the stride's cost, host-independent: rejected steps; right-hand sides evaluated (the steps'
# stages, the dense output's, the events' searches and restarts)
O_REJECTED, O_EVALUATIONS = O_E1 + 1, O_E1 + 2
N_O = O_E1 + 3
