"""Observer-predictors naive / OPS / OPA (docs/physics.md section 5)."""

import numpy as np
import pytest

from ris_predictive_control.controller.observer import MODES, Observer, observe_run
from ris_predictive_control.controller.predictor import ObserverPredictor, predict_run

T, T_M, T_D_HAT = 1e-3, 0.1, 0.02


def regular_fixes(path, n_fixes=12, period=T_M):
    t = np.arange(n_fixes) * 100 * T       # stamps of the steps they are taken at
    return t, path(t)


def irregular_fixes(path, rng, n_fixes=15):
    """Jittered stamps on the 1 ms grid with dropouts."""
    nominal = np.arange(n_fixes * 2) * T_M
    keep = np.concatenate([[True], rng.random(len(nominal) - 1) > 0.3])
    t = np.round((nominal + np.concatenate([[0], rng.uniform(-0.03, 0.03, len(nominal) - 1)])) / T)
    t = np.unique(t[keep]) * T
    return t, path(t)


def constant_acceleration(rng):
    p0, v0, a = rng.normal(0, 30, 3), rng.normal(0, 20, 3), rng.normal(0, 5, 3)
    return lambda t: p0 + np.outer(t, v0) + 0.5 * np.outer(t * t, a)


def constant_velocity(rng):
    p0, v0 = rng.normal(0, 30, 3), rng.normal(0, 20, 3)
    return lambda t: p0 + np.outer(t, v0)


def step_by_step(mode, fix_t, fix_y, step_t):
    """Drive ObserverPredictor the way the FMU is driven: a fix when its stamp changes."""
    op, last, out = ObserverPredictor(mode, T_M, T_D_HAT), None, []
    fix_of = {t: i for i, t in enumerate(fix_t)}
    for t in step_t:
        if t in fix_of and t != last:
            op.update(fix_y[fix_of[t]], t)
            last = t
        out.append((op.predict(t), op.v, op.a, op.T_A))
    r, v, a, ta = (np.array(x) for x in zip(*out))
    return r, v, a, ta


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("irregular", [False, True])
def test_step_and_vectorised_agree_bit_for_bit(mode, irregular):
    rng = np.random.default_rng(1)
    noisy = lambda t: constant_acceleration(rng)(t) + rng.normal(0, 0.3, (len(t), 3))
    fix_t, fix_y = irregular_fixes(noisy, rng) if irregular else regular_fixes(noisy)
    step_t = np.arange(int(fix_t[-1] / T) + 150) * T
    run = predict_run(mode, fix_y, fix_t, step_t, T_M, T_D_HAT)
    r, v, a, ta = step_by_step(mode, fix_t, fix_y, step_t)
    np.testing.assert_array_equal(run["r_hat"], r)
    np.testing.assert_array_equal(run["v"], v)
    np.testing.assert_array_equal(run["a"], a)
    np.testing.assert_array_equal(run["T_A"], ta)


@pytest.mark.parametrize("irregular", [False, True])
@pytest.mark.parametrize("seed", range(5))
def test_opa_is_exact_on_constant_acceleration(seed, irregular):
    rng = np.random.default_rng(seed)
    path = constant_acceleration(rng)
    fix_t, fix_y = irregular_fixes(path, rng) if irregular else regular_fixes(path)
    step_t = np.arange(int(fix_t[2] / T), int(fix_t[-1] / T) + 100) * T
    run = predict_run("opa", fix_y, fix_t, step_t, T_M, T_D_HAT)
    truth = path(step_t + T_D_HAT)
    assert np.max(np.abs(run["r_hat"] - truth)) < 1e-9


@pytest.mark.parametrize("irregular", [False, True])
@pytest.mark.parametrize("seed", range(5))
def test_ops_is_exact_on_constant_velocity(seed, irregular):
    rng = np.random.default_rng(seed)
    path = constant_velocity(rng)
    fix_t, fix_y = irregular_fixes(path, rng) if irregular else regular_fixes(path)
    step_t = np.arange(int(fix_t[1] / T), int(fix_t[-1] / T) + 100) * T
    run = predict_run("ops", fix_y, fix_t, step_t, T_M, T_D_HAT)
    assert np.max(np.abs(run["r_hat"] - path(step_t + T_D_HAT))) < 1e-9


def test_ops_is_not_exact_under_acceleration():
    path = constant_acceleration(np.random.default_rng(0))
    fix_t, fix_y = regular_fixes(path)
    step_t = np.arange(300, 1000) * T
    run = predict_run("ops", fix_y, fix_t, step_t, T_M, T_D_HAT)
    assert np.max(np.abs(run["r_hat"] - path(step_t + T_D_HAT))) > 1e-3


@pytest.mark.parametrize("mode", ["ops", "opa"])
def test_start_up_q0_and_q1(mode):
    y0, y1 = np.array([1.0, 2.0, 3.0]), np.array([2.0, 0.0, 3.5])
    obs = Observer(mode, T_M)
    v, a = obs.update(y0, 0.0)
    assert np.all(v == 0) and np.all(a == 0)          # q = 0: held, no velocity
    v, a = obs.update(y1, T_M)
    np.testing.assert_array_equal(v, (y1 - y0) / T_M)  # q = 1: two-point velocity, a = 0
    assert np.all(a == 0)
    op = ObserverPredictor(mode, T_M, T_D_HAT)
    op.update(y0, 0.0)
    np.testing.assert_array_equal(op.predict(0.05), y0)


def test_opa_regular_formulas_match_the_paper():
    y = np.array([[0.0, 0, 0], [1.0, 2, 3], [3.0, 3, 3]])
    v, a = observe_run("opa", y, np.array([0.0, 0.1, 0.2]), T_M)
    np.testing.assert_array_equal(v[2], (3 * y[2] - 4 * y[1] + y[0]) / (2 * T_M))
    np.testing.assert_array_equal(a[2], (y[2] - 2 * y[1] + y[0]) / T_M ** 2)


def test_naive_holds_the_fix():
    fix_t, fix_y = regular_fixes(constant_velocity(np.random.default_rng(3)))
    step_t = np.arange(1000) * T
    run = predict_run("naive", fix_y, fix_t, step_t, T_M, T_D_HAT)
    held = np.floor(step_t / T_M + 1e-9).astype(int)
    np.testing.assert_array_equal(run["fix"], held)
    np.testing.assert_array_equal(run["r_hat"], fix_y[held])


@pytest.mark.parametrize("call", [
    lambda: Observer("kalman", T_M),
    lambda: Observer("ops", 0.0),
    lambda: observe_run("ops", np.zeros((3, 3)), [0.0, 0.1, 0.1], T_M),
    lambda: predict_run("ops", np.zeros((2, 3)), [0.1, 0.2], [0.0, 0.1], T_M, 0.0),
    lambda: ObserverPredictor("ops", T_M, 0.0).predict(0.0),
])
def test_bad_input_is_rejected(call):
    with pytest.raises((ValueError, RuntimeError)):
        call()


@pytest.mark.parametrize("mode", ["ops", "opa"])
@pytest.mark.parametrize("alpha", [0.0, 0.2, 1.2])
def test_r_hat_std_is_sigma_n_times_the_closed_form_noise_gain(mode, alpha):
    """Regular fixes: the FIR taps of docs/studies.md (delay_analysis.noise_gain_closed_form)."""
    from ris_predictive_control.cosim.delay_analysis import noise_gain_closed_form
    op = ObserverPredictor(mode, 0.1, 0.0, sigma_n=0.3)
    for q in range(4):
        op.update([1.0 * q, 2.0, -q * q], 0.1 * q)
    std = op.std_after(alpha * 0.1)
    assert std == pytest.approx(np.full(3, 0.3 * noise_gain_closed_form(mode, alpha)),
                                rel=1e-12)


@pytest.mark.parametrize("mode", ["ops", "opa"])
def test_noise_gain_matches_the_prediction_s_sensitivity_to_each_fix(mode):
    """Irregular fixes: perturbing fix j by d moves the prediction by c_j d; the gain is
    sqrt(sum c_j^2) (an independent finite-difference check of the unit-fix construction)."""
    times = [0.0, 0.083, 0.21, 0.27]
    fixes = np.array([[1.0, 2.0, 3.0], [2.0, 1.5, 3.1], [4.0, 1.0, 2.9], [5.5, 0.2, 3.0]])

    def prediction(ys):
        op = ObserverPredictor(mode, 0.1, 0.0)
        for y, t in zip(ys, times):
            op.update(y, t)
        return op.position_after(0.13)[0], op

    base, op = prediction(fixes)
    c = []
    for j in range(len(fixes)):
        bumped = fixes.copy()
        bumped[j, 0] += 1e-3
        c.append((prediction(bumped)[0] - base) / 1e-3)
    assert abs(c[0]) < 1e-9                            # the oldest fix is no longer used
    assert op.noise_gain(0.13) == pytest.approx(np.sqrt(np.sum(np.square(c))), rel=1e-6)


def test_naive_r_hat_std_grows_with_the_look_ahead():
    op = ObserverPredictor("naive", 0.1, 0.02, sigma_n=0.4, v_prior=5.0)
    op.update([1.0, 2.0, 3.0], 0.0)
    op.predict(0.05)
    np.testing.assert_array_equal(op.r_hat_std, np.full(3, np.sqrt(0.4 ** 2 + (5.0 * 0.07) ** 2)))
