"""The controller, one control step at a time: the Python twin of the FMU's ``model.c``.

Each evaluation at a control instant t runs, in the FMU's order:

1. fix screening (:mod:`~ris_predictive_control.controller.fixes`): inputs that changed since
   the last evaluation are screened and, if accepted, go to the estimator (observer or filter);
2. prediction: r_hat for t + t_hat_d from the newest accepted fix (eq. ta, capped at
   ``horizon``); before the first fix every cell is set to the voltage of phase 0;
3. a prediction outside +/- MAX_COORDINATE (or with a standard deviation that is not finite) is
   not used: the outputs hold the last setting;
4. beamformer and LUT: the phase of every cell for r_hat and its voltage;
5. ``valid``: the inputs are the newest accepted fix and the look-ahead was not capped.

A rejected fix, a capped look-ahead and a held prediction are logged as a warning once, when
they start, like the FMU's Warning status (docs/reliability.md); :attr:`RISController.warning`
holds that message for the step. The outputs are bit-identical to the FMU's for every input
sequence (tests/fmu/test_fmu_vectors.py and the C harness check shared test vectors).

>>> c = RISController("ops", M=2, N=2)
>>> c.step(0.0, [10.0, 50.0, -30.0], 0.0).valid
True
>>> c.step(0.001, [10.0, 50.0, -30.0], 0.5).warning
"t = 0.001 s: fix rejected: y_time is after the FMU's current time"
"""

import logging

import numpy as np

from ..physics import constants as k
from ..physics.checks import check_choice, check_positive, check_vector
from ..physics.geometry import RISGeometry, distances
from .beamformer import phases
from .fixes import FixRules, FixScreen, FixVerdict, take_fix
from .kalman import KALMAN_MODES, KalmanPredictor, current_options
from .lut import PhaseLUT
from .observer import MODES
from .predictor import ObserverPredictor

CONTROLLER_MODES = MODES + KALMAN_MODES
log = logging.getLogger(__name__)


class RISController:
    """Observer-predictor -> beamformer -> LUT with the FMU's fix screening and fallbacks.

    Parameters
    ----------
    mode : str
        'naive', 'ops', 'opa' or a Kalman predictor of
        :mod:`~ris_predictive_control.controller.kalman` (all of them modes of the FMU).
    T_M : float
        Nominal localizer period, s.
    t_d_hat : float
        Estimated control delay, s (tunable: may be changed between steps).
    M, N : int
        RIS rows and columns.
    frequency : float
        Carrier frequency, Hz.
    r_tx : sequence of 3 floats
        BS position, m.
    normal, axis_m, axis_n : sequence of 3 floats
        RIS orientation.
    lut : PhaseLUT, optional
        Phase-to-voltage table (default: the shipped one).
    horizon : float
        Largest look-ahead, s (tunable).
    outlier_gate : float
        A fix farther than this from its prediction is rejected, m (tunable; 0: off).
    sigma_n : float
        Localizer noise standard deviation, m (the Kalman modes' R; every mode's ``r_hat_std``).
    kalman : KalmanOptions, optional
        Tuning of the Kalman modes (and ``v_prior`` of naive's ``r_hat_std``); default:
        :func:`~ris_predictive_control.controller.kalman.current_options`.

    Attributes (the FMU's outputs after :meth:`step`)
    -------------------------------------------------
    r_hat : ndarray (3,)
        Position the setting is computed for, m.
    r_hat_std : ndarray (3,)
        Its standard deviation per axis, m (docs/fmu.md).
    v_hat, a_hat : ndarray (3,)
        The estimator's velocity (m/s) and acceleration (m/s^2).
    T_A : float
        Look-ahead, s.
    V : ndarray (M*N,)
        Varactor voltages, V.
    valid : bool
        The outputs are the normal prediction from the inputs as set.
    capped : bool
        The look-ahead was capped at ``horizon``.
    verdict : FixVerdict
        What the screening made of the inputs at the last step.
    warning : str or None
        The warning of the last step (a rejected fix, a capped look-ahead, a held prediction).
    """

    def __init__(self, mode=k.DEFAULT_MODE, T_M=k.T_M, t_d_hat=k.T_D, M=k.RIS_M, N=k.RIS_N,
                 frequency=k.FREQUENCY, r_tx=k.R_TX, normal=k.RIS_NORMAL, axis_m=k.RIS_AXIS_M,
                 axis_n=k.RIS_AXIS_N, lut=None, horizon=k.HORIZON, outlier_gate=k.OUTLIER_GATE,
                 sigma_n=k.SIGMA_N, kalman=None):
        self.mode = check_choice("mode", mode, CONTROLLER_MODES)
        self.T_M = check_positive("T_M", T_M, "s")
        self.t_d_hat = check_positive("t_d_hat", t_d_hat, "s", allow_zero=True)
        self.horizon = check_positive("horizon", horizon, "s")
        self.outlier_gate = check_positive("outlier_gate", outlier_gate, "m", allow_zero=True)
        self.sigma_n = check_positive("sigma_n", sigma_n, "m", allow_zero=True)
        self.kalman = kalman if kalman is not None else current_options()
        self.geometry = RISGeometry(M, N, frequency, normal, axis_m, axis_n)
        self.r_tx = check_vector("r_tx", r_tx, "m", k.MAX_COORDINATE)
        self.lut = lut if lut is not None else PhaseLUT.default()
        self._tx_distances = distances(self.geometry.cells, self.r_tx)
        if self.horizon < self.T_M:
            log.warning("horizon = %g s is shorter than T_M = %g s: the look-ahead will be "
                        "capped (valid = false) between regular fixes.", self.horizon, self.T_M)
        self.reset()

    def _new_estimator(self):
        if self.mode in MODES:
            return ObserverPredictor(self.mode, self.T_M, self.t_d_hat, self.horizon,
                                     self.sigma_n, self.kalman.v_prior)
        return KalmanPredictor(self.mode, self.T_M, self.t_d_hat, self.sigma_n, self.kalman,
                               self.horizon)

    def reset(self):
        """Back to the start of a run: no fix, the fallback setting (the FMU's reset)."""
        self.estimator = self._new_estimator()
        self._screen = FixScreen()
        self._inputs = None
        self._held = False
        self.verdict = FixVerdict.UNCHANGED
        self.warning = None
        self._fallback()

    def _fallback(self):
        """Before the first accepted fix: every cell at the voltage of phase 0."""
        self.r_hat, self.r_hat_std, self.T_A, self.capped = np.zeros(3), np.zeros(3), 0.0, False
        self.V = self.lut.voltage(np.zeros(self.geometry.size))
        self.valid = False

    @property
    def v_hat(self):
        """Velocity estimate, m/s, shape (3,)."""
        return np.array(self.estimator.v, dtype=float)

    @property
    def a_hat(self):
        """Acceleration estimate, m/s^2, shape (3,)."""
        return np.array(self.estimator.a, dtype=float)

    def step(self, t, y=None, y_time=None):
        """Set the inputs (when given) and evaluate the outputs at the control instant ``t``.

        Parameters
        ----------
        t : float
            Current time, s.
        y : sequence of 3 floats, optional
            The localizer's latest fix, m; with ``y_time``, its time stamp in s. Left out, the
            inputs keep the values set last (none: no fix yet).

        Returns
        -------
        RISController
            ``self``, whose attributes hold the outputs.
        """
        if (y is None) != (y_time is None):
            raise ValueError("give y and y_time together, or neither")
        if y is not None:
            self._inputs = (np.array(y, dtype=float).reshape(3), float(y_time))
        self.warning = None
        self.verdict = FixVerdict.UNCHANGED
        if self._inputs is not None:
            self._screen_inputs(float(t))
        self._compute_outputs(float(t))
        return self

    def _warn(self, message):
        self.warning = message
        log.warning(message)

    def _screen_inputs(self, t):
        rules = FixRules(self.T_M, self.horizon, self.outlier_gate)
        y, y_time = self._inputs
        self.verdict, self.estimator = take_fix(self._screen, self.estimator, rules, y, y_time, t)
        if self.verdict.rejected:
            detail = ""
            if self.verdict is FixVerdict.OUTLIER:
                detail = (f" ({self._screen.residual:.6g} m > outlier_gate = "
                          f"{self.outlier_gate:g} m)")
            elif self.verdict is FixVerdict.OUT_OF_RANGE:
                detail = f" (+/- {k.MAX_COORDINATE:g} m)"
            self._warn(f"t = {t:.17g} s: fix rejected: {self.verdict.value}{detail}")

    def _compute_outputs(self, t):
        if self.estimator.q < 0:
            self._fallback()
            return
        was_capped, was_valid = self.capped, self.valid
        est = self.estimator
        est.t_d_hat, est.horizon = self.t_d_hat, self.horizon     # both are tunable
        with np.errstate(over="ignore", invalid="ignore"):    # a diverging prediction is held
            r_hat = est.predict(t)
        if not (np.all(np.abs(r_hat) <= k.MAX_COORDINATE) and np.isfinite(est.T_A)
                and np.all(np.isfinite(est.r_hat_std))):
            if not self._held:
                self._warn(f"t = {t:.17g} s: the prediction is outside +/- "
                           f"{k.MAX_COORDINATE:g} m or its standard deviation is not finite; "
                           "the outputs hold the last setting")
            self._held, self.valid = True, False
            return
        self._held = False
        self.r_hat, self.T_A, self.capped = np.array(r_hat, dtype=float), est.T_A, est.capped
        self.r_hat_std = np.array(est.r_hat_std, dtype=float)
        self.V = self.lut.voltage(phases(self.geometry, self.r_tx, self.r_hat,
                                         self._tx_distances))
        self.valid = self._screen.input_is_fix and not self.capped
        if self.capped and not was_capped:
            self._warn(f"t = {t:.17g} s: no new fix since y_time = {est.newest[1]:.17g} s; the "
                       f"look-ahead is capped at horizon = {self.horizon:g} s")
        elif self.valid and not was_valid:
            log.debug("t = %.17g s: valid (the outputs extrapolate the fix at %.17g s).", t,
                      est.newest[1])
