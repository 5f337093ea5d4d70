"""The Kalman modes of both controller FMUs reproduce the Python reference controller: on the four
scenarios with noisy fixes, regular, irregular (jitter and dropouts) and with bad inputs (a NaN
fix, a fix stamped before the newest, an outlier), r_hat, v_hat, a_hat and r_hat_std agree to
1e-9, T_A, valid and the Warning status exactly, and V by the LUT-boundary rule (docs/fmu.md).
The FMU state carries the whole filter state: a run restored mid-way continues identically."""

import numpy as np
import pytest

from ris_predictive_control.controller.kalman import KALMAN_MODES
from ris_predictive_control.controller.predictor import latest_fix
from ris_predictive_control.controller.ris_controller import RISController
from ris_predictive_control.cosim.scenarios import load_scenario
from ris_predictive_control.plant.localizer import sample_fixes

SCENARIOS = ("ue1", "ue2-diesel", "ue3", "ue4")
PATTERNS = {"regular": {}, "irregular": {"jitter": 0.03, "dropout": 0.25}, "bad": {}}
STEPS = 1200
GATE = 5.0           # m: the outlier gate of the runs
SIGMA_N = 0.2        # m


def scenario_inputs(name, pattern):
    """Per-step inputs (y (K, 3), y_time (K,)) and the step times of a scenario's first STEPS
    control steps, from noisy fixes; ``bad`` injects a NaN fix, a backwards time stamp and an
    outlier, each held for a while."""
    sc = load_scenario(name)
    t, p = sc.true_positions(T=1e-3, rng=np.random.default_rng(3))
    t, p = t[:STEPS], p[:STEPS]
    fix_t, fix_y = sample_fixes(t, p, T_M=sc.config.T_M, sigma_n=SIGMA_N, seed=11,
                                **PATTERNS[pattern])
    idx = latest_fix(fix_t, t)
    y, y_time = fix_y[idx].copy(), fix_t[idx].copy()
    if pattern == "bad":
        y[305:330] = np.nan                                  # not finite
        y_time[520:560] = y_time[520] - 0.05                 # before the newest fix
        y[760:800] = p[760] + np.array([30.0, 0.0, 0.0])     # an outlier, with a new stamp
        y_time[760:800] = t[760]
    return sc.config, t, y, y_time


def python_outputs(mode, cfg, t, y, y_time):
    c = RISController(mode, cfg.T_M, cfg.t_d_hat, sigma_n=SIGMA_N, outlier_gate=GATE)
    out = {key: [] for key in ("r_hat", "v_hat", "a_hat", "r_hat_std", "T_A", "V", "valid",
                               "warning")}
    for k in range(len(t)):
        c.step(t[k], y[k], y_time[k])
        for key in out:
            value = getattr(c, key)
            out[key].append(value is not None if key == "warning" else np.copy(value))
    return {key: np.array(v) for key, v in out.items()}


_cache = {}


def reference(mode, name, pattern):
    key = (mode, name, pattern)
    if key not in _cache:
        cfg, t, y, y_time = scenario_inputs(name, pattern)
        _cache[key] = (cfg, t, y, y_time, python_outputs(mode, cfg, t, y, y_time))
    return _cache[key]


def assert_equivalent(got, ref, extracted, check, version, rows=slice(None)):
    for key in ("r_hat", "v_hat", "a_hat", "r_hat_std"):
        np.testing.assert_allclose(got[key][rows], ref[key][rows], rtol=1e-9, atol=1e-9,
                                   err_msg=key)
    np.testing.assert_array_equal(got["T_A"][rows], ref["T_A"][rows])
    np.testing.assert_array_equal(got["valid"][rows], ref["valid"][rows])
    np.testing.assert_array_equal(got["status"][rows] == 1, ref["warning"][rows])
    check.check_voltages(got["V"][rows], ref["r_hat"][rows], extracted(version).lut,
                         check.reference_geometry(), (100, -100, 0))


@pytest.mark.parametrize("pattern", PATTERNS)
@pytest.mark.parametrize("name", SCENARIOS)
@pytest.mark.parametrize("mode", KALMAN_MODES)
@pytest.mark.parametrize("version", (2, 3))
def test_kalman_modes_match_the_python_reference(version, mode, name, pattern, controller,
                                                 extracted, check):
    cfg, t, y, y_time, ref = reference(mode, name, pattern)
    if pattern == "irregular":
        h = np.diff(np.unique(y_time))
        assert np.any(np.abs(h - cfg.T_M) > 1e-6)
    if pattern == "bad":
        assert ref["warning"].sum() >= 3 and not ref["valid"][305:330].any()
    c = controller(version, mode=mode, T_M=cfg.T_M, t_d_hat=cfg.t_d_hat, sigma_n=SIGMA_N,
                   outlier_gate=GATE)
    got = c.drive(y, y_time, t)
    assert_equivalent(got, ref, extracted, check, version)
    assert np.all(np.isfinite(got["r_hat_std"])) and np.all(got["r_hat_std"] > 0)


@pytest.mark.parametrize("mode", KALMAN_MODES)
@pytest.mark.parametrize("version", (2, 3))
def test_fmu_state_carries_the_whole_filter(version, mode, controller, extracted, check):
    """Get the state after 600 steps, run on, restore it (also serialized) and run again: the
    second pass equals the first and the reference, so every bank member was saved."""
    cfg, t, y, y_time, ref = reference(mode, "ue1", "irregular")
    c = controller(version, mode=mode, T_M=cfg.T_M, t_d_hat=cfg.t_d_hat, sigma_n=SIGMA_N,
                   outlier_gate=GATE)
    c.drive(y[:600], y_time[:600], t[:600])
    state = c.fmu.getFMUState()
    first = c.drive(y[600:], y_time[600:], t[600:])
    c.fmu.setFMUState(state)
    again = c.drive(y[600:], y_time[600:], t[600:])
    serialized = c.fmu.serializeFMUState(state)
    c.fmu.freeFMUState(state)
    restored = c.fmu.deserializeFMUState(serialized)
    c.fmu.setFMUState(restored)
    c.fmu.freeFMUState(restored)
    third = c.drive(y[600:], y_time[600:], t[600:])
    for key in ("r_hat", "r_hat_std", "V"):
        np.testing.assert_array_equal(again[key], first[key])
        np.testing.assert_array_equal(third[key], first[key])
    rest = {key: value[600:] for key, value in ref.items()}
    assert_equivalent(first, rest, extracted, check, version)


@pytest.mark.parametrize("version", (2, 3))
def test_kalman_parameters_are_checked(version, controller):
    """Out-of-range Kalman parameters are refused with the name and the range."""
    c = controller(version, mode="adaptive", initialize=False)
    c.fmu.enterInitializationMode() if c.fmi3 else (c.fmu.setupExperiment(startTime=0.0),
                                                     c.fmu.enterInitializationMode())
    for name, value, expected in (("imm_stay", 1.0, "in (0, 1)"), ("forget", 1.5, "in [0, 1]"),
                                  ("r_floor", 0.0, "> 0"), ("sigma_n", -1.0, ">= 0"),
                                  ("q_scale", float("nan"), ">= 0")):
        with pytest.raises(Exception):
            c.set_real(name, [value])
        assert name in c.errors()[-1] and expected in c.errors()[-1], c.errors()[-1]
