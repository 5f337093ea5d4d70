"""The shared test vectors (tests/vectors/*.csv, written by the Python controller): both FMUs
reproduce every step - for naive / OPS / OPA bit for bit (r_hat, r_hat_std, T_A, valid, the
Warning status of the evaluating call and the voltages V, their CRC-32), for the Kalman modes
r_hat and r_hat_std to 1e-9 and the rest exactly (V: tests/fmu/test_fmu_kalman.py) - on normal,
irregular and bad-input fix sequences; the TDMA cases (tdma-*.csv: K UEs, the ue input) also
ue_served exactly, both FMUs and every UE's inputs set at every step. The FMUs ship the same
files as their reference output (``extra/``); that copy is checked too."""

import importlib.util
import zipfile
from pathlib import Path

import numpy as np
import pytest

from ris_predictive_control.controller.observer import MODE_NUMBERS

VECTORS = Path(__file__).parents[1] / "vectors"
_spec = importlib.util.spec_from_file_location("vectors", VECTORS / "generate.py")
vectors = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(vectors)
COL = {name: i for i, name in enumerate(vectors.COLUMNS)}
FILES = vectors.case_files()
TDMA_FILES = vectors.tdma_case_files()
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


def fmu_tdma_outputs(controller, version, params, rows):
    """Drive a controller FMU with a TDMA vector's inputs (ue, every UE's y and y_time) -> rows
    of the same columns."""
    K = params["K"]
    col = {name: i for i, name in enumerate(vectors.columns(K))}
    c = controller(version, mode=params["mode"], T_M=params["T_M"], t_d_hat=params["t_d_hat"],
                   horizon=params["horizon"], outlier_gate=params["outlier_gate"],
                   sigma_n=params["sigma_n"], K=K, slot=params["slot"],
                   switch_ahead=bool(params["switch_ahead"]))
    y, y_time = slice(col["y1_1"], col["y_time_1"]), slice(col["y_time_1"], col["ue_served"])
    h = np.append(np.diff(rows[:, 0]), 1e-3)
    got = rows.copy()
    for j, row in enumerate(rows):
        c.set_fixes(row[y], row[y_time])
        c.set_ue(int(row[col["ue"]]))
        status = c._call("fmi3GetFloat64" if c.fmi3 else "fmi2GetReal", c._out_vr, c._out)
        o = c.outputs()
        got[j, col["ue_served"]] = c.ue_served()
        got[j, col["r_hat1"]:col["r_hat3"] + 1], got[j, col["T_A"]] = o["r_hat"], o["T_A"]
        got[j, col["valid"]], got[j, col["warning"]] = c.valid(), status == 1
        got[j, col["V_crc32"]] = vectors.v_checksum(o["V"])
        got[j, col["r_hat_std1"]:col["r_hat_std3"] + 1] = o["r_hat_std"]
        c.step(row[0], h[j])
    return got


def assert_rows_equal(got, expected, mode, where, K=None):
    outputs = slice(COL["r_hat1"] if K is None else vectors.columns(K).index("ue_served"), None)
    bad = vectors.differing_rows(got, expected, mode, K)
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
@pytest.mark.parametrize("path", TDMA_FILES, ids=lambda p: p.stem)
def test_fmu_reproduces_the_tdma_vectors(path, version, controller):
    params, rows = vectors.read_case(path)
    got = fmu_tdma_outputs(controller, version, params, rows)
    assert_rows_equal(got, rows, params["mode"], f"FMI {version}, {path.name}", params["K"])


def test_there_are_tdma_vectors_of_every_schedule_rule():
    """Predictive and naive switching, the ue input (a bad value among it) and an unfed UE."""
    assert {f.stem for f in TDMA_FILES} >= {"tdma-opa", "tdma-naive-switch", "tdma-ue-input",
                                            "tdma-unfed"}
    cases = {f.stem: vectors.read_case(f) for f in TDMA_FILES}
    assert {p["switch_ahead"] for p, _ in cases.values()} == {0.0, 1.0}
    params, rows = cases["tdma-ue-input"]
    ue = rows[:, 1]
    assert set(ue) >= {0, 1, 2} and (ue > params["K"]).any()


@pytest.mark.parametrize("version", [2, 3])
def test_fmu_ships_the_vectors_as_its_reference_output(version, extracted):
    fmu = extracted(version)
    with zipfile.ZipFile(fmu.path) as z:
        shipped = {Path(n).name: z.read(n) for n in z.namelist() if n.startswith(EXTRA)}
    assert set(shipped) >= {f.name for f in FILES + TDMA_FILES} | {"README.txt"}
    for f in FILES + TDMA_FILES:
        assert shipped[f.name] == f.read_bytes(), f.name
