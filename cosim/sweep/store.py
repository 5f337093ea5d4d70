"""The point store of a sweep: ``points.jsonl`` (one JSON line per finished point, flushed and
fsync'ed, so an interrupted sweep loses nothing) and the results derived from it after every
sweep: ``results.csv``, ``results.json`` and the study's figure, each written atomically.

Nothing read back from ``points.jsonl`` is trusted before :func:`record_problem` has checked its
whole structure: a damaged line is skipped with a warning naming the file and the line (its
point is then computed again), and an incomplete last line - a writer killed mid-line - is cut
off by rewriting the file atomically. JSON has no NaN or infinity: a loss that is not finite is
stored as null, and a line holding such a number is damaged.
"""

import csv
import io
import json
import math
import os
import stat
import warnings
from pathlib import Path

from ...physics.datafiles import read_json
from ..files import atomic_write, published_together
from ..plots import plot_study
from ..run import RunWarning, result_modes

RESULTS_FILE = "points.jsonl"
RESULT_FILES = ("results.csv", "results.json")
# Fields every stored record has, with their JSON types (``series``, ``peaks`` optional).
_RECORD_FIELDS = {"key": str, "study": str, "params": dict, "seed": int, "scenario": str,
                  "profile": str, "engine": str, "engines": dict, "realizations": int,
                  "n_steps": int, "losses_db": dict, "per_realization": dict,
                  "wall_s": (int, float)}


def warn(message):
    """Issue ``message`` as a :class:`~ris_predictive_control.cosim.run.RunWarning` (one line
    ``ris-cosim: warning: ...`` on the command line)."""
    warnings.warn(message, RunWarning, stacklevel=2)


def finite_or_none(x):
    """A float for JSON (which has no NaN or infinity): None where ``x`` is not finite."""
    return None if x is None or not math.isfinite(x) else float(x)


# --- checking what is read back ---------------------------------------------------------------

def _is_finite_number(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _is_loss(x):
    return x is None or _is_finite_number(x)


def _finite_json(value):
    """True if ``value`` holds no NaN or infinite number anywhere."""
    if isinstance(value, float):
        return math.isfinite(value)
    if isinstance(value, dict):
        return all(_finite_json(v) for v in value.values())
    if isinstance(value, list):
        return all(_finite_json(v) for v in value)
    return True


def _losses_problem(rec, modes):
    losses, per, n = rec["losses_db"], rec["per_realization"], rec["realizations"]
    if set(losses) != modes or set(per) != modes:
        return "its modes differ from its key's"
    for mode in modes:
        if not (isinstance(losses[mode], dict) and all(map(_is_loss, losses[mode].values()))):
            return f"losses_db.{mode} is not an object of losses (numbers or null)"
        windows = per[mode]
        if not (isinstance(windows, dict) and all(isinstance(v, list) and len(v) == n
                                                  and all(map(_is_loss, v))
                                                  for v in windows.values())):
            return f"per_realization.{mode} is not {n} losses per window"
    return None


def _series_problem(series, modes):
    if not isinstance(series, dict) or not isinstance(series.get("t"), list) \
            or not all(map(_is_finite_number, series["t"])):
        return "series.t is not a list of times"
    if "every" in series and not _is_finite_number(series["every"]):
        return "series.every is not a number of seconds"
    errors = series.get("se", {})
    if not (isinstance(errors, dict) and all(
            isinstance(v, list) and len(v) == len(series["t"]) and all(map(_is_loss, v))
            for v in errors.values())):
        return "series.se is not one standard error per time and mode"
    for mode in modes:
        values = series.get(mode)
        if not (isinstance(values, list) and len(values) == len(series["t"])
                and all(map(_is_loss, values))):
            return f"series.{mode} is not one loss per time"
    return None


def record_problem(rec):
    """Why ``rec`` (a parsed line of ``points.jsonl``) cannot be trusted, or None if it can:
    every field present with its type, finite numbers, and a key that matches the record."""
    if not isinstance(rec, dict):
        return "not a JSON object"
    missing = [name for name in _RECORD_FIELDS if name not in rec]
    if missing:
        return f"lacks {', '.join(missing)}"
    for name, kind in _RECORD_FIELDS.items():
        if not isinstance(rec[name], kind) or isinstance(rec[name], bool):
            return f"{name} has the wrong type ({type(rec[name]).__name__})"
    if rec["realizations"] < 1 or rec["n_steps"] < 1 or not _is_finite_number(rec["wall_s"]):
        return "realizations, n_steps or wall_s out of range"
    engines_ok = all(isinstance(v, str) for v in rec["engines"].values())
    if not (_finite_json(rec["params"]) and engines_ok):
        return "params or engines hold values that are not allowed"
    try:
        key = json.loads(rec["key"])
    except json.JSONDecodeError:
        return "its key is not JSON"
    if not (isinstance(key, dict) and isinstance(key.get("modes"), list)
            and all(isinstance(m, str) for m in key["modes"])
            and [key.get("params"), key.get("engine"), key.get("seed")]
            == [rec["params"], rec["engine"], rec["seed"]]):
        return "its key does not match its params, engine and seed"
    modes = set(result_modes(key["modes"], rec["params"].get("bits") is not None))
    problem = _losses_problem(rec, modes)
    if problem is None and "series" in rec:
        problem = _series_problem(rec["series"], modes)
    if problem is None and "peaks" in rec:
        problem = _peaks_problem(rec["peaks"], modes)
    return problem


def _peaks_problem(peaks, modes):
    for mode in modes:
        kinds = peaks.get(mode) if isinstance(peaks, dict) else None
        if not (isinstance(kinds, dict) and set(kinds) == {"step", "fix_period"} and all(
                isinstance(k, dict) and _is_loss(k.get("db")) and _is_finite_number(k.get("t"))
                and _is_loss(k.get("se")) for k in kinds.values())):
            return f"peaks.{mode} is not a step and a fix_period peak (db, t, se)"
    return None


# --- the point store --------------------------------------------------------------------------

def check_store_file(path):
    """ValueError unless ``path`` is absent or a regular file (not a folder, a FIFO, a device
    or a symbolic link, which would make the sweep write outside its folder)."""
    path = Path(path)
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        return
    except OSError as exc:
        raise ValueError(f"cannot read the point store {path}: {exc.strerror}") from None
    if stat.S_ISREG(mode):
        return
    kind = ("a folder" if stat.S_ISDIR(mode) else "a symbolic link" if stat.S_ISLNK(mode)
            else "not a regular file (a FIFO or a device)")
    raise ValueError(f"the point store {path} is {kind}; move it away or choose another --out")


def _scan(data):
    """(records by key, [(line number, why)], offset of an incomplete last line or None)."""
    records, damaged, cut = {}, [], None
    lines = data.split(b"\n")
    offset = 0
    for number, line in enumerate(lines, 1):
        last = number == len(lines)
        start, offset = offset, offset + len(line) + 1
        if not line.strip():
            continue
        try:
            rec = json.loads(line.decode("utf-8"))
            problem = record_problem(rec)
        except UnicodeDecodeError:
            problem = "not UTF-8 text"
        except (json.JSONDecodeError, RecursionError):
            problem = "not valid JSON"
        if problem is None:
            records[rec["key"]] = rec
        elif last:                          # no newline after it: a writer stopped mid-line
            cut = start
        else:
            damaged.append((number, problem))
    return records, damaged, cut


def _load(path):
    """(bytes, records, damaged lines, incomplete-line offset) of a point store; empty if the
    file does not exist."""
    check_store_file(path)
    if not path.exists():
        return b"", {}, [], None
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ValueError(f"cannot read the point store {path}: {exc.strerror}") from None
    return (data, *_scan(data))


def _report_damage(path, damaged, on_damage):
    for number, problem in damaged:
        on_damage(f"{path}, line {number}: skipped, {problem} (a point it held is computed "
                  "again; the line is left as it is)")


def read_records(path, on_damage=None):
    """Records of a ``points.jsonl`` file by key. A damaged line is skipped (and reported to
    ``on_damage(message)``, if given); an incomplete last line is ignored."""
    path = Path(path)
    _, records, damaged, _ = _load(path)
    if on_damage is not None:
        _report_damage(path, damaged, on_damage)
    return records


def _rewrite_bytes(path, data):
    def write(f):
        f.flush()
        f.buffer.write(data)
        f.buffer.flush()
        os.fsync(f.fileno())
    try:
        atomic_write(path, write)
    except OSError as exc:
        raise ValueError(f"cannot repair the point store {path}: {exc.strerror}") from None


def open_store(path, on_damage=warn):
    """Records of the point store ``path`` by key. Damaged lines are reported and skipped (left
    in the file); an incomplete last line is reported and cut off by rewriting the complete
    lines atomically."""
    path = Path(path)
    data, records, damaged, cut = _load(path)
    _report_damage(path, damaged, on_damage)
    if cut is not None:
        line = data.count(b"\n", 0, cut) + 1
        on_damage(f"{path}, line {line}: removed an incomplete last line (an interrupted "
                  "write); its point is computed again")
        _rewrite_bytes(path, data[:cut])
    return records


def append_record(path, record):
    """Append one record as a JSON line, flushed and fsync'ed before returning."""
    path = Path(path)
    line = (json.dumps(record, allow_nan=False) + "\n").encode()
    try:
        with open(path, "a+b") as f:
            f.seek(0, os.SEEK_END)
            if f.tell():                      # finish a line an interrupted writer left open
                f.seek(-1, os.SEEK_END)
                if f.read(1) != b"\n":
                    f.write(b"\n")
            f.write(line)
            f.flush()
            os.fsync(f.fileno())
    except OSError as exc:
        raise ValueError(f"cannot write the point store {path}: {exc.strerror}") from None


# --- replacing the results of another kind of run ---------------------------------------------

def run_info(study, engine):
    """What kind of run made a folder's results: ``{"quick": bool, "engine": str}``."""
    return {"quick": bool(study.quick), "engine": engine}


def stored_run(out_dir):
    """(study name, run info) of the results in ``out_dir``, or None if there are none (or
    they cannot be read: they are derived data and will be rewritten). Results written before
    the run info was recorded count as a full run."""
    path = Path(out_dir) / "results.json"
    if not path.is_file():
        return None
    try:
        data = read_json(path, "study results")
        name, points = data["study"]["name"], data["points"]
        run = data.get("run") or {"quick": False, "engine": points[0]["engine"] if points else None}
        return str(name), {"quick": bool(run["quick"]), "engine": run["engine"]}
    except (ValueError, KeyError, TypeError, IndexError):
        return None


def describe_run(name, run):
    """"a full sweep of noise with engine batch" and the like."""
    return (f"a {'quick' if run['quick'] else 'full'} sweep of {name}"
            + (f" with engine {run['engine']}" if run["engine"] else ""))


def replaced_run(out_dir, study, engine):
    """The description of the full run whose results this run would replace by results of
    another kind (another study, engine, or ``--quick``); None if nothing of value is replaced.
    Quick results are replaced freely: they are a smoke test."""
    stored = stored_run(out_dir)
    if stored is None or stored[1]["quick"]:
        return None
    name, run = stored
    if name == study.name and not study.quick and run["engine"] in (engine, None):
        return None
    return describe_run(name, run)


def check_replaces_same_run(out_dir, study, engine, force=False):
    """Refuse (ValueError) to replace the results of a full run in ``out_dir`` by those of
    another kind of run, unless ``force`` (then say what is replaced)."""
    old = replaced_run(out_dir, study, engine)
    if old is None:
        return
    new = describe_run(study.name, run_info(study, engine))
    if force:
        warn(f"replacing the results of {old} in {out_dir} by those of {new} (--force)")
        return
    raise ValueError(f"{out_dir} holds the results of {old}; {new} would replace them (the "
                     "stored points stay): pass --force to replace them, or choose another --out")


# --- the derived result files -----------------------------------------------------------------

def output_files(study, out_dir):
    """The result files of ``study`` in ``out_dir`` by kind: csv, json, plot."""
    out_dir = Path(out_dir)
    return {"csv": out_dir / "results.csv", "json": out_dir / "results.json",
            "plot": out_dir / f"{study.name}.png"}


def check_output_files(study, out_dir):
    """ValueError if a result file's place is taken by a folder (a rename cannot replace it)."""
    for path in output_files(study, out_dir).values():
        if path.is_dir():
            raise ValueError(f"cannot write {path}: it is a folder; move it away or choose "
                             "another --out")
    check_store_file(Path(out_dir) / RESULTS_FILE)


def windows_of(records):
    """Loss windows present in the records, in first-seen order."""
    seen = {}
    for rec in records:
        for losses in rec["losses_db"].values():
            seen.update(dict.fromkeys(losses))
    return list(seen)


def write_csv(study, records, path):
    """One row per grid point: the axis values, then ``<mode>:<window>`` losses in dB (empty
    where a loss is not finite)."""
    axes = list(study.axes)
    windows = windows_of(records)
    columns = [f"{m}:{w}" for m in study.reported_modes for w in windows]

    def write(f):
        w = csv.writer(f)
        w.writerow(axes + ["seed", "realizations"] + columns)
        for rec in records:
            row = [rec["params"][a] for a in axes] + [rec["seed"], rec["realizations"]]
            row += ["" if rec["losses_db"][m].get(win) is None else f"{rec['losses_db'][m][win]:.6g}"
                    for m in study.reported_modes for win in windows]
            w.writerow(row)
    atomic_write(path, write)


def write_json(study, records, path, engine=None):
    """The study (after quick overrides), the kind of run (``run``) and every point's record
    (the per-realisation losses stay in ``points.jsonl``)."""
    engine = engine or (records[0]["engine"] if records else None)
    data = {"study": study.data, "run": run_info(study, engine),
            "points": [{k: v for k, v in r.items() if k not in ("key", "per_realization")}
                       for r in records]}
    atomic_write(path, lambda f: json.dump(data, f, indent=1, allow_nan=False))


def write_outputs(study, records, out_dir, engine=None):
    """Regenerate ``results.csv``, ``results.json`` and the plot from ``records``, published
    together (each written to a temporary file, all renamed once all are complete)."""
    files = output_files(study, out_dir)
    with published_together():          # all three or none: never a csv that the json contradicts
        write_csv(study, records, files["csv"])
        write_json(study, records, files["json"], engine)
        plot_study(study, records, files["plot"])
    return files


def _cell(value):
    if isinstance(value, str):
        return f"{value:>14}"
    if isinstance(value, (int, float)):
        return f"{value:>14.4g}"
    return f"{json.dumps(value):>14}"


def summary_table(study, records, window=None):
    """Plain-text table of the losses (dB) of every point, for the terminal."""
    window = window or study.plot.get("window", "whole")
    axes = list(study.axes)
    out = io.StringIO()
    out.write("".join(f"{a:>14}" for a in axes)
              + "".join(f"{m:>10}" for m in study.reported_modes) + "\n")
    for rec in records:
        out.write("".join(_cell(rec["params"][a]) for a in axes))
        for m in study.reported_modes:
            v = rec["losses_db"][m].get(window)
            out.write(f"{'-':>10}" if v is None else f"{v:>10.4g}")
        out.write("\n")
    return out.getvalue().rstrip("\n")
