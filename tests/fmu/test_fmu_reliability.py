"""Bad input to the controller FMUs (docs/reliability.md): every case gets an error status or
the documented fallback, a log message in the right category, a ``valid`` output that says so,
and outputs that are never NaN or Inf.

A rejected fix is a dropout: the outputs equal the Python reference run without that fix.
"""

import ctypes
import math
import os
import subprocess
import sys

import numpy as np
import pytest
from fmpy import free
from fmpy.fmi1 import FMICallException

from ris_predictive_control.controller.predictor import ObserverPredictor, predict_run
from ris_predictive_control.cosim.scenarios import load_scenario
from ris_predictive_control.plant.localizer import sample_fixes

VERSIONS = (2, 3)
NAN, INF = float("nan"), float("inf")
T = 1e-3
OK, WARNING, ERROR = 0, 1, 3


def track(K=600):
    """Steps 0 .. K-1 of 1 ms and a fix every 100 steps on a curved path (fix_t, fix_y)."""
    t = np.arange(K) * T
    fix_t = t[::100]
    fix_y = np.stack([10 + 20 * fix_t, 50 - 2 * fix_t ** 2, -30 + 0.5 * fix_t], axis=1)
    return t, fix_t, fix_y


def held(fix_t, fix_y, step_t):
    """The sample-and-hold inputs a localizer gives at each step: (K, 3) and (K,)."""
    idx = np.searchsorted(fix_t, step_t, side="right") - 1
    return fix_y[idx].copy(), fix_t[idx].copy()


def status_of(call):
    """The FMI status of ``call()`` (fmpy raises for Error and Fatal)."""
    try:
        result = call()
    except FMICallException as exc:
        return exc.status
    return result if isinstance(result, int) else OK


def assert_finite(out):
    for key in ("r_hat", "v_hat", "a_hat", "T_A", "V"):
        assert np.all(np.isfinite(out[key])), key


def assert_like_reference(out, ref, rows=slice(None)):
    for key in ("r_hat", "v_hat", "a_hat", "T_A"):
        np.testing.assert_array_equal(out[key][rows], ref[key][rows], err_msg=key)


def controller_at(controller, version, **parameters):
    return controller(version, mode=parameters.pop("mode", "opa"), **parameters)


# valid inputs --------------------------------------------------------------------------------

@pytest.mark.parametrize("pattern", [{}, {"jitter": 0.03, "dropout": 0.3}])
@pytest.mark.parametrize("name", ["ue1", "ue3"])
@pytest.mark.parametrize("version", VERSIONS)
def test_valid_inputs_stay_valid_and_exact(version, name, pattern, controller, check):
    """On the scenarios' fixes (noisy, jittered, dropouts) nothing is rejected or capped: valid
    is true at every step, no warning is logged and the outputs are bit-identical to the
    reference."""
    scenario = load_scenario(name)
    t, p = scenario.true_positions(T=T, rng=np.random.default_rng(1))
    t, p = t[:1500], p[:1500]
    fix_t, fix_y = sample_fixes(t, p, T_M=0.1, sigma_n=0.3, seed=5, **pattern)
    c = controller_at(controller, version)
    out = c.drive(*held(fix_t, fix_y, t), t)
    ref = check.reference_run("opa", fix_t, fix_y, t)
    assert out["valid"].all() and not c.warnings()
    assert (out["status"] == OK).all()
    assert_like_reference(out, ref)


# rejected fixes ------------------------------------------------------------------------------

def bad_fixes(fix_t, fix_y):
    """name -> (y, y_time) that replaces fix 3 (t = 0.3 s), and the warning it logs."""
    y3, t2, t3 = fix_y[3], fix_t[2], fix_t[3]
    return {
        "nan in y": ([NAN, y3[1], y3[2]], t3, "not finite"),
        "inf in y": ([y3[0], y3[1], -INF], t3, "not finite"),
        "nan y_time": (y3, NAN, "not finite"),
        "inf y_time": (y3, INF, "not finite"),
        "y_time repeated, y changed": (y3, t2, "y changed but y_time did not"),
        "y_time backwards": (y3, fix_t[1], "y_time is not after the newest fix's"),
        "y_time in the future": (y3, t3 + 0.05, "y_time is after the FMU's current time"),
        "outlier": (y3 + [2e4, 0.0, 0.0], t3, "farther than outlier_gate"),
        "out of range": ([2e6, y3[1], y3[2]], t3, "exceeds the range"),
        "interval of one ulp": (y3, math.nextafter(t2, INF), "less than 1e-6 T_M after"),
    }


CASES = list(bad_fixes(*track()[1:]))


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("version", VERSIONS)
def test_rejected_fix_is_a_dropout(version, case, controller, check):
    t, fix_t, fix_y = track()
    y, y_time, message = bad_fixes(fix_t, fix_y)[case]
    in_y, in_t = held(fix_t, fix_y, t)
    in_y[300:400], in_t[300:400] = y, y_time            # held for a whole fix period
    c = controller_at(controller, version)
    out = c.drive(in_y, in_t, t)
    keep = np.arange(len(fix_t)) != 3
    ref = check.reference_run("opa", fix_t[keep], fix_y[keep], t)
    assert_finite(out)
    assert_like_reference(out, ref)
    np.testing.assert_array_equal(out["valid"], (t < 0.3) | (t >= 0.4))
    assert [k for k in range(len(t)) if out["status"][k] != OK] == [300]    # warned once
    warnings = c.warnings()
    assert len(warnings) == 1 and message in warnings[0] and "valid = false" in warnings[0]
    assert not c.errors()


@pytest.mark.parametrize("version", VERSIONS)
def test_fix_giving_infinite_estimates_is_rejected(version, controller):
    """With an absurd T_M the divided differences overflow: the fix is rejected."""
    c = controller_at(controller, version, T_M=1e-300, outlier_gate=0.0)
    for k, (y, t) in enumerate((([0.0, 0, 0], 0.0), ([1e6, 0, 0], 1e-290), ([0.0, 0, 0], 2e-290))):
        c.set_fix(y, t)
        o = c.outputs()
        c.step(k * T, T)
    assert_finite(o)
    assert not c.valid() and "would not be finite" in c.warnings()[-1]


@pytest.mark.parametrize("version", VERSIONS)
def test_prediction_beyond_the_range_is_held(version, controller):
    """A valid-looking fix pair 0.1 us apart: the extrapolation leaves +/- 1e6 m and is held."""
    c = controller_at(controller, version, outlier_gate=0.0)
    c.set_fix([0.0, 0.0, 0.0], 0.0)
    before = c.outputs()
    c.set_fix([9e3, 0.0, 0.0], 1e-7)                    # 9 km in 0.1 us, accepted, v = 9e10
    o = c.outputs()
    assert not c.valid() and "outside +/- 1e+06 m" in c.warnings()[-1]
    for key in ("r_hat", "T_A", "V"):
        np.testing.assert_array_equal(o[key], before[key])


@pytest.mark.parametrize("version", VERSIONS)
def test_outlier_gate_is_tunable_and_can_be_off(version, controller, check):
    t, fix_t, fix_y = track()
    jumped = fix_y.copy()
    jumped[3] += [0.0, 8.0, 0.0]                        # 8 m off: far inside the default gate
    in_y, in_t = held(fix_t, jumped, t)
    c = controller_at(controller, version, mode="ops")
    c.set_real("outlier_gate", [5.0])                   # tunable: set in Step Mode
    out = c.drive(in_y, in_t, t)
    keep = np.arange(len(fix_t)) != 3
    assert_like_reference(out, check.reference_run("ops", fix_t[keep], jumped[keep], t))
    assert "7.96 m > outlier_gate = 5 m" in c.warnings()[0]
    off = controller_at(controller, version, mode="ops", name="off", outlier_gate=0.0)
    out = off.drive(in_y, in_t, t)
    assert_like_reference(out, check.reference_run("ops", fix_t, jumped, t))
    assert out["valid"].all()


@pytest.mark.parametrize("version", VERSIONS)
def test_a_real_jump_is_reacquired_after_the_horizon(version, controller, check):
    """A UE that really moved 20 km (beyond outlier_gate) is taken again once the newest
    accepted fix is older than the horizon: the gate applies only within it."""
    t, fix_t, fix_y = track(K=1600)
    moved = fix_y.copy()
    moved[3:] += [2e4, 0.0, 0.0]
    c = controller_at(controller, version)
    out = c.drive(*held(fix_t, moved, t), t)
    assert_finite(out)
    first_back = int(np.argmax(fix_t > fix_t[2] + 1.0))           # fix 13 at 1.3 s
    keep = (np.arange(len(fix_t)) < 3) | (np.arange(len(fix_t)) >= first_back)
    assert_like_reference(out, check.reference_run("opa", fix_t[keep], moved[keep], t))
    assert not out["valid"][300:1300].any() and out["valid"][:300].all()
    assert len([w for w in c.warnings() if "outlier_gate" in w]) == first_back - 3
    assert any("capped at horizon" in w for w in c.warnings())


@pytest.mark.parametrize("version", VERSIONS)
def test_returning_to_the_newest_fix_is_valid_again(version, controller):
    t, fix_t, fix_y = track(K=300)
    in_y, in_t = held(fix_t, fix_y, t)
    in_t[150:160] = NAN                                 # a glitch of 10 steps, then the hold
    c = controller_at(controller, version)
    out = c.drive(in_y, in_t, t)
    np.testing.assert_array_equal(out["valid"], (t < 0.15) | (t >= 0.16))
    assert_finite(out)


# no fix yet ----------------------------------------------------------------------------------

@pytest.mark.parametrize("version", VERSIONS)
def test_no_fix_yet_gives_the_specular_setting(version, controller, extracted):
    """Before the first accepted fix (inputs never set, or the first one rejected) every cell
    holds the voltage of phase 0 and valid is false; the start values are not a fix."""
    c = controller_at(controller, version)
    lut = extracted(version).lut
    for inputs in (None, ([NAN, 0.0, 0.0], 0.0)):
        if inputs:
            c.set_fix(*inputs)
        o = c.outputs()
        assert not c.valid()
        np.testing.assert_array_equal(o["V"], np.full(900, lut.voltage(0.0)))
        assert o["T_A"] == 0.0 and not o["r_hat"].any()
    assert "no fix accepted yet" in c.warnings()[0]
    c.step(0.0, T)
    c.set_fix([10.0, 50.0, -30.0], 0.0)
    assert c.valid() and c.outputs()["T_A"] == pytest.approx(T + 0.02)


# dropouts and the horizon ----------------------------------------------------------------------

@pytest.mark.parametrize("horizon", [1.0, 0.25])
@pytest.mark.parametrize("version", VERSIONS)
def test_long_dropout_caps_the_look_ahead(version, horizon, controller, check):
    """No new fix for 2 s: the look-ahead stops at the horizon, the setting is held and valid is
    false, as in the Python reference with the same horizon."""
    t, fix_t, fix_y = track(K=2300)
    fix_t, fix_y = fix_t[[0, 1, 2, 22]], fix_y[[0, 1, 2, 22]]          # nothing from 0.3 to 2.2 s
    c = controller_at(controller, version)
    if horizon != 1.0:
        c.set_real("horizon", [horizon])                # tunable
    out = c.drive(*held(fix_t, fix_y, t), t)
    ref = check.reference_run("opa", fix_t, fix_y, t, horizon=horizon)
    assert_like_reference(out, ref)
    capped = (t - 0.2) + 0.02 > horizon
    capped[2200:] = False
    np.testing.assert_array_equal(out["valid"], ~capped)
    assert out["T_A"].max() == horizon
    first = int(np.argmax(capped))
    assert (out["r_hat"][first:2200] == out["r_hat"][first]).all()     # held
    assert out["status"][first] == WARNING and (out["status"][first + 1:] == OK).all()
    assert len([w for w in c.warnings() if "capped at horizon" in w]) == 1


def test_python_reference_caps_like_the_fmu():
    """The mirror in controller/predictor.py: step-by-step and vectorised agree bit for bit."""
    t, fix_t, fix_y = track(K=2300)
    fix_t, fix_y = fix_t[[0, 1, 2, 22]], fix_y[[0, 1, 2, 22]]
    for horizon in (0.25, 1.0, INF):
        run = predict_run("opa", fix_y, fix_t, t, 0.1, 0.02, horizon=horizon)
        op = ObserverPredictor("opa", 0.1, 0.02, horizon=horizon)
        step = []
        for k, tk in enumerate(t):
            if run["fix"][k] != (run["fix"][k - 1] if k else -1):
                op.update(fix_y[run["fix"][k]], fix_t[run["fix"][k]])
            step.append(op.predict(tk))
        np.testing.assert_array_equal(run["r_hat"], np.array(step))
        assert run["T_A"].max() == min(horizon, t[2199] - 0.2 + 0.02)
    for bad in (0.0, -1.0, NAN):
        with pytest.raises(ValueError, match="horizon"):
            ObserverPredictor("opa", 0.1, 0.02, horizon=bad)


# communication steps -------------------------------------------------------------------------

def fmu_time(c):
    if c.fmi3:
        return c.fmu.getFloat64([0], 1)[0]
    value = ctypes.c_double()
    c.fmu.fmi2GetRealStatus(c.fmu.component, 2, ctypes.byref(value))      # LastSuccessfulTime
    return value.value


@pytest.mark.parametrize("version", VERSIONS)
def test_any_positive_step_size_keeps_the_outputs_finite(version, controller, check):
    rng = np.random.default_rng(4)
    h = np.concatenate([rng.choice([1e-9, 1e-4, 1e-3, 7e-3, 0.05], 300), [5.0, 1e-3]])
    t = np.concatenate([[0.0], np.cumsum(h)])
    fix_t = t[::25]
    fix_y = np.stack([10 + 3 * fix_t, 50 - fix_t, -30 + 0 * fix_t], axis=1)
    c = controller_at(controller, version)
    out = c.drive(*held(fix_t, fix_y, t), t)
    assert_finite(out)
    assert_like_reference(out, check.reference_run("opa", fix_t, fix_y, t))
    assert not out["valid"][-2] and out["T_A"][-2] == 1.0           # after the 5 s step
    now = fmu_time(c)
    assert status_of(lambda: c.step(now, 1e-300)) == OK and fmu_time(c) == now   # below 1 ulp


@pytest.mark.parametrize("version", VERSIONS)
def test_bad_steps_are_errors_and_change_nothing(version, controller):
    c = controller_at(controller, version)
    c.set_fix([10.0, 50.0, -30.0], 0.0)
    c.step(0.0, T)
    before = c.outputs()
    for t, h, message in ((T, 0.0, "must be positive and finite"),
                          (T, -T, "must be positive and finite"),
                          (T, NAN, "must be positive and finite"),
                          (T, INF, "must be positive and finite"),
                          (2 * T, T, "Expected currentCommunicationPoint = 0.001"),
                          (0.0, T, "Expected currentCommunicationPoint"),
                          (NAN, T, "Expected currentCommunicationPoint")):
        assert status_of(lambda: c.step(t, h)) == ERROR
        assert message in c.errors()[-1], (t, h, c.errors()[-1])
        assert fmu_time(c) == T
        after = c.outputs()
        for key in before:
            np.testing.assert_array_equal(after[key], before[key])
    c.step(T, T)                                        # the right call still works
    assert fmu_time(c) == 2 * T and c.valid()


@pytest.mark.parametrize("version", VERSIONS)
def test_step_that_would_overflow_the_time(version, controller):
    c = controller_at(controller, version, start_time=1.7e308)
    c.set_fix([10.0, 50.0, -30.0], 1.7e308)
    assert status_of(lambda: c.step(1.7e308, 1.7e308)) == ERROR
    assert "not finite" in c.errors()[-1]
    c.step(1.7e308, 1e300)
    assert_finite(c.outputs())


# parameters out of range -----------------------------------------------------------------------

TUNABLE = [("t_d_hat", -0.01, "finite and >= 0"), ("t_d_hat", NAN, "finite and >= 0"),
           ("horizon", 0.0, "finite and > 0"), ("horizon", -1.0, "finite and > 0"),
           ("horizon", INF, "finite and > 0"), ("outlier_gate", -1.0, "finite and >= 0"),
           ("outlier_gate", NAN, "finite and >= 0")]


@pytest.mark.parametrize("name, value, message", TUNABLE)
@pytest.mark.parametrize("version", VERSIONS)
def test_tunable_parameter_out_of_range_is_an_error(version, name, value, message, controller):
    c = controller_at(controller, version)
    old = c.get_real(name, 1)
    with pytest.raises(FMICallException):
        c.set_real(name, [value])
    assert f"{name} (value reference" in c.errors()[-1] and message in c.errors()[-1]
    np.testing.assert_array_equal(c.get_real(name, 1), old)        # unchanged


FIXED = [({"f": 1e16}, "f must be a positive frequency up to 1e+15 Hz"),
         ({"f": -1.0}, "f must be a positive frequency"),
         ({"r_tx": (2e6, 0.0, 0.0)}, "r_tx must have coordinates within +/- 1e+06 m"),
         ({"T_M": 0.0}, "T_M must be a positive number")]


@pytest.mark.parametrize("parameters, message", FIXED)
@pytest.mark.parametrize("version", VERSIONS)
def test_fixed_parameter_out_of_range_fails_initialisation(version, parameters, message,
                                                           controller):
    c = controller(version, initialize=False, **parameters)
    with pytest.raises(FMICallException, match="ExitInitializationMode"):
        c.initialize()
    assert message in " ".join(c.errors())


@pytest.mark.parametrize("version", VERSIONS)
def test_horizon_shorter_than_T_M_is_a_warning(version, controller):
    c = controller(version, initialize=False, horizon=0.05)
    c.initialize()                                      # Warning: fmpy does not raise
    assert any("horizon = 0.05 s is shorter than T_M = 0.1 s" in w for w in c.warnings())


# NULL arguments ------------------------------------------------------------------------------

def library(x):
    folder = "linux64" if x.version == 2 else "x86_64-linux"
    return ctypes.CDLL(f"{x.dir}/binaries/{folder}/RISController.so")


def test_fmi2_null_arguments(controller):
    """NULL where FMI 2 allows it is accepted; elsewhere it is an error, never a crash."""
    c = controller_at(controller, 2)
    lib, comp = library(c.x), ctypes.c_void_p(c.fmu.component)
    lib.fmi2DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    lib.fmi2GetRealStatus.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_void_p]
    null, one = None, ctypes.c_size_t(1)
    state = ctypes.c_void_p()
    assert lib.fmi2GetReal(comp, null, ctypes.c_size_t(0), null) == OK
    assert lib.fmi2SetReal(comp, null, ctypes.c_size_t(0), null) == OK
    assert lib.fmi2SetDebugLogging(comp, 1, ctypes.c_size_t(0), null) == OK
    assert lib.fmi2FreeFMUstate(comp, ctypes.byref(state)) == OK          # *FMUstate NULL
    assert lib.fmi2FreeFMUstate(comp, null) == OK
    for call in (lambda: lib.fmi2GetReal(comp, null, one, null),
                 lambda: lib.fmi2GetBoolean(comp, null, one, null),
                 lambda: lib.fmi2SetString(comp, null, one, null),
                 lambda: lib.fmi2SetDebugLogging(comp, 1, one, null),
                 lambda: lib.fmi2GetFMUstate(comp, null),
                 lambda: lib.fmi2SetFMUstate(comp, null),
                 lambda: lib.fmi2SerializedFMUstateSize(comp, null, null),
                 lambda: lib.fmi2SerializeFMUstate(comp, null, null, ctypes.c_size_t(0)),
                 lambda: lib.fmi2DeSerializeFMUstate(comp, null, ctypes.c_size_t(0), null),
                 lambda: lib.fmi2DoStep(null, 0.0, T, 1),
                 lambda: lib.fmi2Terminate(null)):
        assert call() == ERROR
    assert lib.fmi2GetRealStatus(comp, 2, null) == 2                       # Discard
    lut = ctypes.c_char_p(None)
    vr = ctypes.c_uint(7)
    c.fmu.reset()
    assert lib.fmi2SetString(comp, ctypes.byref(vr), one, ctypes.byref(lut)) == OK   # -> ""
    lib.fmi2FreeInstance(null)
    lib.fmi2Instantiate.restype = ctypes.c_void_p
    assert lib.fmi2Instantiate(null, 1, c.x.md.guid.encode(), null, null, 0, 0) is None


def test_fmi3_null_arguments(controller):
    c = controller_at(controller, 3)
    lib, comp = library(c.x), ctypes.c_void_p(c.fmu.component)
    lib.fmi3DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_bool,
                               ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p,
                               ctypes.c_void_p]
    null, zero, one = None, ctypes.c_size_t(0), ctypes.c_size_t(1)
    assert lib.fmi3GetFloat64(comp, null, zero, null, zero) == OK
    assert lib.fmi3GetBoolean(comp, null, zero, null, zero) == OK
    assert lib.fmi3FreeFMUState(comp, null) == OK
    for call in (lambda: lib.fmi3GetFloat64(comp, null, one, null, one),
                 lambda: lib.fmi3SetBoolean(comp, null, one, null, one),
                 lambda: lib.fmi3DoStep(comp, 0.0, T, True, null, null, null, null),
                 lambda: lib.fmi3GetFMUState(comp, null),
                 lambda: lib.fmi3SetFMUState(comp, null),
                 lambda: lib.fmi3SerializedFMUStateSize(comp, null, null),
                 lambda: lib.fmi3DeserializeFMUState(comp, null, zero, null),
                 lambda: lib.fmi3DoStep(null, 0.0, T, True, null, null, null, null)):
        assert call() == ERROR
    lib.fmi3FreeInstance(null)
    lib.fmi3InstantiateCoSimulation.restype = ctypes.c_void_p
    lib.fmi3InstantiateCoSimulation.argtypes = [ctypes.c_char_p] * 3 + [ctypes.c_bool] * 4 \
        + [ctypes.c_void_p, ctypes.c_size_t] + [ctypes.c_void_p] * 3
    token = c.x.md.guid.encode()
    # NULL resource path, environment and logger are allowed; the LUT must then be given
    instance = lib.fmi3InstantiateCoSimulation(b"bare", token, null, 0, 0, 0, 0, null, 0, null,
                                               null, null)
    assert instance
    lib.fmi3EnterInitializationMode.argtypes = [ctypes.c_void_p, ctypes.c_bool, ctypes.c_double,
                                                ctypes.c_double, ctypes.c_bool, ctypes.c_double]
    assert lib.fmi3EnterInitializationMode(instance, 0, 0.0, 0.0, 0, 0.0) == OK
    assert lib.fmi3ExitInitializationMode(ctypes.c_void_p(instance)) == ERROR   # no LUT
    lib.fmi3FreeInstance(ctypes.c_void_p(instance))
    assert lib.fmi3InstantiateCoSimulation(null, token, null, 0, 0, 0, 0, null, 0, null, null,
                                           null) is None


# a freed or foreign instance ----------------------------------------------------------------

UNDER_ASAN = "libasan" in os.environ.get("LD_PRELOAD", "")
FREED = 0x44454144       # "DEAD": cosimulation.c writes it over a freed instance's magic


def refused_calls(lib, version, instance):
    """Statuses of calls with ``instance`` that a live instance in Step Mode would take."""
    p, one, zero = ctypes.c_void_p(instance), ctypes.c_size_t(1), ctypes.c_size_t(0)
    vr, value, state = ctypes.c_uint(2), ctypes.c_double(0.02), ctypes.c_void_p()
    ref = ctypes.byref
    if version == 2:
        lib.fmi2DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double,
                                   ctypes.c_int]
        return {"DoStep": lib.fmi2DoStep(p, 0.0, T, 1),
                "GetReal": lib.fmi2GetReal(p, ref(vr), one, ref(value)),
                "SetReal": lib.fmi2SetReal(p, ref(vr), one, ref(value)),
                "Terminate": lib.fmi2Terminate(p), "Reset": lib.fmi2Reset(p),
                "SetDebugLogging": lib.fmi2SetDebugLogging(p, 1, zero, None),
                "GetFMUstate": lib.fmi2GetFMUstate(p, ref(state)),
                "EnterEventMode": lib.fmi2EnterEventMode(p)}
    flags = [ctypes.c_bool() for _ in range(3)]
    lib.fmi3DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_bool,
                               ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p,
                               ctypes.c_void_p]
    return {"DoStep": lib.fmi3DoStep(p, 0.0, T, True, *map(ref, flags), ref(value)),
            "GetFloat64": lib.fmi3GetFloat64(p, ref(vr), one, ref(value), one),
            "SetFloat64": lib.fmi3SetFloat64(p, ref(vr), one, ref(value), one),
            "Terminate": lib.fmi3Terminate(p), "Reset": lib.fmi3Reset(p),
            "SetDebugLogging": lib.fmi3SetDebugLogging(p, True, zero, None),
            "GetFMUState": lib.fmi3GetFMUState(p, ref(state)),
            "EnterEventMode": lib.fmi3EnterEventMode(p)}


def free_instance(lib, version, instance):
    (lib.fmi2FreeInstance if version == 2 else lib.fmi3FreeInstance)(ctypes.c_void_p(instance))


@pytest.mark.parametrize("version", VERSIONS)
def test_a_foreign_instance_is_refused(version, controller):
    """A pointer that was never an instance (zeroed memory, an FMU state) gets Error from every
    call, and freeing it does nothing; the live instance beside it is not disturbed."""
    c = controller_at(controller, version)
    lib = library(c.x)
    foreign = (ctypes.c_uint64 * 8192)()                  # all zero, larger than an instance
    state = c.fmu.getFMUstate() if version == 2 else c.fmu.getFMUState()
    logged = len(c.messages)
    for instance in (ctypes.addressof(foreign), state.value):
        statuses = refused_calls(lib, version, instance)
        assert set(statuses.values()) == {ERROR}, statuses
        free_instance(lib, version, instance)
    assert not any(foreign)
    assert len(c.messages) == logged                      # no logger to be found: no message
    (c.fmu.freeFMUstate if version == 2 else c.fmu.freeFMUState)(state)
    c.set_fix([10.0, 50.0, -30.0], 0.0)
    assert np.all(np.isfinite(c.outputs()["V"])) and c.valid()


def test_fmi2_double_free_and_use_after_free_are_refused(extracted, check):
    """FMI 2: freeing an instance twice, or stepping it after the free, is refused (Error, the
    free a no-op) instead of a crash. The memory callbacks keep the freed blocks until the end,
    so the FMU's look at the freed instance reads memory this process still owns (no undefined
    behaviour in the test; it also runs under ASan)."""

    class Quarantined(check.Controller):
        def __init__(self, *args, **kwargs):
            self.kept = []
            super().__init__(*args, **kwargs)

        def _free(self, pointer):
            if pointer is not None:
                self.bad_frees += pointer not in self.blocks
                self.blocks.discard(pointer)
                self.kept.append(pointer)

    c = Quarantined(extracted(2), mode="opa")
    try:
        c.set_fix([10.0, 50.0, -30.0], 0.0)
        c.outputs()
        c.step(0.0, T)                                    # in use, in Step Mode
        lib, instance = library(c.x), c.fmu.component
        free_instance(lib, 2, instance)
        kept, logged = len(c.kept), len(c.messages)
        assert not c.blocks and not c.bad_frees           # every block given back, once
        assert ctypes.c_uint32.from_address(instance).value == FREED
        statuses = refused_calls(lib, 2, instance)
        free_instance(lib, 2, instance)                   # the second free
        assert set(statuses.values()) == {ERROR}, statuses
        assert len(c.kept) == kept and not c.bad_frees    # nothing given back twice
        assert len(c.messages) == logged
    finally:
        c.freed = True
        c.fmu.freeLibrary()
        for pointer in c.kept:
            free(pointer)


FMI3_USE_AFTER_FREE = """
import ctypes, sys
lib = ctypes.CDLL(sys.argv[1])
LOG = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p)
messages = []
log = LOG(lambda env, status, category, message: messages.append(message))
lib.fmi3InstantiateCoSimulation.restype = ctypes.c_void_p
lib.fmi3InstantiateCoSimulation.argtypes = [ctypes.c_char_p] * 3 + [ctypes.c_bool] * 4 + [
    ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p, LOG, ctypes.c_void_p]
lib.fmi3EnterInitializationMode.argtypes = [ctypes.c_void_p, ctypes.c_bool, ctypes.c_double,
                                            ctypes.c_double, ctypes.c_bool, ctypes.c_double]
lib.fmi3DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_bool,
                           ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
flags, last = (ctypes.c_bool * 3)(), ctypes.c_double()
def step(p):
    return lib.fmi3DoStep(p, 0.0, 1e-3, True, ctypes.byref(flags, 0), ctypes.byref(flags, 1),
                          ctypes.byref(flags, 2), ctypes.byref(last))
def instantiate(name):
    p = ctypes.c_void_p(lib.fmi3InstantiateCoSimulation(
        name, sys.argv[2].encode(), sys.argv[3].encode(), 0, 1, 0, 0, None, 0, None, log, None))
    lib.fmi3EnterInitializationMode(p, 0, 0.0, 0.0, 0, 0.0)
    assert lib.fmi3ExitInitializationMode(p) == 0
    return p
freed = instantiate(b"freed")
kept = instantiate(b"kept")     # a live block after it: the freed one is not the heap's top
assert step(freed) == 0
lib.fmi3FreeInstance(freed)
logged = len(messages)
lib.fmi3FreeInstance(freed)
statuses = [step(freed), lib.fmi3Reset(freed), lib.fmi3Terminate(freed)]
print("statuses after the free:", statuses, "messages:", len(messages) - logged)
assert step(kept) == 0
lib.fmi3FreeInstance(kept)
"""


@pytest.mark.skipif(UNDER_ASAN, reason="a real use after free, which ASan rightly reports: "
                    "the plain build only")
def test_fmi3_double_free_and_use_after_free_survive(extracted):
    """FMI 3 (the FMU's own calloc / free): a second free and calls after the free are refused
    and the process lives on - best effort, as long as the allocator keeps the freed block
    mapped, which glibc does for an instance's size. In a child process, so that a crash fails
    this test only."""
    x = extracted(3)
    binary = f"{x.dir}/binaries/x86_64-linux/RISController.so"
    result = subprocess.run([sys.executable, "-c", FMI3_USE_AFTER_FREE, binary, x.md.guid,
                             f"{x.dir}/resources/"], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "statuses after the free: [3, 3, 3] messages: 0" in result.stdout, result.stdout


# the valid output ----------------------------------------------------------------------------

@pytest.mark.parametrize("version", VERSIONS)
def test_valid_is_a_boolean_output_that_cannot_be_set(version, controller):
    c = controller_at(controller, version)
    var = c.x.vars["valid"]
    assert (var.type, var.causality, var.variability) == ("Boolean", "output", "discrete")
    set_bool = c.fmu.setBoolean
    with pytest.raises(FMICallException):
        set_bool(c.x.refs("valid"), [True])
    assert "valid is an output" in c.errors()[-1]
    with pytest.raises(FMICallException):
        set_bool([99], [True])
    assert "unknown value reference 99" in c.errors()[-1]
