"""One realization of a run: its seeds, the true UE path and the localizer's fixes, and what an
engine made of them (predicted positions and received powers).

Every engine draws realization r from the same seeds (:func:`realization_seeds`), so the
reference, batch and FMU engines see the same paths and the same fixes.
"""

from dataclasses import dataclass

import numpy as np

from ..controller.schedule import served_ues
from ..physics.constants import MAX_COORDINATE
from ..plant.localizer import sample_fixes
from .scenarios import receiving_path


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
    fix_y (Q, 3)), from its ``seeds`` (an item of :func:`realization_seeds`). With several UEs
    (TDMA) p is the receiving UE's path and the fixes are UE 1's (:func:`draw_ues` has all)."""
    drawn = draw_ues(scenario, seeds)
    return drawn.t, drawn.p, *drawn.fixes[0]


@dataclass
class UEDraw:
    """One realization of a run of K UEs (K = 1 for a single UE): the control instants ``t``
    (S,), each UE's path ``paths`` [(S, 3)] and fixes ``fixes`` [(fix_t, fix_y)], the receiving
    UE's path ``p`` (S, 3) and ``served`` (S,): the UE (1..K) each step's setting is for."""

    t: np.ndarray
    paths: list
    fixes: list
    p: np.ndarray
    served: np.ndarray

    def served_positions(self, predict):
        """The positions the settings are computed for, step by step: ``predict(fix_y, fix_t)``
        gives a UE's prediction over the run (S, 3), and each step takes the served UE's."""
        if len(self.fixes) == 1:
            return predict(self.fixes[0][1], self.fixes[0][0])
        out = np.empty((len(self.t), 3))
        for ue, (fix_t, fix_y) in enumerate(self.fixes, start=1):
            steps = self.served == ue
            if steps.any():
                out[steps] = predict(fix_y, fix_t)[steps]
        return out


def localizer_seed_of(seed, ue):
    """The localizer seed of UE ``ue``: the realization's own for UE 1 (so a run of one UE is
    the run of K = 1), one derived from it for each other UE."""
    if ue == 1:
        return seed
    return np.random.SeedSequence(seed.entropy, spawn_key=tuple(seed.spawn_key) + (ue,))


def draw_ues(scenario, seeds):
    """Every UE's path and fixes of one realization, from its ``seeds`` (an item of
    :func:`realization_seeds`): a :class:`UEDraw`."""
    cfg = scenario.config
    trajectory_rng, localizer_seed = seeds
    t, paths = scenario.ue_paths(rng=trajectory_rng)
    fixes = []
    for ue, path in enumerate(paths, start=1):
        check_path(scenario, t, path)
        fixes.append(sample_fixes(t, path, cfg.T_M, cfg.sigma_n,
                                  localizer_seed_of(localizer_seed, ue), cfg.jitter,
                                  cfg.dropout))
    served = served_ues(t, cfg.K, cfg.slot, cfg.t_d_hat, cfg.switch_ahead)
    return UEDraw(t, paths, fixes, receiving_path(cfg, t, paths), served)
