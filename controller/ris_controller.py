"""The controller, one control step at a time: the Python twin of the FMU's ``model.c``.

Each evaluation at a control instant t runs, in the FMU's order:

1. fix screening (:mod:`~ris_predictive_control.controller.fixes`): each UE's inputs that
   changed since the last evaluation are screened and, if accepted, go to that UE's estimator
   (observer or filter);
2. schedule (:mod:`~ris_predictive_control.controller.schedule`): the UE the setting is for;
   only its estimator predicts and the later stages run for it;
3. prediction: r_hat for t + t_hat_d from the newest accepted fix (eq. ta, capped at
   ``horizon``); before the first fix every cell is set to the voltage of phase 0;
4. a prediction outside +/- MAX_COORDINATE (or with a standard deviation that is not finite) is
   not used: the outputs hold the last setting;
5. beamformer and LUT: the phase of every cell for r_hat and its voltage;
6. ``valid``: the inputs are the newest accepted fix and the look-ahead was not capped.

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
from ..physics.checks import check_choice, check_count, check_positive, check_vector
from ..physics.geometry import RISGeometry, distances
from .beamformer import phases
from .fixes import FixRules, FixScreen, FixVerdict, take_fix
from .kalman import KALMAN_MODES, KalmanPredictor, current_options
from .lut import PhaseLUT
from .observer import MODES
from .predictor import ObserverPredictor
from .schedule import served_ue

CONTROLLER_MODES = MODES + KALMAN_MODES
log = logging.getLogger(__name__)


class _Track:
    """One UE's inputs as set last, its fix screen and its estimator."""

    def __init__(self, estimator):
        self.estimator, self.screen, self.inputs = estimator, FixScreen(), None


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
    K : int
        Number of UEs served by TDMA (1..MAX_UES), each with its own fix screen and estimator.
    slot : float
        Slot length of the round-robin schedule, s (tunable).
    switch_ahead : bool
        Prepare the setting for the UE scheduled at t + t_hat_d (True) or at t (False: the
        naive switch) (tunable; :mod:`~ris_predictive_control.controller.schedule`).

    Attributes (the FMU's outputs after :meth:`step`, all for the served UE)
    ------------------------------------------------------------------------
    ue_served : int
        The UE (1..K) the setting is for.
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
                 sigma_n=k.SIGMA_N, kalman=None, K=1, slot=k.SLOT, switch_ahead=True):
        self.mode = check_choice("mode", mode, CONTROLLER_MODES)
        self.K = check_count("K", K, k.MAX_UES)
        self.slot = check_positive("slot", slot, "s")
        self.switch_ahead = bool(switch_ahead)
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
        self.tracks = [_Track(self._new_estimator()) for _ in range(self.K)]
        self.ue, self.ue_served = 0, 1
        self._ue_warned = None
        self._held = False
        self.verdict = FixVerdict.UNCHANGED
        self.warning = None
        self._fallback()

    @property
    def estimator(self):
        """The served UE's observer or filter."""
        return self.tracks[self.ue_served - 1].estimator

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

    def step(self, t, y=None, y_time=None, ue=None):
        """Set the inputs (when given) and evaluate the outputs at the control instant ``t``.

        Parameters
        ----------
        t : float
            Current time, s.
        y : array_like (3,) or (K, 3), optional
            The localizer's latest fix of every UE, m (one row per UE); with ``y_time``
            (scalar or (K,)), their time stamps in s. Left out, the inputs keep the values set
            last (none: no fix yet).
        ue : int, optional
            The UE the setting is for (1..K), or 0: the round-robin schedule decides
            (:func:`~ris_predictive_control.controller.schedule.served_ue`). Left out, the
            value set last (at first 0).

        Returns
        -------
        RISController
            ``self``, whose attributes hold the outputs.
        """
        if (y is None) != (y_time is None):
            raise ValueError("give y and y_time together, or neither")
        if y is not None:
            y = np.array(y, dtype=float).reshape(self.K, 3)
            y_time = np.array(y_time, dtype=float).reshape(self.K)
            for track, fix_y, fix_t in zip(self.tracks, y, y_time):
                track.inputs = (fix_y, float(fix_t))
        self.warning = None
        self.verdict = FixVerdict.UNCHANGED
        t = float(t)
        for number, track in enumerate(self.tracks, start=1):
            if track.inputs is not None:
                self._screen_inputs(t, track, number)
        if ue is not None:
            self.ue = int(ue)
        self._schedule(t)
        self._compute_outputs(t)
        return self

    def _warn(self, message):
        self.warning = message
        log.warning(message)

    def _screen_inputs(self, t, track, number):
        rules = FixRules(self.T_M, self.horizon, self.outlier_gate)
        y, y_time = track.inputs
        verdict, track.estimator = take_fix(track.screen, track.estimator, rules, y, y_time, t)
        if verdict is not FixVerdict.UNCHANGED:
            self.verdict = verdict
        if verdict.rejected:
            detail = ""
            if verdict is FixVerdict.OUTLIER:
                detail = (f" ({track.screen.residual:.6g} m > outlier_gate = "
                          f"{self.outlier_gate:g} m)")
            elif verdict is FixVerdict.OUT_OF_RANGE:
                detail = f" (+/- {k.MAX_COORDINATE:g} m)"
            who = f"UE {number}: " if self.K > 1 else ""
            self._warn(f"t = {t:.17g} s: {who}fix rejected: {verdict.value}{detail}")

    def _schedule(self, t):
        """The served UE; a ``ue`` outside 0..K is warned about once and ignored."""
        if not 0 <= self.ue <= self.K:
            if self._ue_warned != self.ue:
                self._warn(f"t = {t:.17g} s: ue = {self.ue} is not in 0..{self.K}; the "
                           "round-robin schedule is used")
            self._ue_warned = self.ue
        else:
            self._ue_warned = None
        self.ue_served = served_ue(t, self.K, self.slot, self.t_d_hat, self.switch_ahead,
                                   self.ue)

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
        self.valid = self.tracks[self.ue_served - 1].screen.input_is_fix and not self.capped
        if self.capped and not was_capped:
            self._warn(f"t = {t:.17g} s: no new fix since y_time = {est.newest[1]:.17g} s; the "
                       f"look-ahead is capped at horizon = {self.horizon:g} s")
        elif self.valid and not was_valid:
            log.debug("t = %.17g s: valid (the outputs extrapolate the fix at %.17g s).", t,
                      est.newest[1])
