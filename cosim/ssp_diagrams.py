"""The figures of docs/ssp.md: the SSP system and its timing on a fixed-step master (drawn on
matplotlib's Figure directly, so no backend is touched).

``python -m ris_predictive_control.cosim.ssp_diagrams docs/figures`` writes ``ssp-system.png``,
``ssp-tdma.png`` (the system of K UEs) and ``ssp-timing.png``; the step offsets drawn come from
:mod:`.ssp` (the exporter's mapping).
"""

import sys
from pathlib import Path

from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from .ssp import CONTROLLER_LAG_STEPS, LOCALIZER_LAG_STEPS, OUTPUT_LAG_STEPS

BOXES = (("trajectory", "UETrajectory", "table -> p"),
         ("localizer", "Localizer", "sample & hold\n+ noise / replay"),
         ("controller", "RISController", "observer, predictor,\nbeamformer, LUT"),
         ("channel", "RISChannel", "delay line,\nGamma(V), power"))


def system_figure(path):
    """Block diagram of the four components and their connections."""
    fig = Figure(figsize=(11, 3.4))
    ax = fig.subplots()
    x = {name: 1.2 + 3.3 * i for i, (name, _, _) in enumerate(BOXES)}
    for name, title, body in BOXES:
        ax.add_patch(Rectangle((x[name] - 0.95, 0.9), 1.9, 1.2, fill=True,
                                   facecolor="#e8eef7", edgecolor="#334"))
        ax.text(x[name], 1.75, title, ha="center", va="center", weight="bold")
        ax.text(x[name], 1.28, body, ha="center", va="center", fontsize=8)
    arrows = (("trajectory", "localizer", "p[3]"), ("localizer", "controller", "y[3], y_time"),
              ("controller", "channel", "V[30,30],\nr_hat[3]"))
    for a, b, label in arrows:
        ax.annotate("", xy=(x[b] - 0.95, 1.5), xytext=(x[a] + 0.95, 1.5),
                    arrowprops=dict(arrowstyle="->", color="#334"))
        ax.text((x[a] + x[b]) / 2, 1.6, label, ha="center", va="bottom", fontsize=8)
    ax.annotate("", xy=(x["channel"], 0.9), xytext=(x["trajectory"], 0.9),
                arrowprops=dict(arrowstyle="->", color="#334",
                                connectionstyle="arc3,rad=0.25"))
    ax.text((x["trajectory"] + x["channel"]) / 2, 0.05, "p[3] (true position)", ha="center",
            fontsize=8)
    ax.annotate("", xy=(x["channel"] + 1.6, 1.5), xytext=(x["channel"] + 0.95, 1.5),
                arrowprops=dict(arrowstyle="->", color="#334"))
    ax.text(x["channel"] + 1.65, 1.5, "P_r, P_ideal,\nloss", va="center", fontsize=8)
    ax.set_xlim(0, x["channel"] + 2.6)
    ax.set_ylim(-0.2, 2.4)
    ax.axis("off")
    ax.set_title("The closed loop as an SSP system (FMI 2 components, one connection per scalar)",
                 fontsize=10)
    fig.savefig(path, dpi=130, bbox_inches="tight")


def _box(ax, x, y, title, body, w=1.9, h=0.9):
    ax.add_patch(Rectangle((x - w / 2, y - h / 2), w, h, fill=True, facecolor="#e8eef7",
                           edgecolor="#334"))
    ax.text(x, y + 0.15, title, ha="center", va="center", weight="bold", fontsize=9)
    ax.text(x, y - 0.2, body, ha="center", va="center", fontsize=7)


def _arrow(ax, start, end, label="", offset=(0.0, 0.08)):
    ax.annotate("", xy=end, xytext=start, arrowprops=dict(arrowstyle="->", color="#334"))
    if label:
        ax.text((start[0] + end[0]) / 2 + offset[0], (start[1] + end[1]) / 2 + offset[1], label,
                ha="center", va="bottom", fontsize=7)


def tdma_figure(path, K=3):
    """The system of K UEs (TDMA): a trajectory and a localizer per UE, the scheduler (the
    receiving UE's position) and the announcer (the UE each setting is for)."""
    fig = Figure(figsize=(11, 4.6))
    ax = fig.subplots()
    rows = [3.2 - 1.2 * i for i in range(K)]
    for k, y in enumerate(rows, start=1):
        _box(ax, 1.2, y, f"trajectory{k}", "UETrajectory")
        _box(ax, 4.2, y, f"localizer{k}", "Localizer")
        _arrow(ax, (2.15, y), (3.25, y), "p[3]")
        _arrow(ax, (5.15, y), (6.6, 1.2 + 0.25 * (2 - k)), f"y[{k},:], y_time[{k}]")
        _arrow(ax, (1.2, y - 0.45), (4.2, -0.55 + 0.12 * (K - k)), "")
    _box(ax, 7.5, 1.2, "controller", "RISController\nK, slot, switch_ahead", h=1.1)
    _box(ax, 4.2, -0.9, "scheduler", "Scheduler, lag T:\nreceiving UE's p")
    _box(ax, 7.5, -0.9, "announcer", "Scheduler, lag T,\nlead t_d_hat (or 0)")
    _box(ax, 10.5, 1.2, "channel", "RISChannel\ndelay line t_d", h=1.1)
    _arrow(ax, (5.15, -0.9), (9.55, 0.8), "p[3]", offset=(1.4, 0.05))
    _arrow(ax, (7.5, -0.45), (7.5, 0.65), "ue", offset=(0.15, -0.05))
    _arrow(ax, (8.45, 1.2), (9.55, 1.2), "V[30,30],\nr_hat[3]")
    _arrow(ax, (11.45, 1.2), (12.1, 1.2))
    ax.text(12.15, 1.2, "P_r, P_ideal,\nloss", va="center", fontsize=8)
    ax.text(2.6, -0.75, "p1 .. pK", fontsize=7)
    ax.set_xlim(0, 13.2)
    ax.set_ylim(-1.6, 3.8)
    ax.axis("off")
    ax.set_title(f"The TDMA loop as an SSP system (K = {K} UEs drawn; K <= 4 on FMI 2)",
                 fontsize=10)
    fig.savefig(path, dpi=130, bbox_inches="tight")


def timing_figure(path, points=7):
    """Which reference step each component's output holds at each communication point."""
    rows = (("trajectory", "p of step k", 0),
            ("localizer", "fix held at step k-1", LOCALIZER_LAG_STEPS),
            ("controller", "setting of step k-2", CONTROLLER_LAG_STEPS),
            ("channel", "P of step k-1", OUTPUT_LAG_STEPS))
    fig = Figure(figsize=(10, 3.6))
    ax = fig.subplots()
    for j in range(points):
        ax.text(j, len(rows), f"t_{j}", ha="center", weight="bold")
    for i, (name, meaning, lag) in enumerate(rows):
        y = len(rows) - 1 - i
        ax.text(-0.7, y, f"{name}\n({meaning})", ha="right", va="center", fontsize=8)
        for j in range(points):
            step = max(j - lag, 0)
            ax.text(j, y, str(step), ha="center", va="center",
                    color="#999" if j < lag else "black")
            if i and j + 1 < points:
                ax.annotate("", xy=(j + 1 - 0.15, y + 0.15), xytext=(j + 0.15, y + 0.85),
                            arrowprops=dict(arrowstyle="->", color="#c55", lw=0.8))
    ax.text(points - 0.5, -0.9, "red: the master moves a value one communication step along a "
            "connection (at t_0 it resolves the chain at once); grey: the start value held",
            ha="right", fontsize=8)
    ax.set_xlim(-3.2, points)
    ax.set_ylim(-1.2, len(rows) + 0.5)
    ax.axis("off")
    ax.set_title("Reference step k held by each output at each communication point "
                 "(libcosim, fixed step T)", fontsize=10)
    fig.savefig(path, dpi=130, bbox_inches="tight")


if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
    out.mkdir(parents=True, exist_ok=True)
    system_figure(out / "ssp-system.png")
    tdma_figure(out / "ssp-tdma.png")
    timing_figure(out / "ssp-timing.png")
    print(f"wrote {out / 'ssp-system.png'}, {out / 'ssp-tdma.png'}, {out / 'ssp-timing.png'}")
