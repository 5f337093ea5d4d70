"""Every figure the project draws, in one module: a run's power and trajectory, a study's figure
(loss curves, loss over time, loss surfaces, in the style of the paper's), and the delay
analysis. Functions take the data and a path and write the figure atomically; they compute
nothing of the model. Figures are matplotlib ``Figure`` objects (no pyplot), so drawing never
touches the user's backend.
"""

import math
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from .files import save_figure

COLOURS = {"ideal": "black", "naive": "tab:red", "ops": "tab:blue", "opa": "tab:green",
           "kf-cv": "tab:orange", "kf-ca": "tab:purple", "imm": "tab:brown",
           "adaptive": "tab:cyan"}
STYLES = {"kf-cv": "--", "kf-ca": "--", "imm": "-.", "adaptive": "-"}
RUN_DPI = 120
STUDY_DPI = 110


# --- one run ----------------------------------------------------------------------------------

def plot_power(result, out_dir):
    """Fig. Pr(c) style: received power of each scheme over time (first realisation)."""
    fig = Figure(figsize=(8, 4.5))
    ax = fig.subplots()
    for m in result.modes:
        loss = result.losses_db.get(m, {}).get("whole")
        label = m if loss is None else f"{m} (loss {loss:.3g} dB)"
        ax.plot(result.t, result.power_dbm[m][0], color=COLOURS.get(m), lw=1.2, label=label)
    cfg = result.scenario.config
    ax.set(xlabel="time (s)", ylabel="received power (dBm)",
           title=f"{result.scenario.name} ({result.scenario.profile}): t_d = {cfg.t_d * 1e3:g} ms, "
                 f"sigma_n = {cfg.sigma_n:g} m, {cfg.power} power, {cfg.reflection} reflection")
    ax.title.set_fontsize(9)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    save_figure(fig, Path(out_dir) / "power.png", RUN_DPI)


def plot_trajectory(result, out_dir):
    """Fig. Pr(a)/(b) style: x and y of the true path, the fixes and each prediction."""
    fig = Figure(figsize=(8, 6))
    axes = fig.subplots(2, 1, sharex=True)
    for i, ax in enumerate(axes):
        ax.plot(result.t, result.p[:, i], color="black", lw=1.5, label="exact")
        ax.plot(result.fix_t, result.fix_y[:, i], "o", color="gray", ms=4, label="fixes")
        for m in result.modes:
            if m != "ideal":
                ax.plot(result.t, result.r_hat[m][:, i], color=COLOURS.get(m), lw=1, label=m)
        ax.set_ylabel(f"{'xyz'[i]} (m)")
        ax.grid(alpha=0.3)
    axes[0].legend(ncol=5, fontsize=8)
    axes[-1].set_xlabel("time (s)")
    axes[0].set_title(f"{result.scenario.name}: true path, fixes and r_hat (predicted for t + t_d_hat)")
    fig.tight_layout()
    save_figure(fig, Path(out_dir) / "trajectory.png", RUN_DPI)



# --- a study ---------------------------------------------------------------------------------

def _panels(study, records, names):
    """Group records by the values of the parameters ``names``: [(title, records)]."""
    if not names:
        return [("", records)]
    groups = {}
    for r in records:
        key = tuple(r["params"].get(n) for n in names)
        groups.setdefault(key, []).append(r)
    return [(", ".join(f"{n} = {v}" for n, v in zip(names, key)), recs)
            for key, recs in groups.items()]


def _label_of(study, window):
    return f"average loss vs ideal (dB), {window} window"


def plot_study(study, records, path):
    """Draw the study's figure (kind ``lines``, ``series`` or ``surface``) into ``path``."""
    plot = study.plot
    kind = plot.get("kind", "lines")
    window = plot.get("window", "whole")
    panels = _panels(study, records, list(plot.get("panels", [])))
    modes = [m for m in plot.get("modes", study.modes) if m in study.modes]
    n = len(panels)
    cols = min(n, plot.get("columns", 2))
    rows = math.ceil(n / cols)
    subplot_kw = {"projection": "3d"} if kind == "surface" else {}
    fig = Figure(figsize=(6.2 * cols, 4.6 * rows))
    axes = fig.subplots(rows, cols, squeeze=False, subplot_kw=subplot_kw)
    for ax, (title, recs) in zip(axes.flat, panels):
        if kind == "lines":
            _draw_lines(ax, study, recs, modes, window)
        elif kind == "series":
            _draw_series(ax, study, recs, modes)
        else:
            _draw_surface(ax, study, recs, modes, window)
        ax.set_title(title, fontsize=9)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    fig.suptitle(f"{study.name}: {study.description}"[:140], fontsize=9)
    fig.tight_layout()
    save_figure(fig, path, STUDY_DPI)


def _draw_lines(ax, study, recs, modes, window):
    plot = study.plot
    x = plot["x"]
    others = [a for a in study.axes if a != x and a not in plot.get("panels", [])]
    groups = _panels(study, recs, others)
    styles = ["-", "--", ":", "-."]
    for gi, (gtitle, grecs) in enumerate(groups):
        grecs = sorted(grecs, key=lambda r: r["params"][x])
        xs = [r["params"][x] for r in grecs]
        for m in modes:
            ys = [r["losses_db"][m].get(window) for r in grecs]
            ys = [np.nan if y is None else y for y in ys]
            label = m if not gtitle else f"{m} ({gtitle})"
            ax.plot(xs, ys, marker="o", ms=3, lw=1.2, color=COLOURS.get(m),
                    ls=styles[gi % 4] if others else STYLES.get(m, "-"), label=label)
    ax.set_xscale(plot.get("xscale", "linear"))
    ax.set_yscale(plot.get("yscale", "linear"))
    ax.set_xlabel(plot.get("xlabel", x))
    ax.set_ylabel(plot.get("ylabel", _label_of(study, window)))
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, ncol=2)


def _draw_series(ax, study, recs, modes):
    for r in recs:
        s = r.get("series")
        if not s:
            continue
        for m in modes:
            ys = [np.nan if v is None else v for v in s[m]]
            ax.plot(s["t"], ys, lw=1.1, color=COLOURS.get(m), ls=STYLES.get(m, "-"),
                    label=m)
    for name, span in study.plot.get("shade", {}).items():
        ax.axvspan(*span, color="gray", alpha=0.12, label=name)
    ax.set_xlabel("time (s)")
    ax.set_ylabel(study.plot.get("ylabel", "average loss P_i - P_x (dB)"))
    ax.set_yscale(study.plot.get("yscale", "linear"))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)


def _draw_surface(ax, study, recs, modes, window):
    plot = study.plot
    xn, yn = plot["x"], plot["y"]
    xs = sorted({r["params"][xn] for r in recs})
    ys = sorted({r["params"][yn] for r in recs})
    tx = np.log10 if plot.get("xscale") == "log" else (lambda v: np.asarray(v, float))
    ty = np.log10 if plot.get("yscale") == "log" else (lambda v: np.asarray(v, float))
    X, Y = np.meshgrid(tx(xs), ty(ys), indexing="ij")
    index = {(r["params"][xn], r["params"][yn]): r for r in recs}
    for m in modes:
        Z = np.full(X.shape, np.nan)
        for i, xv in enumerate(xs):
            for j, yv in enumerate(ys):
                r = index.get((xv, yv))
                if r is not None and r["losses_db"][m].get(window) is not None:
                    Z[i, j] = r["losses_db"][m][window]
        ax.plot_surface(X, Y, Z, color=COLOURS.get(m), alpha=0.45, linewidth=0.3,
                        edgecolor=COLOURS.get(m), label=m)
    ax.set_xlabel(("log10 " if plot.get("xscale") == "log" else "") + plot.get("xlabel", xn))
    ax.set_ylabel(("log10 " if plot.get("yscale") == "log" else "") + plot.get("ylabel", yn))
    ax.set_zlabel("loss (dB)")
    ax.legend(fontsize=7)


# --- the delay analysis ----------------------------------------------------------------------

def _colour(label):
    return COLOURS.get(label.split(" ")[0])


def plot_analysis(result, out_dir):
    """Write ``frequency_response.png`` and ``noise_gain.png`` of a delay analysis (the dict of
    :func:`ris_predictive_control.cosim.delay_analysis.analyse`); returns their paths."""
    out_dir = Path(out_dir)
    omega, T_M = result["omega"], result["T_M"]
    f = omega / (2 * np.pi)
    fig = Figure(figsize=(12, 10))
    axes = fig.subplots(3, 2, sharex=True)
    for col, tau in enumerate(result["taus"]):
        ax_m, ax_p, ax_e = axes[:, col]
        ideal_phase = np.degrees(omega * tau)
        ax_p.plot(f, ideal_phase, color="black", lw=2, label=f"ideal advance exp(j w {tau * 1e3:g} ms)")
        for n, phase in result["pade_phase"][tau].items():
            ax_p.plot(f, np.degrees(phase), color="gray", lw=0.8, ls=":",
                      label=f"1 / Pade({n}) of the delay")
        ax_m.axhline(1.0, color="black", lw=2, label="ideal |exp(j w tau)| = 1")
        for label, G, E in result["curves"][tau]:
            ls = "-" if "sigma_n 1" not in label else "--"
            ax_m.plot(f, np.abs(G), color=_colour(label), ls=ls, lw=1.1, label=label)
            ax_p.plot(f, np.degrees(np.unwrap(np.angle(G))), color=_colour(label), ls=ls, lw=1.1)
            ax_e.plot(f, np.abs(E), color=_colour(label), ls=ls, lw=1.1, label=label)
        ax_m.set(title=f"tau = {tau * 1e3:g} ms ({'t_d' if col == 0 else 'T_M + t_d'})",
                 ylabel="|G|")
        ax_p.set(ylabel="phase (deg)")
        ax_e.set(ylabel="|G - exp(j w tau)|", xlabel="frequency of the motion (Hz)", yscale="log")
        for ax in (ax_m, ax_p, ax_e):
            ax.grid(alpha=0.3, which="both")
        ax_m.legend(fontsize=6)
        ax_p.legend(fontsize=6)
    fig.suptitle(f"Predictors as filters on the fixes (T_M = {T_M * 1e3:g} ms), up to the "
                 f"Nyquist frequency {1 / (2 * T_M):g} Hz", fontsize=10)
    fig.tight_layout()
    paths = [out_dir / "frequency_response.png", out_dir / "noise_gain.png"]
    save_figure(fig, paths[0], STUDY_DPI)

    fig = Figure(figsize=(7, 4.5))
    ax = fig.subplots()
    for label, (alphas, gains, dashed) in result["gain_curves"].items():
        ax.plot(alphas, gains, color=_colour(label), ls="--" if dashed else "-", label=label)
    for tau in result["taus"]:
        ax.axvline(tau / T_M, color="gray", lw=0.8, ls=":")
    ax.set(xlabel="look-ahead tau / T_M", ylabel="white-noise gain (std r_hat / std fix)",
           yscale="log", title="Noise gain of the predictors")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, paths[1], STUDY_DPI)
    return paths
