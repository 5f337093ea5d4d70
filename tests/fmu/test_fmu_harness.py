"""The fmpy-free C harness (fmu_src/tests/harness.c, badinputs.c, vectors.c) drives both FMUs
through dlopen: state round trip, error paths, bad inputs, random calls, the shared test vectors
the FMUs ship and, where valgrind is installed, a memory check (the sanitizer build is
fmu_src/tests/check_memory.sh). kalman_soak.c runs the Kalman modes' sources for 10^7 steps."""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

SOURCE = Path(__file__).resolve().parents[2] / "fmu_src"
VECTORS = Path(__file__).resolve().parents[1] / "vectors"
VERSIONS = (2, 3)


@pytest.fixture(scope="module")
def harness(tmp_path_factory):
    compiler = shutil.which("cc") or shutil.which("gcc")
    if not compiler or not (SOURCE / "tests" / "harness.c").is_file():
        pytest.skip("needs a C compiler and the fmu_src sources")
    exe = tmp_path_factory.mktemp("harness") / "fmu_harness"
    subprocess.run([compiler, "-std=c99", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Werror",
                    "-I", str(SOURCE / "include"), "-I", str(SOURCE / "RISController"),
                    "-o", str(exe), str(SOURCE / "tests" / "harness.c"),
                    str(SOURCE / "tests" / "badinputs.c"), str(SOURCE / "tests" / "vectors.c"),
                    "-ldl", "-lm"],
                   check=True, capture_output=True)
    return exe


@pytest.mark.parametrize("version", VERSIONS)
def test_harness(version, harness, extracted):
    result = subprocess.run([str(harness), str(version), extracted(version).dir, "2000"],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "all checks passed" in result.stdout
    cases = len(list(VECTORS.glob("*.csv")))
    assert f"test vectors: {cases} cases" in result.stdout and " 0 steps differ" in result.stdout


@pytest.fixture(scope="module")
def soak(tmp_path_factory):
    compiler = shutil.which("cc") or shutil.which("gcc")
    if not compiler:
        pytest.skip("needs a C compiler")
    model = SOURCE / "RISController"
    exe = tmp_path_factory.mktemp("soak") / "kalman_soak"
    sources = [SOURCE / "tests" / "kalman_soak.c"] + [model / f"{name}.c" for name in (
        "kalman", "kalman_filter", "imm", "adaptive", "predictor", "observer")]
    subprocess.run([compiler, "-std=c99", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Werror",
                    "-ffp-contract=off", "-I", str(model), "-o", str(exe), *map(str, sources),
                    "-lm"], check=True, capture_output=True)
    return exe


# CI's check_memory.sh runs the soak (sanitizers) and the harness under valgrind right after
CHECKED_NEXT = pytest.mark.skipif(os.environ.get("RIS_MEMORY_CHECK_FOLLOWS") == "1",
                                  reason="check_memory.sh runs it next (RIS_MEMORY_CHECK_FOLLOWS)")


@CHECKED_NEXT
def test_kalman_covariances_over_ten_million_steps(soak):
    """kf-cv, kf-ca, imm and adaptive, 10^7 control steps each at sigma_n = 0.01, 1 and 100 m,
    a fix every 100 steps: every covariance symmetric (1e-12 relative) and positive definite
    after every fix, r_hat and r_hat_std finite at every step."""
    result = subprocess.run([str(soak), "10000000"], capture_output=True, text=True,
                            timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    lines = [line for line in result.stdout.splitlines() if line.startswith("mode ")]
    assert len(lines) == 12 and all("10000000 steps, 100000 fixes" in line and
                                    line.endswith(" 0 failures") for line in lines), lines


@CHECKED_NEXT
@pytest.mark.skipif(not shutil.which("valgrind"), reason="valgrind is not installed")
@pytest.mark.parametrize("version", VERSIONS)
def test_harness_under_valgrind(version, harness, extracted):
    result = subprocess.run(["valgrind", "--leak-check=full", "--errors-for-leak-kinds=all",
                             "--error-exitcode=9", str(harness), str(version),
                             extracted(version).dir, "200", "3", "2000"],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "ERROR SUMMARY: 0 errors" in result.stderr
