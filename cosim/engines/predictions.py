"""Predicted positions of a whole realisation for the study engines: the reference's
:func:`~ris_predictive_control.cosim.engines.reference.predicted_positions`, with the Kalman
modes run in C.

The Kalman modes (kf-cv, kf-ca, imm, adaptive) go through ``risPredictRun`` of the batch kernel
library (``fmu_src/kernels/predict.c``), which runs the controller FMU's own filters over the
fixes (filterpy in Python costs 6-260 ms per realisation; the C run a small fraction of that,
and its ctypes call releases the GIL, so a thread pool runs realisations in parallel). Its
results equal the Python reference to about 1e-9 m, the FMU's own tolerance
(tests/cosim/test_predictions.py). naive, OPS and OPA keep the vectorised Python
(:func:`controller.predictor.predict_run`), already fast.

The C run uses the Kalman options in force (:func:`controller.kalman.current_options`), mapped
to the FMU's parameters by :func:`.kalman_parameters.kalman_parameters`.
Where the FMU's filters cannot run them, the Python reference does, with the same result:
adaptive ladders that do not fit the FMU's bank (5 CV and 5 CA filters; the other modes use
no ladder and stay in C), options the FMU's
``kalmanOptionsProblem`` refuses (none that :class:`~ris_predictive_control.controller.kalman.
KalmanOptions` accepts), step times that are not finite or not in order. Inputs the reference
refuses raise the reference's ValueError (time stamps that do not increase, a first fix after the
first step, fix_y and fix_t of different lengths); fixes that are not finite raise a ValueError
here (the reference carries the NaN into later predictions, on axes where the FMU's per-axis
filters do not; the FMU would reject such a fix).
"""

import ctypes
import functools
from pathlib import Path

import numpy as np

from ...controller.kalman import KALMAN_MODES, current_options
from ...controller.kalman import predict_run as kalman_predict_run
from ...controller.observer import MODE_NUMBERS
from ...controller.predictor import fixes_in_use, predict_run
from ...physics.checks import check_choice, check_positive
from ...physics.constants import CA_LADDER, CV_LADDER
from .kalman_parameters import FMU_LADDER, kalman_parameters

# the batch kernel library (batch.py takes its path from here)
KERNEL_FILE = Path(__file__).parents[1] / "native" / "libris_batch.so"
_P = ctypes.POINTER(ctypes.c_double)
# risPredictRun's return codes (predict.c) -> what went wrong
_ERRORS = {-1: "not a Kalman mode", -2: "Kalman options or T_M refused",
           -3: "fix time stamps not finite or not increasing",
           -4: "a control step before the first fix", -5: "step times not finite or decreasing"}


# risPredictRun's options after sigma_n, in predict.c's order, then the two ladders
_SCALARS = ("q_scale", "a_ref", "j_ref", "v_prior", "a_prior", "r_floor", "imm_stay", "forget",
            "anchor", "anchor_cv")
_OPTION_COUNT = 1 + len(_SCALARS) + 2 * FMU_LADDER


@functools.lru_cache(maxsize=None)
def _predict_run():
    try:
        lib = ctypes.CDLL(str(KERNEL_FILE))
        f = lib.risPredictRun
        count = lib.risPredictOptionCount()
    except (OSError, AttributeError) as exc:
        raise FileNotFoundError(f"batch kernel {KERNEL_FILE} lacks risPredictRun or cannot be "
                                f"loaded ({exc}); build it with `pip install .`") from None
    if count != _OPTION_COUNT:
        raise RuntimeError(f"risPredictRun reads {count} Kalman options, this module passes "
                           f"{_OPTION_COUNT}: rebuild the kernel with `pip install .`")
    f.restype = ctypes.c_int
    f.argtypes = [ctypes.c_int, ctypes.c_double, ctypes.c_double, ctypes.c_double, _P,
                  ctypes.c_long, _P, _P, ctypes.c_long, _P, _P, _P]
    return f


def c_options(sigma_n, opts=None, mode="adaptive"):
    """The options array of ``risPredictRun``: sigma_n, the scalar Kalman options and the two
    ladders (from :func:`.kalman_parameters.kalman_parameters`, the FMU's mapping), or None
    when ``mode`` is adaptive and its ladders do not fit the FMU's bank (the other modes do not
    use the ladders, so they get the default ones)."""
    values = kalman_parameters(opts if opts is not None else current_options())
    if "cv_ladder" not in values:
        if mode == "adaptive":
            return None
        values.update(cv_ladder=CV_LADDER, ca_ladder=CA_LADDER)
    return np.array([sigma_n, *(values[name] for name in _SCALARS), *values["cv_ladder"],
                     *values["ca_ladder"]], dtype=float)


def _inputs(fix_y, fix_t, t):
    """The reference's checks of the inputs, with its messages."""
    fix_y = np.ascontiguousarray(np.asarray(fix_y, dtype=float).reshape(-1, 3))
    fix_t = np.ascontiguousarray(np.asarray(fix_t, dtype=float).reshape(-1))
    t = np.ascontiguousarray(np.asarray(t, dtype=float).reshape(-1))
    if len(fix_t) != len(fix_y):
        raise ValueError(f"fix_y has {len(fix_y)} fixes but fix_t has {len(fix_t)} time stamps")
    later = fix_t[1:] > fix_t[:-1]
    if not later.all():
        q = int(np.flatnonzero(~later)[0]) + 1
        raise ValueError(f"fix time stamps must increase: {fix_t[q]} s after {fix_t[q - 1]} s")
    if not np.isfinite(fix_y).all():
        q = int(np.flatnonzero(~np.isfinite(fix_y).all(axis=1))[0])
        raise ValueError(f"fix {q} (y = {fix_y[q].tolist()} m at {fix_t[q]} s) is not finite")
    return fix_y, fix_t, t


def kalman_positions(mode, fix_y, fix_t, t, T_M, t_d_hat, sigma_n, horizon, opts=None,
                     with_std=False):
    """r_hat (K, 3) m of a Kalman mode over a run with the FMU's filters in C (and r_hat_std
    (K, 3) with ``with_std``, then as a pair), or None where the C run cannot take the options
    or the step times (the caller then runs the Python reference). The arguments are those of
    :func:`controller.kalman.predict_run`."""
    check_choice("Kalman mode", mode, KALMAN_MODES)
    T_M = check_positive("T_M", T_M, "s")
    horizon = check_positive("horizon", horizon, "s", allow_infinite=True)
    if not np.isfinite(sigma_n):
        raise ValueError(f"sigma_n must be a finite number of metres, got {sigma_n!r}")
    # a negative sigma_n means the floor in both: R = max(sigma_n, r_floor)^2
    values = c_options(max(float(sigma_n), 0.0), opts, mode)
    fix_y, fix_t, t = _inputs(fix_y, fix_t, t)
    fixes_in_use(fix_t, t[:1], t_d_hat, horizon)          # the reference's no-first-fix error
    if values is None or not (np.isfinite(values).all() and np.isfinite(t).all()
                              and (t[1:] >= t[:-1]).all()):
        return None
    r_hat = np.empty((len(t), 3))
    std = np.empty((len(t), 3)) if with_std else None
    code = _predict_run()(MODE_NUMBERS[mode], T_M, float(t_d_hat), horizon,
                          values.ctypes.data_as(_P), len(fix_t), fix_t.ctypes.data_as(_P),
                          fix_y.ctypes.data_as(_P), len(t), t.ctypes.data_as(_P),
                          r_hat.ctypes.data_as(_P), None if std is None else std.ctypes.data_as(_P))
    if code == -2:
        return None             # options the FMU refuses (checked by its kalmanOptionsProblem)
    if code:
        raise ValueError(f"risPredictRun failed: {_ERRORS.get(code, code)}")
    return (r_hat, std) if with_std else r_hat


def predicted_positions(mode, fix_y, fix_t, t, cfg):
    """r_hat (K, 3) m of a controller mode over a run, as the reference's
    :func:`~ris_predictive_control.cosim.engines.reference.predicted_positions` (same arguments,
    same result): the Kalman modes in C with the Kalman options in force, naive / OPS / OPA in
    vectorised Python."""
    if mode in KALMAN_MODES:
        r_hat = kalman_positions(mode, fix_y, fix_t, t, cfg.T_M, cfg.t_d_hat, cfg.sigma_n,
                                 cfg.horizon)
        if r_hat is not None:
            return r_hat
        return kalman_predict_run(mode, fix_y, fix_t, t, cfg.T_M, cfg.t_d_hat, cfg.sigma_n,
                                  horizon=cfg.horizon)["r_hat"]
    return predict_run(mode, fix_y, fix_t, t, cfg.T_M, cfg.t_d_hat, cfg.horizon)["r_hat"]
