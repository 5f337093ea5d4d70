"""The point store of a sweep: ``points.jsonl`` (one JSON line per finished point, flushed and
fsync'ed, so an interrupted sweep loses nothing) and the results derived from it after every
sweep: ``results.csv``, ``results.json`` and the study's figure, each written atomically.
"""

import csv
import io
import json
import math
import os
from pathlib import Path

from ..files import atomic_write
from ..plots import plot_study

RESULTS_FILE = "points.jsonl"


def finite_or_none(x):
    """A float for JSON (which has no NaN or infinity): None where ``x`` is not finite."""
    return None if x is None or not math.isfinite(x) else float(x)


def read_records(path):
    """Records of a ``points.jsonl`` file by key (a damaged or truncated line is skipped)."""
    records = {}
    path = Path(path)
    if not path.exists():
        return records
    for line in path.read_text().splitlines():
        try:
            rec = json.loads(line)
        except json.JSONDecodeError:
            continue
        if isinstance(rec, dict) and "key" in rec:
            records[rec["key"]] = rec
    return records


def append_record(path, record):
    """Append one record as a JSON line, flushed and fsync'ed before returning."""
    path = Path(path)
    with open(path, "a+b") as f:
        f.seek(0, os.SEEK_END)
        if f.tell():                      # finish a line an interrupted writer left open
            f.seek(-1, os.SEEK_END)
            if f.read(1) != b"\n":
                f.write(b"\n")
        f.write((json.dumps(record, allow_nan=False) + "\n").encode())
        f.flush()
        os.fsync(f.fileno())


def windows_of(records):
    """Loss windows present in the records, in first-seen order."""
    seen = {}
    for rec in records:
        for losses in rec["losses_db"].values():
            seen.update(dict.fromkeys(losses))
    return list(seen)


def write_csv(study, records, path):
    """One row per grid point: the axis values, then ``<mode>:<window>`` losses in dB."""
    axes = list(study.axes)
    windows = windows_of(records)
    columns = [f"{m}:{w}" for m in study.modes for w in windows]

    def write(f):
        w = csv.writer(f)
        w.writerow(axes + ["seed", "realizations"] + columns)
        for rec in records:
            row = [rec["params"][a] for a in axes] + [rec["seed"], rec["realizations"]]
            row += ["" if rec["losses_db"][m].get(win) is None else f"{rec['losses_db'][m][win]:.6g}"
                    for m in study.modes for win in windows]
            w.writerow(row)
    atomic_write(path, write)


def write_json(study, records, path):
    """The study (after quick overrides) and every point's record (the per-realisation losses
    stay in ``points.jsonl``)."""
    data = {"study": study.data, "points": [{k: v for k, v in r.items()
                                             if k not in ("key", "per_realization")}
                                            for r in records]}
    atomic_write(path, lambda f: json.dump(data, f, indent=1, allow_nan=False))


def write_outputs(study, records, out_dir):
    """Regenerate ``results.csv``, ``results.json`` and the plot from ``records``."""
    out_dir = Path(out_dir)
    files = {"csv": out_dir / "results.csv", "json": out_dir / "results.json",
             "plot": out_dir / f"{study.name}.png"}
    write_csv(study, records, files["csv"])
    write_json(study, records, files["json"])
    plot_study(study, records, files["plot"])
    return files


def summary_table(study, records, window=None):
    """Plain-text table of the losses (dB) of every point, for the terminal."""
    window = window or study.plot.get("window", "whole")
    axes = list(study.axes)
    out = io.StringIO()
    out.write("".join(f"{a:>14}" for a in axes) + "".join(f"{m:>10}" for m in study.modes) + "\n")
    for rec in records:
        out.write("".join(f"{rec['params'][a]:>14}" if isinstance(rec['params'][a], str)
                          else f"{rec['params'][a]:>14.4g}" for a in axes))
        for m in study.modes:
            v = rec["losses_db"][m].get(window)
            out.write(f"{'-':>10}" if v is None else f"{v:>10.4g}")
        out.write("\n")
    return out.getvalue().rstrip("\n")
