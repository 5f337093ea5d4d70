"""The study engines' predicted positions (cosim/engines/predictions.py) equal the reference's:
the Kalman modes, run in C with the controller FMU's filters (fmu_src/kernels/predict.c), to
1e-9 m on every scenario, both profiles, noiseless to very noisy fixes, regular and irregular
(jitter, dropouts), under other Kalman options; options the FMU cannot take fall back to the
Python reference, and bad inputs fail as the reference does."""

import numpy as np
import pytest

from ris_predictive_control.controller.kalman import (KALMAN_MODES, KalmanPredictor,
                                                      options)
from ris_predictive_control.controller.observer import MODES
from ris_predictive_control.controller.predictor import latest_fix
from ris_predictive_control.cosim.engines import predictions, reference
from ris_predictive_control.cosim.realization import draw, realization_seeds
from ris_predictive_control.cosim.scenarios import load_scenario

ALL_MODES = MODES + KALMAN_MODES
TOLERANCE = 1e-9      # m, the FMU's Kalman equivalence tolerance (tests/fmu/test_fmu_kalman.py)
SCENARIOS = ("ue1", "ue2-diesel", "ue2-electric", "ue3", "ue4")
SHORTER = {"ue2-electric": 3.0}   # s: its 11 s path is ue2-diesel's kind, and the test stays fast
SIGMAS = (0.0, 0.1, 5.0)


def realization(name, i=0, **overrides):
    sc = load_scenario(name, realizations=i + 1, **overrides)
    t, _, fix_t, fix_y = draw(sc, realization_seeds(sc.config)[i])
    return sc.config, t, fix_t, fix_y


def assert_same(mode, cfg, t, fix_t, fix_y):
    want = reference.predicted_positions(mode, fix_y, fix_t, t, cfg)
    got = predictions.predicted_positions(mode, fix_y, fix_t, t, cfg)
    assert got.shape == want.shape == (len(t), 3)
    assert np.all(np.isfinite(got))
    np.testing.assert_allclose(got, want, rtol=0, atol=TOLERANCE, err_msg=mode)


def c_run(mode, cfg, t, fix_t, fix_y):
    return predictions.kalman_positions(mode, fix_y, fix_t, t, cfg.T_M, cfg.t_d_hat,
                                        cfg.sigma_n, cfg.horizon)


@pytest.mark.parametrize("profile", ("paper-fit", "as-printed"))
@pytest.mark.parametrize("name", SCENARIOS)
def test_every_mode_matches_the_reference(name, profile):
    """One realization per noise level, each from another seed; the C path really runs."""
    for i, sigma_n in enumerate(SIGMAS):
        cfg, t, fix_t, fix_y = realization(name, i, profile=profile, sigma_n=sigma_n,
                                           duration=SHORTER.get(name))
        for mode in ALL_MODES:
            assert_same(mode, cfg, t, fix_t, fix_y)
        assert c_run("adaptive", cfg, t, fix_t, fix_y) is not None


@pytest.mark.parametrize("name", ("ue1", "ue3", "ue4"))
@pytest.mark.parametrize("pattern", ({"jitter": 0.03, "dropout": 0.25, "sigma_n": 0.2},
                                     {"dropout": 0.6, "horizon": 0.15, "sigma_n": 1.0},
                                     {"jitter": 0.05, "sigma_n": 20.0}), ids=str)
def test_irregular_fixes_and_a_capped_look_ahead(name, pattern):
    cfg, t, fix_t, fix_y = realization(name, 1, duration=1.0, **pattern)
    h = np.diff(fix_t)
    assert np.any(np.abs(h - cfg.T_M) > 1e-6 * cfg.T_M)
    for mode in KALMAN_MODES:
        assert_same(mode, cfg, t, fix_t, fix_y)


@pytest.mark.parametrize("overrides", (
    {"q_scale": 10.0}, {"q_scale": 0.0}, {"q_scale": 0.1, "a_ref": 2.0, "j_ref": 60.0},
    {"imm_stay": 0.6, "forget": 1.0}, {"forget": 0.0, "anchor": 1.0, "anchor_cv": 0.0},
    {"r_floor": 0.5, "v_prior": 0.0, "a_prior": 0.0},
    {"cv_ladder": (1.0, 2.0, 3.0, 6.0, 9.0), "ca_ladder": (20.0,) * 5}), ids=str)
def test_kalman_options_in_force(overrides):
    cfg, t, fix_t, fix_y = realization("ue4", 0, sigma_n=0.5, duration=2.0)
    default = predictions.predicted_positions("adaptive", fix_y, fix_t, t, cfg)
    with options(**overrides):
        for mode in KALMAN_MODES:
            assert_same(mode, cfg, t, fix_t, fix_y)
        assert c_run("adaptive", cfg, t, fix_t, fix_y) is not None
        changed = predictions.predicted_positions("adaptive", fix_y, fix_t, t, cfg)
    assert np.max(np.abs(changed - default)) > 1e-6      # the options reached the C filters


def test_ladders_the_fmu_cannot_hold_run_in_python():
    cfg, t, fix_t, fix_y = realization("ue3", 0, sigma_n=0.3, duration=1.0)
    with options(cv_ladder=(0.5, 3.0), ca_ladder=(5.0, 50.0, 500.0)):
        assert c_run("adaptive", cfg, t, fix_t, fix_y) is None
        assert_same("adaptive", cfg, t, fix_t, fix_y)
        for mode in ("kf-cv", "kf-ca", "imm"):           # they use no ladder: still in C
            assert c_run(mode, cfg, t, fix_t, fix_y) is not None
            assert_same(mode, cfg, t, fix_t, fix_y)


def test_unsorted_steps_run_in_python():
    cfg, t, fix_t, fix_y = realization("ue1", 0, sigma_n=0.1, duration=0.5)
    shuffled = np.random.default_rng(1).permutation(t)
    assert c_run("imm", cfg, shuffled, fix_t, fix_y) is None
    assert_same("imm", cfg, shuffled, fix_t, fix_y)


def test_r_hat_std_is_the_step_by_step_predictors():
    cfg, t, fix_t, fix_y = realization("ue3", 0, sigma_n=0.3, dropout=0.3, jitter=0.02,
                                       duration=0.5)
    idx = latest_fix(fix_t, t)
    for mode in KALMAN_MODES:
        kp = KalmanPredictor(mode, cfg.T_M, cfg.t_d_hat, cfg.sigma_n, horizon=cfg.horizon)
        q, r_hat, std = -1, [], []
        for k, t_k in enumerate(t):
            for q in range(q + 1, idx[k] + 1):
                kp.update(fix_y[q], fix_t[q])
            q = idx[k]
            r_hat.append(kp.predict(t_k).copy())
            std.append(kp.r_hat_std.copy())
        got_r, got_std = predictions.kalman_positions(mode, fix_y, fix_t, t, cfg.T_M,
                                                      cfg.t_d_hat, cfg.sigma_n, cfg.horizon,
                                                      with_std=True)
        np.testing.assert_allclose(got_r, r_hat, rtol=0, atol=TOLERANCE)
        np.testing.assert_allclose(got_std, std, rtol=1e-9, atol=TOLERANCE)


def errors(mode, fix_y, fix_t, t, cfg):
    """The ValueError messages of the reference and of the new path."""
    out = []
    for module in (reference, predictions):
        with pytest.raises(ValueError) as info:
            module.predicted_positions(mode, fix_y, fix_t, t, cfg)
        out.append(str(info.value))
    return out


@pytest.mark.parametrize("mode", KALMAN_MODES)
def test_bad_inputs_fail_as_in_the_reference(mode):
    cfg, t, fix_t, fix_y = realization("ue1", 0, sigma_n=0.1, duration=0.5)
    back = fix_t.copy()
    back[3] = back[2]
    want, got = errors(mode, fix_y, back, t, cfg)
    assert got == want and "must increase" in got
    want, got = errors(mode, fix_y, fix_t + 0.05, t, cfg)    # the first fix after the first step
    assert got == want and "comes after the first control step" in got
    want, got = errors(mode, fix_y[:0], fix_t[:0], t, cfg)
    assert got == want
    want, got = errors(mode, fix_y[:-1], fix_t, t, cfg)
    assert got == want
    empty = predictions.predicted_positions(mode, fix_y, fix_t, t[:0], cfg)
    assert empty.shape == (0, 3)
    with pytest.raises(ValueError, match="Kalman mode"):
        predictions.kalman_positions("opa", fix_y, fix_t, t, cfg.T_M, cfg.t_d_hat, 0.1, 1.0)


def test_a_fix_that_is_not_finite_is_refused():
    """The reference would carry NaN into some axes' predictions (filterpy mixes the axes, the
    FMU's filters do not); the FMU would reject the fix. A clear error instead."""
    cfg, t, fix_t, fix_y = realization("ue1", 0, sigma_n=0.1, duration=0.5)
    fix_y = fix_y.copy()
    fix_y[2, 1] = np.nan
    for mode in KALMAN_MODES:
        with pytest.raises(ValueError, match="fix 2 .* is not finite"):
            predictions.predicted_positions(mode, fix_y, fix_t, t, cfg)
