"""Running a sweep: every grid point of a study not yet in the point store, in local worker
processes (:class:`concurrent.futures.ProcessPoolExecutor`, default 2), in this process
(``workers=1``), or on an existing Dask distributed cluster (``scheduler``).

Each point is one :func:`~ris_predictive_control.cosim.run.simulate` run with the study's
engine; a rerun skips the points already stored (matched by their key: parameters, modes,
engine and seed). The grid is walked lazily and only a few points per worker are in flight, so
the first results (and the progress bar) come at once whatever the grid's size. Local workers
end when the sweep's process dies, even by SIGKILL.
"""

import contextlib
import ctypes
import multiprocessing
import os
import signal
import sys
import threading
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm

from ...controller import kalman
from ...physics.checks import check_choice, check_count
from ..files import output_folder
from ..losses import (loss_series, loss_windows, peak_losses, realization_losses,
                      realization_rates)
from ..run import ENGINES, PARALLEL_OPTIONS, simulate
from ..scenarios import load_scenario
from .store import (RESULTS_FILE, append_record, check_output_files, check_replaces_same_run,
                    finite_or_none, open_store, write_outputs)
from .study import Study, load_study, point_key, resolve_point, study_from_data

DASK_INSTALL = 'pip install "ris-predictive-control[dask]" (or "dask[distributed]")'
PR_SET_PDEATHSIG = 1            # linux/prctl.h
PARENT_POLL_S = 0.5             # how often a worker checks that the sweep's process still lives
IN_FLIGHT_PER_WORKER = 2        # points submitted ahead per worker: busy workers, little memory


def run_point(study_data, params, engine="reference"):
    """Run one grid point; returns its record (a JSON-ready dict). Picklable for workers."""
    study = study_from_data(study_data, max_points=None, check_points=False)    # checked once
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
        "losses_db": {m: {w: finite_or_none(v) for w, v in losses.items()}
                      for m, losses in result.losses_db.items()},      # ideal-q too (bits)
        "per_realization": {m: {w: [finite_or_none(v) for v in values]
                                for w, values in per[m].items()} for m in result.losses_db},
        "wall_s": time.perf_counter() - start,
    }
    if scenario.ues or scenario.config.K > 1:    # TDMA: every realization's spectral efficiency
        rates = realization_rates(result.power_dbm, loss_windows(scenario))
        record["rates"] = {m: {w: [finite_or_none(v) for v in values]
                               for w, values in per.items()} for m, per in rates.items()}
    if study.series:
        series = loss_series(result.power_dbm, scenario.config.T, study.series["every"])
        record["series"] = {m: v if m == "t" else [finite_or_none(x) for x in v]
                            for m, v in series.items() if m != "se"}
        record["series"]["se"] = {m: [finite_or_none(x) for x in v]
                                  for m, v in series["se"].items()}
        record["series"]["every"] = study.series["every"]
        record["peaks"] = {m: {kind: {"db": finite_or_none(peak["db"]), "t": peak["t"],
                                      "se": finite_or_none(peak["se"])}
                               for kind, peak in kinds.items()}
                           for m, kinds in peak_losses(result.power_dbm, scenario.config.T,
                                                       scenario.config.T_M).items()}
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


class PointFailed(Exception):
    """A grid point's run raised ``error`` (the original exception is the cause)."""

    def __init__(self, params, error):
        super().__init__(f"{params}: {error}")
        self.params, self.error = params, error


# --- workers that end with the sweep ----------------------------------------------------------

def _ask_kernel_to_end_with_parent():
    """Linux: SIGTERM to this process when its parent dies (prctl PR_SET_PDEATHSIG)."""
    if not sys.platform.startswith("linux"):
        return
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0)


def _poll_parent(parent):
    while os.getppid() == parent:
        time.sleep(PARENT_POLL_S)
    os._exit(1)                     # orphaned: nobody will read this worker's result


def end_with_parent(sweep_pid, start_method):
    """Worker initializer: make this worker end when the sweep's process dies. A SIGKILL runs
    no clean-up code in the sweep, so the worker watches: the kernel's parent-death signal on
    Linux, and everywhere a thread that exits once the parent has changed."""
    _ask_kernel_to_end_with_parent()
    parent = os.getppid()
    if start_method != "forkserver" and parent != sweep_pid:
        os._exit(1)                 # the sweep died before the watch began
    threading.Thread(target=_poll_parent, args=(parent,), daemon=True,
                     name="end-with-parent").start()


# --- executing the points ---------------------------------------------------------------------

def import_distributed():
    """The ``distributed`` package, or a ValueError that says how to install it."""
    try:
        import distributed                  # optional dependency
    except ImportError:
        raise ValueError(f"--scheduler needs Dask distributed, which is not installed: "
                         f"{DASK_INSTALL}") from None
    return distributed


@contextlib.contextmanager
def _dask_client(scheduler):
    if scheduler is None or hasattr(scheduler, "submit"):
        yield scheduler                     # no cluster, or the caller's own client
        return
    distributed = import_distributed()
    try:
        client = distributed.Client(scheduler, timeout="10s")
    except (OSError, ValueError, TypeError) as exc:
        raise ValueError(f"cannot reach the Dask scheduler --scheduler {scheduler!r}: "
                         f"{exc}") from None
    try:
        yield client
    finally:
        client.close()


def _windowed(tasks, submit, wait_first, window):
    """Yield records as the tasks complete, with at most ``window`` submitted and unfinished.
    When a point fails, the points still running are awaited and their records yielded
    before :class:`PointFailed` is raised, so nothing computed is lost."""
    in_flight = {}

    def finished(futures):
        for future in futures:
            params = in_flight.pop(future)
            try:
                yield future.result()
            except Exception as exc:
                raise PointFailed(params, exc) from exc

    try:
        for task in tasks:
            in_flight[submit(task)] = task[1]
            while len(in_flight) >= window:
                yield from finished(wait_first(list(in_flight)).done)
        while in_flight:
            yield from finished(wait_first(list(in_flight)).done)
    except PointFailed:
        for future in list(in_flight):
            future.cancel()
        yield from _survivors(in_flight, wait_first)
        raise
    finally:                            # stopped by the caller: leave nothing queued
        for future in in_flight:
            future.cancel()


def _survivors(in_flight, wait_first):
    """The records of the in-flight points that still complete (failures ignored)."""
    while in_flight:
        for future in wait_first(list(in_flight)).done:
            in_flight.pop(future)
            if not future.cancelled() and future.exception() is None:
                yield future.result()


def _in_process(tasks):
    for task in tasks:
        try:
            yield run_point(*task)
        except Exception as exc:
            raise PointFailed(task[1], exc) from exc


def _in_pool(tasks, workers):
    first = next(tasks, None)
    if first is None:
        return                              # nothing to run: start no process
    context = multiprocessing.get_context()
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=context,
                               initializer=end_with_parent,
                               initargs=(os.getpid(), context.get_start_method()))
    try:
        yield from _windowed(_chain(first, tasks), lambda t: pool.submit(run_point, *t),
                             lambda fs: wait(fs, return_when=FIRST_COMPLETED),
                             IN_FLIGHT_PER_WORKER * workers)
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _on_dask(tasks, client):
    distributed = import_distributed()
    slots = max(1, sum(client.nthreads().values()))
    yield from _windowed(tasks, lambda t: client.submit(run_point, *t, pure=False),
                         lambda fs: distributed.wait(fs, return_when="FIRST_COMPLETED"),
                         IN_FLIGHT_PER_WORKER * slots)


def _chain(first, rest):
    yield first
    yield from rest


def _execute(tasks, workers, client):
    """Yield records as the tasks (study_data, params, engine) complete, on the Dask
    ``client`` if there is one."""
    if client is not None:
        return _on_dask(tasks, client)
    if workers <= 1:
        return _in_process(tasks)
    return _in_pool(tasks, workers)


# --- the sweep --------------------------------------------------------------------------------

class _GridWalk:
    """Walks the grid lazily: stored points are reused (and counted on the progress bar), the
    others become tasks; ``keys`` ends as every point's key in grid order."""

    def __init__(self, study, engine, done):
        self.study, self.engine, self.done = study, engine, done
        self.keys, self.reused, self.bar = [], 0, None

    def reusable(self, key):
        record = self.done.get(key)
        return record is not None and (not self.study.series or (
            "series" in record and "peaks" in record
            and record["series"].get("every") == self.study.series["every"]))

    def tasks(self):
        for params in self.study.iter_points():
            key = point_key(params, self.study.modes, self.engine, self.study.point_seed(params))
            self.keys.append(key)
            if self.reusable(key):
                self.reused += 1
                if self.bar is not None:
                    self.bar.update(1)
            else:
                yield (self.study.data, params, self.engine)


def _failure(study, exc, stored, path):
    """The one-line error of a point that failed (a bug elsewhere keeps its traceback)."""
    error = exc.error
    if not isinstance(error, (ValueError, BrokenProcessPool)):
        return None
    where = ", ".join(f"{k} = {v}" for k, v in exc.params.items() if k in study.axes)
    why = "a worker process died" if isinstance(error, BrokenProcessPool) else str(error)
    return ValueError(f"study {study.name}, point {where or exc.params}: {why}; the "
                      f"{stored} points computed so far are kept in {path}")


def _run_pending(walk, store, workers, client, progress, on_point):
    """Run the points the store lacks, appending each record as it completes; returns how
    many ran."""
    study, ran = walk.study, 0
    if progress:                        # after the store's warnings, which it would cut
        walk.bar = tqdm(total=study.size, unit="point", desc=study.name, file=sys.stderr)
    try:
        with contextlib.closing(_execute(walk.tasks(), workers, client)) as completed:
            for record in completed:
                append_record(store, record)
                walk.done[record["key"]] = record
                ran += 1
                if walk.bar is not None:
                    walk.bar.update(1)
                if on_point is not None:
                    on_point(record, walk.reused + ran, study.size)
    except PointFailed as exc:
        failure = _failure(study, exc, walk.reused + ran, store)
        if failure is None:
            raise exc.error                 # not a user error: keep its traceback
        raise failure from None
    finally:
        if walk.bar is not None:
            walk.bar.close()
    return ran


def run_sweep(study, out_dir, engine="reference", workers=2, scheduler=None, progress=False,
              on_point=None, force=False):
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
        Show a progress bar (tqdm, on stderr) from the start.
    on_point : callable, optional
        ``on_point(record, done, total)`` after each point is stored; an exception it raises
        stops the sweep (the stored points stay).
    force : bool
        Replace the results of a full run of another study or engine, or of a full run by a
        ``--quick`` one (refused otherwise; the stored points stay either way).

    Returns
    -------
    SweepResult

    A point that fails raises a ValueError naming it; every point finished before (or while
    the others were stopping) stays in ``points.jsonl``, and the result files are only
    rewritten after a complete sweep.
    """
    start = time.perf_counter()
    if not isinstance(study, Study):
        study = load_study(study)
    check_choice("engine", engine, tuple(ENGINES))
    workers = min(check_count("workers", workers), study.size)
    if isinstance(scheduler, str):
        import_distributed()                # say what to install before anything is written
    with output_folder(out_dir) as out_dir:     # removed again if nothing gets into it
        check_output_files(study, out_dir)
        check_replaces_same_run(out_dir, study, engine, force)
        store = out_dir / RESULTS_FILE
        walk = _GridWalk(study, engine, open_store(store))
        with _dask_client(scheduler) as client:     # connected before the progress bar starts
            ran = _run_pending(walk, store, workers, client, progress, on_point)
        records = [walk.done[k] for k in walk.keys]
        files = write_outputs(study, records, out_dir, engine)
    return SweepResult(study, records, out_dir, files, ran, walk.reused,
                       time.perf_counter() - start)
