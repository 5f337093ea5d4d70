"""Batch engine: the reference closed loop, fast enough for studies of thousands of runs.

Same model and results as the reference engine (losses equal to 1e-9 dB, tested), organised
for throughput:

* the true-UE channel term a_kc = sqrt(G_t G_r sigma) exp(-j k0 path) / (|r^t| |r^r|) (or the
  paper model's weight times exp(-2 j k0 path)) is computed once per trajectory and shared by
  every scheme and realisation;
* ``ideal`` is evaluated once per trajectory;
* every scheme's settings go through a compiled C kernel (``fmu_src/kernels/batch.c``,
  multi-versioned for AVX2 / AVX-512) that computes the phases in the reference's order and
  sums the field over the cells; a setting held from the previous step (``naive`` between
  fixes) costs only the sum;
* realisations run on a thread pool (the kernel releases the GIL).
"""

import contextvars
import ctypes
import hashlib
import threading
from collections import OrderedDict
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from ...physics.checks import check_count
from ...physics.constants import MOD_LIMIT
from ...plant.backscatter import dbm
from ...plant.delay import delay_steps, delayed_index
from ..realization import Realization, check_path, draw, realization_seeds
from .reference import CACHE_CELLS, CHUNK_CELLS, Plant, predicted_positions

KERNEL_FILE = Path(__file__).parents[1] / "native" / "libris_batch.so"
_BLOCK = 8          # realizations whose settings share one pass over the channel terms
_P = ctypes.POINTER(ctypes.c_double)


def _kernel():
    try:
        lib = ctypes.CDLL(str(KERNEL_FILE))
    except OSError as exc:
        raise FileNotFoundError(f"batch kernel {KERNEL_FILE} not found or not loadable ({exc}); "
                                "build it with `pip install .`") from None
    f = lib.risBatchFieldSums
    f.restype = None
    f.argtypes = [ctypes.c_long, ctypes.c_long, ctypes.c_long, _P, _P, _P, _P, ctypes.c_double,
                  _P, _P, _P, ctypes.c_int, ctypes.c_long, _P, _P, _P, _P, _P]
    return f


def _ptr(a):
    return None if a is None else a.ctypes.data_as(_P)


class _Trajectory:
    """Per-trajectory quantities: a_kc (split in real and imaginary parts, shared read-only
    through :func:`_channel_terms`) and the ideal sums."""

    def __init__(self, plant, p, keep=False):
        self.a_re, self.a_im = _channel_terms(plant, p, keep)
        self.ideal = plant.sums(self, p[None])[0]


_TERMS_CACHE = OrderedDict()    # key -> (a_re, a_im): the last _TERMS_KEEP trajectories
_TERMS_KEEP = 2
_TERMS_LOCK = threading.Lock()


def _channel_terms(plant, p, keep):
    """a_kc of the true positions p (K, 3). With ``keep`` (a deterministic path) they are kept
    for the next call, so a study that sweeps sigma_n, t_d or the schemes over one path computes
    them once (read-only arrays; they depend on p, the RIS, r_tx, q and the power model; at most
    _TERMS_KEEP paths of up to CACHE_CELLS values each are kept)."""
    cfg = plant.cfg
    p = np.ascontiguousarray(p, dtype=float)
    K, C = len(p), plant.geometry.size
    keep = keep and K * C <= CACHE_CELLS
    if keep:
        key = (hashlib.blake2b(p.tobytes(), digest_size=16).digest(), p.shape, cfg.M, cfg.N,
               cfg.frequency, tuple(np.asarray(cfg.r_tx, float)), cfg.q, cfg.power)
        with _TERMS_LOCK:
            if key in _TERMS_CACHE:
                _TERMS_CACHE.move_to_end(key)
                return _TERMS_CACHE[key]
    ch = plant.channel
    a_re, a_im = np.empty((K, C)), np.empty((K, C))
    step = max(1, CHUNK_CELLS // C)
    for k0 in range(0, K, step):
        s = slice(k0, k0 + step)
        terms = ch.terms(p[s])
        if cfg.power == "coherent":
            a = terms["amp"] * np.exp(-1j * terms["path"])
        else:
            a = terms["weight"] * np.exp(-2j * terms["path"])
        a_re[s], a_im[s] = a.real, a.imag
    if not keep:
        return a_re, a_im
    a_re.flags.writeable = a_im.flags.writeable = False
    with _TERMS_LOCK:
        _TERMS_CACHE[key] = (a_re, a_im)
        while len(_TERMS_CACHE) > _TERMS_KEEP:
            _TERMS_CACHE.popitem(last=False)
    return a_re, a_im


class _KernelPlant(Plant):
    """The reference engine's plant of one run configuration, plus the kernel's arrays."""

    def __init__(self, cfg, lut):
        super().__init__(cfg, lut)
        cells = self.geometry.cells
        self.cx, self.cy, self.cz = (np.ascontiguousarray(cells[:, i]) for i in range(3))
        self.dt = np.ascontiguousarray(self.channel.tx_distances)
        gamma = self.gamma_of_bin
        self.g_re = None if gamma is None else np.ascontiguousarray(gamma.real)
        self.g_im = None if gamma is None else np.ascontiguousarray(gamma.imag)
        self.squared = cfg.power == "paper"
        self.extent = float(np.linalg.norm(cells, axis=1).max())
        self.kernel = _kernel()

    def sums(self, traj, r):
        """sum_c a_kc g_kc for settings computed for r (S, K, 3) -> complex (S, K) (kernel)."""
        r = np.ascontiguousarray(r, dtype=float)
        reach = self.geometry.k0 * (self.dt.max() + np.abs(r).max() * np.sqrt(3) + self.extent)
        if not reach < MOD_LIMIT:
            raise ValueError(f"predicted positions up to {np.abs(r).max():.3g} m are beyond the "
                             "batch kernel's phase range; use the reference engine")
        S, K, C = r.shape[0], traj.a_re.shape[0], traj.a_re.shape[1]
        out_re, out_im, work = np.empty((S, K)), np.empty((S, K)), np.empty((1 + 2 * S) * C)
        self.kernel(K, C, S, _ptr(self.cx), _ptr(self.cy), _ptr(self.cz), _ptr(self.dt),
                    self.geometry.k0, _ptr(r), _ptr(traj.a_re), _ptr(traj.a_im),
                    int(self.squared), self.lut.bins, _ptr(self.g_re), _ptr(self.g_im), _ptr(work),
                    _ptr(out_re), _ptr(out_im))
        return out_re + 1j * out_im

    def sums_dbm(self, s):
        """Received power, dBm, from kernel / matrix-vector cell sums ``s``."""
        return dbm(self.channel.power_of_sum(s, self.cfg.power))


class BatchEngine:
    """The closed loop organised for throughput (engine ``batch``); used through
    :func:`~ris_predictive_control.cosim.run.simulate`.

    ``workers``: threads over blocks of realizations (the kernel releases the GIL).
    """

    name = "batch"

    def __init__(self, scenario, modes, lut, workers=2):
        self.scenario, self.modes = scenario, modes
        self.workers = check_count("workers", workers)
        self.plant = _KernelPlant(scenario.config, lut)
        self.extra = {"engines": {m: self.name for m in modes if m != "ideal"}}

    def _block(self, rs, seeds, shared, applied):
        """Realizations ``rs``: their predicted series go through the kernel together."""
        cfg, plant, modes = self.scenario.config, self.plant, self.modes
        drawn, series, keys = {}, [], []
        for r in rs:
            t, p, fix_t, fix_y = draw(self.scenario, seeds[r])
            r_hat = {m: predicted_positions(m, fix_y, fix_t, t, cfg) for m in modes[1:]}
            r_hat["ideal"] = p
            drawn[r] = Realization(t, p, fix_t, fix_y, r_hat, {})
        for r in rs:
            real = drawn[r]
            traj = shared if shared is not None else _Trajectory(plant, real.p)
            real.power_dbm["ideal"] = plant.sums_dbm(traj.ideal)
            for m in modes[1:]:
                r_eff = real.r_hat[m][applied]
                if shared is None:
                    real.power_dbm[m] = plant.sums_dbm(plant.sums(traj, r_eff[None])[0])
                else:
                    series.append(r_eff)
                    keys.append((r, m))
        if series:
            for (r, m), s in zip(keys, plant.sums(shared, np.stack(series))):
                drawn[r].power_dbm[m] = plant.sums_dbm(s)
        return [(r, drawn[r]) for r in rs]

    def realizations(self):
        """Yield (r, :class:`Realization`) as blocks of realizations complete."""
        cfg = self.scenario.config
        applied = delayed_index(cfg.n_steps, delay_steps(cfg.t_d, cfg.T))
        shared = None
        if not self.scenario.stochastic:
            t, p = self.scenario.true_positions()
            check_path(self.scenario, t, p)     # before the channel terms are computed from it
            shared = _Trajectory(self.plant, p, keep=True)
        seeds = realization_seeds(cfg)
        blocks = [range(i, min(i + _BLOCK, cfg.realizations))
                  for i in range(0, cfg.realizations, _BLOCK)]
        with ThreadPoolExecutor(max_workers=self.workers) as pool:
            # each block runs in a copy of the caller's context (e.g. kalman.options)
            futures = [pool.submit(contextvars.copy_context().run, self._block, b, seeds, shared,
                                   applied) for b in blocks]
            for future in futures:
                yield from future.result()
