"""Control delay line (docs/physics.md section 6).

The setting computed at step k takes effect at step k + d, d = round(t_d / T); until the first
setting arrives the RIS holds the first setting computed (k = 0).
"""

from collections import deque

import numpy as np

from ..physics.checks import check_positive
from .blocks import Block


def delay_steps(t_d, T):
    """d = round(t_d / T) >= 0 for a delay ``t_d`` s and step ``T`` s."""
    t_d = check_positive("t_d", t_d, "s", allow_zero=True)
    return int(round(t_d / check_positive("T", T, "s")))


def delayed_index(n_steps, d):
    """Index of the setting in effect at each step: max(k - d, 0), shape (n_steps,)."""
    return np.maximum(np.arange(n_steps) - d, 0)


class DelayLine(Block):
    """Delays every signal of ``signals`` (name -> (unit, shape)) by ``d`` steps."""

    def __init__(self, d, signals, name="delay"):
        super().__init__(name)
        self.d = self.parameter("d", int(d), "steps", "delay t_d / T")
        if self.d < 0:
            raise ValueError(f"delay must be >= 0 steps, got {d}")
        for signal, (unit, shape) in signals.items():
            self.input(signal, unit, shape, "setting as computed")
            self.output(signal, unit, shape, "setting in effect")
        self._queue = deque()

    def step(self, k, t):
        self._queue.append({s: np.copy(self.u(s)) for s in self.inputs})
        if len(self._queue) > self.d + 1:
            self._queue.popleft()
        effective = self._queue[0]      # k - d, or the first setting while k < d
        for s, value in effective.items():
            self.set_output(s, value)
