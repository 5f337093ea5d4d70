"""The Python controller step (controller/ris_controller.py): it writes the shared test vectors
(tests/vectors/generate.py), so it must still reproduce them exactly; and its screening and
fallbacks behave as docs/reliability.md says."""

import importlib.util
import logging
from pathlib import Path

import numpy as np
import pytest

from ris_predictive_control.controller.fixes import FixVerdict
from ris_predictive_control.controller.ris_controller import RISController

VECTORS = Path(__file__).parents[1] / "vectors"
_spec = importlib.util.spec_from_file_location("vectors", VECTORS / "generate.py")
vectors = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(vectors)


@pytest.mark.parametrize("path", vectors.case_files() + vectors.tdma_case_files(),
                         ids=lambda p: p.stem)
def test_python_controller_reproduces_the_vectors(path, tmp_path):
    params, expected = vectors.read_case(path)
    if params["mode"] in vectors.EXACT_MODES:
        assert vectors.case_text(path.stem) == path.read_text()
        return
    (tmp_path / path.name).write_text(vectors.case_text(path.stem))   # BLAS may round otherwise
    _, got = vectors.read_case(tmp_path / path.name)
    assert not len(vectors.differing_rows(got, expected, params["mode"], params.get("K")))


def test_vector_files_and_cases_match():
    assert sorted(f.stem for f in vectors.case_files()) == sorted(vectors.CASES)


def verdicts(mode, events, **kwargs):
    c = RISController(mode, M=2, N=2, **kwargs)
    return [c.step(t, y, y_time).verdict for t, y, y_time in events]


def test_screening_rules_in_order():
    p0, p1 = [10.0, 50.0, -30.0], [12.0, 50.0, -30.0]
    got = verdicts("ops", [
        (0.0, p0, 0.0), (0.1, p1, 0.1), (0.11, p1, 0.1), (0.12, [np.nan, 0, 0], 0.12),
        (0.13, [2e6, 0, 0], 0.13), (0.14, p1, 0.5), (0.15, [13.0, 50, -30], 0.1),
        (0.16, p0, 0.05), (0.17, p1, float(np.nextafter(0.1, 1))),
        (0.2, [14.0, 60.0, -30.0], 0.2)], outlier_gate=5.0)
    assert got == [FixVerdict.ACCEPTED, FixVerdict.ACCEPTED, FixVerdict.UNCHANGED,
                   FixVerdict.NOT_FINITE, FixVerdict.OUT_OF_RANGE, FixVerdict.IN_FUTURE,
                   FixVerdict.SAME_TIME, FixVerdict.NOT_AFTER, FixVerdict.TOO_CLOSE,
                   FixVerdict.OUTLIER]


def test_a_rejected_fix_is_a_dropout_and_warns_once(caplog):
    c = RISController("opa", M=3, N=3)
    c.step(0.0, [10.0, 50.0, -30.0], 0.0)
    before = (c.r_hat.copy(), c.V.copy())
    with caplog.at_level(logging.WARNING):
        for k in range(1, 4):
            c.step(k * 1e-3, [np.inf, 0.0, 0.0], k * 1e-3)
            assert not c.valid
        c.step(4e-3)                                     # inputs held: no new warning
    assert len(caplog.records) == 3 and "not finite" in caplog.records[0].getMessage()
    assert c.warning is None and np.array_equal(c.V, before[1])
    np.testing.assert_array_equal(c.r_hat, before[0])    # naive-like hold of the only fix


def test_before_any_fix_every_cell_is_at_phase_zero():
    c = RISController("ops", M=2, N=3)
    c.step(0.0)
    assert not c.valid and np.all(c.V == c.lut.voltage(0.0)) and np.all(c.r_hat == 0)


@pytest.mark.parametrize("kwargs, message", [
    (dict(mode="kalman"), "unknown mode"), (dict(T_M=0.0), "T_M"),
    (dict(horizon=float("inf")), "horizon"), (dict(outlier_gate=-1.0), "outlier_gate"),
    (dict(r_tx=(2e6, 0.0, 0.0)), "r_tx"), (dict(M=5000), "M"), (dict(frequency=1e16), "frequency"),
])
def test_bad_parameters_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        RISController(**kwargs)


def test_inputs_come_in_pairs():
    with pytest.raises(ValueError, match="together"):
        RISController(M=2, N=2).step(0.0, [1.0, 2.0, 3.0])
