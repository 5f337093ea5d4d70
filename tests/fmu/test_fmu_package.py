"""The FMU archives: where they are found, what they contain, and independent checkers."""

import importlib.util
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from fmpy.validation import validate_fmu

from ris_predictive_control.controller import fmu as fmu_module
from ris_predictive_control.controller.lut import DEFAULT_LUT_FILE

VERSIONS = (2, 3)
PLATFORM = {2: "linux64", 3: "x86_64-linux"}


def test_fmu_dir_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("RIS_FMU_DIR", str(tmp_path))
    assert fmu_module.fmu_dir() == tmp_path
    monkeypatch.delenv("RIS_FMU_DIR")
    assert fmu_module.fmu_dir() == Path(fmu_module.__file__).parent / "fmu"


def test_fmu_path_reports_a_missing_fmu(monkeypatch, tmp_path):
    monkeypatch.setenv("RIS_FMU_DIR", str(tmp_path))
    with pytest.raises(FileNotFoundError, match=r"controller FMU for FMI 3 not found in .*; "
                       r"build it with `pip install \.` or set RIS_FMU_DIR"):
        fmu_module.fmu_path(3)
    (tmp_path / "RISController_fmi2.fmu").write_bytes(b"")
    assert fmu_module.fmu_path("2.0") == tmp_path / "RISController_fmi2.fmu"
    for bad in (1, 2.5, "x", None):
        with pytest.raises(ValueError):
            fmu_module.fmu_path(bad)


@pytest.mark.parametrize("version", VERSIONS)
def test_archive_contents(version, extracted):
    x = extracted(version)
    with zipfile.ZipFile(x.path) as z:
        names = set(z.namelist())
        lut = z.read("resources/lut.csv")
    assert "modelDescription.xml" in names
    assert f"binaries/{PLATFORM[version]}/RISController.so" in names
    assert lut == DEFAULT_LUT_FILE.read_bytes()
    sources = {n[len("sources/"):] for n in names if n.startswith("sources/") and n != "sources/"}
    for name in ("model.c", "config.h", "geometry.c", "observer.c", "predictor.c",
                 "beamformer.c", "lut.c", "cosimulation.c", f"fmi{version}Functions.c",
                 f"fmi{version}Functions.h"):
        assert name in sources
    assert ("buildDescription.xml" in sources) == (version == 3)
    md = x.md
    assert md.coSimulation.modelIdentifier == "RISController"
    assert md.coSimulation.canHandleVariableCommunicationStepSize
    listed = (md.buildConfigurations[0].sourceFileSets[0].sourceFiles if md.buildConfigurations
              else [])
    assert listed and set(listed) == {n for n in sources if n.endswith(".c")}
    if version == 2:
        assert md.coSimulation.canGetAndSetFMUstate
        assert sum(v.name.startswith("V[") for v in md.modelVariables) == 900
    else:
        assert md.coSimulation.canGetAndSetFMUstate
        assert [d.valueReference for d in x.vars["V"].dimensions] == [
            x.vars["M"].valueReference, x.vars["N"].valueReference]


def test_every_variable_has_a_description_and_unit(extracted):
    for version in VERSIONS:
        for v in extracted(version).md.modelVariables:
            assert v.description, v.name
            if v.type in ("Real", "Float64") and v.name != "time":
                assert v.unit, v.name


@pytest.mark.parametrize("version", VERSIONS)
def test_fmpy_validate(version, extracted):
    assert validate_fmu(str(extracted(version).path)) == []


@pytest.mark.parametrize("version", VERSIONS)
def test_fmutool_check(version, extracted):
    if importlib.util.find_spec("fmu_manipulation_toolbox") is None:
        pytest.skip("fmu-manipulation-toolbox is not installed "
                    "(pip install fmu-manipulation-toolbox)")
    fmutool = shutil.which("fmutool") or str(Path(sys.executable).parent / "fmutool")
    result = subprocess.run([fmutool, "-input", str(extracted(version).path), "-check"],
                            capture_output=True, text=True, timeout=120)
    log = result.stdout + result.stderr
    assert result.returncode == 0, log
    assert f"compliant with FMI-{version}.0" in log, log
    assert "No semantic error" in log, log
