"""BS-RIS-UE backscatter power (Appendix A; docs/physics.md section 7) and the two reflection
models.

Per cell: G_t = cos^q(theta_tx) / int_0^{pi/2} cos^q, G_r = 0.71199 cos^2((pi/2) cos theta_rx) /
sin^2 theta_rx (dipole along z), sigma = (4 pi D^4 / lambda^2) cos^2(theta_t) sinc^2((k0 D / 2)
(sin theta_r - sin theta_t)). With g_mn = Gamma_mn exp(-j k0 (|r^t_mn| + |r^r_mn|)):

* ``coherent``: P = Pt lambda^2 / (4 pi)^3 |sum sqrt(G_t G_r sigma) g / (|r^t| |r^r|)|^2
* ``paper``:    P = Pt lambda^2 / (4 pi)^2 |sum G_t G_r sigma g^2 / (|r^t|^2 |r^r|^2)|
  (equal to the printed eq. (Pr), since |Gamma|^2 exp(2j angle Gamma) = Gamma^2).

Reflection models: ``ideal`` (|Gamma| = 1 at the exact desired phase of the position the setting
was computed for) and ``varactor`` (Gamma(V) of the cell model for the applied voltages).
"""

import math

import numpy as np

from ..physics import constants as k
from ..physics.cell import CellParameters, reflection_coefficient
from ..physics.checks import check_choice
from ..physics.geometry import RISGeometry, coherent_phases, distances
from .blocks import Block

POWER_MODELS = ("coherent", "paper")
REFLECTION_MODELS = ("ideal", "varactor")


def _sin_from_cos(c):
    return np.sqrt(np.maximum(0.0, 1.0 - c * c))


def cosine_power_integral(q):
    """int_0^{pi/2} cos^q x dx = 0.5 B((q + 1) / 2, 1 / 2), the BS pattern's normalisation, as
    the C twin (fmu_src/RISChannel/cell.c) computes it: with a = (q + 1) / 2,
    sqrt(pi) Gamma(a) / (2 Gamma(a + 1/2)), the log of the ratio from Stirling's series for
    a >= 20, where its large parts cancel analytically (math, not scipy.special: that import
    would cost every run 0.1 s)."""
    a = (q + 1.0) / 2.0
    if a < 20.0:
        ratio = math.gamma(a) / math.gamma(a + 0.5)
    else:
        b = a + 0.5
        series = sum(c * (a ** -(2 * j + 1) - b ** -(2 * j + 1))
                     for j, c in reversed(list(enumerate(_STIRLING))))
        ratio = math.exp((0.5 - a * math.log1p(0.5 / a)) - 0.5 * math.log(a) + series)
    return 0.5 * math.sqrt(math.pi) * ratio


# the coefficients of Stirling's series of ln Gamma, B_2k / (2k (2k - 1)), k = 1..7
_STIRLING = (1 / 12, -1 / 360, 1 / 1260, -1 / 1680, 1 / 1188, -691 / 360360, 1 / 156)


class Channel:
    """Fixed BS-RIS geometry and the per-cell terms of the power formulas.

    Parameters
    ----------
    geometry : RISGeometry
    r_tx : array_like (3,)
        BS position, m.
    p_tx : float
        Transmit power Pt, W.
    q : float
        BS pattern exponent.
    """

    def __init__(self, geometry=RISGeometry(), r_tx=k.R_TX, p_tx=k.P_TX, q=k.BS_PATTERN_Q):
        self.geometry = geometry
        self.r_tx = np.asarray(r_tx, dtype=float)
        self.p_tx = float(p_tx)
        self.normal = np.asarray(geometry.normal)
        cells = geometry.cells
        self.tx_distances = distances(cells, self.r_tx)
        r_t = self.r_tx - cells
        cos_tx = (r_t @ self.r_tx) / (self.tx_distances * np.linalg.norm(self.r_tx))
        g_t = np.clip(cos_tx, 0.0, 1.0) ** q / cosine_power_integral(q)
        cos_t = np.abs(r_t @ self.normal) / self.tx_distances
        self._g_t_cos2 = g_t * cos_t * cos_t
        self._sin_t = _sin_from_cos(cos_t)
        self._last = None

    def terms(self, p):
        """Per-cell terms for true UE positions ``p`` (K, 3) m.

        Returns
        -------
        dict
            ``amp`` sqrt(G_t G_r sigma) / (|r^t| |r^r|) and ``weight`` G_t G_r sigma /
            (|r^t|^2 |r^r|^2), both (K, M*N); ``path`` k0 (|r^t| + |r^r|) (K, M*N), rad.
        """
        g = self.geometry
        p = np.asarray(p, dtype=float).reshape(-1, 3)
        r_r = p[:, None, :] - g.cells
        d_r = distances(g.cells, p)
        cos_rx = r_r[..., 2] / d_r
        sin2_rx = 1.0 - cos_rx * cos_rx
        with np.errstate(divide="ignore", invalid="ignore"):
            g_r = np.where(sin2_rx > 0, k.G_R_DIPOLE * np.cos(k.PI / 2 * cos_rx) ** 2 / sin2_rx, 0.0)
        sin_r = _sin_from_cos(np.abs(r_r @ self.normal) / d_r)
        x = (g.k0 * g.period / 2) * (sin_r - self._sin_t)
        sigma_over_cos2 = (4 * k.PI * g.period ** 4 / g.wavelength ** 2) * np.sinc(x / k.PI) ** 2
        gain = self._g_t_cos2 * g_r * sigma_over_cos2            # G_t G_r sigma
        path_len = self.tx_distances * d_r
        path = g.k0 * (self.tx_distances + d_r)
        return {"amp": np.sqrt(gain) / path_len, "weight": gain / (path_len * path_len),
                "path": path}

    def terms_at(self, p):
        """:meth:`terms` of one position (3,), cached so blocks sharing a channel reuse them."""
        p = np.asarray(p, dtype=float)
        if self._last is None or not np.array_equal(self._last[0], p):
            self._last = (p.copy(), self.terms(p))
        return self._last[1]

    def power(self, terms, g, model):
        """Received power, W, shape (K,), for g = Gamma exp(-j path) of shape (K, M*N)."""
        if model == "coherent":
            return self.power_of_sum(np.sum(terms["amp"] * g, axis=1), model)
        return self.power_of_sum(np.sum(terms["weight"] * g * g, axis=1), model)

    def power_of_sum(self, s, model):
        """Received power, W, from the cell sum s (complex, any shape): sum amp g (coherent) or
        sum weight g^2 (paper)."""
        lam2 = self.geometry.wavelength ** 2
        if model == "coherent":
            return self.p_tx * lam2 / (4 * k.PI) ** 3 * np.abs(s) ** 2
        return self.p_tx * lam2 / (4 * k.PI) ** 2 * np.abs(s)


def reflected(terms, phi=None, gamma=None):
    """g = Gamma exp(-j path): ideal (from the phases ``phi``) or from the coefficients ``gamma``."""
    if gamma is None:
        return np.exp(1j * (phi - terms["path"]))
    if "phasor" not in terms:        # exp(-j path), shared by every scheme of a run
        terms["phasor"] = np.exp(-1j * terms["path"])
    return gamma * terms["phasor"]


def dbm(power_w):
    """Power in dBm from W (array_like)."""
    return 10.0 * np.log10(power_w) + 30.0


class Backscatter(Block):
    """Received power at the true UE for the RIS setting in effect.

    Inputs: ``p`` (3,) m the true UE position, ``r_hat`` (3,) m the position the setting was
    computed for, ``V`` (M*N,) V the applied voltages. Output: ``P`` dBm.
    """

    def __init__(self, channel, power="coherent", reflection="ideal", cell=CellParameters(),
                 name="backscatter"):
        super().__init__(name)
        self.channel = channel
        self.power_model = self.parameter("power", check_choice("power model", power, POWER_MODELS),
                                          "", "power model")
        self.reflection = self.parameter("reflection", check_choice(
            "reflection model", reflection, REFLECTION_MODELS), "", "reflection model")
        self.cell = cell
        size = channel.geometry.size
        self.input("p", "m", (3,), "true UE position")
        self.input("r_hat", "m", (3,), "position the setting was computed for")
        self.input("V", "V", (size,), "varactor voltages")
        self.output("P", "dBm", (), "received power")

    def step(self, k_, t):
        ch = self.channel
        terms = ch.terms_at(self.u("p"))
        if self.reflection == "ideal":
            phi = coherent_phases(ch.geometry, ch.r_tx, self.u("r_hat"), ch.tx_distances)
            g = reflected(terms, phi=phi)
        else:
            g = reflected(terms, gamma=reflection_coefficient(self.u("V"), self.cell))
        self.set_output("P", dbm(ch.power(terms, g, self.power_model))[0])
