"""`ris-cosim bench --quick` end to end (a smoke run: its numbers are timings, not checked)."""

import json

import pytest

from ris_predictive_control.controller.observer import MODE_NUMBERS
from ris_predictive_control.cosim.bench import BENCH_BINARY, SIZES
from ris_predictive_control.cosim.cli import main


def test_bench_quick_reports_every_item(capsys):
    pytest.importorskip("pythonfmu")
    assert main(["bench", "--quick", "--json", "--repeat", "1"]) == 0
    results = json.loads(capsys.readouterr().out)
    rows = results["fmu_step"]
    assert [(r["M"], r["N"]) for r in rows] == list(SIZES)
    for r in rows:
        assert r["fmpy_us"] > 0 and r["fmpy_rss_kib_per_instance"] is not None
        if BENCH_BINARY.exists():
            assert r["c_us"] > 0
    if BENCH_BINARY.exists():
        assert [r["mode"] for r in results["modes"]] == list(MODE_NUMBERS)
        assert all(r["plain_us"] > 0 and r["fix_us"] > 0 for r in results["modes"])
    if BENCH_BINARY.exists():       # 6 doubles per cell, the 4096-bin LUT and the instance
        for r in rows:              # (~5 KiB, 4 KiB of it the Kalman modes' filter state)
            cells = r["M"] * r["N"]
            assert 48 * cells + 32768 <= r["fmu_heap_kib_per_instance"] * 1024 \
                <= 48 * cells + 32768 + 12288
    assert [p["M"] for p in results["peer"]] == [M for M, _ in SIZES]
    assert all(p["pythonfmu_us"] > 0 and p["ratio"] > 0 for p in results["peer"])
    assert results["fmpy_floor_us"] > 0
    assert results["ue1_fmu_run_s"] > 0 and results["noise_study"]["wall_s"] > 0
    assert not results["notes"]
