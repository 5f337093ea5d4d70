"""The ``imm`` reference predictor: filterpy's interacting multiple model (IMM) estimator of a CV
and a CA filter (:mod:`~ris_predictive_control.controller.kalman_filter`), the CV filter
embedded in the 9-state CA space.

At each fix the two filters are mixed (mixing weights omega_ij = M_ij mu_i / cbar_j, cbar = mu M,
M the Markov matrix with ``stay`` on its diagonal), each predicts over the interval and takes the
fix, and the model probabilities become mu_j ~ cbar_j L_j with L_j the filter's likelihood
(at least the smallest normal double, so that mu never becomes 0 / 0). The estimate is
x = sum_j mu_j x_j. The FMU's ``imm.c`` runs the same steps.
"""

import numpy as np


class IMM:
    """IMM of ``filters`` (two :class:`MotionFilter`, already started at the first fix).

    Attributes
    ----------
    weights : ndarray (2,)
        Model probabilities mu (CV, CA), starting at 1/2 each.
    """

    def __init__(self, filters, stay):
        self.filters = filters
        markov = np.array([[stay, 1.0 - stay], [1.0 - stay, stay]])
        from filterpy.kalman import IMMEstimator      # on first use (see kalman_filter.py)
        self._imm = IMMEstimator([f.kf for f in filters], [0.5, 0.5], markov)
        self.weights = self._imm.mu.copy()

    def step(self, y, h):
        """A new fix ``y`` (3,) ``h`` s after the previous one."""
        for f in self.filters:
            f.set_interval(h)
        self._imm.predict()
        self._imm.update(y[:, None])
        self.weights = self._imm.mu.copy()

    @property
    def x(self):
        """The mixed state estimate (9,)."""
        return self._imm.x[:, 0].copy()
