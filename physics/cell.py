"""RIS cell model Gamma(V): SMV1705 varactor + patch array + grounded slab (docs/physics.md,
section 2).

The paper's parallel R_s || L_s || C topology shorts the cell; the varactor's real topology, a
series R_s - L_s - C(V) branch with the package capacitance C_p in parallel, is used instead.
"""

from dataclasses import dataclass

import numpy as np

from . import constants as k


@dataclass(frozen=True)
class CellParameters:
    """Physical parameters of one RIS cell (paper Table I); SI units."""

    frequency: float = k.FREQUENCY
    eps_r: complex = k.EPS_R
    gap: float = k.GAP
    substrate: float = k.SUBSTRATE
    cj0: float = k.CJ0
    vj: float = k.VJ
    grading: float = k.GRADING
    r_s: float = k.R_S
    l_s: float = k.L_S
    c_p: float = k.C_P

    @property
    def period(self):
        """Cell period D = lambda / 2, m."""
        return k.C0 / self.frequency / 2


def junction_capacitance(voltage, params=CellParameters()):
    """Varactor junction capacitance C(V) = CJ0 (1 + V / VJ)^(-G), eq. (jun_cap).

    Parameters
    ----------
    voltage : array_like
        Reverse DC voltage, V (>= 0).

    Returns
    -------
    ndarray
        Capacitance, F, same shape as ``voltage``.
    """
    v = np.asarray(voltage, dtype=float)
    return params.cj0 * (1.0 + v / params.vj) ** (-params.grading)


def patch_impedance(params=CellParameters()):
    """Impedance of the patch array at normal incidence, Ohm (complex scalar).

    Z_patch = 1 / (j w (C_patch - C_corr)) with the ground-proximity correction C_corr < 0.
    """
    w = k.TWO_PI * params.frequency
    D = params.period
    eps_eff = (params.eps_r + 1) / 2
    c_patch = (2 * D * k.EPS0 * eps_eff / k.PI) * np.log(1 / np.sin(k.PI * params.gap / (2 * D)))
    c_corr = (2 * k.EPS0 * D / k.PI) * np.log(1 - np.exp(-4 * k.PI * params.substrate / D))
    return 1 / (1j * w * (c_patch - c_corr))


def slab_impedance(params=CellParameters()):
    """Input impedance of the grounded dielectric slab, Ohm (complex scalar)."""
    w = k.TWO_PI * params.frequency
    n = np.sqrt(params.eps_r)
    k0 = w / k.C0
    return 1j * (k.ETA0 / n) * np.tan(k0 * n * params.substrate)


def varactor_impedance(voltage, params=CellParameters()):
    """Varactor impedance R_s + j w L_s + 1 / (j w C(V)), with C_p in parallel, Ohm."""
    w = k.TWO_PI * params.frequency
    z = params.r_s + 1j * w * params.l_s + 1 / (1j * w * junction_capacitance(voltage, params))
    return 1 / (1 / z + 1j * w * params.c_p)


def reflection_coefficient(voltage, params=CellParameters()):
    """Cell reflection coefficient Gamma(V), eq. (ref_coef).

    Parameters
    ----------
    voltage : array_like
        Reverse DC voltage(s), V.

    Returns
    -------
    ndarray of complex
        Gamma, same shape as ``voltage``.
    """
    y_cell = 1 / varactor_impedance(voltage, params) + 1 / patch_impedance(params) \
        + 1 / slab_impedance(params)
    z_cell = 1 / y_cell
    return (z_cell - k.ETA0) / (z_cell + k.ETA0)
