"""The loss metric (docs/physics.md section 8): P_ideal - P_scheme in dB, averaged over a window
of steps and over realizations.

Windows: ``whole`` (every step), ``settled`` (k >= (2 T_M + t_d) / T: after OPA's first full
estimate reaches the RIS) and a scenario's own windows (in s).
"""

import numpy as np

from ..physics.constants import NOISE_DBM
from .estimates import standard_error
from .scenarios import receiving_ues


def settled_start(config):
    """First step of the ``settled`` window: ceil((2 T_M + t_d) / T)."""
    return int(np.ceil((2 * config.T_M + config.t_d) / config.T - 1e-9))


def loss_windows(scenario):
    """Loss windows as step slices: ``whole``, ``settled`` and the scenario's own (in s); a
    window the run is too short to reach is left out. With K > 1 UEs (TDMA) also ``ue-k``, the
    steps of UE k's slots (an index array; ``whole`` is then the system's loss)."""
    cfg = scenario.config
    K = cfg.n_steps
    windows = {"whole": slice(0, K), "settled": slice(settled_start(cfg), K)}
    for name, (t0, t1) in scenario.windows.items():
        windows[name] = slice(int(round(t0 / cfg.T)), min(int(round(t1 / cfg.T)), K))
    windows = {name: s for name, s in windows.items() if s.stop > s.start}
    if cfg.K > 1:
        ue = receiving_ues(cfg, scenario.step_times())
        windows.update({f"ue-{k}": np.flatnonzero(ue == k) for k in range(1, cfg.K + 1)
                        if np.any(ue == k)})
    return windows


def realization_rates(power_dbm, windows, noise_dbm=NOISE_DBM):
    """Spectral efficiency log2(1 + P / N) in bit/s/Hz of every realization, the mean over a
    window's steps: {scheme: {window: (R,)}} ('ideal' included). Over ``whole`` it is the sum
    rate of the UEs sharing the RIS in time; over ``ue-k`` UE k's rate during its own slots
    (its share of the sum rate is that times its fraction of the steps)."""
    return {m: {w: np.mean(np.log2(1.0 + 10.0 ** ((p[:, s] - noise_dbm) / 10.0)), axis=1)
                for w, s in windows.items()} for m, p in power_dbm.items()}


def sum_rates(power_dbm, windows, noise_dbm=NOISE_DBM):
    """:func:`realization_rates` averaged over the realizations: {scheme: {window: rate}}."""
    return {m: {w: float(np.mean(v)) for w, v in per.items()}
            for m, per in realization_rates(power_dbm, windows, noise_dbm).items()}


def realization_losses(power_dbm, windows):
    """Loss of every realization: scheme -> window -> (R,) dB ('ideal' left out).

    ``power_dbm``: dict scheme -> (R, K) array, 'ideal' among them.
    """
    ideal = power_dbm["ideal"]
    return {m: {w: np.mean((ideal - p)[:, s], axis=1) for w, s in windows.items()}
            for m, p in power_dbm.items() if m != "ideal"}


def losses_db(power_dbm, windows):
    """Loss of each scheme, the window mean averaged over realizations: {scheme: {window: dB}}
    ('ideal' left out)."""
    ideal = power_dbm["ideal"]
    return {m: {w: float(np.mean((ideal - p)[:, s])) for w, s in windows.items()}
            for m, p in power_dbm.items() if m != "ideal"}


def loss_series(power_dbm, T, every):
    """Loss over time (mean over realizations of P_ideal - P_x), in bins of ``every`` s.

    Returns dict ``t`` (bin centres, s), scheme -> bin means (dB) and ``se``: scheme -> the
    standard error of each bin mean over the realizations (None for one realization), as plain
    lists.
    """
    ideal = power_dbm["ideal"]
    R, K = ideal.shape
    width = max(1, int(round(every / T)))
    starts = np.arange(0, K, width)
    counts = np.diff(np.append(starts, K))
    out = {"t": [float((s + min(width, K - s) / 2) * T) for s in starts], "se": {}}
    for m, p in power_dbm.items():
        if m != "ideal":
            per_realization = np.add.reduceat(ideal - p, starts, axis=1) / counts
            out[m] = per_realization.mean(axis=0).tolist()
            out["se"][m] = ((per_realization.std(axis=0, ddof=1) / np.sqrt(R)).tolist()
                            if R > 1 else [None] * len(starts))
    return out


def peak_losses(power_dbm, T, T_M):
    """The largest loss over time of each scheme, defined at every step, so that it does not
    depend on how a plot bins the series.

    Two peaks per scheme: ``step``, the largest realization-mean loss at one step, and
    ``fix_period``, the largest realization-mean loss averaged over one localizer period T_M
    centred on a step (which removes the saw-tooth of the fix cycle: a fix's loss grows until
    the next fix). Each is ``{"db", "t", "se"}``: the peak (dB), the time it occurs (s) and the
    standard error over the realizations of the loss at that time (None for one realization).

    ``power_dbm``: dict scheme -> (R, K) array, 'ideal' among them.
    """
    ideal = power_dbm["ideal"]
    R, K = ideal.shape
    width = min(K, max(1, int(round(T_M / T))))
    out = {}
    for m, p in power_dbm.items():
        if m == "ideal":
            continue
        loss = ideal - p
        summed = np.cumsum(np.pad(loss, ((0, 0), (1, 0))), axis=1)
        over_period = (summed[:, width:] - summed[:, :-width]) / width
        out[m] = {kind: _peak(values, T, offset)
                  for kind, values, offset in (("step", loss, 0.0),
                                               ("fix_period", over_period, (width - 1) / 2))}
    return out


def _peak(values, T, offset):
    mean = values.mean(axis=0)
    j = int(np.argmax(mean))
    return {"db": float(mean[j]), "t": float((j + offset) * T),
            "se": standard_error(values[:, j])}
