"""Which UE the RIS serves when: the controller's side of the TDMA schedule.

The BS schedules the UEs in advance, one slot each in turn (:mod:`~ris_predictive_control.
physics.slots`). A setting takes the control delay t_d to act, so the controller prepares the
beam for the UE scheduled at t + t_hat_d, not for the one scheduled now (``switch_ahead``); the
naive switch, which follows the current slot, leaves the RIS on the previous UE for t_d after
every slot boundary.

>>> served_ue(0.005, 3, 0.01, 0.02), served_ue(0.005, 3, 0.01, 0.02, switch_ahead=False)
(3, 1)
"""

import numpy as np

from ..physics.slots import slot_ue, slot_ues

__all__ = ["slot_ue", "slot_ues", "served_ue", "served_ues"]


def served_ue(t, K, slot, t_d_hat, switch_ahead=True, ue=0):
    """The UE the setting computed at ``t`` is for.

    ``ue`` in 1..K (a master that schedules the UEs itself) names it; otherwise the round-robin
    schedule at t + t_hat_d (``switch_ahead``: the setting is ready when the slot starts) or at
    t (the naive switch).
    """
    if 1 <= ue <= K:
        return int(ue)
    return slot_ue(t + t_d_hat if switch_ahead else t, K, slot)


def served_ues(t, K, slot, t_d_hat, switch_ahead=True):
    """:func:`served_ue` of every time in ``t`` under the round-robin schedule (no ``ue``)."""
    t = np.asarray(t, dtype=float)
    return slot_ues(t + t_d_hat if switch_ahead else t, K, slot)
