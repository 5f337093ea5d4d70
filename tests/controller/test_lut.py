"""Phase-to-voltage LUT (docs/physics.md section 3) and its file format."""

import importlib.util
import re
from pathlib import Path

import numpy as np
import pytest

from ris_predictive_control.physics import cell, datafiles
from ris_predictive_control.controller.lut import (DEFAULT_LUT_FILE, LUT_MAX_FILE_SIZE, PhaseLUT,
                                                   bin_centres, read_lut)

REPO = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location(
    "lut_files", REPO / "tests" / "vectors" / "lut_files" / "generate.py")
lut_files = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(lut_files)
LUT_CASES = lut_files.read_manifest()


@pytest.fixture(scope="module")
def lut():
    return PhaseLUT.default()


def test_shipped_table_is_the_cell_model(lut):
    np.testing.assert_array_equal(lut.voltages, PhaseLUT.from_cell_model().voltages)


def test_reachable_phases_are_met(lut):
    g = cell.reflection_coefficient(lut.voltages)
    err = np.angle(np.exp(1j * (np.angle(g) - lut.centres)))
    reachable = (lut.centres > np.radians(-85.0)) & (lut.centres < np.radians(179.5))
    assert np.max(np.abs(err[reachable])) < np.radians(0.1)


def test_unreachable_phases_go_to_the_nearer_end(lut):
    phi = np.radians([-170.0, -100.0, -90.0])
    np.testing.assert_array_equal(lut.voltage(phi), [12.0, 0.0, 0.0])


def test_index_is_uniform_and_clamped(lut):
    L = lut.bins
    edges = lut.bin_edges
    assert lut.index(-np.pi) == 0
    assert lut.index(np.pi) == L - 1          # clamped
    mid = 0.5 * (edges[:-1] + edges[1:])
    np.testing.assert_array_equal(lut.index(mid), np.arange(L))
    np.testing.assert_allclose(mid, bin_centres(L), atol=1e-14)


def test_save_load_round_trip(tmp_path, lut):
    path = tmp_path / "lut.csv"
    lut.save(path)
    np.testing.assert_array_equal(PhaseLUT.load(path).voltages, lut.voltages)


def test_curve_file_builds_the_same_table(tmp_path):
    v = np.linspace(0, 12, 601)
    g = cell.reflection_coefficient(v)
    path = tmp_path / "curve.csv"
    path.write_text("voltage_V,gamma_re,gamma_im\n" + "".join(
        f"{a:.17g},{b.real:.17g},{b.imag:.17g}\n" for a, b in zip(v, g)))
    np.testing.assert_array_equal(PhaseLUT.load_curve(path, bins=256).voltages,
                                  PhaseLUT.from_curve(v, g, bins=256).voltages)


@pytest.mark.parametrize("text, message", [
    ("voltage,phase\n0,1\n1,2\n", "header"),
    ("phase_rad,voltage_V\n0,1\n", "at least 2"),
    ("phase_rad,voltage_V\n-1.5707963267948966,1\nx,2\n", "line 3"),
    ("phase_rad,voltage_V\n-1.5707963267948966,nan\n1.5707963267948966,2\n", "line 2"),
    ("phase_rad,voltage_V\n-1.5,1\n1.5707963267948966,2\n", "uniform grid"),
])
def test_malformed_files_are_rejected(tmp_path, text, message):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ValueError, match=message):
        PhaseLUT.load(path)


def test_missing_file_is_a_clear_error(tmp_path):
    with pytest.raises(ValueError, match="cannot read"):
        PhaseLUT.load(tmp_path / "nope.csv")


def test_default_file_exists():
    assert DEFAULT_LUT_FILE.exists()


def test_more_bins_than_the_fmu_indexes_are_rejected(monkeypatch):
    from ris_predictive_control.physics import constants
    monkeypatch.setattr(constants, "LUT_MAX_BINS", 8)
    PhaseLUT(np.ones(8))
    with pytest.raises(ValueError, match="9 bins, more than 8"):
        PhaseLUT(np.ones(9))


# the shared LUT-format vectors (tests/vectors/lut_files; the FMU: tests/fmu/test_fmu_lut_files.py)

def same_doubles(a, b):
    """Equal bit for bit (-0.0 is not 0.0)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and bool(np.all(a.view(np.uint64) == b.view(np.uint64)))


@pytest.mark.parametrize("case", LUT_CASES, ids=lambda case: case.path.name)
def test_python_reader_follows_the_lut_vectors(case):
    """Every vector gets the manifest's verdict: the voltages exactly, or a ValueError naming the
    file and the line (Python's UTF-8 decoder, in read_text, names the file only)."""
    if case.verdict == "accept":
        assert same_doubles(read_lut(case.path), case.expected)
        return
    with pytest.raises(ValueError) as error:
        read_lut(case.path)
    message = str(error.value)
    assert str(case.path) in message
    if "not UTF-8 text" in message:
        return
    named = re.search(r", line (\d+): ", message)
    assert (int(named.group(1)) if named else 0) == case.expected, message


def test_lut_vectors_are_what_their_generator_writes():
    """No editor or line-end conversion has touched the stored files."""
    for name, data, *_ in lut_files.CASES:
        assert (lut_files.HERE / name).read_bytes() == data, name
    assert (lut_files.HERE / "MANIFEST.txt").read_text() == lut_files.manifest()
    assert {p.name for p in lut_files.HERE.glob("*.csv")} == {c[0] for c in lut_files.CASES}


def test_read_text_takes_a_lut_of_the_largest_size():
    """read_text (which reads the file for Python) must not refuse a LUT the format allows;
    lut.h's limits equal controller/lut.py's (tests/test_constants.py)."""
    assert LUT_MAX_FILE_SIZE <= datafiles.MAX_FILE_BYTES


def test_the_file_size_limit(tmp_path):
    """A file of LUT_MAX_FILE_SIZE bytes is read; one byte more is refused before reading."""
    path = tmp_path / "largest.csv"
    voltages = lut_files.write_largest(path, LUT_MAX_FILE_SIZE)
    assert path.stat().st_size == LUT_MAX_FILE_SIZE
    assert same_doubles(read_lut(path), voltages)
    with open(path, "ab") as f:
        f.write(b"\n")
    with pytest.raises(ValueError, match=f"larger than {LUT_MAX_FILE_SIZE} bytes"):
        read_lut(path)


def _model_phases():
    """The cell model's unwrapped phase at the LUT's voltage samples, and its largest step."""
    v = np.linspace(0, 12, 12001)
    phase = np.unwrap(np.angle(cell.reflection_coefficient(v)))
    return v, phase, np.max(np.abs(np.diff(phase)))


@pytest.mark.parametrize("bits", [1, 2, 3, 4])
def test_quantised_table_has_2_to_the_bits_states_equally_spaced(bits):
    q = PhaseLUT.quantised(bits)
    assert q.bins == 4096 and len(q.states) == 2**bits
    v, phase, sample_step = _model_phases()
    n = 2**bits
    span = phase.max() - phase.min()
    step = min(2 * np.pi / n, span / (n - 1))
    got = np.interp(q.states, v, phase)     # the states are samples: their unwrapped phases
    # each state is within half a sample step of its target: spacing within one sample step
    assert np.max(np.abs(np.diff(got) - step)) <= sample_step
    assert abs(0.5 * (got[0] + got[-1]) - 0.5 * (phase.min() + phase.max())) <= sample_step
    if bits == 1:                  # the 265 deg span holds two states pi apart ...
        assert abs(got[1] - got[0] - np.pi) <= sample_step
    else:                          # ... but not four pi/2 apart: both span ends are states
        assert q.states[0] == 0.0 and q.states[-1] == 12.0


@pytest.mark.parametrize("bits", [1, 2, 3, 4])
def test_quantised_table_maps_every_bin_to_the_nearest_state(bits):
    q = PhaseLUT.quantised(bits)
    states = q.states
    state_phase = np.angle(cell.reflection_coefficient(states))
    dist = np.abs(np.angle(np.exp(1j * (q.centres[:, None] - state_phase[None, :]))))
    chosen = np.searchsorted(states, q.voltages)
    np.testing.assert_array_equal(dist[np.arange(q.bins), chosen], dist.min(axis=1))
    assert set(np.unique(chosen)) == set(range(len(states)))     # every state is used


def test_quantised_one_bit_states():
    """The 1-bit pair straddles the span's centre (47.2 deg) at +-90 deg."""
    got = np.degrees(np.angle(cell.reflection_coefficient(PhaseLUT.quantised(1).states)))
    np.testing.assert_allclose(got, [-42.76, 137.24], atol=0.05)


def test_quantised_continuous_is_the_cell_model_table():
    np.testing.assert_array_equal(PhaseLUT.quantised(None).voltages,
                                  PhaseLUT.from_cell_model().voltages)


def test_quantised_table_round_trips_through_its_file(tmp_path):
    path = tmp_path / "lut-3bit.csv"
    q = PhaseLUT.quantised(3)
    q.save(path)
    assert len(path.read_text().splitlines()) == 3 + 4096
    np.testing.assert_array_equal(PhaseLUT.load(path).voltages, q.voltages)


@pytest.mark.parametrize("bits", [0, 5, -1, 2.0, "2", True])
def test_quantised_refuses_bad_bits(bits):
    with pytest.raises(ValueError, match="bits must be an integer in 1..4"):
        PhaseLUT.quantised(bits)
