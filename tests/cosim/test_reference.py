"""The reference closed loop reproduces the published UE1 numbers (docs/physics.md section 9),
and the vectorised and block-by-block engines agree."""

import numpy as np
import pytest

from ris_predictive_control.cosim.run import simulate
from ris_predictive_control.cosim.scenarios import available_scenarios, load_scenario


@pytest.mark.parametrize("t_d, published", [(0.0, 2.18), (0.02, 4.31), (0.05, 7.05)])
def test_paper_fit_naive_loss(t_d, published):
    result = simulate(load_scenario("ue1", profile="paper-fit", sigma_n=0.0, t_d=t_d))
    assert result.losses_db["naive"]["whole"] == pytest.approx(published, rel=0.02)
    assert result.losses_db["opa"]["settled"] < 1e-9
    assert 1e-4 < result.losses_db["ops"]["settled"] < 1e-3


def test_as_printed_naive_losses_are_small():
    """docs/physics.md section 9: as printed, naive loses only 0.17 / 0.28 / 0.52 dB (coherent
    power, ideal reflection, 1.5 s)."""
    losses = [simulate(load_scenario("ue1", reflection="ideal", t_d=t_d, duration=1.5),
                       ["naive"]).losses_db["naive"]["whole"] for t_d in (0.0, 0.02, 0.05)]
    np.testing.assert_allclose(losses, [0.17, 0.28, 0.52], atol=0.01)


def test_noise_floor_small_study():
    """A small version of the noise study (the full one is benchmarks/noise_study.py)."""
    result = simulate(load_scenario("ue1", profile="paper-fit", sigma_n=0.05, realizations=20,
                                    seed=11))
    assert 0.35 < result.losses_db["ops"]["whole"] < 0.7
    assert 0.35 < result.losses_db["opa"]["whole"] < 0.7
    assert 4.2 < result.losses_db["naive"]["whole"] < 4.4


def test_ops_beats_opa_at_high_noise():
    result = simulate(load_scenario("ue1", profile="paper-fit", sigma_n=0.5, realizations=20,
                                    seed=5), ["ops", "opa"])
    assert result.losses_db["ops"]["whole"] < result.losses_db["opa"]["whole"]


@pytest.mark.parametrize("reflection, power", [("ideal", "paper"), ("varactor", "coherent")])
@pytest.mark.parametrize("name", ["ue1", "ue4"])
def test_block_engine_equals_vectorised(name, reflection, power):
    sc = load_scenario(name, profile="paper-fit", duration=0.35, sigma_n=0.2, seed=3,
                       reflection=reflection, power=power, M=8, N=7, jitter=0.01, dropout=0.2,
                       realizations=2)
    modes = ["ideal", "naive", "ops", "opa"]
    vec = simulate(sc, modes)
    blocks = simulate(sc, modes, engine="blocks")
    for m in modes:
        np.testing.assert_allclose(blocks.power_dbm[m], vec.power_dbm[m], rtol=0, atol=1e-9)
        np.testing.assert_array_equal(blocks.r_hat[m], vec.r_hat[m])


@pytest.mark.parametrize("name", available_scenarios())
def test_every_scenario_loads_and_runs(name):
    for profile in ("as-printed", "paper-fit"):
        sc = load_scenario(name, profile=profile, duration=0.3, realizations=1, M=6, N=6)
        result = simulate(sc)
        for mode in ("naive", "ops", "opa"):
            assert np.isfinite(result.losses_db[mode]["whole"])
        assert np.all(np.isfinite(result.power_dbm["ideal"]))


def test_profile_sets_defaults_only():
    sc = load_scenario("ue1", profile="paper-fit")
    assert sc.config.power == "paper" and sc.config.duration == 1.5
    assert sc.trajectory["x0"][:2] == [50.0, 10.0]
    sc = load_scenario("ue1", profile="paper-fit", power="coherent", duration=0.5)
    assert sc.config.power == "coherent" and sc.config.duration == 0.5
    assert load_scenario("ue1").trajectory["x0"][:2] == [10.0, 50.0]


def test_realizations_differ_and_are_seeded():
    sc = load_scenario("ue1", profile="paper-fit", sigma_n=0.3, realizations=3, duration=0.5)
    a, b = simulate(sc, ["ops"]), simulate(sc, ["ops"])
    np.testing.assert_array_equal(a.power_dbm["ops"], b.power_dbm["ops"])
    assert not np.array_equal(a.power_dbm["ops"][0], a.power_dbm["ops"][1])


@pytest.mark.parametrize("kwargs, message", [
    (dict(name="ue9"), "unknown scenario"),
    (dict(name="ue1", profile="best"), "unknown profile"),
    (dict(name="ue1", T_M=-1.0), "T_M"),
    (dict(name="ue1", power="linear"), "power model"),
    (dict(name="ue1", realizations=0), "realizations"),
    (dict(name="ue1", colour="red"), "unknown run parameter"),
])
def test_bad_scenario_input_is_rejected(kwargs, message):
    with pytest.raises(ValueError, match=message):
        load_scenario(**kwargs)


def test_unknown_mode_is_rejected():
    with pytest.raises(ValueError, match="unknown mode"):
        simulate(load_scenario("ue1", duration=0.1), ["kalman"])


def test_user_scenario_files_with_csv_sources(tmp_path):
    """A user's a(t) CSV and a TII-format drone log, referenced from their own scenario files."""
    import json
    from pathlib import Path

    import ris_predictive_control.plant.trajectories as trajectories
    (tmp_path / "accel.csv").write_text("time_s,accel_mps2\n0,2.0\n1,2.0\n")
    (tmp_path / "car.json").write_text(json.dumps({
        "name": "my-car", "description": "constant 2 m/s^2 from a CSV",
        "trajectory": {"kind": "acceleration-csv", "path": "accel.csv", "p0": [30, 150, -30],
                       "direction": [0, -1, 0]}, "duration": 0.5}))
    sc = load_scenario(str(tmp_path / "car.json"), M=6, N=6)
    t, p = sc.true_positions()
    np.testing.assert_allclose(p[:, 1], 150 - 0.5 * 2.0 * t ** 2, atol=1e-9)
    tii = Path(trajectories.__file__).parent / "data" / "tii_sample.csv"
    (tmp_path / "drone.json").write_text(json.dumps({
        "name": "my-drone", "description": "TII-format log",
        "trajectory": {"kind": "tii-csv", "path": str(tii), "t_start": 0.2, "t_end": 1.6,
                       "center": [20, 0, -10]}, "duration": 1.0}))
    sc = load_scenario(str(tmp_path / "drone.json"), M=6, N=6)
    t, p = sc.true_positions()
    assert p.shape == (1000, 3)
    assert np.all(np.isfinite(simulate(sc).losses_db["ops"]["whole"]))
    too_long = load_scenario(str(tmp_path / "drone.json"), duration=3.0)
    with pytest.raises(ValueError, match="covers"):
        too_long.true_positions()
