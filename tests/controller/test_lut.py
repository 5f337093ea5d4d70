"""Phase-to-voltage LUT (docs/physics.md section 3) and its file format."""

import numpy as np
import pytest

from ris_predictive_control.physics import cell
from ris_predictive_control.controller.lut import DEFAULT_LUT_FILE, PhaseLUT, bin_centres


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
