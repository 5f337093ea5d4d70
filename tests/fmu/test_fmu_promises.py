"""Promises of docs/fmu.md and docs/reliability.md that no other test held the FMUs to:

* with ``loggingOn = false`` the FMI 2 FMU logs only its errors and the FMI 3 FMU nothing;
* the LUT reader parses '.' decimals whatever the C library's locale (a comma locale);
* a relative ``lut_file`` is relative to the importer's working directory;
* the FMI 3 FMU refuses M * N > 4194304 with the documented message and takes M * N = 4194304;
* a serialized state whose header names another build (format, model-data size) is refused;
* the LUT look-up clamps to the first and last bin - with a user LUT whose first two and last
  two bins differ, and phases at -pi and just below +pi;
* with ``RIS_REQUIRE_FMUS=1`` (``.ci/run``) a missing FMU fails the tests instead of skipping.
"""

import json
import math
import os
import re
import shutil
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from ris_predictive_control.controller.beamformer import phases
from ris_predictive_control.controller.lut import PhaseLUT
from ris_predictive_control.physics.constants import PI, TWO_PI
from ris_predictive_control.physics.geometry import RISGeometry

VERSIONS = (2, 3)
OK, WARNING, ERROR = 0, 1, 3
R_TX = np.array([100.0, -100.0, 0.0])
POSITIONS = [[10.0, 50.0, -30.0], [10.5, 49.25, -29.875], [-3.0, 12.0, 7.5]]
ROOT = Path(__file__).resolve().parents[2]


def expected_voltages(lut, positions, geometry=None, r_tx=R_TX):
    geometry = geometry or RISGeometry(M=30, N=30)
    return np.array([lut.voltage(phases(geometry, r_tx, y)) for y in positions])


def run_positions(c, positions):
    """One new fix per 1 ms step (y_time = the FMU's time): the V read at each."""
    V = []
    for k, y in enumerate(positions):
        c.set_fix(y, k * 1e-3)
        V.append(c.outputs()["V"])
        c.step(k * 1e-3, 1e-3)
    return np.array(V)


def write_lut(path, voltages):
    PhaseLUT(voltages).save(path)
    return path


# loggingOn = false ----------------------------------------------------------------------------

def provoke(c):
    """Fixes (logEvents), a NaN fix (Warning), a doStep at the wrong time and a set output
    (Errors): the statuses."""
    t = np.arange(120) * 1e-3
    in_t = t // 0.05 * 0.05
    in_y = np.stack([10 + 20 * in_t, 50 - 2 * in_t, -30 + 0 * in_t], axis=1)
    in_y[60:70, 0] = np.nan
    statuses = sorted(set(c.drive(in_y, in_t, t)["status"].tolist()))
    for call in (lambda: c.step(5.0, 1e-3),
                 lambda: c.fmu.setBoolean(c.x.refs("valid"), [True])):
        try:
            call()
            statuses.append(OK)
        except FMICallException as exc:
            statuses.append(exc.status)
    return statuses


@pytest.mark.parametrize("version", VERSIONS)
def test_logging_off_logs_only_errors_in_fmi2_and_nothing_in_fmi3(version, controller):
    """docs/fmu.md, Logging: with loggingOn = false the FMI 3 FMU logs nothing (FMI 3 rule), the
    FMI 2 FMU still reports its errors (logStatusError) and nothing else; the statuses are those
    of an instance with logging on."""
    quiet = controller(version, logging_on=False)
    loud = controller(version, logging_on=True)
    assert provoke(quiet) == provoke(loud) == [OK, WARNING, ERROR, ERROR]
    assert {"logEvents", "logStatusWarning", "logStatusError", "logCalls"} <= \
        {category for _, category, _ in loud.messages}             # there was much to log
    if version == 3:
        assert quiet.messages == []
    else:
        assert quiet.messages and all(status == ERROR and category == "logStatusError"
                                      for status, category, _ in quiet.messages), quiet.messages
        assert [text for _, _, text in quiet.messages] == loud.errors()


# the LUT reader and the locale ----------------------------------------------------------------

COMMA_LOCALES = re.compile(r"^(de_DE|fr_FR|it_IT|es_ES|nl_NL|pt_BR|ru_RU|sv_SE)\.(utf8|UTF-8)$")
PROBE = ("import locale; locale.setlocale(locale.LC_ALL, ''); "
         "print(locale.localeconv()['decimal_point'])")


def _decimal_point(env):
    out = subprocess.run([sys.executable, "-c", PROBE], env={**os.environ, **env},
                         capture_output=True, text=True)
    return out.stdout.strip() if out.returncode == 0 else None


@pytest.fixture(scope="session")
def comma_locale(tmp_path_factory):
    """Environment variables that give a child process a C library with ',' as the decimal
    separator: an installed locale, else de_DE.UTF-8 compiled by localedef into a temporary
    LOCPATH (no root needed)."""
    listed = []
    if shutil.which("locale"):
        listed = subprocess.run(["locale", "-a"], capture_output=True,
                                text=True).stdout.split()
    for name in listed:
        if COMMA_LOCALES.match(name) and _decimal_point({"LC_ALL": name}) == ",":
            return {"LC_ALL": name}
    source = Path("/usr/share/i18n/locales/de_DE")
    if shutil.which("localedef") and source.is_file():
        path = tmp_path_factory.mktemp("locales")
        subprocess.run(["localedef", "-i", "de_DE", "-f", "UTF-8", str(path / "de_DE.UTF-8")],
                       capture_output=True)
        env = {"LOCPATH": str(path), "LC_ALL": "de_DE.UTF-8"}
        if _decimal_point(env) == ",":
            return env
    pytest.skip("no locale with ',' as the decimal separator is installed and localedef "
                "could not compile de_DE.UTF-8 (needs /usr/share/i18n/locales/de_DE)")


CHILD = r"""
import ctypes, importlib.util, json, locale, sys
locale.setlocale(locale.LC_ALL, "")              # the importer's locale, as an application has
printed = ctypes.create_string_buffer(32)
ctypes.CDLL(None).snprintf(printed, 32, b"%.2f", ctypes.c_double(1.25))
conftest, version, unzipdir, lut_file, positions = sys.argv[1:6]
spec = importlib.util.spec_from_file_location("fmu_helpers", conftest)
helpers = importlib.util.module_from_spec(spec)
spec.loader.exec_module(helpers)
c = helpers.Controller(helpers.Extracted(int(version), directory=unzipdir), mode="naive",
                       **({"lut_file": lut_file} if lut_file else {}))
V = []
for k, y in enumerate(json.loads(positions)):
    c.set_fix(y, k * 1e-3)
    V.append(c.outputs()["V"].tolist())
    c.step(k * 1e-3, 1e-3)
c.free()
print(json.dumps({"decimal_point": locale.localeconv()["decimal_point"],
                  "printf": printed.value.decode(), "V": V}))
"""


@pytest.mark.parametrize("lut", ("shipped", "user"))
@pytest.mark.parametrize("version", VERSIONS)
def test_lut_reader_ignores_a_comma_decimal_locale(version, lut, extracted, comma_locale,
                                                    tmp_path):
    """docs/fmu.md: numbers are parsed with '.' as the decimal separator whatever the host's
    locale. An importer whose C library reads '1,25' (setlocale(LC_ALL, "") under a comma
    locale) loads the shipped and a user LUT with their exact voltages."""
    fmu = extracted(version)
    if lut == "user":
        lut_file = write_lut(tmp_path / "lut.csv", 0.125 + 0.375 * np.arange(64) % 11.75)
        table = PhaseLUT.load(lut_file)
    else:
        lut_file, table = "", fmu.lut
    script = tmp_path / "child.py"
    script.write_text(CHILD)
    out = subprocess.run([sys.executable, str(script), str(Path(__file__).with_name("conftest.py")),
                          str(version), fmu.dir, str(lut_file), json.dumps(POSITIONS)],
                         env={**os.environ, **comma_locale}, capture_output=True, text=True,
                         cwd=tmp_path, timeout=120)
    assert out.returncode == 0, out.stdout + out.stderr
    result = json.loads(out.stdout.splitlines()[-1])
    assert result["decimal_point"] == "," and result["printf"] == "1,25"   # the locale is on
    np.testing.assert_array_equal(np.array(result["V"]), expected_voltages(table, POSITIONS))


# relative lut_file --------------------------------------------------------------------------

@pytest.mark.parametrize("version", VERSIONS)
def test_relative_lut_file_is_relative_to_the_working_directory(version, controller, extracted,
                                                                 tmp_path, monkeypatch):
    """docs/fmu.md: a non-empty lut_file is opened as given, a relative path relative to the
    importer's working directory - not to the FMU's resources folder (which has a lut.csv)."""
    (tmp_path / "tables").mkdir()
    mine = PhaseLUT.load(write_lut(tmp_path / "tables" / "lut.csv", 1.0 + np.arange(32) % 7))
    assert not np.array_equal(mine.voltages, extracted(version).lut.voltages)
    monkeypatch.chdir(tmp_path)
    c = controller(version, mode="naive", lut_file="tables/lut.csv")
    np.testing.assert_array_equal(run_positions(c, POSITIONS), expected_voltages(mine, POSITIONS))
    monkeypatch.chdir(tmp_path / "tables")
    c = controller(version, mode="naive", lut_file="lut.csv")      # ./lut.csv, the user's
    np.testing.assert_array_equal(run_positions(c, POSITIONS), expected_voltages(mine, POSITIONS))
    monkeypatch.chdir(tmp_path)               # no lut.csv here: refused, resources not searched
    c = controller(version, initialize=False, lut_file="lut.csv")
    with pytest.raises(FMICallException):
        c.initialize()
    assert any("lut.csv" in e and "no such file" in e for e in c.errors()), c.errors()


# the FMI 3 size limit -------------------------------------------------------------------------

@pytest.mark.parametrize("size", ((4096, 1025), (1025, 4096)))
def test_fmi3_refuses_more_than_4194304_cells(size, controller):
    """docs/fmu.md: the FMI 3 FMU accepts 1..4096 rows and columns with M * N <= 4194304; one
    cell more is refused at exitInitializationMode with the documented message."""
    M, N = size
    c = controller(3, initialize=False, M=M, N=N)
    with pytest.raises(FMICallException, match="ExitInitializationMode"):
        c.initialize()
    assert (f"M and N must be in 1..4096 with M * N <= 4194304, got M = {M}, N = {N}."
            in c.errors()), c.errors()


def test_fmi3_takes_4194304_cells(controller, extracted):
    """The largest RIS the FMI 3 FMU allows (4096 x 1024 = 4194304 cells) initialises and its
    V equals the Python reference's, every cell."""
    M, N = 4096, 1024
    c = controller(3, mode="naive", M=M, N=N)
    V = run_positions(c, POSITIONS[:1])[0]
    assert V.shape == (M * N,)
    geometry = RISGeometry(M=M, N=N)
    np.testing.assert_array_equal(V, expected_voltages(extracted(3).lut, POSITIONS[:1],
                                                       geometry)[0])


# serialized states of another build ------------------------------------------------------------

@pytest.mark.parametrize("field", ("format", "model data size"))
@pytest.mark.parametrize("version", VERSIONS)
def test_a_state_from_another_build_is_rejected(version, field, controller):
    """docs/reliability.md: the serialized state's header is magic, format (3), FMI version
    (uint32 each) and the size of the model data (uint64): a state whose format or model-data
    size is another build's is refused with "not a serialized state of this FMU build (FMI n,
    format 3, <size> bytes of model data)" and nothing is restored; the original loads."""
    c = controller(version)
    run_positions(c, POSITIONS)
    f = c.fmu
    get, free, save, load = ((f.getFMUState, f.freeFMUState, f.serializeFMUState,
                              f.deserializeFMUState) if c.fmi3 else
                             (f.getFMUstate, f.freeFMUstate, f.serializeFMUstate,
                              f.deSerializeFMUstate))
    state = get()
    blob = bytes(save(state))
    magic, form, fmi, size = struct.unpack_from("<IIIQ", blob)
    assert (magic, form, fmi) == (0x52495346, 3, version)
    if field == "format":
        other = struct.pack("<IIIQ", magic, 2, fmi, size) + blob[20:]
    else:
        other = struct.pack("<IIIQ", magic, form, fmi, size + 8) + blob[20:]
    c.messages.clear()
    with pytest.raises(FMICallException):
        load(other)
    assert c.errors() == [f"DeserializeFMUState: not a serialized state of this FMU build "
                          f"(FMI {version}, format 3, {size} bytes of model data)."]
    restored = load(blob)
    free(restored)
    free(state)


# LUT clamps ----------------------------------------------------------------------------------

CLAMP_BINS = 10            # (pi - 2^-50 + pi) * (10 / 2 pi) rounds up to 10: the upper clamp
CLAMP_VOLTAGES = [0.5, 7.25, 3.0, 5.5, 1.75, 8.0, 2.5, 6.0, 4.75, 9.5]   # all distinct
CLAMP_F = 1.5e6            # Hz: half a wavelength is about 100 m, so k0 d ~ pi is reachable


def _nudged(phase_of, u, wanted, limit=20000):
    """The double nearest ``u`` (stepping ulps outwards) whose phase satisfies ``wanted``."""
    lo = hi = u
    for _ in range(limit):
        for candidate in (lo, hi):
            if wanted(phase_of(candidate)):
                return candidate
        lo, hi = np.nextafter(lo, -np.inf), np.nextafter(hi, np.inf)
    raise AssertionError("no position gives the wanted phase")


def clamp_positions(geometry, cell):
    """Fixes on the normal through ``cell`` (the BS 50 m in front of it) whose phase at that
    cell is: exactly -pi; pi - 2^-50, the largest phase (x = (phi + pi) L / 2 pi rounds to L);
    and the centres of bins 0, 1, L - 2, L - 1. Returns (positions, the BS position)."""
    centre = geometry.cells[cell]
    r_tx = centre + [50.0, 0.0, 0.0]
    k0, L = geometry.k0, CLAMP_BINS

    def phase_of(u):
        return phases(geometry, r_tx, centre + [u, 0.0, 0.0])[cell]

    u_pi = PI / k0 - 50.0                   # k0 (50 + u) = pi: the wrap point
    us = [_nudged(phase_of, u_pi, lambda p: p == -PI),
          _nudged(phase_of, u_pi, lambda p: p == PI - 2.0 ** -50)]
    for i in (0, 1, L - 2, L - 1):
        target = -PI + (i + 0.5) * TWO_PI / L
        n = math.ceil((k0 * 60.0 - target) / TWO_PI)           # a path of at least 60 m
        us.append((target + n * TWO_PI) / k0 - 50.0)
    return [(centre + [u, 0.0, 0.0]).tolist() for u in us], r_tx


@pytest.mark.parametrize("version", VERSIONS)
def test_lut_clamps_to_the_first_and_last_bin(version, controller, tmp_path):
    """docs/fmu.md: V = voltages[i], i = floor((phi + pi) L / 2 pi) clamped to [0, L - 1]. A
    user LUT whose first two and last two bins differ; fixes that put phases at exactly -pi,
    at pi - 2^-50 (where the floor gives L), and at the centres of the first two and last two
    bins: every cell's V equals PhaseLUT's, and those cases really occur."""
    lut = PhaseLUT.load(write_lut(tmp_path / "clamp.csv", CLAMP_VOLTAGES))
    geometry = RISGeometry(M=30, N=30, frequency=CLAMP_F)
    cell = 0
    positions, r_tx = clamp_positions(geometry, cell)
    phi = np.array([phases(geometry, r_tx, y) for y in positions])
    raw = np.floor((phi + PI) * (CLAMP_BINS / TWO_PI))
    assert phi[0, cell] == -PI and raw[1, cell] == CLAMP_BINS
    assert lut.index(phi[:, cell]).tolist() == [0, CLAMP_BINS - 1, 0, 1, 8, 9]
    c = controller(version, mode="naive", f=CLAMP_F, r_tx=r_tx.tolist(),
                   lut_file=str(tmp_path / "clamp.csv"))
    V = run_positions(c, positions)
    np.testing.assert_array_equal(V, expected_voltages(lut, positions, geometry, r_tx))
    assert V[1, cell] == CLAMP_VOLTAGES[-1] and V[0, cell] == CLAMP_VOLTAGES[0]


def test_python_lut_clamps_at_plus_and_minus_pi():
    """PhaseLUT.index at the edges: -pi is bin 0, +pi (one past the last bin) is bin L - 1, as
    is pi - 2^-50, which the floor puts at L; NaN-free phases never leave [0, L - 1]."""
    lut = PhaseLUT(CLAMP_VOLTAGES)
    edges = [-PI, np.nextafter(-PI, 0.0), PI - 2.0 ** -50, PI, np.nextafter(PI, 4.0)]
    assert lut.index(edges).tolist() == [0, 0, 9, 9, 9]
    assert lut.voltage(edges).tolist() == [0.5, 0.5, 9.5, 9.5, 9.5]


# RIS_REQUIRE_FMUS -----------------------------------------------------------------------------

def test_missing_fmus_fail_when_required(tmp_path):
    """.ci/run sets RIS_REQUIRE_FMUS=1: with no FMU built (RIS_FMU_DIR an empty folder) the FMU
    tests - in tests/fmu and elsewhere (tests/cosim/test_master.py) - fail; without the
    variable they are skipped, as a developer without a build wants."""
    tests = ["tests/fmu/test_fmu_package.py::test_fmpy_validate",
             "tests/cosim/test_master.py::test_fmu_engine_with_jitter_dropouts_and_realizations"]
    base = {**os.environ, "RIS_FMU_DIR": str(tmp_path), "RIS_REQUIRE_TOOLS": ""}
    runs = {}
    for required in ("1", ""):
        out = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                              "--rootdir", str(ROOT), *tests],
                             env={**base, "RIS_REQUIRE_FMUS": required}, cwd=ROOT,
                             capture_output=True, text=True, timeout=300)
        runs[required] = out
    failed, skipped = runs["1"], runs[""]
    assert failed.returncode == 1, failed.stdout + failed.stderr
    assert re.search(r"\b3 failed\b", failed.stdout) and "RIS_REQUIRE_FMUS=1" in failed.stdout, \
        failed.stdout
    assert skipped.returncode == 0 and re.search(r"\b3 skipped\b", skipped.stdout), \
        skipped.stdout + skipped.stderr
