"""plant/tables.py, the Python twin of the plant FMUs' table reader (fmu_src/UETrajectory/
table.c): exact round trips, the lines it accepts, the shared bad-table vectors with the
reasons their README gives, its look-up, and its constants against table.h. That the C reader
gives the same messages is tested with the FMUs (test_trajectory_fmu.py, test_localizer_fmu.py).
"""

import re
from pathlib import Path

import numpy as np
import pytest

from ris_predictive_control.physics.constants import MAX_COORDINATE
from ris_predictive_control.plant import tables
from ris_predictive_control.plant.tables import position_at, read_table, write_table

from plant_fmus import c_defines

REPO = Path(__file__).parents[2]
VECTORS = REPO / "tests" / "vectors" / "tables"
TABLE_H = REPO / "fmu_src" / "UETrajectory" / "table.h"
ENTRY = re.compile(r"^(\S+\.csv): (.+?) -> (.+)$")


def vector_reasons():
    """file name -> the message without its path, from the vectors' README."""
    out = {}
    for line in (VECTORS / "README.txt").read_text().splitlines():
        m = ENTRY.match(line)
        if m:
            out[m.group(1)] = m.group(3)
    return out


REASONS = vector_reasons()


def reason(message, path):
    """A reader's message without the path it starts with."""
    assert message.startswith(str(path)), message
    rest = message[len(str(path)):]
    return rest[2:] if rest.startswith((", ", ": ")) else rest


def test_every_vector_is_described_and_every_description_has_its_file():
    files = {p.name for p in VECTORS.glob("*.csv")}
    assert len(files) >= 15
    assert files == set(REASONS), files ^ set(REASONS)


@pytest.mark.parametrize("name", sorted(REASONS))
def test_python_reader_rejects_each_vector_with_its_reason(name):
    path = VECTORS / name
    with pytest.raises(ValueError) as err:
        read_table(path)
    assert reason(str(err.value), path) == REASONS[name]


def test_constants_equal_table_h():
    c = c_defines(TABLE_H)
    assert c["TABLE_HEADER"].strip('"') == tables.TABLE_HEADER
    assert int(c["TABLE_COLUMNS"]) == len(tables.TABLE_COLUMNS)
    assert int(c["TABLE_MAX_LINE"]) == tables.TABLE_MAX_LINE
    assert int(c["TABLE_MAX_FILE_SIZE"]) == tables.TABLE_MAX_FILE_SIZE
    assert int(c["TABLE_MAX_ROWS"]) == tables.TABLE_MAX_ROWS
    assert float(c["TIME_TOLERANCE"]) == tables.TIME_TOLERANCE


def test_round_trip_is_exact(tmp_path):
    rng = np.random.default_rng(5)
    t = np.cumsum(rng.uniform(1e-6, 1.0, 500)) - 3.0
    xyz = rng.uniform(-1, 1, (500, 3)) * 10.0 ** rng.integers(-12, 6, (500, 3))
    xyz[0] = [MAX_COORDINATE, -MAX_COORDINATE, 0.0]
    xyz[1] = [5e-324, -0.0, 1.0 / 3.0]
    path = tmp_path / "table.csv"
    write_table(path, t, xyz)
    t2, xyz2 = read_table(path)
    assert t2.tobytes() == t.tobytes()
    np.testing.assert_array_equal(xyz2, xyz)
    assert path.read_text().splitlines()[0] == "t,x,y,z"


def test_accepts_crlf_bom_comments_blanks_and_spaces(tmp_path):
    path = tmp_path / "loose.csv"
    path.write_bytes(b"\xef\xbb\xbf# a comment\r\n\r\n t , x ,y,\tz\r\n  # another\n"
                     b" 0 , 1.5 ,-2e3, +.5\r\n1.,2,3,4")
    t, xyz = read_table(path)
    np.testing.assert_array_equal(t, [0.0, 1.0])
    np.testing.assert_array_equal(xyz, [[1.5, -2000.0, 0.5], [2.0, 3.0, 4.0]])


def test_refuses_files_over_the_size_limit(tmp_path):
    path = tmp_path / "huge.csv"
    with open(path, "wb") as f:          # sparse: nothing is written but the size
        f.truncate(tables.TABLE_MAX_FILE_SIZE + 1)
    with pytest.raises(ValueError, match="larger than 67108864 bytes"):
        read_table(path)
    with pytest.raises(ValueError, match="not a regular file"):
        read_table(tmp_path)


@pytest.mark.parametrize("t, xyz", [
    ([0.0, 0.0], [[0, 0, 0], [1, 1, 1]]),
    ([0.0, np.nan], [[0, 0, 0], [1, 1, 1]]),
    ([0.0], [[0, 2e6, 0]]),
    ([], np.zeros((0, 3))),
    ([0.0, 1.0], [[0, 0, 0]]),
])
def test_write_table_refuses_what_would_not_read_back(tmp_path, t, xyz):
    with pytest.raises(ValueError):
        write_table(tmp_path / "bad.csv", t, xyz)


def test_position_at_rows_interpolation_and_ends():
    t = np.array([0.0, 0.1, 0.25, 0.4])
    xyz = np.array([[0.0, 1.0, 2.0], [1.0, -1.0, 2.0], [4.0, 0.0, 0.0], [4.0, 3.0, -1.0]])
    for s in np.linspace(-0.1, 0.5, 61):
        expected = [np.interp(s, t, xyz[:, i]) for i in range(3)]
        np.testing.assert_allclose(position_at(t, xyz, s), expected, rtol=0, atol=1e-12)
    # within the tolerance of a row: the row itself, bit for bit
    for i, ti in enumerate(t):
        for ds in (-0.9e-9, 0.0, 0.9e-9):
            assert position_at(t, xyz, ti + ds).tolist() == xyz[i].tolist()
    assert position_at(t, xyz, 0.1 + 3e-9).tolist() != xyz[1].tolist()
