"""The ``adaptive`` reference predictor: a bank of independent CV and CA filters
(:mod:`~ris_predictive_control.controller.kalman_filter`) weighted by how well each has
predicted the recent fixes.

Filter i's weight is w_i ~ prior_i exp(s_i), its score s_i the log-likelihood of its innovations
with forgetting: s_i <- forget s_i + log L_i at every fix. The estimate is x = sum_i w_i x_i.
The prior puts ``anchor`` on the two default filters (kf-cv, kf-ca; ``anchor_cv`` of it on kf-cv)
and shares the rest equally over the ladder. The FMU's ``adaptive.c`` runs the same steps.
"""

import numpy as np


def prior_weights(n, anchor, anchor_cv):
    """Prior weights of a bank of ``n`` filters, the two default ones first."""
    if n == 2:
        return np.array([anchor_cv, 1.0 - anchor_cv])
    return np.array([anchor * anchor_cv, anchor * (1.0 - anchor_cv)]
                    + [(1.0 - anchor) / (n - 2)] * (n - 2))


class FilterBank:
    """Independent filters and their weights (one filter: kf-cv or kf-ca, weight 1).

    Parameters
    ----------
    filters : list of MotionFilter
        Already started at the first fix.
    prior : ndarray, optional
        Prior weights (default: equal).
    forget : float
        Forgetting factor of the scores per fix.
    """

    def __init__(self, filters, prior=None, forget=1.0):
        self.filters = filters
        n = len(filters)
        prior = np.full(n, 1.0 / n) if prior is None else np.asarray(prior, dtype=float)
        self._log_prior = np.log(np.maximum(prior, 1e-300))
        self._score = np.zeros(n)
        self.forget = forget
        w = np.exp(self._log_prior)
        self.weights = w / w.sum()

    def step(self, y, h):
        """A new fix ``y`` (3,) ``h`` s after the previous one: every filter takes it."""
        for f in self.filters:
            f.step(y, h)
        if len(self.filters) > 1:
            logl = np.array([f.kf.log_likelihood for f in self.filters])
            self._score = self.forget * self._score + logl
            total = self._score + self._log_prior
            w = np.exp(total - total.max())
            self.weights = w / w.sum()

    @property
    def x(self):
        """The weighted state estimate (9,)."""
        return self.weights @ np.array([f.x for f in self.filters])
