"""The documented example: the controller FMU alone under fmpy's simulate_fmu, fed from a CSV."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest
from fmpy.util import read_csv

from ris_predictive_control.controller.fmu import fmu_path
from ris_predictive_control.controller.predictor import latest_fix
from ris_predictive_control.controller.ris_controller import RISController

EXAMPLE = Path(__file__).parents[2] / "examples" / "simulate_fmu_from_csv.py"


@pytest.fixture(scope="module")
def example():
    try:
        fmu_path(2)
    except FileNotFoundError as exc:
        pytest.skip(str(exc))
    spec = importlib.util.spec_from_file_location("simulate_fmu_from_csv", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def fixes_of(csv):
    rows = read_csv(csv)
    fix_t, first = np.unique(rows["y_time"], return_index=True)
    return fix_t, np.column_stack([rows[f"y[{i}]"][first] for i in (1, 2, 3)])


@pytest.mark.parametrize("mode", ["naive", "ops", "opa"])
def test_example_matches_the_reference_with_its_documented_timing(example, mode):
    result = example.run(mode)
    t = result["time"]
    assert len(t) == 1501 and t[-1] == pytest.approx(1.5)
    fix_t, fix_y = fixes_of(example.FIXES)
    # row j is the prediction for t_j from the fixes applied up to t_{j-1} (see the example)
    idx = latest_fix(fix_t, np.concatenate([[t[0]], t[:-1]]))
    c = RISController(mode)
    expected = np.array([c.step(tj, fix_y[i], fix_t[i]).r_hat for tj, i in zip(t, idx)])
    got = np.column_stack([result[f"r_hat[{i}]"] for i in (1, 2, 3)])
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9)


def test_fixes_file_is_what_the_scenario_gives(example, tmp_path):
    regenerated = tmp_path / "fixes.csv"
    example.write_fixes(regenerated)
    assert regenerated.read_text() == example.FIXES.read_text()
