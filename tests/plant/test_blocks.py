"""Plant blocks: ports and systems, localizer, delay line, backscatter (docs/physics.md,
sections 5-7)."""

import numpy as np
import pytest

from ris_predictive_control.physics import constants as k
from ris_predictive_control.controller.beamformer import phases
from ris_predictive_control.physics.cell import reflection_coefficient
from ris_predictive_control.physics.geometry import RISGeometry
from ris_predictive_control.plant.backscatter import Backscatter, Channel, dbm, reflected
from ris_predictive_control.plant.blocks import Block, System
from ris_predictive_control.plant.delay import DelayLine, delay_steps, delayed_index
from ris_predictive_control.plant.localizer import Localizer, fix_steps, sample_fixes
from ris_predictive_control.plant.motion import PositionSource

T = 1e-3


class Recorder(Block):
    def __init__(self, name="rec", unit="m", shape=(3,)):
        super().__init__(name)
        self.input("x", unit, shape)
        self.output("x", unit, shape)

    def step(self, k_, t):
        self.set_output("x", self.u("x"))


def test_system_checks_connections():
    src = PositionSource(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="no output port"):
        System([src, Recorder()], [("ue.q", "rec.x")])
    with pytest.raises(ValueError, match="shapes or units"):
        System([src, Recorder(unit="s")], [("ue.p", "rec.x")])
    with pytest.raises(ValueError, match="must come first"):
        System([Recorder(), src], [("ue.p", "rec.x")])
    with pytest.raises(RuntimeError, match="no value"):
        System([src, Recorder()], []).step(0, 0.0)


def test_localizer_block_equals_vectorised_sampling():
    rng = np.random.default_rng(0)
    K = 2000
    p = np.cumsum(rng.normal(0, 0.01, (K, 3)), axis=0)
    for jitter, dropout in ((0.0, 0.0), (0.02, 0.3)):
        loc = Localizer(K, T, 0.1, sigma_n=0.5, seed=7, jitter=jitter, dropout=dropout)
        sys = System([PositionSource(p), loc], [("ue.p", "localizer.p")])
        out = sys.run(K, T, ["localizer.y", "localizer.y_time"])
        fix_t, fix_y = sample_fixes(np.arange(K) * T, p, 0.1, 0.5, 7, jitter, dropout)
        idx = np.searchsorted(fix_t, out["t"], side="right") - 1
        np.testing.assert_array_equal(out["localizer.y_time"], fix_t[idx])
        np.testing.assert_array_equal(out["localizer.y"], fix_y[idx])


def test_regular_fix_schedule_and_noise_statistics():
    steps = fix_steps(1500, T, 0.1)
    np.testing.assert_array_equal(steps, np.arange(15) * 100)
    t = np.arange(200000) * T
    fix_t, fix_y = sample_fixes(t, np.zeros((len(t), 3)), 0.1, sigma_n=0.25, seed=1)
    assert np.std(fix_y) == pytest.approx(0.25, rel=0.05)
    assert fix_t[0] == 0.0


@pytest.mark.parametrize("T_M, expected", [
    (0.3, [0, 300, 600, 900]),                 # 0.3 / 1e-3 = 299.99999999999994
    (0.07, [0, 70, 140, 210, 280, 350, 420, 490, 560, 630, 700, 770, 840, 910, 980]),
])
def test_fixes_fall_on_the_nearest_step(T_M, expected):
    """A fix due at q T_M is taken at the step nearest to it, not the one before."""
    np.testing.assert_array_equal(fix_steps(1000, T, T_M), expected)


def test_noise_is_seeded_and_independent_of_timing():
    t = np.arange(3000) * T
    p = np.zeros((3000, 3))
    a = sample_fixes(t, p, 0.1, 1.0, seed=3)[1]
    b = sample_fixes(t, p, 0.1, 1.0, seed=3, jitter=0.01)[1]
    c = sample_fixes(t, p, 0.1, 1.0, seed=4)[1]
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


@pytest.mark.parametrize("d", [0, 1, 20])
def test_delay_line_holds_the_first_setting(d):
    K = 50
    x = np.arange(K, dtype=float)[:, None] * np.ones(3)
    line = DelayLine(d, {"x": ("m", (3,))})
    out = System([PositionSource(x), line], [("ue.p", "delay.x")]).run(K, T, ["delay.x"])
    np.testing.assert_array_equal(out["delay.x"], x[delayed_index(K, d)])
    assert np.all(out["delay.x"][: d + 1] == 0)
    assert delay_steps(0.02, T) == 20


def literal_paper_power(ch, p, gamma):
    """eq. (Pr) written out term by term for one position."""
    g = ch.geometry
    c = g.cells
    r_t, r_r = ch.r_tx - c, p - c
    d_t, d_r = np.linalg.norm(r_t, axis=1), np.linalg.norm(r_r, axis=1)
    th_tx = np.arccos(r_t @ ch.r_tx / (d_t * np.linalg.norm(ch.r_tx)))
    q = k.BS_PATTERN_Q
    th = np.linspace(0, np.pi / 2, 200001)
    integral = np.trapezoid(np.cos(th) ** q, th)
    G_t = np.cos(th_tx) ** q / integral
    th_rx = np.arccos(r_r[:, 2] / d_r)
    G_r = 0.71199 * np.cos(np.pi / 2 * np.cos(th_rx)) ** 2 / np.sin(th_rx) ** 2
    th_t, th_r = np.arccos(np.abs(r_t[:, 0]) / d_t), np.arccos(np.abs(r_r[:, 0]) / d_r)
    x = g.k0 * g.period / 2 * (np.sin(th_r) - np.sin(th_t))
    sigma = 4 * np.pi * g.period ** 4 / g.wavelength ** 2 * np.cos(th_t) ** 2 * (np.sin(x) / x) ** 2
    s = np.sum(G_t * G_r * sigma * np.abs(gamma) ** 2
               * np.exp(2j * (np.angle(gamma) - g.k0 * (d_t + d_r))) / (d_t ** 2 * d_r ** 2))
    return k.P_TX / (4 * np.pi) ** 2 * g.wavelength ** 2 * np.abs(s)


def test_paper_power_model_is_the_printed_formula():
    ch = Channel(RISGeometry(8, 6))
    p = np.array([[12.0, 40.0, -25.0]])
    gamma = reflection_coefficient(np.linspace(0, 12, 48))
    got = ch.power(ch.terms(p), reflected(ch.terms(p), gamma=gamma), "paper")[0]
    assert got == pytest.approx(literal_paper_power(ch, p[0], gamma), rel=1e-6, abs=0)


def test_coherent_power_peaks_at_the_ideal_setting():
    ch = Channel()
    p = np.array([[10.0, 50.0, -30.0]])
    terms = ch.terms(p)
    best = ch.power(terms, reflected(terms, phi=phases(ch.geometry, ch.r_tx, p[0])), "coherent")
    shifted = ch.power(terms, reflected(terms, phi=phases(ch.geometry, ch.r_tx, p[0] + [0, 3, 0])),
                       "coherent")
    full = k.P_TX * ch.geometry.wavelength ** 2 / (4 * np.pi) ** 3 * np.sum(terms["amp"]) ** 2
    assert best[0] == pytest.approx(full, rel=1e-12, abs=0)
    assert shifted[0] < best[0]
    assert -120 < dbm(best[0]) < -20


def test_one_cell_coherent_power_is_the_paper_power_over_4_pi():
    """For one cell amp^2 = weight, so the coherent model's lambda^2 / (4 pi)^3 |amp g|^2 is the
    paper model's lambda^2 / (4 pi)^2 |weight g^2| divided by 4 pi, for |g| = 1."""
    ch = Channel(RISGeometry(1, 1))
    p = np.array([[12.0, 40.0, -25.0]])
    terms = ch.terms(p)
    g = reflected(terms, phi=np.array([0.7]))
    assert ch.power(terms, g, "coherent")[0] == pytest.approx(
        ch.power(terms, g, "paper")[0] / (4 * np.pi), rel=1e-12, abs=0)


def test_dipole_gain_depends_on_the_elevation_from_its_z_axis():
    """Two UEs at the same distance and the same angle from the RIS normal, one in the
    horizontal plane (the z dipole's maximum, 0.71199), one at cos(theta_z) = 0.8 (0.71199
    cos^2(0.4 pi) / 0.36): their weights differ by exactly that gain ratio."""
    ch = Channel(RISGeometry(1, 1))
    flat, raised = (ch.terms(np.array([p]))["weight"][0, 0]
                    for p in ([30.0, 40.0, 0.0], [30.0, 0.0, 40.0]))
    assert raised / flat == pytest.approx(np.cos(0.4 * np.pi) ** 2 / 0.36, rel=1e-12)


def test_dipole_gain_vanishes_on_its_axis():
    ch = Channel(RISGeometry(1, 1))
    terms = ch.terms(np.array([[0.0, 0.0, -30.0]]))      # straight below the single cell
    assert np.all(np.isfinite(terms["amp"])) and terms["amp"][0, 0] == 0.0


def test_backscatter_block_matches_vectorised_power():
    ch = Channel(RISGeometry(6, 5))
    p = np.array([[10.0, 50.0, -30.0], [9.0, 51.0, -30.0]])
    r_hat = p + [0.3, -0.2, 0.1]
    for reflection in ("ideal", "varactor"):
        for power in ("coherent", "paper"):
            block = Backscatter(ch, power, reflection)
            phi = phases(ch.geometry, ch.r_tx, r_hat, ch.tx_distances)
            V = np.linspace(0, 12, 30)
            terms = ch.terms(p)
            g = reflected(terms, phi=phi) if reflection == "ideal" else \
                reflected(terms, gamma=np.broadcast_to(reflection_coefficient(V), (2, 30)))
            expected = dbm(ch.power(terms, g, power))
            for i in range(2):
                block.inputs["p"].set(p[i])
                block.inputs["r_hat"].set(r_hat[i])
                block.inputs["V"].set(V)
                block.step(i, i * T)
                assert block.outputs["P"].value == pytest.approx(expected[i], abs=1e-12)


def test_bad_model_names_are_rejected():
    with pytest.raises(ValueError, match="power model"):
        Backscatter(Channel(RISGeometry(2, 2)), power="linear")
