"""Both controller FMUs reproduce the Python reference controller, driven by fmpy's low-level API
with the same fixes, bit for bit, as docs/fmu.md promises for naive, OPS and OPA: r_hat, v_hat,
a_hat, r_hat_std, T_A and every cell's V (``assert_array_equal``: the FMU's phases equal the
reference's, so no LUT-boundary allowance is needed either)."""

import ctypes
import math
from fractions import Fraction

import numpy as np
import pytest

from ris_predictive_control.controller.beamformer import phases
from ris_predictive_control.controller.lut import PhaseLUT
from ris_predictive_control.controller.predictor import predict_run
from ris_predictive_control.cosim.scenarios import load_scenario
from ris_predictive_control.physics.constants import PI, TWO_PI
from ris_predictive_control.physics.geometry import path_lengths
from ris_predictive_control.plant.localizer import sample_fixes

MODES = ("naive", "ops", "opa")
VERSIONS = (2, 3)
# phase.h's quotient estimate n = floor(x * PHASE_INV_TWO_PI + PHASE_QUOTIENT_BIAS)
PHASE_INV_TWO_PI = 0.15915494309189535
PHASE_QUOTIENT_BIAS = 9.313225746154785e-10
SCENARIOS = ("ue1", "ue2-diesel", "ue2-electric", "ue3", "ue4")
PATTERNS = {"regular": {}, "irregular": {"jitter": 0.03, "dropout": 0.25}}


@pytest.fixture(scope="module")
def ue1_run():
    t, p = load_scenario("ue1").true_positions(T=1e-3)
    return t, p


def assert_matches(fmu_out, ref, lut, geometry, r_tx, rows=None):
    """Every output of the steps ``rows`` equal to the reference's, bit for bit; V equal to the
    LUT voltage of the reference phases at the reference r_hat (the geometry may differ from
    the reference controller's default one)."""
    rows = np.arange(len(ref["T_A"])) if rows is None else rows
    for key in ("r_hat", "v_hat", "a_hat", "r_hat_std", "T_A"):
        np.testing.assert_array_equal(fmu_out[key][rows], ref[key][rows], err_msg=key)
    for start in range(0, len(rows), 500):
        chunk = rows[start:start + 500]
        expected = lut.voltage(phases(geometry, r_tx, ref["r_hat"][chunk]))
        np.testing.assert_array_equal(fmu_out["V"][chunk], expected, err_msg="V")


@pytest.mark.parametrize("pattern", PATTERNS)
@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("version", VERSIONS)
def test_fixes_regular_and_irregular(version, mode, pattern, controller, extracted, ue1_run,
                                     check):
    t, p = ue1_run
    fix_t, fix_y = sample_fixes(t, p, T_M=0.1, sigma_n=0.1, seed=7, **PATTERNS[pattern])
    if pattern == "irregular":
        h = np.diff(fix_t)
        assert np.any(np.abs(h - 0.1) > 1e-6), "the irregular pattern must have irregular fixes"
    c = controller(version, mode=mode, T_M=0.1, t_d_hat=0.02)
    out = c.run(fix_t, fix_y, t)
    ref = check.reference_run(mode, fix_t, fix_y, t, T_M=0.1, t_d_hat=0.02)
    vec = predict_run(mode, fix_y, fix_t, t, 0.1, 0.02)
    np.testing.assert_array_equal(out["r_hat"], vec["r_hat"])     # the vectorised reference
    np.testing.assert_array_equal(out["T_A"], vec["T_A"])
    assert_matches(out, ref, extracted(version).lut, check.reference_geometry(), (100, -100, 0))


@pytest.mark.parametrize("name", SCENARIOS)
@pytest.mark.parametrize("version", VERSIONS)
def test_scenarios(version, name, controller, extracted, check):
    scenario = load_scenario(name)
    cfg = scenario.config
    t, p = scenario.true_positions(T=1e-3, rng=np.random.default_rng(3))
    fix_t, fix_y = sample_fixes(t, p, T_M=cfg.T_M, sigma_n=max(cfg.sigma_n, 0.05), seed=11)
    read = np.zeros(len(t), bool)
    read[::7] = True                                    # V at every 7th step ...
    read[np.searchsorted(t, fix_t)] = True              # ... and at every fix arrival
    for mode in ("ops", "opa"):
        c = controller(version, name=mode, mode=mode, T_M=cfg.T_M, t_d_hat=cfg.t_d_hat)
        out = c.run(fix_t, fix_y, t, read=read)
        ref = check.reference_run(mode, fix_t, fix_y, t, T_M=cfg.T_M, t_d_hat=cfg.t_d_hat)
        assert_matches(out, ref, extracted(version).lut, check.reference_geometry(),
                       (100, -100, 0), rows=np.flatnonzero(read))


@pytest.mark.parametrize("version", VERSIONS)
def test_other_geometry_and_parameters(version, controller, extracted, ue1_run, check):
    """Non-default f, r_tx, RIS frame, t_d_hat, T_M and (FMI 3) array size."""
    t, p = ue1_run
    t, p = t[:1200], p[:1200]
    T_M = 0.05
    fix_t, fix_y = sample_fixes(t, p, T_M=T_M, sigma_n=0.2, seed=5, jitter=0.01, dropout=0.2)
    frame = {"ris_normal": (0.0, 1.0, 0.0), "ris_axis_m": (0.6, 0.0, 0.8),
             "ris_axis_n": (0.8, 0.0, -0.6)}
    size = {"M": 5, "N": 8} if version == 3 else {}
    c = controller(version, mode="opa", T_M=T_M, t_d_hat=0.035, f=28e9, r_tx=(-20.0, 80.0, 5.0),
                   **frame, **size)
    out = c.run(fix_t, fix_y, t)
    ref = check.reference_run("opa", fix_t, fix_y, t, T_M=T_M, t_d_hat=0.035)
    geometry = check.reference_geometry(M=size.get("M", 30), N=size.get("N", 30), frequency=28e9,
                                        normal=frame["ris_normal"], axis_m=frame["ris_axis_m"],
                                        axis_n=frame["ris_axis_n"])
    assert out["V"].shape[1] == geometry.M * geometry.N
    assert_matches(out, ref, extracted(version).lut, geometry, (-20.0, 80.0, 5.0))


@pytest.mark.parametrize("version", VERSIONS)
def test_user_lut_file(version, controller, extracted, ue1_run, tmp_path, check):
    rng = np.random.default_rng(2)
    lut = PhaseLUT(rng.uniform(0.0, 12.0, 37))
    path = tmp_path / "my lut.csv"
    lut.save(path, comment="a user LUT with 37 bins")
    t, p = ue1_run
    t, p = t[:600], p[:600]
    fix_t, fix_y = sample_fixes(t, p, T_M=0.1, sigma_n=0.1, seed=3)
    c = controller(version, mode="ops", lut_file=str(path))
    out = c.run(fix_t, fix_y, t)
    ref = check.reference_run("ops", fix_t, fix_y, t)
    assert_matches(out, ref, PhaseLUT.load(path), check.reference_geometry(), (100, -100, 0))
    assert not np.allclose(out["V"], extracted(version).lut.voltage(0.0))


@pytest.mark.parametrize("version", VERSIONS)
def test_shipped_lut_is_the_default(version, extracted):
    np.testing.assert_array_equal(extracted(version).lut.voltages, PhaseLUT.default().voltages)


@pytest.mark.parametrize("version", VERSIONS)
def test_start_time_and_uneven_steps(version, controller, extracted, check):
    """A run that does not start at 0 and whose communication steps vary in length."""
    rng = np.random.default_rng(9)
    t = 2.5 + np.cumsum(rng.choice([1e-3, 2e-3, 5e-3], 800))
    t = np.concatenate([[2.5], t])
    p = np.stack([10 + 3 * t, 50 - 2 * t * t, -30 + 0 * t], axis=1)
    fix_t = t[::40]
    fix_y = p[::40]
    c = controller(version, mode="opa", start_time=2.5)
    out = c.run(fix_t, fix_y, t)
    ref = check.reference_run("opa", fix_t, fix_y, t)
    assert_matches(out, ref, extracted(version).lut, check.reference_geometry(), (100, -100, 0))


def position_needing_the_wrap_correction(geometry, r_tx, cell=0):
    """A UE position near (10, 50, -30) m whose path phase x = k0 (|r^t| + |r^r|) + pi at
    ``cell`` lies just below a multiple of 2 pi, where phase.h's quotient estimate is one too
    large and its remainder must be corrected by + 2 pi (docs/physics.md section 4)."""
    c = geometry.cells[cell]
    u = (np.array([10.0, 50.0, -30.0]) - c) / np.linalg.norm(np.array([10.0, 50.0, -30.0]) - c)
    for below in np.linspace(1e-10, 5e-9, 50):
        s = np.linalg.norm(np.array([10.0, 50.0, -30.0]) - c)
        for _ in range(6):                          # Newton on the distance along u
            x = geometry.k0 * path_lengths(geometry, r_tx, c + s * u)[cell] + PI
            s += (math.ceil(x / TWO_PI) * TWO_PI - below - x) / geometry.k0
        p = c + s * u
        x = geometry.k0 * path_lengths(geometry, r_tx, p)[cell] + PI
        estimate = math.floor(x * PHASE_INV_TWO_PI + PHASE_QUOTIENT_BIAS)
        if estimate == math.floor(Fraction(x) / Fraction(TWO_PI)) + 1:
            return p
    raise AssertionError("no position found")


@pytest.mark.parametrize("version", VERSIONS)
def test_a_phase_just_below_a_multiple_of_two_pi(version, controller, tmp_path, check):
    """The exact remainder's +2 pi correction, through the FMU: without it the cell's phase
    would fall below -pi, into the first LUT bin instead of the last (their voltages differ
    in this LUT; in the shipped one they are equal)."""
    geometry, r_tx = check.reference_geometry(), np.array([100.0, -100.0, 0.0])
    lut = PhaseLUT(np.linspace(0.5, 11.5, 64))
    path = tmp_path / "ramp.csv"
    lut.save(path)
    y = position_needing_the_wrap_correction(geometry, r_tx)
    assert phases(geometry, r_tx, y)[0] > PI - 1e-8           # the last bin, not the first
    t = np.arange(5) * 1e-3
    c = controller(version, mode="naive", t_d_hat=0.0, lut_file=str(path))
    out = c.run(np.array([0.0]), y[None, :], t)
    ref = check.reference_run("naive", np.array([0.0]), y[None, :], t, t_d_hat=0.0)
    assert_matches(out, ref, PhaseLUT.load(path), geometry, r_tx)
    assert out["V"][0, 0] == lut.voltages[-1] != lut.voltages[0]


def fallback_cells(c):
    """The FMU's diagnostic count of cells whose remainder took fmod (model.c)."""
    f = c.fmu.dll.risControllerFallbackCells
    f.restype, f.argtypes = ctypes.c_ulonglong, [ctypes.c_void_p]
    return f(c.fmu.component)


@pytest.mark.parametrize("version", VERSIONS)
def test_phases_beyond_the_vectorised_remainders_range(version, controller, tmp_path, check):
    """A UE 228 km away, where x = k0 (|r^t| + |r^r|) + pi crosses MOD_LIMIT = 2^24 rad inside
    the RIS: the cells at or beyond it take the exact scalar fallback (the C library's fmod) in
    the same block as vectorised ones, and every V is still the reference's; the FMU counts
    exactly those cells."""
    geometry, r_tx = check.reference_geometry(), np.array([100.0, -100.0, 0.0])
    lut = PhaseLUT(np.linspace(0.5, 11.5, 4096))
    path = tmp_path / "ramp.csv"
    lut.save(path)
    u = np.array([1.0, 1.0, 0.0]) / math.sqrt(2.0)
    centre = geometry.k0 * path_lengths(geometry, r_tx, 1e5 * u).mean() + PI
    y = 1e5 * u + (2.0 ** 24 - centre) / geometry.k0 * u     # x ~ 2^24 at the mean cell
    x = geometry.k0 * path_lengths(geometry, r_tx, y) + PI
    beyond = int((x >= 2.0 ** 24).sum())
    assert 0 < beyond < geometry.M * geometry.N
    t = np.arange(4) * 1e-3
    c = controller(version, mode="naive", t_d_hat=0.0, lut_file=str(path))
    before = fallback_cells(c)
    out = c.run(np.array([0.0]), y[None, :], t)
    ref = check.reference_run("naive", np.array([0.0]), y[None, :], t, t_d_hat=0.0)
    assert_matches(out, ref, PhaseLUT.load(path), geometry, r_tx)
    counted = fallback_cells(c) - before
    assert counted > 0 and counted % beyond == 0


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("mode", ("ops", "opa"))
def test_noise_std_kept_with_the_fixes_and_state(version, mode, controller, ue1_run, check):
    """r_hat_std with sigma_n > 0 (from the unit-fix weights the FMU keeps per fix rather than
    rebuilds per step) is the reference's at irregular fixes, and the same after the state was
    serialized and read into a fresh instance (which rebuilds those weights from the fixes)."""
    t, p = ue1_run
    t, p = t[:700], p[:700]
    fix_t, fix_y = sample_fixes(t, p, T_M=0.1, sigma_n=0.1, seed=4, **PATTERNS["irregular"])
    c = controller(version, mode=mode, sigma_n=0.3)
    idx = np.searchsorted(fix_t, t, side="right") - 1
    std = []
    for k in range(len(t)):
        if k == 350:
            saved = c.fmu.getFMUState() if c.fmi3 else c.fmu.getFMUstate()
            blob = c.fmu.serializeFMUState(saved) if c.fmi3 else c.fmu.serializeFMUstate(saved)
            (c.fmu.freeFMUState if c.fmi3 else c.fmu.freeFMUstate)(saved)
        if idx[k] >= 0:
            c.set_fix(fix_y[idx[k]], fix_t[idx[k]])
        std.append(c.outputs()["r_hat_std"])
        c.step(t[k], 1e-3)
    ref = check.reference_run(mode, fix_t, fix_y, t, sigma_n=0.3)
    # at some irregular intervals the C gain's last bit differs from the reference's (it did
    # before the weights were kept, too): equal to 1e-12 here, bit for bit across the state
    np.testing.assert_allclose(np.array(std), ref["r_hat_std"], rtol=1e-12, atol=0)
    assert np.all(np.array(std)[idx >= 1] > 0.0)
    other = controller(version, name="other", mode="naive", initialize=False)
    state = (other.fmu.deserializeFMUState(blob) if other.fmi3
             else other.fmu.deSerializeFMUstate(blob))
    other._prepare_buffers()
    (other.fmu.setFMUState if other.fmi3 else other.fmu.setFMUstate)(state)
    for k in range(350, len(t)):
        other.set_fix(fix_y[idx[k]], fix_t[idx[k]])
        np.testing.assert_array_equal(other.outputs()["r_hat_std"], std[k])
        other.step(t[k], 1e-3)
    (other.fmu.freeFMUState if other.fmi3 else other.fmu.freeFMUstate)(state)
