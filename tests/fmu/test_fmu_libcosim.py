"""An independent importer runs the FMI 2 FMU: libcosim (the Open Simulation Platform's C++
co-simulation library, through libcosimpy) gives outputs identical, bit for bit, to fmpy's for
the same input sequence - irregular fixes, bad fixes and a dropout beyond the horizon included.

libcosim transfers the inputs set by its override manipulator before each step and reads the
outputs after it; its time is integer nanoseconds, so the fmpy run steps from k T to (k + 1) T
computed as libcosim does (k * 1e6 / 1e9 s). Skipped when libcosimpy is not installed.
"""

import math

import numpy as np
import pytest

libcosimpy = pytest.importorskip("libcosimpy", reason="libcosimpy is not installed "
                                 "(pip install libcosimpy): no independent importer to compare")

from fmpy.fmi2 import FMU2Slave  # noqa: E402
from libcosimpy.CosimEnums import CosimVariableCausality, CosimVariableType  # noqa: E402
from libcosimpy.CosimExecution import CosimExecution  # noqa: E402
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level  # noqa: E402
from libcosimpy.CosimManipulator import CosimManipulator  # noqa: E402
from libcosimpy.CosimObserver import CosimObserver  # noqa: E402
from libcosimpy.CosimSlave import CosimLocalSlave  # noqa: E402

STEP_NS = 1_000_000          # 1 ms
K = 2100
INPUTS = [1000, 1001, 1002, 1050]     # y[1,1..3], y_time[1]
OUTPUTS = list(range(25, 34)) + [9] + list(range(100, 1000))     # r_hat, v_hat, a_hat, T_A, V


def seconds(k):
    return k * STEP_NS / 1e9


def inputs():
    """Fixes roughly every 100 ms with jitter, a NaN fix, a backwards one, and none from
    about 0.5 s to 1.9 s (beyond the 1 s horizon)."""
    rng = np.random.default_rng(8)
    fix_k = np.concatenate([[0], np.arange(100, 600, 100) + rng.integers(-20, 20, 5),
                            [1900, 2000]])
    rows, held = [], None
    for k in range(K):
        if k in fix_k:
            t = seconds(k)
            held = [10.0 + 20.0 * t, 50.0 - 2.0 * t * t + rng.normal(0, 0.1), -30.0, t]
        row = list(held)
        if 250 <= k < 260:
            row[1] = math.nan
        if 400 <= k < 420:
            row[3] = seconds(100)
        rows.append(row)
    return rows


def run_libcosim(path, rows):
    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_step_size(step_size=STEP_NS)
    index = execution.add_local_slave(local_slave=CosimLocalSlave(fmu_path=str(path),
                                                                  instance_name="controller"))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    override = CosimManipulator.create_override()
    execution.add_manipulator(manipulator=override)
    variables = {v.name.decode(): v for v in execution.slave_variables(index)}
    valid = variables["valid"]
    assert (valid.type, valid.causality) == (CosimVariableType.BOOLEAN.value,
                                             CosimVariableCausality.OUTPUT.value)
    real, flags = [], []
    for row in rows:
        override.slave_real_values(index, INPUTS, row)
        execution.step(1)
        real.append(observer.last_real_values(index, OUTPUTS))
        flags.append(observer.last_boolean_values(index, [valid.reference])[0])
    return np.array(real), np.array(flags, bool)


def run_fmpy(fmu, rows):
    slave = FMU2Slave(guid=fmu.md.guid, unzipDirectory=fmu.dir, modelIdentifier="RISController",
                      instanceName="controller")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    real, flags = [], []
    for k, row in enumerate(rows):
        slave.setReal(INPUTS, row)
        slave.doStep(seconds(k), seconds(k + 1) - seconds(k))
        real.append(slave.getReal(OUTPUTS))
        flags.append(slave.getBoolean([36])[0])
    slave.terminate()
    slave.freeInstance()
    return np.array(real), np.array(flags, bool)


def test_libcosim_equals_fmpy_on_the_fmi2_fmu(extracted):
    fmu = extracted(2)
    rows = inputs()
    real, valid = run_libcosim(fmu.path, rows)
    expected, expected_valid = run_fmpy(fmu, rows)
    assert np.isfinite(real).all()
    np.testing.assert_array_equal(real, expected)
    np.testing.assert_array_equal(valid, expected_valid)
    assert valid.sum() > K // 2 and not valid[250:260].any() and not valid[400:420].any()
    assert not valid[1600:1899].any()                   # the look-ahead capped at the horizon
    assert valid[1900:].all()
