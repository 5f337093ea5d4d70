"""The predictors as filters (cosim.delay_analysis): noise gains against closed forms, exactness
on polynomials, the steady-state Kalman filter against filterpy's time-varying one."""


import control
import numpy as np
import pytest

from ris_predictive_control.cosim import delay_analysis as da

T_M = 0.1


@pytest.mark.parametrize("alpha", [0.0, 0.2, 0.5, 1.2, 2.0])
def test_fir_noise_gains_match_closed_forms(alpha):
    tau = alpha * T_M
    a = alpha
    closed = {"naive": 1.0, "ops": np.sqrt((1 + a) ** 2 + a ** 2),
              "opa": np.sqrt(((1 + a) * (2 + a) / 2) ** 2 + (a * (2 + a)) ** 2
                             + (a * (1 + a) / 2) ** 2)}
    for mode in da.FIR_MODES:
        h = da.fir_coefficients(mode, tau, T_M)
        assert da.noise_gain(da.fir_system(mode, tau, T_M)) == pytest.approx(closed[mode], rel=1e-12)
        assert da.noise_gain_closed_form(mode, alpha) == pytest.approx(closed[mode], rel=1e-12)
        assert np.sqrt(np.sum(h ** 2)) == pytest.approx(closed[mode], rel=1e-12)


def test_textbook_values():
    """OPS at tau = t_d = 20 ms: sqrt(1.2^2 + 0.2^2); at T_M + t_d: sqrt(2.2^2 + 1.2^2)."""
    assert da.noise_gain_closed_form("ops", 0.2) == pytest.approx(np.sqrt(1.48))
    assert da.noise_gain_closed_form("ops", 1.2) == pytest.approx(np.sqrt(6.28))
    assert da.noise_gain_closed_form("opa", 1.0) == pytest.approx(np.sqrt(9 + 9 + 1))


def test_fir_predictors_match_the_paper_extrapolation():
    """h applied to fixes equals controller.predictor.predict_run at the same look-ahead."""
    from ris_predictive_control.controller.predictor import predict_run
    rng = np.random.default_rng(0)
    fix_t = np.arange(6) * T_M
    fix_y = rng.normal(0, 3, (6, 3))
    tau = 0.037
    for mode in da.FIR_MODES:
        r = predict_run(mode, fix_y, fix_t, [fix_t[-1]], T_M, tau)["r_hat"][0]
        h = da.fir_coefficients(mode, tau, T_M)
        np.testing.assert_allclose(r, h @ fix_y[::-1][:len(h)], rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("mode, order", [("naive", 1), ("ops", 2), ("opa", 3)])
def test_prediction_error_falls_with_the_order_of_exactness(mode, order):
    """|E(w)| ~ w^order at low frequency: naive exact on constants, OPS on ramps, OPA on
    parabolas; and G(1) = 1 for every predictor."""
    tau = 0.12
    sys = da.fir_system(mode, tau, T_M)
    w = np.array([0.01, 0.02]) * np.pi / T_M
    E = np.abs(da.response(sys, w) - np.exp(1j * w * tau))
    assert np.log2(E[1] / E[0]) == pytest.approx(order, abs=0.02)
    assert abs(da.response(sys, [1e-9])[0] - 1) < 1e-9


@pytest.mark.parametrize("mode", ["kf-cv", "kf-ca"])
def test_steady_state_kalman_matches_filterpy_limit(mode):
    """K from the Riccati equation is the limit of the time-varying filterpy filter, and the
    H2 noise gain equals the impulse response energy."""
    from ris_predictive_control.controller.kalman import KalmanPredictor
    ss = da.kalman_steady_state(mode, T_M, 0.3)
    kp = KalmanPredictor(mode, T_M, 0.0, 0.3)
    for q in range(400):
        kp.update(np.zeros(3), q * T_M)
    kf = kp._filters[0].kf
    n = len(ss["K"])
    np.testing.assert_allclose(kf.K[0:3 * n:3, 0], ss["K"][:, 0], rtol=1e-6, atol=1e-9)
    sys = da.kalman_system(mode, 0.05, T_M, 0.3)
    impulse = control.impulse_response(sys, T=np.arange(600) * T_M)
    energy = np.sum((np.asarray(impulse.outputs).reshape(-1) * T_M) ** 2)
    assert da.noise_gain(sys) == pytest.approx(np.sqrt(energy), rel=1e-9)
    assert abs(da.response(sys, [1e-9])[0] - 1) < 1e-6           # unbiased at DC


def test_pade_approximates_the_delay():
    """All-pass; order 1 has phase -2 atan(w tau / 2); the error falls with the order."""
    w, tau = np.array([0.5, 2.0]), 0.12
    errors = []
    for n in da.PADE_ORDERS:
        num, den = control.pade(tau, n)
        fr = control.frequency_response(control.tf(num, den), w)
        phase = np.asarray(fr.phase).reshape(-1)
        np.testing.assert_allclose(np.asarray(fr.magnitude).reshape(-1), 1.0, atol=1e-12)
        if n == 1:
            np.testing.assert_allclose(phase, -2 * np.arctan(w * tau / 2), atol=1e-12)
        errors.append(np.max(np.abs(phase + w * tau)))
    assert errors == sorted(errors, reverse=True) and errors[-1] < 1e-9


def test_analysis_files_and_cli(tmp_path, capsys):
    from ris_predictive_control.cosim.cli import main
    assert main(["delay-analysis", "--out", str(tmp_path), "--sigma-n", "0.5"]) == 0
    for name in ("frequency_response.png", "noise_gain.png", "delay_analysis.csv",
                 "delay_analysis.md", "delay_analysis.json"):
        assert (tmp_path / name).exists()
    table = capsys.readouterr().out
    assert "| ops | 20 | 1.2166 | 1.2166 |" in table and "kf-ca (sigma_n 0.5 m)" in table
    assert main(["delay-analysis", "--out", str(tmp_path), "--tm", "0"]) == 2
    assert "--tm must be a finite number > 0 s" in capsys.readouterr().err


@pytest.mark.parametrize("options, message", [
    (["--tm", "1e308"], "--tm must be <= 1e+09 s"),
    (["--td", "inf"], "--td must be a finite number > 0 s"),
    (["--sigma-n", "1e300"], "--sigma-n must be <= 1e+06 m"),
    (["--tm", "1e9"], "no delay analysis for T_M = 1e+09 s"),
    (["--out", ""], "output folder must not be empty"),
])
def test_bad_delay_analysis_options_are_one_line(options, message, tmp_path, capsys):
    """Each is one line naming the option, and the output folder it would create is gone."""
    from ris_predictive_control.cosim.cli import main
    argv = ["delay-analysis", "--out", str(tmp_path / "new" / "o")] + options
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err and "Traceback" not in err, err
    assert not (tmp_path / "new").exists()
