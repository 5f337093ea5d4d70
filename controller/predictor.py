"""Kinematic predictors: extrapolate the newest fix to where the UE will be (docs/physics.md 5).

OPS: r = y + v T_A (eq. ops_pred_m); OPA: r = y + v T_A + a T_A^2 / 2 (eq. opa_pred_m);
naive: r = y. The look-ahead T_A = (t_k - t_q) + t_hat_d (eq. ta) covers the age of the fix and
the estimated control delay. It is capped at ``horizon`` (default :data:`HORIZON`): after a long
dropout the prediction stops moving, as in the FMU (docs/reliability.md).
"""

import math

import numpy as np

from ..physics.checks import check_choice, check_positive
from ..physics.constants import HORIZON, V_PRIOR
from .observer import MODES, Observer, observe_run


def cap_look_ahead(T_A, horizon):
    """min(T_A, horizon), the way the FMU caps it (a NaN look-ahead becomes ``horizon``)."""
    return np.where(np.asarray(T_A) <= horizon, T_A, horizon)


def look_ahead(t_k, t_q, t_d_hat):
    """T_A = (t_k - t_q) + t_hat_d, s (array_like in, same shape out)."""
    return (np.asarray(t_k, dtype=float) - t_q) + t_d_hat


def extrapolate(mode, y, v, a, T_A):
    """Predicted position for fix ``y``, estimates ``v``, ``a`` and look-ahead ``T_A``.

    Parameters
    ----------
    mode : {'naive', 'ops', 'opa'}
    y, v, a : ndarray, shape (..., 3)
        Fix (m), velocity (m/s), acceleration (m/s^2).
    T_A : ndarray, shape (...,) or (..., 1)
        Look-ahead, s.

    Returns
    -------
    ndarray, shape (..., 3)
        r_hat, m.
    """
    if mode == "naive":
        return np.array(y, dtype=float)
    ta = np.asarray(T_A, dtype=float)
    if ta.ndim == np.ndim(y) - 1:
        ta = ta[..., None]
    if mode == "ops":
        return y + v * ta
    return y + v * ta + 0.5 * a * ta * ta


class Predictor:
    """What the step-by-step predictors share: the look-ahead of eq. (ta) from the newest fix,
    capped at ``horizon``, and the extrapolation over it.

    Subclasses set ``t_d_hat``, ``horizon``, ``T_A``, ``capped``, ``r_hat``, ``r_hat_std`` and
    provide ``q``, ``newest``, ``update``, ``position_after``, ``std_after`` and
    ``estimates_finite``.
    """

    def predict(self, t_k):
        """Prediction for control instant ``t_k`` s -> r_hat (3,) m. Needs at least one fix."""
        if self.q < 0:
            raise RuntimeError("predict() called before the first fix")
        T_A = float(look_ahead(t_k, self.newest[1], self.t_d_hat))
        self.capped = not T_A <= self.horizon            # as cap_look_ahead
        self.T_A = self.horizon if self.capped else T_A
        self.r_hat = self.position_after(self.T_A)
        self.r_hat_std = self.std_after(self.T_A)
        return self.r_hat


class ObserverPredictor(Predictor):
    """Step-by-step observer-predictor (naive, OPS, OPA), the way the FMU runs it.

    Parameters
    ----------
    mode : {'naive', 'ops', 'opa'}
    T_M : float
        Nominal localizer period, s.
    t_d_hat : float
        Estimated control delay, s.
    horizon : float
        Largest look-ahead, s (:data:`HORIZON`).
    sigma_n : float
        Localizer noise standard deviation, m (for ``r_hat_std`` only).
    v_prior : float
        naive: the speed standard deviation per axis its ``r_hat_std`` assumes, m/s.

    Attributes
    ----------
    v, a : ndarray (3,)
        Current estimates, m/s and m/s^2.
    T_A : float
        Look-ahead of the last :meth:`predict`, s.
    capped : bool
        The last look-ahead was capped at ``horizon``.
    r_hat, r_hat_std : ndarray (3,)
        Last prediction and its standard deviation per axis (:meth:`std_after`), m.
    """

    def __init__(self, mode, T_M, t_d_hat, horizon=HORIZON, sigma_n=0.0, v_prior=V_PRIOR):
        self.observer = Observer(mode, T_M)
        self.mode = self.observer.mode
        self.t_d_hat = float(t_d_hat)
        self.horizon = check_positive("horizon", horizon, "s", allow_infinite=True)
        self.sigma_n = check_positive("sigma_n", sigma_n, "m", allow_zero=True)
        self.v_prior = check_positive("v_prior", v_prior, "m/s", allow_zero=True)
        self.T_A = 0.0
        self.capped = False
        self.r_hat = np.zeros(3)
        self.r_hat_std = np.zeros(3)

    @property
    def v(self):
        """Velocity estimate, m/s, shape (3,)."""
        return self.observer.v

    @property
    def a(self):
        """Acceleration estimate, m/s^2, shape (3,)."""
        return self.observer.a

    @property
    def q(self):
        """Index of the newest fix (-1 before the first)."""
        return self.observer.q

    @property
    def newest(self):
        """The newest fix and its time stamp: (y (3,) m, t s)."""
        return self.observer.y, self.observer.t

    def update(self, y, t_q):
        """New fix ``y`` (3,) m taken at ``t_q`` s."""
        self.observer.update(y, t_q)

    def position_after(self, dt):
        """Position extrapolated ``dt`` s after the newest fix (no cap), m, shape (3,)."""
        return extrapolate(self.mode, self.observer.y, self.v, self.a, dt)

    def noise_gain(self, dt):
        """sqrt(sum_j c_j^2) for the prediction ``dt`` s after the newest fix, r = sum_j c_j y_j:
        the factor by which the prediction multiplies the fixes' independent noise. The weights
        c_j are the prediction from unit fixes (fix j = 1 on axis j, 0 elsewhere) at the same
        time stamps, so they follow the observer's formulas, regular or irregular."""
        unit = Observer(self.mode, self.observer.T_M)
        times = self.observer.history_times
        for j in reversed(range(len(times))):
            unit.update(np.eye(3)[j], times[j])
        with np.errstate(over="ignore", invalid="ignore"):
            c = extrapolate(self.mode, unit.y, unit.v, unit.a, dt)
            return math.sqrt((c[0] * c[0] + c[1] * c[1]) + c[2] * c[2])

    def std_after(self, dt):
        """Standard deviation per axis of the prediction ``dt`` s after the newest fix, m.

        OPS / OPA: ``sigma_n`` times :meth:`noise_gain` (the noise part only: the observers have
        no motion model). naive: sqrt(sigma_n^2 + (v_prior dt)^2), the noise of the held fix and
        the motion it ignores, a speed of standard deviation ``v_prior`` per axis."""
        if self.mode == "naive":
            drift = self.v_prior * dt
            return np.full(3, math.sqrt(self.sigma_n * self.sigma_n + drift * drift))
        return np.full(3, self.sigma_n * self.noise_gain(dt))

    def estimates_finite(self):
        """True when v and a are finite."""
        return bool(np.all(np.isfinite(self.v)) and np.all(np.isfinite(self.a)))


def latest_fix(fix_t, step_t):
    """Index of the newest fix at or before each step time, shape (K,) (-1: none yet)."""
    return np.searchsorted(np.asarray(fix_t, dtype=float), np.asarray(step_t, dtype=float),
                           side="right") - 1


def fixes_in_use(fix_t, step_t, t_d_hat, horizon):
    """For each control instant step_t[k]: the index of the newest fix at or before it and the
    look-ahead T_A (capped at ``horizon``) from that fix. A first fix after the first control
    instant is a ValueError."""
    idx = latest_fix(fix_t, step_t)
    if len(idx) and idx[0] < 0:
        raise ValueError(f"the first fix ({fix_t[0] if len(fix_t) else 'none'} s) comes after the "
                         f"first control step ({step_t[0]} s)")
    return idx, cap_look_ahead(look_ahead(step_t, fix_t[idx], t_d_hat), horizon)


def predict_run(mode, fix_y, fix_t, step_t, T_M, t_d_hat, horizon=HORIZON):
    """Vectorised observer-predictor over a whole run (bit-identical to the step-by-step path).

    Parameters
    ----------
    mode : {'naive', 'ops', 'opa'}
    fix_y : array_like, shape (Q, 3)
        Fixes, m.
    fix_t : array_like, shape (Q,)
        Fix time stamps, s, strictly increasing, the first at or before ``step_t[0]``.
    step_t : array_like, shape (K,)
        Control instants t_k, s.
    T_M, t_d_hat : float
        Nominal localizer period and estimated control delay, s.
    horizon : float
        Largest look-ahead, s (:data:`HORIZON`).

    Returns
    -------
    dict
        ``r_hat``, ``v``, ``a`` (K, 3) in m, m/s, m/s^2; ``T_A`` (K,) s; ``fix`` (K,) the index
        of the fix each step used.
    """
    check_choice("mode", mode, MODES)
    check_positive("T_M", T_M, "s")
    horizon = check_positive("horizon", horizon, "s", allow_infinite=True)
    fix_y = np.asarray(fix_y, dtype=float).reshape(-1, 3)
    fix_t = np.asarray(fix_t, dtype=float).reshape(-1)
    step_t = np.asarray(step_t, dtype=float).reshape(-1)
    v_q, a_q = observe_run(mode, fix_y, fix_t, T_M)
    idx, T_A = fixes_in_use(fix_t, step_t, t_d_hat, horizon)
    y, v, a = fix_y[idx], v_q[idx], a_q[idx]
    return {"r_hat": extrapolate(mode, y, v, a, T_A), "v": v, "a": a, "T_A": T_A, "fix": idx}
