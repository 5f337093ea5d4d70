"""RIS phase quantisation (run parameter ``bits``, study ``bits``): the ideal beam's loss
against continuous phase follows the uniform-quantisation figure under ideal reflection, the
tables' large-array estimate under varactor reflection, and falls with the bits."""

import json

import numpy as np
import pytest

from ris_predictive_control.controller.lut import PhaseLUT, quantisation_loss_db, uniform_phase
from ris_predictive_control.cosim.bits_report import AGREEMENT_DB, table_loss_db
from ris_predictive_control.cosim.cli import main
from ris_predictive_control.cosim.run import QUANTISED_IDEAL, simulate
from ris_predictive_control.cosim.scenarios import RunConfig, load_scenario
from ris_predictive_control.cosim.sweep.execute import run_sweep
from ris_predictive_control.cosim.sweep.study import load_study

BITS = (1, 2, 3, 4, "continuous")
# 900 cells over 0.4 s of UE1: close to the large-array limit of the tables' estimate
LARGE_ARRAY_DB = 0.01


@pytest.fixture(scope="module")
def quantisation_losses():
    """reflection -> bits -> the ideal beam's loss (dB, whole window) on UE1 (as-printed, the
    full RIS, noise-free, one realisation)."""
    out = {}
    for reflection in ("ideal", "varactor"):
        for bits in BITS:
            sc = load_scenario("ue1", profile="as-printed", reflection=reflection, bits=bits,
                               duration=0.4)
            result = simulate(sc, ["naive"], engine="batch")
            out.setdefault(reflection, {})[bits] = result.losses_db[QUANTISED_IDEAL]["whole"]
    return out


@pytest.mark.parametrize("bits", [1, 2])
def test_ideal_reflection_loses_the_uniform_quantisation_figure(quantisation_losses, bits):
    ours = quantisation_losses["ideal"][bits]
    assert abs(ours - quantisation_loss_db(bits)) <= AGREEMENT_DB, ours


@pytest.mark.parametrize("bits", [1, 2, 3, 4])
def test_varactor_reflection_loses_what_its_tables_predict(quantisation_losses, bits):
    ours = quantisation_losses["varactor"][bits]
    assert ours == pytest.approx(table_loss_db("varactor", bits), abs=LARGE_ARRAY_DB)
    assert ours < quantisation_loss_db(bits)        # the span-limited reference (the notes)


@pytest.mark.parametrize("reflection", ["ideal", "varactor"])
def test_the_loss_falls_with_the_bits_to_none_for_continuous_phase(quantisation_losses,
                                                                   reflection):
    losses = [quantisation_losses[reflection][b] for b in BITS]
    assert all(a > b for a, b in zip(losses, losses[1:])), losses
    assert losses[-1] == pytest.approx(0.0, abs=1e-12)


def test_literature_figures():
    assert [round(quantisation_loss_db(b), 2) for b in (1, 2, 3)] == [3.92, 0.91, 0.22]
    assert round(quantisation_loss_db(4), 3) == 0.056
    assert table_loss_db("ideal", 1) == pytest.approx(quantisation_loss_db(1), abs=1e-6)


def test_uniform_phase_takes_the_nearest_of_the_levels():
    phi = np.linspace(-np.pi, np.pi, 1001, endpoint=False)
    for bits in (1, 2, 3, 4):
        q = uniform_phase(phi, bits)
        step = 2 * np.pi / 2 ** bits
        assert len(np.unique(np.round(q, 12))) == 2 ** bits
        assert np.all(np.abs(np.angle(np.exp(1j * (q - phi)))) <= step / 2 + 1e-12)


def test_the_quick_study_runs_and_its_engines_agree(tmp_path):
    study = load_study("bits", quick=True)
    assert study.reported_modes == ["naive", "ops", "opa", QUANTISED_IDEAL]
    ref = run_sweep(study, tmp_path / "ref", workers=1).records
    fast = run_sweep(study, tmp_path / "batch", engine="batch", workers=1).records
    assert len(ref) == study.size == len(fast)
    for a, b in zip(ref, fast):
        assert a["params"] == b["params"]
        for mode in study.reported_modes:
            for window, value in a["losses_db"][mode].items():
                assert b["losses_db"][mode][window] == pytest.approx(value, abs=1e-9)
        if a["params"]["bits"] == "continuous":
            assert a["losses_db"][QUANTISED_IDEAL]["whole"] == pytest.approx(0.0, abs=1e-12)


def test_the_full_study_loads():
    study = load_study("bits")
    assert study.axes["bits"] == list(BITS) and study.parameters["profile"] == "as-printed"
    assert set(study.axes["reflection"]) == {"ideal", "varactor"}


def test_bits_are_checked_and_not_mixed_with_a_table():
    with pytest.raises(ValueError, match="bits must be an integer in 1..4"):
        RunConfig(bits=5)
    sc = load_scenario("ue1", profile="as-printed", bits=2, duration=0.1)
    with pytest.raises(ValueError, match="either a LUT or the run parameter bits"):
        simulate(sc, ["naive"], lut=PhaseLUT.quantised(2))
    ideal = load_scenario("ue1", profile="as-printed", reflection="ideal", bits=2, duration=0.1)
    with pytest.raises(ValueError, match="does not quantise ideal reflection"):
        simulate(ideal, ["naive"], engine="blocks")


def test_a_varactor_bits_run_is_the_same_in_every_engine():
    """The B-bit table reaches the FMU as its lut_file and the block loop as its LUT."""
    sc = load_scenario("ue1", profile="as-printed", bits=1, sigma_n=0.1, duration=0.2, M=8, N=8)
    ref = simulate(sc, ["naive", "ops"])
    for engine, options in (("blocks", {}), ("fmu", {"fmi_version": 3})):
        other = simulate(sc, ["naive", "ops"], engine=engine, **options)
        for mode in ("naive", "ops", QUANTISED_IDEAL):
            assert other.losses_db[mode]["whole"] == pytest.approx(
                ref.losses_db[mode]["whole"], abs=1e-9), (engine, mode)


def test_run_bits_writes_the_quantised_ideal_beam(tmp_path):
    out = tmp_path / "run"
    assert main(["run", "ue1", "--engine", "batch", "--reflection", "ideal", "--bits", "2",
                 "--duration", "0.3", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["parameters"]["bits"] == 2
    assert abs(summary["losses_db"][QUANTISED_IDEAL]["whole"] - quantisation_loss_db(2)) \
        <= AGREEMENT_DB
    assert f"{QUANTISED_IDEAL}_power_dBm" in (out / "timeseries.csv").read_text().split("\n")[0]
