"""Shared helpers for the controller FMU tests: find, extract and drive the FMUs, and the Python
reference they are compared with.

The FMUs come from ``ris_predictive_control.controller.fmu.fmu_path`` (``RIS_FMU_DIR`` or the
installed package); the tests are skipped with the reason when they have not been built, and fail
instead with ``RIS_REQUIRE_FMUS=1`` (set by ``.ci/run``).
"""

import os
import shutil
from ctypes import (CDLL, CFUNCTYPE, POINTER, Structure, c_char_p, c_double, c_int, c_uint32,
                    c_void_p)

import numpy as np
import pytest
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions)
from fmpy.fmi3 import FMU3Slave

from ris_predictive_control.controller.beamformer import phases
from ris_predictive_control.physics.constants import PI, TWO_PI
from ris_predictive_control.controller.fmu import fmu_path
from ris_predictive_control.physics.geometry import RISGeometry, distances
from ris_predictive_control.controller.lut import PhaseLUT
from ris_predictive_control.controller.observer import MODE_NUMBERS
from ris_predictive_control.controller.predictor import latest_fix
from ris_predictive_control.controller.ris_controller import RISController
from ris_predictive_control.controller.kalman import OPTION_NAMES
from ris_predictive_control.physics.constants import HORIZON, OUTLIER_GATE

MODE_VALUES = MODE_NUMBERS
BOUNDARY_TOL = 1e-12     # rad: a reference phase this close to a LUT bin edge may take either bin
R_HAT_TOL = 1e-9         # m
V_TOL = 1e-9             # V

# The FMU calls the variadic FMI 2 logger as logger(env, name, status, category, "%s", message);
# declaring the sixth argument reads the message without fmpy's (process-global) logger proxy.
LoggerWithMessage = CFUNCTYPE(None, c_void_p, c_char_p, c_int, c_char_p, c_char_p, c_char_p)


class _Callbacks(Structure):
    _fields_ = [("logger", LoggerWithMessage),
                ("allocateMemory", fmi2CallbackAllocateMemoryTYPE),
                ("freeMemory", fmi2CallbackFreeMemoryTYPE),
                ("stepFinished", c_void_p),
                ("componentEnvironment", c_void_p)]


BOUNDARY_STATS = {"cases": 0, "other_bin": 0, "compared": 0}
FUZZ_STATS = {}          # FMI version -> counts of test_fmu_properties.py


def pytest_terminal_summary(terminalreporter):
    for version, stats in sorted(FUZZ_STATS.items(), key=lambda item: str(item[0])):
        terminalreporter.write_line(
            f"controller FMU fuzzing, FMI {version}: " + ", ".join(
                f"{k} {v}" if isinstance(v, str) else f"{v} {k}" for k, v in stats.items()))
    if BOUNDARY_STATS["compared"]:
        terminalreporter.write_line(
            f"controller FMU: {BOUNDARY_STATS['cases']} LUT-boundary cases (reference phase "
            f"within {BOUNDARY_TOL:g} rad of a bin edge; {BOUNDARY_STATS['other_bin']} took the "
            f"other bin) in {BOUNDARY_STATS['compared']} compared cell voltages")


def built_fmu(version):
    """Path of the built FMU, or skip the test with the reason (fail it with
    ``RIS_REQUIRE_FMUS=1``: in CI a missing FMU is a broken build, not a skip)."""
    try:
        return fmu_path(version)
    except FileNotFoundError as exc:
        if os.environ.get("RIS_REQUIRE_FMUS", "") not in ("", "0"):
            pytest.fail(f"RIS_REQUIRE_FMUS=1: the FMU is required, not skipped: {exc}")
        pytest.skip(str(exc))


class Extracted:
    """An FMU unzipped once per session, with its model description."""

    def __init__(self, version, tmp_path_factory=None, directory=None):
        self.version = version
        if directory is None:
            self.path = built_fmu(version)
            directory = extract(str(self.path), str(tmp_path_factory.mktemp(f"fmi{version}")))
        self.dir = str(directory)
        self.md = read_model_description(self.dir)
        # keep the binary mapped until the process exits, even after fmpy's freeLibrary, so
        # that leak reports at exit (fmu_src/tests/check_memory.sh) can name it
        platform = "linux64" if version == 2 else "x86_64-linux"
        binary = os.path.join(self.dir, "binaries", platform, "RISController.so")
        if hasattr(os, "RTLD_NODELETE") and os.path.isfile(binary):
            self._pin = CDLL(binary, mode=os.RTLD_NOW | os.RTLD_NODELETE)
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.lut = PhaseLUT.load(f"{self.dir}/resources/lut.csv")

    def refs(self, name, count=None):
        """Value references of a variable: one for FMI 3 arrays, one per element for FMI 2
        (``name`` may name a row of an FMI 2 matrix: ``y[2]`` for ``y[2,1]`` .. ``y[2,3]``)."""
        if name in self.vars:
            return [self.vars[name].valueReference]
        prefix = name[:-1] + "," if name.endswith("]") else name + "["    # "y[2]": row 2
        elements = sorted((tuple(int(i) for i in n[len(prefix):-1].split(",")), v.valueReference)
                          for n, v in self.vars.items() if n.startswith(prefix))
        if count is not None and len(elements) != count:
            raise AssertionError(f"{name}: {len(elements)} scalars, expected {count}")
        return [vr for _, vr in elements]

    def fix_refs(self, ue=1):
        """Value references of UE ``ue``'s inputs y (3 values) and y_time (1): FMI 3 the whole
        arrays y [K, 3] and y_time [K] (as many values for K = 1), FMI 2 the scalars
        ``y[ue,1..3]`` and ``y_time[ue]``."""
        if self.version == 3:
            return self.refs("y") + self.refs("y_time")
        return self.refs(f"y[{ue}]", 3) + self.refs(f"y_time[{ue}]")


@pytest.fixture(scope="session")
def extracted(tmp_path_factory):
    cache = {}

    def get(version):
        if version not in cache:
            cache[version] = Extracted(version, tmp_path_factory)
        return cache[version]

    yield get
    for item in cache.values():
        shutil.rmtree(item.dir, ignore_errors=True)


class Controller:
    """One controller FMU instance driven through fmpy's low-level API.

    Parameters are set in the states the FMI standard allows (structural M, N in FMI 3
    Configuration Mode, the rest in Initialization Mode). Log messages are collected in
    ``messages`` as (status, category, text); ``logging_on`` is the instantiation's
    ``loggingOn``.
    """

    def __init__(self, fmu, name="controller", mode="opa", start_time=0.0, initialize=True,
                 logging_on=True, **parameters):
        self.x = fmu
        self.fmi3 = fmu.version == 3
        self.messages = []
        cls = FMU3Slave if self.fmi3 else FMU2Slave
        self.fmu = cls(guid=fmu.md.guid, unzipDirectory=fmu.dir, modelIdentifier="RISController",
                       instanceName=name)
        self.M = int(parameters.get("M", 30))
        self.N = int(parameters.get("N", 30))
        self.K = int(parameters.get("K", 1))
        self.parameters = dict(parameters, mode=mode)
        if self.fmi3:
            self.fmu.instantiate(loggingOn=logging_on, logMessage=self._log3)
        else:
            self.blocks, self.bad_frees = set(), 0     # what the FMU holds from the callbacks
            self._callbacks = _Callbacks(LoggerWithMessage(self._log2),
                                         fmi2CallbackAllocateMemoryTYPE(self._allocate),
                                         fmi2CallbackFreeMemoryTYPE(self._free), None, None)
            self.fmu.instantiate(loggingOn=logging_on,
                                 callbacks=fmi2CallbackFunctions.from_buffer(self._callbacks))
        self.freed = False
        if initialize:
            self.initialize(start_time)

    def _allocate(self, nobj, size):
        pointer = calloc(nobj, size)
        self.blocks.add(pointer)
        return pointer

    def _free(self, pointer):
        if pointer is not None:
            if pointer not in self.blocks:
                self.bad_frees += 1
            self.blocks.discard(pointer)
        free(pointer)

    def _log3(self, env, status, category, message):
        self.messages.append((status, category.decode(), message.decode()))

    def _log2(self, env, name, status, category, fmt, message):
        text = message if fmt == b"%s" else fmt
        self.messages.append((status, category.decode(), text.decode()))

    def errors(self):
        return [text for status, _, text in self.messages if status >= 3]

    def warnings(self):
        """Texts of the warnings logged (status 1, category logStatusWarning)."""
        return [text for status, category, text in self.messages
                if status == 1 and category == "logStatusWarning"]

    def initialize(self, start_time=0.0):
        p = self.parameters
        if self.fmi3:
            if "M" in p or "N" in p or "K" in p:
                self.fmu.enterConfigurationMode()
                self.fmu.setUInt64(self.x.refs("M") + self.x.refs("N") + self.x.refs("K"),
                                   [self.M, self.N, self.K])
                self.fmu.exitConfigurationMode()
            self.fmu.enterInitializationMode(startTime=start_time)
        else:
            self.fmu.setupExperiment(startTime=start_time)
            self.fmu.enterInitializationMode()
        self.set_parameters(p)
        self.fmu.exitInitializationMode()
        self._prepare_buffers()

    def set_parameters(self, p):
        if "mode" in p:
            setter = self.fmu.setInt64 if self.fmi3 else self.fmu.setInteger
            setter(self.x.refs("mode"), [MODE_VALUES[p["mode"]]])
        for name in ("t_d_hat", "T_M", "f", "horizon", "outlier_gate", "sigma_n",
                     "slot") + OPTION_NAMES:
            if name in p:
                self.set_real(name, np.atleast_1d(np.asarray(p[name], dtype=float)).tolist())
        for name in ("r_tx", "ris_normal", "ris_axis_m", "ris_axis_n"):
            if name in p:
                self.set_real(name, [float(x) for x in p[name]])
        if "lut_file" in p:
            self.fmu.setString(self.x.refs("lut_file"), [str(p["lut_file"])])
        if not self.fmi3 and ("M" in p or "N" in p):
            self.fmu.setInteger(self.x.refs("M") + self.x.refs("N"), [self.M, self.N])
        if not self.fmi3 and "K" in p:
            self.fmu.setInteger(self.x.refs("K"), [self.K])
        if "switch_ahead" in p:
            self.fmu.setBoolean(self.x.refs("switch_ahead"), [bool(p["switch_ahead"])])

    def set_real(self, name, values):
        refs = self.x.refs(name, len(values))
        (self.fmu.setFloat64 if self.fmi3 else self.fmu.setReal)(refs, list(values))

    def get_real(self, name, count):
        refs = self.x.refs(name, count)
        if self.fmi3:
            return np.array(self.fmu.getFloat64(refs, count))
        return np.array(self.fmu.getReal(refs))

    def _prepare_buffers(self):
        size = self.M * self.N
        names = [("r_hat", 3), ("v_hat", 3), ("a_hat", 3), ("T_A", 1), ("r_hat_std", 3),
                 ("V", size)]
        vrs = sum((self.x.refs(n, c) for n, c in names), [])
        self._out_vr = np.ascontiguousarray(vrs, dtype=np.uint32)
        self._out = np.zeros(13 + size)
        self._in_vr = np.ascontiguousarray(self.x.fix_refs(), dtype=np.uint32)
        self._in = np.zeros(4)

    def _call(self, name, vr, values):
        f = getattr(self.fmu, name)
        args = [self.fmu.component, vr.ctypes.data_as(POINTER(c_uint32)), len(vr),
                values.ctypes.data_as(POINTER(c_double))]
        if self.fmi3:
            args.append(len(values))
        return f(*args)

    def set_fix(self, y, y_time):
        self._in[:3] = y
        self._in[3] = y_time
        self._call("fmi3SetFloat64" if self.fmi3 else "fmi2SetReal", self._in_vr, self._in)

    def set_fixes(self, y, y_time):
        """Every UE's inputs: y (K, 3) and y_time (K,) (FMI 2: the first K UEs' scalars)."""
        y, y_time = np.asarray(y, float).reshape(-1, 3), np.asarray(y_time, float).ravel()
        if self.fmi3:
            self.fmu.setFloat64(self.x.refs("y") + self.x.refs("y_time"),
                                y.ravel().tolist() + y_time.tolist())
        else:
            refs = sum((self.x.fix_refs(k + 1) for k in range(len(y_time))), [])
            values = sum((list(y[k]) + [y_time[k]] for k in range(len(y_time))), [])
            self.fmu.setReal(refs, values)

    def set_ue(self, ue):
        """The input ue: the UE to serve (0: the FMU's schedule)."""
        (self.fmu.setInt64 if self.fmi3 else self.fmu.setInteger)(self.x.refs("ue"), [int(ue)])

    def ue_served(self):
        vr = self.x.refs("ue_served")
        return int(self.fmu.getInt64(vr, 1)[0] if self.fmi3 else self.fmu.getInteger(vr)[0])

    def outputs(self):
        """dict r_hat (3,), v_hat (3,), a_hat (3,), T_A (float), r_hat_std (3,), V (M*N,) at the
        current time."""
        self._call("fmi3GetFloat64" if self.fmi3 else "fmi2GetReal", self._out_vr, self._out)
        o = self._out.copy()
        return {"r_hat": o[0:3], "v_hat": o[3:6], "a_hat": o[6:9], "T_A": o[9],
                "r_hat_std": o[10:13], "V": o[13:]}

    def valid(self):
        """The Boolean output ``valid`` at the current time."""
        vr = self.x.refs("valid")
        return bool(self.fmu.getBoolean(vr, 1)[0] if self.fmi3 else self.fmu.getBoolean(vr)[0])

    def step(self, t, h):
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def drive(self, in_y, in_t, step_t):
        """Set the inputs ``in_y[k]`` (K, 3), ``in_t[k]`` (K,) at every step, read all outputs
        and ``valid``, doStep to the next instant. Returns the outputs as in :meth:`run` plus
        ``valid`` (K,) bool and ``status`` (K,) int, the status of the output read."""
        step_t = np.asarray(step_t, float)
        K = len(step_t)
        out = {"r_hat": np.empty((K, 3)), "v_hat": np.empty((K, 3)), "a_hat": np.empty((K, 3)),
               "T_A": np.empty(K), "r_hat_std": np.empty((K, 3)),
               "V": np.empty((K, self.M * self.N)), "valid": np.empty(K, bool),
               "status": np.empty(K, int)}
        h = np.append(np.diff(step_t), 1e-3)
        for k in range(K):
            self.set_fix(in_y[k], in_t[k])
            out["status"][k] = self._call("fmi3GetFloat64" if self.fmi3 else "fmi2GetReal",
                                          self._out_vr, self._out)
            o = self._out
            out["r_hat"][k], out["v_hat"][k], out["a_hat"][k] = o[0:3], o[3:6], o[6:9]
            out["T_A"][k], out["r_hat_std"][k], out["V"][k] = o[9], o[10:13], o[13:]
            out["valid"][k] = self.valid()
            self.step(step_t[k], h[k])
        return out

    def run(self, fix_t, fix_y, step_t, read=None):
        """Drive the run: at every step set the newest fix, read the outputs, doStep.

        ``read`` (bool array, shape (K,)) selects the steps whose outputs are read (all by
        default). The step sizes are chosen so that the FMU's time is exactly ``step_t[k]``.
        Returns dict of arrays r_hat, v_hat, a_hat, r_hat_std (K, 3), T_A (K,), V (K, M*N) (NaN
        rows where not read).
        """
        step_t = np.asarray(step_t, float)
        K = len(step_t)
        idx = latest_fix(fix_t, step_t)
        out = {"r_hat": np.full((K, 3), np.nan), "v_hat": np.full((K, 3), np.nan),
               "a_hat": np.full((K, 3), np.nan), "T_A": np.full(K, np.nan),
               "r_hat_std": np.full((K, 3), np.nan), "V": np.full((K, self.M * self.N), np.nan)}
        h = np.diff(step_t)
        h = np.append(h, h[-1] if len(h) else 1e-3)
        for k in range(K):
            self.set_fix(fix_y[idx[k]], fix_t[idx[k]])
            if read is None or read[k]:
                o = self.outputs()
                for key in out:
                    out[key][k] = o[key]
            self.step(step_t[k], h[k])
        return out

    def free(self):
        """Free the instance; FMI 2: check the FMU gave back every block it got (FMU states
        the test took must be freed before)."""
        if not self.freed:
            self.fmu.freeInstance()
            self.freed = True
            if not self.fmi3:
                assert not self.blocks and not self.bad_frees, \
                    f"FMI 2 memory callbacks: {len(self.blocks)} blocks not freed, " \
                    f"{self.bad_frees} frees of blocks the FMU did not get"


@pytest.fixture
def controller(extracted):
    """Factory: controller(version, **parameters) -> Controller; all are freed afterwards."""
    made = []

    def make(version, **kwargs):
        c = Controller(extracted(version), **kwargs)
        made.append(c)
        return c

    yield make
    for c in made:
        c.free()


def reference_run(mode, fix_t, fix_y, step_t, T_M=0.1, t_d_hat=0.02, r_tx=(100.0, -100.0, 0.0),
                  horizon=HORIZON, M=30, N=30, sigma_n=0.0, outlier_gate=OUTLIER_GATE):
    """The Python controller driven as the FMU is (the newest fix set at every step): r_hat,
    v_hat, a_hat, r_hat_std (K, 3), T_A (K,), V (K, M*N) and valid (K,)."""
    c = RISController(mode, T_M, t_d_hat, M, N, r_tx=r_tx, horizon=horizon, sigma_n=sigma_n,
                      outlier_gate=outlier_gate)
    idx = latest_fix(fix_t, step_t)
    K = len(step_t)
    out = {"r_hat": np.empty((K, 3)), "v_hat": np.empty((K, 3)), "a_hat": np.empty((K, 3)),
           "T_A": np.empty(K), "r_hat_std": np.empty((K, 3)), "V": np.empty((K, M * N)),
           "valid": np.empty(K, bool)}
    for k in range(K):
        c.step(step_t[k], fix_y[idx[k]], fix_t[idx[k]])
        for key in out:
            out[key][k] = getattr(c, key)
    return out


def check_voltages(V, r_hat, lut, geometry, r_tx, chunk=500):
    """Assert the FMU's V (K, M*N) equals the reference LUT output for the positions r_hat.

    Where the reference phase lies within BOUNDARY_TOL of a bin edge either neighbouring bin's
    voltage is accepted. Rows of V that are NaN (steps not read) must be excluded by the caller.
    Returns the number of such boundary cases.
    """
    L = lut.bins
    boundary = 0
    tx = distances(geometry.cells, r_tx)
    for start in range(0, len(V), chunk):
        phi = phases(geometry, r_tx, r_hat[start:start + chunk], tx_distances=tx)
        got = V[start:start + chunk]
        x = (phi + PI) * (L / TWO_PI)
        edge = np.rint(x)
        near = np.abs(x - edge) * (TWO_PI / L) <= BOUNDARY_TOL
        lower = lut.voltages[np.clip(edge.astype(int) - 1, 0, L - 1)]
        upper = lut.voltages[np.clip(edge.astype(int), 0, L - 1)]
        expected = lut.voltage(phi)
        exact = np.abs(got - expected) <= V_TOL
        either = near & ((np.abs(got - lower) <= V_TOL) | (np.abs(got - upper) <= V_TOL))
        ok = exact | either
        if not ok.all():
            k, i = np.argwhere(~ok)[0]
            raise AssertionError(f"V mismatch at step {start + k}, cell {i}: FMU {got[k, i]!r}, "
                                 f"reference {expected[k, i]!r} (phase {phi[k, i]!r} rad)")
        boundary += int(near.sum())
        BOUNDARY_STATS["other_bin"] += int((near & ~exact).sum())
    BOUNDARY_STATS["cases"] += boundary
    BOUNDARY_STATS["compared"] += V.size
    return boundary


def reference_geometry(M=30, N=30, frequency=3.5e9, normal=(1, 0, 0), axis_m=(0, 1, 0),
                       axis_n=(0, 0, 1)):
    return RISGeometry(M=M, N=N, frequency=frequency, normal=normal, axis_m=axis_m, axis_n=axis_n)


@pytest.fixture(scope="session")
def check():
    """The reference helpers, for the test modules (conftest is not importable by name)."""
    from types import SimpleNamespace
    return SimpleNamespace(reference_run=reference_run, check_voltages=check_voltages,
                           reference_geometry=reference_geometry, R_HAT_TOL=R_HAT_TOL,
                           V_TOL=V_TOL, Controller=Controller, MODE_VALUES=MODE_VALUES,
                           Extracted=Extracted, FUZZ_STATS=FUZZ_STATS)
