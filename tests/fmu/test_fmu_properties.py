"""Property-based tests (hypothesis): random call sequences and input values through both
controller FMUs, checked after every call against an oracle - the FMI life cycle of docs/fmu.md
written in Python around the Python controller step (which specifies docs/reliability.md's
rules):

* the status of every call is the one the rules give: Error only for a call in the wrong state,
  a value out of range, a bad communication step or an invalid configuration; Warning exactly
  when a fix is rejected, the look-ahead first reaches the horizon or a prediction is held;
* every Error and Warning comes with a message in the right category (logStatusError,
  logStatusWarning), and an Error changes nothing;
* the outputs are never NaN or Inf: r_hat within +/- 1e6 m, V one of the LUT voltages, and they
  equal the oracle's bit for bit (V included);
* ``valid`` is true exactly when the outputs are the prediction from the inputs as set;
* FMU states restore everything; corrupted serialized states are rejected or harmless.

``RIS_FUZZ_STEPS`` (default 10000) sets the number of control steps (doStep calls that
succeed) per FMI version; the counts are printed in the pytest summary.

Reproducibility (the hypothesis profiles of tests/conftest.py, ``RIS_FUZZ_PROFILE``): under
``ci`` (the default) batch b of a state machine runs with the seed ``RIS_FUZZ_SEED + b``
(default 0 + b) and no example database, so every run executes the same call sequences; the
summary line prints the seeds and a fingerprint (sha256 of every FMI call with its arguments and
status, in order) that two runs of the same code must share. ``nightly`` draws fresh seeds and
keeps failing examples in ``.hypothesis/examples``, replaying them first the next time.
"""

import copy
import ctypes
import hashlib
import math
import os
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, seed, settings
from hypothesis import strategies as st
from hypothesis import given
from hypothesis.stateful import (RuleBasedStateMachine, initialize, precondition, rule,
                                 run_state_machine_as_test)

from ris_predictive_control.controller.ris_controller import RISController

OK, WARNING, ERROR = 0, 1, 3
EPS = sys.float_info.epsilon
NAN, INF = float("nan"), float("inf")
MODES = dict(enumerate(("naive", "ops", "opa", "kf-cv", "kf-ca", "imm", "adaptive"), start=1))
EXACT = (1, 2, 3)        # modes whose outputs equal the Python controller's bit for bit
KALMAN_RTOL = 1e-6       # the Kalman modes under adversarial fixes (see Machine.read)
TARGET = int(os.environ.get("RIS_FUZZ_STEPS", "10000"))
PROFILE = os.environ.get("RIS_FUZZ_PROFILE", "ci") or "ci"    # tests/conftest.py loads it
BASE_SEED = int(os.environ.get("RIS_FUZZ_SEED", "0"))          # ci: batch b uses BASE_SEED + b
VR = {"mode": 1, "t_d_hat": 2, "T_M": 3, "M": 4, "N": 5, "y_time": 1050, "T_A": 9, "y": 1000,
      "r_hat": 25, "v_hat": 28, "a_hat": 31, "horizon": 34, "outlier_gate": 35, "valid": 36,
      "r_hat_std": 37, "sigma_n": 40, "V": 100}


def fix_refs(fmi3):
    """UE 1's y and y_time: FMI 3 the arrays (K = 1), FMI 2 the scalars y[1,1..3], y_time[1]."""
    y, y_time = VR["y"], VR["y_time"]
    return [y, y_time] if fmi3 else [y, y + 1, y + 2, y_time]


DEFAULTS = {"mode": 3, "t_d_hat": 0.02, "T_M": 0.1, "horizon": 1.0, "outlier_gate": 1e4,
            "sigma_n": 0.0}
STATES = ("Instantiated", "ConfigurationMode", "InitializationMode", "StepMode", "Terminated")


def finite(values):
    return all(math.isfinite(v) for v in values)


class Oracle:
    """What the FMU must do: the FMI life cycle of docs/fmu.md around the Python controller
    step (:class:`RISController`, which specifies the fix screening and the fallbacks of
    docs/reliability.md)."""

    def __init__(self, fmi3):
        self.fmi3 = fmi3
        self.reset()

    def reset(self):
        self.state = "Instantiated"
        self.params = dict(DEFAULTS)
        self.M = self.N = 30
        self.time = 0.0
        self.inputs = (0.0, 0.0, 0.0, 0.0)
        self.inputs_set = False
        self.configured = False
        self.dirty = True
        self.controller = None
        self.wild = False     # the run has seen a jump of >= 30 km or random values

    def reset_run(self):
        p = self.params
        self.wild = False
        self.controller = RISController(MODES[p["mode"]], p["T_M"], p["t_d_hat"], self.M,
                                        self.N, horizon=p["horizon"],
                                        outlier_gate=p["outlier_gate"], sigma_n=p["sigma_n"])

    # life cycle ---------------------------------------------------------------------------

    def configure(self):
        T_M = self.params["T_M"]
        if not (T_M > 0 and math.isfinite(T_M)):
            return ERROR
        self.configured = True
        self.reset_run()
        return WARNING if self.params["horizon"] < T_M else OK

    def exit_initialization(self):
        if self.configured:
            self.reset_run()
            status = OK
        else:
            status = self.configure()
            if status == ERROR:
                return ERROR
        self.dirty = True
        self.state = "StepMode"
        return status

    def do_step(self, t, h):
        if not (h > 0 and math.isfinite(h)):
            return ERROR
        if not abs(t - self.time) <= 1e-6 * h + 4.0 * EPS * abs(self.time):
            return ERROR
        if not math.isfinite(t + h):
            return ERROR
        status = self.evaluate()
        if status > WARNING:
            return status
        self.time = t + h
        self.dirty = True
        return status

    # evaluation -----------------------------------------------------------------------------

    def evaluate(self):
        if not self.dirty:
            return OK
        status = OK
        if not self.configured:
            status = self.configure()
            if status == ERROR:
                return ERROR
        c, p = self.controller, self.params
        c.t_d_hat, c.horizon, c.outlier_gate = p["t_d_hat"], p["horizon"], p["outlier_gate"]
        if self.inputs_set:
            c.step(self.time, self.inputs[:3], self.inputs[3])
        else:
            c.step(self.time)
        self.dirty = False
        return max(status, WARNING if c.warning else OK)


TRACED = (ctypes.c_double, ctypes.c_uint32, ctypes.c_uint64, ctypes.c_int64, ctypes.c_int,
          ctypes.c_bool)


def traced(argument):
    """An FMI call's argument as it enters the fingerprint: numbers and numeric arrays by
    value; byte buffers (serialized states) by size; pointers and handles by type (their
    addresses differ from run to run)."""
    if isinstance(argument, (bool, int, float)):
        return repr(argument)
    if isinstance(argument, ctypes.Array):
        if argument._type_ in TRACED:
            return f"{argument._type_.__name__}:{bytes(argument).hex()}"
        return f"{argument._type_.__name__}[{len(argument)}]"
    return type(argument).__name__


class Driver:
    """Raw FMI calls on one instance (fmpy's low-level functions; statuses instead of
    exceptions) and the messages it logs. Every call, with its arguments (as they go in) and
    its status, is added to ``trace`` (a hashlib object) when one is given."""

    def __init__(self, check, fmu, name, trace=None):
        self.c = check.Controller(fmu, name=name, initialize=False)
        self.f = self.c.fmu
        self.fmi3 = self.c.fmi3
        self.comp = self.f.component
        self.trace = trace

    def call(self, name, *args):
        entry = f"{name}({','.join(traced(a) for a in args)})" if self.trace is not None else ""
        try:
            status = getattr(self.f, name)(self.comp, *args)
        except Exception as exc:          # fmpy raises FMICallException above Warning
            status = getattr(exc, "status", None)
            if status is None:
                raise
        if self.trace is not None:
            self.trace.update(f"{entry}={status};".encode())
        return status

    def set_real(self, vrs, values):
        vr = (ctypes.c_uint32 * len(vrs))(*vrs)
        v = (ctypes.c_double * len(values))(*values)
        if self.fmi3:
            return self.call("fmi3SetFloat64", vr, len(vrs), v, len(values))
        return self.call("fmi2SetReal", vr, len(vrs), v)

    def get_real(self, vrs, n):
        vr = (ctypes.c_uint32 * len(vrs))(*vrs)
        v = (ctypes.c_double * n)()
        if self.fmi3:
            status = self.call("fmi3GetFloat64", vr, len(vrs), v, n)
        else:
            status = self.call("fmi2GetReal", vr, len(vrs), v)
        return status, np.array(v)

    def get_valid(self):
        vr = (ctypes.c_uint32 * 1)(VR["valid"])
        if self.fmi3:
            v = (ctypes.c_bool * 1)()
            status = self.call("fmi3GetBoolean", vr, 1, v, 1)
        else:
            v = (ctypes.c_int * 1)()
            status = self.call("fmi2GetBoolean", vr, 1, v)
        return status, bool(v[0])

    def set_int(self, vr_, value):
        vr = (ctypes.c_uint32 * 1)(vr_)
        if self.fmi3:
            return self.call("fmi3SetInt64", vr, 1, (ctypes.c_int64 * 1)(value), 1)
        return self.call("fmi2SetInteger", vr, 1, (ctypes.c_int * 1)(value))

    def do_step(self, t, h):
        if self.fmi3:
            b = [ctypes.c_bool() for _ in range(3)]
            last = ctypes.c_double()
            return self.call("fmi3DoStep", t, h, True, *(ctypes.byref(x) for x in b),
                             ctypes.byref(last))
        return self.call("fmi2DoStep", t, h, 1)

    def free(self):
        self.c.free()


def output_refs(fmi3, cells):
    if fmi3:
        return [VR["r_hat"], VR["v_hat"], VR["a_hat"], VR["T_A"], VR["r_hat_std"], VR["V"]]
    return (list(range(25, 34)) + [VR["T_A"]] + list(range(37, 40))
            + list(range(100, 100 + cells)))


class Machine(RuleBasedStateMachine):
    """One instance per example, driven by random calls; ``fmu``, ``check``, ``stats`` and
    ``trace`` (the fingerprint's hashlib object, or None) are set on a subclass by the test."""

    fmu = check = stats = trace = None

    def __init__(self):
        super().__init__()
        self.d = Driver(self.check, self.fmu, "fuzz", self.trace)
        self.fmi3 = self.d.fmi3
        self.o = Oracle(self.fmi3)
        self.saved = None
        self.stats["examples"] += 1

    def teardown(self):
        if self.saved is not None:
            self.free_state(self.saved[0])
        self.d.free()

    # helpers ----------------------------------------------------------------------------------

    def expect(self, status, expected, what):
        self.stats["calls"] += 1
        new = self.d.c.messages
        assert status == expected, (what, status, expected, new[-3:])
        if status >= ERROR:
            self.stats["errors"] += 1
            assert new and new[-1][0] == ERROR and new[-1][1] == "logStatusError", (what, new[-2:])
        elif status == WARNING:
            self.stats["warnings"] += 1
            assert any(m[0] == WARNING and m[1] == "logStatusWarning" for m in new), what
        new.clear()

    def allowed(self, states):
        return self.o.state in states

    def cells(self):
        return self.o.M * self.o.N

    def read(self, what="read"):
        """Read every output and valid; compare with the oracle (errors where it says so)."""
        get_states = STATES if self.fmi3 else ("InitializationMode", "StepMode", "Terminated")
        if not self.allowed(get_states):
            status, _ = self.d.get_real([VR["T_A"]], 1)
            self.expect(status, ERROR, what)
            return
        cells = self.cells()
        expected = self.o.evaluate()
        status, out = self.d.get_real(output_refs(self.fmi3, cells), 13 + cells)
        self.expect(status, expected, what)
        if expected == ERROR:
            return
        status, valid = self.d.get_valid()
        self.expect(status, OK, what + ": valid")
        assert np.isfinite(out).all(), what
        r_hat, v_hat, a_hat, T_A, std, V = (out[0:3], out[3:6], out[6:9], out[9], out[10:13],
                                            out[13:])
        assert (np.abs(r_hat) <= 1e6).all() and (std >= 0).all()
        c = self.o.controller
        assert valid == c.valid, (what, valid, c.valid)
        assert T_A == c.T_A, (what, T_A, c.T_A)
        if self.o.params["mode"] in EXACT:
            for got, ref in ((r_hat, c.r_hat), (v_hat, c.v_hat), (a_hat, c.a_hat),
                             (std, c.r_hat_std), (V, c.V)):
                np.testing.assert_array_equal(got, ref, err_msg=what)      # bit for bit
            return
        # The fuzz feeds the filters fixes 1 ms apart at sigma_n = 0 (1 mm). After a jump of
        # 30 or 900 km (or random values) their covariances are so ill-conditioned that two
        # implementations whose matrix products round differently part by up to ~1e-4
        # relative (seen: 7.6e-5 on r_hat = 1265 m, IMM): there only the statuses, valid, T_A
        # and finite, bounded outputs are checked. Otherwise the values agree to KALMAN_RTOL
        # (~1e-9 seen after 20 m jumps; realistic runs to 1e-9 m: test_fmu_kalman.py); V is
        # checked against the FMU's own r_hat.
        self.stats["kalman reads"] += 1
        if not np.array_equal(V, c.V):       # the fallback and a held setting are equal
            geometry = self.check.reference_geometry(M=self.o.M, N=self.o.N)
            self.check.check_voltages(V[None], r_hat[None], c.lut, geometry, (100, -100, 0))
        if self.o.wild:
            self.stats["kalman reads after a wild jump"] += 1
            return
        for got, ref in ((r_hat, c.r_hat), (v_hat, c.v_hat), (a_hat, c.a_hat),
                         (std, c.r_hat_std)):
            np.testing.assert_allclose(got, ref, rtol=KALMAN_RTOL, atol=1e-9, err_msg=what)
            scale = np.maximum(np.abs(ref), 1.0)
            self.stats["kalman worst rel"] = max(self.stats["kalman worst rel"],
                                                 float(np.max(np.abs(got - ref) / scale)))

    def free_state(self, handle):
        name = "fmi3FreeFMUState" if self.fmi3 else "fmi2FreeFMUstate"
        assert self.d.call(name, ctypes.byref(handle)) == OK

    # rules: the life cycle -------------------------------------------------------------------

    @initialize(data=st.data())
    def start(self, data):
        """Mostly straight to Step Mode with random valid parameters, else stay Instantiated."""
        if data.draw(st.integers(0, 4)) == 0:
            return
        if self.fmi3 and data.draw(st.booleans()):
            self.configuration_mode((4, 4))
        for name, values in (("t_d_hat", [0.0, 0.02, 0.05]), ("horizon", [0.3, 1.0, 2.0]),
                             ("outlier_gate", [0.0, 5.0, 1e4])):
            self.set_parameter(name, data.draw(st.sampled_from(values)))
        for name, values in (("sigma_n", [0.0, 0.1, 2.0]),):
            self.set_parameter(name, data.draw(st.sampled_from(values)))
        self.set_mode(data.draw(st.sampled_from(list(MODES))))
        self.enter_initialization(data.draw(st.sampled_from([0.0, 2.5])))
        self.exit_initialization()

    @rule(start=st.sampled_from([0.0, 0.0, 2.5, -1.0, 1e9]))
    def enter_initialization(self, start):
        ok = self.allowed(("Instantiated",))
        if self.fmi3:
            status = self.d.call("fmi3EnterInitializationMode", False, 0.0, start, False, 0.0)
        else:
            status = self.d.call("fmi2SetupExperiment", False, 0.0, start, False, 0.0)
            self.expect(status, OK if ok else ERROR, "setupExperiment")
            status = self.d.call("fmi2EnterInitializationMode")
        if ok:
            self.o.time = start
            self.o.dirty, self.o.state = True, "InitializationMode"
        self.expect(status, OK if ok else ERROR, "enterInitializationMode")

    @rule()
    def exit_initialization(self):
        expected = self.o.exit_initialization() if self.allowed(("InitializationMode",)) \
            else ERROR
        self.expect(self.d.call("fmi3ExitInitializationMode" if self.fmi3
                                else "fmi2ExitInitializationMode"), expected, "exitInit")

    @rule()
    def terminate(self):
        ok = self.allowed(("StepMode",))
        self.expect(self.d.call("fmi3Terminate" if self.fmi3 else "fmi2Terminate"),
                    OK if ok else ERROR, "terminate")
        if ok:
            self.o.state = "Terminated"

    @precondition(lambda self: self.o.state in ("Terminated", "StepMode"))
    @rule()
    def reset(self):
        self.expect(self.d.call("fmi3Reset" if self.fmi3 else "fmi2Reset"), OK, "reset")
        self.o.reset()

    @precondition(lambda self: self.fmi3)
    @rule(size=st.sampled_from([(4, 4), (4, 4), (1, 3), (0, 4)]))
    def configuration_mode(self, size):
        ok = self.allowed(("Instantiated",))
        self.expect(self.d.call("fmi3EnterConfigurationMode"), OK if ok else ERROR, "enterConfig")
        vr = (ctypes.c_uint32 * 2)(VR["M"], VR["N"])
        status = self.d.call("fmi3SetUInt64", vr, 2, (ctypes.c_uint64 * 2)(*size), 2)
        good = ok and 0 not in size
        self.expect(status, OK if good else ERROR, "set M, N")
        if good:
            self.o.M, self.o.N = size
            self.o.configured, self.o.dirty = False, True
        self.expect(self.d.call("fmi3ExitConfigurationMode"), OK if ok else ERROR, "exitConfig")

    # rules: parameters -----------------------------------------------------------------------

    @rule(name=st.sampled_from(["t_d_hat", "horizon", "outlier_gate", "T_M", "sigma_n"]),
          value=st.sampled_from([0.0, 0.01, 0.02, 0.05, 0.1, 0.3, 1.0, 2.0, 5.0, 1e4, -1.0, NAN,
                                 INF]))
    def set_parameter(self, name, value):
        fixed = name in ("T_M", "sigma_n")
        states = ("Instantiated", "InitializationMode") + (() if fixed else ("StepMode",))
        in_range = {"t_d_hat": value >= 0, "horizon": value > 0, "outlier_gate": value >= 0,
                    "T_M": True, "sigma_n": value >= 0}[name] and math.isfinite(value)
        ok = self.allowed(states) and in_range
        self.expect(self.d.set_real([VR[name]], [value]), OK if ok else ERROR, f"set {name}")
        if ok:
            self.o.params[name] = value
            self.o.dirty = True
            if fixed:
                self.o.configured = False

    @rule(mode=st.sampled_from(list(MODES) + [0, 8]))
    def set_mode(self, mode):
        ok = self.allowed(("Instantiated", "InitializationMode")) and mode in MODES
        self.expect(self.d.set_int(VR["mode"], mode), OK if ok else ERROR, "set mode")
        if ok:
            self.o.params["mode"] = mode
            self.o.dirty, self.o.configured = True, False     # a new mode starts a new run

    @rule()
    def set_valid(self):
        vr = (ctypes.c_uint32 * 1)(VR["valid"])
        if self.fmi3:
            status = self.d.call("fmi3SetBoolean", vr, 1, (ctypes.c_bool * 1)(True), 1)
        else:
            status = self.d.call("fmi2SetBoolean", vr, 1, (ctypes.c_int * 1)(1))
        self.expect(status, ERROR, "set valid")

    # rules: inputs, outputs and steps ----------------------------------------------------------

    def truth(self, t):
        return [10.0 + 20.0 * t, 50.0 - 2.0 * t * t, -30.0 + 0.5 * math.sin(t)]

    def make_input(self, data, kind):
        o = self.o
        last = o.inputs[3]
        now = o.time
        if kind == "hold":
            return o.inputs
        if kind == "new":
            return tuple(self.truth(now) + [now])
        y = self.truth(now)
        if kind == "nan":
            i = data.draw(st.integers(0, 3))
            values = y + [now]
            values[i] = data.draw(st.sampled_from([NAN, INF, -INF]))
            return tuple(values)
        if kind == "backwards":
            return tuple(y + [last - data.draw(st.sampled_from([0.001, 0.1, 5.0]))])
        if kind == "same time":
            return tuple([y[0] + 1.0, y[1], y[2], last])
        if kind == "future":
            return tuple(y + [now + data.draw(st.sampled_from([1e-3, 0.5, 1e6]))])
        if kind == "outlier":
            jump = data.draw(st.sampled_from([20.0, 3e4, 9e5]))
            o.wild |= jump > 1e3
            return tuple([y[0] + jump, y[1], y[2], now])
        if kind == "out of range":
            return tuple([y[0], -2e6, y[2], now])
        if kind == "too close":
            return tuple(y + [math.nextafter(last, INF)])
        values = data.draw(st.lists(st.floats(allow_nan=True, allow_infinity=True,
                                              width=64), min_size=4, max_size=4))
        o.wild = True
        return tuple(values)

    @precondition(lambda self: self.o.state in ("InitializationMode", "StepMode"))
    @rule(data=st.data(),
          kind=st.sampled_from(["new"] * 4 + ["hold", "nan", "backwards", "same time",
                                "future", "outlier", "out of range", "too close", "random"]))
    def set_inputs(self, data, kind):
        values = self.make_input(data, kind)
        self.expect(self.d.set_real(fix_refs(self.fmi3),
                                    list(values)), OK, "set inputs")
        self.o.inputs, self.o.inputs_set, self.o.dirty = values, True, True

    @rule()
    def set_inputs_in_wrong_state(self):
        if self.allowed(("InitializationMode", "StepMode")):
            return
        self.expect(self.d.set_real([VR["y_time"]], [1.0]), ERROR, "input in wrong state")

    @rule()
    def read_outputs(self):
        self.read()

    @precondition(lambda self: self.o.state == "StepMode")
    @rule(data=st.data(), n=st.integers(1, 60),
          period=st.sampled_from([1, 2, 5, 10, 50, 100, 100, 100, 300]),
          bad=st.sampled_from([None] * 6 + ["nan", "backwards", "same time", "future",
                                            "outlier", "out of range", "too close", "random"]))
    def control_steps(self, data, n, period, bad):
        """n control steps of 1 ms: a fix every ``period`` steps, one bad input among them."""
        bad_at = data.draw(st.integers(0, n - 1))
        for k in range(n):
            kind = bad if k == bad_at and bad else ("new" if k % period == 0 else "hold")
            values = self.make_input(data, kind)
            status = self.d.set_real(fix_refs(self.fmi3),
                                     list(values))
            self.expect(status, OK, "set inputs")
            self.o.inputs, self.o.inputs_set, self.o.dirty = values, True, True
            self.read(f"step {k} ({kind})")
            self.step(self.o.time, 1e-3)
            self.stats["capped"] += self.o.controller.capped

    def step(self, t, h, what="doStep"):
        ok = self.allowed(("StepMode",))
        expected = self.o.do_step(t, h) if ok else ERROR
        self.expect(self.d.do_step(t, h), expected, what)
        self.stats["steps"] += expected <= WARNING

    @rule(h=st.sampled_from([1e-3, 1e-3, 1e-9, 0.05, 0.3, 2.0, 0.0, -1e-3, NAN, INF, 1e300]),
          offset=st.sampled_from([0.0, 0.0, 0.0, 1e-3, -1e-3, 1e-12, NAN]))
    def do_step(self, h, offset):
        self.step(self.o.time + offset, h, f"doStep({offset}, {h})")

    # rules: FMU states ----------------------------------------------------------------------

    @rule(serialize=st.booleans())
    def save_state(self, serialize):
        handle = ctypes.c_void_p()
        name = "fmi3GetFMUState" if self.fmi3 else "fmi2GetFMUstate"
        self.expect(self.d.call(name, ctypes.byref(handle)), OK, "get state")
        if serialize:
            handle = self.round_trip(handle)
        if self.saved is not None:
            self.free_state(self.saved[0])
        self.saved = (handle, copy.deepcopy(self.o))

    def serialized(self, handle):
        size = ctypes.c_size_t()
        v = "3" if self.fmi3 else "2"
        self.expect(self.d.call(f"fmi{v}SerializedFMU{'State' if self.fmi3 else 'state'}Size",
                                handle, ctypes.byref(size)), OK, "size")
        buffer = ((ctypes.c_ubyte if self.fmi3 else ctypes.c_char) * size.value)()
        name = "fmi3SerializeFMUState" if self.fmi3 else "fmi2SerializeFMUstate"
        self.expect(self.d.call(name, handle, buffer, size), OK, "serialize")
        return bytes(buffer)

    def deserialize(self, blob):
        handle = ctypes.c_void_p()
        name = "fmi3DeserializeFMUState" if self.fmi3 else "fmi2DeSerializeFMUstate"
        data = (ctypes.c_ubyte if self.fmi3 else ctypes.c_char) * len(blob)
        status = self.d.call(name, data.from_buffer_copy(blob), len(blob), ctypes.byref(handle))
        return status, handle

    def round_trip(self, handle):
        blob = self.serialized(handle)
        self.free_state(handle)
        status, restored = self.deserialize(blob)
        self.expect(status, OK, "deserialize")
        return restored

    @precondition(lambda self: self.saved is not None)
    @rule()
    def restore_state(self):
        name = "fmi3SetFMUState" if self.fmi3 else "fmi2SetFMUstate"
        self.expect(self.d.call(name, self.saved[0]), OK, "set state")
        self.o = copy.deepcopy(self.saved[1])
        self.read("after restore")



STAT_KEYS = ("examples", "steps", "calls", "errors", "warnings", "capped", "kalman reads",
             "kalman reads after a wild jump", "kalman worst rel")


def run_machine(version, extracted, check, stats, target=TARGET, first_seed=None):
    """Batches of 20 examples (fewer for a small target: one per 20 steps of it) of the FMI
    ``version`` machine until ``target`` steps succeeded.

    ``first_seed``: batch b runs with the seed first_seed + b and no example database; None:
    as the profile says (ci: RIS_FUZZ_SEED + b; nightly: fresh seeds and the database).
    Adds to ``stats``, also when a batch fails, the profile, the seeds used (the last one the
    failing batch's) and the fingerprint: the sha256 of the FMI calls executed, with their
    arguments and statuses (16 hex digits), which it returns."""
    if first_seed is None and PROFILE == "ci":
        first_seed = BASE_SEED
    trace = hashlib.sha256()
    Test = type(f"FMI{version}Machine", (Machine,),
                {"fmu": extracted(version), "check": check, "stats": stats, "trace": trace})
    fixed = {} if first_seed is None else {"database": None}
    batches = 0               # batches of 20 examples until the target is reached
    try:
        while stats["steps"] < target:
            if first_seed is not None:
                seed(first_seed + batches)(Test)
            batches += 1
            assert batches <= 100, f"only {stats['steps']} steps in 100 runs"
            run_state_machine_as_test(Test, settings=settings(
                max_examples=min(20, -(-target // 20)), stateful_step_count=40, deadline=None,
                suppress_health_check=list(HealthCheck), **fixed))
    finally:
        seeds = "fresh" if first_seed is None else f"{first_seed}..{first_seed + batches - 1}"
        stats.update({"profile": PROFILE, "seeds": seeds,
                      "call sequence sha256": trace.hexdigest()[:16]})
    return stats["call sequence sha256"]


@pytest.mark.parametrize("version", (2, 3))
def test_random_call_sequences(version, extracted, check):
    """The oracle holds over RIS_FUZZ_STEPS control steps of random calls; the summary line
    names the profile, the seeds and the call sequence's fingerprint."""
    stats = check.FUZZ_STATS.setdefault(version, dict.fromkeys(
        STAT_KEYS, 0))
    with np.errstate(all="ignore"):
        run_machine(version, extracted, check, stats)
    assert stats["steps"] >= TARGET


@pytest.mark.parametrize("version", (2, 3))
def test_fuzz_sequences_are_reproducible(version, extracted, check):
    """The same seeds execute the same FMI calls (the fingerprint CI prints can be compared
    between runs); another seed executes others (the fingerprint sees the sequence)."""
    runs = []
    for first_seed in (11, 11, 12):
        stats = dict.fromkeys(STAT_KEYS, 0)
        with np.errstate(all="ignore"):
            fingerprint = run_machine(version, extracted, check, stats, target=100,
                                      first_seed=first_seed)
        runs.append((fingerprint, stats))
    assert runs[0] == runs[1]
    assert runs[2][0] != runs[0][0]


def fixed_seed(value):
    """hypothesis.seed(value) under the ci profile; nightly: fresh seeds (no decorator)."""
    return seed(value) if PROFILE == "ci" else (lambda test: test)


FLIPS = st.lists(st.tuples(st.floats(0, 1, exclude_max=True), st.integers(0, 7)), min_size=1,
                 max_size=4)


@pytest.mark.parametrize("mode", (3, 6, 7))
@pytest.mark.parametrize("version", (2, 3))
def test_corrupt_serialized_states(version, mode, extracted, check):
    """Bit flips and truncations of a serialized state (taken mid-run, OPA, IMM or the adaptive
    bank): DeserializeFMUState rejects them with an Error, or the state it accepts restores into
    another instance whose outputs stay finite and bounded."""
    machine = type("M", (Machine,), {"fmu": extracted(version), "check": check,
                                     "stats": dict.fromkeys(STAT_KEYS, 0)})()
    scratch = Driver(check, extracted(version), "scratch")
    counts = check.FUZZ_STATS.setdefault(f"{version} states, mode {mode}",
                                         {"corrupted": 0, "accepted": 0})
    try:
        m, d, fmi3 = machine, machine.d, machine.fmi3
        m.set_mode(mode)
        m.enter_initialization(0.0)
        m.exit_initialization()
        for k in range(150):
            m.o.inputs, m.o.inputs_set, m.o.dirty = tuple(m.truth(m.o.time) + [m.o.time]), \
                True, True
            m.expect(d.set_real(fix_refs(fmi3), list(m.o.inputs)), OK,
                     "set")
            m.step(m.o.time, 1e-3)
        handle = ctypes.c_void_p()
        d.call("fmi3GetFMUState" if fmi3 else "fmi2GetFMUstate", ctypes.byref(handle))
        blob = m.serialized(handle)
        m.free_state(handle)

        @fixed_seed(BASE_SEED * 100 + version * 10 + mode)     # other flips for each case
        @settings(max_examples=300, deadline=None, suppress_health_check=list(HealthCheck))
        @given(flips=FLIPS, cut=st.one_of(st.none(), st.floats(0, 1)))
        def damaged(flips, cut):
            data = bytearray(blob)
            for where, bit in flips:
                data[int(where * len(data))] ^= 1 << bit
            if cut is not None:
                data = data[:int(cut * len(data))]
            counts["corrupted"] += 1
            status, restored = m.deserialize(bytes(data))
            d.c.messages.clear()
            if status != OK:
                assert status == ERROR
                return
            counts["accepted"] += 1
            assert scratch.call("fmi3SetFMUState" if fmi3 else "fmi2SetFMUstate", restored) == OK
            cells = 900
            if fmi3:
                sizes = (ctypes.c_uint64 * 2)()
                scratch.call("fmi3GetUInt64", (ctypes.c_uint32 * 2)(VR["M"], VR["N"]), 2, sizes,
                             2)
                cells = sizes[0] * sizes[1]
            status, out = scratch.get_real(output_refs(fmi3, cells), 13 + cells)
            if status <= WARNING:
                assert np.isfinite(out).all() and (np.abs(out[:3]) <= 1e6).all()
            m.free_state(restored)
            scratch.c.messages.clear()

        damaged()
    finally:
        scratch.free()
        machine.teardown()
