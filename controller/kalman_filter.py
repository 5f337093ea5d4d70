"""One Kalman filter of the reference predictors: a constant-velocity (CV) or constant-acceleration
(CA) motion model on the state x = [p (3), v (3), a (3)] (m, m/s, m/s^2).

F(h) = kron(F1(h), I3), H = [I3 0 0], Q(h) = q kron(Q1(h), I3) (the white-noise integral over
the interval h), R = r I3. The filter is filterpy's ``KalmanFilter`` (its update is the Joseph
form P = (I - KH) P (I - KH)' + K R K'), with two changes that the FMU's ``kalman_filter.c``
makes too:

* P is made exactly symmetric, (P + P') / 2, after every predict and update, so that rounding
  cannot build up an asymmetry over a long run;
* the log-likelihood of the innovation e ~ N(0, S) is computed from the Cholesky factor of S:
  filterpy's ``logpdf`` pseudo-inverts an S whose eigenvalues spread over more than ~1e9 and then
  returns another number; our S = H P H' + R is never singular (R >= r_floor^2 I).

Every matrix here keeps the per-axis (Kronecker) structure for CV and CA alone; only the IMM's
mixing (:mod:`~ris_predictive_control.controller.imm`) couples the axes.
"""

import functools

import numpy as np

DIM = 9
MEASUREMENT = np.hstack([np.eye(3), np.zeros((3, 6))])
LOG_TWO_PI = float(np.log(2.0 * np.pi))


def transition(h, model="ca"):
    """F (9, 9) over an interval ``h`` s: CA, or CV with the acceleration state reset to 0."""
    f1 = np.array([[1.0, h, 0.5 * h * h], [0.0, 1.0, h], [0.0, 0.0, 1.0]])
    if model == "cv":
        f1 = np.array([[1.0, h, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]])
    return np.kron(f1, np.eye(3))


def process_noise(h, density, model="ca"):
    """Q (9, 9) over ``h`` s: white-noise jerk (CA, density m^2/s^5) or white-noise
    acceleration (CV, density m^2/s^3), the exact integrals over the interval."""
    if model == "cv":
        q1 = np.array([[h ** 3 / 3, h ** 2 / 2, 0.0], [h ** 2 / 2, h, 0.0], [0.0, 0.0, 0.0]])
    else:
        q1 = np.array([[h ** 5 / 20, h ** 4 / 8, h ** 3 / 6],
                       [h ** 4 / 8, h ** 3 / 3, h ** 2 / 2],
                       [h ** 3 / 6, h ** 2 / 2, h]])
    return density * np.kron(q1, np.eye(3))


def position_noise(h, density, model="ca"):
    """The position variance the process noise adds over ``h`` s, m^2 (Q's first element)."""
    return density * (h ** 3 / 3 if model == "cv" else h ** 5 / 20)


def extrapolation(dt):
    """G (3, 9) = H F_CA(dt): the position ``dt`` s after the state, G x = p + v dt + a dt^2 / 2."""
    return np.kron(np.array([[1.0, dt, 0.5 * dt * dt]]), np.eye(3))


def gaussian_log_likelihood(e, S):
    """log N(e; 0, S) for a 3-vector ``e`` and a positive definite S (3, 3), from its Cholesky
    factor L: -(3 log 2 pi + 2 sum log L_ii + |L^-1 e|^2) / 2."""
    L = np.linalg.cholesky(S)
    z = np.linalg.solve(L, np.asarray(e, dtype=float).reshape(3))
    return -0.5 * (3.0 * LOG_TWO_PI + 2.0 * float(np.sum(np.log(np.diag(L)))) + float(z @ z))


@functools.lru_cache(maxsize=None)
def symmetric_filter_class():
    """filterpy's ``KalmanFilter`` with P symmetrised after each step and the exact
    log-likelihood. Built on first use: importing filterpy.kalman imports scipy.stats (about
    0.7 s), which a run without a Kalman mode (the main job) should not pay."""
    from filterpy.kalman import KalmanFilter

    class SymmetricKalmanFilter(KalmanFilter):
        def predict(self, u=None, B=None, F=None, Q=None):
            super().predict(u, B, F, Q)
            self.P = 0.5 * (self.P + self.P.T)

        def update(self, z, R=None, H=None):
            super().update(z, R, H)
            self.P = 0.5 * (self.P + self.P.T)

        @property
        def log_likelihood(self):
            """log-likelihood of the last measurement's innovation."""
            if self._log_likelihood is None:
                self._log_likelihood = gaussian_log_likelihood(self.y, self.S)
            return self._log_likelihood

    return SymmetricKalmanFilter


class MotionFilter:
    """One filter of model ``'cv'`` or ``'ca'`` with process-noise density ``density``.

    Parameters
    ----------
    model : {'cv', 'ca'}
    density : float
        q, m^2/s^3 (CV) or m^2/s^5 (CA).
    r_var : float
        R's diagonal, m^2.
    v_prior, a_prior : float
        Prior standard deviations at the first fix (the acceleration's is 0 for CV).
    """

    def __init__(self, model, density, r_var, v_prior, a_prior):
        self.model, self.density = model, density
        kf = symmetric_filter_class()(dim_x=DIM, dim_z=3)
        kf.H = MEASUREMENT.copy()
        kf.R = r_var * np.eye(3)
        self.kf = kf
        self.a_var = a_prior ** 2 if model == "ca" else 0.0
        self.v_var = v_prior ** 2

    @property
    def x(self):
        """State estimate (9,)."""
        return self.kf.x[:, 0]

    def start(self, y):
        """x = [y, 0, 0], P = diag(R, v_prior^2 I, a_prior^2 I)."""
        self.kf.x = np.concatenate([y, np.zeros(6)])[:, None]
        self.kf.P = np.diag(np.repeat([self.kf.R[0, 0], self.v_var, self.a_var], 3))

    def set_interval(self, h):
        """F and Q for the next predict over ``h`` s."""
        self.kf.F = transition(h, self.model)
        self.kf.Q = process_noise(h, self.density, self.model)

    def step(self, y, h):
        """Predict over ``h`` s and update with the fix ``y`` (3,)."""
        self.set_interval(h)
        self.kf.predict()
        self.kf.update(y[:, None])

    def position_moments(self, dt):
        """(mean (3,), variance (3,)) of the position ``dt`` s after the newest fix: G x and the
        diagonal of G P G' plus the process noise over dt."""
        G = extrapolation(dt)
        var = np.einsum("ij,jk,ik->i", G, self.kf.P, G) + position_noise(dt, self.density,
                                                                          self.model)
        return G @ self.x, var

    def is_finite(self):
        """True when x and P are finite."""
        return bool(np.all(np.isfinite(self.kf.x)) and np.all(np.isfinite(self.kf.P)))


def mixture_std(filters, weights, mean, dt):
    """Per-axis standard deviation of a weighted mixture of the filters' position predictions
    ``dt`` s ahead, about ``mean`` (3,): sqrt(sum_i w_i (var_i + (r_i - mean)^2)), m."""
    var = np.zeros(3)
    for w, f in zip(weights, filters):
        r, v = f.position_moments(dt)
        d = r - mean
        var += w * (v + d * d)
    return np.sqrt(var)
