"""The fmpy-free C harness (fmu_src/tests/harness.c, badinputs.c, vectors.c) drives both FMUs
through dlopen: state round trip, error paths, bad inputs, random calls, the shared test vectors
the FMUs ship and, where valgrind is
installed, a memory check (the sanitizer build is fmu_src/tests/check_memory.sh)."""

import shutil
import subprocess
from pathlib import Path

import pytest

SOURCE = Path(__file__).resolve().parents[2] / "fmu_src"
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
    assert "test vectors: 10 cases" in result.stdout and "0 steps differ" in result.stdout


@pytest.mark.skipif(not shutil.which("valgrind"), reason="valgrind is not installed")
@pytest.mark.parametrize("version", VERSIONS)
def test_harness_under_valgrind(version, harness, extracted):
    result = subprocess.run(["valgrind", "--leak-check=full", "--errors-for-leak-kinds=all",
                             "--error-exitcode=9", str(harness), str(version),
                             extracted(version).dir, "200", "3", "2000"],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "ERROR SUMMARY: 0 errors" in result.stderr
