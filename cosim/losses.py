"""The loss metric (docs/physics.md section 8): P_ideal - P_scheme in dB, averaged over a window
of steps and over realizations.

Windows: ``whole`` (every step), ``settled`` (k >= (2 T_M + t_d) / T: after OPA's first full
estimate reaches the RIS) and a scenario's own windows (in s).
"""

import numpy as np


def settled_start(config):
    """First step of the ``settled`` window: ceil((2 T_M + t_d) / T)."""
    return int(np.ceil((2 * config.T_M + config.t_d) / config.T - 1e-9))


def loss_windows(scenario):
    """Loss windows as step slices: ``whole``, ``settled`` and the scenario's own (in s); a
    window the run is too short to reach is left out."""
    cfg = scenario.config
    K = cfg.n_steps
    windows = {"whole": slice(0, K), "settled": slice(settled_start(cfg), K)}
    for name, (t0, t1) in scenario.windows.items():
        windows[name] = slice(int(round(t0 / cfg.T)), min(int(round(t1 / cfg.T)), K))
    return {name: s for name, s in windows.items() if s.stop > s.start}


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

    Returns dict ``t`` (bin centres, s) and scheme -> bin means (dB), as plain lists.
    """
    ideal = power_dbm["ideal"]
    K = ideal.shape[1]
    width = max(1, int(round(every / T)))
    starts = np.arange(0, K, width)
    out = {"t": [float((s + min(width, K - s) / 2) * T) for s in starts]}
    for m, p in power_dbm.items():
        if m != "ideal":
            loss = np.mean(ideal - p, axis=0)
            out[m] = (np.add.reduceat(loss, starts) / np.diff(np.append(starts, K))).tolist()
    return out
