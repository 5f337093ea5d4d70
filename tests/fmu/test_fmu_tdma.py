"""Multi-UE TDMA in the controller FMU: K UEs, each with its own fix screen and estimator, one
served per evaluation (the input ``ue``, else the round-robin schedule of ``slot`` and
``switch_ahead``); the outputs are the served UE's. The schedule is checked against the rule
written out here, the outputs against K = 1 instances fed one UE each (a UE's track must not
depend on the others)."""

import math

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

VERSIONS = [2, 3]
STEP = 1e-3


def slot_ue(t, K, slot):
    """The round-robin rule of docs/fmu.md, written out independently of the FMU."""
    x = t / slot + 1e-9
    if not abs(x) < 2.0 ** 53:
        return 1
    r = math.fmod(math.floor(x), K)
    return int(r + K if r < 0 else r) + 1


def track(ue, t):
    """UE ue's true position at t (m): each UE its own straight line."""
    return np.array([10.0 + 3.0 * ue + (5.0 + ue) * t, 40.0 - 7.0 * ue + 2.0 * ue * t,
                     -30.0 + ue])


def fixes(K, steps, period=100):
    """Per step, every UE's newest fix (K, 3) and its time stamp (K,): UE k's fixes at step 0
    and then every ``period`` steps from step k - 1 + period on (the UEs' fixes interleave)."""
    y, y_time = np.zeros((steps, K, 3)), np.zeros((steps, K))
    for j in range(steps):
        for k in range(K):
            q = 0 if j < k + period else k + (j - k) // period * period
            y_time[j, k] = q * STEP
            y[j, k] = track(k + 1, q * STEP)
    return y, y_time


def error_text(c):
    return "\n".join(c.errors())


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("switch_ahead", [True, False])
def test_schedule_serves_round_robin_by_slot(version, switch_ahead, controller):
    """ue = 0: the UE of the slot that holds t + t_d_hat (switch_ahead) or t, a time on a slot
    boundary starting the new slot."""
    c = controller(version, mode="naive", K=3, slot=0.01, t_d_hat=0.02,
                   switch_ahead=switch_ahead)
    served = []
    for j in range(70):
        served.append(c.ue_served())
        c.step(j * STEP, STEP)
    expected = [slot_ue(j * STEP + 0.02 if switch_ahead else j * STEP, 3, 0.01)
                for j in range(70)]
    assert served == expected
    # the boundaries: t = 10 ms starts UE 2's slot; ahead, t = 0 is already UE 3's (20 ms)
    assert served[9:11] == ([3, 1] if switch_ahead else [1, 2])
    assert served[0] == (3 if switch_ahead else 1)


def test_schedule_rule_edges():
    assert slot_ue(0.03, 3, 0.01) == 1                 # 0.03 / 0.01 = 2.9999999999999996
    assert slot_ue(-0.005, 3, 0.01) == 3               # before t = 0: slot -1
    assert slot_ue(1e300, 3, 0.01) == 1


@pytest.mark.parametrize("version", VERSIONS)
def test_served_outputs_are_that_ues_own(version, controller):
    """K = 3: at every step the outputs equal those of a K = 1 instance fed only the served
    UE's fixes (r_hat, T_A, r_hat_std, v_hat, a_hat, V and valid, bit for bit)."""
    K, steps = 3, 400
    y, y_time = fixes(K, steps)
    c = controller(version, mode="opa", K=K, slot=0.005)
    solo = [controller(version, mode="opa") for _ in range(K)]
    seen = set()
    for j in range(steps):
        c.set_fixes(y[j], y_time[j])
        u = c.ue_served()
        got, valid = c.outputs(), c.valid()
        for k, s in enumerate(solo):
            s.set_fix(y[j, k], y_time[j, k])
        want = solo[u - 1].outputs()
        for key in ("r_hat", "T_A", "r_hat_std", "v_hat", "a_hat", "V"):
            np.testing.assert_array_equal(got[key], want[key], err_msg=f"{key}, step {j}")
        assert valid == solo[u - 1].valid()
        seen.add(u)
        c.step(j * STEP, STEP)
        for s in solo:
            s.step(j * STEP, STEP)
    assert seen == {1, 2, 3}


@pytest.mark.parametrize("version", VERSIONS)
def test_ue_input_overrides_the_schedule(version, controller):
    K, steps = 3, 250
    y, y_time = fixes(K, steps)
    c = controller(version, mode="ops", K=K)
    solo = controller(version, mode="ops")
    for j in range(steps):
        c.set_fixes(y[j], y_time[j])
        c.set_ue(2)
        solo.set_fix(y[j, 1], y_time[j, 1])
        assert c.ue_served() == 2
        np.testing.assert_array_equal(c.outputs()["r_hat"], solo.outputs()["r_hat"])
        c.step(j * STEP, STEP)
        solo.step(j * STEP, STEP)
    assert not c.warnings()


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("bad", [4, -1, 2 ** 31 - 1])
def test_bad_ue_warns_once_and_falls_back_to_the_schedule(version, bad, controller):
    c = controller(version, mode="naive", K=3, slot=0.01, switch_ahead=False)
    c.set_ue(bad)
    for j in range(25):
        assert c.ue_served() == slot_ue(j * STEP, 3, 0.01)
        c.step(j * STEP, STEP)
    warned = [w for w in c.warnings() if f"ue = {bad}" in w]
    assert len(warned) == 1, c.warnings()
    assert "round-robin" in warned[0]
    c.set_ue(0)
    c.ue_served()
    c.set_ue(bad)                                      # seen anew after a good value
    c.ue_served()
    assert len([w for w in c.warnings() if f"ue = {bad}" in w]) == 2


@pytest.mark.parametrize("version", VERSIONS)
def test_bad_ue_status_is_a_warning(version, controller):
    c = controller(version, mode="naive", K=2)
    c.set_ue(3)
    status = c._call("fmi3GetFloat64" if c.fmi3 else "fmi2GetReal", c._out_vr, c._out)
    assert status == 1                                 # fmi2Warning == fmi3Warning
    status = c._call("fmi3GetFloat64" if c.fmi3 else "fmi2GetReal", c._out_vr, c._out)
    assert status == 0                                 # once only


@pytest.mark.parametrize("version", VERSIONS)
def test_unfed_ue_gets_the_fallback_setting(version, controller):
    """Only UE 1 is fed: whenever UE 2 is served the outputs are the phase-0 setting of before
    any fix. FMI 2: UE 2's scalars are never set, so their start values y = 0, y_time = 0 are no
    fix; FMI 3 sets the whole arrays, UE 2's row NaN (rejected: no fix either)."""
    c = controller(version, mode="opa", K=2, slot=0.01, switch_ahead=False)
    fallback = c.outputs()["V"]
    refs = c.x.fix_refs(1)
    for j in range(60):
        t = j * STEP
        values = list(track(1, 0.0)) + [0.0]
        if c.fmi3:                                     # the arrays: UE 2's row stays as set
            c.fmu.setFloat64(c.x.refs("y") + c.x.refs("y_time"),
                             values[:3] + [math.nan] * 3 + [0.0, 0.0])
        else:
            c.fmu.setReal(refs, values)
        o, valid = c.outputs(), c.valid()
        if c.ue_served() == 2:
            np.testing.assert_array_equal(o["V"], fallback)
            assert o["T_A"] == 0.0 and not o["r_hat"].any() and not valid
        else:
            assert valid and o["r_hat"].tolist() == list(track(1, 0.0))
        c.step(t, STEP)
    assert len(c.warnings()) == (1 if c.fmi3 else 0)


@pytest.mark.parametrize("version", [2])
def test_fmi2_a_ue_counts_as_set_by_any_of_its_scalars(version, controller):
    """Setting y_time[2] alone makes UE 2's inputs (y[2,:] at their start values) a fix."""
    c = controller(version, mode="naive", K=2)
    c.fmu.setReal(c.x.refs("y_time[2]"), [0.0])
    c.set_ue(2)
    assert c.valid() and c.outputs()["r_hat"].tolist() == [0.0, 0.0, 0.0]
    c.set_ue(1)
    assert not c.valid()


def test_fmi3_sixteen_ues(controller):
    K, steps = 16, 200
    y, y_time = fixes(K, steps, period=50)
    c = controller(3, mode="naive", K=K, slot=0.002, switch_ahead=False)
    assert c.fmu.getUInt64(c.x.refs("K"), 1) == [16]
    served = []
    for j in range(steps):
        c.set_fixes(y[j], y_time[j])
        u = c.ue_served()
        served.append(u)
        np.testing.assert_array_equal(c.outputs()["r_hat"], y[j, u - 1])    # naive: the fix
        c.step(j * STEP, STEP)
    assert sorted(set(served)) == list(range(1, 17))
    assert served[:6] == [1, 1, 2, 2, 3, 3]


@pytest.mark.parametrize("version", VERSIONS)
def test_state_round_trip_keeps_every_ues_track(version, controller):
    """K = 3: the second half replayed after SetFMUState and after a serialize / deserialize
    round trip equals the first replay bit for bit."""
    K, steps = 3, 400
    y, y_time = fixes(K, steps)
    c = controller(version, mode="kf-ca", K=K, slot=0.003)
    half = steps // 2

    def run(start):
        out = []
        for j in range(start, steps):
            c.set_fixes(y[j], y_time[j])
            o = c.outputs()
            out.append(np.concatenate([o["r_hat"], o["r_hat_std"], o["V"], [c.ue_served()]]))
            c.step(j * STEP, STEP)
        return np.array(out)

    for j in range(half):
        c.set_fixes(y[j], y_time[j])
        c.outputs()
        c.step(j * STEP, STEP)
    state = c.fmu.getFMUState() if c.fmi3 else c.fmu.getFMUstate()
    serialized = (c.fmu.serializeFMUState(state) if c.fmi3
                  else c.fmu.serializeFMUstate(state))
    first = run(half)
    (c.fmu.setFMUState if c.fmi3 else c.fmu.setFMUstate)(state)
    np.testing.assert_array_equal(run(half), first)
    restored = (c.fmu.deserializeFMUState(serialized) if c.fmi3
                else c.fmu.deSerializeFMUstate(serialized))
    (c.fmu.setFMUState if c.fmi3 else c.fmu.setFMUstate)(restored)
    np.testing.assert_array_equal(run(half), first)
    (c.fmu.freeFMUState if c.fmi3 else c.fmu.freeFMUstate)(state)
    (c.fmu.freeFMUState if c.fmi3 else c.fmu.freeFMUstate)(restored)
    assert len(set(first[:, -1])) == 3


@pytest.mark.parametrize("version", VERSIONS)
def test_many_instances_with_different_k(version, controller):
    """Instances of K = 1 .. 4 (FMI 3: up to 7) stepped in turn in one process: each serves and
    predicts as it does alone."""
    sizes = [1, 2, 3, 4] if version == 2 else [1, 2, 5, 7]
    steps = 150
    data = {K: fixes(K, steps, period=30) for K in sizes}

    def run(instances):
        out = {K: [] for K in instances}
        for j in range(steps):
            for K, c in instances.items():
                y, y_time = data[K]
                c.set_fixes(y[j], y_time[j])
                out[K].append(np.concatenate([c.outputs()["r_hat"], [c.ue_served()]]))
                c.step(j * STEP, STEP)
        return {K: np.array(rows) for K, rows in out.items()}

    together = run({K: controller(version, mode="ops", K=K, slot=0.004) for K in sizes})
    for K in sizes:
        alone = run({K: controller(version, mode="ops", K=K, slot=0.004)})[K]
        np.testing.assert_array_equal(together[K], alone)
        assert len(set(alone[:, -1])) == K


@pytest.mark.parametrize("version", VERSIONS)
def test_rejected_fix_names_the_ue(version, controller):
    c = controller(version, mode="naive", K=2)
    c.set_fixes([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]], [0.0, 0.0])
    c.outputs()
    c.set_fixes([[1.0, 2.0, 3.0], [float("nan"), 5.0, 6.0]], [0.0, 0.0])
    c.outputs()
    warned = [w for w in c.warnings() if "rejected" in w]
    assert len(warned) == 1 and " s: UE 2: fix y = (nan, 5, 6)" in warned[0]
    assert "not finite" in warned[0]


@pytest.mark.parametrize("version", VERSIONS)
def test_bad_k_and_slot_are_errors(version, controller):
    c = controller(version, initialize=False)
    f, x = c.fmu, c.x
    if c.fmi3:
        f.enterConfigurationMode()
        for K in (0, 17):
            with pytest.raises(FMICallException):
                f.setUInt64(x.refs("K"), [K])
        assert "K must be in 1..16, got 17" in error_text(c)
        with pytest.raises(FMICallException):
            f.setInt64(x.refs("K"), [2])               # UInt64 in FMI 3
        f.exitConfigurationMode()
        f.enterInitializationMode(startTime=0.0)
    else:
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
        f.setInteger(x.refs("K"), [2])                 # below FMI2_K: fine
        for K in (0, 5):
            with pytest.raises(FMICallException):
                f.setInteger(x.refs("K"), [K])
        assert "K must be in 1..4 in the FMI 2 FMU (use the FMI 3 FMU for more UEs), got 5" \
            in error_text(c)
    for slot in (0.0, -0.01, float("nan")):
        with pytest.raises(FMICallException):
            (f.setFloat64 if c.fmi3 else f.setReal)(x.refs("slot"), [slot])
    assert "slot (value reference 61) must be finite and > 0" in error_text(c)
    with pytest.raises(FMICallException):
        (f.setInt64 if c.fmi3 else f.setInteger)(x.refs("ue_served"), [1])   # an output
    f.exitInitializationMode()


@pytest.mark.parametrize("version", VERSIONS)
def test_tunable_slot_and_switch_ahead(version, controller):
    c = controller(version, mode="naive", K=2, slot=0.01, t_d_hat=0.02, switch_ahead=False)
    assert c.ue_served() == 1
    c.fmu.setBoolean(c.x.refs("switch_ahead"), [True])           # in Step Mode
    assert c.ue_served() == slot_ue(0.02, 2, 0.01) == 1
    (c.fmu.setFloat64 if c.fmi3 else c.fmu.setReal)(c.x.refs("slot"), [0.02])
    assert c.ue_served() == 2
    get = c.fmu.getBoolean(c.x.refs("switch_ahead"), 1) if c.fmi3 else \
        c.fmu.getBoolean(c.x.refs("switch_ahead"))
    assert list(get) == [True]
