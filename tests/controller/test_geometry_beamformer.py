"""RIS geometry (docs/physics.md section 1) and the beamforming phase, eq. (ang_ref_opt)."""

import numpy as np
import pytest

from ris_predictive_control.physics import constants as k
from ris_predictive_control.controller.beamformer import phases
from ris_predictive_control.physics.geometry import path_lengths, wrap_phase
from ris_predictive_control.physics.geometry import RISGeometry, distances


def test_cells_centred_on_the_origin_in_the_yz_plane():
    g = RISGeometry(3, 4)
    assert g.cells.shape == (12, 3)
    np.testing.assert_allclose(g.cells.mean(axis=0), 0.0, atol=1e-15)
    assert np.all(g.cells[:, 0] == 0.0)
    # flat index m * N + n: m runs along y, n along z
    np.testing.assert_allclose(g.cells[1 * 4 + 0] - g.cells[0], [0, g.period, 0])
    np.testing.assert_allclose(g.cells[1] - g.cells[0], [0, 0, g.period])
    assert g.period == pytest.approx(k.C0 / k.FREQUENCY / 2)


def test_orientation_is_a_parameter():
    g = RISGeometry(2, 2, normal=(0, 1, 0), axis_m=(1, 0, 0), axis_n=(0, 0, 1))
    assert np.all(g.cells[:, 1] == 0.0)


@pytest.mark.parametrize("kwargs", [dict(M=0), dict(N=-1), dict(M=2.5), dict(frequency=0.0),
                                    dict(normal=(1, 1, 0)), dict(axis_m=(1, 0, 0))])
def test_bad_geometry_is_rejected(kwargs):
    with pytest.raises(ValueError):
        RISGeometry(**kwargs)


def test_phases_follow_the_formula_and_wrap():
    g = RISGeometry(5, 6)
    r_rx = np.array([[10.0, 50.0, -30.0], [3.0, -4.0, 2.0]])
    phi = phases(g, k.R_TX, r_rx)
    assert phi.shape == (2, 30)
    assert np.all((phi >= -np.pi) & (phi < np.pi))
    expected = np.angle(np.exp(1j * (g.k0 * path_lengths(g, k.R_TX, r_rx))))
    np.testing.assert_allclose(np.exp(1j * phi), np.exp(1j * expected), atol=1e-9)
    assert wrap_phase(np.pi) == -np.pi


def test_phases_focus_on_the_target():
    """The setting for r makes every cell's two-hop phase equal at r and not at r + 10 m."""
    g = RISGeometry()
    r = np.array([10.0, 50.0, -30.0])
    phi = phases(g, k.R_TX, r)
    aligned = np.abs(np.mean(np.exp(1j * (phi - g.k0 * path_lengths(g, k.R_TX, r)))))
    missed = np.abs(np.mean(np.exp(1j * (phi - g.k0 * path_lengths(g, k.R_TX, r + [0, 10, 0])))))
    assert aligned == pytest.approx(1.0, abs=1e-9)
    assert missed < 0.9


def test_distances_shapes():
    cells = RISGeometry(2, 2).cells
    assert distances(cells, [1.0, 0, 0]).shape == (4,)
    assert distances(cells, np.ones((7, 3))).shape == (7, 4)
