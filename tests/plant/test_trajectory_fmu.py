"""The UETrajectory FMUs (FMI 2 and 3) against the Python PositionSource and plant/tables.py:
the shipped table is UE1's realization 0; positions at fmpy's (k T) and libcosim's
(k 1e6 / 1e9 s) times with lead 0 and 2 ms; interpolation and clamping; bad parameters and the
shared bad tables (the C reader's message equals read_table's); FMU states; two instances;
fmpy's and fmutool's checks. Skipped when the plant FMUs are not built (failed with
RIS_REQUIRE_FMUS=1)."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from ris_predictive_control.plant.motion import PositionSource
from ris_predictive_control.plant.tables import position_at, read_table, write_table

from plant_fmus import (REPO, TABLE_VECTORS, TOL, VERSIONS, PlantInstance, T, assert_conformant,
                        extractor, instances)

SHIPPED = REPO / "plant" / "data" / "trajectory_ue1.csv"
VECTORS = TABLE_VECTORS


@pytest.fixture(scope="session")
def unzipped(tmp_path_factory):
    """version -> (path, folder, model description) of the extracted UETrajectory FMU."""
    return extractor(tmp_path_factory, "UETrajectory", "traj")


class Trajectory(PlantInstance):
    """One UETrajectory instance driven through fmpy; log messages in ``messages``."""

    def __init__(self, unzipped, version, name="ue", start_time=0.0, initialize=True, **params):
        super().__init__(unzipped, version, "UETrajectory", name)
        self.p_refs = [self.vars["p"]] if self.fmi3 else [self.vars[f"p[{i}]"] for i in (1, 2, 3)]
        if initialize:
            self.initialize(start_time, **params)

    def set(self, lead=None, trajectory_file=None):
        if lead is not None:
            (self.fmu.setFloat64 if self.fmi3 else self.fmu.setReal)([self.vars["lead"]],
                                                                      [lead])
        if trajectory_file is not None:
            self.fmu.setString([self.vars["trajectory_file"]], [str(trajectory_file)])

    def p(self):
        if self.fmi3:
            return np.array(self.fmu.getFloat64(self.p_refs, 3))
        return np.array(self.fmu.getReal(self.p_refs))

    def run(self, times):
        """p (K, 3) read at each of ``times``, stepping from one to the next (after the last
        by the last spacing)."""
        out = np.empty((len(times), 3))
        last = times[-1] - times[-2] if len(times) > 1 else T
        for k, t in enumerate(times):
            out[k] = self.p()
            h = times[k + 1] - t if k + 1 < len(times) else last
            self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        return out



@pytest.fixture
def trajectory(unzipped):
    yield from instances(Trajectory, unzipped)


def test_shipped_table_is_ue1_realization_0(tmp_path, unzipped):
    script = REPO / "fmu_src" / "UETrajectory" / "make_trajectory.py"
    out = tmp_path / "again.csv"
    subprocess.run([sys.executable, str(script), str(out)], check=True, capture_output=True)
    assert out.read_bytes() == SHIPPED.read_bytes()
    for version in VERSIONS:
        _, folder, _ = unzipped(version)
        assert (Path(folder) / "resources" / "trajectory.csv").read_bytes() == SHIPPED.read_bytes()


def reference_positions(p, lead_steps):
    """PositionSource played lead_steps ahead, held at its last row."""
    source = PositionSource(p)
    out = []
    for k in range(len(p)):
        source.step(min(k + lead_steps, len(p) - 1), None)
        out.append(np.array(source.outputs["p"].value))
    return np.array(out)


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("clock", ["fmpy", "libcosim"])
@pytest.mark.parametrize("lead_steps", [0, 2])
def test_positions_equal_the_position_source(trajectory, version, clock, lead_steps):
    t, p = read_table(SHIPPED)
    K = len(t)
    times = np.arange(K) * T if clock == "fmpy" else np.arange(K) * 1e6 / 1e9
    ue = trajectory(version, lead=lead_steps * T)
    got = ue.run(times)
    expected = reference_positions(p, lead_steps)
    assert np.max(np.abs(got - expected)) <= TOL
    np.testing.assert_array_equal(got, expected)      # the rows themselves, bit for bit
    # past the table's end: its last row and one Warning
    assert len(ue.warnings()) == (1 if lead_steps else 0), ue.warnings()
    if lead_steps:
        assert "after the end of the trajectory table" in ue.warnings()[0]


@pytest.mark.parametrize("version", VERSIONS)
def test_interpolates_between_rows_and_clamps_at_both_ends(trajectory, tmp_path, version):
    rows_t = np.array([0.05, 0.1, 0.25, 0.4])
    rows_p = np.array([[0.0, 1.0, 2.0], [1.0, -1.0, 2.0], [4.0, 0.0, 1e5], [4.0, 3.0, -1.0]])
    path = tmp_path / "rows.csv"
    write_table(path, rows_t, rows_p)
    times = np.arange(0, 0.5, 0.0035)
    ue = trajectory(version, trajectory_file=path, lead=0.001)
    got = ue.run(times)
    s = times + 0.001
    independent = np.column_stack([np.interp(s, rows_t, rows_p[:, i]) for i in range(3)])
    assert np.max(np.abs(got - independent)) <= 1e-12 * np.max(np.abs(rows_p))
    twin = np.array([position_at(rows_t, rows_p, x) for x in s])
    assert np.max(np.abs(got - twin)) <= TOL
    warnings = ue.warnings()
    assert len(warnings) == 2, warnings          # once before the start, once after the end
    assert "before the start" in warnings[0] and "after the end" in warnings[1]
    assert np.isfinite(got).all()


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("name", sorted(p.name for p in VECTORS.glob("*.csv")))
def test_bad_tables_fail_initialization_with_the_python_reader_s_message(trajectory, version,
                                                                        name):
    path = VECTORS / name
    with pytest.raises(ValueError) as python:
        read_table(path)
    ue = trajectory(version, initialize=False)
    with pytest.raises(FMICallException):
        ue.initialize(trajectory_file=path)
    prefix = "Cannot load the trajectory_file table: "
    errors = [e for e in ue.errors() if e.startswith(prefix)]
    assert errors == [f"{prefix}{python.value}."], ue.errors()


@pytest.mark.parametrize("version", VERSIONS)
def test_bad_parameters_are_errors(trajectory, tmp_path, version):
    ue = trajectory(version, initialize=False)
    for lead in (-1e-3, float("nan"), float("inf")):
        with pytest.raises(FMICallException):
            ue.set(lead=lead)
    assert any("lead" in e for e in ue.errors())
    with pytest.raises(FMICallException):
        ue.initialize(trajectory_file=tmp_path / "missing.csv")
    assert any("no such file" in e for e in ue.errors())
    folder = trajectory(version, initialize=False)
    with pytest.raises(FMICallException):
        folder.initialize(trajectory_file=tmp_path)
    assert any("not a regular file" in e for e in folder.errors())


@pytest.mark.parametrize("version", VERSIONS)
def test_fmu_state_round_trip_carries_the_loaded_table(trajectory, tmp_path, version):
    path = tmp_path / "own.csv"
    rows_t = np.linspace(0, 1, 11)
    write_table(path, rows_t, np.column_stack([rows_t * 3, -rows_t, rows_t**2]))
    times = np.arange(0, 0.8, 0.013)
    a = trajectory(version, trajectory_file=path)
    whole = a.run(times)
    a2 = trajectory(version, trajectory_file=path)
    a2.run(times[:20])
    state = a2.fmu.getFMUState()
    blob = a2.fmu.serializeFMUState(state)
    tail = a2.run(times[20:])
    a2.fmu.setFMUState(state)
    np.testing.assert_array_equal(a2.run(times[20:]), tail)
    np.testing.assert_array_equal(tail, whole[20:])
    a2.fmu.freeFMUState(state)
    path.unlink()                              # the state holds the rows, not the file name
    b = trajectory(version)                    # the shipped table
    restored = b.fmu.deserializeFMUState(blob)
    b.fmu.setFMUState(restored)
    b.fmu.freeFMUState(restored)
    np.testing.assert_array_equal(b.run(times[20:]), whole[20:])


@pytest.mark.parametrize("version", VERSIONS)
def test_two_instances_are_independent(trajectory, tmp_path, version):
    path = tmp_path / "line.csv"
    write_table(path, [0.0, 10.0], [[0.0, 0.0, 0.0], [10.0, 20.0, 30.0]])
    t, p = read_table(SHIPPED)
    one = trajectory(version, name="one", lead=0.002)
    two = trajectory(version, name="two", trajectory_file=path)
    for k in range(200):
        np.testing.assert_array_equal(one.p(), p[k + 2])
        np.testing.assert_allclose(two.p(), [k * T, 2 * k * T, 3 * k * T], rtol=0, atol=TOL)
        for ue in (one, two):
            ue.fmu.doStep(currentCommunicationPoint=k * T, communicationStepSize=T)


@pytest.mark.parametrize("version", VERSIONS)
def test_fmpy_validate_and_fmutool_check(unzipped, version):
    assert_conformant(unzipped(version)[0], version)
