"""The fmpy master (engine ``fmu``): controller FMUs (FMI 2 and 3) in the loop equal the
reference engine, for every mode; modes an FMU lacks run in the Python controller in the same
loop."""

import json
import os

import numpy as np
import pytest

from ris_predictive_control.controller import kalman
from ris_predictive_control.controller.fmu import fmu_path
from ris_predictive_control.cosim.engines import fmu as fmu_engine
from ris_predictive_control.cosim.cli import main
from ris_predictive_control.cosim.run import simulate
from ris_predictive_control.cosim.scenarios import available_scenarios, load_scenario

MODES = ["ideal", "naive", "ops", "opa"]


def _fmu_or_skip(version):
    try:
        return fmu_path(version)
    except FileNotFoundError as exc:
        pytest.skip(str(exc))


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("sigma_n", [0.0, 0.3])
@pytest.mark.parametrize("name", available_scenarios())
def test_fmu_engine_equals_reference(name, sigma_n, fmi):
    _fmu_or_skip(fmi)
    sc = load_scenario(name, duration=0.45, sigma_n=sigma_n, seed=4, realizations=1,
                       reflection="varactor" if name in ("ue1", "ue3") else "ideal")
    ref = simulate(sc, MODES)
    fmu = simulate(sc, MODES, "fmu", fmi_version=fmi)
    for m in MODES[1:]:
        # the powers: the engines sum the cells in other orders (per step / in chunks), so they
        # agree to rounding; the settings themselves are bit-identical (docs/fmu.md)
        for window in ("whole", "settled"):
            assert fmu.losses_db[m][window] == pytest.approx(ref.losses_db[m][window], abs=1e-9)
        np.testing.assert_array_equal(fmu.r_hat[m], ref.r_hat[m])
    np.testing.assert_array_equal(fmu.fix_y, ref.fix_y)
    np.testing.assert_array_equal(fmu.fix_t, ref.fix_t)


def test_fmu_engine_with_jitter_dropouts_and_realizations():
    _fmu_or_skip(2)
    sc = load_scenario("ue1", profile="paper-fit", duration=0.6, sigma_n=0.1, jitter=0.02,
                       dropout=0.3, realizations=2, seed=9)
    ref, fmu = simulate(sc, MODES), simulate(sc, MODES, "fmu", fmi_version=2)
    for m in MODES:
        np.testing.assert_allclose(fmu.power_dbm[m], ref.power_dbm[m], rtol=0, atol=1e-9)


@pytest.mark.parametrize("fmi", [2, 3])
def test_kalman_modes_run_in_the_fmu_and_every_engine_agrees(fmi):
    """The Kalman modes in the FMU (sigma_n and the Kalman options set as its parameters)
    equal the reference and batch engines to 1e-9 dB, with irregular fixes, two realizations
    and a non-default option in force."""
    _fmu_or_skip(fmi)
    modes = ["ideal", "ops", "kf-cv", "kf-ca", "imm", "adaptive"]
    sc = load_scenario("ue1", profile="paper-fit", duration=0.8, sigma_n=0.5, jitter=0.02,
                       dropout=0.2, realizations=2, seed=5)
    with kalman.options(q_scale=3.0, forget=0.7):
        fmu = simulate(sc, modes, "fmu", fmi_version=fmi)
        ref, batch = simulate(sc, modes), simulate(sc, modes, "batch")
    assert set(fmu.extra["engines"].values()) == {"fmu"}
    for m in modes[1:]:
        for window in ("whole", "settled"):
            for other in (ref, batch):
                assert fmu.losses_db[m][window] == pytest.approx(other.losses_db[m][window],
                                                                 abs=1e-9)
        np.testing.assert_allclose(fmu.r_hat[m], ref.r_hat[m], rtol=0, atol=1e-9)
    default = simulate(sc, ["ideal", "imm"], "fmu", fmi_version=fmi)
    assert default.losses_db["imm"]["whole"] != fmu.losses_db["imm"]["whole"]  # options reached it


def test_modes_an_fmu_lacks_run_in_the_python_controller(monkeypatch):
    """An FMU without the Kalman modes (an older build): they run in the Python controller."""
    _fmu_or_skip(2)
    monkeypatch.setattr(fmu_engine, "fmu_modes", lambda model: ("naive", "ops", "opa"))
    sc = load_scenario("ue1", profile="paper-fit", duration=0.4, sigma_n=0.2, seed=2)
    fmu = simulate(sc, ["naive", "kf-cv"], "fmu")
    assert fmu.extra["engines"] == {"naive": "fmu", "kf-cv": "python"}
    ref = simulate(sc, ["naive", "kf-cv"])
    for m in ("naive", "kf-cv"):
        assert fmu.losses_db[m]["whole"] == pytest.approx(ref.losses_db[m]["whole"], abs=1e-9)


def test_adaptive_with_other_ladders_is_refused_by_the_fmu_engine():
    _fmu_or_skip(2)
    sc = load_scenario("ue1", duration=0.2)
    with kalman.options(cv_ladder=(1.0, 2.0)), pytest.raises(ValueError, match="ladders"):
        simulate(sc, ["adaptive"], "fmu")


def test_cli_fmu_engine_reports_the_paper_number(tmp_path, capsys):
    _fmu_or_skip(2)
    out = tmp_path / "run"
    assert main(["run", "ue1", "--profile", "paper-fit", "--reflection", "ideal", "--power",
                 "paper", "--sigma-n", "0", "--duration", "1.5", "--td", "0.02",
                 "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["engine"] == "fmu" and summary["fmi"] == 2
    assert summary["losses_db"]["naive"]["whole"] == pytest.approx(4.31, abs=0.09)
    assert "FMI 2" in capsys.readouterr().out


def test_missing_fmu_is_a_clear_cli_error(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("RIS_FMU_DIR", str(tmp_path))
    assert main(["run", "ue1", "--duration", "0.1", "--out", str(tmp_path / "o")]) == 2
    assert "not found" in capsys.readouterr().err


@pytest.mark.parametrize("fmi", [2, 3])
def test_an_fmu_refusal_is_one_error_with_the_fmus_message(fmi, tmp_path, capsys):
    """A value the FMU refuses (here past the Python checks on purpose) becomes a ValueError
    carrying the FMU's own message, which is not printed to stdout as well; the engine's
    logger does not disturb FMUs that use fmpy's default callbacks afterwards."""
    _fmu_or_skip(fmi)
    scenario = load_scenario("ue1", duration=0.05)
    scenario.config.r_tx = (2e6, 0.0, 0.0)
    with pytest.raises(ValueError, match=r"refused the run: r_tx must have coordinates within "
                                         r"\+/- 1e\+06 m, got \(2e\+06, 0, 0\)"):
        simulate(scenario, ["ops"], "fmu", fmi_version=fmi)
    assert capsys.readouterr().out == ""
    unzipdir = fmu_engine.extract(str(fmu_path(fmi)), str(tmp_path))
    instance = fmu_engine.ControllerFMU(unzipdir, fmu_engine.read_model_description(
        str(fmu_path(fmi))), {"mode": "ops"})                  # fmpy's default logger
    assert instance.step([1.0, 2.0, 3.0], 0.0, 0.0, 1e-3)[0].tolist() == [1.0, 2.0, 3.0]
    instance.close()


def test_fmu_command_lists_paths_versions_and_interface(capsys):
    _fmu_or_skip(2)
    _fmu_or_skip(3)
    assert main(["fmu"]) == 0
    out = capsys.readouterr().out
    assert "RISController_fmi2.fmu" in out and "RISController_fmi3.fmu" in out
    assert "fmiVersion 2.0" in out and "fmiVersion 3.0" in out
    for name in ("y_time", "r_hat", "T_A", "t_d_hat", "T_M", "mode", "lut_file"):
        assert name in out
    assert "V[1..30,1..30]" in out                  # FMI 2 scalars folded into one row
    assert "V[M,N]" in out                          # FMI 3: dimensions named, not 4 x 5
    lines = out.splitlines()
    for name in ("r_tx[1..3]", "r_tx[3]", "ca_ladder[1..5]", "ca_ladder[5]"):
        row = next(line for line in lines if line.split()[:1] == [name])
        assert ("100 -100 0" if name.startswith("r_tx") else "2 6 20 60 200") in row, row
    for name in ("sigma_n", "q_scale", "r_hat_std", "adaptive"):
        assert name in out
    for model, names in (("UETrajectory", ("trajectory_file", "lead")),
                         ("Localizer", ("fix_file", "lag", "dropout")),
                         ("RISChannel", ("P_r", "P_ideal", "loss", "t_d"))):
        for version in (2, 3):          # the plant FMUs follow, each found or said missing
            assert f"plant {model}, FMI {version}: " in out
        if f"{model}_fmi2.fmu" in out:
            assert all(name in out for name in names)


@pytest.mark.parametrize("fmi", [2, 3])
def test_master_step_sets_a_fix_only_when_it_changed(fmi, tmp_path):
    """ControllerFMU.step skips the set call for a held fix (FMU inputs keep their values) but
    delivers every change, also a bad one (y changed, y_time not), and raises on an error
    status. The FMU screens its inputs at every evaluation, so a held bad fix stays rejected."""
    from fmpy import extract, read_model_description
    from fmpy.fmi1 import FMICallException

    from ris_predictive_control.cosim.engines.fmu import ControllerFMU
    path = _fmu_or_skip(fmi)
    extract(str(path), str(tmp_path))
    inst = ControllerFMU(str(tmp_path), read_model_description(str(path)), {"mode": "naive"})
    sets = []
    set_call = inst._set
    inst._set = lambda: sets.append(1) or set_call()
    valid_vr = [inst._vars["valid"].valueReference]

    def valid():
        return bool((inst.fmu.getBoolean(valid_vr, 1) if fmi == 3 else inst.fmu.getBoolean(valid_vr))[0])

    T, y = 1e-3, np.array([10.0, 50.0, -30.0])
    for k in range(5):                              # one fix, held: set once
        r_hat, V = inst.step(y, 0.0, k * T, T)
        np.testing.assert_array_equal(r_hat, y)
    assert len(sets) == 1 and valid()
    inst.step(y + 1.0, 0.0, 5 * T, T)               # y changed, y_time not: delivered, rejected
    assert len(sets) == 2 and not valid()
    inst.step(y + 1.0, 6 * T, 6 * T, T)             # a proper new fix
    assert len(sets) == 3 and valid()
    for k in range(7, 10):                          # a bad fix, held: rejected at every step
        inst.step((np.nan, 0.0, 0.0), 7 * T, k * T, T)
        assert not valid()
    assert len(sets) == 4
    with pytest.raises(FMICallException, match="DoStep"):
        inst.step(y, 7 * T, 3 * T, T)               # wrong communication point
    inst.close()


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("overrides", [
    {"reflection": "varactor", "power": "coherent"},
    {"reflection": "varactor", "power": "paper", "sigma_n": 0.2, "realizations": 2},
    {"reflection": "ideal", "power": "paper", "K": 3, "slot": 0.005},
    {"reflection": "varactor", "power": "coherent", "K": 2, "t_d": 0.05, "jitter": 0.02},
])
def test_the_plant_in_c_equals_the_plant_blocks(fmi, overrides):
    """The fmu engine's plant in C (fmu_loop, the default) and its block loop (plant='blocks')
    drive the same FMU with the same fixes: the same r_hat bit for bit, the same powers to
    rounding (both of every step, not only the losses), with a delay longer than a fix period
    too, and TDMA."""
    _fmu_or_skip(fmi)
    sc = load_scenario("ue1", duration=0.4, seed=3, **overrides)
    kernel = simulate(sc, MODES, "fmu", fmi_version=fmi)
    blocks = simulate(sc, MODES, "fmu", fmi_version=fmi, plant="blocks")
    assert kernel.extra["plant"] == "kernel" and blocks.extra["plant"] == "blocks"
    for m in MODES:
        np.testing.assert_allclose(kernel.power_dbm[m], blocks.power_dbm[m], rtol=0, atol=1e-9)
        np.testing.assert_array_equal(kernel.r_hat[m], blocks.r_hat[m])


def test_the_fmu_engine_runs_more_steps_than_a_block_of_the_plant(monkeypatch):
    """Blocks of the plant's evaluation: the delay line's rows carried from one block to the
    next (blocks of 7 steps here, t_d = 20 steps)."""
    _fmu_or_skip(3)
    from ris_predictive_control.cosim.engines import fmu_loop
    monkeypatch.setattr(fmu_loop, "CHUNK_STEPS", 7)
    sc = load_scenario("ue1", duration=0.3, sigma_n=0.1, seed=1)
    got, ref = simulate(sc, MODES, "fmu", fmi_version=3), simulate(sc, MODES)
    for m in MODES:
        np.testing.assert_allclose(got.power_dbm[m], ref.power_dbm[m], rtol=0, atol=1e-9)


def test_positions_beyond_the_kernels_range_fall_back_to_the_plant_blocks(monkeypatch):
    """Where the kernel's phases would leave their exact range, the fmu engine computes the
    realization in the block loop, and says so."""
    _fmu_or_skip(2)
    from ris_predictive_control.cosim.engines import batch
    monkeypatch.setattr(batch, "SINCOS_LIMIT", 1.0)
    sc = load_scenario("ue1", duration=0.2)
    got, ref = simulate(sc, MODES, "fmu"), simulate(sc, MODES)
    assert got.extra["plant"] == "blocks"
    for m in MODES:
        np.testing.assert_allclose(got.power_dbm[m], ref.power_dbm[m], rtol=0, atol=1e-9)


def test_voltages_outside_the_lut_take_the_cell_model():
    """The plant in C looks Gamma up by exact voltage; an FMU's voltage that is not one of the
    table's (another FMU's) makes those steps' sums come from the cell model: the same sums."""
    from ris_predictive_control.controller.lut import PhaseLUT
    from ris_predictive_control.cosim.engines.batch import KernelPlant
    from ris_predictive_control.physics.cell import reflection_coefficient
    sc = load_scenario("ue1", duration=0.01)
    plant = KernelPlant(sc.config, PhaseLUT.default())
    p = sc.true_positions()[1]
    *_, a_re, a_im = plant.channel_terms(p, phasor=True)
    rng = np.random.default_rng(0)
    table = rng.choice(plant.v_keys, size=(4, plant.geometry.size))
    index = rng.integers(0, 4, size=len(p))
    a = a_re + 1j * a_im
    for rows in (table, table + 1e-3):      # the LUT's voltages, then others
        expected = np.sum(a * reflection_coefficient(rows[index]), axis=1)
        np.testing.assert_allclose(plant.voltage_sums(a_re, a_im, rows, index), expected,
                                   rtol=1e-12)


@pytest.mark.parametrize("name, lacks", [("UETrajectory", "mode, t_d_hat, y, y_time, r_hat, V"),
                                         ("Localizer", "t_d_hat, r_hat, V")])
def test_an_fmu_that_is_not_a_controller_is_refused_clearly(name, lacks):
    """simulate(..., fmu=...) with another FMU (the plant's UETrajectory; its Localizer, which
    has a ``mode`` and y): a ValueError that names what it lacks, before anything runs."""
    from ris_predictive_control.plant.fmu import plant_fmu_path
    try:
        other = plant_fmu_path(name, 2)
    except FileNotFoundError as exc:
        pytest.skip(str(exc))
    with pytest.raises(ValueError, match=f"has no variable {lacks}: it is not a controller"):
        simulate(load_scenario("ue1", duration=0.05), MODES, "fmu", fmu=other)


@pytest.mark.parametrize("fmi", [2, 3])
def test_realizations_on_threads_equal_one_after_the_other(fmi, tmp_path, monkeypatch):
    """workers = 2 (the default) runs realizations side by side, each with its own instances:
    the same powers and predictions bit for bit as workers = 1, and the process's working
    directory (which fmpy changes while it loads an FMU) is where it was; a refusal in a thread
    is the same one-line error."""
    _fmu_or_skip(fmi)
    monkeypatch.chdir(tmp_path)
    sc = load_scenario("ue1", duration=0.3, sigma_n=0.2, realizations=5, seed=8)
    one = simulate(sc, MODES + ["kf-cv"], "fmu", fmi_version=fmi, workers=1)
    two = simulate(sc, MODES + ["kf-cv"], "fmu", fmi_version=fmi)
    for m in MODES + ["kf-cv"]:
        np.testing.assert_array_equal(two.power_dbm[m], one.power_dbm[m])
        np.testing.assert_array_equal(two.r_hat[m], one.r_hat[m])
    assert os.getcwd() == str(tmp_path)
    sc.config.r_tx = (2e6, 0.0, 0.0)
    with pytest.raises(ValueError, match="refused the run: r_tx must have coordinates"):
        simulate(sc, ["ops"], "fmu", fmi_version=fmi)
    assert os.getcwd() == str(tmp_path)
