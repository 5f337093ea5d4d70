"""One realization of a run: its seeds, the true UE path and the localizer's fixes, and what an
engine made of them (predicted positions and received powers).

Every engine draws realization r from the same seeds (:func:`realization_seeds`), so the
reference, batch and FMU engines see the same paths and the same fixes.
"""

from dataclasses import dataclass

import numpy as np

from ..physics.constants import MAX_COORDINATE
from ..plant.localizer import sample_fixes


@dataclass
class Realization:
    """What an engine returns for one realization.

    Attributes
    ----------
    t : ndarray (K,)
        Control instants, s.
    p : ndarray (K, 3)
        True UE path, m.
    fix_t : ndarray (Q,)
        Fix time stamps, s.
    fix_y : ndarray (Q, 3)
        Fixes, m.
    r_hat : dict
        Scheme -> (K, 3) m, the positions the settings were computed for (before the delay
        line).
    power_dbm : dict
        Scheme -> (K,) received power, dBm.
    """

    t: np.ndarray
    p: np.ndarray
    fix_t: np.ndarray
    fix_y: np.ndarray
    r_hat: dict
    power_dbm: dict


def realization_seeds(config):
    """(trajectory rng, localizer seed) of every realization, from the run's ``seed``."""
    out = []
    for ss in np.random.SeedSequence(config.seed).spawn(config.realizations):
        trajectory, localizer = ss.spawn(2)
        out.append((np.random.default_rng(trajectory), localizer))
    return out


def check_path(scenario, t, p):
    """ValueError when the true path leaves the controller's range (+/- MAX_COORDINATE m per
    axis) or is not finite: the FMU would reject every such fix, and the powers mean nothing."""
    with np.errstate(invalid="ignore"):
        bad = np.flatnonzero(~np.all(np.abs(p) <= MAX_COORDINATE, axis=1))
    if bad.size:
        raise ValueError(f"scenario {scenario.name}: the UE's true position "
                         f"{p[bad[0]].tolist()} m at t = {t[bad[0]]:g} s is beyond the "
                         f"controller's range of +/- {MAX_COORDINATE:g} m per axis")


def draw(scenario, seeds):
    """The true path and the fixes of one realization: (t (K,), p (K, 3), fix_t (Q,),
    fix_y (Q, 3)), from its ``seeds`` (an item of :func:`realization_seeds`)."""
    cfg = scenario.config
    trajectory_rng, localizer_seed = seeds
    t, p = scenario.true_positions(rng=trajectory_rng)
    check_path(scenario, t, p)
    fix_t, fix_y = sample_fixes(t, p, cfg.T_M, cfg.sigma_n, localizer_seed, cfg.jitter,
                                cfg.dropout)
    return t, p, fix_t, fix_y
