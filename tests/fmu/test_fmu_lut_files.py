"""One LUT file format, two readers: the FMU's (fmu_src/RISController/lut.c, through the
``lut_file`` parameter) and the Python reference's (controller/lut.py, ``read_lut``) give every
shared vector of tests/vectors/lut_files the manifest's verdict, the same message naming the
same line when they refuse it, and the same voltages bit for bit when they accept it; the
quantised (1- to 4-bit) tables of `ris-cosim lut` run through the FMU unchanged."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from ris_predictive_control.controller.beamformer import phases
from ris_predictive_control.controller.lut import LUT_MAX_FILE_SIZE, PhaseLUT, read_lut
from ris_predictive_control.cosim.run import simulate
from ris_predictive_control.cosim.scenarios import load_scenario

VERSIONS = (2, 3)
LUT_FILES = Path(__file__).resolve().parents[1] / "vectors" / "lut_files"
_spec = importlib.util.spec_from_file_location("lut_files", LUT_FILES / "generate.py")
lut_files = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(lut_files)
CASES = lut_files.read_manifest()
PREFIX = "Cannot load the LUT: "
# fixes that, predicted, light the 30 x 30 cells at phases in every bin of the vectors' tables
FIXES = ([10.0, 50.0, -30.0], [14.0, 46.0, -28.0], [25.0, 20.0, 5.0])


def python_reader(path):
    """The voltages, or the message of the ValueError."""
    try:
        return read_lut(path)
    except ValueError as exc:
        return str(exc)


def fmu_reader(controller, version, path):
    """The Controller initialised with the LUT file, or the message it was refused with."""
    c = controller(version, initialize=False, lut_file=str(path))
    try:
        c.initialize()
    except FMICallException:
        loads = [e for e in c.errors() if e.startswith(PREFIX)]
        assert len(loads) == 1, c.errors()
        return loads[0][len(PREFIX):].removesuffix(".")
    return c


def same_bits(a, b):
    """Equal bit for bit (-0.0 is not 0.0)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and bool(np.all(a.view(np.uint64) == b.view(np.uint64)))


def assert_same_voltages(c, voltages, check, every_bin=True):
    """V of the FMU is the Python table's voltage at the reference phase of every cell, bit for
    bit, and (``every_bin``, for the small tables) the cells together reach every bin of the
    table; returns the voltages V took."""
    lut = PhaseLUT(voltages)
    geometry = check.reference_geometry()
    reached, used = set(), set()
    for k, y in enumerate(FIXES):
        c.set_fix(y, 0.1 * k)
        out = c.outputs()
        phi = phases(geometry, (100.0, -100.0, 0.0), out["r_hat"][None, :])[0]
        assert same_bits(out["V"], lut.voltage(phi)), f"fix {k}"
        reached |= set(lut.index(phi).tolist())
        used |= set(out["V"].tolist())
        c.step(0.1 * k, 0.1)
    if every_bin:
        missed = set(range(lut.bins)) - reached
        assert not missed, f"bins never reached: {missed}"
    return used


@pytest.mark.parametrize("case", CASES, ids=lambda case: case.path.name)
@pytest.mark.parametrize("version", VERSIONS)
def test_both_lut_readers_follow_the_vectors(version, case, controller, check):
    """The manifest's verdict from both; the same voltages, or the same message (Python's UTF-8
    decoder, in read_text, names the whole file: there only the verdict and the FMU's line)."""
    python = python_reader(case.path)
    fmu = fmu_reader(controller, version, case.path)
    if case.verdict == "accept":
        assert not isinstance(python, str), python
        assert not isinstance(fmu, str), fmu
        assert same_bits(python, np.asarray(case.expected, dtype=float))
        assert_same_voltages(fmu, python, check)
        return
    assert isinstance(python, str) and isinstance(fmu, str), (python, fmu)
    named = f"{case.path}, line {case.expected}: " if case.expected else f"{case.path}: "
    assert fmu.startswith(named), fmu
    if "not UTF-8 text" in python:            # read_text's decoder: the whole file
        assert "not UTF-8 text" in fmu, fmu
    else:
        assert fmu == python


@pytest.fixture(scope="module")
def largest(tmp_path_factory):
    path = tmp_path_factory.mktemp("lut") / "largest.csv"
    lut_files.write_largest(path, LUT_MAX_FILE_SIZE)
    assert path.stat().st_size == LUT_MAX_FILE_SIZE
    return path


@pytest.mark.parametrize("version", VERSIONS)
def test_both_lut_readers_take_the_largest_file_and_refuse_one_byte_more(version, largest,
                                                                         controller, check):
    c = fmu_reader(controller, version, largest)
    assert not isinstance(c, str), c
    assert_same_voltages(c, read_lut(largest), check)
    bigger = largest.with_name(f"bigger-{version}.csv")
    bigger.write_bytes(largest.read_bytes() + b"\n")
    expected = f"{bigger}: larger than {LUT_MAX_FILE_SIZE} bytes (the LUT format's limit)"
    assert python_reader(bigger) == expected
    assert fmu_reader(controller, version, bigger) == expected
    bigger.unlink()


@pytest.mark.parametrize("bits", [1, 2, 3])
@pytest.mark.parametrize("version", VERSIONS)
def test_a_quantised_lut_file_drives_the_fmu_with_its_states_only(version, bits, tmp_path,
                                                                  controller, check):
    """`ris-cosim lut --bits B`'s file through ``lut_file``: every V the FMU sets is one of the
    2^B states, the Python table's voltage bit for bit."""
    path = tmp_path / f"lut-{bits}bit.csv"
    PhaseLUT.quantised(bits).save(path)
    table = PhaseLUT.load(path)
    assert len(table.states) == 2**bits
    c = fmu_reader(controller, version, path)
    assert not isinstance(c, str), c
    used = assert_same_voltages(c, table.voltages, check, every_bin=False)
    assert used == set(table.states.tolist())        # every state set, and nothing else


def test_the_fmu_engine_runs_a_quantised_lut_as_the_reference(tmp_path):
    """The fmu engine gives a custom table to its FMUs as ``lut_file``: the same losses as the
    reference engine (1e-9 dB), and not those of the shipped table."""
    path = tmp_path / "lut-2bit.csv"
    PhaseLUT.quantised(2).save(path)
    table = PhaseLUT.load(path)
    scenario = load_scenario("ue1", profile="as-printed", reflection="varactor", duration=0.3)
    modes = ["ideal", "naive", "opa"]
    fmu = simulate(scenario, modes, "fmu", lut=table)
    reference = simulate(scenario, modes, "reference", lut=table)
    shipped = simulate(scenario, modes, "reference")
    for m in ("naive", "opa"):
        for window, loss in fmu.losses_db[m].items():
            assert loss == pytest.approx(reference.losses_db[m][window], abs=1e-9), (m, window)
    assert any(abs(fmu.losses_db[m][w] - shipped.losses_db[m][w]) > 1e-3
               for m in ("naive", "opa") for w in fmu.losses_db[m])
