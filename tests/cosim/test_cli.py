"""The `ris-cosim` command line (reference engine; the FMU engine is in test_master.py)."""

import json

import numpy as np
import pytest

from ris_predictive_control.controller.lut import PhaseLUT, read_lut
from ris_predictive_control.cosim.cli import main


def test_run_writes_summary_timeseries_and_plots(tmp_path, capsys):
    out = tmp_path / "ue1"
    assert main(["run", "ue1", "--engine", "reference", "--profile", "paper-fit", "--power",
                 "paper", "--sigma-n", "0", "--duration", "1.5", "--td", "0.02",
                 "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary) >= {"scenario", "profile", "engine", "fmi", "parameters", "losses_db",
                            "mean_power_dbm", "wall_s"}
    assert summary["losses_db"]["naive"]["whole"] == pytest.approx(4.31, abs=0.09)
    assert "ideal" not in summary["losses_db"]
    assert summary["parameters"]["t_d"] == 0.02 and summary["parameters"]["power"] == "paper"
    header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert header[:4] == ["time_s", "p_x_m", "p_y_m", "p_z_m"] and "opa_power_dBm" in header
    assert len((out / "timeseries.csv").read_text().splitlines()) == 1501
    for png in ("power.png", "trajectory.png"):
        assert (out / png).read_bytes()[:4] == b"\x89PNG"
    printed = capsys.readouterr().out
    assert "naive" in printed and "summary.json" in printed
    assert not list(out.glob(".*"))          # no temporary files left behind


@pytest.mark.parametrize("argv, message", [
    (["run", "ue9", "--engine", "reference"], "unknown scenario"),
    (["run", "ue1", "--td", "abc"], "--td"),
    (["run", "ue1", "--modes", "ops,kalman"], "kalman"),
    (["run", "ue1", "--engine", "reference", "--tm", "-0.1"], "--tm must be"),
    (["run", "ue1", "--profile", "best"], "profile"),
    (["frobnicate"], "invalid choice"),
])
def test_bad_input_is_one_line_and_status_2(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err and "Traceback" not in err


def test_unwritable_output_folder(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert main(["run", "ue1", "--engine", "reference", "--out", str(blocker / "sub")]) == 2
    assert "cannot write" in capsys.readouterr().err


def test_scenarios_lists_every_scenario(capsys):
    assert main(["scenarios"]) == 0
    listed = capsys.readouterr().out
    for name in ("ue1", "ue2-diesel", "ue2-electric", "ue3", "ue4"):
        assert name in listed


@pytest.mark.parametrize("bits", ["2", "continuous"])
def test_lut_writes_a_table_the_lut_reader_takes(tmp_path, capsys, bits):
    path = tmp_path / f"lut-{bits}.csv"
    assert main(["lut", "--bits", bits, "--out", str(path)]) == 0
    voltages = read_lut(path)
    expected = PhaseLUT.quantised(None if bits == "continuous" else int(bits)).voltages
    np.testing.assert_array_equal(voltages, expected)
    printed = capsys.readouterr().out
    assert f"wrote {path}" in printed
    if bits == "2":
        assert len(np.unique(voltages)) == 4
        assert "0.000" in printed and "12.000" in printed and "|Gamma|" in printed


@pytest.mark.parametrize("argv, message", [
    (["lut", "--bits", "0"], "--bits: expected 1, 2, 3, 4 or continuous, got '0'"),
    (["lut", "--bits", "5"], "got '5'"),
    (["lut", "--bits", "x"], "got 'x'"),
    (["lut", "--bits", "1.5"], "got '1.5'"),
    (["lut"], "--bits"),
])
def test_lut_refuses_bad_bits(argv, message, capsys, tmp_path):
    assert main(argv + ["--out", str(tmp_path / "lut.csv")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err and "Traceback" not in err
    assert not (tmp_path / "lut.csv").exists()


@pytest.mark.parametrize("target", ["missing/lut.csv", "."])
def test_lut_refuses_an_unwritable_path(tmp_path, capsys, target):
    assert main(["lut", "--bits", "1", "--out", str(tmp_path / target)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "cannot write" in err
