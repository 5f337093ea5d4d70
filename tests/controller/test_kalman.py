"""Reference predictors: Kalman filters, their IMM and the adaptive bank (controller.kalman)."""

import numpy as np
import pytest
from filterpy.kalman import IMMEstimator
from scipy.linalg import expm

from ris_predictive_control.controller import kalman
from ris_predictive_control.controller.kalman import (KALMAN_MODES, KalmanOptions,
                                                      KalmanPredictor, predict_run)
from ris_predictive_control.controller.kalman_filter import (MEASUREMENT, process_noise,
                                                             transition)

T, T_M, T_D_HAT = 1e-3, 0.1, 0.02


def fixes(path, rng, n=25, irregular=False, sigma=0.0):
    if irregular:
        nominal = np.arange(2 * n) * T_M
        keep = np.concatenate([[True], rng.random(len(nominal) - 1) > 0.3])
        jitter = np.concatenate([[0], rng.uniform(-0.03, 0.03, len(nominal) - 1)])
        t = np.unique(np.round((nominal + jitter) / T)[keep]) * T
    else:
        t = np.arange(n) * 100 * T
    return t, path(t) + sigma * rng.standard_normal((len(t), 3))


def constant_acceleration(p0=(5.0, -3.0, 1.0), v0=(12.0, -7.0, 0.5), a=(-4.0, 2.0, 0.3)):
    p0, v0, a = (np.asarray(x, float) for x in (p0, v0, a))
    return lambda t: p0 + np.outer(t, v0) + 0.5 * np.outer(np.square(t), a)


def step_by_step(mode, fix_t, fix_y, step_t, sigma_n, horizon=1.0):
    kp, out, q = KalmanPredictor(mode, T_M, T_D_HAT, sigma_n, horizon=horizon), [], 0
    for t in step_t:
        while q < len(fix_t) and fix_t[q] <= t:
            kp.update(fix_y[q], fix_t[q])
            q += 1
        out.append((kp.predict(t).copy(), kp.v.copy(), kp.a.copy(), kp.T_A))
    return (np.array(x) for x in zip(*out))


@pytest.mark.parametrize("mode", KALMAN_MODES)
@pytest.mark.parametrize("irregular", [False, True])
def test_step_by_step_and_vectorised_agree_bit_for_bit(mode, irregular):
    rng = np.random.default_rng(4)
    fix_t, fix_y = fixes(constant_acceleration(), rng, 12, irregular, sigma=0.3)
    step_t = np.arange(int(round(fix_t[-1] / T)) + 150) * T
    run = predict_run(mode, fix_y, fix_t, step_t, T_M, T_D_HAT, 0.3)
    r, v, a, ta = step_by_step(mode, fix_t, fix_y, step_t, 0.3)
    np.testing.assert_array_equal(run["r_hat"], r)
    np.testing.assert_array_equal(run["v"], v)
    np.testing.assert_array_equal(run["a"], a)
    np.testing.assert_array_equal(run["T_A"], ta)


def test_look_ahead_is_capped_at_the_horizon():
    """After a long dropout the prediction stops moving, as OPS / OPA do."""
    rng = np.random.default_rng(5)
    fix_t, fix_y = fixes(constant_acceleration(), rng, 5, sigma=0.1)
    step_t = np.arange(int(round(fix_t[-1] / T)) + 2000) * T
    for mode in KALMAN_MODES:
        run = predict_run(mode, fix_y, fix_t, step_t, T_M, T_D_HAT, 0.1, horizon=0.5)
        r, _, _, ta = step_by_step(mode, fix_t, fix_y, step_t, 0.1, horizon=0.5)
        np.testing.assert_array_equal(run["r_hat"], r)
        assert run["T_A"].max() == 0.5 and np.all(run["r_hat"][-1] == run["r_hat"][-100])


def test_model_matrices():
    """F(h) composes, H picks the position, and Q is the white-noise integral (Van Loan)."""
    h1, h2 = 0.07, 0.11
    np.testing.assert_allclose(transition(h1) @ transition(h2), transition(h1 + h2), atol=1e-15)
    x = np.arange(9.0)
    np.testing.assert_allclose(MEASUREMENT @ transition(0.3) @ x,
                               kalman.extrapolate_state(x, 0.3), atol=1e-12)
    for model, n, density in (("ca", 3, 7.0), ("cv", 2, 3.0)):
        A = np.diag(np.ones(n - 1), 1)            # continuous-time chain of integrators
        G = np.zeros((n, 1))
        G[-1] = 1.0
        M = np.block([[-A, G @ G.T * density], [np.zeros((n, n)), A.T]]) * h1
        E = expm(M)
        Fd = E[n:, n:].T
        Qd = Fd @ E[:n, n:]
        q = process_noise(h1, density, model)[::3, ::3][:n, :n]
        np.testing.assert_allclose(q, Qd, rtol=1e-10, atol=1e-16)
        assert np.all(np.linalg.eigvalsh(process_noise(h1, density, model)) > -1e-15)


@pytest.mark.parametrize("mode", KALMAN_MODES)
def test_before_the_second_fix_every_mode_holds_the_first(mode):
    y0 = np.array([3.0, 4.0, -5.0])
    run = predict_run(mode, [y0], [0.0], np.arange(100) * T, T_M, T_D_HAT, 0.1)
    np.testing.assert_array_equal(run["r_hat"], np.tile(y0, (100, 1)))


def test_noiseless_tracking():
    """kf-ca is (nearly) exact on a constant acceleration, kf-cv on a constant velocity."""
    rng = np.random.default_rng(0)
    path = constant_acceleration()
    fix_t, fix_y = fixes(path, rng, 30)
    step_t = np.arange(2900, 3000) * T
    run = predict_run("kf-ca", fix_y, fix_t, step_t, T_M, T_D_HAT, 0.0)
    np.testing.assert_allclose(run["r_hat"], path(step_t + T_D_HAT), atol=2e-3)
    line = constant_acceleration(a=(0.0, 0.0, 0.0))
    fix_t, fix_y = fixes(line, rng, 30)
    for mode in KALMAN_MODES:
        run = predict_run(mode, fix_y, fix_t, step_t, T_M, T_D_HAT, 0.0)
        np.testing.assert_allclose(run["r_hat"], line(step_t + T_D_HAT), atol=2e-3)


def test_filters_beat_two_point_differences_in_noise():
    """Averaging: at sigma_n = 1 m the filtered velocity is far better than OPS's difference."""
    from ris_predictive_control.controller.predictor import predict_run as paper_run
    rng = np.random.default_rng(2)
    path = constant_acceleration(a=(0.0, 0.0, 0.0))
    fix_t, fix_y = fixes(path, rng, 40, sigma=1.0)
    step_t = np.arange(1000, 3900) * T
    truth = path(step_t + T_D_HAT)
    err = {m: np.sqrt(np.mean((predict_run(m, fix_y, fix_t, step_t, T_M, T_D_HAT, 1.0)["r_hat"]
                               - truth) ** 2)) for m in ("kf-cv", "adaptive")}
    ops = np.sqrt(np.mean((paper_run("ops", fix_y, fix_t, step_t, T_M, T_D_HAT)["r_hat"]
                           - truth) ** 2))
    assert err["kf-cv"] < 0.5 * ops and err["adaptive"] < 0.6 * ops


def test_measurement_noise_floor():
    kp = KalmanPredictor("kf-cv", T_M, T_D_HAT, 0.0)
    assert kp._filters[0].kf.R[0, 0] == pytest.approx(1e-6)
    kp = KalmanPredictor("kf-cv", T_M, T_D_HAT, 0.2)
    assert kp._filters[0].kf.R[0, 0] == pytest.approx(0.04)


def test_imm_is_filterpy_and_picks_the_right_model():
    rng = np.random.default_rng(3)
    line = constant_acceleration(a=(0.0, 0.0, 0.0))
    kp = KalmanPredictor("imm", T_M, T_D_HAT, 0.05)
    for t, y in zip(*fixes(line, rng, 40, sigma=0.05)):
        kp.update(y, t)
    assert isinstance(kp._mixer._imm, IMMEstimator)
    assert kp.weights.sum() == pytest.approx(1.0) and kp.weights[0] > 0.5     # CV
    kp = KalmanPredictor("imm", T_M, T_D_HAT, 0.02)
    for t, y in zip(*fixes(constant_acceleration(a=(8.0, -6.0, 0.0)), rng, 40, sigma=0.02)):
        kp.update(y, t)
    assert kp.weights[1] > 0.5                                                   # CA


def test_options_context_and_validation():
    assert kalman.current_options() == KalmanOptions()
    with kalman.options(q_scale=10.0, a_ref=1.0) as opts:
        assert opts.q_scale == 10.0 and kalman.current_options().a_ref == 1.0
        assert KalmanPredictor("kf-cv", T_M, 0.0, 0.1).opts.q_scale == 10.0
    assert kalman.current_options().q_scale == 1.0
    with pytest.raises(ValueError, match="unknown Kalman option"):
        with kalman.options(q=1):
            pass
    for bad in (dict(q_scale=-1.0), dict(r_floor=0.0), dict(imm_stay=1.0), dict(forget=2.0),
                dict(cv_ladder=(1.0, float("nan")))):
        with pytest.raises(ValueError, match="Kalman option"):
            KalmanOptions(**bad)


def test_bad_input():
    with pytest.raises(ValueError, match="unknown Kalman mode"):
        KalmanPredictor("kalman", T_M, 0.0, 0.1)
    kp = KalmanPredictor("kf-ca", T_M, 0.0, 0.1)
    with pytest.raises(RuntimeError, match="before the first fix"):
        kp.predict(0.0)
    kp.update([0, 0, 0], 0.1)
    with pytest.raises(ValueError, match="increase"):
        kp.update([0, 0, 0], 0.1)
    with pytest.raises(ValueError, match="after the first control step"):
        predict_run("kf-cv", [[0, 0, 0]], [0.1], [0.0], T_M, 0.0, 0.1)


def test_reference_engines_agree_on_kalman_modes():
    """The block-by-block loop with the Python controller running a Kalman mode gives the
    vectorised engine's powers (engines.reference.predicted_positions -> kalman.predict_run)."""
    from ris_predictive_control.cosim.run import simulate
    from ris_predictive_control.cosim.scenarios import load_scenario
    sc = load_scenario("ue1", profile="paper-fit", duration=0.35, sigma_n=0.2, seed=3, M=6, N=5,
                       jitter=0.01, dropout=0.2)
    modes = ["ideal", "kf-cv", "imm", "adaptive"]
    vec, blocks = simulate(sc, modes), simulate(sc, modes, engine="blocks")
    for m in modes:
        np.testing.assert_allclose(blocks.power_dbm[m], vec.power_dbm[m], rtol=0, atol=1e-9)


@pytest.mark.parametrize("mode, model", [("kf-cv", "cv"), ("kf-ca", "ca")])
def test_r_hat_std_is_calibrated_on_the_filter_s_own_model(mode, model):
    """Motion drawn from the filter's own model and prior (white-noise acceleration or jerk of
    the filter's density, the first state from the prior, noise sigma_n): the prediction error
    T_A after the newest fix has the standard deviation r_hat_std (within 6 %, about 5 standard
    errors of a standard deviation from 3 x 1500 samples)."""
    from ris_predictive_control.controller.kalman_filter import process_noise, transition
    rng = np.random.default_rng(12)
    sigma, T_A, n_fix, samples = 0.3, 0.5, 8, 1500
    opts = KalmanOptions()
    density = kalman.densities(T_M, opts)[0 if model == "cv" else 1]
    F, Q = transition(T_M, model), process_noise(T_M, density, model)
    F_a, Q_a = transition(T_A, model), process_noise(T_A, density, model)
    errors, stds = [], []
    for _ in range(samples):
        x = np.concatenate([rng.standard_normal(3) * 5.0, rng.standard_normal(3) * opts.v_prior,
                            rng.standard_normal(3) * (opts.a_prior if model == "ca" else 0.0)])
        kp = KalmanPredictor(mode, T_M, 0.0, sigma)
        for q in range(n_fix):
            if q:
                x = F @ x + rng.multivariate_normal(np.zeros(9), Q)
            kp.update(x[:3] + sigma * rng.standard_normal(3), q * T_M)
        truth = F_a @ x + rng.multivariate_normal(np.zeros(9), Q_a)
        errors.append(kp.position_after(T_A) - truth[:3])
        stds.append(kp.std_after(T_A))
    errors, stds = np.array(errors), np.array(stds)
    assert np.ptp(stds) < 1e-9                       # the same on every axis and sample
    assert np.std(errors) == pytest.approx(stds[0, 0], rel=0.06)


def test_r_hat_std_of_a_bank_includes_the_spread_of_its_members():
    rng = np.random.default_rng(2)
    fix_t, fix_y = fixes(constant_acceleration(a=(6.0, -3.0, 0.0)), rng, 15, sigma=0.05)
    for mode in ("imm", "adaptive"):
        kp = KalmanPredictor(mode, T_M, T_D_HAT, 0.05)
        for t, y in zip(fix_t, fix_y):
            kp.update(y, t)
        members = [f.position_moments(0.1) for f in kp._filters]
        inside = np.sqrt(sum(w * v for w, (_, v) in zip(kp.weights, members)))
        std = kp.std_after(0.1)
        assert np.all(std >= inside) and np.all(np.isfinite(std))
