"""The shared run core against values worked out by hand, not against another engine: the loss
windows (docs/physics.md section 8: ``whole``, ``settled`` from ceil((2 T_M + t_d) / T), a
scenario's own windows in s, windows a run cannot reach left out), the window losses of small
synthetic power series, the loss series, the delay line's index, and :func:`simulate`'s
aggregation of what an engine returns."""

from types import SimpleNamespace

import numpy as np
import pytest

from ris_predictive_control.cosim import run as run_module
from ris_predictive_control.cosim.losses import (loss_series, loss_windows, losses_db,
                                                 realization_losses, settled_start)
from ris_predictive_control.cosim.realization import Realization
from ris_predictive_control.cosim.run import simulate
from ris_predictive_control.cosim.scenarios import load_scenario
from ris_predictive_control.plant.delay import delay_steps, delayed_index


def scenario_like(K, T=1e-3, T_M=0.1, t_d=0.02, windows=None):
    config = SimpleNamespace(n_steps=K, T=T, T_M=T_M, t_d=t_d, K=1)     # K=1: one UE
    return SimpleNamespace(config=config, windows=windows or {})


@pytest.mark.parametrize("T_M, t_d, T, first", [
    (0.1, 0.02, 1e-3, 220),          # 2 * 100 steps + 20 steps
    (0.1, 0.0, 1e-3, 200),
    (0.1, 0.0205, 1e-3, 221),        # 220.5 steps: the first whole step after
    (0.05, 0.03, 1e-3, 130),
    (0.1, 0.02, 1e-2, 22),
    (1.0, 0.5, 0.1, 25),
])
def test_settled_window_starts_after_two_fix_periods_and_the_delay(T_M, t_d, T, first):
    assert settled_start(SimpleNamespace(T_M=T_M, t_d=t_d, T=T)) == first


def test_whole_and_settled_windows_of_a_run():
    windows = loss_windows(scenario_like(1500))
    assert windows == {"whole": slice(0, 1500), "settled": slice(220, 1500)}


def test_a_scenario_window_in_seconds_becomes_steps():
    windows = loss_windows(scenario_like(15000, windows={"7-11 s": (7.0, 11.0)}))
    assert windows["7-11 s"] == slice(7000, 11000)


def test_a_window_the_run_cuts_short_ends_with_the_run():
    windows = loss_windows(scenario_like(9000, windows={"7-11 s": (7.0, 11.0)}))
    assert windows["7-11 s"] == slice(7000, 9000)


@pytest.mark.parametrize("K, left", [(6000, {"whole", "settled"}), (7000, {"whole", "settled"}),
                                     (220, {"whole"}), (221, {"whole", "settled"})])
def test_windows_a_run_cannot_reach_are_left_out(K, left):
    windows = loss_windows(scenario_like(K, windows={"7-11 s": (7.0, 11.0)}))
    assert set(windows) == left


def test_ue2_scenarios_have_the_7_to_11_s_window():
    for name in ("ue2-diesel", "ue2-electric"):
        windows = loss_windows(load_scenario(name))
        assert windows["7-11 s"] == slice(7000, 11000), name


# two realisations of 6 steps: losses (ideal - scheme) of 1..6 dB and 2, 2, 2, 4, 4, 4 dB
IDEAL = np.array([[10.0, 11.0, 12.0, 13.0, 14.0, 15.0], [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]])
OPS = IDEAL - np.array([[1.0, 2.0, 3.0, 4.0, 5.0, 6.0], [2.0, 2.0, 2.0, 4.0, 4.0, 4.0]])
WINDOWS = {"whole": slice(0, 6), "settled": slice(2, 6), "mine": slice(1, 3)}


def test_window_losses_of_a_small_series():
    """whole: (21/6 + 18/6) / 2; settled: ((3+4+5+6)/4 + (2+4+4+4)/4) / 2; mine: steps 1, 2."""
    losses = losses_db({"ideal": IDEAL, "ops": OPS}, WINDOWS)
    assert losses == {"ops": {"whole": 3.25, "settled": 4.0, "mine": 2.25}}


def test_losses_of_each_realisation():
    per = realization_losses({"ideal": IDEAL, "ops": OPS}, WINDOWS)
    np.testing.assert_array_equal(per["ops"]["whole"], [3.5, 3.0])
    np.testing.assert_array_equal(per["ops"]["settled"], [4.5, 3.5])
    np.testing.assert_array_equal(per["ops"]["mine"], [2.5, 2.0])
    assert set(per) == {"ops"}                      # the benchmark is not a scheme


def test_loss_series_in_bins():
    """Bins of 2 steps of 0.5 s (the last one short): the mean over realisations of the
    losses 1.5, 2, 2.5, 4, 4.5, 5 dB per step, bin by bin; centres at the bins' middles."""
    series = loss_series({"ideal": IDEAL, "ops": OPS}, 0.5, 1.0)
    assert series["t"] == [0.5, 1.5, 2.5]
    assert series["ops"] == [1.75, 3.25, 4.75]
    short = loss_series({"ideal": IDEAL[:, :5], "ops": OPS[:, :5]}, 0.5, 1.0)
    assert short["t"] == [0.5, 1.5, 2.25] and short["ops"] == [1.75, 3.25, 4.5]


@pytest.mark.parametrize("t_d, T, d", [(0.02, 1e-3, 20), (0.0, 1e-3, 0), (0.0204, 1e-3, 20),
                                       (0.0206, 1e-3, 21), (0.05, 0.01, 5)])
def test_delay_in_steps(t_d, T, d):
    assert delay_steps(t_d, T) == d


def test_delayed_index_holds_the_first_setting_until_the_first_delayed_one():
    np.testing.assert_array_equal(delayed_index(6, 2), [0, 0, 0, 1, 2, 3])
    np.testing.assert_array_equal(delayed_index(4, 0), [0, 1, 2, 3])
    np.testing.assert_array_equal(delayed_index(3, 5), [0, 0, 0])


class StubEngine:
    """An engine that returns the synthetic series above as its two realisations, in reverse
    order, as the batch engine may."""

    name = "stub"

    def __init__(self, scenario, modes, lut):
        self.modes, self.extra = modes, {"engines": {m: "stub" for m in modes if m != "ideal"}}

    def realizations(self):
        t = np.arange(6) * 1e-3
        p = np.tile([10.0, 50.0, -30.0], (6, 1))
        for r in (1, 0):
            yield r, Realization(t, p, t[:1], p[:1], {"ops": p},
                                 {"ideal": IDEAL[r], "ops": OPS[r]})


def test_simulate_keeps_each_realisation_in_its_row_and_averages_the_windows(monkeypatch):
    monkeypatch.setitem(run_module.ENGINES, "stub", StubEngine)
    scenario = load_scenario("ue1", duration=0.006, t_d=0.002, T_M=0.001, realizations=2)
    result = simulate(scenario, ["ops"], "stub")
    np.testing.assert_array_equal(result.power_dbm["ideal"], IDEAL)
    np.testing.assert_array_equal(result.power_dbm["ops"], OPS)
    assert result.windows == {"whole": slice(0, 6), "settled": slice(4, 6)}
    assert result.losses_db == {"ops": {"whole": 3.25, "settled": 4.75}}  # (5.5 + 4) / 2


def test_simulate_refuses_a_power_that_is_not_finite(monkeypatch):
    class NaNEngine(StubEngine):
        def realizations(self):
            for r, realization in super().realizations():
                realization.power_dbm["ops"] = realization.power_dbm["ops"].copy()
                realization.power_dbm["ops"][3] = -np.inf
                yield r, realization

    monkeypatch.setitem(run_module.ENGINES, "stub", NaNEngine)
    scenario = load_scenario("ue1", duration=0.006, t_d=0.002, T_M=0.001, realizations=2)
    with pytest.raises(ValueError, match=r"received power of ops is -inf dBm at t = 0.003 s "
                                         r"\(realisation 1\)"):
        simulate(scenario, ["ops"], "stub")


ENGINES = ("reference", "batch", "fmu", "blocks")


def user_scenario(tmp_path, x0, duration):
    path = tmp_path / "scenario.json"
    path.write_text(f'{{"name": "mine", "description": "a UE of known motion", "duration": '
                    f'{duration}, "trajectory": {{"kind": "constant-acceleration", "x0": '
                    f'{list(x0)}, "u": [0.0, 0.0, 0.0]}}}}')
    return path


@pytest.mark.parametrize("engine", ENGINES)
def test_a_ue_at_rest_costs_nothing(engine, tmp_path):
    """Every predictor then sets the RIS for the true position, so each scheme's power equals
    the benchmark's at every step: every loss is exactly 0 dB, on every engine."""
    scenario = load_scenario(user_scenario(tmp_path, [10.0, 50.0, -30.0, 0.0, 0.0, 0.0], 0.3))
    result = simulate(scenario, ["naive", "ops", "opa", "kf-cv"], engine)
    assert result.losses_db == {m: {"whole": 0.0, "settled": 0.0}
                                for m in ("naive", "ops", "opa", "kf-cv")}


@pytest.mark.parametrize("engine", ENGINES)
def test_fixes_of_a_run_are_t_m_apart_on_the_step_grid(engine, tmp_path):
    """T_M = 0.3 s is not a whole number of 1 ms steps in binary (0.3 / 1e-3 is just below
    300): every engine still takes its fixes exactly 300 steps apart, from t = 0."""
    scenario = load_scenario(user_scenario(tmp_path, [10.0, 50.0, -30.0, 0.0, 0.0, 0.0], 1.0),
                             T_M=0.3, sigma_n=0.0)
    result = simulate(scenario, ["naive"], engine)
    steps = result.fix_t / scenario.config.T
    np.testing.assert_allclose(steps, np.round(steps), rtol=0, atol=1e-6)
    np.testing.assert_array_equal(np.round(steps), [0, 300, 600, 900])


@pytest.mark.parametrize("engine", ENGINES)
def test_ops_and_opa_are_exact_on_a_constant_velocity_once_settled(engine, tmp_path):
    """With exact fixes and t_hat_d = t_d, OPS and OPA extrapolate a constant velocity exactly
    from their second fix on, so from the settled window's start their loss is 0 dB; before,
    and for naive throughout, it is not."""
    scenario = load_scenario(user_scenario(tmp_path, [10.0, 50.0, -30.0, 20.0, 0.0, 0.0], 0.5),
                             reflection="ideal")
    result = simulate(scenario, ["naive", "ops", "opa"], engine)
    for mode in ("ops", "opa"):
        assert result.losses_db[mode]["settled"] == 0.0, mode
        assert result.losses_db[mode]["whole"] > 0.0, mode
    assert result.losses_db["naive"]["settled"] > 0.1


@pytest.mark.parametrize("engine", ENGINES)
def test_the_plant_delays_by_the_true_delay_not_the_estimate(engine, tmp_path):
    """t_d acts in the plant, t_hat_d only in the predictor: with t_hat_d = t_d the constant
    velocity is matched exactly (0 dB once settled); with t_hat_d = 0 the setting arrives 20 ms
    stale, with a loss."""
    path = user_scenario(tmp_path, [10.0, 50.0, -30.0, 20.0, 0.0, 0.0], 0.5)
    matched = simulate(load_scenario(path, reflection="ideal", t_d=0.04, t_d_hat=0.04),
                       ["ops"], engine)
    assert matched.losses_db["ops"]["settled"] == 0.0
    stale = simulate(load_scenario(path, reflection="ideal", t_d=0.02, t_d_hat=0.0),
                     ["ops"], engine)
    assert stale.losses_db["ops"]["settled"] > 0.01
