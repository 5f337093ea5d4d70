"""The batch engine equals the reference engine; its kernel's phase primitives are exact."""

import ctypes

import numpy as np
import pytest

from ris_predictive_control.cosim.engines import batch
from ris_predictive_control.cosim.run import simulate
from ris_predictive_control.physics.constants import MOD_LIMIT
from ris_predictive_control.physics.geometry import distances
from ris_predictive_control.cosim.scenarios import load_scenario

CASES = [
    ("ue1", dict(profile="paper-fit", sigma_n=0.1, realizations=10)),
    ("ue1", dict(profile="paper-fit", sigma_n=0.0, t_d=0.05, realizations=1)),
    ("ue1", dict(profile="paper-fit", sigma_n=0.1, t_d=0.05, t_d_hat=0.0, realizations=2)),
    ("ue1", dict(profile="as-printed", sigma_n=0.3, realizations=3, duration=0.6)),
    ("ue1", dict(profile="paper-fit", reflection="varactor", sigma_n=0.2, realizations=3)),
    ("ue1", dict(profile="as-printed", reflection="ideal", bits=2, sigma_n=0.3, realizations=3,
                 duration=0.6)),
    ("ue1", dict(profile="as-printed", bits=1, sigma_n=0.3, realizations=3, duration=0.6)),
    ("ue2-electric", dict(duration=0.8, realizations=2, M=12, N=10)),
    ("ue3", dict(profile="paper-fit", duration=0.6, realizations=9, jitter=0.02, dropout=0.2)),
    ("ue4", dict(profile="paper-fit", duration=0.5, realizations=3)),
]


@pytest.mark.parametrize("name, kwargs", CASES, ids=[f"{n}-{i}" for i, (n, _) in enumerate(CASES)])
def test_batch_equals_reference(name, kwargs):
    sc = load_scenario(name, **kwargs)
    ref, fast = simulate(sc), simulate(sc, engine="batch")
    for mode in ("naive", "ops", "opa"):
        for window, value in ref.losses_db[mode].items():
            assert fast.losses_db[mode][window] == pytest.approx(value, abs=1e-9)
    for mode in ref.power_dbm:
        np.testing.assert_allclose(fast.power_dbm[mode], ref.power_dbm[mode], rtol=0, atol=1e-6)
    np.testing.assert_array_equal(fast.fix_y, ref.fix_y)


def test_kernel_phase_wrap_is_exact_and_sincos_accurate():
    lib = ctypes.CDLL(str(batch.KERNEL_FILE))
    rng = np.random.default_rng(0)
    two_pi = 2 * np.pi
    multiples = np.arange(1, 50000) * two_pi
    x = np.concatenate([rng.random(200000) * (MOD_LIMIT - 4), multiples,
                        np.nextafter(multiples, 0), np.nextafter(multiples, np.inf),
                        multiples - np.pi, [0.0, np.pi]])
    wrap, s, c = (np.empty_like(x) for _ in range(3))
    ptr = lambda a: a.ctypes.data_as(batch._P)
    lib.risPhaseArrays(ctypes.c_long(len(x)), ptr(x), ptr(wrap), ptr(s), ptr(c))
    reference = np.mod(x + np.pi, two_pi) - np.pi
    np.testing.assert_array_equal(wrap, reference)
    assert np.max(np.abs(s - np.sin(reference))) < 4e-16
    assert np.max(np.abs(c - np.cos(reference))) < 4e-16


def test_positions_beyond_the_kernel_range_are_refused():
    sc = load_scenario("ue1", profile="paper-fit", sigma_n=2e5, duration=0.3, M=4, N=4)
    with pytest.raises(ValueError, match="reference engine"):
        simulate(sc, engine="batch")


def test_channel_terms_are_reused_only_for_the_same_path_and_channel():
    batch._TERMS_CACHE.clear()
    runs = [dict(sigma_n=0.0), dict(sigma_n=0.3, t_d=0.05),       # same path and channel
            dict(sigma_n=0.0, power="coherent"), dict(sigma_n=0.0, frequency=3.0e9)]
    sizes = []
    for kwargs in runs:
        sc = load_scenario("ue1", profile="paper-fit", duration=0.3, realizations=2, seed=5,
                           **kwargs)
        ref, fast = simulate(sc), simulate(sc, engine="batch")
        for mode in ("naive", "ops", "opa"):
            assert fast.losses_db[mode]["whole"] == pytest.approx(ref.losses_db[mode]["whole"],
                                                                  abs=1e-9)
        sizes.append(len(batch._TERMS_CACHE))
    assert sizes == [1, 1, 2, 2]         # a hit, then two new channels (the oldest dropped)
    kept = [a for a in next(iter(batch._TERMS_CACHE.values())) if a is not None]
    assert len(kept) == 4 and not any(a.flags.writeable for a in kept)


@pytest.mark.parametrize("first, second", [("coherent", "paper"), ("paper", "coherent")])
def test_a_cached_path_is_not_reused_for_another_power_model(first, second):
    """The two power models sum different per-cell terms over the same path: the second run
    must not take the first one's cached terms."""
    batch._TERMS_CACHE.clear()
    for power in (first, second):
        sc = load_scenario("ue1", duration=0.2, power=power, reflection="ideal")
        ref, fast = simulate(sc), simulate(sc, engine="batch")
        np.testing.assert_allclose(fast.power_dbm["ideal"], ref.power_dbm["ideal"], rtol=0,
                                   atol=1e-6, err_msg=power)


def test_kalman_options_reach_the_batch_threads():
    from ris_predictive_control.controller import kalman
    sc = load_scenario("ue1", profile="paper-fit", sigma_n=0.5, duration=0.6, realizations=9)
    modes = ("ideal", "kf-cv")
    plain = simulate(sc, modes, "batch", workers=2).losses_db["kf-cv"]["whole"]
    with kalman.options(q_scale=100.0):
        ref = simulate(sc, modes).losses_db["kf-cv"]["whole"]
        fast = simulate(sc, modes, "batch", workers=2).losses_db["kf-cv"]["whole"]
    assert fast == pytest.approx(ref, abs=1e-9)
    assert abs(fast - plain) > 1e-3


def test_kernel_sincos_of_any_angle_is_accurate():
    """The ideal sums' sine-cosine (reduction by pi / 2, fused polynomial, quadrant from the
    bits) against numpy, over small and large angles of either sign and the quadrant edges."""
    lib = ctypes.CDLL(str(batch.KERNEL_FILE))
    rng = np.random.default_rng(1)
    edges = np.arange(-4000, 4000) * (np.pi / 4)
    x = np.concatenate([rng.uniform(-4, 4, 200000), rng.uniform(-1e6, 1e6, 200000), edges,
                        np.nextafter(edges, np.inf), [0.0, -0.0, 1e-300]])
    s, c = np.empty_like(x), np.empty_like(x)
    ptr = lambda a: a.ctypes.data_as(batch._P)
    lib.risSinCosArrays(ctypes.c_long(len(x)), ptr(x), ptr(s), ptr(c))
    assert np.max(np.abs(s - np.sin(x))) < 4.5e-16
    assert np.max(np.abs(c - np.cos(x))) < 4.5e-16


@pytest.mark.parametrize("power, reflection", [("coherent", "ideal"), ("paper", "ideal"),
                                               ("coherent", "varactor"), ("paper", "varactor")])
def test_kernel_channel_terms_equal_the_plant_channel(power, reflection):
    """risChannelTerms against plant.backscatter's Channel.terms: the weights to 1e-13
    relative, the distances exactly, the phasors to 1e-13 of the weight."""
    from ris_predictive_control.controller.lut import PhaseLUT
    sc = load_scenario("ue3", profile="paper-fit", duration=0.3, power=power,
                       reflection=reflection, M=12, N=10)
    plant = batch.KernelPlant(sc.config, PhaseLUT.default())
    _, p = sc.true_positions()
    p = np.ascontiguousarray(p)
    terms = plant.channel.terms(p)
    weight = terms["amp"] if power == "coherent" else terms["weight"]
    w, dist, a_re, a_im = plant.channel_terms(p, phasor=True)
    if reflection == "ideal":
        np.testing.assert_allclose(w, weight, rtol=1e-13, atol=0)
        np.testing.assert_array_equal(dist, distances(plant.geometry.cells, p))
    else:
        assert w is None and dist is None
    a = weight * np.exp((-2j if power == "paper" else -1j) * terms["path"])
    np.testing.assert_allclose(a_re, a.real, rtol=0, atol=1e-13 * weight.max())
    np.testing.assert_allclose(a_im, a.imag, rtol=0, atol=1e-13 * weight.max())
