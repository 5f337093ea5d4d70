"""The main job imports only what it uses: a run of the paper's schemes through the FMU does not
load filterpy or scipy (filterpy and scipy.stats about 0.7 s of start-up, scipy.constants and
scipy.special 0.1 s), and `--help` loads no model at all."""

import subprocess
import sys

import pytest

RUN = """
import sys
from ris_predictive_control.cosim import commands
from ris_predictive_control.cosim.run import simulate
from ris_predictive_control.cosim.scenarios import load_scenario
simulate(load_scenario("ue1", duration=0.05), ["ideal", "naive", "ops", "opa"], "{engine}")
print(sorted({{m.split(".")[0] for m in sys.modules if m.startswith(("filterpy", "scipy"))}}))
"""


@pytest.mark.parametrize("engine", ["fmu", "reference"])
def test_a_run_of_the_paper_schemes_does_not_import_the_kalman_libraries(engine):
    out = subprocess.run([sys.executable, "-c", RUN.format(engine=engine)], capture_output=True,
                         text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "[]", out


def test_a_kalman_mode_still_finds_filterpy():
    code = RUN.format(engine="reference").replace('"opa"]', '"opa", "imm"]')
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert "filterpy" in out.strip().splitlines()[-1], out


def test_help_imports_no_model():
    code = ("import sys\nfrom ris_predictive_control.cosim.cli import main\n"
            "try:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
            "print(sorted(m for m in sys.modules if m.startswith(('numpy', 'matplotlib', "
            "'fmpy', 'ris_predictive_control.cosim.run'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip().splitlines()[-1] == "[]", out
