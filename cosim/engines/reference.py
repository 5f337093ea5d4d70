"""The reference engine: the closed loop vectorised over each run with numpy.

Per realization: the vectorised observer-predictors (or Kalman filters) give r_hat for every
step, the delay line picks the setting in effect at each step, and the channel terms of the
true path (computed once per trajectory, shared by every scheme and, for a deterministic path,
by every realization) give the received powers. The step-by-step twin of this engine is the
block system of :mod:`~ris_predictive_control.cosim.engines.blocks`; tests check they agree.
"""

import numpy as np

from ...controller.beamformer import phases
from ...controller.kalman import KALMAN_MODES
from ...controller.kalman import predict_run as kalman_predict_run
from ...controller.lut import uniform_phase
from ...controller.predictor import predict_run
from ...physics.cell import reflection_coefficient
from ...physics.geometry import RISGeometry
from ...plant.backscatter import Channel, dbm, reflected
from ...plant.delay import delay_steps, delayed_index
from ..realization import Realization, draw_ues, realization_seeds

CHUNK_CELLS = 1 << 21       # steps x cells per chunk of the power computation
CACHE_CELLS = 1 << 23       # keep the true-UE terms of a run up to this many steps x cells


def predicted_positions(mode, fix_y, fix_t, t, cfg):
    """r_hat (K, 3) m of a controller mode over a run, vectorised: the paper's observer-
    predictors or a Kalman reference predictor, with the run's T_M, t_hat_d, sigma_n, horizon."""
    if mode in KALMAN_MODES:
        return kalman_predict_run(mode, fix_y, fix_t, t, cfg.T_M, cfg.t_d_hat, cfg.sigma_n,
                                  horizon=cfg.horizon)["r_hat"]
    return predict_run(mode, fix_y, fix_t, t, cfg.T_M, cfg.t_d_hat, cfg.horizon)["r_hat"]


def bin_reflection(cfg, lut):
    """The reflection coefficient of each of the table's bins, complex (L,), or None where the
    cell takes the desired phase exactly (ideal reflection, continuous phase): under varactor
    reflection Gamma(V) of the bin's voltage; under ideal reflection with ``cfg.bits`` = B, unit
    amplitude at the bin centre's phase quantised to 2^B uniform levels (the bins' edges hold
    the levels' decision boundaries, L being a multiple of 2^B)."""
    if cfg.reflection == "varactor":
        return reflection_coefficient(lut.voltages)
    if isinstance(cfg.bits, int):
        return np.exp(1j * uniform_phase(lut.centres, cfg.bits))
    return None


class Plant:
    """Channel and reflection model of one run configuration (reused over realizations)."""

    def __init__(self, cfg, lut):
        self.cfg = cfg
        self.geometry = RISGeometry(cfg.M, cfg.N, cfg.frequency)
        self.channel = Channel(self.geometry, cfg.r_tx, cfg.p_tx, cfg.q)
        self.lut = lut
        self.gamma_of_bin = bin_reflection(cfg, lut)
        self._terms_key, self._terms = None, None

    def chunks(self, p, key):
        """Yield (slice, terms) over the run, cached for a repeated trajectory ``key``."""
        K, C = len(p), self.geometry.size
        if key is not None and key == self._terms_key:
            yield from self._terms
            return
        step = max(1, CHUNK_CELLS // C)
        cache = [] if key is not None and K * C <= CACHE_CELLS else None
        for k0 in range(0, K, step):
            item = (slice(k0, min(K, k0 + step)), self.channel.terms(p[k0:k0 + step]))
            if cache is not None:
                cache.append(item)
            yield item
        if cache is not None:
            self._terms_key, self._terms = key, cache

    def power_dbm(self, terms, r_applied):
        """Received power (dBm) for the settings computed for ``r_applied`` (K, 3)."""
        ch = self.channel
        phi = phases(self.geometry, ch.r_tx, r_applied, ch.tx_distances)
        if self.gamma_of_bin is None:
            g = reflected(terms, phi=phi)
        else:
            g = reflected(terms, gamma=self.gamma_of_bin[self.lut.index(phi)])
        return dbm(ch.power(terms, g, self.cfg.power))


class ReferenceEngine:
    """The vectorised closed loop (engine ``reference``); used through
    :func:`~ris_predictive_control.cosim.run.simulate`."""

    name = "reference"
    quantises_ideal = True      # its Plant applies ideal reflection's quantised phases (bits)

    def __init__(self, scenario, modes, lut):
        self.scenario, self.modes = scenario, modes
        self.plant = Plant(scenario.config, lut)
        self.extra = {"engines": {m: self.name for m in modes if m != "ideal"}}

    def realizations(self):
        """Yield (r, :class:`Realization`) for every realization, in order."""
        cfg = self.scenario.config
        applied = delayed_index(cfg.n_steps, delay_steps(cfg.t_d, cfg.T))
        key = None if self.scenario.stochastic else "trajectory"
        for r, seeds in enumerate(realization_seeds(cfg)):
            drawn = draw_ues(self.scenario, seeds)
            t, p, (fix_t, fix_y) = drawn.t, drawn.p, drawn.fixes[0]
            r_hat = {m: p if m == "ideal" else drawn.served_positions(
                lambda y, y_time, m=m: predicted_positions(m, y, y_time, t, cfg))
                for m in self.modes}
            r_eff = {m: p if m == "ideal" else r_hat[m][applied] for m in self.modes}
            power = {m: np.empty(cfg.n_steps) for m in self.modes}
            for s, terms in self.plant.chunks(p, key):
                for m in self.modes:
                    power[m][s] = self.plant.power_dbm(terms, r_eff[m][s])
            yield r, Realization(t, p, fix_t, fix_y, r_hat, power)
