"""`ris-cosim` under bad input (docs/reliability.md): bad scenario files, bad options, values
beyond the controller's limits, files that are not regular, unwritable output folders and runs
too large for the memory give one line ``ris-cosim: error: ...`` naming the option or file and
exit status 2, never a traceback; nothing is written and no folder is left behind. (Result
files: test_result_files.py.)
"""

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from ris_predictive_control.cosim.cli import main
from ris_predictive_control.physics import datafiles

GOOD = {"name": "mine", "description": "a user scenario",
        "trajectory": {"kind": "constant-acceleration", "x0": [10.0, 50.0, -30.0, 20.0, 0.0, 0.0],
                       "u": [0.0, -4.0, 0.0]},
        "duration": 0.05}


def with_changes(**changes):
    data = json.loads(json.dumps(GOOD))
    for key, value in changes.items():
        if value is None:
            data.pop(key)
        else:
            data[key] = value
    return data


def run_cli(argv, capsys):
    status = main(argv)
    captured = capsys.readouterr()
    return status, captured.err.strip()


def assert_one_line_error(status, err, message):
    assert status == 2, err
    assert len(err.splitlines()) == 1, err
    assert err.startswith("ris-cosim: error: ") and "Traceback" not in err, err
    assert message in err, err


BAD_FILES = [
    pytest.param("{not json", "not valid JSON", id="invalid JSON"),
    pytest.param("", "not valid JSON", id="empty file"),
    pytest.param('{"name": NaN}', "it holds NaN, which JSON does not have", id="NaN in JSON"),
    pytest.param(b"\xff\xfe\x00garbage", "not UTF-8 text", id="not UTF-8"),
    pytest.param(with_changes(name=None), "lacks the key 'name'", id="missing name"),
    pytest.param(with_changes(description=None), "lacks the key 'description'",
                 id="missing description"),
    pytest.param(with_changes(trajectory=None), "lacks the key 'trajectory'",
                 id="missing trajectory"),
    pytest.param(with_changes(trajectory={"kind": "teleport"}), "unknown trajectory kind",
                 id="unknown trajectory kind"),
    pytest.param(with_changes(duration=-1.0), "duration must be a finite number > 0",
                 id="negative duration"),
    pytest.param(with_changes(duration=0), "duration must be a finite number > 0",
                 id="zero duration"),
    pytest.param(with_changes(parameters={"realizations": 0}), "realizations must be an integer",
                 id="zero realizations"),
    pytest.param(with_changes(parameters={"M": 2.5}), "M must be an integer", id="fractional M"),
    pytest.param(with_changes(parameters={"r_tx": [1.0, 2.0]}), "r_tx must be 3 finite numbers",
                 id="r_tx of 2 components"),
    pytest.param(with_changes(parameters={"T_M": -0.1}), "T_M must be a finite number > 0",
                 id="negative T_M"),
    pytest.param(with_changes(parameters={"sigma_n": -1.0}), "sigma_n", id="negative sigma_n"),
    pytest.param(with_changes(parameters={"power": "loud"}), "power", id="unknown power model"),
    pytest.param(with_changes(parameters={"warp": 9}), "unknown run parameter(s) warp",
                 id="unknown parameter"),
    pytest.param(with_changes(trajectory={"kind": "tii-csv", "path": "missing.csv"}),
                 "missing.csv", id="missing trajectory file"),
    pytest.param([1, 2, 3], "lacks the key", id="JSON list"),
    pytest.param(5, "", id="JSON number"),
    pytest.param(with_changes(trajectory=5), "trajectory", id="trajectory not an object"),
    pytest.param(with_changes(trajectory={"x0": [0.0] * 6}), "kind", id="trajectory without kind"),
    pytest.param(with_changes(trajectory={"kind": "constant-acceleration"}), "x0",
                 id="trajectory without its keys"),
    pytest.param(with_changes(duration="long"), "duration", id="duration not a number"),
    pytest.param(with_changes(parameters={"r_tx": 5}), "r_tx", id="r_tx not a list"),
    pytest.param(with_changes(profiles="x"), "profiles", id="profiles not an object"),
    pytest.param(with_changes(windows={"mine": [0.1]}), "windows", id="window of one number"),
]


@pytest.mark.parametrize("content, message", BAD_FILES)
def test_bad_scenario_file(content, message, tmp_path, capsys):
    path = tmp_path / "scenario.json"
    if isinstance(content, bytes):
        path.write_bytes(content)
    elif isinstance(content, str):
        path.write_text(content)
    else:
        path.write_text(json.dumps(content))
    status, err = run_cli(["run", str(path), "--engine", "reference", "--modes", "ops",
                           "--out", str(tmp_path / "out")], capsys)
    assert_one_line_error(status, err, message)
    assert not (tmp_path / "out" / "summary.json").exists()


def test_good_user_scenario_file_runs(tmp_path, capsys):
    path = tmp_path / "scenario.json"
    path.write_text(json.dumps(GOOD))
    assert main(["run", str(path), "--engine", "reference", "--modes", "ops",
                 "--out", str(tmp_path / "out")]) == 0
    assert json.loads((tmp_path / "out" / "summary.json").read_text())["scenario"] == "mine"


def test_scenario_folder_named_like_a_file(tmp_path, capsys):
    folder = tmp_path / "scenario.json"
    folder.mkdir()
    assert_one_line_error(*run_cli(["run", str(folder), "--engine", "reference"], capsys),
                          "not a regular file")


BAD_OPTIONS = [
    pytest.param(["--duration", "-1"], "duration", id="negative duration"),
    pytest.param(["--duration", "nan"], "duration", id="NaN duration"),
    pytest.param(["--duration", "inf"], "duration", id="infinite duration"),
    pytest.param(["--td", "nan"], "--td must be", id="NaN delay"),
    pytest.param(["--sigma-n", "-0.5"], "--sigma-n must be", id="negative noise"),
    pytest.param(["--realizations", "0"], "realizations", id="no realisation"),
    pytest.param(["--seed", "abc"], "--seed", id="seed not an integer"),
    pytest.param(["--fmi", "4"], "--fmi", id="FMI 4"),
    pytest.param(["--fmi", "3"], "--fmi applies to the fmu engine only", id="--fmi elsewhere"),
    pytest.param(["--engine", "gpu"], "unknown engine 'gpu'", id="unknown engine"),
    pytest.param(["--modes", "naive,kalman"], "unknown mode 'kalman'", id="unknown mode"),
    pytest.param(["--profile", "best"], "unknown profile 'best'", id="unknown profile"),
    pytest.param(["--reflection", "mirror"], "--reflection", id="unknown reflection"),
    pytest.param(["--modes", ""], "no mode", id="empty modes"),
    pytest.param(["--modes", ",,"], "no mode", id="only commas"),
    pytest.param(["--unknown"], "unrecognized arguments", id="unknown option"),
]


@pytest.mark.parametrize("options, message", BAD_OPTIONS)
def test_bad_option(options, message, tmp_path, capsys):
    status, err = run_cli(["run", "ue1", "--engine", "reference", "--out", str(tmp_path / "o")]
                          + options, capsys)
    assert_one_line_error(status, err, message)


def test_missing_scenario_argument(capsys):
    assert_one_line_error(*run_cli(["run"], capsys), "scenario")


@pytest.mark.parametrize("where", ["under a file", "in /proc"])
def test_unwritable_output_folder(where, tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    out = blocker / "sub" if where == "under a file" else "/proc/ris-cosim-test"
    status, err = run_cli(["run", "ue1", "--engine", "reference", "--duration", "0.01",
                           "--out", str(out)], capsys)
    assert_one_line_error(status, err, "cannot write to output folder")


def test_output_path_is_a_file(tmp_path, capsys):
    target = tmp_path / "taken"
    target.write_text("keep me")
    status, err = run_cli(["run", "ue1", "--engine", "reference", "--duration", "0.01",
                           "--out", str(target)], capsys)
    assert_one_line_error(status, err, "is not a folder")
    assert target.read_text() == "keep me"


# round 2: the controller's limits, non-regular files, huge runs, clean failures ---------------

ENGINES = ["fmu", "reference", "batch", "blocks"]
FAR = [1e300, 50.0, -30.0, 20.0, 0.0, 0.0]

LIMITS = [
    pytest.param({"parameters": {"M": 10000, "N": 10000}}, "M must be an integer >= 1 and <= 4096",
                 id="M beyond 4096"),
    pytest.param({"parameters": {"M": 1e30}}, "M must be an integer >= 1 and <= 4096", id="M 1e30"),
    pytest.param({"parameters": {"M": 4096, "N": 4096}}, "M * N must be <= 4194304",
                 id="M * N beyond the FMU's"),
    pytest.param({"parameters": {"frequency": 1e300}}, "frequency must be <= 1e+15 Hz",
                 id="frequency 1e300"),
    pytest.param({"parameters": {"r_tx": [1e300, 0, 0]}}, "within +/- 1e+06 m", id="r_tx 1e300"),
    pytest.param({"parameters": {"r_tx": [0, 0, 0]}}, "must not be the RIS centre", id="r_tx 0"),
    pytest.param({"parameters": {"q": -5}}, "q must be a finite number >= 0", id="negative q"),
    pytest.param({"parameters": {"dropout": 1.5}}, "dropout must be a probability",
                 id="dropout 1.5"),
    pytest.param({"parameters": {"jitter": 1e300}}, "jitter must be <= 1e+09 s", id="jitter 1e300"),
    pytest.param({"parameters": {"seed": -3}}, "seed must be an integer >= 0", id="negative seed"),
    pytest.param({"trajectory": {**GOOD["trajectory"], "x0": FAR}},
                 "beyond the controller's range of +/- 1e+06 m", id="x0 1e300"),
    pytest.param({"M": 5}, "unknown key(s) 'M'", id="M at the top level"),
    pytest.param({"trajectory": {**GOOD["trajectory"], "speed": 3}}, "unknown key(s) 'speed'",
                 id="unknown trajectory key"),
    pytest.param({"profiles": {"paper-fit": {"duraton": 1}}}, "unknown key(s) 'duraton'",
                 id="unknown key in a profile entry"),
    pytest.param({"profiles": {"paper_fit": {}}}, "unknown profile", id="unknown profile entry"),
    pytest.param({"name": ""}, "'name' must be a non-empty string", id="empty name"),
    pytest.param({"windows": {"late": [0, 1e308]}}, "t1 <= 1e+09", id="window to 1e308 s"),
    pytest.param({"parameters": {"T": 1e-300}}, "at most 1e+12 control steps", id="T 1e-300"),
]


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("changes, message", LIMITS)
def test_values_beyond_the_limits(changes, message, engine, tmp_path, capsys):
    """One set of limits, the FMU's, checked before anything runs on every engine: no NaN
    result, no FMU traceback, nothing written."""
    path = tmp_path / "scenario.json"
    path.write_text(json.dumps({**GOOD, **changes}))
    out = tmp_path / "new" / "out"
    assert_one_line_error(*run_cli(["run", str(path), "--engine", engine, "--out", str(out)],
                                   capsys), message)
    assert not (tmp_path / "new").exists()          # the folders it created are gone again


ROUND2_OPTIONS = [
    pytest.param(["--duration", "0.0001"], "the run would have no step", id="zero steps"),
    pytest.param(["--duration", "1e308"], "--duration must be <= 1e+09 s", id="duration 1e308"),
    pytest.param(["--tm", "1e308"], "--tm must be <= 1e+09 s", id="T_M 1e308"),
    pytest.param(["--seed", "-1"], "--seed must be an integer >= 0", id="negative seed"),
    pytest.param(["--realizations", "1000000000"], "GiB of memory", id="1e9 realisations"),
    pytest.param(["--duration", "1e9"], "GiB of memory", id="duration 1e9 s"),
    pytest.param(["--out", ""], "output folder must not be empty", id="empty output folder"),
]


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("options, message", ROUND2_OPTIONS)
def test_bad_option_round2(options, message, engine, tmp_path, capsys):
    """Each names the option the user gave, and a run that cannot fit in memory is refused from
    an estimate before anything is allocated (no progress bar either)."""
    argv = ["run", "ue1", "--engine", engine, "--out", str(tmp_path / "o")]
    assert_one_line_error(*run_cli(argv + options, capsys), message)
    assert not (tmp_path / "o").exists()


def test_a_missing_scenario_file_is_no_such_file(tmp_path, capsys):
    assert_one_line_error(*run_cli(["run", str(tmp_path / "mine.json")], capsys),
                          f"scenario file {tmp_path / 'mine.json'}: no such file")


def test_fmi2_with_another_ris_size_says_to_use_fmi3(tmp_path, capsys):
    path = tmp_path / "scenario.json"
    path.write_text(json.dumps({**GOOD, "parameters": {"M": 5, "N": 7}}))
    assert_one_line_error(*run_cli(["run", str(path), "--out", str(tmp_path / "o")], capsys),
                          "use the FMI 3 FMU (--fmi 3)")
    assert main(["run", str(path), "--fmi", "3", "--out", str(tmp_path / "o")]) == 0


@pytest.mark.parametrize("kind", ["folder", "fifo", "device", "too large", "nested", "not UTF-8"])
def test_files_that_cannot_be_data(kind, tmp_path, capsys):
    """What is not a regular file is refused before it is opened (a FIFO would block, /dev/zero
    never end); a file is read up to MAX_FILE_BYTES; JSON nested 100 000 deep is one line."""
    path = tmp_path / "scenario.json"
    message = {"folder": "not a regular file", "fifo": "not a regular file",
               "device": "not a regular file", "too large": "larger than 64 MiB",
               "nested": "nested too deeply", "not UTF-8": "not UTF-8 text"}[kind]
    if kind == "folder":
        path.mkdir()
    elif kind == "fifo":
        os.mkfifo(path)
    elif kind == "device":
        path = "/dev/zero"
    elif kind == "too large":
        with open(path, "wb") as f:
            f.truncate(datafiles.MAX_FILE_BYTES + 1)
    elif kind == "nested":
        path.write_text("[" * 100000 + "]" * 100000)
    else:
        path.write_bytes(b"{\"name\": \"\xff\"}")
    status, err = run_cli(["run", str(path), "--engine", "reference",
                           "--out", str(tmp_path / "o")], capsys)
    assert_one_line_error(status, err, message)
    assert str(path) in err


def test_a_trajectory_csv_that_is_a_folder(tmp_path, capsys):
    (tmp_path / "log.csv").mkdir()
    path = tmp_path / "scenario.json"
    path.write_text(json.dumps({**GOOD, "trajectory": {"kind": "tii-csv", "path": "log.csv"}}))
    assert_one_line_error(*run_cli(["run", str(path), "--engine", "reference",
                                    "--out", str(tmp_path / "o")], capsys),
                          "log.csv: not a regular file")


def test_a_delay_longer_than_the_run_is_a_warning(tmp_path, capsys):
    assert main(["run", "ue1", "--engine", "reference", "--duration", "0.05", "--td", "0.1",
                 "--out", str(tmp_path / "o")]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["ris-cosim: warning: t_d = 0.1 s is not shorter than the run (0.05 s): no "
                   "setting after the first takes effect"]


def test_a_refused_run_leaves_no_fmu_folder(tmp_path, monkeypatch, capsys):
    """The FMU engine extracts into a temporary folder; a run that fails (here: a UE that
    leaves the range) removes it."""
    monkeypatch.setenv("TMPDIR", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    import tempfile
    monkeypatch.setattr(tempfile, "tempdir", None)
    path = tmp_path / "scenario.json"
    path.write_text(json.dumps({**GOOD, "duration": 0.3,
                                "trajectory": {**GOOD["trajectory"], "u": [0.0, 4e7, 0.0]}}))
    assert_one_line_error(*run_cli(["run", str(path), "--out", str(tmp_path / "o")], capsys),
                          "beyond the controller's range")
    assert list((tmp_path / "tmp").iterdir()) == []
    assert not (tmp_path / "o").exists()


def test_sigterm_stops_the_run_cleanly(tmp_path):
    """SIGTERM unwinds like Ctrl-C: status 143, one line, no output folder, no FMU folder."""
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    out = tmp_path / "o" / "deep"
    proc = subprocess.Popen([sys.executable, "-m", "ris_predictive_control.cosim.cli", "run",
                             "ue1", "--realizations", "200", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "TMPDIR": str(tmp)})
    deadline = time.monotonic() + 60
    while not any(tmp.iterdir()) and time.monotonic() < deadline:     # the FMU is extracted
        time.sleep(0.05)
    time.sleep(0.5)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    assert err.rstrip().splitlines()[-1] == "ris-cosim: terminated"
    assert "Traceback" not in err
    assert list(tmp.iterdir()) == []
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("command", [["scenarios"], ["run", "ue1", "--duration", "0.2"]])
def test_a_closed_stdout_pipe_stops_quietly(tmp_path, command):
    """stdout into a pipe whose reader has gone (`ris-cosim scenarios | head -1` once head has
    exited): no traceback, no error line, status 141 as for a process stopped by SIGPIPE; a
    run's files are written before its summary is printed."""
    read_end, write_end = os.pipe()
    os.close(read_end)
    out = tmp_path / "o"
    extra = ["--out", str(out)] if command[0] == "run" else []
    try:
        proc = subprocess.run([sys.executable, "-m", "ris_predictive_control.cosim.cli",
                               *command, *extra], stdout=write_end, stderr=subprocess.PIPE,
                              text=True, timeout=120)
    finally:
        os.close(write_end)
    assert proc.returncode == 141, proc.stderr
    assert proc.stderr == ""
    if extra:
        assert (out / "summary.json").is_file()


def test_a_broken_pipe_that_is_not_stdout_is_an_error(monkeypatch, capfd):
    """A BrokenPipeError while stdout is fine (another pipe's, e.g. a worker's) is not a closed
    stdout: the usual one-line error and status 2, not the quiet stop."""
    from ris_predictive_control.cosim import commands

    def broken(args):
        raise BrokenPipeError(32, "Broken pipe")
    monkeypatch.setattr(commands, "scenarios", broken)
    assert main(["scenarios"]) == 2
    out, err = capfd.readouterr()
    assert out == ""
    assert err == "ris-cosim: error: Broken pipe\n"
