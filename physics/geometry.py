"""RIS geometry: an M x N uniform planar array with period D = lambda / 2 (docs/physics.md,
section 1), the distances and two-hop path lengths through its cells, and phase wrapping."""

from dataclasses import dataclass, field

import numpy as np

from . import constants as k
from .checks import check_count, check_positive, check_vector


def _unit(name, vector):
    v = check_vector(name, vector)
    if abs(np.linalg.norm(v) - 1.0) > k.ORTHONORMAL_TOLERANCE:
        raise ValueError(f"{name} must be a unit vector, got norm {np.linalg.norm(v):.6g}")
    return v


@dataclass(frozen=True)
class RISGeometry:
    """Positions of the RIS cells and the wave quantities they depend on.

    Parameters
    ----------
    M, N : int
        Number of rows (index m, along ``axis_m``) and columns (index n, along ``axis_n``).
    frequency : float
        Carrier frequency f, Hz.
    normal, axis_m, axis_n : sequence of 3 floats
        Orthonormal RIS frame: broadside direction and the two in-plane axes.

    Attributes
    ----------
    wavelength : float
        lambda = c0 / f, m.
    k0 : float
        Wave number 2 pi / lambda, rad/m.
    period : float
        Cell period D = lambda / 2, m.
    cells : ndarray, shape (M * N, 3)
        Cell centres c_mn in m, flat index ``m * N + n`` (0-based), centred at the origin.
    """

    M: int = k.RIS_M
    N: int = k.RIS_N
    frequency: float = k.FREQUENCY
    normal: tuple = k.RIS_NORMAL
    axis_m: tuple = k.RIS_AXIS_M
    axis_n: tuple = k.RIS_AXIS_N
    wavelength: float = field(init=False)
    k0: float = field(init=False)
    period: float = field(init=False)
    cells: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        set_ = object.__setattr__
        for name in ("M", "N"):
            set_(self, name, check_count(name, getattr(self, name), k.MAX_CELLS_PER_AXIS))
        if self.M * self.N > k.MAX_CELLS:
            raise ValueError(f"M * N must be <= {k.MAX_CELLS}, got {self.M} x {self.N}")
        check_positive("frequency", self.frequency, "Hz", maximum=k.MAX_FREQUENCY)
        normal = _unit("normal", self.normal)
        axis_m = _unit("axis_m", self.axis_m)
        axis_n = _unit("axis_n", self.axis_n)
        for a, b, names in ((normal, axis_m, "normal, axis_m"), (normal, axis_n, "normal, axis_n"),
                            (axis_m, axis_n, "axis_m, axis_n")):
            if abs(float(a @ b)) > k.ORTHONORMAL_TOLERANCE:
                raise ValueError(f"RIS frame vectors {names} must be orthogonal")
        wavelength = k.C0 / self.frequency
        period = wavelength / 2
        s_m = (np.arange(self.M) - (self.M - 1) / 2.0) * period
        s_n = (np.arange(self.N) - (self.N - 1) / 2.0) * period
        sm, sn = np.meshgrid(s_m, s_n, indexing="ij")
        cells = sm.reshape(-1, 1) * axis_m + sn.reshape(-1, 1) * axis_n
        set_(self, "normal", tuple(normal))
        set_(self, "axis_m", tuple(axis_m))
        set_(self, "axis_n", tuple(axis_n))
        set_(self, "wavelength", wavelength)
        set_(self, "k0", k.TWO_PI / wavelength)
        set_(self, "period", period)
        set_(self, "cells", cells)

    @property
    def size(self):
        """Number of cells M * N."""
        return self.M * self.N


def distances(cells, points):
    """Distances from every cell to one or many points.

    Parameters
    ----------
    cells : ndarray, shape (C, 3)
        Cell centres, m.
    points : array_like, shape (3,) or (K, 3)
        Points, m.

    Returns
    -------
    ndarray, shape (C,) or (K, C)
        |point - c|, m, evaluated as sqrt((dx*dx + dy*dy) + dz*dz) (the C FMU's order).
    """
    p = np.asarray(points, dtype=float)
    dx, dy, dz = (p[..., i, None] - cells[:, i] for i in range(3))
    s = dx * dx
    s += dy * dy
    s += dz * dz
    return np.sqrt(s, out=s)


def path_lengths(geometry, r_tx, r_rx, tx_distances=None):
    """Two-hop path length |r^t_mn| + |r^r_mn| through every cell.

    Parameters
    ----------
    geometry : RISGeometry
    r_tx : array_like, shape (3,)
        BS position, m.
    r_rx : array_like, shape (3,) or (K, 3)
        UE position(s), m.
    tx_distances : ndarray, shape (M*N,), optional
        Precomputed |r^t_mn| (it does not change while the BS and RIS are fixed).

    Returns
    -------
    ndarray, shape (M*N,) or (K, M*N)
        Path lengths, m.
    """
    d_t = distances(geometry.cells, r_tx) if tx_distances is None else tx_distances
    return d_t + distances(geometry.cells, r_rx)


def wrap_phase(x):
    """Wrap phases to [-pi, pi): mod(x + pi, 2 pi) - pi, rad (same shape as ``x``)."""
    return np.mod(x + k.PI, k.TWO_PI) - k.PI


def coherent_phases(geometry, r_tx, r_rx, tx_distances=None):
    """The reflection phase of every cell that makes the paths through the cells add in phase
    at ``r_rx``: mod(k0 (|r^t_mn| + |r^r_mn|) + pi, 2 pi) - pi, rad, in [-pi, pi), flat cell
    index m*N + n; arguments and shapes as :func:`path_lengths`."""
    return wrap_phase(geometry.k0 * path_lengths(geometry, r_tx, r_rx, tx_distances))
