"""What the plant FMU tests share: the built FMU or a skip, its extraction once per session, an
fmpy driver of one instance that keeps the FMU's log messages, and the #define values of the
C headers whose constants the Python twins must equal."""

import importlib.util
import os
import re
import shutil
import subprocess
import sys
from ctypes import CFUNCTYPE, Structure, c_char_p, c_int, c_void_p
from pathlib import Path

import pytest
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions)
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from ris_predictive_control.plant.fmu import plant_fmu_path

REPO = Path(__file__).parents[2]
TABLE_VECTORS = REPO / "tests" / "vectors" / "tables"    # the shared bad tables
VERSIONS = (2, 3)
T = 1e-3        # s, the communication step
TOL = 1e-12     # m

# the FMU calls the FMI 2 logger as logger(env, name, status, category, "%s", message)
Logger2 = CFUNCTYPE(None, c_void_p, c_char_p, c_int, c_char_p, c_char_p, c_char_p)


class Callbacks2(Structure):
    """fmi2CallbackFunctions with a logger of fixed arity (ctypes cannot take a variadic one)."""
    _fields_ = [("logger", Logger2), ("allocateMemory", fmi2CallbackAllocateMemoryTYPE),
                ("freeMemory", fmi2CallbackFreeMemoryTYPE), ("stepFinished", c_void_p),
                ("componentEnvironment", c_void_p)]


def built(model, version):
    """The built FMU's path; the test is skipped without it (failed with RIS_REQUIRE_FMUS=1)."""
    try:
        return plant_fmu_path(model, version)
    except FileNotFoundError as exc:
        if os.environ.get("RIS_REQUIRE_FMUS", "") not in ("", "0"):
            pytest.fail(f"RIS_REQUIRE_FMUS=1: the FMU is required, not skipped: {exc}")
        pytest.skip(str(exc))


def extractor(tmp_path_factory, model, prefix):
    """version -> (path, folder, model description) of the model's FMU, extracted once."""
    cache = {}

    def get(version):
        if version not in cache:
            path = built(model, version)
            folder = extract(str(path), str(tmp_path_factory.mktemp(f"{prefix}{version}")))
            cache[version] = (path, folder, read_model_description(folder))
        return cache[version]
    return get


class PlantInstance:
    """One instance of a plant FMU driven through fmpy; log messages (status, text) in
    ``messages``. Subclasses set parameters in ``set``."""

    def __init__(self, unzipped, version, model, name):
        _, folder, md = unzipped(version)
        self.fmi3 = version == 3
        self.messages = []
        cls = FMU3Slave if self.fmi3 else FMU2Slave
        self.fmu = cls(guid=md.guid, unzipDirectory=folder, modelIdentifier=model,
                       instanceName=name)
        self.vars = {v.name: v.valueReference for v in md.modelVariables}
        if self.fmi3:
            self.fmu.instantiate(loggingOn=True, logMessage=self._log3)
        else:
            self._callbacks = Callbacks2(Logger2(self._log2),
                                         fmi2CallbackAllocateMemoryTYPE(calloc),
                                         fmi2CallbackFreeMemoryTYPE(free), None, None)
            self.fmu.instantiate(loggingOn=True,
                                 callbacks=fmi2CallbackFunctions.from_buffer(self._callbacks))

    def _log3(self, env, status, category, message):
        self.messages.append((status, message.decode()))

    def _log2(self, env, name, status, category, fmt, message):
        self.messages.append((status, (message if fmt == b"%s" else fmt).decode()))

    def warnings(self):
        return [m for s, m in self.messages if s == 1]

    def errors(self):
        return [m for s, m in self.messages if s >= 3]

    def initialize(self, start_time=0.0, **params):
        if self.fmi3:
            self.fmu.enterInitializationMode(startTime=start_time)
        else:
            self.fmu.setupExperiment(startTime=start_time)
            self.fmu.enterInitializationMode()
        self.set(**params)
        self.fmu.exitInitializationMode()

    def set(self, **params):
        raise NotImplementedError

    def free(self):
        self.fmu.freeInstance()


class ModelInstance(PlantInstance):
    """A PlantInstance of the class's ``MODEL``, initialized at ``start_time`` with ``params``
    unless ``initialize`` is false."""

    MODEL = None

    def __init__(self, unzipped, version, name=None, start_time=0.0, initialize=True, **params):
        super().__init__(unzipped, version, self.MODEL, name or self.MODEL.lower())
        if initialize:
            self.initialize(start_time, **params)


def instances(cls, unzipped):
    """A fixture's body: yields make(version, **kwargs) -> a new cls instance, all freed after
    the test."""
    made = []

    def make(version, **kwargs):
        made.append(cls(unzipped, version, **kwargs))
        return made[-1]
    yield make
    for item in made:
        item.free()


def assert_conformant(path, version):
    """fmpy's validation finds nothing in the FMU at path and fmutool's check passes (skipped
    without fmu-manipulation-toolbox)."""
    assert validate_fmu(str(path)) == []
    if importlib.util.find_spec("fmu_manipulation_toolbox") is None:
        pytest.skip("fmu-manipulation-toolbox is not installed")
    fmutool = shutil.which("fmutool") or str(Path(sys.executable).parent / "fmutool")
    result = subprocess.run([fmutool, "-input", str(path), "-check"], capture_output=True,
                            text=True, timeout=120)
    log = result.stdout + result.stderr
    assert result.returncode == 0, log
    assert f"compliant with FMI-{version}.0" in log and "No semantic error" in log, log


def c_defines(path):
    """name -> the text of its value, for each ``#define NAME VALUE`` of a C header."""
    out = {}
    for line in path.read_text().splitlines():
        m = re.match(r"#define\s+(\w+)\s+(\S+)", line)
        if m:
            out[m.group(1)] = m.group(2)
    return out
