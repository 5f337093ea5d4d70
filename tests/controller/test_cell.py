"""Cell model check values of docs/physics.md section 2."""

import numpy as np
import pytest

from ris_predictive_control.physics import cell
from ris_predictive_control.physics.cell import CellParameters

V = np.linspace(0.0, 12.0, 12001)


def test_period_is_half_wavelength():
    assert CellParameters().period == pytest.approx(42.83e-3, abs=0.01e-3)


def test_patch_and_slab_impedances():
    z_patch, z_slab = cell.patch_impedance(), cell.slab_impedance()
    assert z_patch.real == pytest.approx(0.28, abs=0.005)
    assert z_patch.imag == pytest.approx(-19.0, abs=0.05)
    assert z_slab.real == pytest.approx(0.018, abs=0.0005)
    assert z_slab.imag == pytest.approx(44.3, abs=0.05)


def test_reflection_minimum_and_span():
    g = cell.reflection_coefficient(V)
    i = np.argmin(np.abs(g))
    assert abs(g[i]) == pytest.approx(0.425, abs=0.001)
    assert V[i] == pytest.approx(2.08, abs=0.005)
    assert cell.junction_capacitance(V[i]) == pytest.approx(10.8e-12, abs=0.05e-12)
    phase = np.degrees(np.unwrap(np.angle(g)))
    assert phase[0] == pytest.approx(-85.3, abs=0.05)
    assert phase[-1] == pytest.approx(179.8, abs=0.05)
    assert phase.max() - phase.min() == pytest.approx(265.0, abs=0.2)
    assert abs(cell.reflection_coefficient(6.0)) == pytest.approx(0.949, abs=0.001)


def test_parallel_package_capacitance_changes_gamma():
    base = cell.reflection_coefficient(6.0)
    with_cp = cell.reflection_coefficient(6.0, CellParameters(c_p=0.1e-12))
    assert abs(with_cp - base) > 1e-4
