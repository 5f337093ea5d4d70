"""Batch engine: the reference closed loop, fast enough for studies of thousands of runs.

Same model and results as the reference engine (losses equal to 1e-9 dB, tested), organised
for throughput:

* the true-UE channel terms (the weight sqrt(G_t G_r sigma) / (|r^t| |r^r|), or the paper
  model's G_t G_r sigma / (|r^t| |r^r|)^2, with the distance |p - c| or the phasor
  exp(-j k0 path)) are computed once per trajectory in C and shared by every scheme and
  realisation;
* ``ideal`` is evaluated once per trajectory;
* every scheme's settings go through a compiled C kernel (``fmu_src/kernels/batch.c``,
  multi-versioned for AVX2 / AVX-512). A reflection by bins (varactor, or ideal with a
  quantised phase) needs the LUT bin of each phase, so the kernel computes the phases in the
  reference's order; ideal reflection with continuous phase needs only
  exp(j k (|r - c| - |p - c|)) per cell, the BS distance cancelling; a setting held from the
  previous step (``naive`` between fixes) keeps its phases or distances;
* the Kalman modes' predictions run in C with the controller FMU's filters
  (:mod:`.predictions`);
* realisations run on a thread pool (the kernel releases the GIL).
"""

import contextvars
import ctypes
import hashlib
import threading
from collections import OrderedDict
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from ...physics.checks import check_count
from ...physics import constants as k
from ...physics.cell import reflection_coefficient
from ...physics.constants import MOD_LIMIT
from ...plant.backscatter import dbm
from ...plant.delay import delay_steps, delayed_index
from ..realization import Realization, check_path, draw_ues, realization_seeds
from .predictions import KERNEL_FILE, predicted_positions
from .reference import CACHE_CELLS, Plant

_BLOCK = 8          # realizations whose settings share one pass over the channel terms
_P = ctypes.POINTER(ctypes.c_double)
SINCOS_LIMIT = 2.0**23 * np.pi / 2    # rad: the kernel's sine-cosine reduction holds below this
_LONG, _INT, _DOUBLE = ctypes.c_long, ctypes.c_int, ctypes.c_double
_SIGNATURES = {
    "risBatchFieldSums": [_LONG, _LONG, _LONG, _P, _P, _P, _P, _DOUBLE, _P, _P, _P, _INT, _LONG,
                          _P, _P, _P, _P, _P],
    "risBatchIdealSums": [_LONG, _LONG, _LONG, _P, _P, _P, _DOUBLE, _P, _P, _P, _P, _P, _P],
    "risChannelTerms": [_LONG, _LONG, _P, _P, _P, _P, _P, _P, _P, _P, _DOUBLE, _P, _INT, _P, _P,
                        _P, _P],
    "risVoltageFieldSums": [_LONG, _LONG, _P, _P, _P, _LONG, ctypes.POINTER(_LONG), _INT, _LONG,
                            _P, _P, _P, _P, _P, _P],
}
_RETURNS = {"risChannelTerms": _INT, "risVoltageFieldSums": _LONG}


class KernelRangeError(ValueError):
    """Positions that put a cell's phase beyond the kernel's exact range."""


def _kernel():
    """The kernel's functions by name (ctypes; each call releases the GIL)."""
    try:
        lib = ctypes.CDLL(str(KERNEL_FILE))
    except OSError as exc:
        raise FileNotFoundError(f"batch kernel {KERNEL_FILE} not found or not loadable ({exc}); "
                                "build it with `pip install .`") from None
    functions = {}
    for name, argtypes in _SIGNATURES.items():
        f = getattr(lib, name)
        f.restype, f.argtypes = _RETURNS.get(name), argtypes
        functions[name] = f
    return functions


def _ptr(a):
    return None if a is None else a.ctypes.data_as(_P)


class TrajectoryTerms:
    """Per-trajectory quantities: the channel terms (w, dist, a_re, a_im), shared read-only
    through :func:`_channel_terms`, and the ideal sums."""

    def __init__(self, plant, p, keep=False):
        self.terms = _channel_terms(plant, p, keep)
        self.ideal = plant.sums(self, p[None])[0]


_TERMS_CACHE = OrderedDict()    # key -> (a_re, a_im): the last _TERMS_KEEP trajectories
_TERMS_KEEP = 2
_TERMS_LOCK = threading.Lock()


def _channel_terms(plant, p, keep):
    """The channel terms of the true positions p (K, 3): see :meth:`KernelPlant.channel_terms`
    (the phasors only for a reflection by bins or a deterministic path, which many realizations
    share). With ``keep`` (a deterministic path) they are kept for the next call, so a study
    that sweeps sigma_n, t_d or the schemes over one path computes them once (read-only arrays;
    they depend on p, the RIS, r_tx, q, the power model and whether the reflection is by bins
    (:func:`~ris_predictive_control.cosim.engines.reference.bin_reflection`); at most _TERMS_KEEP
    paths of up to CACHE_CELLS values each are kept)."""
    cfg = plant.cfg
    p = np.ascontiguousarray(p, dtype=float)
    K, C = len(p), plant.geometry.size
    keep = keep and K * C <= CACHE_CELLS
    if keep:
        key = (hashlib.blake2b(p.tobytes(), digest_size=16).digest(), p.shape, cfg.M, cfg.N,
               cfg.frequency, tuple(np.asarray(cfg.r_tx, float)), cfg.q, cfg.power,
               plant.g_re is None)
        with _TERMS_LOCK:
            if key in _TERMS_CACHE:
                _TERMS_CACHE.move_to_end(key)
                return _TERMS_CACHE[key]
    terms = plant.channel_terms(p, phasor=keep or plant.g_re is not None)
    if not keep:
        return terms
    for a in terms:
        if a is not None:
            a.flags.writeable = False
    with _TERMS_LOCK:
        _TERMS_CACHE[key] = terms
        while len(_TERMS_CACHE) > _TERMS_KEEP:
            _TERMS_CACHE.popitem(last=False)
    return terms


class KernelPlant(Plant):
    """The reference engine's plant of one run configuration, plus the kernel's arrays."""

    def __init__(self, cfg, lut):
        super().__init__(cfg, lut)
        cells = self.geometry.cells
        self.cx, self.cy, self.cz = (np.ascontiguousarray(cells[:, i]) for i in range(3))
        self.dt = np.ascontiguousarray(self.channel.tx_distances)
        gamma = self.gamma_of_bin
        self.g_re = None if gamma is None else np.ascontiguousarray(gamma.real)
        self.g_im = None if gamma is None else np.ascontiguousarray(gamma.imag)
        # the voltage of each bin, where the reflection is Gamma(V) (voltage_sums)
        self.v_keys = (np.ascontiguousarray(lut.voltages, dtype=float)
                       if cfg.reflection == "varactor" else None)
        self.squared = cfg.power == "paper"
        self.extent = float(np.linalg.norm(cells, axis=1).max())
        ch, g = self.channel, self.geometry
        self.gt_cos2 = np.ascontiguousarray(ch._g_t_cos2)
        self.sin_t = np.ascontiguousarray(ch._sin_t)
        self.normal = np.ascontiguousarray(ch.normal, dtype=float)
        # the factors of Channel.terms, computed as it computes them
        self.scales = np.array([g.k0 * g.period / 2,
                                4 * k.PI * g.period ** 4 / g.wavelength ** 2, k.G_R_DIPOLE])
        self.k = (2.0 if self.squared else 1.0) * g.k0     # phase per metre of the cell sums
        self.kernel = _kernel()

    def _check_reach(self, r, what):
        """ValueError when positions r put a cell's phase beyond the kernel's exact range."""
        top = np.abs(r).max() if r.size else 0.0
        reach = self.k * (self.dt.max() + top * np.sqrt(3) + self.extent)
        if not reach < min(MOD_LIMIT, SINCOS_LIMIT):
            raise KernelRangeError(f"{what} up to {top:.3g} m are beyond the batch kernel's phase "
                             "range; use the reference engine")

    def channel_terms(self, p, phasor):
        """The true-UE terms of positions p (K, 3), in C (kernel ``risChannelTerms``), each
        (K, C) or None: (w, dist, a_re, a_im), the weight and the distance |p - c| (for the ideal
        sums; None for a reflection by bins) and, with ``phasor``, a = w exp(-j k path)."""
        self._check_reach(p, "true positions")
        K, C = len(p), self.geometry.size
        ideal = self.g_re is None                   # sums by bins need only the phasors
        w, dist = (np.empty((K, C)), np.empty((K, C))) if ideal else (None, None)
        a_re, a_im = (np.empty((K, C)), np.empty((K, C))) if phasor else (None, None)
        if self.kernel["risChannelTerms"](
            K, C, _ptr(self.cx), _ptr(self.cy), _ptr(self.cz), _ptr(self.dt), _ptr(self.gt_cos2),
            _ptr(self.sin_t), _ptr(self.normal), _ptr(self.scales), self.geometry.k0, _ptr(p),
            int(self.squared), _ptr(w), _ptr(dist), _ptr(a_re), _ptr(a_im)):
            raise MemoryError("batch kernel: no memory for the channel terms")
        return w, dist, a_re, a_im

    def sums(self, traj, r):
        """sum_c a_kc g_kc for settings computed for r (S, K, 3) -> complex (S, K) (kernel).
        Under ideal reflection a series whose setting is mostly held (naive between fixes) takes
        the phasor kernel where the phasors exist: its g is kept while the setting is, so a step
        costs only the multiply-accumulate."""
        r = np.ascontiguousarray(r, dtype=float)
        self._check_reach(r, "predicted positions")
        w, dist, a_re, a_im = traj.terms
        if w is None:                               # reflection by bins (bin_reflection)
            return self._phasor_sums(r, a_re, a_im)
        S, K = r.shape[:2]
        held = np.zeros(S, dtype=bool)
        if a_re is not None and K > 1:
            held = np.count_nonzero(np.any(r[:, 1:] != r[:, :-1], axis=2), axis=1) < K / 2
        out = np.empty((S, K), dtype=complex)
        if held.any():
            out[held] = self._phasor_sums(r[held], a_re, a_im)
        if not held.all():
            out[~held] = self._ideal_sums(r[~held], w, dist)
        return out

    def _ideal_sums(self, r, w, dist):
        S, (K, C) = r.shape[0], w.shape
        out_re, out_im, work = np.empty((S, K)), np.empty((S, K)), np.empty((S + 2) * C)
        self.kernel["risBatchIdealSums"](
            K, C, S, _ptr(self.cx), _ptr(self.cy), _ptr(self.cz), self.k, _ptr(r), _ptr(w),
            _ptr(dist), _ptr(work), _ptr(out_re), _ptr(out_im))
        return out_re + 1j * out_im

    def _phasor_sums(self, r, a_re, a_im):
        S, (K, C) = r.shape[0], a_re.shape
        out_re, out_im, work = np.empty((S, K)), np.empty((S, K)), np.empty((1 + 2 * S) * C)
        self.kernel["risBatchFieldSums"](
            K, C, S, _ptr(self.cx), _ptr(self.cy), _ptr(self.cz), _ptr(self.dt), self.geometry.k0,
            _ptr(r), _ptr(a_re), _ptr(a_im), int(self.squared), self.lut.bins, _ptr(self.g_re),
            _ptr(self.g_im), _ptr(work), _ptr(out_re), _ptr(out_im))
        return out_re + 1j * out_im

    def voltage_sums(self, a_re, a_im, rows, index):
        """sum_c a_kc Gamma(V_kc) (squared for the paper model) for voltages a master received:
        step k applies the row ``rows[index[k]]`` (rows: (R, C), a view whose rows may be
        strided); a_re, a_im (K, C) the phasors of the true positions. Gamma is the cell
        model's of the table's voltages, looked up by exact value in C; a voltage not in the
        table (an FMU other than ours) makes the step's sums come from the cell model in numpy.
        Returns complex (K,)."""
        K, C = a_re.shape
        index = np.ascontiguousarray(index, dtype=np.int_)
        stride = rows.strides[0] // rows.itemsize
        out_re, out_im, work = np.empty(K), np.empty(K), np.empty(2 * C)
        missing = self.kernel["risVoltageFieldSums"](
            K, C, _ptr(a_re), _ptr(a_im), rows.ctypes.data_as(_P), stride,
            index.ctypes.data_as(ctypes.POINTER(_LONG)), int(self.squared), len(self.v_keys),
            _ptr(self.v_keys), _ptr(self.g_re), _ptr(self.g_im), _ptr(work),
            _ptr(out_re), _ptr(out_im))
        if missing < 0:
            raise MemoryError("batch kernel: no memory for the voltage table")
        if missing:
            g = reflection_coefficient(rows[index])
            a = a_re + 1j * a_im
            return np.sum(a * (g * g if self.squared else g), axis=1)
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
    quantises_ideal = True      # its Plant applies ideal reflection's quantised phases (bits)

    def __init__(self, scenario, modes, lut, workers=2):
        self.scenario, self.modes = scenario, modes
        self.workers = check_count("workers", workers)
        self.plant = KernelPlant(scenario.config, lut)
        self.extra = {"engines": {m: self.name for m in modes if m != "ideal"}}

    def _block(self, rs, seeds, shared, applied):
        """Realizations ``rs``: their predicted series go through the kernel together."""
        cfg, plant, modes = self.scenario.config, self.plant, self.modes
        drawn, series, keys = {}, [], []
        for r in rs:
            drawn_ues = draw_ues(self.scenario, seeds[r])
            t, p, (fix_t, fix_y) = drawn_ues.t, drawn_ues.p, drawn_ues.fixes[0]
            r_hat = {m: drawn_ues.served_positions(
                lambda y, y_time, m=m: predicted_positions(m, y, y_time, t, cfg))
                for m in modes[1:]}
            r_hat["ideal"] = p
            drawn[r] = Realization(t, p, fix_t, fix_y, r_hat, {})
        for r in rs:
            real = drawn[r]
            traj = shared if shared is not None else TrajectoryTerms(plant, real.p)
            real.power_dbm["ideal"] = plant.sums_dbm(traj.ideal)
            own = [real.r_hat[m][applied] for m in modes[1:]]
            if shared is None:      # this realization's path: its modes share one pass
                for m, s in zip(modes[1:], plant.sums(traj, np.stack(own)) if own else ()):
                    real.power_dbm[m] = plant.sums_dbm(s)
            else:
                series += own
                keys += [(r, m) for m in modes[1:]]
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
            shared = TrajectoryTerms(self.plant, p, keep=True)
        seeds = realization_seeds(cfg)
        blocks = [range(i, min(i + _BLOCK, cfg.realizations))
                  for i in range(0, cfg.realizations, _BLOCK)]
        with ThreadPoolExecutor(max_workers=self.workers) as pool:
            # each block runs in a copy of the caller's context (e.g. kalman.options)
            futures = [pool.submit(contextvars.copy_context().run, self._block, b, seeds, shared,
                                   applied) for b in blocks]
            for future in futures:
                yield from future.result()
