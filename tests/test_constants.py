"""The C FMU and the Python reference use the same numbers: every constant of
fmu_src/RISController/constants.h (and the fixed FMI 2 sizes of config.h, the LUT format's
limits of lut.h, the ladder length of kalman.h, log(2 pi) of kalman_filter.c, the numerical
constants of phase.h that have a meaning outside it) equals its twin in Python, and a C constant without a twin fails this test until one
is named here."""

import re
from pathlib import Path

import numpy as np
import pytest

from ris_predictive_control.controller import fmu
from ris_predictive_control.controller import lut
from ris_predictive_control.controller.lut import LUT_COLUMNS
from ris_predictive_control.controller.observer import MODE_NUMBERS
from ris_predictive_control.physics import constants as k

SOURCE = Path(__file__).parents[1] / "fmu_src" / "RISController"
DEFINE = re.compile(r"^#define\s+([A-Z_0-9]+)\s+(.+?)\s*(?:/\*.*)?$")

# C name -> its Python value
TWINS = {
    "C0": k.C0, "PI": k.PI, "TWO_PI": k.TWO_PI, "REGULAR_TOLERANCE": k.REGULAR_TOLERANCE,
    "ORTHONORMAL_TOLERANCE": k.ORTHONORMAL_TOLERANCE, "LUT_GRID_TOLERANCE": k.LUT_GRID_TOLERANCE,
    "FUTURE_TOLERANCE": k.FUTURE_TOLERANCE, "MIN_FIX_INTERVAL": k.MIN_FIX_INTERVAL,
    "DEFAULT_MODE": MODE_NUMBERS[k.DEFAULT_MODE], "DEFAULT_T_D_HAT": k.T_D,
    "DEFAULT_T_M": k.T_M, "DEFAULT_M": k.RIS_M, "DEFAULT_N": k.RIS_N,
    "DEFAULT_FREQUENCY": k.FREQUENCY, "DEFAULT_HORIZON": k.HORIZON,
    "DEFAULT_OUTLIER_GATE": k.OUTLIER_GATE, "DEFAULT_R_TX": k.R_TX,
    "DEFAULT_RIS_NORMAL": k.RIS_NORMAL, "DEFAULT_RIS_AXIS_M": k.RIS_AXIS_M,
    "DEFAULT_RIS_AXIS_N": k.RIS_AXIS_N, "MAX_CELLS_PER_AXIS": k.MAX_CELLS_PER_AXIS,
    "MAX_CELLS": k.MAX_CELLS, "MAX_COORDINATE": k.MAX_COORDINATE,
    "MAX_FREQUENCY": k.MAX_FREQUENCY, "LUT_MAX_BINS": k.LUT_MAX_BINS, "MOD_LIMIT": k.MOD_LIMIT,
    "FMI2_M": fmu.FMI2_M, "FMI2_N": fmu.FMI2_N, "LUT_HEADER": ",".join(LUT_COLUMNS),
    "DEFAULT_SIGMA_N": k.SIGMA_N, "DEFAULT_Q_SCALE": k.Q_SCALE, "DEFAULT_A_REF": k.A_REF,
    "DEFAULT_J_REF": k.J_REF, "DEFAULT_V_PRIOR": k.V_PRIOR, "DEFAULT_A_PRIOR": k.A_PRIOR,
    "DEFAULT_R_FLOOR": k.R_FLOOR, "DEFAULT_IMM_STAY": k.IMM_STAY,
    "DEFAULT_CV_LADDER": k.CV_LADDER, "DEFAULT_CA_LADDER": k.CA_LADDER,
    "DEFAULT_FORGET": k.FORGET, "DEFAULT_ANCHOR": k.ANCHOR, "DEFAULT_ANCHOR_CV": k.ANCHOR_CV,
    "BANK_SIZE": k.BANK_SIZE, "LADDER_LENGTH": len(k.CV_LADDER),
    "LOG_TWO_PI": float(np.log(2.0 * np.pi)),
    "LUT_MAX_LINE": lut.LUT_MAX_LINE, "LUT_MAX_FILE_SIZE": lut.LUT_MAX_FILE_SIZE,
    # the cell and the plant (RISChannel)
    "EPS0": k.EPS0, "ETA0": k.ETA0, "EPS_R_RE": k.EPS_R.real, "EPS_R_IM": k.EPS_R.imag,
    "GAP": k.GAP, "SUBSTRATE": k.SUBSTRATE, "CJ0": k.CJ0, "VJ": k.VJ, "GRADING": k.GRADING,
    "R_S": k.R_S, "L_S": k.L_S, "C_P": k.C_P, "V_MIN": k.V_MIN, "V_MAX": k.V_MAX,
    "G_R_DIPOLE": k.G_R_DIPOLE, "DEFAULT_P_TX": k.P_TX, "DEFAULT_BS_PATTERN_Q": k.BS_PATTERN_Q,
    "DEFAULT_T_D": k.T_D,
    # TDMA (controller/schedule.py)
    "DEFAULT_SLOT": k.SLOT, "SLOT_TOLERANCE": k.SLOT_TOLERANCE, "MAX_UES": k.MAX_UES,
    "FMI2_K": fmu.FMI2_K,
}
C_ONLY = {
    "CONSTANTS_H": "include guard",
    "LUT_FILE_NAME": "the FMU's resource file name",
    "MIN_CELL_DISTANCE": "RISChannel's screen of p and r_tx (the Python blocks do not screen)",
    "DELAY_TOLERANCE": "RISChannel's time-keyed delay line (plant/delay.py counts steps)",
    "FALLBACK_DBM": "RISChannel's outputs before any valid input",
}


def c_value(text):
    """A #define's value as Python: a number, a tuple of numbers, or a string."""
    text = text.strip()
    if text.startswith('"'):
        return text.strip('"')
    if text.startswith("{"):
        return tuple(float(x) for x in text.strip("{}").split(","))
    return float(text)


def defines(path, names=None):
    out = {}
    for line in path.read_text().splitlines():
        m = DEFINE.match(line.strip())
        if m and (names is None or m.group(1) in names):
            out[m.group(1)] = c_value(m.group(2)) if m.group(2).strip() else None
    return out


C_CONSTANTS = {**defines(SOURCE / "constants.h"),
               **defines(SOURCE / "config.h", {"FMI2_M", "FMI2_N", "FMI2_K"}),
               **defines(SOURCE / "lut.h", {"LUT_HEADER", "LUT_MAX_LINE", "LUT_MAX_FILE_SIZE"}),
               **defines(SOURCE / "kalman.h", {"LADDER_LENGTH"}),
               **defines(SOURCE / "kalman_filter.c", {"LOG_TWO_PI"})}


def test_bank_size_holds_the_largest_bank():
    """BANK_SIZE: kf-cv, kf-ca and both ladders when neither holds the default level."""
    assert k.BANK_SIZE == 2 + len(k.CV_LADDER) + len(k.CA_LADDER)
    assert len(k.CV_LADDER) == len(k.CA_LADDER)


def test_every_c_constant_has_a_python_twin():
    missing = set(C_CONSTANTS) - set(TWINS) - set(C_ONLY)
    assert not missing, f"C constants without a Python twin: {sorted(missing)}"
    assert set(TWINS) <= set(C_CONSTANTS), sorted(set(TWINS) - set(C_CONSTANTS))


@pytest.mark.parametrize("name", sorted(TWINS))
def test_c_and_python_agree(name):
    c, py = C_CONSTANTS[name], TWINS[name]
    if isinstance(py, str):
        assert c == py
    else:
        np.testing.assert_array_equal(np.asarray(c, dtype=float), np.asarray(py, dtype=float))


def test_phase_h_uses_the_shared_constants():
    """phase.h once had its own copies of pi, 2 pi and the mod limit."""
    text = (SOURCE / "phase.h").read_text()
    assert '#include "constants.h"' in text
    assert not re.search(r"#define\s+(RIS_)?(TWO_)?PI\s|#define\s+\w*MOD_LIMIT\s", text)


def test_fmi2_size_is_read_by_the_build():
    cmake = (SOURCE.parent / "CMakeLists.txt").read_text()
    assert "FMI2_M ([0-9]+)" in cmake and "RANGE 1 30" not in cmake


def test_the_physical_constants_are_scipys_codata_edition():
    """C0, EPS0 and MU0 are written out (importing scipy.constants costs a run 0.1 s); they are
    the values of scipy.constants where scipy carries the same CODATA edition (2022)."""
    constants = pytest.importorskip("scipy.constants")
    if constants.physical_constants["vacuum mag. permeability"][0] != 1.25663706127e-06:
        pytest.skip("this scipy carries another CODATA edition")
    assert (k.C0, k.EPS0, k.MU0) == (constants.c, constants.epsilon_0, constants.mu_0)
    assert k.ETA0 == float(np.sqrt(constants.mu_0 / constants.epsilon_0))
