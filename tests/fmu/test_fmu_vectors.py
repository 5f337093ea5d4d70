"""The shared test vectors (tests/vectors/*.csv, written by the Python controller): both FMUs
reproduce every step - for naive / OPS / OPA bit for bit (r_hat, r_hat_std, T_A, valid, the
Warning status of the evaluating call and the voltages V, their CRC-32), for the Kalman modes
r_hat and r_hat_std to 1e-9 and the rest exactly (V: tests/fmu/test_fmu_kalman.py) - on normal,
irregular and bad-input fix sequences. The FMUs ship the same files as their reference output
(``extra/``); that copy is checked too."""

import importlib.util
import zipfile
from pathlib import Path

import pytest

from ris_predictive_control.controller.observer import MODE_NUMBERS

VECTORS = Path(__file__).parents[1] / "vectors"
_spec = importlib.util.spec_from_file_location("vectors", VECTORS / "generate.py")
vectors = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(vectors)
COL = {name: i for i, name in enumerate(vectors.COLUMNS)}
FILES = vectors.case_files()
EXTRA = "extra/io.github.ris-predictive-control/vectors/"


def fmu_outputs(controller, version, params, rows):
    """Drive a controller FMU with a vector's inputs -> rows of the same columns."""
    c = controller(version, mode=params["mode"], T_M=params["T_M"], t_d_hat=params["t_d_hat"],
                   horizon=params["horizon"], outlier_gate=params["outlier_gate"],
                   sigma_n=params["sigma_n"])
    out = c.drive(rows[:, 1:4], rows[:, 4], rows[:, 0])
    got = rows.copy()
    got[:, 5:8], got[:, 8] = out["r_hat"], out["T_A"]
    got[:, 9], got[:, 10] = out["valid"], out["status"] == 1
    got[:, 11] = [vectors.v_checksum(V) for V in out["V"]]
    got[:, 12:15] = out["r_hat_std"]
    return got


def assert_rows_equal(got, expected, mode, where):
    outputs = slice(COL["r_hat1"], None)
    bad = vectors.differing_rows(got, expected, mode)
    if bad.size:
        k = bad[0]
        raise AssertionError(f"{where}: step {k} (t = {expected[k, 0]!r} s) differs: "
                             f"got {got[k, outputs].tolist()}, expected "
                             f"{expected[k, outputs].tolist()}")


def test_there_are_bad_input_vectors_for_every_mode():
    names = {f.stem for f in FILES}
    assert {"bad-inputs-naive", "bad-inputs-ops", "bad-inputs-opa", "held-prediction",
            "degenerate", "bad-inputs-kf-ca", "bad-inputs-adaptive"} <= names
    assert {vectors.read_case(f)[0]["mode"] for f in FILES} == set(MODE_NUMBERS)
    for f in FILES:
        if f.stem.startswith("bad-inputs"):
            _, rows = vectors.read_case(f)
            assert rows[:, COL["warning"]].sum() >= 8 and not rows[:, COL["valid"]].all()


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("path", FILES, ids=lambda p: p.stem)
def test_fmu_reproduces_the_vectors(path, version, controller):
    params, rows = vectors.read_case(path)
    assert_rows_equal(fmu_outputs(controller, version, params, rows), rows, params["mode"],
                      f"FMI {version}, {path.name}")


@pytest.mark.parametrize("version", [2, 3])
def test_fmu_ships_the_vectors_as_its_reference_output(version, extracted):
    fmu = extracted(version)
    with zipfile.ZipFile(fmu.path) as z:
        shipped = {Path(n).name: z.read(n) for n in z.namelist() if n.startswith(EXTRA)}
    assert set(shipped) >= {f.name for f in FILES} | {"README.txt"}
    for f in FILES:
        assert shipped[f.name] == f.read_bytes(), f.name
