"""Which UE the RIS serves when: the round-robin TDMA schedule of the controller.

The BS schedules the UEs in advance, one slot each in turn. A setting takes the control delay
t_d to act, so the controller prepares the beam for the UE scheduled at t + t_hat_d, not for the
one scheduled now (``switch_ahead``); the naive switch, which follows the current slot, leaves
the RIS on the previous UE for t_d after every slot boundary. The FMU's ``schedule.c`` applies
the same rule, double for double.

>>> [slot_ue(t, 3, 0.01) for t in (0.0, 0.0099, 0.01, 0.03, 0.035)]
[1, 1, 2, 1, 1]
"""

import math

from ..physics import constants as k

_EXACT_LIMIT = 2.0**53     # beyond it floor() has no fraction left to drop: the schedule is off


def slot_ue(t, K, slot):
    """The UE (1..K) whose slot holds the time ``t``: slot floor(t / slot) modulo K.

    A time within SLOT_TOLERANCE slots below a boundary (t = 0.03 with slot = 0.01 gives
    2.9999999999999996 slots) starts the next slot, so the boundaries fall where a master that
    counts control steps puts them. A slot count beyond 2^53 (a degenerate slot) gives UE 1.
    """
    x = t / slot + k.SLOT_TOLERANCE
    if not abs(x) < _EXACT_LIMIT:
        return 1
    r = math.fmod(math.floor(x), K)
    return int(r + K if r < 0 else r) + 1


def served_ue(t, K, slot, t_d_hat, switch_ahead=True, ue=0):
    """The UE the setting computed at ``t`` is for.

    ``ue`` in 1..K (a master that schedules the UEs itself) names it; otherwise the round-robin
    schedule at t + t_hat_d (``switch_ahead``: the setting is ready when the slot starts) or at
    t (the naive switch).
    """
    if 1 <= ue <= K:
        return int(ue)
    return slot_ue(t + t_d_hat if switch_ahead else t, K, slot)
