"""Studies and sweeps under bad input (docs/reliability.md, "Studies and sweeps"): every refusal
is one line ``ris-cosim: error: ...`` with exit status 2 that names the option or file, nothing
is written outside ``--out`` (and nothing at all when refused), no output file holds NaN or
Infinity, a damaged point store is skipped line by line and repaired, and no worker process
outlives the sweep."""

import builtins
import csv
import json
import math
import multiprocessing
import os
import re
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from ris_predictive_control.cosim import results_report
from ris_predictive_control.cosim.cli import main
from ris_predictive_control.cosim.run import RunWarning
from ris_predictive_control.cosim.sweep import execute
from ris_predictive_control.cosim.sweep import store as store_module
from ris_predictive_control.cosim.sweep.execute import run_sweep
from ris_predictive_control.cosim.sweep.store import read_records, record_problem
from ris_predictive_control.cosim.sweep.study import MAX_POINTS, load_study, study_from_data

REPO = Path(__file__).parents[2]
SMALL = {
    "name": "small",
    "description": "two UE1 points for the reliability tests",
    "scenario": "ue1",
    "modes": ["naive", "ops"],
    "parameters": {"profile": "paper-fit", "duration": 0.2, "M": 4, "N": 4, "realizations": 2},
    "axes": {"sigma_n": [0.1, 0.5]},
    "seed": 3,
    "plot": {"kind": "lines", "x": "sigma_n"},
    "quick": {"parameters": {"realizations": 1}},
}
NON_FINITE = ("NaN", "Infinity", "nan", "inf")


def run_cli(argv, capsys):
    status = main(argv)
    captured = capsys.readouterr()
    return status, captured.err.strip()


def assert_one_line_error(status, err, *fragments):
    assert status == 2, err
    assert len(err.splitlines()) == 1, err
    assert err.startswith("ris-cosim: error: ") and "Traceback" not in err, err
    for fragment in fragments:
        assert fragment in err, err


def write_study(path, **changes):
    path.write_text(json.dumps({**SMALL, **changes}))
    return path


def sweep_argv(study_file, out, *options):
    return ["sweep", str(study_file), "--out", str(out), "--workers", "1", "--no-progress",
            *options]


def listing(folder):
    return sorted(str(p.relative_to(folder)) for p in Path(folder).rglob("*"))


def assert_finite_files(folder, damaged_line=None):
    """No NaN or Infinity in the result files (nor in the store, but for the damaged line
    the user made, which is left as it was)."""
    store = (Path(folder) / "points.jsonl").read_bytes().split(b"\n")
    store = [line for i, line in enumerate(store) if i != damaged_line]
    texts = {"points.jsonl": b"\n".join(store).decode(),
             **{n: (Path(folder) / n).read_text() for n in ("results.json", "results.csv")}}
    for name, text in texts.items():
        words = set(text.replace('"', " ").replace(",", " ").replace(":", " ").split())
        assert not words & set(NON_FINITE), name


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    """A finished sweep of SMALL (the reference the damaged stores must reproduce)."""
    out = tmp_path_factory.mktemp("small")
    return run_sweep(study_from_data(SMALL), out, workers=1)


def copy_run(run, target):
    target.mkdir(parents=True, exist_ok=True)
    for p in run.out_dir.iterdir():
        (target / p.name).write_bytes(p.read_bytes())
    return target


# --- names and paths derived from the study ---------------------------------------------------

@pytest.mark.parametrize("name", ["../x", "../../x", "/absolute/x", "sub/x", ".hidden", "..", "",
                                  "x" * 101, "a\nb", 5])
@pytest.mark.parametrize("out", [None, "out/deep"])
def test_study_name_must_be_a_plain_file_name(name, out, tmp_path, capsys, monkeypatch):
    study_file = write_study(tmp_path / "study.json", name=name)
    monkeypatch.chdir(tmp_path)                 # the default --out is out/studies/<name>
    argv = ["sweep", str(study_file), "--workers", "1", "--no-progress"]
    status, err = run_cli(argv + (["--out", out] if out else []), capsys)
    assert_one_line_error(status, err, str(study_file), "name")
    assert listing(tmp_path) == ["study.json"]  # nothing written, inside or outside
    assert not Path("/absolute").exists() and not (tmp_path.parent / "x.png").exists()


def test_absolute_study_name_does_not_overwrite_a_file_elsewhere(tmp_path, capsys):
    victim = tmp_path / "elsewhere" / "victim"
    victim.parent.mkdir()
    (victim.parent / "victim.png").write_text("keep me")
    study_file = write_study(tmp_path / "study.json", name=str(victim))
    status, err = run_cli(sweep_argv(study_file, tmp_path / "out"), capsys)
    assert_one_line_error(status, err, "name must be a plain file name")
    assert (victim.parent / "victim.png").read_text() == "keep me"
    assert not (tmp_path / "out").exists()


def test_study_argument_is_not_looked_up_outside_the_shipped_studies(capsys):
    status, err = run_cli(["sweep", "../scenarios/ue1"], capsys)
    assert_one_line_error(status, err, "unknown study '../scenarios/ue1'")


# --- bad study values: one line naming the file and the key -----------------------------------

BAD_VALUES = [
    pytest.param({"axes": {"sigma_n": [0.1, "a", 1.0]}}, "axes.sigma_n = 'a'", id="string in axis"),
    pytest.param({"axes": {"sigma_n": [0.1, -1.0, 1.0]}}, "axes.sigma_n = -1.0",
                 id="negative in the middle"),
    pytest.param({"axes": {"kalman.q_scale": [1.0, -2.0, 3.0]}}, "axes.kalman.q_scale = -2.0",
                 id="negative Kalman option"),
    pytest.param({"axes": {"sigma_n": [0.1, 0.1]}}, "repeats the value 0.1", id="repeated value"),
    pytest.param({"axes": {"sigma_n": [0.1, None]}}, "axis 'sigma_n'", id="null in axis"),
    pytest.param({"axes": {"sigma_n": [[0.1]]}}, "axis 'sigma_n'", id="list in axis"),
    pytest.param({"axes": {"sigma_n": {"logspace": [-2, 1, 2.5]}}}, "logspace",
                 id="fractional count"),
    pytest.param({"axes": {"sigma_n": {"linspace": [0, "1", 3]}}}, "linspace", id="string bound"),
    pytest.param({"axes": {"sigma_n": {"linspace": [0, 1, -3]}}}, "linspace", id="negative count"),
    pytest.param({"axes": {"sigma_n": []}}, "no values", id="empty axis"),
    pytest.param({"parameters": 5}, "parameters must be an object", id="parameters not an object"),
    pytest.param({"quick": {"axes": 5}}, "quick.axes must be an object",
                 id="quick axes not an object"),
    pytest.param({"quick": {"colour": 1}}, "quick.colour", id="unknown quick key"),
    pytest.param({"seed": True}, "seed must be an integer", id="boolean seed"),
    pytest.param({"series": {"every": "often"}}, "series", id="series not a number"),
    pytest.param({"plot": {"kind": "lines", "x": "nothing"}}, "plot x", id="plot x not an axis"),
    pytest.param({"plot": {"kind": "lines", "x": "profile"}, "axes": {"profile": ["paper-fit"]}},
                 "numeric", id="plot x not numeric"),
    pytest.param({"paper": [{"where": {}}]}, "paper[0]", id="paper entry without label"),
    pytest.param({"paper": [{"label": "x", "reduce": "median"}]}, "reduction",
                 id="unknown reduction"),
    pytest.param({"notes": ["a"]}, "notes must be a string", id="notes not a string"),
    pytest.param({"modes": []}, "at least one mode", id="no mode"),
]


@pytest.mark.parametrize("change, fragment", BAD_VALUES)
def test_bad_study_value_names_the_file_and_key(change, fragment, tmp_path, capsys):
    study_file = write_study(tmp_path / "study.json", **change)
    status, err = run_cli(sweep_argv(study_file, tmp_path / "out"), capsys)
    assert_one_line_error(status, err, str(study_file), fragment)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("text, token", [
    ('"axes": {"sigma_n": [0.1, NaN]}', "NaN"),
    ('"axes": {"sigma_n": {"logspace": [-2, Infinity, 3]}}', "Infinity"),
    ('"parameters": {"duration": -Infinity}, "axes": {"sigma_n": [0.1]}', "Infinity"),
])
def test_nan_or_infinity_in_a_study_file(text, token, tmp_path, capsys):
    study_file = tmp_path / "study.json"
    study_file.write_text('{"name": "s", "scenario": "ue1", "modes": ["ops"], ' + text + "}")
    status, err = run_cli(sweep_argv(study_file, tmp_path / "out"), capsys)
    assert_one_line_error(status, err, str(study_file), token)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("change, key", [
    ({"axes": {"sigma_n": [0.1, math.nan]}}, "axes.sigma_n[1]"),
    ({"axes": {"sigma_n": {"logspace": [-2, math.inf, 3]}}}, "axes.sigma_n.logspace[1]"),
    ({"parameters": {"duration": -math.inf}}, "parameters.duration"),
    ({"quick": {"parameters": {"duration": math.nan}}}, "quick.parameters.duration"),
])
def test_nan_or_infinity_in_study_data_names_the_key(change, key):
    with pytest.raises(ValueError, match=rf"^study: {re.escape(key)} is NaN or infinite"):
        study_from_data({**SMALL, **change})


# --- grid size and progress -------------------------------------------------------------------

def test_grid_beyond_the_limit_is_refused_at_once(tmp_path, capsys):
    study_file = write_study(tmp_path / "study.json",
                             axes={"sigma_n": {"logspace": [-2, 2, 1_000_000]},
                                   "t_d": {"linspace": [0, 0.05, 1_000_000]}})
    start = time.perf_counter()
    status, err = run_cli(sweep_argv(study_file, tmp_path / "out"), capsys)
    assert time.perf_counter() - start < 5       # 10^12 points: refused from the counts
    assert_one_line_error(status, err, str(study_file), "1,000,000,000,000 points",
                          f"limit of {MAX_POINTS:,}", "--max-points")
    assert not (tmp_path / "out").exists()


def test_a_long_axis_loads_quickly_once_allowed():
    start = time.perf_counter()
    study = study_from_data({**SMALL, "axes": {"sigma_n": {"linspace": [0, 1, 200_000]}}},
                            max_points=None)
    assert study.size == 200_000 and time.perf_counter() - start < 5


def test_limit_can_be_raised_and_progress_shows_from_the_start(tmp_path, capsys):
    data = {**SMALL, "parameters": {**SMALL["parameters"], "duration": 0.05, "realizations": 1},
            "axes": {"sigma_n": {"linspace": [0.0, 1.0, 150]}, "t_d": {"linspace": [0, 0.01, 100]}}}
    with pytest.raises(ValueError, match="15,000 points"):
        study_from_data(data)
    study = study_from_data(data, max_points=20_000)
    assert study.size == 15_000

    class Stop(Exception):
        pass

    def stop(record, done, total):
        raise Stop

    start = time.perf_counter()
    with pytest.raises(Stop):
        run_sweep(study, tmp_path / "out", workers=1, progress=True, on_point=stop)
    assert time.perf_counter() - start < 10
    assert "/15000" in capsys.readouterr().err
    assert len(read_records(tmp_path / "out" / "points.jsonl")) == 1


def cli_has(command, option):
    from ris_predictive_control.cosim.cli import parser
    sub = next(a for a in parser()._actions if a.dest == "command").choices[command]
    return any(option in a.option_strings for a in sub._actions)


@pytest.mark.skipif(not cli_has("sweep", "--max-points"), reason="cli.py lacks --max-points")
def test_cli_max_points_raises_the_limit(tmp_path, capsys):
    study_file = write_study(tmp_path / "study.json", axes={"sigma_n": [0.1, 0.2, 0.3]})
    status, err = run_cli(sweep_argv(study_file, tmp_path / "out", "--max-points", "2"), capsys)
    assert_one_line_error(status, err, "3 points", "limit of 2", "--max-points 3")
    assert main(sweep_argv(study_file, tmp_path / "out", "--max-points", "3")) == 0
    status, err = run_cli(sweep_argv(study_file, tmp_path / "o2", "--max-points", "0"), capsys)
    assert_one_line_error(status, err, "--max-points must be an integer >= 1")


@pytest.mark.skipif(not cli_has("sweep", "--force"), reason="cli.py lacks --force")
def test_cli_force_replaces_a_full_sweep(small_run, tmp_path, capsys):
    out = copy_run(small_run, tmp_path / "out")
    study_file = write_study(tmp_path / "study.json")
    assert main(sweep_argv(study_file, out, "--quick", "--force")) == 0
    err = capsys.readouterr().err.strip()
    assert err.startswith("ris-cosim: warning: replacing the results of a full sweep") \
        and len(err.splitlines()) == 1, err


# --- the point store ----------------------------------------------------------------------------

DAMAGES = ["empty object", "key only", "JSON list", "string loss", "NaN loss",
           "too few realisations", "params not the key's", "seed not the key's", "no losses",
           "not UTF-8", "not JSON"]


def damaged(line):
    """Ways to damage one stored line (bytes, without its newline), by name."""
    rec = json.loads(line)

    def changed(change):
        copy = json.loads(line)
        change(copy)
        return json.dumps(copy).encode()

    return {
        "empty object": b"{}",
        "key only": json.dumps({"key": rec["key"]}).encode(),
        "JSON list": b"[1, 2]",
        "string loss": changed(lambda r: r["losses_db"]["ops"].update(whole="4.2 dB")),
        "NaN loss": changed(lambda r: r["losses_db"]["ops"].update(whole=math.nan)),
        "too few realisations": changed(lambda r: r["per_realization"]["ops"].update(whole=[1.0])),
        "params not the key's": changed(lambda r: r["params"].update(sigma_n=7.0)),
        "seed not the key's": changed(lambda r: r.update(seed=r["seed"] + 1)),
        "no losses": changed(lambda r: r.pop("losses_db")),
        "not UTF-8": b"\xff\xfe" + line[2:],
        "not JSON": line[: len(line) // 2] + b"}",
    }


def test_record_checks(small_run):
    good = small_run.records[0]
    assert record_problem(good) is None
    for change in ({"wall_s": math.inf}, {"realizations": True}, {"seed": "1"},
                   {"series": {"t": [0.1], "naive": [1.0]}}, {"engines": {"ops": 1}}):
        assert record_problem({**good, **change}) is not None, change
    assert set(DAMAGES) == set(damaged(json.dumps(good).encode()))


@pytest.mark.parametrize("where", ["first", "last"])
@pytest.mark.parametrize("damage", DAMAGES)
def test_damaged_line_is_skipped_with_a_warning_and_recomputed(damage, where, small_run,
                                                               tmp_path, capsys):
    """A damaged complete line, first or last (it ends with its newline, so it is not an
    interrupted write), is reported, left in the file and its point computed again."""
    out = copy_run(small_run, tmp_path / "out")
    store = out / "points.jsonl"
    lines = store.read_bytes().split(b"\n")
    assert lines[-1] == b"" and len(lines) >= 3
    index = 0 if where == "first" else len(lines) - 2
    lines[index] = damaged(lines[index])[damage]
    store.write_bytes(b"\n".join(lines))
    study_file = write_study(tmp_path / "study.json")
    status, err = run_cli(sweep_argv(study_file, out), capsys)
    assert status == 0, err

    assert err.startswith("ris-cosim: warning: ") and len(err.splitlines()) == 1, err
    assert f"{store}, line {index + 1}: skipped" in err
    records = json.loads((out / "results.json").read_text())["points"]
    assert [r["losses_db"] for r in records] == [r["losses_db"] for r in small_run.records]
    assert store.read_bytes().split(b"\n")[index] == lines[index]     # left for the user to see
    assert_finite_files(out, damaged_line=index)


@pytest.mark.parametrize("field", ["seed", "engine", "params"])
def test_a_record_that_disagrees_with_its_key_is_not_trusted(field, small_run):
    """The key names the point; a record whose seed, engine or params differ from it would put
    another point's losses under this point's name."""
    good = small_run.records[0]
    other = {"seed": good["seed"] + 1, "engine": "batch",
             "params": {**good["params"], "extra": 1}}[field]
    assert record_problem({**good, field: other}) == \
        "its key does not match its params, engine and seed"


def test_a_damaged_complete_last_line_is_skipped_not_cut(small_run, tmp_path):
    """Only a last line without its newline is an interrupted write (cut off); a complete line
    that is damaged is reported and left in the file like any other."""
    store = tmp_path / "points.jsonl"
    good = json.dumps(small_run.records[0]).encode()
    data = good + b"\n" + damaged(good)["key only"] + b"\n"
    store.write_bytes(data)
    messages = []
    records = store_module.open_store(store, on_damage=messages.append)
    assert list(records) == [small_run.records[0]["key"]]
    assert len(messages) == 1 and f"{store}, line 2: skipped" in messages[0]
    assert store.read_bytes() == data


def test_an_appended_point_is_on_disk_before_append_returns(small_run, tmp_path, monkeypatch):
    """Nothing computed is lost to a crash: the line is flushed and fsync'ed."""
    store = tmp_path / "points.jsonl"
    synced = []

    def fsync(fd):
        synced.append(os.fstat(fd).st_ino)
        assert store.read_bytes().endswith(b"\n")         # flushed before the fsync
    monkeypatch.setattr(store_module.os, "fsync", fsync)
    store_module.append_record(store, small_run.records[0])
    assert synced == [store.stat().st_ino]
    assert json.loads(store.read_text()) == small_run.records[0]


def test_every_point_of_a_sweep_is_fsynced_as_it_is_stored(tmp_path, monkeypatch):
    """Through a whole sweep, not append_record alone: the store is fsync'ed once per point,
    each time holding that many complete lines."""
    out = tmp_path / "out"
    store = out / "points.jsonl"
    lines_at_fsync = []
    real_fsync = os.fsync

    def fsync(fd):
        if Path(os.readlink(f"/proc/self/fd/{fd}")) == store:
            lines_at_fsync.append(store.read_bytes().count(b"\n"))
        real_fsync(fd)
    monkeypatch.setattr(store_module.os, "fsync", fsync)
    res = run_sweep(study_from_data(SMALL), out, workers=1)
    assert res.ran == 2
    assert lines_at_fsync == [1, 2]


def test_damaged_store_gives_the_same_results_through_the_api(small_run, tmp_path):
    out = copy_run(small_run, tmp_path / "out")
    store = out / "points.jsonl"
    first, rest = store.read_bytes().split(b"\n", 1)
    store.write_bytes(damaged(first)["string loss"] + b"\n" + rest)
    with pytest.warns(RunWarning, match="line 1: skipped"):
        res = run_sweep(study_from_data(SMALL), out, workers=1)
    assert (res.ran, res.skipped) == (1, 1)
    assert [r["losses_db"] for r in res.records] == [r["losses_db"] for r in small_run.records]


def test_truncated_last_line_is_cut_off_atomically(small_run, tmp_path, capsys):
    out = copy_run(small_run, tmp_path / "out")
    store = out / "points.jsonl"
    lines = store.read_bytes().splitlines()
    store.write_bytes(lines[0] + b"\n" + lines[1][:40])        # killed while writing point 2
    status, err = run_cli(sweep_argv(write_study(tmp_path / "study.json"), out), capsys)
    assert status == 0, err
    assert f"{store}, line 2: removed an incomplete last line" in err
    stored = store.read_bytes()
    assert stored.endswith(b"\n") and all(json.loads(x) for x in stored.splitlines())
    assert len(stored.splitlines()) == 2
    assert not [p for p in out.iterdir() if p.name.startswith(".")]      # no temporary file


def test_truncated_last_line_is_cut_even_if_the_sweep_then_stops(small_run, tmp_path):
    out = copy_run(small_run, tmp_path / "out")
    store = out / "points.jsonl"
    first = store.read_bytes().splitlines()[0]
    store.write_bytes(first + b'\n{"key": "half')

    class Stop(Exception):
        pass

    def stop(*args):
        raise Stop

    with pytest.warns(RunWarning, match="incomplete last line"), pytest.raises(Stop):
        run_sweep(study_from_data(SMALL), out, workers=1, on_point=stop)
    assert store.read_bytes().splitlines()[:1] == [first]
    assert all(json.loads(x) for x in store.read_bytes().splitlines())


@pytest.mark.parametrize("kind", ["folder", "symlink"])
def test_point_store_that_is_not_a_regular_file(kind, tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    elsewhere = tmp_path / "elsewhere.jsonl"
    elsewhere.write_text("")
    if kind == "folder":
        (out / "points.jsonl").mkdir()
    else:
        (out / "points.jsonl").symlink_to(elsewhere)
    status, err = run_cli(sweep_argv(write_study(tmp_path / "study.json"), out), capsys)
    what = {"folder": "is a folder", "symlink": "is a symbolic link"}[kind]
    assert_one_line_error(status, err, str(out / "points.jsonl"), what)
    assert elsewhere.read_text() == "" and listing(out) == ["points.jsonl"]


def test_fifo_as_point_store_fails_at_once(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    os.mkfifo(out / "points.jsonl")
    study_file = write_study(tmp_path / "study.json")
    result = subprocess.run([sys.executable, "-m", "ris_predictive_control.cosim.cli",
                             *sweep_argv(study_file, out)], capture_output=True, text=True,
                            timeout=60, cwd=tmp_path)
    err = result.stderr.strip()
    assert_one_line_error(result.returncode, err, "FIFO", str(out / "points.jsonl"))


@pytest.mark.parametrize("name", ["results.csv", "results.json", "small.png"])
def test_result_file_that_is_a_folder_is_refused_before_running(name, tmp_path, capsys):
    out = tmp_path / "out"
    (out / name).mkdir(parents=True)
    status, err = run_cli(sweep_argv(write_study(tmp_path / "study.json"), out), capsys)
    assert_one_line_error(status, err, str(out / name), "folder")
    assert listing(out) == [name]


# --- no NaN or Infinity in any output file -----------------------------------------------------

def test_non_finite_losses_are_stored_as_null(tmp_path, monkeypatch):
    real = execute.simulate

    def with_infinities(scenario, modes, engine, **kwargs):
        result = real(scenario, modes, engine, **kwargs)
        result.losses_db["ops"]["whole"] = math.nan
        result.power_dbm["naive"][0, :] = -math.inf
        return result

    monkeypatch.setattr(execute, "simulate", with_infinities)
    res = run_sweep(study_from_data(SMALL), tmp_path, workers=1)
    assert_finite_files(tmp_path)
    assert all(r["losses_db"]["ops"]["whole"] is None for r in res.records)
    data = json.loads((tmp_path / "results.json").read_text())
    assert data["points"][0]["losses_db"]["ops"]["whole"] is None
    per = read_records(tmp_path / "points.jsonl")
    assert all(None in r["per_realization"]["naive"]["whole"] for r in per.values())
    with open(tmp_path / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [row["ops:whole"] for row in rows] == ["", ""]


# --- the Dask scheduler ------------------------------------------------------------------------

def test_scheduler_without_dask_says_what_to_install(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)      # "not installed"
    real_import = builtins.__import__

    def no_dask(name, *args, **kwargs):
        if name.split(".")[0] in ("distributed", "dask"):
            raise ModuleNotFoundError(f"No module named {name!r}")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_dask)
    status, err = run_cli(sweep_argv(write_study(tmp_path / "study.json"), tmp_path / "out",
                                     "--scheduler", "tcp://127.0.0.1:8786"), capsys)
    assert_one_line_error(status, err, "--scheduler", 'pip install "ris-predictive-control[dask]"')
    assert not (tmp_path / "out").exists()


def test_unreachable_scheduler_is_one_line_and_writes_nothing(tmp_path, capsys):
    pytest.importorskip("distributed")
    status, err = run_cli(sweep_argv(write_study(tmp_path / "study.json"), tmp_path / "out",
                                     "--scheduler", "nonsense"), capsys)
    assert_one_line_error(status, err, "--scheduler 'nonsense'")
    assert not (tmp_path / "out").exists()


# --- a sweep that fails midway -----------------------------------------------------------------

@pytest.mark.parametrize("workers", [1, 2])
def test_failing_point_keeps_the_points_computed(workers, tmp_path):
    bad = {**SMALL, "axes": {"sigma_n": [0.1, -1.0, 0.5]}}
    study = study_from_data(bad, check_points=False)        # as if a value failed only late
    with pytest.raises(ValueError, match=r"point sigma_n = -1.0: .*sigma_n.*computed so far"):
        run_sweep(study, tmp_path, workers=workers)
    stored = read_records(tmp_path / "points.jsonl").values()
    assert sorted(r["params"]["sigma_n"] for r in stored) == ([0.1] if workers == 1 else [0.1, 0.5])
    assert not (tmp_path / "results.json").exists()          # written after a complete sweep only
    assert multiprocessing.active_children() == []            # no worker left
    fixed = run_sweep(study_from_data({**bad, "axes": {"sigma_n": [0.1, 0.3, 0.5]}}), tmp_path,
                      workers=1)
    assert fixed.ran == (2 if workers == 1 else 1)


# --- replacing the results of another kind of run ----------------------------------------------

def test_quick_sweep_does_not_replace_a_full_sweep_unless_forced(small_run, tmp_path, capsys):
    out = copy_run(small_run, tmp_path / "out")
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    study_file = write_study(tmp_path / "study.json")
    for options in (["--quick"], ["--engine", "batch"]):
        status, err = run_cli(sweep_argv(study_file, out, *options), capsys)
        assert_one_line_error(status, err, str(out), "a full sweep of small with engine reference",
                              "--force")
        assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    with pytest.warns(RunWarning, match="replacing the results of a full sweep"):
        quick = run_sweep(load_study(str(study_file), quick=True), out, workers=1, force=True)
    assert json.loads((out / "results.json").read_text())["run"] == {"quick": True,
                                                                    "engine": "reference"}
    assert quick.records[0]["realizations"] == 1
    full = run_sweep(load_study(str(study_file)), out, workers=1)     # quick -> full: no question
    assert full.ran == 0 and full.skipped == 2


def test_other_study_does_not_replace_a_full_sweep(small_run, tmp_path, capsys):
    out = copy_run(small_run, tmp_path / "out")
    other = write_study(tmp_path / "other.json", name="other")
    status, err = run_cli(sweep_argv(other, out), capsys)
    assert_one_line_error(status, err, "a full sweep of small", "--force")


@pytest.fixture
def committed_report(tmp_path):
    """A copy of the committed docs/results.md (a full report made before the first line
    recorded its kind) beside an empty results folder."""
    md = tmp_path / "results.md"
    md.write_bytes((REPO / "docs" / "results.md").read_bytes())
    return md


@pytest.mark.parametrize("options, fragment", [
    (["--quick"], "by a quick report"),
    (["--engine", "reference"], "run with --engine batch to refresh it"),
    (["--engine", "batch", "--studies", "noise"], "(engine batch, 1 study)"),
])
def test_report_does_not_replace_the_committed_full_report(options, fragment, committed_report,
                                                           capsys):
    if not (REPO / "docs" / "results.md").exists():
        pytest.skip("no committed report")
    before = committed_report.read_bytes()
    out = committed_report.with_suffix("")
    status, err = run_cli(["report", "--out", str(out), "--no-progress", *options], capsys)
    shipped = len(results_report.report_studies())        # the committed report has them all
    assert_one_line_error(status, err, str(committed_report), "holds a full report (engine batch, "
                          f"{shipped} studies)", "--force", fragment)
    assert committed_report.read_bytes() == before and not out.exists()


def test_report_kind_is_recorded_and_a_quick_report_is_replaced_freely(tmp_path, capsys):
    out = tmp_path / "results"
    md = results_report.run_report(out, quick=True, workers=1, studies=["ue1-goal"])
    first = md.read_text().splitlines()[0]
    assert first == ('<!-- ris-cosim report {"quick": true, "engine": "reference", '
                     '"studies": ["ue1-goal"]} -->')
    assert results_report.stored_kind(md) == results_report.report_kind(True, "reference",
                                                                        ["ue1-goal"])
    md.write_text(md.read_text().replace('"quick": true', '"quick": false'))   # now "full"
    with pytest.raises(ValueError, match="holds a full report .*by a quick report"):
        results_report.run_report(out, quick=True, workers=1, studies=["ue1-goal"])
    with pytest.warns(RunWarning, match="replacing .*results.md, a full report"):
        results_report.run_report(out, quick=True, workers=1, studies=["ue1-goal"], force=True)
    again = results_report.run_report(out, quick=True, workers=1, studies=["ue1-goal"])
    assert again.read_text().splitlines()[0] == first


@pytest.mark.parametrize("content", ["my own notes\n", b"\xff\xfe"])
def test_report_does_not_replace_a_file_it_did_not_write(content, tmp_path, capsys):
    md = tmp_path / "results.md"
    md.write_bytes(content if isinstance(content, bytes) else content.encode())
    status, err = run_cli(["report", "--quick", "--out", str(tmp_path / "results"),
                           "--studies", "ue1-goal", "--no-progress"], capsys)
    assert_one_line_error(status, err, str(md))
    assert md.read_bytes() == (content if isinstance(content, bytes) else content.encode())


@pytest.mark.parametrize("out", [".", "..", "/"])
def test_report_out_must_name_a_folder(out, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    status, err = run_cli(["report", "--quick", "--out", out, "--studies", "ue1-goal"], capsys)
    assert_one_line_error(status, err, "--out must name a folder")
    assert listing(tmp_path) == []


def test_a_quick_report_without_out_goes_to_out_results_quick(tmp_path, capsys, monkeypatch):
    """The README's refresh command names docs/results; a smoke test must not land there."""
    monkeypatch.chdir(tmp_path)
    status, err = run_cli(["report", "--quick", "--studies", "ue1-goal", "--no-progress"],
                          capsys)
    assert status == 0, err
    assert (tmp_path / "out" / "results-quick.md").is_file()
    assert not (tmp_path / "docs").exists()


def test_a_full_report_without_out_goes_to_out_results(tmp_path, capsys, monkeypatch):
    """The committed report is docs/results.md; only an explicit --out docs/results refreshes
    it, so a plain full run (here of one small study) lands in out/."""
    monkeypatch.chdir(tmp_path)
    status, err = run_cli(["report", "--studies", "ue1-goal", "--engine", "batch",
                           "--no-progress"], capsys)
    assert status == 0, err
    assert (tmp_path / "out" / "results.md").is_file()
    assert (tmp_path / "out" / "results" / "ue1-goal" / "points.jsonl").is_file()
    assert not (tmp_path / "docs").exists()


def test_report_that_is_a_folder(tmp_path, capsys):
    (tmp_path / "results.md").mkdir()
    status, err = run_cli(["report", "--quick", "--out", str(tmp_path / "results"),
                           "--studies", "ue1-goal"], capsys)
    assert_one_line_error(status, err, "results.md", "folder")


# --- worker processes end with the sweep -------------------------------------------------------

SWEEP_SCRIPT = textwrap.dedent("""
    import sys
    from ris_predictive_control.cosim.sweep import execute
    from ris_predictive_control.cosim.sweep.study import study_from_data
    if sys.argv[2] == "polling":          # the portable fallback alone
        execute._ask_kernel_to_end_with_parent = lambda: None
    study = study_from_data({"name": "slow", "scenario": "ue1", "modes": ["ops", "adaptive"],
                             "parameters": {"duration": 30.0, "M": 4, "N": 4, "realizations": 4},
                             "axes": {"sigma_n": [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]},
                             "plot": {"kind": "lines", "x": "sigma_n"}})
    execute.run_sweep(study, sys.argv[1], workers=2)
""")


def children(pid):
    """Live (non-zombie) processes whose parent is ``pid``."""
    found = []
    for stat_file in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat_file.read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        if int(fields[1]) == pid and fields[0] != "Z":
            found.append(int(stat_file.parent.name))
    return found


def alive(pid):
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state != "Z"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("watch", ["prctl", "polling"])
def test_workers_end_when_the_sweep_is_killed(watch, tmp_path):
    sweep = subprocess.Popen([sys.executable, "-c", SWEEP_SCRIPT, str(tmp_path / "out"), watch],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    workers = []
    try:
        deadline = time.monotonic() + 60
        while len(workers) < 2 and time.monotonic() < deadline:
            time.sleep(0.1)
            workers = children(sweep.pid)
        assert len(workers) >= 2, "the sweep started no workers"
        time.sleep(1.0)                      # the workers are past their initializer
        sweep.send_signal(signal.SIGKILL)
        sweep.wait(timeout=10)
        deadline = time.monotonic() + 5
        while any(map(alive, workers)) and time.monotonic() < deadline:
            time.sleep(0.1)
        left = [p for p in workers if alive(p)]
        assert not left, f"workers {left} outlived the sweep"
    finally:                                 # leave no process, whatever failed
        if sweep.poll() is None:
            sweep.kill()
            sweep.wait()
        for pid in filter(alive, workers):
            os.kill(pid, signal.SIGKILL)
