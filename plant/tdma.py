"""TDMA plant blocks: the BS's round-robin schedule picks the UE that receives in each slot,
and a bus gathers the K localizers' fixes for the controller (docs/physics.md, TDMA).

The schedule is the controller's own rule (:func:`~ris_predictive_control.controller.schedule.
slot_ue`): the BS and the controller agree on it in advance.
"""

import numpy as np

from ..physics.slots import slot_ue
from .blocks import Block


class Scheduler(Block):
    """The receiving UE of each slot: inputs ``p1`` .. ``pK`` (m), the UEs' true positions;
    outputs ``p`` (m), the position of the UE the BS serves at t, and ``ue`` (1..K) that UE.
    Parameters ``K`` and ``slot`` (s)."""

    def __init__(self, K, slot, name="scheduler"):
        super().__init__(name)
        self.K = self.parameter("K", K, "", "number of UEs")
        self.slot = self.parameter("slot", slot, "s", "slot length")
        for k in range(1, K + 1):
            self.input(f"p{k}", "m", (3,), f"true position of UE {k}")
        self.output("p", "m", (3,), "true position of the receiving UE")
        self.output("ue", "", (), "the receiving UE, 1..K")

    def step(self, k, t):
        ue = slot_ue(t, self.K, self.slot)
        self.set_output("p", self.u(f"p{ue}"))
        self.set_output("ue", float(ue))


class FixBus(Block):
    """The fixes of K localizers as the controller's arrays: inputs ``y1`` .. ``yK`` (m) and
    ``y_time1`` .. ``y_timeK`` (s); outputs ``y`` (K, 3) m and ``y_time`` (K,) s."""

    def __init__(self, K, name="fixes"):
        super().__init__(name)
        self.K = K
        for k in range(1, K + 1):
            self.input(f"y{k}", "m", (3,), f"held fix of UE {k}")
            self.input(f"y_time{k}", "s", (), "its time stamp")
        self.output("y", "m", (K, 3), "held fixes, one row per UE")
        self.output("y_time", "s", (K,), "their time stamps")

    def step(self, k, t):
        ues = range(1, self.K + 1)
        self.set_output("y", np.stack([self.u(f"y{k}") for k in ues]))
        self.set_output("y_time", np.array([self.u(f"y_time{k}") for k in ues], dtype=float))
