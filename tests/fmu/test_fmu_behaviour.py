"""FMI behaviour of the controller FMUs: several instances, FMU states, the state machine and
invalid parameters."""

import ctypes
import os

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.fmi3 import FMU3Slave

from ris_predictive_control.controller.lut import PhaseLUT

VERSIONS = (2, 3)


def trajectory(K=400, T=1e-3):
    t = np.arange(K) * T
    p = np.stack([10 + 20 * t, 50 - 2 * t * t, -30 + 0.5 * t], axis=1)
    fix_t, fix_y = t[::100], p[::100]
    return t, fix_t, fix_y


def error_text(c):
    return " ".join(c.errors())


# several instances ---------------------------------------------------------------------------

def test_instances_side_by_side_equal_solo_runs(controller):
    t, fix_t, fix_y = trajectory(K=450)
    setups = [(2, {"mode": "naive", "t_d_hat": 0.0}), (2, {"mode": "ops", "t_d_hat": 0.05}),
              (2, {"mode": "opa", "f": 10e9}), (3, {"mode": "opa", "M": 3, "N": 11}),
              (3, {"mode": "ops", "T_M": 0.2, "r_tx": (5.0, 5.0, 5.0)})]
    solo = []
    for version, p in setups:
        c = controller(version, **p)
        solo.append(c.run(fix_t, fix_y, t))
        c.free()
    together = [controller(version, name=f"c{i}", **p) for i, (version, p) in enumerate(setups)]
    results = [{key: [] for key in solo[0]} for _ in setups]
    idx = np.searchsorted(fix_t, t, side="right") - 1
    for k in range(len(t)):
        for c, r in zip(together, results):          # interleaved: one step of each in turn
            c.set_fix(fix_y[idx[k]], fix_t[idx[k]])
        for c, r in zip(reversed(together), reversed(results)):
            o = c.outputs()
            for key in r:
                r[key].append(o[key])
        for c in together:
            c.step(t[k], t[k + 1] - t[k] if k + 1 < len(t) else 1e-3)
    for i, (alone, side) in enumerate(zip(solo, results)):
        for key in alone:
            np.testing.assert_array_equal(np.array(side[key]), alone[key], err_msg=f"{i} {key}")
    assert not np.array_equal(solo[0]["r_hat"], solo[1]["r_hat"])


# FMU state -----------------------------------------------------------------------------------

@pytest.mark.parametrize("version", VERSIONS)
def test_state_round_trip(version, controller):
    t, fix_t, fix_y = trajectory(K=400)
    c = controller(version, mode="opa")
    idx = np.searchsorted(fix_t, t, side="right") - 1
    first, saved = [], None
    for k in range(len(t)):
        if k == 150:
            saved = c.fmu.getFMUState() if c.fmi3 else c.fmu.getFMUstate()
            blob = c.fmu.serializeFMUState(saved) if c.fmi3 else c.fmu.serializeFMUstate(saved)
        c.set_fix(fix_y[idx[k]], fix_t[idx[k]])
        first.append(c.outputs())
        c.step(t[k], 1e-3)

    def replay(instance, state):
        (instance.fmu.setFMUState if instance.fmi3 else instance.fmu.setFMUstate)(state)
        out = []
        for k in range(150, len(t)):
            instance.set_fix(fix_y[idx[k]], fix_t[idx[k]])
            out.append(instance.outputs())
            instance.step(t[k], 1e-3)
        return out

    def same(a, b):
        for x, y in zip(a, b):
            for key in x:
                np.testing.assert_array_equal(x[key], y[key], err_msg=key)

    same(replay(c, saved), first[150:])
    # the serialized copy, restored into the same and into a fresh instance
    restored = (c.fmu.deserializeFMUState(blob) if c.fmi3 else c.fmu.deSerializeFMUstate(blob))
    same(replay(c, restored), first[150:])
    other = controller(version, name="other", mode="naive", initialize=False)
    state = (other.fmu.deserializeFMUState(blob) if other.fmi3
             else other.fmu.deSerializeFMUstate(blob))
    other._prepare_buffers()
    same(replay(other, state), first[150:])
    for instance, s in ((c, saved), (c, restored), (other, state)):
        (instance.fmu.freeFMUState if instance.fmi3 else instance.fmu.freeFMUstate)(s)


@pytest.mark.parametrize("version", VERSIONS)
def test_corrupt_serialized_state_is_rejected(version, controller):
    c = controller(version)
    state = c.fmu.getFMUState() if c.fmi3 else c.fmu.getFMUstate()
    blob = bytearray(c.fmu.serializeFMUState(state) if c.fmi3 else c.fmu.serializeFMUstate(state))
    with pytest.raises(FMICallException):
        (c.fmu.deserializeFMUState if c.fmi3 else c.fmu.deSerializeFMUstate)(bytes(blob[:40]))
    blob[0] ^= 0xFF
    with pytest.raises(FMICallException):
        (c.fmu.deserializeFMUState if c.fmi3 else c.fmu.deSerializeFMUstate)(bytes(blob))
    assert "not a serialized state" in error_text(c)
    (c.fmu.freeFMUState if c.fmi3 else c.fmu.freeFMUstate)(state)


def test_a_state_from_the_other_fmi_version_or_with_trailing_bytes_is_rejected(controller):
    """The FMI 2 and FMI 3 FMUs share ModelData's layout; the header names the version."""
    c2, c3 = controller(2), controller(3)
    s2, s3 = c2.fmu.getFMUstate(), c3.fmu.getFMUState()
    blob2, blob3 = c2.fmu.serializeFMUstate(s2), c3.fmu.serializeFMUState(s3)
    assert len(blob2) == len(blob3)
    with pytest.raises(FMICallException):
        c3.fmu.deserializeFMUState(bytes(blob2))
    assert "not a serialized state of this FMU build (FMI 3" in error_text(c3)
    with pytest.raises(FMICallException):
        c2.fmu.deSerializeFMUstate(bytes(blob3))
    assert "not a serialized state of this FMU build (FMI 2" in error_text(c2)
    for c, blob, load in ((c2, blob2, c2.fmu.deSerializeFMUstate),
                          (c3, blob3, c3.fmu.deserializeFMUState)):
        with pytest.raises(FMICallException):
            load(bytes(blob) + b"\0")
        assert "1 bytes follow the serialized state" in error_text(c)
        restored = load(bytes(blob))                 # the exact blob still loads
        (c.fmu.freeFMUState if c.fmi3 else c.fmu.freeFMUstate)(restored)
    c2.fmu.freeFMUstate(s2)
    c3.fmu.freeFMUState(s3)


# state machine -------------------------------------------------------------------------------

@pytest.mark.parametrize("version", VERSIONS)
def test_wrong_state_calls_are_errors(version, controller):
    c = controller(version, initialize=False)
    f, x = c.fmu, c.x
    y = x.fix_refs()[:-1]
    setf = f.setFloat64 if c.fmi3 else f.setReal
    getf = (lambda vr, n: f.getFloat64(vr, n)) if c.fmi3 else (lambda vr, n: f.getReal(vr))
    with pytest.raises(FMICallException):
        f.doStep(0.0, 1e-3)                              # Instantiated
    with pytest.raises(FMICallException):
        setf(y, [1.0, 2.0, 3.0])                         # inputs: not in Instantiated
    assert "cannot be set in Instantiated" in error_text(c)
    with pytest.raises(FMICallException):
        f.exitInitializationMode()
    with pytest.raises(FMICallException):
        f.terminate()
    if not c.fmi3:
        with pytest.raises(FMICallException):
            f.getReal(x.refs("T_A"))                     # FMI 2: no getters in Instantiated
    c.initialize()
    with pytest.raises(FMICallException):
        setf(x.refs("T_M"), [0.2])                       # fixed parameter in Step Mode
    assert "T_M is a fixed parameter and cannot be set in Step Mode" in error_text(c)
    setf(x.refs("t_d_hat"), [0.04])                      # tunable: fine
    with pytest.raises(FMICallException):
        setf(x.refs("T_A"), [1.0])                       # output
    assert "T_A is an output" in error_text(c)
    with pytest.raises(FMICallException):
        setf([99], [1.0])                                # unknown value reference
    for bad in (float("nan"), -0.01):                    # parameters must be in range
        with pytest.raises(FMICallException):
            setf(x.refs("t_d_hat"), [bad])
    assert "t_d_hat (value reference 2) must be finite and >= 0" in error_text(c)
    with pytest.raises(FMICallException):
        (f.setInt64 if c.fmi3 else f.setInteger)(x.refs("mode"), [2])   # fixed, Step Mode
    with pytest.raises(FMICallException):
        f.enterInitializationMode() if not c.fmi3 else f.enterInitializationMode(startTime=0.0)
    with pytest.raises(FMICallException):
        f.doStep(0.5, 1e-3)                              # not the current time
    assert "Expected currentCommunicationPoint" in error_text(c)
    for h in (0.0, -1e-3):
        with pytest.raises(FMICallException):
            f.doStep(0.0, h)
    assert "communication step size must be positive" in error_text(c)
    setf(x.fix_refs(), [10.0, 50.0, -30.0, 0.0])
    f.doStep(0.0, 1e-3)
    assert getf(x.refs("T_A"), 1)[0] == pytest.approx(0.04 + 1e-3)
    f.terminate()
    with pytest.raises(FMICallException):
        f.doStep(1e-3, 1e-3)
    with pytest.raises(FMICallException):
        f.terminate()
    f.reset()
    with pytest.raises(FMICallException):
        f.terminate()                                    # Instantiated after reset
    c.initialize()                                       # usable again, with start values
    setf(x.fix_refs(), [10.0, 50.0, -30.0, 0.0])
    assert getf(x.refs("T_A"), 1)[0] == pytest.approx(0.02)


def test_fmi3_specific_state_rules(controller):
    c = controller(3, initialize=False)
    f, x = c.fmu, c.x
    with pytest.raises(FMICallException):
        f.setUInt64(x.refs("M"), [10])                   # structural: Configuration Mode only
    assert "structural parameter" in error_text(c)
    f.enterConfigurationMode()
    with pytest.raises(FMICallException):
        f.setFloat64(x.refs("T_M"), [0.2])               # not a structural parameter
    with pytest.raises(FMICallException):
        f.enterInitializationMode(startTime=0.0)
    f.setUInt64(x.refs("M") + x.refs("N"), [4, 6])
    f.exitConfigurationMode()
    assert f.getUInt64(x.refs("M") + x.refs("N"), 2) == [4, 6]
    f.enterInitializationMode(startTime=0.0)
    with pytest.raises(FMICallException):
        f.enterConfigurationMode()
    f.setFloat64(x.fix_refs(), [1.0, 2.0, 3.0, 0.0])
    with pytest.raises(FMICallException):
        f.getFloat64(x.refs("V"), 30 * 30)               # V has M * N = 24 values now
    assert len(f.getFloat64(x.refs("V"), 24)) == 24
    with pytest.raises(FMICallException):
        f.getFloat64(x.refs("r_hat"), 2)
    f.exitInitializationMode()
    with pytest.raises(FMICallException):
        f.enterStepMode()
    with pytest.raises(FMICallException):
        f.setFloat64(x.refs("V"), [0.0] * 24)


def test_fmi2_size_is_fixed(controller):
    c = controller(2, initialize=False)
    c.fmu.setupExperiment(startTime=0.0)
    c.fmu.setInteger(c.x.refs("M") + c.x.refs("N"), [30, 30])
    with pytest.raises(FMICallException):
        c.fmu.setInteger(c.x.refs("M"), [31])
    assert "M is fixed to 30 in the FMI 2 FMU" in error_text(c)


def test_fmi2_get_real_reads_any_order_of_elements(controller):
    """fmi2GetReal copies runs of consecutive value references at once: any order, repeats,
    gaps and runs that cross from one array into the next must read as element by element."""
    c = controller(2)
    t, fix_t, fix_y = trajectory(K=150)
    c.run(fix_t, fix_y, t)
    c.set_fix(fix_y[1], fix_t[1])
    names = [("r_hat", 3), ("v_hat", 3), ("a_hat", 3), ("T_A", 1), ("y_time[1]", 1), ("V", 900)]
    vrs = sum((c.x.refs(n, k) for n, k in names), [])
    single = {vr: c.fmu.getReal([vr])[0] for vr in vrs}
    rng = np.random.default_rng(3)
    orders = [vrs, vrs[::-1], list(rng.permutation(vrs)), vrs[20:500:3] + vrs[:40] + vrs[30:60],
              c.x.refs("r_hat") + c.x.refs("v_hat") + c.x.refs("a_hat")]   # 25..33: 3 arrays
    for order in orders:
        order = [int(vr) for vr in order]
        assert c.fmu.getReal(order) == [single[vr] for vr in order]
    assert len(set(single[vr] for vr in c.x.refs("V"))) > 10
    with pytest.raises(FMICallException):
        c.fmu.getReal(c.x.refs("V")[:5] + [99] + c.x.refs("V")[5:9])
    assert "unknown value reference 99" in error_text(c)


def test_fmi2_instantiate_rejects_bad_arguments(extracted):
    x = extracted(2)
    fmu = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=x.dir,
                    modelIdentifier="RISController", instanceName="bad")
    with pytest.raises(Exception, match="Failed to instantiate"):
        fmu.instantiate()
    fmu.freeLibrary()
    lib = ctypes.CDLL(f"{x.dir}/binaries/linux64/RISController.so")
    lib.fmi2Instantiate.restype = ctypes.c_void_p
    lib.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                                    ctypes.c_char_p, ctypes.c_void_p, ctypes.c_int, ctypes.c_int]
    guid, uri = x.md.guid.encode(), b"file:///nonexistent/resources"
    assert lib.fmi2Instantiate(b"a", 1, guid, uri, None, 0, 0) is None          # no callbacks
    messages = []
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(lambda *args: messages.append(args))
    assert lib.fmi2Instantiate(b"a", 1, guid, uri, ctypes.byref(callbacks), 0, 0) is None
    assert messages, "a NULL allocateMemory must be reported"
    lib.fmi2FreeInstance(None)                                                  # a no-op


def test_fmi3_instantiate_rejects_bad_arguments(extracted):
    x = extracted(3)
    for kwargs, guid in (({}, "{wrong}"), ({"eventModeUsed": True}, x.md.guid)):
        fmu = FMU3Slave(guid=guid, unzipDirectory=x.dir, modelIdentifier="RISController",
                        instanceName="bad")
        with pytest.raises(Exception, match="Failed to instantiate"):
            fmu.instantiate(**kwargs)
        fmu.freeLibrary()
    lib = ctypes.CDLL(f"{x.dir}/binaries/x86_64-linux/RISController.so")
    lib.fmi3FreeInstance(None)
    lib.fmi3InstantiateModelExchange.restype = ctypes.c_void_p
    lib.fmi3InstantiateModelExchange.argtypes = [ctypes.c_char_p] * 3 + [ctypes.c_bool] * 2 \
        + [ctypes.c_void_p] * 2
    assert lib.fmi3InstantiateModelExchange(b"a", x.md.guid.encode(), None, 0, 0, None,
                                            None) is None


@pytest.mark.parametrize("version", VERSIONS)
def test_debug_logging_categories(version, controller):
    c = controller(version, initialize=False)
    f = c.fmu
    f.setDebugLogging(False, [])
    c.messages.clear()
    with pytest.raises(FMICallException):
        f.terminate()
    assert c.messages == []                              # everything off
    f.setDebugLogging(True, ["logStatusError"])
    with pytest.raises(FMICallException):
        f.terminate()
    assert [m[1] for m in c.messages] == ["logStatusError"]
    with pytest.raises(FMICallException):
        f.setDebugLogging(True, ["logNoSuchCategory"])
    f.setDebugLogging(True, [])
    c.messages.clear()
    c.initialize()
    categories = {m[1] for m in c.messages}
    assert {"logCalls", "logEvents"} <= categories


# invalid parameters --------------------------------------------------------------------------

BAD_PARAMETERS = [
    ({"T_M": 0.0}, "T_M must be a positive number"),
    ({"T_M": -0.1}, "T_M must be a positive number"),
    ({"f": 0.0}, "f must be a positive frequency"),
    ({"ris_normal": (1.0, 0.1, 0.0)}, "ris_normal must be a finite unit vector"),
    ({"ris_axis_m": (1.0, 0.0, 0.0)}, "ris_normal and ris_axis_m must be orthogonal"),
    ({"lut_file": "/nonexistent/lut.csv"}, "no such file, or not a regular file"),
    ({"lut_file": "/tmp"}, "not a regular file (a folder, a FIFO or a device)"),
    ({"lut_file": "/dev/zero"}, "not a regular file (a folder, a FIFO or a device)"),
]


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs POSIX FIFOs")
@pytest.mark.parametrize("version", VERSIONS)
def test_a_fifo_as_lut_file_fails_at_once(version, controller, tmp_path):
    """Opening a FIFO would block until a writer comes: the FMU refuses it instead."""
    fifo = tmp_path / "lut.csv"
    os.mkfifo(fifo)
    c = controller(version, initialize=False, lut_file=str(fifo))
    with pytest.raises(FMICallException, match="ExitInitializationMode"):
        c.initialize()
    assert "not a regular file" in error_text(c), c.errors()


@pytest.mark.parametrize("parameters, message", BAD_PARAMETERS)
@pytest.mark.parametrize("version", VERSIONS)
def test_invalid_parameters_fail_initialisation(version, parameters, message, controller):
    c = controller(version, initialize=False, **parameters)
    with pytest.raises(FMICallException, match="ExitInitializationMode"):
        c.initialize()
    assert message in error_text(c), c.errors()


BAD_LUTS = {
    "header": ("# c\nphase,voltage\n-1.5707963267948966,1\n1.5707963267948966,2\n",
               "expected the header line"),
    "numeric": ("phase_rad,voltage_V\n-1.5707963267948966,abc\n1.5707963267948966,2\n",
                "expected 2 finite numbers"),
    "fields": ("phase_rad,voltage_V\n-1.5707963267948966,1,3\n1.5707963267948966,2\n",
               "expected 2 finite numbers"),
    "grid": ("phase_rad,voltage_V\n-1.5707963267948966,1\n1.5708,2\n",
             "not on the uniform grid"),
    "nonfinite": ("phase_rad,voltage_V\n-1.5707963267948966,inf\n1.5707963267948966,2\n",
                  "expected 2 finite numbers"),
    "overflow": ("phase_rad,voltage_V\n-1.5707963267948966,1e999\n1.5707963267948966,2\n",
                 "expected 2 finite numbers"),
    "negative": ("phase_rad,voltage_V\n-1.5707963267948966,-1\n1.5707963267948966,2\n",
                 "negative voltage"),
    "short": ("phase_rad,voltage_V\n0,1\n", "needs at least 2 data lines"),
    "empty": ("# nothing here\n", "expected the header line"),
}


@pytest.mark.parametrize("case", BAD_LUTS)
@pytest.mark.parametrize("version", VERSIONS)
def test_malformed_lut_file_fails_initialisation(version, case, controller, tmp_path):
    text, message = BAD_LUTS[case]
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ValueError):
        PhaseLUT.load(path)                              # the Python loader agrees
    c = controller(version, initialize=False, lut_file=str(path))
    with pytest.raises(FMICallException):
        c.initialize()
    assert message in error_text(c), c.errors()


@pytest.mark.parametrize("version", VERSIONS)
def test_valid_lut_variants_load(version, controller, tmp_path):
    """Comments anywhere, blank lines, spaces and CRLF line ends are accepted, as in Python."""
    text = ("# comment\r\n\r\nphase_rad, voltage_V\r\n# another\r\n-1.5707963267948966 , 1.5\r\n"
            "  1.5707963267948966,2.25\r\n\r\n")
    path = tmp_path / "ok.csv"
    path.write_text(text, newline="")
    assert PhaseLUT.load(path).voltages.tolist() == [1.5, 2.25]
    c = controller(version, lut_file=str(path))
    c.set_fix([10.0, 50.0, -30.0], 0.0)
    assert set(np.unique(c.outputs()["V"])) <= {1.5, 2.25}


def test_fmi3_zero_size_is_rejected(controller):
    c = controller(3, initialize=False)
    c.fmu.enterConfigurationMode()
    for value in ([0, 30], [30, 0], [5000, 30]):
        with pytest.raises(FMICallException):
            c.fmu.setUInt64(c.x.refs("M") + c.x.refs("N"), value)
    assert "must be in 1..4096" in error_text(c)
    c.fmu.exitConfigurationMode()
    c.initialize()                                       # still the valid 30 x 30
    assert len(c.outputs()["V"]) == 900


@pytest.mark.parametrize("version", VERSIONS)
def test_out_of_order_fix_is_a_warning(version, controller):
    c = controller(version, mode="ops", start_time=2.0)
    c.set_fix([1.0, 2.0, 3.0], 1.0)
    c.outputs()
    c.set_fix([1.0, 2.0, 3.0], 0.5)
    c.outputs()                                          # fmpy only raises on > warning
    assert any(status == 1 and "y_time is not after the newest fix's" in text
               for status, _, text in c.messages)


@pytest.mark.parametrize("version", VERSIONS)
def test_resources_in_a_folder_with_odd_characters(version, extracted, tmp_path, check):
    """The shipped LUT is found through a resource URI / path that needs percent-encoding."""
    import shutil
    x = extracted(version)
    target = tmp_path / "a folder with spaces, % and #"
    shutil.copytree(x.dir, target)
    c = check.Controller(check.Extracted(version, directory=target), mode="ops")
    try:
        c.set_fix([10.0, 50.0, -30.0], 0.0)
        assert set(np.unique(c.outputs()["V"])) <= set(x.lut.voltages)
        assert not c.errors()
    finally:
        c.free()


@pytest.mark.parametrize("folder", ["plain", "a folder with spaces, % and #"])
@pytest.mark.parametrize("prefix", ["file:///", "file://localhost/", "file:/"])
def test_fmi2_resource_uri_forms(prefix, folder, extracted, check, monkeypatch, tmp_path):
    """FMI 2 passes the resource location as a URI; the three forms RFC 8089 allows for a local
    file all find the shipped LUT, percent-encoded or not (fmpy itself sends file:///)."""
    import pathlib
    import shutil
    x = extracted(2)
    target = tmp_path / folder
    shutil.copytree(x.dir, target)
    as_uri = pathlib.PurePath.as_uri
    monkeypatch.setattr(pathlib.PurePath, "as_uri",
                        lambda self: as_uri(self).replace("file:///", prefix, 1))
    c = check.Controller(check.Extracted(2, directory=target), mode="ops")
    try:
        c.set_fix([10.0, 50.0, -30.0], 0.0)
        V = c.outputs()["V"]
        assert set(np.unique(V)) <= set(x.lut.voltages) and len(np.unique(V)) > 1
        assert not c.errors()
    finally:
        c.free()
