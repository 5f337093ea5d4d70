"""Reference predictors: Kalman filters on the fixes, beside the paper's naive / OPS / OPA.

Every mode filters the fixes y[q] (taken at t_q) into a kinematic state and then predicts like
OPS / OPA, at every control step from the newest fix, with the same look-ahead
T_A = (t_k - t_q) + t_hat_d (eq. ta):

    r_hat[k] = H F(T_A) x_q = p_q + v_q T_A + a_q T_A^2 / 2,

T_A capped at ``horizon`` like OPS / OPA (:func:`controller.predictor.cap_look_ahead`).

State (9,): x = [p (3), v (3), a (3)] in m, m/s, m/s^2; F(h) = kron(F1(h), I3), H = [I3 0 0].
The filters are filterpy ``KalmanFilter`` objects whose F, H and Q are built in
:mod:`~ris_predictive_control.controller.kalman_filter` (filterpy 2.0.0's ``kinematic_kf`` builds
a wrong H for dim 3), updated in the Joseph form and symmetrised after every step; each filter
step uses the actual interval h = t_q - t_{q-1} between the fixes' time stamps. The IMM is in
:mod:`~ris_predictive_control.controller.imm`, the bank in
:mod:`~ris_predictive_control.controller.adaptive`. The FMU runs the same models in C
(``kalman.c``, ``kalman_filter.c``, ``imm.c``, ``adaptive.c`` of ``fmu_src/RISController``).

Modes (:data:`KALMAN_MODES`):

* ``kf-cv`` - constant velocity (CV, the acceleration state held at 0), white-noise acceleration
  of spectral density q_cv = q_scale a_ref^2 T_M (m^2/s^3), a_ref = 6 m/s^2.
* ``kf-ca`` - constant acceleration (CA), white-noise jerk of spectral density
  q_ca = q_scale j_ref^2 T_M (m^2/s^5), j_ref = 20 m/s^3.
* ``imm`` - filterpy ``IMMEstimator`` of those two, CV embedded in the 9-state CA space,
  staying probability 0.95 per fix, starting at 50 / 50.
* ``adaptive`` - a bank of independent filters: kf-cv and kf-ca plus CV filters at
  a_ref in ``cv_ladder`` and CA filters at j_ref in ``ca_ladder`` (0.03 to 10 times the default
  levels). Each filter's weight is its prior (``anchor`` = 0.8 on the two defaults, 85 / 15
  between them; 0.2 shared by the ladder) times exp(score), score the log-likelihood of its
  innovations with forgetting factor ``forget`` = 0.9 per fix. The prediction is the weighted
  mean state. When the fixes are precise the likelihood quickly picks the filter whose process
  noise fits the motion (a racing drone needs ten times the default jerk, a car a tenth); when
  they are noisy the evidence stays weak and the bank falls back on its prior, i.e. mostly on
  kf-cv, the best single filter at high noise.

Reference levels of the Q rule: the white noise of the highest modelled derivative with density
(reference level)^2 x T_M, i.e. a random change of about the reference level per fix period;
the defaults were set on tuning runs (seeds not used by any study) over UE1-UE4 and
sigma_n = 0.1-20 m. Measurement noise R = max(sigma_n, r_floor)^2 I3 (r_floor = 1 mm: a
noiseless localizer is treated as a 1 mm one, which keeps S invertible and costs nothing
measurable). The first fix initialises x = [y[0], 0, 0] with P = diag(R, v_prior^2 I3,
a_prior^2 I3) (10 m/s, 3 m/s^2): before the second fix every mode holds y[0], like the paper's
observers (docs/physics.md section 5), and the prior damps the noisy two- and three-point
estimates of the first fixes.

:class:`KalmanOptions` holds every default; :func:`options` overrides them for a block of code (a
study's ``kalman.*`` parameters use it).
"""

import contextlib
import contextvars
import dataclasses
from dataclasses import dataclass

import numpy as np

from ..physics import constants as k
from ..physics.checks import check_choice, check_positive
from ..physics.constants import HORIZON
from .adaptive import FilterBank, prior_weights
from .imm import IMM
from .kalman_filter import DIM, MotionFilter, extrapolation, mixture_std
from .predictor import Predictor, fixes_in_use

KALMAN_MODES = ("kf-cv", "kf-ca", "imm", "adaptive")


@dataclass(frozen=True)
class KalmanOptions:
    """Tuning of the reference predictors (SI units).

    Attributes
    ----------
    q_scale : float
        Multiplies every process-noise density (the sensitivity study varies it).
    a_ref : float
        CV reference acceleration, m/s^2: q_cv = q_scale a_ref^2 T_M.
    j_ref : float
        CA reference jerk, m/s^3: q_ca = q_scale j_ref^2 T_M.
    v_prior, a_prior : float
        Prior standard deviation of the velocity (m/s) and acceleration (m/s^2) at the first fix.
    r_floor : float
        Floor of the measurement-noise standard deviation, m.
    imm_stay : float
        IMM probability of staying in a model from one fix to the next.
    cv_ladder, ca_ladder : tuple of float
        ``adaptive``: reference accelerations (m/s^2) of its CV filters and reference jerks
        (m/s^3) of its CA filters (densities as above, times q_scale).
    forget : float
        ``adaptive``: weight of the older log-likelihoods per fix (0: only the newest, 1: all).
    anchor, anchor_cv : float
        ``adaptive``: prior probability of the two default filters (kf-cv and kf-ca) together,
        and the share of it that goes to kf-cv; the ladder's filters share the rest equally.
    """

    q_scale: float = k.Q_SCALE
    a_ref: float = k.A_REF
    j_ref: float = k.J_REF
    v_prior: float = k.V_PRIOR
    a_prior: float = k.A_PRIOR
    r_floor: float = k.R_FLOOR
    imm_stay: float = k.IMM_STAY
    cv_ladder: tuple = k.CV_LADDER
    ca_ladder: tuple = k.CA_LADDER
    forget: float = k.FORGET
    anchor: float = k.ANCHOR
    anchor_cv: float = k.ANCHOR_CV

    def __post_init__(self):
        for name in ("q_scale", "a_ref", "j_ref", "v_prior", "a_prior"):
            check_positive(f"Kalman option {name}", getattr(self, name), allow_zero=True)
        check_positive("Kalman option r_floor", self.r_floor, "m")
        if not 0.0 < self.imm_stay < 1.0:
            raise ValueError(f"Kalman option imm_stay must lie in (0, 1), got {self.imm_stay!r}")
        for name in ("forget", "anchor", "anchor_cv"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and 0.0 <= value <= 1.0):
                raise ValueError(f"Kalman option {name} must lie in [0, 1], got {value!r}")
        for name in ("cv_ladder", "ca_ladder"):
            value = getattr(self, name)
            ladder = tuple(check_positive(f"Kalman option {name}", x, allow_zero=True)
                           for x in np.atleast_1d(value).tolist())
            object.__setattr__(self, name, ladder)


OPTION_NAMES = tuple(f.name for f in dataclasses.fields(KalmanOptions))
_current = contextvars.ContextVar("kalman_options", default=KalmanOptions())


def current_options():
    """The :class:`KalmanOptions` in force (defaults unless inside :func:`options`)."""
    return _current.get()


@contextlib.contextmanager
def options(**overrides):
    """Context manager: run the enclosed code with some :class:`KalmanOptions` replaced.

    >>> with options(q_scale=10.0):
    ...     current_options().q_scale
    10.0
    """
    unknown = set(overrides) - set(OPTION_NAMES)
    if unknown:
        raise ValueError(f"unknown Kalman option(s) {', '.join(sorted(unknown))}; expected "
                         f"{', '.join(OPTION_NAMES)}")
    token = _current.set(dataclasses.replace(_current.get(), **overrides))
    try:
        yield _current.get()
    finally:
        _current.reset(token)


def densities(T_M, opts):
    """(q_cv m^2/s^3, q_ca m^2/s^5): the default process-noise densities of the Q rule."""
    return (opts.q_scale * opts.a_ref ** 2 * T_M, opts.q_scale * opts.j_ref ** 2 * T_M)


def measurement_variance(sigma_n, opts):
    """R's diagonal, m^2: max(sigma_n, r_floor)^2."""
    return max(float(sigma_n), opts.r_floor) ** 2


def extrapolate_state(x, T_A):
    """H F(T_A) x: position predicted ``T_A`` s after the state ``x`` (..., 9) -> (..., 3) m."""
    x = np.asarray(x, dtype=float)
    ta = np.asarray(T_A, dtype=float)
    if ta.ndim == x.ndim - 1:
        ta = ta[..., None]
    return x[..., 0:3] + x[..., 3:6] * ta + 0.5 * x[..., 6:9] * ta * ta


def bank_filters(mode, T_M, sigma_n, opts):
    """The filters of a mode, in the FMU's order: kf-cv / kf-ca one, imm (CV, CA), adaptive
    (CV, CA, then the CV ladder and the CA ladder without the default levels)."""
    r_var = measurement_variance(sigma_n, opts)
    q_cv, q_ca = densities(T_M, opts)

    def make(model, density):
        return MotionFilter(model, density, r_var, opts.v_prior, opts.a_prior)

    if mode == "kf-cv":
        return [make("cv", q_cv)]
    if mode == "kf-ca":
        return [make("ca", q_ca)]
    defaults = [make("cv", q_cv), make("ca", q_ca)]
    if mode == "imm":
        return defaults
    return (defaults + [make("cv", opts.q_scale * a * a * T_M) for a in opts.cv_ladder
                        if a != opts.a_ref]
            + [make("ca", opts.q_scale * j * j * T_M) for j in opts.ca_ladder if j != opts.j_ref])


class KalmanPredictor(Predictor):
    """Step-by-step Kalman predictor, driven like
    :class:`~ris_predictive_control.controller.predictor.ObserverPredictor`.

    Parameters
    ----------
    mode : {'kf-cv', 'kf-ca', 'imm', 'adaptive'}
    T_M : float
        Nominal localizer period, s (sets the default Q, see :class:`KalmanOptions`).
    t_d_hat : float
        Estimated control delay, s.
    sigma_n : float
        Localizer noise standard deviation, m (R = max(sigma_n, r_floor)^2 I).
    opts : KalmanOptions, optional
        Default: :func:`current_options`.
    horizon : float
        Largest look-ahead, s (as OPS / OPA: :data:`controller.constants.HORIZON`).

    Attributes
    ----------
    x : ndarray (9,)
        State estimate at the newest fix [p, v, a].
    v, a : ndarray (3,)
        Its velocity (m/s) and acceleration (m/s^2).
    T_A : float
        Look-ahead of the last :meth:`predict`, s.
    r_hat, r_hat_std : ndarray (3,)
        Last prediction and its standard deviation per axis (:meth:`std_after`), m.
    q : int
        Index of the newest fix (-1 before the first).
    weights : ndarray
        ``imm``: model probabilities (CV, CA); ``adaptive``: the bank's weights; else [1].
    """

    def __init__(self, mode, T_M, t_d_hat, sigma_n, opts=None, horizon=HORIZON):
        self.mode = check_choice("Kalman mode", mode, KALMAN_MODES)
        self.T_M = check_positive("T_M", T_M, "s")
        self.t_d_hat = float(t_d_hat)
        self.horizon = check_positive("horizon", horizon, "s", allow_infinite=True)
        self.opts = opts if opts is not None else current_options()
        self._filters = bank_filters(mode, self.T_M, sigma_n, self.opts)
        # the IMM mixes started filters, so it is built at the first fix
        self._mixer = None if mode == "imm" else FilterBank(self._filters, self._prior(),
                                                            self.opts.forget)
        self.weights = np.full(2, 0.5) if mode == "imm" else self._mixer.weights
        self.q = -1
        self.t = None
        self.y = None
        self.capped = False
        self.x = np.zeros(DIM)
        self.T_A = 0.0
        self.r_hat = np.zeros(3)
        self.r_hat_std = np.zeros(3)

    def _prior(self):
        if self.mode != "adaptive":
            return None
        return prior_weights(len(self._filters), self.opts.anchor, self.opts.anchor_cv)

    @property
    def v(self):
        """Velocity estimate, m/s, shape (3,)."""
        return self.x[3:6]

    @property
    def a(self):
        """Acceleration estimate, m/s^2, shape (3,)."""
        return self.x[6:9]

    def update(self, y, t_q):
        """New fix ``y`` (3,) m taken at ``t_q`` s."""
        y = np.asarray(y, dtype=float).reshape(3)
        t_q = float(t_q)
        if self.q >= 0 and not t_q > self.t:
            raise ValueError(f"fix time stamps must increase: {t_q} s after {self.t} s")
        if self.q < 0:
            for f in self._filters:
                f.start(y)
            if self.mode == "imm":
                self._mixer = IMM(self._filters, self.opts.imm_stay)
            self.x = self._filters[0].x.copy()        # every filter holds [y[0], 0, 0]
        else:
            self._mixer.step(y, t_q - self.t)
            self.weights = self._mixer.weights
            self.x = self._mixer.x
        self.q += 1
        self.t, self.y = t_q, y
        return self.x

    @property
    def newest(self):
        """The newest fix and its time stamp: (y (3,) m, t s)."""
        return self.y, self.t

    def position_after(self, dt):
        """Position predicted ``dt`` s after the newest fix (no cap), m, shape (3,)."""
        return extrapolate_state(self.x, dt)

    def std_after(self, dt):
        """Standard deviation per axis of the position predicted ``dt`` s after the newest fix,
        m: the filters' covariance propagated over dt plus the process noise over dt, mixed with
        the weights (docs/fmu.md, ``r_hat_std``)."""
        return mixture_std(self._filters, self.weights, extrapolation(dt) @ self.x, dt)

    def estimates_finite(self):
        """True when the state estimate and every covariance are finite."""
        return bool(np.all(np.isfinite(self.x)) and all(f.is_finite() for f in self._filters))


def filter_fixes(mode, fix_y, fix_t, T_M, sigma_n, opts=None):
    """Run a Kalman mode over all fixes: the state after each fix, shape (Q, 9)."""
    kp = KalmanPredictor(mode, T_M, 0.0, sigma_n, opts)
    fix_y = np.asarray(fix_y, dtype=float).reshape(-1, 3)
    fix_t = np.asarray(fix_t, dtype=float).reshape(-1)
    if len(fix_t) != len(fix_y):
        raise ValueError(f"fix_y has {len(fix_y)} fixes but fix_t has {len(fix_t)} time stamps")
    return np.array([kp.update(y, t).copy() for y, t in zip(fix_y, fix_t)]).reshape(-1, DIM)


def predict_run(mode, fix_y, fix_t, step_t, T_M, t_d_hat, sigma_n, opts=None, horizon=HORIZON):
    """Kalman predictor over a whole run (the same numbers as :class:`KalmanPredictor`).

    Parameters
    ----------
    mode : {'kf-cv', 'kf-ca', 'imm', 'adaptive'}
    fix_y : array_like, shape (Q, 3)
        Fixes, m.
    fix_t : array_like, shape (Q,)
        Fix time stamps, s, strictly increasing, the first at or before ``step_t[0]``.
    step_t : array_like, shape (K,)
        Control instants t_k, s.
    T_M, t_d_hat : float
        Nominal localizer period and estimated control delay, s.
    sigma_n : float
        Localizer noise standard deviation, m.
    opts : KalmanOptions, optional
    horizon : float
        Largest look-ahead, s.

    Returns
    -------
    dict
        ``r_hat``, ``v``, ``a`` (K, 3) in m, m/s, m/s^2; ``T_A`` (K,) s; ``fix`` (K,) the index
        of the fix each step used; ``x`` (Q, 9) the state after each fix.
    """
    check_choice("Kalman mode", mode, KALMAN_MODES)
    horizon = check_positive("horizon", horizon, "s", allow_infinite=True)
    fix_t = np.asarray(fix_t, dtype=float).reshape(-1)
    step_t = np.asarray(step_t, dtype=float).reshape(-1)
    x_q = filter_fixes(mode, fix_y, fix_t, T_M, sigma_n, opts)
    idx, T_A = fixes_in_use(fix_t, step_t, t_d_hat, horizon)
    x = x_q[idx]
    return {"r_hat": extrapolate_state(x, T_A), "v": x[:, 3:6], "a": x[:, 6:9], "T_A": T_A,
            "fix": idx, "x": x_q}
