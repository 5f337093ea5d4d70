"""`ris-cosim` under bad input (docs/reliability.md): bad scenario files, bad options and
unwritable output folders give one line ``ris-cosim: error: ...`` and exit status 2, never a
traceback; result files are written atomically, so an interrupted run leaves the previous file
intact and no temporary file behind.
"""

import json

import numpy as np
import pytest

from ris_predictive_control.cosim import files, report
from ris_predictive_control.cosim.cli import main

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
    pytest.param(b"\xff\xfe\x00garbage", "", id="not UTF-8"),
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
    pytest.param(with_changes(parameters={"r_tx": [1.0, 2.0]}), "r_tx must have 3 components",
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
                          "cannot read scenario file")


BAD_OPTIONS = [
    pytest.param(["--duration", "-1"], "duration", id="negative duration"),
    pytest.param(["--duration", "nan"], "duration", id="NaN duration"),
    pytest.param(["--duration", "inf"], "duration", id="infinite duration"),
    pytest.param(["--td", "nan"], "t_d", id="NaN delay"),
    pytest.param(["--sigma-n", "-0.5"], "sigma_n", id="negative noise"),
    pytest.param(["--realizations", "0"], "realizations", id="no realisation"),
    pytest.param(["--seed", "abc"], "--seed", id="seed not an integer"),
    pytest.param(["--fmi", "4"], "--fmi", id="FMI 4"),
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
    assert_one_line_error(status, err, "cannot write to output folder")
    assert target.read_text() == "keep me"


# atomic writes ---------------------------------------------------------------------------------

class Interrupted(Exception):
    pass


@pytest.mark.parametrize("error", [Interrupted, KeyboardInterrupt])
def test_interrupted_write_keeps_the_old_file(error, tmp_path):
    path = tmp_path / "summary.json"
    files.atomic_write(path, lambda f: f.write('{"complete": true}'))

    def half_then_fail(f):
        f.write('{"complete": fa')
        f.flush()
        raise error()

    with pytest.raises(error):
        files.atomic_write(path, half_then_fail)
    assert json.loads(path.read_text()) == {"complete": True}
    assert [p.name for p in tmp_path.iterdir()] == ["summary.json"]     # no temporary file


def test_interrupted_first_write_leaves_nothing(tmp_path):
    def half_then_fail(f):
        f.write("a,b\n1,")
        raise Interrupted()

    with pytest.raises(Interrupted):
        files.atomic_write(tmp_path / "new.csv", half_then_fail)
    assert list(tmp_path.iterdir()) == []


def test_interrupted_run_keeps_the_previous_results(tmp_path, monkeypatch, capsys):
    """A second run into the same folder dies while writing timeseries.csv: the previous
    timeseries.csv and plots survive whole and no temporary file is left."""
    out = tmp_path / "out"
    argv = ["run", "ue1", "--engine", "reference", "--duration", "0.05", "--modes", "ops",
            "--out", str(out)]
    assert main(argv) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    real = np.savetxt

    def dies_midway(f, data, **kwargs):
        real(f, data[: len(data) // 2], **kwargs)
        raise KeyboardInterrupt

    monkeypatch.setattr(report.np, "savetxt", dies_midway)
    assert main(argv[:-1] + [str(out)]) == 130          # "ris-cosim: interrupted"
    assert sorted(p.name for p in out.iterdir()) == sorted(before)      # no temporary file
    for name in ("timeseries.csv", "power.png", "trajectory.png"):
        assert (out / name).read_bytes() == before[name], name


def test_interrupted_run_does_not_leave_a_new_summary(tmp_path, monkeypatch):
    out = tmp_path / "out"

    def argv(duration):
        return ["run", "ue1", "--engine", "reference", "--duration", duration, "--modes", "ops",
                "--out", str(out)]

    assert main(argv("0.05")) == 0
    before = (out / "summary.json").read_bytes()

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(report, "plot_power", interrupted)
    assert main(argv("0.06")) == 130
    assert (out / "summary.json").read_bytes() == before


def test_interrupted_plot_keeps_the_old_image(tmp_path, monkeypatch):
    from matplotlib.figure import Figure

    path = tmp_path / "power.png"
    path.write_bytes(b"\x89PNG old")

    def broken(self, name, **kwargs):
        with open(name, "wb") as f:
            f.write(b"\x89PNG half")
        raise KeyboardInterrupt

    monkeypatch.setattr(Figure, "savefig", broken)
    with pytest.raises(KeyboardInterrupt):
        files.save_figure(Figure(), path)
    assert path.read_bytes() == b"\x89PNG old"
    assert [p.name for p in tmp_path.iterdir()] == ["power.png"]
