"""The paper's figures that are not loss studies, for the results report: Fig. Pr (trajectory
accuracy of the predictors and the received power over time, UE1), golf(a) (the cars' motion)
and drone(a)/(b) (the flight's path, speed and acceleration). Each function runs what it needs,
draws its figure (:mod:`.plots`) and returns its Markdown section.
"""

from pathlib import Path

import numpy as np

from ..plant.motion import integrate_motion
from .estimates import format_estimate, markdown_table, sample_estimate
from .losses import realization_losses
from .plots import plot_drone_motion, plot_car_motion, plot_prediction
from .run import simulate
from .scenarios import load_scenario

PR_MODES = ["ideal", "naive", "ops", "opa"]
PR_SIGMA = 0.1                  # m, Fig. Pr(b), (c)
PR_T_D = 0.02                   # s
PR_VALLEY = (0.6, 0.8)          # s, around the paper's t ~ 0.7 s
KMH = 3.6


def _fmt(v):
    return f"{v:.3g}"


def prediction_section(out_dir, base, engine="reference", quick=False):
    """Fig. Pr (a)-(c): UE1 (`paper-fit`, t_d = 20 ms) without and with localizer noise."""
    short = {"duration": 0.8, "M": 8, "N": 8} if quick else {}
    realizations = 2 if quick else 100
    runs = {}
    for sigma, r in ((0.0, 1), (PR_SIGMA, realizations)):
        sc = load_scenario("ue1", profile="paper-fit", sigma_n=sigma, t_d=PR_T_D,
                           realizations=r, **short)
        runs[sigma] = simulate(sc, PR_MODES, engine)
    noisy = runs[PR_SIGMA]
    path = Path(out_dir) / "fig-pr.png"
    plot_prediction(runs[0.0], noisy, path)

    ideal = noisy.power_dbm["ideal"]
    t = noisy.t
    in_valley = (t >= PR_VALLEY[0]) & (t <= PR_VALLEY[1])
    rows = []
    if in_valley.any():
        loss = ideal - noisy.power_dbm["naive"]
        deepest = loss[:, in_valley].max(axis=1)
        at_07 = loss[:, int(np.argmin(np.abs(t - 0.7)))]
        shown = int(np.argmax(loss[0] * in_valley))
        rows += [["naive: deepest valley in 0.6-0.8 s", "about 24",
                  format_estimate(sample_estimate(deepest), _fmt),
                  f"{deepest[0]:.3g} (at t = {t[shown]:.3f} s)"],
                 ["naive: loss at t = 0.7 s", "about 24",
                  format_estimate(sample_estimate(at_07), _fmt), f"{at_07[0]:.3g}"]]
    per_realization = realization_losses(noisy.power_dbm, noisy.windows)
    for m in ("naive", "ops", "opa"):
        for name, window in (("whole run", "whole"),
                             ("after two fixes and t_d (settled)", "settled")):
            if window not in per_realization[m]:
                continue
            per = per_realization[m][window]
            paper = "close to ideal" if m != "naive" and window == "settled" else "-"
            rows.append([f"{m}: mean loss, {name}", paper,
                         format_estimate(sample_estimate(per), _fmt), f"{per[0]:.3g}"])
    table = markdown_table(["quantity (dB)", "paper", f"ours, mean ± se over {ideal.shape[0]} "
                            "realisations", "the realisation shown"], rows)
    return "\n".join([
        "## Fig. Pr: prediction accuracy and received power (UE1)", "",
        f"UE1 under `paper-fit`, t_d = {PR_T_D * 1e3:g} ms, T_M = {noisy.scenario.config.T_M:g} s"
        f"{' (QUICK: 0.8 s, 8 x 8 RIS)' if quick else ''}: (a) x and y of the true path, the "
        "fixes and the positions each scheme sets the RIS for (naive: the last fix; OPS, OPA: "
        f"the prediction for t + t_hat_d), without noise; (b) the same with sigma_n = {PR_SIGMA:g} "
        "m; (c) the received power and (d) the loss against the ideal, for the realisation shown "
        f"in (b) and, shaded, the mean ± one standard error over {ideal.shape[0]} realisations.",
        "", f"![Fig. Pr]({path.relative_to(base).as_posix()})", "", table, "",
        "The paper's 24 dB is read from one realisation of its figure; ours is the loss of the "
        "naive scheme just before a fix arrives (the setting is then T_M + t_d old).", ""])


def car_section(out_dir, base):
    """golf(a): the surrogate cars' acceleration and speed against the paper's description."""
    motions = {}
    for name in ("ue2-diesel", "ue2-electric"):
        sc = load_scenario(name)
        _, x0, a = sc.motion()
        _, v = integrate_motion(x0, a, sc.config.T)
        motions[name] = (sc.step_times(), np.linalg.norm(a, axis=1), np.linalg.norm(v, axis=1))
    path = Path(out_dir) / "fig-golf-a.png"
    plot_car_motion(motions, path)
    rows, reach = [], []
    for name, (t, acc, speed) in motions.items():
        reached = np.nonzero(speed * KMH >= 100.0)[0]
        to_100 = f"{t[reached[0]]:.2f}" if len(reached) else f"not within {t[-1]:.0f} s"
        rows.append([name, f"{acc.max():.2f}", to_100, f"{speed[-1] * KMH:.1f}"])
        reach.append(f"the {name.split('-')[-1]} car reaches 100 km/h at {t[reached[0]]:.1f} s"
                     if len(reached) else f"the {name.split('-')[-1]} car ends the "
                     f"{len(t) * (t[1] - t[0]):.0f} s run at {speed[-1] * KMH:.1f} km/h")
    return "\n".join([
        "## Fig. golf(a): the cars' acceleration and speed (UE2)", "",
        "The paper shows the measured 0-100 km/h runs of a diesel and an electric car (Meyn "
        "2015), applied along -y from rest at [30, 150, -30] m; the measurements are not public, "
        "so the scenarios use the physical surrogate of docs/physics.md section 10. The "
        "surrogate's profiles:", "", f"![Fig. golf(a)]({path.relative_to(base).as_posix()})", "",
        markdown_table(["car", "peak acceleration (m/s^2)", "0-100 km/h (s)",
                        "speed at the end (km/h)"], rows), "",
        "The paper's figure gives no numbers to compare beyond the 0-100 km/h test itself: "
        + ", and ".join(reach) + ".", ""])


def drone_section(out_dir, base):
    """drone(a)/(b): the synthetic flight's path, speed and acceleration."""
    sc = load_scenario("ue3")
    t, p = sc.true_positions()
    v = np.gradient(p, sc.config.T, axis=0)
    speed = np.linalg.norm(v, axis=1)
    acc = np.linalg.norm(np.gradient(v, sc.config.T, axis=0), axis=1)
    path = Path(out_dir) / "fig-drone-ab.png"
    plot_drone_motion(t, p, speed, acc, path)
    return "\n".join([
        "## Fig. drone(a)/(b): the flight's path, speed and acceleration (UE3)", "",
        "The paper uses TII flight 18a, 29-35 s (resampled to 1 kHz, x and y swapped); it is "
        "not obtainable here, so UE3 is a synthetic aggressive figure-eight (docs/physics.md "
        "section 10) with the flight's extremes. Centre at x = 20 m, 10 m below the RIS:", "",
        f"![Fig. drone(a)/(b)]({path.relative_to(base).as_posix()})", "",
        markdown_table(["quantity", "paper", "ours"], [
            ["peak speed (m/s)", "> 21", f"{speed.max():.1f}"],
            ["peak acceleration (m/s^2)", "> 52", f"{acc.max():.1f}"],
            ["extent of the path, x / y / z (m)", "-",
             " / ".join(f"{np.ptp(p[:, i]):.1f}" for i in range(3))]]), ""])
