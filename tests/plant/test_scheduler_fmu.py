"""The Scheduler FMUs (FMI 2 and 3): the served UE and its position equal plant/tdma.py's
Scheduler block step by step (slot boundaries that land a rounding error below a step time
included), the lag picks the UE of the inputs' time, a lead names a later UE, bad parameters
are refused, FMU states, and fmpy's and fmutool's checks. Skipped when the plant FMUs are not
built (failed with RIS_REQUIRE_FMUS=1)."""

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from ris_predictive_control.physics.slots import slot_ue
from ris_predictive_control.plant.tdma import Scheduler as SchedulerBlock

from plant_fmus import (REPO, VERSIONS, ModelInstance, T, assert_conformant, c_defines,
                        extractor, instances)

MAX_UES = 4


@pytest.fixture(scope="session")
def unzipped(tmp_path_factory):
    """version -> (path, folder, model description) of the extracted Scheduler FMU."""
    return extractor(tmp_path_factory, "Scheduler", "sched")


class Scheduler(ModelInstance):
    """One Scheduler instance driven through fmpy; log messages in ``messages``."""

    MODEL = "Scheduler"

    def refs(self, name):
        if self.fmi3:
            return [self.vars[name]]
        return [self.vars[f"{name}[{i}]"] for i in (1, 2, 3)]

    def set(self, **params):
        for name, value in params.items():
            if name == "K":
                (self.fmu.setInt64 if self.fmi3 else self.fmu.setInteger)([self.vars["K"]],
                                                                          [value])
            else:
                (self.fmu.setFloat64 if self.fmi3 else self.fmu.setReal)([self.vars[name]],
                                                                          [value])

    def set_positions(self, positions):
        refs = sum((self.refs(f"p{k}") for k in range(1, MAX_UES + 1)), [])
        values = np.concatenate(positions).tolist()
        (self.fmu.setFloat64 if self.fmi3 else self.fmu.setReal)(refs, values)

    def outputs(self):
        """(p (3,), ue) at the current time."""
        p = (self.fmu.getFloat64(self.refs("p"), 3) if self.fmi3
             else self.fmu.getReal(self.refs("p")))
        ue = (self.fmu.getInt64 if self.fmi3 else self.fmu.getInteger)([self.vars["ue"]])
        return np.array(p), int(ue[0])


@pytest.fixture
def scheduler(unzipped):
    yield from instances(Scheduler, unzipped)


def _positions(k, t):
    """Four UEs' positions at step k: each its own, moving."""
    return [np.array([10.0 * ue + t, -3.0 * ue + 0.5 * k, 1.0 + ue]) for ue in (1, 2, 3, 4)]


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("K, slot", [(1, 0.01), (2, 0.01), (3, 0.007), (4, 0.003)])
def test_the_fmu_is_the_block_step_by_step(scheduler, version, K, slot):
    fmu = scheduler(version, K=K, slot=slot)
    block = SchedulerBlock(K, slot)
    served = set()
    for k in range(120):
        t = k * T                     # 0.03 = 2.9999999999999996 slots of 0.01: slot 3
        positions = _positions(k, t)
        fmu.set_positions(positions)
        for ue in range(1, K + 1):
            block.inputs[f"p{ue}"].set(positions[ue - 1])
        block.step(k, t)
        p, ue = fmu.outputs()
        assert ue == block.outputs["ue"].value == slot_ue(t, K, slot), k
        np.testing.assert_array_equal(p, block.outputs["p"].value)
        served.add(ue)
        fmu.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=T)
    assert served == set(range(1, K + 1))


@pytest.mark.parametrize("version", VERSIONS)
def test_the_lag_picks_the_ue_of_the_inputs_time(scheduler, version):
    """Inputs one step old (a master's connection delay): the UE served one step earlier, the
    start time's before it."""
    fmu = scheduler(version, K=2, slot=0.01, lag=T)
    for k in range(40):
        t = k * T
        fmu.set_positions(_positions(k, t))
        p, ue = fmu.outputs()
        assert ue == slot_ue(max(t - T, 0.0), 2, 0.01), k
        np.testing.assert_array_equal(p, _positions(k, t)[ue - 1])
        fmu.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=T)
    assert [slot_ue(max(k * T - T, 0.0), 2, 0.01) for k in (10, 11)] == [1, 2]


@pytest.mark.parametrize("version", VERSIONS)
def test_a_lead_names_the_ue_served_later_and_p_stays(scheduler, version):
    fmu = scheduler(version, K=3, slot=0.01, lag=T, lead=0.02)
    for k in range(60):
        t = k * T
        fmu.set_positions(_positions(k, t))
        p, ue = fmu.outputs()
        s = max(t - T, 0.0)
        assert ue == slot_ue(s + 0.02, 3, 0.01), k
        np.testing.assert_array_equal(p, _positions(k, t)[slot_ue(s, 3, 0.01) - 1])
        fmu.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=T)


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("bad, match", [
    (dict(K=0), "K must be in 1..4"), (dict(K=5), "K must be in 1..4"),
    (dict(slot=0.0), "slot"), (dict(slot=-0.01), "slot"), (dict(lag=-1e-3), "lag"),
    (dict(lead=-1e-3), "lead"),
    (dict(slot=float("nan")), "slot"),
])
def test_bad_parameters_are_refused(scheduler, version, bad, match):
    fmu = scheduler(version, initialize=False)
    with pytest.raises(FMICallException):
        fmu.initialize(**bad)
    assert any(match in m for m in fmu.errors()), fmu.messages


@pytest.mark.parametrize("version", VERSIONS)
def test_an_fmu_state_carries_the_parameters(scheduler, version):
    fmu = scheduler(version, K=3, slot=0.002)
    get, put = ((fmu.fmu.getFMUState, fmu.fmu.setFMUState) if fmu.fmi3 else
                (fmu.fmu.getFMUstate, fmu.fmu.setFMUstate))
    fmu.set_positions(_positions(0, 0.0))
    state = get()
    for k in range(5):
        fmu.fmu.doStep(currentCommunicationPoint=k * T, communicationStepSize=T)
    assert fmu.outputs()[1] == slot_ue(5 * T, 3, 0.002) == 3
    put(state)
    assert fmu.outputs()[1] == 1
    (fmu.fmu.freeFMUState if fmu.fmi3 else fmu.fmu.freeFMUstate)(state)


def test_its_limit_is_the_fmi2_controllers_ues():
    header = c_defines(REPO / "fmu_src" / "Scheduler" / "config.h")
    controller = c_defines(REPO / "fmu_src" / "RISController" / "config.h")
    assert int(header["SCHEDULER_MAX_UES"]) == int(controller["FMI2_K"]) == MAX_UES


@pytest.mark.parametrize("version", VERSIONS)
def test_the_fmu_passes_fmpy_and_fmutool(unzipped, version):
    assert_conformant(unzipped(version)[0], version)
