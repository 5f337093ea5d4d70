"""`ris-cosim bench --quick --json` end to end: its timings are not checked, but everything that
follows from them is - the rows and keys it prints, their types and units, and the derived
numbers (per-cell costs, the per-mode ratios, the peer ratios) against the timings they name."""

import contextlib
import io
import json
import math
import os
import sys
from importlib.util import find_spec

import pytest

from ris_predictive_control.controller.observer import MODE_NUMBERS
from ris_predictive_control.cosim.bench import BENCH_BINARY, CHANNEL_BENCH, SIZES, table
from ris_predictive_control.cosim.cli import main

REL = 1e-12
HAS_PEER = find_spec("pythonfmu") is not None
STEP_KEYS = {"M", "N", "fmpy_us", "fmpy_ns_per_cell", "c_us", "fmu_heap_kib_per_instance",
             "fmpy_rss_kib_per_instance"} | ({"c_ns_per_cell"} if BENCH_BINARY.exists() else set())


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
                "ue1_fmu_run_s", "ue1_cli_s", "noise_study", "channel_step"}
    if BENCH_BINARY.exists():
        expected.add("modes")
    assert set(bench) == expected
    assert bench["machine"] == {"cpus": os.cpu_count(), "python": sys.version.split()[0]}
    assert bench["repeat"] == 1 and type(bench["repeat"]) is int
    notes = [] if HAS_PEER else [n for n in bench["notes"] if "pythonfmu not installed" in n]
    if not BENCH_BINARY.exists():
        notes += [n for n in bench["notes"] if "not built: no C timings" in n]
    if not CHANNEL_BENCH.exists():
        notes += [n for n in bench["notes"] if "not built: no RISChannel timing" in n]
    assert bench["notes"] == notes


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
    """A peer row per size (square, M = N) with ours the fmu_step row's fmpy time, and the ratio
    the pythonfmu time over ours (the Python peer is far slower: > 1); 30 x 30 also against
    ours in FMI 2. Without pythonfmu: one row without a peer time, and the note."""
    ours = {r["M"]: r["fmpy_us"] for r in bench["fmu_step"]}
    peer = bench["peer"]
    if not HAS_PEER:
        assert len(peer) == 1 and peer[0]["pythonfmu_us"] is None and peer[0]["ratio"] is None
        return
    assert [p["M"] for p in peer] == [M for M, _ in SIZES]
    for p in peer:
        keys = {"M", "N", "pythonfmu_us", "ours_fmpy_us", "ratio"}
        assert set(p) == keys | ({"ours_fmi2_us", "ratio_fmi2"} if p["M"] == 30 else set())
        assert p["N"] == p["M"] and p["ours_fmpy_us"] == ours[p["M"]]
        assert is_time(p["pythonfmu_us"], 1.0, 1e7)
        assert p["ratio"] == pytest.approx(p["pythonfmu_us"] / p["ours_fmpy_us"], rel=REL)
        assert p["ratio"] > 1
        if p["M"] == 30:
            assert is_time(p["ours_fmi2_us"], 0.05, 1e5)
            assert p["ratio_fmi2"] == pytest.approx(p["pythonfmu_us"] / p["ours_fmi2_us"],
                                                    rel=REL)


def test_bench_run_times_are_seconds(bench):
    """The UE1 run in the master and as a whole command (which also starts Python and draws the
    plots, so it takes longer), and the quick noise study (10 realisations, its peak RSS)."""
    assert is_time(bench["ue1_fmu_run_s"], 1e-3, 600)
    assert is_time(bench["ue1_cli_s"], 1e-3, 600)
    assert bench["ue1_cli_s"] > bench["ue1_fmu_run_s"]
    noise = bench["noise_study"]
    assert set(noise) == {"realizations", "wall_s", "peak_rss_mib"}
    assert noise["realizations"] == 10 and type(noise["realizations"]) is int
    assert is_time(noise["wall_s"], 1e-3, 600) and is_time(noise["peak_rss_mib"], 1.0, 1e6)


def test_bench_table_shows_every_row(bench):
    """The text table of the same results names every size, every mode and the peer."""
    text = table(bench)
    for M, N in SIZES:
        assert f"{M:>4} x {N:<3}" in text
    for mode in bench.get("modes", []):
        assert f"{mode['mode']:>9}: without a fix {mode['plain_us']:6.2f} us" in text
    assert f"{bench['fmpy_floor_us']:.2f} us" in text
    if HAS_PEER:
        assert text.count(" peer ") == len(SIZES)
