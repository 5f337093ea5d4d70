"""Result files are written atomically and published together (docs/reliability.md): an
interrupted write keeps the previous file and leaves no temporary file; a run that cannot write
one of its files (a full disk, a folder in the way) publishes none of them.
"""

import errno
import json

import numpy as np
import pytest

from ris_predictive_control.cosim import files, report
from ris_predictive_control.cosim.cli import main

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


# a run publishes all its files or none ------------------------------------------------------

RUN = ["run", "ue1", "--engine", "reference", "--duration", "0.05", "--modes", "ops"]


def one_line_error(capsys):
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("ris-cosim: error: "), err
    return err


def test_a_folder_where_a_result_file_belongs_is_refused_before_the_run(tmp_path, capsys):
    out = tmp_path / "out"
    (out / "summary.json").mkdir(parents=True)
    assert main(RUN + ["--out", str(out)]) == 2
    assert "summary.json: it exists and is not a regular file" in one_line_error(capsys)
    assert [p.name for p in out.iterdir()] == ["summary.json"]      # nothing else written


@pytest.mark.parametrize("failing", ["plot_power", "plot_trajectory", "write_summary"])
def test_a_full_disk_publishes_nothing(failing, tmp_path, monkeypatch, capsys):
    """The disk fills while the files are written: the previous run's files all survive, no
    temporary file is left, and the error is one line."""
    out = tmp_path / "out"
    assert main(RUN + ["--out", str(out)]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    capsys.readouterr()

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device", str(out / "x"))

    monkeypatch.setattr(report, failing, full)
    assert main(RUN[:-1] + ["naive", "--out", str(out)]) == 2
    assert "No space left on device; nothing was written" in one_line_error(capsys)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


def test_result_files_hold_no_nan_or_infinity(tmp_path):
    out = tmp_path / "out"
    assert main(RUN + ["--out", str(out)]) == 0

    def refuse(constant):
        raise AssertionError(f"{constant} in summary.json")

    json.loads((out / "summary.json").read_text(), parse_constant=refuse)
    data = np.loadtxt(out / "timeseries.csv", delimiter=",", skiprows=1)
    assert np.all(np.isfinite(data))


def test_a_summary_with_nan_is_refused_not_written(tmp_path):
    with pytest.raises(ValueError):
        with files.published_together():
            files.atomic_write(tmp_path / "summary.json",
                               lambda f: f.write(json.dumps({"x": float("nan")}, allow_nan=False)))
    assert list(tmp_path.iterdir()) == []
