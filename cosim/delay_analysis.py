"""The predictors as discrete filters on the fixes: frequency response, noise gain, delay.

A predictor that extrapolates the newest fix y[q] by a look-ahead tau is a linear filter from
the fix sequence to r_hat(t_q + tau), clocked at T_M. For a sinusoidal motion y = exp(j w t) the
ideal output is the advance exp(j w tau) times the newest fix, so the prediction error response is

    E(w) = G(exp(j w T_M)) - exp(j w tau).

* naive, OPS, OPA are FIR filters (Lagrange extrapolation through the last 1, 2, 3 fixes), with
  alpha = tau / T_M:
  naive h = [1];  OPS h = [1 + alpha, -alpha];
  OPA h = [(1 + alpha)(2 + alpha) / 2, -alpha (2 + alpha), alpha (1 + alpha) / 2].
* The Kalman filters (``kf-cv``, ``kf-ca``) at steady state: x_q = A x_{q-1} + K y_q with
  A = (I - K H) F and K from the discrete Riccati equation (``control.dlqe``), output
  r_hat = c(tau) x_q, c = [1, tau] or [1, tau, tau^2 / 2] (one axis; the axes are independent).
  The IMM and the adaptive bank are time-varying (their weights follow the data) and have no
  single transfer function; they are left out here.

White-noise gain = std of r_hat / std of the fix noise: sqrt(sum h^2) for the FIR filters (OPS:
sqrt((1 + alpha)^2 + alpha^2)), the H2 norm for the Kalman filters. The ideal advance exp(s tau)
is the inverse of a delay; its Pade approximants (``control.pade``) show why no causal stable
filter realises it: their zeros lie in the right half-plane, so the inverted ones are unstable.
"""

import csv
import json
from pathlib import Path

import control
import numpy as np
from scipy.linalg import solve_discrete_lyapunov

from ..controller import kalman
from ..physics import constants as k
from ..physics.checks import check_choice
from .files import atomic_write, published_together
from .plots import plot_analysis

FIR_MODES = ("naive", "ops", "opa")
KALMAN_MODELS = {"kf-cv": "cv", "kf-ca": "ca"}
PADE_ORDERS = (1, 2, 4)


def fir_coefficients(mode, tau, T_M):
    """Taps h (newest fix first) of naive / OPS / OPA for look-ahead ``tau`` s."""
    check_choice("FIR predictor", mode, FIR_MODES)
    a = tau / T_M
    if mode == "naive":
        return np.array([1.0])
    if mode == "ops":
        return np.array([1.0 + a, -a])
    return np.array([(1 + a) * (2 + a) / 2, -a * (2 + a), a * (1 + a) / 2])


def noise_gain_closed_form(mode, alpha):
    """White-noise gain of naive / OPS / OPA in closed form, ``alpha`` = tau / T_M.

    naive 1; OPS sqrt((1 + a)^2 + a^2); OPA sqrt(((1 + a)(2 + a) / 2)^2 + (a (2 + a))^2
    + (a (1 + a) / 2)^2).

    >>> round(noise_gain_closed_form("ops", 0.2), 6)
    1.216553
    """
    check_choice("FIR predictor", mode, FIR_MODES)
    a = alpha
    if mode == "naive":
        return 1.0
    if mode == "ops":
        return float(np.sqrt((1 + a) ** 2 + a ** 2))
    return float(np.sqrt(((1 + a) * (2 + a) / 2) ** 2 + (a * (2 + a)) ** 2
                         + (a * (1 + a) / 2) ** 2))


def fir_system(mode, tau, T_M):
    """The FIR predictor as a discrete transfer function (dt = T_M): sum h_i z^-i."""
    h = fir_coefficients(mode, tau, T_M)
    den = np.zeros(len(h))
    den[0] = 1.0
    return control.tf(h, den, T_M)


def _model(model, h, density):
    if model == "cv":
        F = np.array([[1.0, h], [0.0, 1.0]])
        Q = density * np.array([[h ** 3 / 3, h ** 2 / 2], [h ** 2 / 2, h]])
    else:
        F = np.array([[1.0, h, h * h / 2], [0.0, 1.0, h], [0.0, 0.0, 1.0]])
        Q = density * np.array([[h ** 5 / 20, h ** 4 / 8, h ** 3 / 6],
                                [h ** 4 / 8, h ** 3 / 3, h ** 2 / 2],
                                [h ** 3 / 6, h ** 2 / 2, h]])
    return F, Q


def kalman_steady_state(mode, T_M, sigma_n, opts=None):
    """Steady-state Kalman filter of one axis.

    Returns
    -------
    dict
        ``F``, ``Q``, ``K`` (filter gain, (n, 1)), ``A`` = (I - K H) F, ``P`` (a priori
        covariance), ``density`` (of the Q rule in
        :mod:`~ris_predictive_control.controller.kalman`).
    """
    opts = opts or kalman.current_options()
    q_cv, q_ca = kalman.densities(T_M, opts)
    model = KALMAN_MODELS[check_choice("steady-state Kalman model", mode, tuple(KALMAN_MODELS))]
    density = q_cv if model == "cv" else q_ca
    F, Q = _model(model, T_M, density)
    n = len(F)
    H = np.zeros((1, n))
    H[0, 0] = 1.0
    R = np.array([[kalman.measurement_variance(sigma_n, opts)]])
    _, P, _ = control.dlqe(F, np.eye(n), H, Q, R)
    P = np.asarray(P)
    K = P @ H.T / (H @ P @ H.T + R)
    A = (np.eye(n) - K @ H) @ F
    return {"F": F, "Q": Q, "K": K, "A": A, "P": P, "density": density}


def kalman_system(mode, tau, T_M, sigma_n, opts=None):
    """Steady-state Kalman predictor y -> r_hat(t_q + tau) as a discrete state-space system."""
    ss = kalman_steady_state(mode, T_M, sigma_n, opts)
    A, K = ss["A"], ss["K"]
    c = np.array([[1.0, tau, tau * tau / 2][:len(A)]])
    return control.ss(A, K, c @ A, c @ K, T_M)


def noise_gain(system):
    """White-noise gain of a stable discrete SISO system: its H2 norm (std out / std in)."""
    sys = control.ss(system)
    A, B, C, D = (np.asarray(m, float) for m in (sys.A, sys.B, sys.C, sys.D))
    if A.size == 0:
        return float(np.sqrt(np.sum(D ** 2)))
    W = solve_discrete_lyapunov(A, B @ B.T)
    return float(np.sqrt((D @ D.T + C @ W @ C.T)[0, 0]))


def response(system, omega):
    """Complex frequency response G(exp(j w T_M)) at ``omega`` rad/s."""
    fr = control.frequency_response(system, omega)
    return np.asarray(fr.magnitude).reshape(-1) * np.exp(1j * np.asarray(fr.phase).reshape(-1))


def predictors(tau, T_M, sigma_values, opts=None):
    """[(label, mode, sigma_n or None, system)] of every analysed predictor at look-ahead tau."""
    out = [(m, m, None, fir_system(m, tau, T_M)) for m in FIR_MODES]
    for mode in KALMAN_MODELS:
        for s in sigma_values:
            out.append((f"{mode} (sigma_n {s:g} m)", mode, s, kalman_system(mode, tau, T_M, s, opts)))
    return out


def bandwidth(omega, error, limit=0.1):
    """Highest w below which |E| stays <= limit (rad/s; 0 if it never does)."""
    bad = np.flatnonzero(np.abs(error) > limit)
    if not len(bad):
        return float(omega[-1])
    return float(omega[bad[0] - 1]) if bad[0] > 0 else 0.0


def analyse(T_M=k.T_M, t_d=k.T_D, sigma_values=(0.1, 1.0), n_omega=400, opts=None):
    """Frequency responses, errors, noise gains of every predictor at tau = t_d, T_M + t_d.

    Returns
    -------
    dict
        ``omega`` (rad/s, up to Nyquist pi / T_M), ``taus``, ``rows`` (the table: label, tau,
        noise gain, closed form, |E| at 0.1 and 0.5 Nyquist, bandwidth), ``curves``
        {tau: [(label, G, E)]}, ``pade_phase`` {tau: {order: unwrapped phase (rad) of 1 / Pade
        of the delay}}, ``gain_curves`` {label: (tau / T_M, noise gain, dashed)}.
    """
    nyquist = np.pi / T_M
    omega = np.linspace(nyquist / n_omega, nyquist, n_omega)
    taus = (t_d, T_M + t_d)
    rows, curves = [], {}
    for tau in taus:
        ideal = np.exp(1j * omega * tau)
        curves[tau] = []
        for label, mode, sigma, system in predictors(tau, T_M, sigma_values, opts):
            G = response(system, omega)
            E = G - ideal
            gain = noise_gain(system)
            closed = noise_gain_closed_form(mode, tau / T_M) if mode in FIR_MODES else None
            at = {f: float(np.abs(np.interp(f * nyquist, omega, np.abs(E)))) for f in (0.1, 0.5)}
            rows.append({"predictor": label, "mode": mode, "sigma_n_m": sigma, "tau_s": tau,
                         "noise_gain": gain, "closed_form": closed,
                         "err_0.1_nyquist": at[0.1], "err_0.5_nyquist": at[0.5],
                         "bandwidth_hz": bandwidth(omega, E) / (2 * np.pi)})
            curves[tau].append((label, G, E))
    return {"omega": omega, "taus": taus, "rows": rows, "curves": curves, "T_M": T_M, "t_d": t_d,
            "pade_phase": {tau: pade_advance_phase(tau, omega) for tau in taus},
            "gain_curves": noise_gain_curves(T_M, sigma_values, opts)}


def pade_advance_phase(tau, omega):
    """Unwrapped phase (rad) at ``omega`` of the advance exp(s tau) as 1 / (Pade approximant of
    the delay), for each order in PADE_ORDERS."""
    out = {}
    for n in PADE_ORDERS:
        num, den = control.pade(tau, n)
        fr = control.frequency_response(control.tf(den, num), omega)
        out[n] = np.unwrap(np.asarray(fr.phase).reshape(-1))
    return out


def noise_gain_curves(T_M, sigma_values, opts=None, alphas=np.linspace(0, 2.0, 81)):
    """Noise gain against the look-ahead tau / T_M: closed forms for naive / OPS / OPA, the
    steady-state Kalman filters at every fifth point -> {label: (alphas, gains, dashed)}."""
    out = {m: (alphas, [noise_gain_closed_form(m, a) for a in alphas], False) for m in FIR_MODES}
    sigmas = sorted(sigma_values)
    for mode in KALMAN_MODELS:
        for s in sigmas:
            out[f"{mode} (sigma_n {s:g} m)"] = (
                alphas[::4], [noise_gain(kalman_system(mode, a * T_M, T_M, s, opts))
                              for a in alphas[::4]], s != sigmas[0])
    return out


def table_markdown(rows):
    """The analysis table in Markdown."""
    head = ("| predictor | tau (ms) | noise gain | closed form | abs(E) at 0.1 Nyquist | "
            "abs(E) at 0.5 Nyquist | bandwidth abs(E) <= 0.1 (Hz) |\n|---|---|---|---|---|---|---|")
    lines = [head]
    for r in rows:
        cf = "-" if r["closed_form"] is None else f"{r['closed_form']:.4f}"
        lines.append(f"| {r['predictor']} | {r['tau_s'] * 1e3:g} | {r['noise_gain']:.4f} | {cf} | "
                     f"{r['err_0.1_nyquist']:.3g} | {r['err_0.5_nyquist']:.3g} | "
                     f"{r['bandwidth_hz']:.3g} |")
    return "\n".join(lines)


def run_analysis(out_dir, T_M=k.T_M, t_d=k.T_D, sigma_values=(0.1, 1.0)):
    """Analyse, plot, and write ``delay_analysis.csv`` / ``.json`` / ``.md`` into ``out_dir``.

    Returns
    -------
    dict
        ``rows``, ``figures`` (paths), ``table_md``, ``table_csv`` (paths).
    """
    out_dir = Path(out_dir)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"cannot create output folder {out_dir}: {exc.strerror}") from None
    try:
        result = analyse(T_M, t_d, sigma_values)
    except np.linalg.LinAlgError as exc:      # e.g. no steady-state Kalman gain at a huge T_M
        raise ValueError(f"no delay analysis for T_M = {T_M:g} s, t_d = {t_d:g} s: "
                         f"{exc}") from None
    rows = result["rows"]
    paths = {"table_csv": out_dir / "delay_analysis.csv", "table_md": out_dir / "delay_analysis.md",
             "table_json": out_dir / "delay_analysis.json"}

    def write_csv(fh):
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    text = json.dumps({"T_M": T_M, "t_d": t_d, "rows": rows}, indent=1, allow_nan=False)
    with published_together():             # the figures and the tables: all or none
        figures = plot_analysis(result, out_dir)
        atomic_write(paths["table_csv"], write_csv)
        atomic_write(paths["table_md"], lambda fh: fh.write(table_markdown(rows) + "\n"))
        atomic_write(paths["table_json"], lambda fh: fh.write(text))
    return {"rows": rows, "figures": figures, **paths}
