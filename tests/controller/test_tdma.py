"""TDMA serving of K UEs by one controller (controller/schedule.py and RISController's K):
the round-robin schedule puts its boundaries where a step-counting master does, each UE has an
estimator of its own, and the setting is for the UE scheduled at t + t_hat_d (or now)."""

import logging

import numpy as np
import pytest

from ris_predictive_control.controller.ris_controller import RISController
from ris_predictive_control.controller.schedule import served_ue, slot_ue

from .test_ris_controller import vectors

FIXES = [(0.0, [10.0, 50.0, -30.0]), (0.1, [12.0, 50.0, -30.0]), (0.2, [14.0, 49.9, -30.0])]
OTHER = [(0.0, [-20.0, 80.0, 5.0]), (0.1, [-20.0, 78.0, 5.0]), (0.2, [-20.0, 76.0, 5.0])]


def held(fixes, t):
    """The localizer's output at t: the newest fix (time, y) not after t."""
    return [f for f in fixes if f[0] <= t + 1e-12][-1]


def test_tdma_vector_files_and_cases_match():
    assert sorted(f.stem for f in vectors.tdma_case_files()) == sorted(vectors.TDMA_CASES)


@pytest.mark.parametrize("K", [1, 3, 4, 16])
@pytest.mark.parametrize("slot_steps", [1, 3, 7, 10, 20, 50, 200])
def test_slot_boundaries_fall_on_whole_steps(K, slot_steps):
    # t = i T and slot = j T in floating point, as masters compute them: the schedule must
    # change UE exactly at the steps i = n j, never one step late from rounding
    steps = np.arange(20000)
    got = [slot_ue(i * 1e-3, K, slot_steps * 1e-3) for i in steps]
    assert got == list((steps // slot_steps) % K + 1)


def test_switch_ahead_serves_the_ue_of_t_plus_t_d_hat():
    for t in np.arange(0, 1, 1e-3):
        assert served_ue(t, 4, 0.01, 0.02, switch_ahead=True) == slot_ue(t + 0.02, 4, 0.01)
        assert served_ue(t, 4, 0.01, 0.02, switch_ahead=False) == slot_ue(t, 4, 0.01)
        assert served_ue(t, 4, 0.01, 0.02, ue=3) == 3


def test_a_degenerate_slot_count_serves_ue_1():
    assert slot_ue(1.0, 4, 1e-300) == 1 and slot_ue(-0.5, 4, 0.1) == 4


def run(controller, fixes, t_end=0.3, ue=None):
    """Step at 1 kHz; fixes: one list per UE. Returns (served, r_hat, V) per step."""
    out = []
    for t in np.arange(round(t_end / 1e-3)) * 1e-3:
        now = [held(f, t) for f in fixes]
        c = controller.step(t, [y for _, y in now], [s for s, _ in now],
                            ue=None if ue is None else ue(t))
        out.append((c.ue_served, c.r_hat.copy(), c.V.copy(), c.valid))
    return out


@pytest.mark.parametrize("mode", ["naive", "opa", "kf-ca", "adaptive"])
def test_each_ue_has_its_own_estimator(mode):
    # served UE k's outputs equal those of a one-UE controller that sees only UE k's fixes
    tdma = run(RISController(mode, M=4, N=4, K=2, slot=0.015), [FIXES, OTHER])
    alone = [run(RISController(mode, M=4, N=4), [f]) for f in (FIXES, OTHER)]
    assert {served for served, *_ in tdma} == {1, 2}
    for i, (served, r_hat, V, valid) in enumerate(tdma):
        _, r_alone, V_alone, valid_alone = alone[served - 1][i]
        np.testing.assert_array_equal(r_hat, r_alone)
        np.testing.assert_array_equal(V, V_alone)
        assert valid == valid_alone


def test_k_ues_with_the_same_fixes_act_as_one():
    one = run(RISController("ops", M=4, N=4), [FIXES])
    many = run(RISController("ops", M=4, N=4, K=3, slot=0.004), [FIXES] * 3)
    for (_, r1, V1, ok1), (_, r3, V3, ok3) in zip(one, many):
        np.testing.assert_array_equal(r1, r3)
        np.testing.assert_array_equal(V1, V3)
        assert ok1 == ok3


def test_an_unfed_ue_gets_the_phase_zero_setting_in_its_slots():
    c = RISController("opa", M=4, N=4, K=2, slot=0.01)
    phase_zero = c.V.copy()
    unfed = [(0.0, [np.nan, 0.0, 0.0])]
    for served, r_hat, V, valid in run(c, [FIXES, unfed], t_end=0.1):
        if served == 2:
            np.testing.assert_array_equal(V, phase_zero)
            assert not valid and not r_hat.any()
        else:
            assert valid and not np.array_equal(V, phase_zero)


def test_an_out_of_range_ue_input_is_warned_about_once(caplog):
    c = RISController("ops", M=2, N=2, K=2, slot=0.01, t_d_hat=0.0)
    c.step(0.0, [[1.0, 2.0, 3.0]] * 2, [0.0, 0.0])
    warnings = []
    for i, ue in enumerate([7, 7, 7, 0, 7, -1, 2]):
        c.step(0.001 * (i + 1), ue=ue)
        warnings.append(c.warning is not None)
        assert c.ue_served == (2 if ue == 2 else 1)       # the round-robin's UE 1 before 10 ms
    assert warnings == [True, False, False, False, True, True, False]
    with caplog.at_level(logging.WARNING):
        c.step(0.01, ue=9)
    assert "ue = 9 is not in 0..2" in caplog.text


def test_the_naive_switch_points_at_the_previous_ue_for_t_d():
    ahead = run(RISController("opa", M=4, N=4, K=2, slot=0.05, t_d_hat=0.02), [FIXES, OTHER])
    now = run(RISController("opa", M=4, N=4, K=2, slot=0.05, t_d_hat=0.02,
                            switch_ahead=False), [FIXES, OTHER])
    served_ahead = [s for s, *_ in ahead]
    served_now = [s for s, *_ in now]
    assert served_ahead[:-20] == served_now[20:]          # 20 steps = t_d_hat ahead
    assert len(set(served_now)) == 2


@pytest.mark.parametrize("bad", [dict(K=0), dict(K=17), dict(K=2.5), dict(slot=0.0),
                                 dict(slot=-1.0), dict(slot=np.nan)])
def test_bad_tdma_parameters_are_refused(bad):
    with pytest.raises(ValueError, match="K must|slot must"):
        RISController("ops", M=2, N=2, **bad)


def test_fixes_of_k_ues_need_k_rows():
    c = RISController("ops", M=2, N=2, K=3)
    with pytest.raises(ValueError):
        c.step(0.0, [1.0, 2.0, 3.0], 0.0)
