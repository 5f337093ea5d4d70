"""Running a sweep: every grid point of a study not yet in the point store, in local worker
processes (:class:`concurrent.futures.ProcessPoolExecutor`, default 2), in this process
(``workers=1``), or on an existing Dask distributed cluster (``scheduler``).

Each point is one :func:`~ris_predictive_control.cosim.run.simulate` run with the study's
engine; a rerun skips the points already stored (matched by their key: parameters, modes,
engine and seed).
"""

import contextlib
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm

from ...controller import kalman
from ...physics.checks import check_choice, check_count
from ..losses import loss_series, loss_windows, realization_losses
from ..run import ENGINES, PARALLEL_OPTIONS, simulate
from ..scenarios import load_scenario
from .store import RESULTS_FILE, append_record, finite_or_none, read_records, write_outputs
from .study import Study, load_study, point_key, resolve_point, study_from_data


def run_point(study_data, params, engine="reference"):
    """Run one grid point; returns its record (a JSON-ready dict). Picklable for workers."""
    study = study_from_data(study_data)
    seed = study.point_seed(params)
    name, kwargs, kalman_opts = resolve_point(study, params)
    scenario = load_scenario(name, seed=seed, **kwargs)
    start = time.perf_counter()
    with kalman.options(**kalman_opts):
        result = simulate(scenario, study.modes, engine, **PARALLEL_OPTIONS.get(engine, {}))
    per = realization_losses(result.power_dbm, loss_windows(scenario))
    record = {
        "key": point_key(params, study.modes, engine, seed),
        "study": study.name,
        "params": params,
        "seed": seed,
        "scenario": scenario.name,
        "profile": scenario.profile,
        "engine": engine,
        "engines": result.extra["engines"],
        "realizations": scenario.config.realizations,
        "n_steps": scenario.config.n_steps,
        "losses_db": {m: {w: finite_or_none(v) for w, v in result.losses_db[m].items()}
                      for m in study.modes},
        "per_realization": {m: {w: [finite_or_none(v) for v in values]
                                for w, values in per[m].items()} for m in study.modes},
        "wall_s": time.perf_counter() - start,
    }
    if study.series:
        series = loss_series(result.power_dbm, scenario.config.T, study.series["every"])
        record["series"] = {m: v if m == "t" else [finite_or_none(x) for x in v]
                            for m, v in series.items()}
    return record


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
        from distributed import Client     # optional dependency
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
        from distributed import as_completed as dask_completed     # optional dependency
        with _dask_client(scheduler) as client:
            futures = [client.submit(run_point, *task, pure=False) for task in tasks]
            try:
                for future in dask_completed(futures):
                    yield future.result()
            finally:
                client.cancel(futures)
        return
    if workers <= 1 or len(tasks) <= 1:
        for task in tasks:
            yield run_point(*task)
        return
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
    engine : {'reference', 'batch', 'fmu', 'blocks'}
        The engine of :func:`~ris_predictive_control.cosim.run.simulate` every point runs on
        (the same results; 'batch' is the fastest; 'fmu' uses the FMI 3 controller FMU and the
        Python controller for modes the FMU lacks, recorded per mode in ``engines``).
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
    check_choice("engine", engine, tuple(ENGINES))
    workers = check_count("workers", workers)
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
