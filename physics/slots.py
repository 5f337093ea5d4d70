"""The round-robin TDMA schedule: which UE's slot holds a time (docs/physics.md section 11).

The BS (the plant's ``Scheduler``) and the controller (:mod:`~ris_predictive_control.controller.
schedule`) agree on it in advance, so it lives here, below both; the FMU's ``schedule.c``
applies the same rule, double for double.

>>> [slot_ue(t, 3, 0.01) for t in (0.0, 0.0099, 0.01, 0.03, 0.035)]
[1, 1, 2, 1, 1]
"""

import math

import numpy as np

from . import constants as k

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


def slot_ues(t, K, slot):
    """:func:`slot_ue` of every time in ``t`` (array), the same operations element by element:
    int array of UEs 1..K."""
    x = np.asarray(t, dtype=float) / slot + k.SLOT_TOLERANCE
    exact = np.abs(x) < _EXACT_LIMIT
    r = np.fmod(np.floor(np.where(exact, x, 0.0)), K)
    return np.where(exact, np.where(r < 0, r + K, r).astype(int) + 1, 1)
