"""The RISChannel plant FMU (FMI 2 and 3) against its Python twins: the DelayLine and Backscatter
blocks (P_r) and the reference engine's ideal benchmark (P_ideal), plus conformance, bad inputs,
FMU states and independent instances (docs/plant-fmus.md, "RISChannel")."""

import os
import shutil
import subprocess
from ctypes import CDLL, POINTER, Structure, c_double
from decimal import Decimal, getcontext
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions)
from fmpy.fmi3 import FMU3Slave
from scipy.special import beta

from ris_predictive_control.controller.beamformer import phases
from ris_predictive_control.controller.lut import PhaseLUT
from ris_predictive_control.cosim.engines.reference import Plant
from ris_predictive_control.physics import constants as k
from ris_predictive_control.physics.cell import reflection_coefficient
from ris_predictive_control.physics.geometry import RISGeometry
from ris_predictive_control.plant.backscatter import Backscatter, Channel, cosine_power_integral
from ris_predictive_control.plant.delay import DelayLine, delay_steps

from plant_fmus import Callbacks2, Logger2, assert_conformant, built

VERSIONS = (2, 3)
T = 1e-3                  # s, the communication step
DB_TOL = 1e-9             # dB, FMU against the Python blocks
POWER = {"coherent": 1, "paper": 2}
REFLECTION = {"ideal": 1, "varactor": 2}
FALLBACK_DBM = -300.0     # constants.h: the outputs before any valid input

@pytest.fixture(scope="module")
def unzipped(tmp_path_factory):
    cache = {}

    def get(version):
        if version not in cache:
            path = built("RISChannel", version)
            directory = extract(str(path), str(tmp_path_factory.mktemp(f"channel{version}")))
            cache[version] = SimpleNamespace(path=path, dir=directory,
                                             md=read_model_description(directory))
        return cache[version]

    yield get
    for item in cache.values():
        shutil.rmtree(item.dir, ignore_errors=True)


class ChannelFMU:
    """One RISChannel instance: parameters set where FMI allows, messages collected as
    (status, category, text); FMI 2 memory goes through counting callbacks."""

    def __init__(self, fmu, name="channel", M=30, N=30, initialize=True, **parameters):
        self.x, self.fmi3 = fmu, fmu.md.fmiVersion.startswith("3")
        self.M, self.N = M, N
        self.vars = {v.name: v for v in fmu.md.modelVariables}
        self.messages = []
        cls = FMU3Slave if self.fmi3 else FMU2Slave
        self.fmu = cls(guid=fmu.md.guid, unzipDirectory=fmu.dir, modelIdentifier="RISChannel",
                       instanceName=name)
        if self.fmi3:
            self.fmu.instantiate(loggingOn=True, logMessage=self._log3)
        else:
            self.blocks = set()
            self._callbacks = Callbacks2(Logger2(self._log2),
                                         fmi2CallbackAllocateMemoryTYPE(self._allocate),
                                         fmi2CallbackFreeMemoryTYPE(self._free), None, None)
            self.fmu.instantiate(loggingOn=True,
                                 callbacks=fmi2CallbackFunctions.from_buffer(self._callbacks))
        self.parameters = parameters
        self.in_vr = self.refs("p", 3) + self.refs("r_hat", 3) + self.refs("V", M * N)
        self.out_vr = self.refs("P_r") + self.refs("P_ideal") + self.refs("loss")
        self.time = 0.0
        self.freed = False
        if initialize:
            self.initialize()

    def _allocate(self, nobj, size):
        pointer = calloc(nobj, size)
        self.blocks.add(pointer)
        return pointer

    def _free(self, pointer):
        self.blocks.discard(pointer)
        free(pointer)

    def _log3(self, env, status, category, message):
        self.messages.append((status, category.decode(), message.decode()))

    def _log2(self, env, name, status, category, fmt, message):
        self.messages.append((status, category.decode(), (message if fmt == b"%s" else fmt)
                              .decode()))

    def warnings(self):
        return [m for s, c, m in self.messages if s == 1 and c == "logStatusWarning"]

    def errors(self):
        return [m for s, _, m in self.messages if s >= 3]

    def refs(self, name, count=1):
        if name in self.vars:
            return [self.vars[name].valueReference]
        elements = sorted((tuple(int(i) for i in n[len(name) + 1:-1].split(",")),
                           v.valueReference) for n, v in self.vars.items()
                          if n.startswith(name + "["))
        assert len(elements) == count, (name, len(elements), count)
        return [vr for _, vr in elements]

    def initialize(self):
        p = self.parameters
        if self.fmi3:
            if (self.M, self.N) != (30, 30):
                self.fmu.enterConfigurationMode()
                self.fmu.setUInt64(self.refs("M") + self.refs("N"), [self.M, self.N])
                self.fmu.exitConfigurationMode()
            self.fmu.enterInitializationMode(startTime=0.0)
        else:
            self.fmu.setupExperiment(startTime=0.0)
            self.fmu.enterInitializationMode()
        for name in ("power", "reflection"):
            if name in p:
                value = {"power": POWER, "reflection": REFLECTION}[name][p[name]]
                (self.fmu.setInt64 if self.fmi3 else self.fmu.setInteger)(self.refs(name),
                                                                           [value])
        for name in ("f", "p_tx", "q", "t_d", "r_tx", "ris_normal", "ris_axis_m", "ris_axis_n"):
            if name in p:
                values = [float(v) for v in np.atleast_1d(p[name])]
                self.set_real(self.refs(name, len(values)), values)
        if "lut_file" in p:
            self.fmu.setString(self.refs("lut_file"), [str(p["lut_file"])])
        if "M" in p and not self.fmi3:
            self.fmu.setInteger(self.refs("M"), [int(p["M"])])
        self.fmu.exitInitializationMode()

    def set_real(self, vr, values):
        if self.fmi3:
            self.fmu.setFloat64(vr, list(values))
        else:
            self.fmu.setReal(vr, list(values))

    def set_inputs(self, p, r_hat, V):
        values = np.concatenate([p, r_hat, V]).tolist()
        if self.fmi3:     # one value reference per array: V's M * N values follow r_hat's
            self.fmu.setFloat64(self.refs("p") + self.refs("r_hat") + self.refs("V"), values)
        else:
            self.fmu.setReal(self.in_vr, values)

    def outputs(self):
        """(P_r, P_ideal, loss, valid) at the current time."""
        if self.fmi3:
            values = self.fmu.getFloat64(self.out_vr, 3)
            valid = self.fmu.getBoolean(self.refs("valid"), 1)[0]
        else:
            values = self.fmu.getReal(self.out_vr)
            valid = self.fmu.getBoolean(self.refs("valid"))[0]
        return (*values, bool(valid))

    def step(self, h=T):
        self.fmu.doStep(currentCommunicationPoint=self.time, communicationStepSize=h)
        self.time += h

    def run(self, p, r_hat, V):
        """Set the inputs of every step, read the outputs, doStep: arrays P_r, P_ideal, loss
        (K,) and valid (K,)."""
        out = np.empty((len(p), 4))
        for i in range(len(p)):
            self.set_inputs(p[i], r_hat[i], V[i])
            out[i] = self.outputs()
            self.step()
        return {"P_r": out[:, 0], "P_ideal": out[:, 1], "loss": out[:, 2],
                "valid": out[:, 3].astype(bool)}

    def free(self):
        if self.freed:
            return
        self.freed = True
        self.fmu.terminate()
        self.fmu.freeInstance()
        if not self.fmi3:
            assert not self.blocks, f"{len(self.blocks)} blocks not given back"


@pytest.fixture
def channel(unzipped):
    made = []

    def make(version, **kwargs):
        c = ChannelFMU(unzipped(version), **kwargs)
        made.append(c)
        return c

    yield make
    for c in made:
        c.free()


def ue_run(K=300, M=30, N=30, frequency=k.FREQUENCY, sigma=0.5, seed=3):
    """A UE1-like path (from [10, 50, -30] m at 20 m/s along x, -4 m/s^2 along y) sampled every
    T, the noisy positions r_hat the settings were computed for and their LUT voltages V."""
    t = np.arange(K) * T
    p = np.array([10.0, 50.0, -30.0]) + np.outer(t, [20.0, 0.0, 0.0]) \
        + 0.5 * np.outer(t * t, [0.0, -4.0, 0.0])
    r_hat = p + np.random.default_rng(seed).normal(0.0, sigma, p.shape)
    geometry = RISGeometry(M, N, frequency)
    V = PhaseLUT.default().voltage(phases(geometry, k.R_TX, r_hat))
    return p, r_hat, V


def python_reference(p, r_hat, V, power, reflection, t_d, M=30, N=30, frequency=k.FREQUENCY,
                     q=k.BS_PATTERN_Q, p_tx=k.P_TX):
    """P_r of the DelayLine + Backscatter blocks, stepped, and P_ideal of the reference
    engine's ideal benchmark, dBm (K,) each."""
    geometry = RISGeometry(M, N, frequency)
    channel = Channel(geometry, k.R_TX, p_tx, q)
    delay = DelayLine(delay_steps(t_d, T), {"V": ("V", (M * N,)), "r_hat": ("m", (3,))})
    plant = Backscatter(channel, power, reflection)       # the cell as designed, whatever f
    P_r = np.empty(len(p))
    for i in range(len(p)):
        delay.inputs["V"].set(V[i])
        delay.inputs["r_hat"].set(r_hat[i])
        delay.step(i, i * T)
        plant.inputs["p"].set(p[i])
        plant.inputs["r_hat"].set(delay.outputs["r_hat"].value)
        plant.inputs["V"].set(delay.outputs["V"].value)
        plant.step(i, i * T)
        P_r[i] = plant.outputs["P"].value
    cfg = SimpleNamespace(M=M, N=N, frequency=frequency, r_tx=k.R_TX, p_tx=p_tx, q=q,
                          reflection=reflection, power=power, bits=None)
    P_ideal = Plant(cfg, PhaseLUT.default()).power_dbm(channel.terms(p), p)
    return P_r, P_ideal


def assert_close(name, fmu, reference):
    diff = float(np.max(np.abs(fmu - reference)))
    if os.environ.get("RIS_REPORT_DIFFS"):
        print(f"RISChannel {name}: max |FMU - Python| = {diff:.3g} dB")
    assert diff <= DB_TOL, f"{name}: max |FMU - Python| = {diff:.3g} dB"


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("power", POWER)
@pytest.mark.parametrize("reflection", REFLECTION)
def test_equals_python_blocks_with_delay(channel, version, power, reflection):
    p, r_hat, V = ue_run()
    c = channel(version, power=power, reflection=reflection, t_d=0.02)
    out = c.run(p, r_hat, V)
    P_r, P_ideal = python_reference(p, r_hat, V, power, reflection, 0.02)
    assert out["valid"].all() and not c.warnings() and not c.errors()
    assert_close("P_r", out["P_r"], P_r)
    assert_close("P_ideal", out["P_ideal"], P_ideal)
    np.testing.assert_allclose(out["loss"], out["P_ideal"] - out["P_r"], rtol=0, atol=1e-12)
    # the test can fail: the delay matters here, and the benchmark differs from P_r
    undelayed, _ = python_reference(p, r_hat, V, power, reflection, 0.0)
    assert np.max(np.abs(undelayed - P_r)) > 1e3 * DB_TOL
    assert np.mean(np.abs(out["loss"][20:])) > 1e3 * DB_TOL


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("reflection", REFLECTION)
def test_equals_python_blocks_without_delay(channel, version, reflection):
    """t_d = 0, with a BS pattern exponent on the tgamma branch and another p_tx."""
    p, r_hat, V = ue_run(K=120)
    c = channel(version, power="coherent", reflection=reflection, t_d=0.0, q=20.0, p_tx=3.0)
    out = c.run(p, r_hat, V)
    P_r, P_ideal = python_reference(p, r_hat, V, "coherent", reflection, 0.0, q=20.0, p_tx=3.0)
    assert_close("P_r", out["P_r"], P_r)
    assert_close("P_ideal", out["P_ideal"], P_ideal)


@pytest.mark.parametrize("power", POWER)
@pytest.mark.parametrize("reflection", REFLECTION)
def test_fmi3_other_size_and_frequency(channel, power, reflection):
    """7 x 11 cells at a 3 GHz carrier (the cell stays the 3.5 GHz design, as in Python)."""
    p, r_hat, V = ue_run(K=150, M=7, N=11, frequency=3e9)
    c = channel(3, M=7, N=11, power=power, reflection=reflection, t_d=0.02, f=3e9)
    out = c.run(p, r_hat, V)
    P_r, P_ideal = python_reference(p, r_hat, V, power, reflection, 0.02, M=7, N=11,
                                    frequency=3e9)
    assert_close("P_r", out["P_r"], P_r)
    assert_close("P_ideal", out["P_ideal"], P_ideal)


@pytest.mark.parametrize("version", VERSIONS)
def test_delay_acts_on_the_communication_grid(channel, version):
    """t_d = 2.5 T: the setting in effect is the newest at least t_d old, 3 steps back."""
    p, r_hat, V = ue_run(K=40)
    c = channel(version, reflection="varactor", t_d=2.5 * T)
    out = c.run(p, r_hat, V)
    P_r, _ = python_reference(p, r_hat, V, "coherent", "varactor", 3 * T)
    assert_close("P_r", out["P_r"], P_r)


@pytest.fixture(scope="module")
def cell_library(unzipped, tmp_path_factory):
    """The FMU's own cell.c (from its sources/) compiled alone, to call it with ctypes."""
    compiler = shutil.which("cc") or shutil.which("gcc")
    if not compiler:
        pytest.skip("no C compiler")
    sources = Path(unzipped(3).dir) / "sources"
    library = tmp_path_factory.mktemp("cell") / "cell.so"
    subprocess.run([compiler, "-std=c99", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Werror",
                    "-ffp-contract=off", "-shared", "-fPIC", str(sources / "cell.c"), "-o",
                    str(library), "-lm"], check=True)
    lib = CDLL(str(library))
    lib.cosinePowerIntegral.restype = c_double
    lib.cosinePowerIntegral.argtypes = [c_double]
    lib.cellModelInit.argtypes = [POINTER(_CellModel), c_double]
    lib.cellReflection.restype = _Complex
    lib.cellReflection.argtypes = [POINTER(_CellModel), c_double]
    return lib


class _Complex(Structure):
    _fields_ = [("re", c_double), ("im", c_double)]


class _CellModel(Structure):
    _fields_ = [("omega", c_double), ("yPatch", _Complex), ("ySlab", _Complex)]


def wallis(q):
    """int_0^{pi/2} cos^q for an integer q by I_q = (q - 1) / q I_{q-2}, in 40 digits:
    independent of both branches of the C function (and of scipy, whose beta loses ~1e-10
    relative at q ~ 1e5 through its lgamma differences)."""
    getcontext().prec = 40
    value = Decimal(1) if q % 2 else Decimal("1.570796326794896619231321691639751442099")
    for n in range(2 - q % 2, q + 1, 2):
        value = value * (n - 1) / n if n > 1 else value
    return value


def test_bs_pattern_normalisation(cell_library):
    """0.5 B((q + 1) / 2, 1 / 2) on both branches of the C function and its Python twin (tgamma
    below (q + 1) / 2 = 20, Stirling's series above) to 1e-12 relative."""
    for q in (0, 1, 2, 7, 38, 39, 40, 100, 101, 1000, 250000):
        expected = wallis(q)
        for function in (cell_library.cosinePowerIntegral, cosine_power_integral):
            got = Decimal(function(float(q)))
            assert abs(got - expected) <= Decimal(1e-13) * expected, (q, got, expected)
    for q in (0.5, 7.5, 38.999, 39.001, 100.3, 300.7):       # where scipy is exact enough
        expected = 0.5 * beta((q + 1) / 2, 0.5)
        assert abs(cell_library.cosinePowerIntegral(q) - expected) <= 1e-12 * expected, q
        assert cosine_power_integral(q) == pytest.approx(expected, rel=1e-12, abs=0), q


def test_cell_model_matches_python(cell_library):
    model = _CellModel()
    cell_library.cellModelInit(model, k.FREQUENCY)
    voltages = np.linspace(k.V_MIN, k.V_MAX, 241)
    expected = reflection_coefficient(voltages)
    got = np.array([complex(g.re, g.im) for g in
                    (cell_library.cellReflection(model, v) for v in voltages)])
    assert np.max(np.abs(got - expected)) <= 1e-13
    assert np.ptp(np.angle(got)) > 1.0          # the phase does move with V


@pytest.mark.parametrize("version", VERSIONS)
def test_conformance(unzipped, version):
    assert_conformant(unzipped(version).path, version)


@pytest.mark.parametrize("version", VERSIONS)
def test_fallback_before_any_position(channel, version):
    c = channel(version)
    assert c.outputs() == (FALLBACK_DBM, FALLBACK_DBM, 0.0, False)
    c.step()
    assert c.outputs() == (FALLBACK_DBM, FALLBACK_DBM, 0.0, False)
    assert not c.warnings()


def bad_inputs(version):
    """(name, p, r_hat, V) of inputs that must be rejected under varactor reflection."""
    geometry = RISGeometry()
    p, r_hat, V = ue_run(K=1)
    cell = geometry.cells[417]
    nan_v, negative_v, high_v = V[0].copy(), V[0].copy(), V[0].copy()
    nan_v[5], negative_v[6], high_v[7] = np.nan, -1e-3, k.V_MAX + 1e-6
    return [("p NaN", [np.nan, 1.0, 2.0], r_hat[0], V[0]),
            ("p inf", [np.inf, 1.0, 2.0], r_hat[0], V[0]),
            ("p far", [2e6, 0.0, 0.0], r_hat[0], V[0]),
            ("p at a cell", cell, r_hat[0], V[0]),
            ("p near a cell", cell + [1e-7, 0.0, 0.0], r_hat[0], V[0]),
            ("V NaN", p[0], r_hat[0], nan_v),
            ("V negative", p[0], r_hat[0], negative_v),
            ("V above V_MAX", p[0], r_hat[0], high_v)]


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("case", range(8))
def test_bad_inputs_hold_the_outputs(channel, version, case):
    name, bad_p, bad_r, bad_V = bad_inputs(version)[case]
    p, r_hat, V = ue_run(K=10)
    c = channel(version, reflection="varactor", t_d=0.0)
    good = c.run(p[:3], r_hat[:3], V[:3])
    held = (good["P_r"][-1], good["P_ideal"][-1], good["loss"][-1])
    for _ in range(3):                          # one warning for the run of bad steps
        c.set_inputs(bad_p, bad_r, bad_V)
        P_r, P_ideal, loss, valid = c.outputs()
        assert (P_r, P_ideal, loss) == held and not valid, name
        c.step()
    assert len(c.warnings()) == 1, (name, c.warnings())
    assert "rejected" in c.warnings()[0] and "valid = false" in c.warnings()[0]
    after = c.run(p[3:6], r_hat[3:6], V[3:6])   # valid again with valid inputs
    assert after["valid"].all() and np.isfinite(after["P_r"]).all(), name
    P_r, _ = python_reference(p[3:6], r_hat[3:6], V[3:6], "coherent", "varactor", 0.0)
    assert_close("P_r", after["P_r"], P_r)


@pytest.mark.parametrize("version", VERSIONS)
def test_non_finite_r_hat_is_rejected_only_under_ideal_reflection(channel, version):
    p, r_hat, V = ue_run(K=2)
    for reflection, rejected in (("ideal", True), ("varactor", False)):
        c = channel(version, reflection=reflection, t_d=0.0)
        c.run(p[:1], r_hat[:1], V[:1])
        c.set_inputs(p[1], [np.nan, 0.0, 0.0], V[1])
        assert c.outputs()[3] is not rejected
        assert len(c.warnings()) == int(rejected)
        assert all(np.isfinite(c.outputs()[:3]))


@pytest.mark.parametrize("version", VERSIONS)
def test_bad_first_input_keeps_the_fallback(channel, version):
    p, r_hat, V = ue_run(K=1)
    c = channel(version, reflection="varactor")
    c.set_inputs([np.nan] * 3, r_hat[0], V[0])
    assert c.outputs() == (FALLBACK_DBM, FALLBACK_DBM, 0.0, False)
    assert len(c.warnings()) == 1 and "nan" in c.warnings()[0].lower()


def test_wrong_v_size_is_an_error(channel):
    c = channel(3, M=7, N=11)
    with pytest.raises(Exception):
        c.fmu.setFloat64(c.refs("V"), [1.0] * 10)
    assert any("V needs 77 values" in e for e in c.errors()), c.errors()
    p, r_hat, V = ue_run(K=1, M=7, N=11)
    c.set_inputs(p[0], r_hat[0], V[0])            # the instance still works
    assert c.outputs()[3]


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("parameters, message", [
    ({"lut_file": "/no/such/lut.csv"}, "Cannot load the LUT"),
    ({"f": 0.0}, "f must be a positive frequency"),
    ({"f": -3e9}, "f must be a positive frequency"),
    ({"ris_normal": [1.0, 1.0, 0.0]}, "Invalid RIS orientation"),
    ({"r_tx": [0.0, 0.0, 0.0]}, "r_tx"),
    ({"p_tx": 0.0}, "p_tx"),
    ({"t_d": -1e-3}, "t_d"),
])
def test_bad_parameters_log_an_error(unzipped, version, parameters, message):
    c = ChannelFMU(unzipped(version), initialize=False, **parameters)
    with pytest.raises(Exception):
        c.initialize()
    assert any(message in e for e in c.errors()), c.errors()
    c.fmu.freeInstance()


def test_size_parameters_are_errors(unzipped):
    c3 = ChannelFMU(unzipped(3), initialize=False)
    c3.fmu.enterConfigurationMode()
    with pytest.raises(Exception):
        c3.fmu.setUInt64(c3.refs("M"), [0])
    assert any("M must be in 1..4096" in e for e in c3.errors()), c3.errors()
    c3.fmu.freeInstance()
    c2 = ChannelFMU(unzipped(2), initialize=False)
    c2.fmu.setupExperiment(startTime=0.0)
    c2.fmu.enterInitializationMode()
    with pytest.raises(Exception):
        c2.fmu.setInteger(c2.refs("M"), [0])
    assert any("fixed to 30" in e for e in c2.errors()), c2.errors()
    c2.fmu.freeInstance()


@pytest.mark.parametrize("version", VERSIONS)
def test_fmu_state_round_trip(channel, version):
    """The delay line's records are part of the state: restored, the same inputs give the same
    outputs, bit for bit, in this instance (get / set) and in another one (serialized)."""
    p, r_hat, V = ue_run(K=80)
    c = channel(version, reflection="varactor", t_d=0.02)
    c.run(p[:40], r_hat[:40], V[:40])
    state = c.fmu.getFMUState()
    blob = c.fmu.serializeFMUState(state)
    time = c.time
    first = c.run(p[40:], r_hat[40:], V[40:])
    c.fmu.setFMUState(state)
    c.time = time
    again = c.run(p[40:], r_hat[40:], V[40:])
    c.fmu.freeFMUState(state)
    other = channel(version, name="other", reflection="varactor", t_d=0.0)
    other.run(p[:5], r_hat[:5], V[:5])
    restored = other.fmu.deserializeFMUState(blob)
    other.fmu.setFMUState(restored)
    other.fmu.freeFMUState(restored)
    other.time = time
    third = other.run(p[40:], r_hat[40:], V[40:])
    for key in ("P_r", "P_ideal", "loss", "valid"):
        np.testing.assert_array_equal(again[key], first[key])
        np.testing.assert_array_equal(third[key], first[key])
    P_r, _ = python_reference(p, r_hat, V, "coherent", "varactor", 0.02)
    assert_close("P_r", first["P_r"], P_r[40:])


@pytest.mark.parametrize("version", VERSIONS)
def test_corrupt_serialized_state_is_refused(channel, version):
    p, r_hat, V = ue_run(K=30)
    c = channel(version, t_d=0.02)
    c.run(p, r_hat, V)
    state = c.fmu.getFMUState()
    blob = bytes(c.fmu.serializeFMUState(state))
    c.fmu.freeFMUState(state)
    for bad in (blob[:-3], blob[:len(blob) // 2], blob + b"\0"):
        with pytest.raises(Exception):
            c.fmu.deserializeFMUState(bytearray(bad))
    c.set_inputs(p[-1], r_hat[-1], V[-1])
    assert c.outputs()[3]


@pytest.mark.parametrize("version", VERSIONS)
def test_two_instances_are_independent(channel, version):
    p, r_hat, V = ue_run(K=60)
    a = channel(version, name="a", reflection="ideal", t_d=0.02)
    b = channel(version, name="b", reflection="varactor", power="paper", t_d=0.0)
    out_a, out_b = np.empty(len(p)), np.empty(len(p))
    for i in range(len(p)):                     # interleaved, the second with other inputs
        a.set_inputs(p[i], r_hat[i], V[i])
        b.set_inputs(p[-1 - i], r_hat[-1 - i], V[-1 - i])
        out_a[i], out_b[i] = a.outputs()[0], b.outputs()[0]
        a.step()
        b.step()
    P_a, _ = python_reference(p, r_hat, V, "coherent", "ideal", 0.02)
    P_b, _ = python_reference(p[::-1], r_hat[::-1], V[::-1], "paper", "varactor", 0.0)
    assert_close("P_r", out_a, P_a)
    assert_close("P_r", out_b, P_b)
