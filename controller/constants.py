"""Physical constants and the paper's default parameters (Tables I and II), in SI units.

This is the one place in Python where these numbers live; everything else imports them.
"""

import numpy as np
from scipy import constants as _si

PI = np.pi
TWO_PI = 2.0 * np.pi

C0 = float(_si.c)                    # speed of light in vacuum, 299792458 m/s
EPS0 = float(_si.epsilon_0)          # vacuum permittivity, F/m
MU0 = float(_si.mu_0)                # vacuum permeability, H/m
ETA0 = float(np.sqrt(MU0 / EPS0))    # free-space impedance, Ohm

# System (paper Table II, PHYSICS.md section 1)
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
T_D = 0.02                           # control delay t_d, s
G_R_DIPOLE = 0.71199                 # half-wave dipole gain constant (Appendix A)

# Cell (paper Table I, PHYSICS.md section 2)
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

# Observer and predictor
REGULAR_TOLERANCE = 1e-9             # |h - T_M| <= tol * T_M counts as a regular fix interval
HORIZON = 1.0                        # s: longest look-ahead (the FMU's default `horizon`)

# LUT
LUT_BINS = 4096                      # uniform phase bins over [-pi, pi)
LUT_MAX_BINS = 2**24                 # larger tables are rejected (the FMU indexes bins as int32)
LUT_VOLTAGE_SAMPLES = 12001          # Gamma(V) samples over [V_MIN, V_MAX] used to build it
