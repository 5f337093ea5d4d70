"""Parameter sweeps ("studies"): a grid of closed-loop runs described by a data file.

A study file (``cosim/studies/<name>.json``, format in ``docs/studies.md``) names a scenario, the
modes, fixed run parameters and grid axes. Every grid point is one :func:`cosim.reference.simulate`
run (``engine`` 'reference') or one FMU co-simulation (``engine`` 'fmu'), with a seed derived
from the study's seed and the point's parameters, so a point's result does not depend on the
order, the worker count or on which machine ran it.

Each finished point is appended to ``<out>/points.jsonl`` as one JSON line (flushed and
fsync'ed); a rerun skips the points already there (matched by their key: parameters, modes,
engine and seed). The final ``results.csv``, ``results.json`` and the plot are regenerated from
that file, atomically, after every sweep.

``engine`` 'batch' uses :func:`cosim.batch.simulate_batch` (same results, faster). Points run in
local worker processes (:class:`concurrent.futures.ProcessPoolExecutor`, default
2), in this process (``workers=1``), or on an existing Dask distributed cluster (``scheduler``
address, or a ``distributed.Client``).
"""

import contextlib
import copy
import csv
import io
import itertools
import json
import math
import os
import sys
import tempfile
import time
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .report import atomic_write
from .report import save_figure as report_save_figure
from .scenarios import DEFAULT_PROFILE, data_file, shipped_names

STUDY_DIR = Path(__file__).parent / "studies"
ENGINES = ("reference", "batch", "fmu")
PLOT_KINDS = ("lines", "series", "surface")
RESULTS_FILE = "points.jsonl"
_STUDY_KEYS = {"name", "description", "figure", "scenario", "modes", "parameters", "axes",
               "trajectory", "seed", "common_seed", "series", "plot", "quick", "paper", "notes"}


# --- study files ------------------------------------------------------------------------------

def available_studies():
    """Names of the shipped studies, sorted."""
    return shipped_names(STUDY_DIR)


def _clean(value):
    """A float axis value rounded to 12 significant digits (stable keys and file names)."""
    if isinstance(value, float):
        return float(f"{value:.12g}")
    return value


def axis_values(name, spec):
    """The values of one axis: a list, or {"linspace"|"logspace": [start, stop, n]}."""
    if isinstance(spec, list):
        values = spec
    elif isinstance(spec, dict) and len(spec) == 1 and next(iter(spec)) in ("linspace", "logspace"):
        kind, args = next(iter(spec.items()))
        if not (isinstance(args, list) and len(args) == 3 and int(args[2]) == args[2] >= 1):
            raise ValueError(f"axis {name!r}: {kind} needs [start, stop, count], got {args!r}")
        values = getattr(np, kind)(float(args[0]), float(args[1]), int(args[2])).tolist()
    else:
        raise ValueError(f"axis {name!r} must be a list of values or {{\"linspace\" | \"logspace\": "
                         f"[start, stop, count]}}, got {spec!r}")
    if not values:
        raise ValueError(f"axis {name!r} has no values")
    return [_clean(v) for v in values]


@dataclass
class Study:
    """A resolved study file.

    Attributes
    ----------
    name, description, figure : str
    scenario : str
        Default scenario (an axis or parameter ``scenario`` overrides it).
    modes : list of str
        Schemes compared ('ideal' is added).
    parameters : dict
        Fixed parameters of every point.
    axes : dict name -> list
        Grid axes, in order (the grid is their Cartesian product, the last varying fastest).
    trajectory : dict
        Trajectory overrides; a string "$name" is replaced by the point's parameter ``name``.
    seed : int
        Study seed.
    common_seed : list of str
        Parameters left out of the seed: points that differ only in them share realisations.
    series : dict or None
        ``{"every": s}``: also keep the loss over time, averaged in bins of ``every`` s.
    plot : dict
        How to draw the figure (see ``docs/studies.md``).
    paper : list of dict
        The paper's values to compare with (used by ``cosim.results_report``).
    notes : str
    path : Path
    data : dict
        The file's content after the quick overrides (what workers receive).
    """

    name: str
    description: str
    figure: str
    scenario: str
    modes: list
    parameters: dict
    axes: dict
    trajectory: dict
    seed: int
    common_seed: list
    series: dict
    plot: dict
    paper: list
    notes: str
    path: Path
    data: dict = field(repr=False, default_factory=dict)

    def point_seed(self, params):
        """Run seed of a point (see :func:`point_seed`)."""
        return point_seed(self.seed, {k: v for k, v in params.items() if k not in self.common_seed})

    def points(self):
        """Every grid point's parameters (fixed + axes), in grid order."""
        names = list(self.axes)
        out = []
        for combo in itertools.product(*(self.axes[n] for n in names)):
            out.append({**self.parameters, **dict(zip(names, combo))})
        return out


def _read_study(path):
    try:
        return json.loads(Path(path).read_text())
    except OSError as exc:
        raise ValueError(f"cannot read study file {path}: {exc.strerror}") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"study file {path} is not valid JSON: {exc}") from None


def study_from_data(data, path=None, quick=False):
    """Build and validate a :class:`Study` from a study file's dictionary."""
    from .reference import check_schemes
    data = copy.deepcopy(data)
    where = f"study file {path}" if path else "study"
    if not isinstance(data, dict):
        raise ValueError(f"{where} must hold a JSON object")
    unknown = set(data) - _STUDY_KEYS
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {', '.join(sorted(unknown))}; expected "
                         f"{', '.join(sorted(_STUDY_KEYS))}")
    for key in ("name", "scenario", "modes", "axes"):
        if key not in data:
            raise ValueError(f"{where} lacks the key {key!r}")
    if quick and data.get("quick"):
        q = data["quick"]
        data["parameters"] = {**data.get("parameters", {}), **q.get("parameters", {})}
        data["axes"] = {**data["axes"], **q.get("axes", {})}
        if "series" in q:
            data["series"] = q["series"]
    data.pop("quick", None)
    modes = [m for m in check_schemes(list(data["modes"])) if m != "ideal"]
    if not isinstance(data["axes"], dict) or not data["axes"]:
        raise ValueError(f"{where}: axes must be a non-empty object name -> values")
    axes = {name: axis_values(name, spec) for name, spec in data["axes"].items()}
    parameters = dict(data.get("parameters", {}))
    if "seed" in parameters or "seed" in axes:
        raise ValueError(f"{where}: the run seed is derived per point from the study's 'seed'; "
                         "do not set it as a parameter")
    seed = data.get("seed", 0)
    if not (isinstance(seed, int) and seed >= 0):
        raise ValueError(f"{where}: seed must be an integer >= 0, got {seed!r}")
    common = data.get("common_seed", [])
    if not (isinstance(common, list) and all(isinstance(c, str) for c in common)):
        raise ValueError(f"{where}: common_seed must be a list of parameter names, got {common!r}")
    plot = dict(data.get("plot", {}))
    plot.setdefault("kind", "lines")
    if plot["kind"] not in PLOT_KINDS:
        raise ValueError(f"{where}: plot kind {plot['kind']!r}; expected one of {', '.join(PLOT_KINDS)}")
    series = data.get("series")
    if series is not None and not (isinstance(series, dict) and series.get("every", 0) > 0):
        raise ValueError(f"{where}: series must be {{\"every\": seconds > 0}}, got {series!r}")
    study = Study(name=str(data["name"]), description=data.get("description", ""),
                  figure=data.get("figure", ""), scenario=str(data["scenario"]), modes=modes,
                  parameters=parameters, axes=axes, trajectory=dict(data.get("trajectory", {})),
                  seed=seed, common_seed=common, series=series, plot=plot, paper=list(data.get("paper", [])),
                  notes=data.get("notes", ""), path=Path(path) if path else None, data=data)
    for point in study.points()[:1] + study.points()[-1:]:
        resolve_point(study, point)         # unknown parameters fail here, not in a worker
    return study


def load_study(name, quick=False):
    """Load a shipped study (see :func:`available_studies`) or a study file.

    Parameters
    ----------
    name : str
        Study name or path to a ``.json`` study file.
    quick : bool
        Apply the file's ``quick`` overrides (fewer realisations, a smaller grid).
    """
    path = data_file(name, STUDY_DIR, "study")
    return study_from_data(_read_study(path), path, quick)


# --- one grid point ---------------------------------------------------------------------------

def _substitute(template, params, used):
    if isinstance(template, str) and template.startswith("$"):
        name = template[1:]
        if name not in params:
            raise ValueError(f"trajectory refers to ${name}, which is neither a parameter nor an axis")
        used.add(name)
        return params[name]
    if isinstance(template, list):
        return [_substitute(v, params, used) for v in template]
    if isinstance(template, dict):
        return {k: _substitute(v, params, used) for k, v in template.items()}
    return template


def resolve_point(study, params):
    """(scenario name, load_scenario keyword arguments, Kalman options) of one grid point.

    Parameter names: ``scenario``, ``profile``; ``kalman.<option>`` (see
    :class:`controller.kalman.KalmanOptions`); ``trajectory.<key>``; names used as ``$name`` in
    the study's ``trajectory``; everything else is a :class:`cosim.scenarios.RunConfig` field.
    """
    used = set()
    trajectory = _substitute(study.trajectory, params, used)
    kwargs, kalman = {"trajectory": trajectory}, {}
    name = study.scenario
    for key, value in params.items():
        if key in used:
            continue
        if key == "scenario":
            name = value
        elif key == "profile":
            kwargs["profile"] = value
        elif key.startswith("kalman."):
            kalman[key[len("kalman."):]] = value
        elif key.startswith("trajectory."):
            trajectory[key[len("trajectory."):]] = value
        else:
            kwargs[key] = value
    if kalman:
        from controller.kalman import OPTION_NAMES
        unknown = set(kalman) - set(OPTION_NAMES)
        if unknown:
            raise ValueError(f"study {study.name}: unknown Kalman option(s) "
                             f"{', '.join(sorted(unknown))}; expected {', '.join(OPTION_NAMES)}")
    kwargs.setdefault("profile", DEFAULT_PROFILE)
    from .scenarios import load_scenario
    load_scenario(name, **kwargs)            # validates names and values
    return name, kwargs, kalman


def _predictor_defaults():
    """Fingerprint of the reference predictors' defaults (a change invalidates stored points)."""
    from controller.kalman import KalmanOptions
    return f"{zlib.crc32(repr(KalmanOptions()).encode()):08x}"


def point_key(params, modes, engine, seed):
    """The identity of a grid point's result: canonical JSON of what determines it (its
    parameters, modes, engine, seed and the reference predictors' default options)."""
    return json.dumps({"params": params, "modes": list(modes), "engine": engine, "seed": seed,
                       "kalman": _predictor_defaults()}, sort_keys=True, separators=(",", ":"))


def point_seed(study_seed, params):
    """Run seed of a point: from the study seed and a hash of the point's parameters."""
    digest = zlib.crc32(json.dumps(params, sort_keys=True).encode())
    return int(np.random.SeedSequence([study_seed, digest]).generate_state(1, np.uint32)[0])


def _finite(x):
    return None if x is None or not math.isfinite(x) else float(x)


def per_realization(power, windows, modes):
    """Loss of every realisation: mode -> window -> [dB per realisation]."""
    ideal = power["ideal"]
    return {m: {w: [_finite(v) for v in np.mean((ideal - power[m])[:, s], axis=1)]
                if s.stop > s.start else [None] * len(ideal) for w, s in windows.items()}
            for m in modes}


def _simulate(scenario, modes, engine):
    """(losses_db, power_dbm, engine of each mode) of one run."""
    from .reference import simulate
    if engine == "reference":
        result = simulate(scenario, ["ideal"] + modes)
        return result.losses_db, result.power_dbm, {m: "reference" for m in modes}
    if engine == "batch":
        from .batch import simulate_batch
        result = simulate_batch(scenario, ["ideal"] + modes, workers=1)
        return result.losses_db, result.power_dbm, {m: "batch" for m in modes}
    if engine != "fmu":
        raise ValueError(f"unknown engine {engine!r}; expected one of {', '.join(ENGINES)}")
    from controller.observer import MODES
    from .master import simulate_fmu_loop
    fmu_modes = [m for m in modes if m in MODES]
    other = [m for m in modes if m not in MODES]
    losses, power, engines = {}, {}, {}
    if fmu_modes:
        result = simulate_fmu_loop(scenario, ["ideal"] + fmu_modes, fmi_version=2)
        losses.update(result.losses_db)
        power.update(result.power_dbm)
        engines.update({m: "fmu" for m in fmu_modes})
    if other:                                 # the FMU runs the paper's modes only
        result = simulate(scenario, ["ideal"] + other)
        losses.update(result.losses_db)
        power.setdefault("ideal", result.power_dbm["ideal"])
        power.update({m: result.power_dbm[m] for m in other})
        engines.update({m: "reference" for m in other})
    return losses, power, engines


def _series(power, modes, T, every):
    """Loss over time (mean over realisations of P_ideal - P_x) in bins of ``every`` s."""
    ideal = power["ideal"]
    K = ideal.shape[1]
    width = max(1, int(round(every / T)))
    starts = np.arange(0, K, width)
    out = {"t": [float((s + min(width, K - s) / 2) * T) for s in starts]}
    for m in modes:
        loss = np.mean(ideal - power[m], axis=0)
        out[m] = [_finite(v) for v in np.add.reduceat(loss, starts) / np.diff(np.append(starts, K))]
    return out


def run_point(study_data, params, engine="reference"):
    """Run one grid point; returns its record (a JSON-ready dict). Picklable for workers."""
    from controller import kalman as kf
    from .reference import loss_windows
    study = study_from_data(study_data)
    seed = study.point_seed(params)
    name, kwargs, kalman_opts = resolve_point(study, params)
    from .scenarios import load_scenario
    scenario = load_scenario(name, seed=seed, **kwargs)
    start = time.perf_counter()
    with kf.options(**kalman_opts):
        losses, power, engines = _simulate(scenario, study.modes, engine)
    record = {
        "key": point_key(params, study.modes, engine, seed),
        "study": study.name,
        "params": params,
        "seed": seed,
        "scenario": scenario.name,
        "profile": scenario.profile,
        "engine": engine,
        "engines": engines,
        "realizations": scenario.config.realizations,
        "n_steps": scenario.config.n_steps,
        "losses_db": {m: {w: _finite(v) for w, v in losses[m].items()} for m in study.modes},
        "per_realization": per_realization(power, loss_windows(scenario), study.modes),
        "wall_s": time.perf_counter() - start,
    }
    if study.series:
        record["series"] = _series(power, study.modes, scenario.config.T, study.series["every"])
    return record


# --- the results file -------------------------------------------------------------------------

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


# --- running a sweep --------------------------------------------------------------------------

@dataclass
class SweepResult:
    """Outcome of :func:`run_sweep`: the records in grid order and the files written."""

    study: Study
    records: list
    out_dir: Path
    files: dict
    ran: int
    skipped: int
    wall_s: float


@contextlib.contextmanager
def _dask_client(scheduler):
    if hasattr(scheduler, "submit"):
        yield scheduler
        return
    try:
        from distributed import Client
    except ImportError:
        raise ValueError("--scheduler needs dask.distributed: pip install 'dask[distributed]'") from None
    try:
        client = Client(scheduler, timeout="10s")
    except OSError as exc:
        raise ValueError(f"cannot reach the Dask scheduler {scheduler}: {exc}") from None
    try:
        yield client
    finally:
        client.close()


def _execute(tasks, workers, scheduler):
    """Yield records as the tasks (study_data, params, engine) complete."""
    if scheduler is not None:
        from distributed import as_completed
        with _dask_client(scheduler) as client:
            futures = [client.submit(run_point, *task, pure=False) for task in tasks]
            try:
                for future in as_completed(futures):
                    yield future.result()
            finally:
                client.cancel(futures)
        return
    if workers <= 1 or len(tasks) <= 1:
        for task in tasks:
            yield run_point(*task)
        return
    from concurrent.futures import ProcessPoolExecutor, as_completed
    pool = ProcessPoolExecutor(max_workers=workers)
    try:
        futures = [pool.submit(run_point, *task) for task in tasks]
        for future in as_completed(futures):
            yield future.result()
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def run_sweep(study, out_dir, engine="reference", workers=2, scheduler=None, progress=False,
              on_point=None):
    """Run every grid point of ``study`` not yet in ``out_dir``, then write the results.

    Parameters
    ----------
    study : Study or str
        A :class:`Study` or a study name / file.
    out_dir : path
        Output folder (created): ``points.jsonl``, ``results.csv``, ``results.json``,
        ``<study>.png``.
    engine : {'reference', 'batch', 'fmu'}
        'reference': :func:`cosim.reference.simulate`; 'batch': :func:`cosim.batch.simulate_batch`
        (the same results, faster; needs its compiled kernel); 'fmu' runs naive / OPS / OPA
        through the controller FMU (FMI 2) and the reference predictors through the reference
        engine (recorded per mode in ``engines``).
    workers : int
        Local worker processes (1: run in this process).
    scheduler : str or distributed.Client, optional
        Run the points on this Dask cluster instead.
    progress : bool
        Show a progress bar (tqdm, on stderr).
    on_point : callable, optional
        ``on_point(record, done, total)`` after each point is stored; an exception it raises
        stops the sweep (the stored points stay).

    Returns
    -------
    SweepResult
    """
    start = time.perf_counter()
    if not isinstance(study, Study):
        study = load_study(study)
    if engine not in ENGINES:
        raise ValueError(f"unknown engine {engine!r}; expected one of {', '.join(ENGINES)}")
    if not (isinstance(workers, int) and workers >= 1):
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    out_dir = Path(out_dir)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"cannot create output folder {out_dir}: {exc.strerror}") from None
    results = out_dir / RESULTS_FILE
    done = read_records(results)
    points = study.points()
    keys = [point_key(p, study.modes, engine, study.point_seed(p)) for p in points]
    pending = [p for p, k in zip(points, keys) if k not in done]
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=len(points), initial=len(points) - len(pending), unit="point",
                   desc=study.name, file=sys.stderr)
    ran = 0
    tasks = [(study.data, p, engine) for p in pending]
    try:
        with contextlib.closing(_execute(tasks, workers, scheduler)) as completed:
            for record in completed:
                append_record(results, record)
                done[record["key"]] = record
                ran += 1
                if bar is not None:
                    bar.update(1)
                if on_point is not None:
                    on_point(record, len(points) - len(pending) + ran, len(points))
    finally:
        if bar is not None:
            bar.close()
    records = [done[k] for k in keys]
    files = write_outputs(study, records, out_dir)
    return SweepResult(study, records, out_dir, files, ran, len(points) - len(pending),
                       time.perf_counter() - start)


# --- outputs ----------------------------------------------------------------------------------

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


def save_figure(fig, path):
    """Save a study figure atomically (:func:`cosim.report.save_figure`)."""
    report_save_figure(fig, path, dpi=110)


def write_outputs(study, records, out_dir):
    """Regenerate ``results.csv``, ``results.json`` and the plot from ``records``."""
    out_dir = Path(out_dir)
    files = {"csv": out_dir / "results.csv", "json": out_dir / "results.json",
             "plot": out_dir / f"{study.name}.png"}
    write_csv(study, records, files["csv"])
    write_json(study, records, files["json"])
    from .results_report import plot_study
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
