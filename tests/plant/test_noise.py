"""plant/noise.py, the Python twin of the Localizer FMU's counter-based generator: SplitMix64's
published outputs, the normals' moments, the independence of streams and seeds, no dependence on
the order or number of draws, the dropout mask, the twin's fixes against plant/localizer.py, and
its constants against fmu_src/Localizer (noise.h, config.h)."""

import math
from pathlib import Path

import numpy as np
import pytest

from ris_predictive_control.physics import constants as k
from ris_predictive_control.plant import noise
from ris_predictive_control.plant.localizer import sample_fixes
from ris_predictive_control.plant.noise import (fix_kept, fix_noise, localizer_fixes, mix,
                                                 noise_and_mask, uniform, word)

from plant_fmus import c_defines

SOURCE = Path(__file__).parents[2] / "fmu_src" / "Localizer"
DRAWS = 10**5


def c_number(text):
    return int(text.rstrip("uU"), 0) if text.lower().startswith("0x") or text.endswith("u") \
        else float(text)


def within(estimate, expected, standard_error):
    assert abs(estimate - expected) <= 3 * standard_error, (estimate, expected, standard_error)


def test_mix_gives_splitmix64s_published_sequence():
    # SplitMix64 seeded with 0: output i is mix(GOLDEN * i); the reference values of its
    # author's C code
    expected = [0xE220A8397B1DCDAF, 0x6E789E6AA1B965F4, 0x06C45D188009454F]
    assert [mix((noise.GOLDEN * i) % 2**64) for i in (1, 2, 3)] == expected


def test_constants_equal_the_c_headers():
    h = c_defines(SOURCE / "noise.h")
    assert c_number(h["NOISE_GOLDEN"]) == noise.GOLDEN
    assert c_number(h["NOISE_MIX_1"]) == noise.MIX_1
    assert c_number(h["NOISE_MIX_2"]) == noise.MIX_2
    assert int(h["NOISE_STREAM"]) == noise.NOISE_STREAM
    assert int(h["DROPOUT_STREAM"]) == noise.DROPOUT_STREAM
    assert int(h["UNIFORMS_PER_FIX"]) == noise.UNIFORMS_PER_FIX
    config = c_defines(SOURCE / "config.h")
    assert c_number(config["MAX_FIX_INDEX"]) == noise.MAX_FIX_INDEX
    assert float(config["LOCALIZER_DEFAULT_T_M"]) == k.T_M
    assert float(config["LOCALIZER_DEFAULT_T"]) == k.T_CONTROL
    modes = (SOURCE / "config.h").read_text()
    assert f"LocalizerLive = {noise.LIVE}" in modes and f"LocalizerReplay = {noise.REPLAY}" in modes


def test_uniforms_are_strictly_inside_0_1_and_uniform():
    u = np.array([uniform(3, noise.NOISE_STREAM, i) for i in range(DRAWS)])
    assert u.min() > 0 and u.max() < 1
    within(u.mean(), 0.5, math.sqrt(1 / 12 / DRAWS))
    # the extreme words map inside (0, 1) too
    assert (0.0 + 0.5) * 2.0**-52 > 0 and (float(2**52 - 1) + 0.5) * 2.0**-52 < 1


def test_normals_have_mean_0_and_variance_1():
    n, _ = noise_and_mask(seed=11, count=DRAWS // 3 + 1)
    z = n.reshape(-1)[:DRAWS]
    within(z.mean(), 0.0, 1 / math.sqrt(DRAWS))
    within(z.var(), 1.0, math.sqrt(2 / DRAWS))
    for axis in range(3):                     # each axis on its own
        within(n[:, axis].mean(), 0.0, 1 / math.sqrt(len(n)))
        within(n[:, axis].var(), 1.0, math.sqrt(2 / len(n)))
    # fourth moment 3 (Gaussian, not merely unit variance), a looser bound
    assert abs(np.mean(z**4) - 3.0) < 0.1


def correlation(a, b):
    return float(np.corrcoef(a, b)[0, 1])


def test_streams_seeds_and_axes_are_uncorrelated():
    count = 20000
    se = 1 / math.sqrt(count)
    noise_u = [uniform(4, noise.NOISE_STREAM, i) for i in range(count)]
    dropout_u = [uniform(4, noise.DROPOUT_STREAM, i) for i in range(count)]
    other_seed = [uniform(5, noise.NOISE_STREAM, i) for i in range(count)]
    assert abs(correlation(noise_u, dropout_u)) <= 3 * se
    assert abs(correlation(noise_u, other_seed)) <= 3 * se
    assert abs(correlation(noise_u[:-1], noise_u[1:])) <= 3 * se      # successive counters
    n, _ = noise_and_mask(seed=4, count=count)
    for a, b in ((0, 1), (0, 2), (1, 2)):
        assert abs(correlation(n[:, a], n[:, b])) <= 3 * se
    assert abs(correlation(n[:-1, 0], n[1:, 0])) <= 3 * se               # successive fixes
    assert len({word(s, st, 0) for s in range(50) for st in (1, 2)}) == 100


def test_a_fix_s_draws_depend_only_on_seed_and_index():
    seed, count = 2024, 300
    noise_all, kept_all = noise_and_mask(seed, count, dropout=0.4)
    order = np.random.default_rng(0).permutation(count)
    for q in order[:100]:                     # any order, any subset, computed again
        assert fix_noise(seed, int(q)) == noise_all[q].tolist()
        assert fix_kept(seed, int(q), 0.4) == kept_all[q]
    prefix, prefix_kept = noise_and_mask(seed, 40, dropout=0.4)
    np.testing.assert_array_equal(prefix, noise_all[:40])
    np.testing.assert_array_equal(prefix_kept, kept_all[:40])
    assert fix_noise(seed + 1, 5) != fix_noise(seed, 5)


@pytest.mark.parametrize("dropout", [0.0, 0.1, 0.5, 0.9])
def test_dropout_keeps_fix_0_and_a_fraction_1_minus_dropout(dropout):
    count = 20001
    _, kept = noise_and_mask(seed=9, count=count, dropout=dropout)
    assert kept[0]
    rest = kept[1:]
    if dropout == 0:
        assert rest.all()
    else:
        within(rest.mean(), 1 - dropout, math.sqrt(dropout * (1 - dropout) / len(rest)))


def ue_path(K=1500, T=1e-3):
    t = np.arange(K) * T
    p = np.column_stack([10 + 20 * t, 50 - 2 * t**2, np.full(K, -30.0)])
    return t, p


@pytest.mark.parametrize("T_M", [0.1, 0.0125, 0.001, 0.0333])
def test_twin_without_noise_takes_the_reference_localizer_s_fixes(T_M):
    t, p = ue_path()
    fix_t, fix_y = localizer_fixes(t, p, T_M)
    ref_t, ref_y = sample_fixes(t, p, T_M)
    np.testing.assert_array_equal(fix_t, ref_t)
    np.testing.assert_array_equal(fix_y, ref_y)


def test_twin_noise_dropout_and_bad_positions():
    t, p = ue_path()
    sigma, seed, dropout, T_M = 0.25, 77, 0.3, 0.01
    clean_t, _ = localizer_fixes(t, p, T_M, seed=seed, dropout=dropout)
    fix_t, fix_y = localizer_fixes(t, p, T_M, sigma, seed, dropout)
    np.testing.assert_array_equal(fix_t, clean_t)        # the noise does not move the fixes
    steps = np.round(fix_t / 1e-3).astype(int)
    q = np.round(fix_t / T_M).astype(int)               # T_M a multiple of T: q = t / T_M
    n, kept = noise_and_mask(seed, q.max() + 1, dropout)
    assert kept[q].all() and (~kept).sum() == (q.max() + 1) - len(q)
    np.testing.assert_array_equal(fix_y, p[steps] + sigma * n[q])
    bad = p.copy()
    bad[steps[3]] = [np.nan, 0, 0]
    bad[steps[5]] = [0, 2 * k.MAX_COORDINATE, 0]
    bad_t, _ = localizer_fixes(t, bad, T_M, sigma, seed, dropout)
    np.testing.assert_array_equal(bad_t, np.delete(fix_t, [3, 5]))
