"""Physical constants, the paper's default parameters (Tables I and II) and the limits both
languages apply, in SI units.

This is the one place in Python where these numbers live; everything else imports them. The C
FMU keeps its own copy in ``fmu_src/RISController/constants.h`` (and ``phase.h``), and a test
(``tests/test_constants.py``) checks that every value there equals its twin here.
"""

import numpy as np

PI = np.pi
TWO_PI = 2.0 * np.pi

# CODATA 2022 (scipy.constants' values; written out, so that importing the model does not cost
# scipy's import, and the C copy cannot drift from an older scipy's)
C0 = 299792458.0                     # speed of light in vacuum, m/s (exact)
EPS0 = 8.8541878188e-12              # vacuum permittivity, F/m
MU0 = 1.25663706127e-06              # vacuum permeability, H/m
ETA0 = float(np.sqrt(MU0 / EPS0))    # free-space impedance, Ohm

# System (paper Table II; docs/physics.md section 1)
FREQUENCY = 3.5e9                    # carrier frequency f, Hz
RIS_M = 30                           # RIS rows
RIS_N = 30                           # RIS columns
R_TX = (100.0, -100.0, 0.0)          # BS position, m
RIS_NORMAL = (1.0, 0.0, 0.0)         # RIS broadside direction
RIS_AXIS_M = (0.0, 1.0, 0.0)         # in-plane direction of the row index m
RIS_AXIS_N = (0.0, 0.0, 1.0)         # in-plane direction of the column index n
P_TX = 50.0                          # BS transmit power Pt, W
BS_PATTERN_Q = 100.0                 # BS pattern exponent q
T_CONTROL = 1e-3                     # control (and simulation) period T, s
T_M = 0.1                            # localizer period, s
T_D = 0.02                           # control delay t_d (and the default estimate t_hat_d), s
G_R_DIPOLE = 0.71199                 # half-wave dipole gain constant (Appendix A)

# Cell (paper Table I; docs/physics.md section 2)
EPS_R = 4.4 - 0.088j                 # substrate relative permittivity
GAP = 1e-3                           # gap between patches g, m
SUBSTRATE = 1.57e-3                  # substrate thickness d, m
CJ0 = 31e-12                         # SMV1705 zero-bias junction capacitance, F
VJ = 3.0                             # junction potential, V
GRADING = 2.0                        # grading coefficient G
R_S = 0.32                           # series resistance, Ohm
L_S = 1.7e-9                         # series inductance, H
C_P = 0.0                            # package capacitance, F
V_MIN = 0.0                          # reverse voltage range, V
V_MAX = 12.0

# Observer, predictor and fix screening (docs/physics.md section 5, docs/reliability.md)
DEFAULT_MODE = "opa"                 # the FMU's default prediction mode
REGULAR_TOLERANCE = 1e-9             # |h - T_M| <= tol * T_M counts as a regular fix interval
HORIZON = 1.0                        # s: longest look-ahead (the FMU's default `horizon`)
OUTLIER_GATE = 1e4                   # m: a fix this far from its prediction is rejected
FUTURE_TOLERANCE = 1e-6              # * T_M: how far a fix may be stamped after the current time
MIN_FIX_INTERVAL = 1e-6              # * T_M: a fix closer than this to the newest is rejected
ORTHONORMAL_TOLERANCE = 1e-9         # RIS frame: unit length and orthogonality

# TDMA serving of several UEs (controller/schedule.py, docs/fmu.md)
SLOT = 0.01                          # s: the round-robin schedule's slot length (`slot`)
SLOT_TOLERANCE = 1e-9                # slots: a time this close below a boundary starts the slot
MAX_UES = 16                         # K: the most UEs one controller serves
# receiver noise of the sum rate log2(1 + P / N): thermal -174 dBm/Hz over 20 MHz, 7 dB noise
# figure (a typical UE receiver; docs/physics.md, TDMA)
NOISE_BANDWIDTH = 20e6               # Hz
NOISE_FIGURE_DB = 7.0                # dB
NOISE_DBM = -174.0 + 10.0 * float(np.log10(NOISE_BANDWIDTH)) + NOISE_FIGURE_DB   # -93.99 dBm

# Kalman reference predictors (controller/kalman.py; the FMU's parameters of the same names)
SIGMA_N = 0.0                        # m: localizer noise std the filters assume (R); 0: the floor
Q_SCALE = 1.0                        # multiplies every process-noise density
A_REF = 6.0                          # m/s^2: CV reference acceleration, q_cv = q_scale a_ref^2 T_M
J_REF = 20.0                         # m/s^3: CA reference jerk, q_ca = q_scale j_ref^2 T_M
V_PRIOR = 10.0                       # m/s: prior std of the velocity at the first fix
A_PRIOR = 3.0                        # m/s^2: prior std of the acceleration at the first fix
R_FLOOR = 1e-3                       # m: floor of the measurement-noise std
IMM_STAY = 0.95                      # IMM: probability of staying in a model per fix
CV_LADDER = (0.2, 0.6, 2.0, 6.0, 20.0)       # adaptive: CV filters' a_ref, m/s^2
CA_LADDER = (2.0, 6.0, 20.0, 60.0, 200.0)    # adaptive: CA filters' j_ref, m/s^3
FORGET = 0.9                         # adaptive: forgetting factor of the log-likelihoods per fix
ANCHOR = 0.8                         # adaptive: prior weight of the two default filters together
ANCHOR_CV = 0.85                     # adaptive: kf-cv's share of ANCHOR
BANK_SIZE = 12                       # adaptive: most filters the bank holds (2 + both ladders)

# LUT (docs/physics.md section 3)
LUT_BINS = 4096                      # uniform phase bins over [-pi, pi)
LUT_MAX_BINS = 2**24                 # larger tables are rejected (the FMU indexes bins as int32)
LUT_VOLTAGE_SAMPLES = 12001          # Gamma(V) samples over [V_MIN, V_MAX] used to build it
LUT_GRID_TOLERANCE = 1e-9            # rad: how far a file's bin centre may sit from the grid
LUT_MAX_STATE_BITS = 4               # quantised tables: 2^1..2^4 voltage states

# Limits of what the controller accepts (the FMU rejects anything beyond them)
MAX_CELLS_PER_AXIS = 4096            # M and N
MAX_CELLS = 4194304                  # M * N
MAX_COORDINATE = 1e6                 # m: larger |y_i|, |r_tx_i| or |r_hat_i| are refused
MAX_FREQUENCY = 1e15                 # Hz
MOD_LIMIT = 2.0**24                  # rad: the exact vectorised mod 2 pi holds below this
