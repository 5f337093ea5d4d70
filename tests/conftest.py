"""Suite-wide settings: the hypothesis profiles of the fuzz tests and what CI requires.

Hypothesis profiles (``RIS_FUZZ_PROFILE``, default ``ci``):

* ``ci`` - reproducible: derandomized, no example database; the state machines of
  ``tests/fmu/test_fmu_properties.py`` run their batches with fixed seeds (``RIS_FUZZ_SEED``,
  default 0, is the first), so two runs execute the same call sequences (the pytest summary
  prints a fingerprint of them).
* ``nightly`` - exploring: fresh random seeds every run, and failing examples kept in a
  hypothesis ``DirectoryBasedExampleDatabase`` under ``.hypothesis/examples`` (git-ignored), which
  the next run replays first.

What CI requires (``.ci/run`` sets both):

* ``RIS_REQUIRE_FMUS=1`` - a test that would be skipped because a controller FMU is not built
  fails instead, so a broken build cannot look green.
* ``RIS_REQUIRE_TOOLS=1`` - the session refuses to start when something that tests skip without
  is missing although CI installs it: the ``[test]`` extra's packages (libcosimpy only where its
  environment marker installs it), valgrind, cmake and a C compiler.

And one it sets for its pytest run only:

* ``RIS_MEMORY_CHECK_FOLLOWS=1`` - ``fmu_src/tests/check_memory.sh`` runs next and repeats the
  C harness under valgrind and the 10^7-step Kalman soak (under the sanitizers), so the pytest
  copies of those two (tests/fmu/test_fmu_harness.py) are skipped to keep CI short.
"""

import os
import platform
import re
import shutil
import sys
from importlib import import_module
from pathlib import Path

import pytest
from hypothesis import settings
from hypothesis.database import DirectoryBasedExampleDatabase

ROOT = Path(__file__).resolve().parents[1]
FUZZ_PROFILES = ("ci", "nightly")
FUZZ_PROFILE = os.environ.get("RIS_FUZZ_PROFILE", "ci") or "ci"

settings.register_profile("ci", derandomize=True, database=None, deadline=None,
                          print_blob=True)
settings.register_profile("nightly", derandomize=False, deadline=None, print_blob=True,
                          database=DirectoryBasedExampleDatabase(
                              str(ROOT / ".hypothesis" / "examples")))
if FUZZ_PROFILE not in FUZZ_PROFILES:
    raise pytest.UsageError(f"RIS_FUZZ_PROFILE must be one of {', '.join(FUZZ_PROFILES)}, "
                            f"got {FUZZ_PROFILE!r}")
settings.load_profile(FUZZ_PROFILE)

# the skip reasons that RIS_REQUIRE_FMUS turns into failures (physics/fmu_files.py, fmu_file)
MISSING_FMU = re.compile(r"(controller FMU|plant FMU \S+) for FMI \S+ not found")


def required(name):
    return os.environ.get(name, "") not in ("", "0")


def missing_tools():
    """What the tests need that is not here: [test] extra packages, valgrind, cmake, cc."""
    modules = ["pythonfmu", "distributed", "fmu_manipulation_toolbox", "hypothesis", "fmpy"]
    if (sys.platform.startswith("linux") and platform.machine() == "x86_64"
            and sys.version_info >= (3, 11)):         # libcosimpy's marker in pyproject.toml
        modules.append("libcosimpy")
    missing = []
    for module in modules:
        try:
            import_module(module)
        except Exception as exc:                       # noqa: BLE001 - a broken install too
            missing.append(f"{module} ({type(exc).__name__}: {exc})")
    for tool in ("valgrind", "cmake"):
        if not shutil.which(tool):
            missing.append(tool)
    if not (shutil.which("cc") or shutil.which("gcc")):
        missing.append("a C compiler (cc or gcc)")
    return missing


def pytest_configure(config):
    if required("RIS_REQUIRE_TOOLS"):
        missing = missing_tools()
        if missing:
            raise pytest.UsageError("RIS_REQUIRE_TOOLS=1, but the tests that need these would "
                                    "be skipped: " + "; ".join(missing))


def pytest_report_header(config):
    return (f"hypothesis profile {FUZZ_PROFILE} (RIS_FUZZ_PROFILE); RIS_REQUIRE_FMUS="
            f"{os.environ.get('RIS_REQUIRE_FMUS', '')}, RIS_REQUIRE_TOOLS="
            f"{os.environ.get('RIS_REQUIRE_TOOLS', '')}")


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """With RIS_REQUIRE_FMUS=1 a skip because an FMU is missing is a failure (any test module:
    tests/fmu, tests/cosim/test_master.py, tests/examples)."""
    outcome = yield
    report = outcome.get_result()
    if not (report.skipped and required("RIS_REQUIRE_FMUS")) or hasattr(report, "wasxfail"):
        return
    reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
    if MISSING_FMU.search(reason):
        report.outcome = "failed"
        report.longrepr = f"RIS_REQUIRE_FMUS=1: the FMU is required, not skipped: {reason}"
