"""`ris-cosim bench --quick --json` end to end: its timings are not checked, but everything that
follows from them is - the rows and keys it prints, their types and units, and the derived
numbers (per-cell costs, the per-mode ratios, the peer ratios, the target rows' ratios and
verdicts) against the timings they name; and the notes that say why a part is missing."""

import contextlib
import io
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
from importlib.util import find_spec

import pytest
from fmpy import extract, read_model_description

from ris_predictive_control.controller.fmu import fmu_path
from ris_predictive_control.controller.observer import MODE_NUMBERS
from ris_predictive_control.cosim import bench as bench_module
from ris_predictive_control.cosim.bench import (BENCH_BINARY, CHANNEL_BENCH, FMI2_BENCH,
                                                PLAIN_STEP, SIZES, table)
from ris_predictive_control.cosim.cli import main

REL = 1e-12
HAS_PEER = find_spec("pythonfmu") is not None
STEP_KEYS = {"M", "N", "fmpy_us", "fmpy_ns_per_cell", "c_us", "fmu_heap_kib_per_instance",
             "fmpy_rss_kib_per_instance", "c_fallback_cells", "plain_c_us"} | (
                 {"c_ns_per_cell"} if BENCH_BINARY.exists() else set())


def _peer_from_c():
    """Whether this environment can host the pythonfmu peer in a C process."""
    if not (HAS_PEER and FMI2_BENCH.exists()):
        return False
    try:
        bench_module._embedded_python()
    except RuntimeError:
        return False
    return True


PEER_FROM_C = _peer_from_c()


def _no_constant(name):
    raise ValueError(f"{name} in the JSON output")


@pytest.fixture(scope="module")
def bench():
    """The JSON `ris-cosim bench --quick --json --repeat 1` prints (NaN / Infinity refused)."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["bench", "--quick", "--json", "--repeat", "1"]) == 0
    return json.loads(out.getvalue(), parse_constant=_no_constant)


def is_time(value, low, high):
    """A float in [low, high] (the unit's plausible range: us per step, s per run)."""
    return isinstance(value, float) and math.isfinite(value) and low <= value <= high


def test_bench_prints_every_item_once(bench):
    """The top-level keys, the machine, the repeat count and the notes."""
    expected = {"machine", "repeat", "fmu_step", "notes", "fmpy_floor_us", "peer",
                "ue1_fmu_run_s", "ue1_plots_s", "startup", "noise_study", "channel_step",
                "targets"}
    if BENCH_BINARY.exists():
        expected.add("modes")
    assert set(bench) == expected
    assert bench["machine"] == {"cpus": os.cpu_count(), "python": sys.version.split()[0]}
    assert bench["repeat"] == 1 and type(bench["repeat"]) is int
    notes = [] if HAS_PEER else [n for n in bench["notes"] if "pythonfmu not installed" in n]
    if HAS_PEER and not PEER_FROM_C:
        notes += [n for n in bench["notes"] if "peer is not timed from C" in n]
    if not BENCH_BINARY.exists():
        notes += [n for n in bench["notes"] if "not built: no C timings" in n]
    if not CHANNEL_BENCH.exists():
        notes += [n for n in bench["notes"] if "not built: no RISChannel timing" in n]
    if not PLAIN_STEP.exists():
        notes += [n for n in bench["notes"] if "plain C loop) not built" in n]
    assert sorted(bench["notes"]) == sorted(notes)


@pytest.mark.skipif(not CHANNEL_BENCH.exists(), reason="channel_bench not built")
def test_bench_times_the_channel_step_from_c(bench):
    """RISChannel at 30 x 30, both reflection models, and the table line of each."""
    rows = bench["channel_step"]
    assert [r["reflection"] for r in rows] == ["ideal", "varactor"]
    text = table(bench)
    for r in rows:
        assert (r["M"], r["N"]) == (30, 30) and is_time(r["c_us"], 0.01, 1e5)
        assert f"{r['reflection']} reflection, from C" in text and f"{r['c_us']:.1f} us" in text


def test_bench_step_rows_are_consistent(bench):
    """One row per size of SIZES with integer M, N; timings in microseconds; ns per cell is the
    step time over the cells; the FMU's heap per instance is 6 doubles per cell, the 4096-bin
    LUT and the instance (~5 KiB, 4 KiB of it the Kalman modes' filter state); RSS >= 0."""
    rows = bench["fmu_step"]
    assert [(r["M"], r["N"]) for r in rows] == list(SIZES)
    for r in rows:
        assert set(r) == STEP_KEYS, r
        assert type(r["M"]) is int and type(r["N"]) is int
        cells = r["M"] * r["N"]
        assert is_time(r["fmpy_us"], 0.05, 1e5)
        assert r["fmpy_ns_per_cell"] == pytest.approx(r["fmpy_us"] * 1e3 / cells, rel=REL)
        assert isinstance(r["fmpy_rss_kib_per_instance"], float)
        if PLAIN_STEP.exists():
            assert is_time(r["plain_c_us"], 0.01, 1e5)
        else:
            assert r["plain_c_us"] is None
        assert r["c_fallback_cells"] is None or type(r["c_fallback_cells"]) is int
        assert r["fmpy_rss_kib_per_instance"] >= 0
        if BENCH_BINARY.exists():
            assert is_time(r["c_us"], 0.01, 1e5)
            assert r["c_ns_per_cell"] == pytest.approx(r["c_us"] * 1e3 / cells, rel=REL)
            assert 48 * cells + 32768 <= r["fmu_heap_kib_per_instance"] * 1024 \
                <= 48 * cells + 32768 + 12288
        else:
            assert r["c_us"] is None and r["fmu_heap_kib_per_instance"] is None
    assert is_time(bench["fmpy_floor_us"], 0.05, 1e4)


@pytest.mark.skipif(not BENCH_BINARY.exists(), reason="fmu_bench not built: no per-mode costs")
def test_bench_mode_ratios_are_against_ops_without_a_fix(bench):
    """Every mode in MODE_NUMBERS' order, with and without a fix, and each ratio the mode's
    time over OPS's step without a fix (so OPS's own is exactly 1)."""
    modes = bench["modes"]
    assert [r["mode"] for r in modes] == list(MODE_NUMBERS)
    ops = next(r for r in modes if r["mode"] == "ops")
    assert ops["plain_vs_ops"] == 1.0
    for r in modes:
        assert set(r) == {"mode", "plain_us", "fix_us", "plain_vs_ops", "fix_vs_ops"}
        assert is_time(r["plain_us"], 0.01, 1e4) and is_time(r["fix_us"], 0.01, 1e4)
        assert r["plain_vs_ops"] == pytest.approx(r["plain_us"] / ops["plain_us"], rel=REL)
        assert r["fix_vs_ops"] == pytest.approx(r["fix_us"] / ops["plain_us"], rel=REL)


def test_bench_peer_ratios_are_the_quotients_they_name(bench):
    """A peer row per size (square, M = N): from C (the peer through fmi2_bench, ours the
    fmu_step row's C time) and through fmpy (ours the fmu_step row's fmpy time), each ratio the
    peer's time over ours (the Python peer is far slower: > 1); 30 x 30 also against ours in
    FMI 2, both ways. Without pythonfmu: no rows (and the note)."""
    c_ours = {r["M"]: r["c_us"] for r in bench["fmu_step"]}
    fmpy_ours = {r["M"]: r["fmpy_us"] for r in bench["fmu_step"]}
    peer = bench["peer"]
    if not HAS_PEER:
        assert peer == []
        return
    assert [p["M"] for p in peer] == [M for M, _ in SIZES]
    keys = {"M", "N", "pythonfmu_c_us", "ours_c_us", "ratio_c", "pythonfmu_fmpy_us",
            "ours_fmpy_us", "ratio_fmpy"}
    fmi2 = {"ours_fmi2_c_us", "ratio_fmi2_c", "ours_fmi2_fmpy_us", "ratio_fmi2_fmpy"}
    for p in peer:
        assert set(p) == keys | (fmi2 if p["M"] == 30 else set())
        assert p["N"] == p["M"] and p["ours_fmpy_us"] == fmpy_ours[p["M"]]
        assert p["ours_c_us"] == c_ours[p["M"]]
        assert is_time(p["pythonfmu_fmpy_us"], 1.0, 1e7)
        assert p["ratio_fmpy"] == pytest.approx(p["pythonfmu_fmpy_us"] / p["ours_fmpy_us"],
                                                rel=REL)
        assert p["ratio_fmpy"] > 1
        if PEER_FROM_C and BENCH_BINARY.exists():
            assert is_time(p["pythonfmu_c_us"], 1.0, 1e7)
            assert p["ratio_c"] == pytest.approx(p["pythonfmu_c_us"] / p["ours_c_us"], rel=REL)
            assert p["ratio_c"] > 1
        else:
            assert p["ratio_c"] is None
        if p["M"] == 30:
            assert is_time(p["ours_fmi2_fmpy_us"], 0.05, 1e5)
            assert p["ratio_fmi2_fmpy"] == pytest.approx(
                p["pythonfmu_fmpy_us"] / p["ours_fmi2_fmpy_us"], rel=REL)
            if PEER_FROM_C:
                assert is_time(p["ours_fmi2_c_us"], 0.01, 1e5)
                assert p["ratio_fmi2_c"] == pytest.approx(
                    p["pythonfmu_c_us"] / p["ours_fmi2_c_us"], rel=REL)


def test_bench_run_times_are_seconds(bench):
    """The UE1 run in the master and its two figures, the whole commands in fresh interpreters
    (the run also draws the plots; --help imports only the command line; the imports the
    figures need), and the quick noise study (10
    realisations, its peak RSS) with the reference engine's estimate: one point, one
    realisation, scaled by the 13 points and 10 realisations."""
    assert is_time(bench["ue1_fmu_run_s"], 1e-3, 600)
    assert is_time(bench["ue1_plots_s"], 1e-3, 600)
    st = bench["startup"]
    assert set(st) == {"run_ue1_s", "imports_s", "figure_imports_s", "help_s", "pass_s"}
    for value in st.values():
        assert is_time(value, 1e-3, 600)
    assert st["run_ue1_s"] > st["imports_s"] and st["help_s"] > st["pass_s"]
    assert st["figure_imports_s"] > st["pass_s"]
    noise = bench["noise_study"]
    assert set(noise) == {"realizations", "wall_s", "peak_rss_mib", "reference_point_s",
                          "reference_realizations", "reference_scale", "reference_estimate_s"}
    assert noise["realizations"] == 10 and type(noise["realizations"]) is int
    assert is_time(noise["wall_s"], 1e-3, 600) and is_time(noise["peak_rss_mib"], 1.0, 1e6)
    assert noise["reference_realizations"] == 1 and noise["reference_scale"] == 130
    assert is_time(noise["reference_point_s"], 1e-3, 600)
    assert noise["reference_estimate_s"] == pytest.approx(noise["reference_point_s"] * 130,
                                                          rel=REL)


TARGET_ROWS = ["1", "2", "2", "3", "3", "4", "4", "4", "4", "5"]


def test_bench_targets_rows_and_verdicts(bench):
    """The issue's rows in order (report; run ue1 and --help; the step against the plain loop
    at 30 x 30 and 100 x 100; ours against the peer from C at each size, 30 x 30 in FMI 3 and
    FMI 2; the noise study), each with its measured value and baseline, the ratio they name
    and a verdict that follows from the target; rows that cannot be measured here (the report
    without --report, the plain loop or the peer where missing, the noise study's target with
    --quick) say why and give no verdict."""
    rows = bench["targets"]
    assert [r["row"] for r in rows] == TARGET_ROWS
    keys = {"row", "what", "value", "unit", "baseline", "baseline_what", "ratio", "ratio_unit",
            "target", "met", "note"}
    for r in rows:
        assert set(r) == keys
        assert r["unit"] in ("s", "us") and r["ratio_unit"] in ("x", "s")
        measured = r["value"] is not None and r["baseline"] is not None
        assert (r["ratio"] is not None) == measured
        assert r["met"] is None if (r["note"] or not measured) else type(r["met"]) is bool
    report, run, help_, plain30, plain100, *peer, noise = rows
    assert report["value"] is None and "--report" in report["note"]
    st = bench["startup"]
    assert (run["value"], run["baseline"]) == (st["run_ue1_s"], st["imports_s"])
    assert run["ratio"] == pytest.approx(st["run_ue1_s"] / st["imports_s"], rel=REL)
    assert run["met"] == (run["ratio"] <= 1.5)
    assert help_["ratio"] == pytest.approx(st["help_s"] - st["pass_s"], rel=REL)
    assert help_["met"] == (help_["ratio"] <= 0.15) and help_["ratio_unit"] == "s"
    steps = {(r["M"], r["N"]): r for r in bench["fmu_step"]}
    for r, size in ((plain30, (30, 30)), (plain100, (100, 100))):
        assert r["value"] == steps[size]["c_us"] and r["baseline"] == steps[size]["plain_c_us"]
        if r["met"] is not None:
            assert r["met"] == (r["ratio"] <= 0.5)
    peers = {p["M"]: p for p in bench["peer"]}
    for r, (M, key) in zip(peer, ((10, "ours_c_us"), (30, "ours_c_us"),
                                  (30, "ours_fmi2_c_us"), (100, "ours_c_us"))):
        assert f"{M} x {M}" in r["what"]
        if not (PEER_FROM_C and BENCH_BINARY.exists()):
            assert r["met"] is None and r["note"]
            continue
        assert r["value"] == peers[M][key] and r["baseline"] == peers[M]["pythonfmu_c_us"]
        assert r["ratio"] == pytest.approx(r["baseline"] / r["value"], rel=REL)
        assert r["met"] == (r["ratio"] >= 100)
    assert noise["value"] == bench["noise_study"]["wall_s"]
    assert noise["baseline"] == bench["noise_study"]["reference_estimate_s"]
    assert noise["met"] is None and "--quick" in noise["note"]


def test_bench_table_shows_every_row(bench):
    """The text table of the same results: the notes first, then every target row, every size,
    every mode and the peer."""
    text = table(bench)
    lines = text.splitlines()
    assert lines[:len(bench["notes"])] == [f"note: {n}" for n in bench["notes"]]
    for r in bench["targets"]:
        assert r["what"] in text and r["target"] in text
    for M, N in SIZES:
        assert f"{M:>4} x {N:<3}" in text
    for mode in bench.get("modes", []):
        assert f"{mode['mode']:>9}: without a fix {mode['plain_us']:6.2f} us" in text
    assert f"{bench['fmpy_floor_us']:.2f} us" in text
    if HAS_PEER:
        assert text.count(" peer, from C: ") == len(SIZES)


def test_bench_says_why_the_peer_is_missing(monkeypatch):
    """Without pythonfmu, or with a Python whose libpython a C process cannot load, the peer
    rows say exactly why (without building anything)."""
    monkeypatch.setitem(sys.modules, "pythonfmu", None)       # import pythonfmu fails
    rows, notes = bench_module._peer_rows([], {}, True, 1, 0.01)
    assert rows == [] and len(notes) == 1 and notes[0].startswith("pythonfmu not installed")
    monkeypatch.setattr(bench_module.sysconfig, "get_config_var",
                        lambda name: 0 if name == "Py_ENABLE_SHARED" else None)
    with pytest.raises(RuntimeError, match="--enable-shared"):
        bench_module._embedded_python()


@pytest.mark.skipif(not (FMI2_BENCH.exists() and BENCH_BINARY.exists()),
                    reason="fmi2_bench or fmu_bench not built")
def test_fmi2_bench_drives_the_same_steps_as_fmu_bench():
    """fmi2_bench on our FMI 2 FMU and fmu_bench on the FMI 3 one, the same steps at 30 x 30:
    the same last outputs (fmu_bench's checksum, r_hat[1] + V[1,1]); a bad reference list is
    refused (status 2)."""
    work = tempfile.mkdtemp(prefix="ris-test-fmi2-bench-")
    try:
        d2, d3 = os.path.join(work, "fmi2"), os.path.join(work, "fmi3")
        extract(str(fmu_path(2)), d2)
        extract(str(fmu_path(3)), d3)
        model = read_model_description(str(fmu_path(2)))
        two = bench_module._fmi2_c_step(d2, model, 30, 30, 250, 2, 0)
        three = json.loads(subprocess.run([str(BENCH_BINARY), d3, "30", "30", "250", "2"],
                                          capture_output=True, text=True, check=True).stdout)
        assert two["steps"] == 250 and two["outputs"] == 903
        assert two["checksum"] == three["checksum"]
        bad = subprocess.run([str(FMI2_BENCH), d2, "RISController", model.guid, "22-24",
                              "25-27", "10", "1"], capture_output=True, text=True)
        assert bad.returncode == 2 and "four value references" in bad.stderr
    finally:
        shutil.rmtree(work, ignore_errors=True)


def test_bench_report_row_with_report(bench):
    """With --report (minutes, so not run here: its two timings are filled in), row 1 is the
    full report against the --quick one, met by the full report's own time."""
    results = dict(bench, report={"full_s": 250.0, "quick_s": 40.0})
    row = bench_module._targets(results, quick=True)[0]
    assert (row["value"], row["baseline"], row["note"]) == (250.0, 40.0, None)
    assert row["ratio"] == pytest.approx(6.25, rel=REL) and row["met"] is True
    results["report"] = {"full_s": 301.0, "quick_s": 40.0}
    results["targets"] = bench_module._targets(results, quick=True)
    assert results["targets"][0]["met"] is False
    assert "ris-cosim report from scratch: 301 s; --quick: 40 s" in table(results)
