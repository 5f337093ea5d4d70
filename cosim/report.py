"""The files of one run: summary.json, timeseries.csv, power.png, trajectory.png.

The files are published together (:mod:`~ris_predictive_control.cosim.files`): all of them
or, when one cannot be written (a full disk, a folder in the way), none, and never a truncated
one. No file holds NaN or infinity: :func:`~ris_predictive_control.cosim.run.simulate` refuses
a run whose powers are not finite, and the writers check it again.
"""

import json
from pathlib import Path

import numpy as np

from ..controller.predictor import latest_fix
from ..physics.constants import NOISE_DBM
from .files import atomic_write, check_targets, published_together
from .plots import plot_power, plot_trajectory

RUN_FILES = ("summary.json", "timeseries.csv", "power.png", "trajectory.png")


def summary(result):
    """The summary dictionary of a :class:`~ris_predictive_control.cosim.run.Result`."""
    sc = result.scenario
    return {
        "scenario": sc.name,
        "profile": sc.profile,
        "engine": result.engine,
        "fmi": result.extra.get("fmi"),
        "engines": result.extra.get("engines"),
        "parameters": {**sc.config.as_dict(), "trajectory": sc.trajectory, "modes": result.modes},
        "losses_db": result.losses_db,
        **({"rates_bps_hz": result.extra["rates"], "noise_dbm": NOISE_DBM}
           if "rates" in result.extra else {}),
        "mean_power_dbm": {m: float(np.mean(p)) for m, p in result.power_dbm.items()},
        "wall_s": result.wall_s,
    }


def write_summary(result, out_dir):
    """Write ``summary.json`` into ``out_dir``; returns the dictionary written."""
    data = summary(result)
    text = json.dumps(data, indent=2, allow_nan=False)      # NaN or infinity: a bug, not JSON
    atomic_write(Path(out_dir) / "summary.json", lambda f: f.write(text))
    return data


def write_timeseries(result, out_dir):
    """time, true position, held fix, and each scheme's predicted position and power (first
    realisation)."""
    idx = latest_fix(result.fix_t, result.t)
    columns = {"time_s": result.t}
    for i, axis in enumerate("xyz"):
        columns[f"p_{axis}_m"] = result.p[:, i]
    columns["fix_time_s"] = result.fix_t[idx]
    for i, axis in enumerate("xyz"):
        columns[f"fix_{axis}_m"] = result.fix_y[idx, i]
    for m in result.modes:
        if m != "ideal":
            for i, axis in enumerate("xyz"):
                columns[f"{m}_r_hat_{axis}_m"] = result.r_hat[m][:, i]
    for m in result.modes:
        columns[f"{m}_power_dBm"] = result.power_dbm[m][0]
    data = np.column_stack(list(columns.values()))
    if not np.all(np.isfinite(data)):
        raise ValueError("the time series holds a value that is not finite")

    def write(f):
        f.write(",".join(columns) + "\n")
        np.savetxt(f, data, delimiter=",", fmt="%.12g")
    atomic_write(Path(out_dir) / "timeseries.csv", write)


def _table(values, windows):
    """Plain-text table: one row per scheme of ``values`` ({scheme: {window: number}}), one
    column per window."""
    lines = [f"{'scheme':<8}" + "".join(f"{w:>12}" for w in windows)]
    for m, row in values.items():
        lines.append(f"{m:<8}" + "".join(f"{row[w]:>12.4g}" for w in windows))
    return "\n".join(lines)


def loss_table(result):
    """Plain-text loss table (dB) for the terminal."""
    return _table(result.losses_db, list(result.windows))


def rate_table(result):
    """Plain-text table of the spectral efficiency (bit/s/Hz) of a TDMA run: the sum rate
    (``whole``) and each UE's rate in its own slots, every scheme; '' for one UE."""
    rates = result.extra.get("rates")
    if not rates:
        return ""
    return _table(rates, [w for w in result.windows if w == "whole" or w.startswith("ue-")])


def write_all(result, out_dir):
    """Write every result file (:data:`RUN_FILES`) into ``out_dir`` (created if needed): all of
    them or none."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    check_targets(out_dir / name for name in RUN_FILES)
    with published_together():
        write_timeseries(result, out_dir)
        plot_power(result, out_dir)
        plot_trajectory(result, out_dir)
        write_summary(result, out_dir)      # renamed last: a summary describes the files beside it
