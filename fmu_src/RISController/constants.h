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

#define MAX_CELLS_PER_AXIS 4096
#define MAX_CELLS 4194304              /* M * N */
#define MAX_COORDINATE 1e6             /* m: larger |y_i| or |r_tx_i| are rejected */
#define MAX_FREQUENCY 1e15             /* Hz */
#define LUT_MAX_BINS 16777216          /* 2^24: larger LUT files are rejected */
#define MOD_LIMIT 16777216.0           /* rad: the exact vectorised mod 2 pi holds below 2^24 */

#endif /* CONSTANTS_H */
