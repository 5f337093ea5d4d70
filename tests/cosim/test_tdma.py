"""TDMA runs (K UEs served in turn by one RIS): every engine that runs them gives the same
losses, the per-UE windows split the run, and the naive switch loses exactly where the setting
in effect was prepared for another slot's UE."""

import numpy as np
import pytest

from ris_predictive_control.controller.schedule import slot_ue, slot_ues
from ris_predictive_control.cosim.losses import loss_windows, sum_rates
from ris_predictive_control.cosim.realization import draw, draw_ues, realization_seeds
from ris_predictive_control.cosim.run import simulate
from ris_predictive_control.cosim.scenarios import COPY_OFFSET, load_scenario

QUICK = dict(duration=0.4, realizations=2, M=8, N=8)
MODES = ["ideal", "naive", "ops", "opa", "kf-ca"]


def quick(**overrides):
    return load_scenario("tdma", **{**QUICK, **overrides})


ENGINE_OPTIONS = {"batch": {}, "blocks": {}, "fmu": {"fmi_version": 3}}


@pytest.mark.parametrize("engine", ENGINE_OPTIONS)
@pytest.mark.parametrize("overrides", [dict(), dict(K=6, slot=0.003, switch_ahead=False),
                                       dict(reflection="varactor", slot=0.05)])
def test_tdma_engines_equal_the_reference(engine, overrides):
    ref = simulate(quick(**overrides), MODES, "reference")
    got = simulate(quick(**overrides), MODES, engine, **ENGINE_OPTIONS[engine])
    assert set(ref.windows) == set(got.windows) and "ue-4" in ref.windows
    for m in MODES[1:]:
        for w in ref.windows:
            assert got.losses_db[m][w] == pytest.approx(ref.losses_db[m][w], abs=1e-9)
    np.testing.assert_allclose(got.power_dbm["opa"], ref.power_dbm["opa"], rtol=0, atol=1e-9)


def test_schedule_arrays_equal_the_scalar_rule():
    t = np.arange(5000) * 1e-3
    for K, slot in [(4, 0.01), (3, 0.007), (16, 0.001)]:
        assert slot_ues(t, K, slot).tolist() == [slot_ue(x, K, slot) for x in t]


def test_ue_windows_split_the_run_and_the_sum_rate_is_their_share():
    sc = quick(K=3, slot=0.02)
    windows = loss_windows(sc)
    steps = np.concatenate([windows[f"ue-{k}"] for k in (1, 2, 3)])
    assert sorted(steps.tolist()) == list(range(sc.config.n_steps))
    result = simulate(sc, ["ideal", "ops"], "reference")
    rates = sum_rates(result.power_dbm, windows)
    share = sum(rates["ops"][f"ue-{k}"] * len(windows[f"ue-{k}"]) for k in (1, 2, 3))
    assert rates["ops"]["whole"] == pytest.approx(share / sc.config.n_steps, rel=1e-12)
    assert rates["ideal"]["whole"] >= rates["ops"]["whole"] > 0
    assert result.extra["rates"] == rates


def test_the_receiving_path_follows_the_schedule():
    sc = quick(K=4, slot=0.01)
    drawn = draw_ues(sc, realization_seeds(sc.config)[0])
    ue = slot_ues(drawn.t, 4, 0.01)
    for k in range(4):
        np.testing.assert_array_equal(drawn.p[ue == k + 1], drawn.paths[k][ue == k + 1])
    assert len({tuple(p[-1]) for p in drawn.paths}) == 4     # four kinds, four paths


def test_one_ue_draws_as_before_and_copies_have_their_own_noise():
    one = load_scenario("ue1", sigma_n=0.5, duration=0.5)
    three = load_scenario("ue1", sigma_n=0.5, duration=0.5, K=3)
    t, p, fix_t, fix_y = draw(one, realization_seeds(one.config)[0])
    drawn = draw_ues(three, realization_seeds(three.config)[0])
    np.testing.assert_array_equal(drawn.paths[0], p)
    np.testing.assert_array_equal(drawn.fixes[0][1], fix_y)            # UE 1 = the K = 1 run
    # copies of one UE: the path moved over by COPY_OFFSET per repeat, their own noise
    np.testing.assert_allclose(drawn.paths[2], p + 2 * np.asarray(COPY_OFFSET), atol=1e-9)
    noise = drawn.fixes[2][1] - drawn.paths[2][np.searchsorted(drawn.t, drawn.fixes[2][0])]
    own = fix_y - p[np.searchsorted(t, fix_t)]
    assert not np.allclose(noise, own)


def test_the_naive_switch_loses_only_where_the_setting_is_for_another_ue():
    # the setting in effect at t was computed at t - t_d: ahead, for the UE of slot(t); now,
    # for the UE of slot(t - t_d). Where the two agree the powers are equal, elsewhere lower
    kwargs = dict(K=2, slot=0.05, t_d=0.02, sigma_n=0.0, duration=0.4, realizations=1)
    ahead = simulate(quick(**kwargs), ["ideal", "ops"], "reference")
    now = simulate(quick(switch_ahead=False, **kwargs), ["ideal", "ops"], "reference")
    t = ahead.t
    same = slot_ues(t, 2, 0.05) == slot_ues(np.maximum(t - 0.02, 0.0), 2, 0.05)
    assert 0.3 < np.mean(~same) < 0.5                                  # 20 ms of every 50 ms
    np.testing.assert_array_equal(now.power_dbm["ops"][0, same], ahead.power_dbm["ops"][0, same])
    assert np.all(now.power_dbm["ops"][0, ~same] < ahead.power_dbm["ops"][0, ~same] - 3.0)


def test_the_fmi2_fmu_runs_four_ues_and_refuses_more():
    kwargs = dict(M=30, N=30, duration=0.25, realizations=1, slot=0.007)
    ref = simulate(quick(**kwargs), ["ideal", "opa", "kf-cv"], "reference")
    got = simulate(quick(**kwargs), ["ideal", "opa", "kf-cv"], "fmu", fmi_version=2)
    for m in ("opa", "kf-cv"):
        assert got.losses_db[m] == pytest.approx(ref.losses_db[m], abs=1e-9)
    with pytest.raises(ValueError, match="at most 4 UEs"):
        simulate(quick(K=5, **kwargs), ["ideal", "opa"], "fmu", fmi_version=2)


def test_the_ssp_engine_runs_four_ues_and_refuses_more():
    """The SSP of FMI 2 FMUs run by libcosim (tests/cosim/test_ssp.py has more)."""
    pytest.importorskip("libcosimpy", reason="libcosimpy is not installed: no ssp engine")
    kwargs = dict(M=30, N=30, duration=0.1, realizations=1, slot=0.007)
    ref = simulate(quick(**kwargs), ["ideal", "ops", "kf-ca"], "reference")
    got = simulate(quick(**kwargs), ["ideal", "ops", "kf-ca"], "ssp")
    for m in ("ops", "kf-ca"):
        assert set(got.losses_db[m]) == set(ref.losses_db[m]) and "ue-4" in ref.losses_db[m]
        for w, loss in ref.losses_db[m].items():
            assert got.losses_db[m][w] == pytest.approx(loss, abs=1e-9), (m, w)
    with pytest.raises(ValueError, match="at most 4 UEs"):
        simulate(quick(K=5, **kwargs), ["ideal", "ops"], "ssp")


@pytest.mark.parametrize("bad, match", [
    (dict(K=0), "K must"), (dict(K=17), "K must"), (dict(slot=0.0), "slot must"),
    (dict(switch_ahead="yes"), "switch_ahead must"),
])
def test_bad_tdma_run_parameters_are_refused(bad, match):
    with pytest.raises(ValueError, match=match):
        quick(**bad)


def test_a_tdma_scenario_takes_no_trajectory_and_no_nested_ues(tmp_path):
    with pytest.raises(ValueError, match="takes no trajectory"):
        load_scenario("tdma", trajectory={"center": [1.0, 2.0, 3.0]})
    nested = tmp_path / "nested.json"
    nested.write_text('{"name": "nested", "description": "d", "ues": ["tdma"]}')
    with pytest.raises(ValueError, match="itself a TDMA scenario"):
        load_scenario(str(nested))
    empty = tmp_path / "empty.json"
    empty.write_text('{"name": "empty", "description": "d", "ues": []}')
    with pytest.raises(ValueError, match="non-empty list"):
        load_scenario(str(empty))
