"""Time tables ``t,x,y,z`` (s, m): the trajectory the UETrajectory FMU plays and the fixes the
Localizer FMU replays (docs/plant-fmus.md, "The table format").

:func:`read_table` reads a table exactly as the FMUs' ``table.c`` does: the same limits, the same
lines accepted, the same first problem reported (the same message), the same numbers.
:func:`write_table` writes 17 significant digits, so a round trip is exact. :func:`position_at`
is the FMU's look-up (a row within :data:`TIME_TOLERANCE` exactly, else linear between rows).

>>> import numpy as np, tempfile, os
>>> path = os.path.join(tempfile.mkdtemp(), "path.csv")
>>> write_table(path, [0.0, 0.5], [[1.0, 2.0, 3.0], [2.0, 2.0, 3.0]])
>>> t, xyz = read_table(path)
>>> position_at(t, xyz, 0.25).tolist()
[1.5, 2.0, 3.0]
"""

import math
import os
import re
import stat

import numpy as np

from ..physics.constants import MAX_COORDINATE

TABLE_COLUMNS = ("t", "x", "y", "z")
TABLE_HEADER = ",".join(TABLE_COLUMNS)
TABLE_MAX_LINE = 4096             # bytes of a line, without its LF or CR LF (table.h)
TABLE_MAX_FILE_SIZE = 64 * 2**20  # bytes (table.h)
TABLE_MAX_ROWS = 2**22            # rows (table.h)
TIME_TOLERANCE = 1e-9             # s: a time this close to a row's time is that row's (table.h)
_QUOTED = 60                      # bytes of a bad line quoted in its message (table.c: QUOTED)
_CONTROL = re.compile(rb"[\x00-\x08\x0a-\x1f\x7f]")
# what Python's float() and C's strtod() both read, and read alike (table.c's isDecimal)
_DECIMAL = re.compile(r"[ \t]*[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?[ \t]*")


def write_table(path, t, xyz):
    """Write the table ``t`` (K,) s, ``xyz`` (K, 3) m to ``path`` with 17 significant digits.

    ValueError if it would not read back (times not finite and strictly increasing,
    coordinates not within +/- MAX_COORDINATE, no or too many rows).
    """
    t = np.asarray(t, dtype=float).reshape(-1)
    xyz = np.asarray(xyz, dtype=float).reshape(-1, 3)
    if len(t) != len(xyz) or not 1 <= len(t) <= TABLE_MAX_ROWS:
        raise ValueError(f"need 1 to {TABLE_MAX_ROWS} rows of t and xyz alike, got {len(t)} "
                         f"and {len(xyz)}")
    if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise ValueError("the times must be finite and increase strictly")
    if not np.all(np.abs(xyz) <= MAX_COORDINATE):
        raise ValueError(f"the coordinates must be within +/- {MAX_COORDINATE:g} m")
    lines = [TABLE_HEADER] + [",".join(f"{v:.17g}" for v in (ti, *row))
                              for ti, row in zip(t.tolist(), xyz.tolist())]
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write("\n".join(lines) + "\n")


def _read_bytes(path):
    """The file's bytes (only a regular file of at most TABLE_MAX_FILE_SIZE bytes)."""
    try:
        info = os.stat(path)
    except OSError:
        info = None
    if info is None or not stat.S_ISREG(info.st_mode):
        raise ValueError(f"{path}: no such file, or not a regular file (a folder, a FIFO or a "
                         "device)")
    if info.st_size > TABLE_MAX_FILE_SIZE:
        raise ValueError(f"{path}: larger than {TABLE_MAX_FILE_SIZE} bytes (the table format's "
                         "limit)")
    try:
        with open(path, "rb") as f:
            data = f.read(TABLE_MAX_FILE_SIZE + 1)
    except OSError:
        raise ValueError(f"{path}: cannot open the file") from None
    return data[3:] if data.startswith(b"\xef\xbb\xbf") else data


def _lines(data):
    """(number, bytes) of each line: split at LF, the CR of a CR LF dropped."""
    parts = data.split(b"\n")
    last = parts.pop()                      # after the final LF: b"" or a line without one
    for n, line in enumerate(parts, 1):
        yield n, line[:-1] if line.endswith(b"\r") else line
    if last:
        yield len(parts) + 1, last


def _decode(line):
    """A line's text: at most TABLE_MAX_LINE bytes, UTF-8 without control characters but tab
    (table.c's readLine and checkText, the first problem of the line reported)."""
    if len(line) > TABLE_MAX_LINE:
        raise ValueError(f"longer than {TABLE_MAX_LINE} bytes (the table format's limit)")
    control = _CONTROL.search(line)
    try:
        text = line.decode("utf-8") if control is None else line[:control.start()].decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"not UTF-8 text (byte {exc.start + 1} of the line)") from None
    if control is not None:
        raise ValueError(f"control character 0x{line[control.start()]:02X} (only tab is allowed "
                         "in a line; lines end with LF or CR LF)")
    return text


def _quote(line):
    """The start of a bad line, for its message: bytes of printable ASCII, the rest as '?'."""
    raw = line.strip(" \t").encode("utf-8")
    text = "".join(chr(b) if 0x20 <= b <= 0x7E else "?" for b in raw[:_QUOTED])
    return text + ("..." if len(raw) > _QUOTED else "")


def _parse_row(line, previous):
    """A data line -> (t, x, y, z), checked against the row before it (table.c's parseRow and
    checkRow)."""
    fields = line.split(",")
    row = None
    if len(fields) == len(TABLE_COLUMNS) and all(_DECIMAL.fullmatch(f) for f in fields):
        row = tuple(float(f) for f in fields)
    if row is None or not all(math.isfinite(v) for v in row):
        raise ValueError(f"expected {len(TABLE_COLUMNS)} finite numbers '{TABLE_HEADER}', got "
                         f"'{_quote(line)}'")
    if previous is not None and not row[0] > previous[0]:
        raise ValueError(f"time {row[0]:.17g} s is not after the previous row's "
                         f"{previous[0]:.17g} s (times must increase strictly)")
    for name, value in zip(TABLE_COLUMNS[1:], row[1:]):
        if not abs(value) <= MAX_COORDINATE:
            raise ValueError(f"{name} = {value:.17g} m is beyond +/- {MAX_COORDINATE:g} m")
    return row


def read_table(path):
    """(t (K,) s, xyz (K, 3) m) of a table file, read as the FMUs' table.c reads it; ValueError
    "<path>, line <n>: <problem>" (or "<path>: <problem>" for the whole file) otherwise."""
    header, rows = False, []
    for n, raw in _lines(_read_bytes(path)):
        try:
            line = _decode(raw)
            content = line.lstrip(" \t")
            if not content or content.startswith("#"):
                continue
            if not header:
                if line.replace(" ", "").replace("\t", "") != TABLE_HEADER:
                    raise ValueError(f"expected the header line '{TABLE_HEADER}'")
                header = True
                continue
            row = _parse_row(line, rows[-1] if rows else None)
            if len(rows) >= TABLE_MAX_ROWS:
                raise ValueError(f"more than {TABLE_MAX_ROWS} rows (the table format's limit)")
        except ValueError as exc:
            raise ValueError(f"{path}, line {n}: {exc}") from None
        rows.append(row)
    if not header:
        raise ValueError(f"{path}: expected the header line '{TABLE_HEADER}'")
    if not rows:
        raise ValueError(f"{path}: needs at least 1 data line, found 0")
    table = np.array(rows, dtype=float)
    return table[:, 0].copy(), table[:, 1:].copy()


def position_at(t, xyz, s):
    """The table's position at time ``s``, as the UETrajectory FMU computes it: the row itself
    when ``s`` is within :data:`TIME_TOLERANCE` of the last row at or before ``s +
    TIME_TOLERANCE``, else linear between the two neighbouring rows; before the first row the
    first row, after the last row the last row. ndarray (3,), m."""
    t = np.asarray(t, dtype=float)
    xyz = np.asarray(xyz, dtype=float)
    i = int(np.searchsorted(t, s + TIME_TOLERANCE, side="right")) - 1
    if i < 0:
        return xyz[0].copy()
    if i == len(t) - 1 or t[i] - TIME_TOLERANCE <= s <= t[i] + TIME_TOLERANCE:
        return xyz[i].copy()
    w = (s - t[i]) / (t[i + 1] - t[i])
    return xyz[i] + w * (xyz[i + 1] - xyz[i])
