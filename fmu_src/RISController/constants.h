#ifndef CONSTANTS_H
#define CONSTANTS_H

/* Physical constants, default parameters and limits: the one place they live on the C side.
   Their Python twins are in physics/constants.py; tests/test_constants.py checks every value
   here against its twin. */

#define C0 299792458.0                 /* speed of light in vacuum, m/s */
#define PI 3.141592653589793           /* the double numpy's np.pi is */
#define TWO_PI 6.283185307179586       /* the double 2 * np.pi is */

#define REGULAR_TOLERANCE 1e-9         /* |h - T_M| <= tol * T_M: a regular fix interval */
#define ORTHONORMAL_TOLERANCE 1e-9     /* RIS frame: unit length and orthogonality */
#define LUT_GRID_TOLERANCE 1e-9        /* rad: LUT bin centres off the uniform grid */
#define FUTURE_TOLERANCE 1e-6          /* a fix may be stamped this * T_M after the FMU's time */
#define MIN_FIX_INTERVAL 1e-6          /* * T_M: a fix closer to the newest one is rejected */

#define DEFAULT_MODE 3                 /* opa */
#define DEFAULT_T_D_HAT 0.02           /* s */
#define DEFAULT_T_M 0.1                /* s */
#define DEFAULT_M 30
#define DEFAULT_N 30
#define DEFAULT_FREQUENCY 3.5e9        /* Hz */
#define DEFAULT_HORIZON 1.0            /* s: the largest look-ahead the predictor extrapolates */
#define DEFAULT_OUTLIER_GATE 1e4       /* m: a fix this far from its prediction is rejected */
#define DEFAULT_R_TX {100.0, -100.0, 0.0}
#define DEFAULT_RIS_NORMAL {1.0, 0.0, 0.0}
#define DEFAULT_RIS_AXIS_M {0.0, 1.0, 0.0}
#define DEFAULT_RIS_AXIS_N {0.0, 0.0, 1.0}
#define LUT_FILE_NAME "lut.csv"        /* in the FMU's resources folder */

/* the Kalman modes' tuning (controller/kalman.py's KalmanOptions) */
#define DEFAULT_SIGMA_N 0.0            /* m: localizer noise the filters assume; 0: the floor */
#define DEFAULT_Q_SCALE 1.0            /* multiplies every process-noise density */
#define DEFAULT_A_REF 6.0              /* m/s^2: CV density q_scale a_ref^2 T_M */
#define DEFAULT_J_REF 20.0             /* m/s^3: CA density q_scale j_ref^2 T_M */
#define DEFAULT_V_PRIOR 10.0           /* m/s: prior std of the velocity at the first fix */
#define DEFAULT_A_PRIOR 3.0            /* m/s^2: prior std of the acceleration */
#define DEFAULT_R_FLOOR 1e-3           /* m: floor of the measurement-noise std */
#define DEFAULT_IMM_STAY 0.95          /* IMM: probability of keeping the model per fix */
#define DEFAULT_CV_LADDER {0.2, 0.6, 2.0, 6.0, 20.0}     /* adaptive: CV a_ref, m/s^2 */
#define DEFAULT_CA_LADDER {2.0, 6.0, 20.0, 60.0, 200.0}  /* adaptive: CA j_ref, m/s^3 */
#define DEFAULT_FORGET 0.9             /* adaptive: forgetting of the log-likelihoods per fix */
#define DEFAULT_ANCHOR 0.8             /* adaptive: prior weight of kf-cv and kf-ca together */
#define DEFAULT_ANCHOR_CV 0.85         /* adaptive: kf-cv's share of it */
#define BANK_SIZE 12                   /* adaptive: most filters (2 + both ladders) */

/* the RIS cell (physics/cell.py's CellParameters) and the plant (plant/backscatter.py); the
   plant FMU RISChannel evaluates them */
#define EPS0 8.8541878188e-12          /* vacuum permittivity, F/m (CODATA, as scipy) */
#define ETA0 376.7303134118051         /* sqrt(MU0 / EPS0), the double Python computes, Ohm */
#define EPS_R_RE 4.4                   /* substrate relative permittivity, real part */
#define EPS_R_IM -0.088                /* and imaginary part */
#define GAP 1e-3                       /* gap between patches, m */
#define SUBSTRATE 1.57e-3              /* substrate thickness, m */
#define CJ0 31e-12                     /* SMV1705 zero-bias junction capacitance, F */
#define VJ 3.0                         /* junction potential, V */
#define GRADING 2.0                    /* grading coefficient */
#define R_S 0.32                       /* series resistance, Ohm */
#define L_S 1.7e-9                     /* series inductance, H */
#define C_P 0.0                        /* package capacitance, F */
#define V_MIN 0.0                      /* V: the varactor's reverse voltage range */
#define V_MAX 12.0
#define G_R_DIPOLE 0.71199             /* half-wave dipole gain constant */
#define DEFAULT_P_TX 50.0              /* W */
#define DEFAULT_BS_PATTERN_Q 100.0     /* BS pattern exponent q */
#define DEFAULT_T_D 0.02               /* s: the plant's control delay */
#define MIN_CELL_DISTANCE 1e-6         /* m: a UE or BS closer to a cell centre is refused */
#define DELAY_TOLERANCE 1e-9           /* s: times this close count as one instant */
#define FALLBACK_DBM -300.0            /* dBm: the plant's powers before any valid input */

#define DEFAULT_SLOT 0.01              /* s: the round-robin TDMA schedule's slot length */
#define SLOT_TOLERANCE 1e-9            /* slots: a time this close below a boundary starts it */
#define MAX_UES 16                     /* K: the most UEs one controller serves */

#define MAX_CELLS_PER_AXIS 4096
#define MAX_CELLS 4194304              /* M * N */
#define MAX_COORDINATE 1e6             /* m: larger |y_i| or |r_tx_i| are rejected */
#define MAX_FREQUENCY 1e15             /* Hz */
#define LUT_MAX_BINS 16777216          /* 2^24: larger LUT files are rejected */
#define MOD_LIMIT 16777216.0           /* rad: the exact vectorised mod 2 pi holds below 2^24 */

#endif /* CONSTANTS_H */
