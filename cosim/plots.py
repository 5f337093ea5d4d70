"""Every figure the project draws, in one module: a run's power and trajectory, a study's figure
(loss curves, loss over time, loss surfaces, in the style of the paper's), and the delay
analysis. Functions take the data and a path and write the figure atomically; they compute
nothing of the model. Figures are matplotlib ``Figure`` objects (no pyplot), so drawing never
touches the user's backend.
"""

import math
import re
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from .estimates import point_estimate
from .files import save_figure

COLOURS = {"ideal": "black", "naive": "tab:red", "ops": "tab:blue", "opa": "tab:green",
           "kf-cv": "tab:orange", "kf-ca": "tab:purple", "imm": "tab:brown",
           "adaptive": "tab:cyan", "ideal-q": "black"}
STYLES = {"kf-cv": "--", "kf-ca": "--", "imm": "-.", "adaptive": "-", "ideal-q": ":"}
RUN_DPI = 120
STUDY_DPI = 110


# --- one run ----------------------------------------------------------------------------------

def plot_power(result, out_dir):
    """Fig. Pr(c) style: received power of each scheme over time and, below, its loss against
    the ideal (the dB differences are invisible on the absolute scale); first realisation."""
    fig = Figure(figsize=(8, 6.5))
    top, bottom = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 2]})
    _draw_power(top, bottom, result, 0)
    cfg = result.scenario.config
    top.set_title(f"{result.scenario.name} ({result.scenario.profile}): t_d = "
                  f"{cfg.t_d * 1e3:g} ms, sigma_n = {cfg.sigma_n:g} m, {cfg.power} power, "
                  f"{cfg.reflection} reflection\nrealisation 1 of {cfg.realizations} shown "
                  "(losses in the legend: the mean over all)", fontsize=9)
    _run_margins(fig, top=0.55)
    save_figure(fig, Path(out_dir) / "power.png", RUN_DPI)


def _run_margins(fig, top):
    """Fixed margins (inches; ``top`` for the title) for a run's figures, wide enough for their
    labels: tight_layout would measure every label, about a third of a figure's drawing time,
    and these two figures are the main job's."""
    width, height = fig.get_size_inches()
    fig.subplots_adjust(left=0.9 / width, right=1 - 0.15 / width, bottom=0.6 / height,
                        top=1 - top / height, hspace=0.35 / height * len(fig.axes))


def _draw_power(top, bottom, result, row, band=False):
    """Power (top) and loss against the ideal (bottom) of realisation ``row``; with ``band``,
    the loss's mean +- one standard error over the realisations, shaded."""
    ideal = result.power_dbm["ideal"]
    for m in result.modes:
        loss = result.losses_db.get(m, {}).get("whole")
        label = m if loss is None else f"{m} (loss {loss:.3g} dB)"
        top.plot(result.t, result.power_dbm[m][row], color=COLOURS.get(m), lw=1.1, label=label)
        if m == "ideal":
            continue
        diff = ideal - result.power_dbm[m]
        bottom.plot(result.t, diff[row], color=COLOURS.get(m), lw=0.9, label=m)
        if band and diff.shape[0] > 1:
            mean = diff.mean(axis=0)
            se = diff.std(axis=0, ddof=1) / np.sqrt(diff.shape[0])
            bottom.fill_between(result.t, mean - se, mean + se, color=COLOURS.get(m),
                                alpha=0.25, lw=0)
    top.set_ylabel("received power (dBm)")
    bottom.set(xlabel="time (s)", ylabel="loss vs ideal (dB)")
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
    top.legend(fontsize=8)


def plot_trajectory(result, out_dir):
    """Fig. Pr(a)/(b) style: the true path, the fixes and each prediction, per coordinate (z
    too where it varies)."""
    axes_shown = [i for i in range(3) if i < 2 or np.ptp(result.p[:, 2]) > 1e-9]
    fig = Figure(figsize=(8, 3 * len(axes_shown)))
    axes = fig.subplots(len(axes_shown), 1, sharex=True)
    _draw_prediction(axes, result, axes_shown)
    axes[0].set_title(f"{result.scenario.name}: true path, fixes and r_hat (predicted for "
                      "t + t_d_hat); realisation 1")
    _run_margins(fig, top=0.4)
    save_figure(fig, Path(out_dir) / "trajectory.png", RUN_DPI)


def _draw_prediction(axes, result, coordinates):
    for ax, i in zip(axes, coordinates):
        ax.plot(result.t, result.p[:, i], color="black", lw=1.5, label="exact")
        ax.plot(result.fix_t, result.fix_y[:, i], "o", color="gray", ms=4, label="fixes")
        for m in result.modes:
            if m != "ideal":
                ax.plot(result.t, result.r_hat[m][:, i], color=COLOURS.get(m), lw=1, label=m)
        ax.set_ylabel(f"{'xyz'[i]} (m)")
        ax.grid(alpha=0.3)
    axes[0].legend(ncol=5, fontsize=8)
    axes[-1].set_xlabel("time (s)")


# --- the paper's other figures ----------------------------------------------------------------

def plot_prediction(clean, noisy, path):
    """Fig. Pr: (a) x, y without noise, (b) with noise, (c) power and (d) loss vs ideal of the
    noisy run (its first realisation; the loss's mean +- se over all shaded)."""
    fig = Figure(figsize=(12, 8))
    grid = fig.add_gridspec(2, 2)
    for col, (result, tag) in enumerate(((clean, "(a)"), (noisy, "(b)"))):
        sub = grid[0, col].subgridspec(2, 1, hspace=0.05)
        axes = [fig.add_subplot(sub[0])]
        axes.append(fig.add_subplot(sub[1], sharex=axes[0]))
        _draw_prediction(axes, result, [0, 1])
        axes[0].set_title(f"{tag} sigma_n = {result.scenario.config.sigma_n:g} m", fontsize=9)
    sub = grid[1, :].subgridspec(1, 2, wspace=0.25)
    top, bottom = fig.add_subplot(sub[0]), fig.add_subplot(sub[1])
    _draw_power(top, bottom, noisy, 0, band=True)
    top.set_title("(c) received power, the realisation of (b)", fontsize=9)
    bottom.set_title("(d) loss vs ideal (shaded: mean +- se)", fontsize=9)
    bottom.set_xlabel("time (s)")
    fig.tight_layout()
    save_figure(fig, path, STUDY_DPI)


def plot_car_motion(motions, path):
    """golf(a): acceleration and speed of each car over time; ``motions``: name -> (t, |a|,
    |v|) in s, m/s^2, m/s."""
    fig = Figure(figsize=(8, 5))
    acc_ax, speed_ax = fig.subplots(2, 1, sharex=True)
    for name, (t, acc, speed) in motions.items():
        acc_ax.plot(t, acc, lw=1.2, label=name)
        speed_ax.plot(t, speed * 3.6, lw=1.2, label=name)
    speed_ax.axhline(100, color="gray", ls=":", lw=1, label="100 km/h")
    acc_ax.set_ylabel("acceleration (m/s^2)")
    speed_ax.set(xlabel="time (s)", ylabel="speed (km/h)")
    for ax in (acc_ax, speed_ax):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path, STUDY_DPI)


def plot_drone_motion(t, p, speed, acc, path):
    """drone(a)/(b): the 3-D path and the speed and acceleration magnitudes over time."""
    fig = Figure(figsize=(11, 4.5))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax3.plot(p[:, 0], p[:, 1], p[:, 2], lw=1, color="tab:blue")
    ax3.set(xlabel="x (m)", ylabel="y (m)", zlabel="z (m)", title="(a) path")
    ax = fig.add_subplot(1, 2, 2)
    ax.plot(t, speed, color="tab:blue", lw=1.1, label="speed (m/s)")
    ax.plot(t, acc, color="tab:red", lw=1.1, label="acceleration (m/s^2)")
    ax.set(xlabel="time (s)", title="(b) speed and acceleration magnitudes")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path, STUDY_DPI)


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
    """Draw the study's figure into ``path``: ``lines`` (loss vs x, one panel per value of the
    ``panels`` axes), ``surface`` (drawn as slices: loss vs x, one panel per y value, so that
    the lowest scheme and the error bands can be read), ``bars`` (x is a category such as the
    scenario) or ``series`` (loss over time). Every stochastic value carries one standard
    error (band or bar)."""
    plot = study.plot
    kind = plot.get("kind", "lines")
    window = plot.get("window", "whole")
    names = list(plot.get("panels", [])) + ([plot["y"]] if kind == "surface" else [])
    modes = [m for m in plot.get("modes", study.reported_modes) if m in study.reported_modes]
    panels = [(title, recs, group) for group in _mode_groups(kind, modes)
              for title, recs in _panels(study, records, names)]
    n = len(panels)
    cols = min(n, plot.get("columns", 3 if kind == "surface" else 2))
    rows = math.ceil(n / cols)
    fig = Figure(figsize=(6.2 * cols, 4.6 * rows))
    axes = fig.subplots(rows, cols, squeeze=False)
    for ax, (title, recs, modes) in zip(axes.flat, panels):
        if kind == "series":
            _draw_series(ax, study, recs, modes)
        elif kind == "bars":
            _draw_bars(ax, study, recs, modes, window)
        else:
            _draw_lines(ax, study, recs, modes, window, names)
        if kind in ("lines", "surface", "series"):
            _draw_paper(ax, study, recs, modes)
        ax.legend(fontsize=7, ncol=2)
        ax.set_title(title, fontsize=9)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    fig.suptitle(f"{study.name}: {study.description}"[:140], fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    save_figure(fig, path, STUDY_DPI)


def _mode_groups(kind, modes):
    """Lines of more than four modes are split into two rows of panels, so that seven curves
    do not hide each other: the paper's schemes, and the reference predictors beside OPS."""
    paper = [m for m in modes if m in ("naive", "ops", "opa")]
    reference = [m for m in modes if m not in paper]
    if kind not in ("lines", "series") or len(modes) <= 4 or not paper or not reference:
        return [modes]
    return [paper, (["ops"] if "ops" in modes else []) + reference]


def paper_value(text):
    """The number in a paper entry such as "slightly > 4.3", "~0.3" or "5.6e-4"; None for
    words ("> OPS", "drops sharply")."""
    match = re.search(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?", text or "")
    return float(match.group()) if match else None


def _draw_paper(ax, study, recs, modes):
    """The paper's values where it prints numbers, as black-edged markers in the mode's colour
    (at one x), dashed segments (over a range of x, or a window of time) or a dotted line (a
    value for the whole figure), labelled "paper"."""
    plot, labelled = study.plot, False
    x = "t" if plot.get("kind") == "series" else plot.get("x")
    for check in study.paper:
        where = dict(check.get("where", {}))
        at = where.pop(x, None)
        if any(not all(r["params"].get(k) == v for r in recs) for k, v in where.items()
               if not isinstance(v, dict)):
            continue                          # the check is about another panel's points
        span = plot.get("shade", {}).get(check.get("window")) if x == "t" else None
        if not span and check.get("reduce") != "peak" and \
                check.get("window", plot.get("window", "whole")) != plot.get("window", "whole"):
            continue                          # the paper's value is of another window
        for mode in modes:
            value = paper_value(check.get("paper", {}).get(mode))
            if value is None or (plot.get("yscale") == "log" and value <= 0):
                continue
            style = dict(color=COLOURS.get(mode), label=None if labelled else "paper")
            if isinstance(at, (int, float)):
                ax.plot([at], [value], marker="*", ms=11, mec="black", ls="", **style)
            elif isinstance(at, dict) or span:
                lo, hi = span or (at.get("min", min(r["params"][x] for r in recs)),
                                  at.get("max", max(r["params"][x] for r in recs)))
                ax.plot([lo, hi], [value, value], ls="--", lw=2, **style)
            else:
                ax.axhline(value, ls=":", lw=1.5, **style)
            labelled = True


def _with_errors(recs, mode, window):
    """(values, standard errors) of the records' ``mode`` loss, NaN where missing."""
    estimates = [point_estimate(r, mode, window) for r in recs]
    return (np.array([np.nan if e is None else e.value for e in estimates]),
            np.array([np.nan if e is None or e.se is None else e.se for e in estimates]))


def _tick_order(value):
    """Numbers ascending, then words (a categorical axis such as bits: 1, 2, 3, 4,
    continuous)."""
    return (1, value, 0) if isinstance(value, str) else (0, "", value)


def _draw_lines(ax, study, recs, modes, window, panel_names):
    plot = study.plot
    x = plot["x"]
    others = [a for a in study.axes if a != x and a not in panel_names]
    groups = _panels(study, recs, others)
    styles = ["-", "--", ":", "-."]
    categorical = plot.get("xcategorical", False)
    ticks = sorted({r["params"][x] for r in recs}, key=_tick_order)
    for gi, (gtitle, grecs) in enumerate(groups):
        grecs = sorted(grecs, key=lambda r: _tick_order(r["params"][x]))
        xs = [r["params"][x] for r in grecs]
        pos = np.array([ticks.index(v) for v in xs] if categorical else xs, float)
        for m in modes:
            ys, se = _with_errors(grecs, m, window)
            label = m if not gtitle else f"{m} ({gtitle})"
            if plot.get("yscale") == "log":
                ys = np.where(ys > 0, ys, np.nan)       # an exact 0 has no place on a log axis
            ax.plot(pos, ys, marker="o", ms=3, lw=1.2, color=COLOURS.get(m),
                    ls=styles[gi % 4] if others else STYLES.get(m, "-"), label=label)
            if np.isfinite(se).any():
                ax.fill_between(pos, ys - se, ys + se, color=COLOURS.get(m), alpha=0.2, lw=0)
    if categorical:
        ax.set_xticks(range(len(ticks)), [str(v) if isinstance(v, str) else f"{v:g}"
                                          for v in ticks])
    else:
        ax.set_xscale(plot.get("xscale", "linear"))
    ax.set_yscale(plot.get("yscale", "linear"))
    ax.set_xlabel(plot.get("xlabel", x))
    ax.set_ylabel(plot.get("ylabel", _label_of(study, window)))
    ax.grid(alpha=0.3, which="both")


def _draw_bars(ax, study, recs, modes, window):
    x = study.plot["x"]
    categories = list(dict.fromkeys(r["params"][x] for r in recs))
    width = 0.8 / max(1, len(modes))
    for i, m in enumerate(modes):
        ordered = [next(r for r in recs if r["params"][x] == c) for c in categories]
        ys, se = _with_errors(ordered, m, study.plot.get("window", window))
        ax.bar(np.arange(len(categories)) + (i - (len(modes) - 1) / 2) * width, ys, width,
               yerr=np.where(np.isfinite(se), se, 0), color=COLOURS.get(m), label=m,
               capsize=2)
    ax.set_xticks(range(len(categories)), [str(c) for c in categories])
    ax.set_ylabel(study.plot.get("ylabel", _label_of(study, window)))
    ax.grid(alpha=0.3, axis="y")


def _draw_series(ax, study, recs, modes):
    for r in recs:
        s = r.get("series")
        if not s:
            continue
        for m in modes:
            ys = np.array([np.nan if v is None else v for v in s[m]])
            ax.plot(s["t"], ys, lw=1.1, color=COLOURS.get(m), ls=STYLES.get(m, "-"),
                    label=m)
            se = np.array([np.nan if v is None else v for v in s.get("se", {}).get(m, [])])
            if len(se) == len(ys) and np.isfinite(se).any():
                ax.fill_between(s["t"], ys - se, ys + se, color=COLOURS.get(m), alpha=0.2, lw=0)
    for name, span in study.plot.get("shade", {}).items():
        ax.axvspan(*span, color="gray", alpha=0.12, label=name)
    ax.set_xlabel("time (s)")
    ax.set_ylabel(study.plot.get("ylabel", "average loss P_i - P_x (dB)"))
    ax.set_yscale(study.plot.get("yscale", "linear"))
    ax.grid(alpha=0.3)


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


def plot_switch(panels, path, modes=("naive", "opa", "adaptive")):
    """The TDMA figure: per K (columns) the system loss (top) and the sum rate (bottom) against
    the slot length, each mode with the setting prepared ahead (solid) and with the naive
    switch (dashed), the ideal beam's sum rate in black. ``panels``: K -> [(slot, ahead
    record, naive-switch record)] (:func:`~ris_predictive_control.cosim.tdma_report.pairs`)."""
    fig = Figure(figsize=(3.6 * len(panels), 6.4), layout="constrained")
    axes = fig.subplots(2, len(panels), squeeze=False, sharex=True)
    for col, (K, rows) in enumerate(panels.items()):
        slots = [slot for slot, _, _ in rows]
        top, bottom = axes[0][col], axes[1][col]
        for m in modes:
            for i, style in ((1, "-"), (2, "--")):
                loss = [point_estimate(r[i], m, "whole").value for r in rows]
                top.plot(slots, loss, style, color=_colour(m), marker=".",
                         label=f"{m}, {'ahead' if i == 1 else 'naive switch'}")
        for m, colour in (("ideal", "black"), ("opa", _colour("opa"))):
            for i, style in ((1, "-"), (2, "--")):
                rate = [np.mean(r[i]["rates"][m]["whole"]) for r in rows]
                if m == "ideal" and i == 2:
                    continue                       # the ideal beam has no switch to choose
                bottom.plot(slots, rate, style, color=colour, marker=".",
                            label=m if m == "ideal" else
                            f"{m}, {'ahead' if i == 1 else 'naive switch'}")
        top.set(title=f"K = {K}", xscale="log", yscale="log")
        bottom.set(xscale="log", xlabel="slot length (s)")
        for ax in (top, bottom):
            ax.grid(True, which="both", alpha=0.3)
        if col == 0:
            top.set_ylabel("system loss vs ideal (dB)")
            bottom.set_ylabel("sum rate (bit/s/Hz)")
    axes[0][0].legend(fontsize=7)
    axes[1][0].legend(fontsize=7)
    save_figure(fig, path)

