"""Reading the data files users bring: JSON (scenarios, studies, car parameters, results) and
CSV (LUTs, measured Gamma(V) curves, acceleration profiles, drone logs).

Every problem is a ValueError that names the file and, for CSV, the line and what was expected.
CSV files here are UTF-8 (a byte-order mark is allowed), ignore blank lines and lines starting
with ``#``, and start with a header line naming the columns.
"""

import csv
import json
import os
import stat
from pathlib import Path

import numpy as np

COMMENT = "#"
MAX_FILE_BYTES = 64 * 2**20     # larger data files are refused (the shipped ones are < 1 MiB)


def read_text(path, what="file"):
    """The text of ``path``; ValueError "cannot read <what> <path>: <why>" if it cannot be read.

    Only regular files are read (a FIFO would block, a device such as /dev/zero never end),
    and at most :data:`MAX_FILE_BYTES`.
    """
    path = Path(path)
    try:
        if not path.exists():
            raise ValueError(f"cannot read {what} {path}: no such file")
        if not stat.S_ISREG(path.stat().st_mode):
            raise ValueError(f"cannot read {what} {path}: not a regular file (a folder, a FIFO "
                             "or a device)")
        # O_NONBLOCK: should the path become a FIFO after the check, opening it does not block
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
        with os.fdopen(fd, "rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise ValueError(f"cannot read {what} {path}: {exc.strerror or exc}") from None
    if len(data) > MAX_FILE_BYTES:
        raise ValueError(f"cannot read {what} {path}: larger than {MAX_FILE_BYTES // 2**20} MiB")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ValueError(f"cannot read {what} {path}: not UTF-8 text (byte {exc.start})") from None


class _NotJSON(ValueError):
    pass


def _not_json(constant):
    # Python's json module reads NaN and Infinity, which JSON does not have
    raise _NotJSON(constant)


def read_json(path, what="JSON file"):
    """The parsed content of a JSON file; a ValueError if it cannot be read or is not JSON."""
    text = read_text(path, what)
    try:
        return json.loads(text, parse_constant=_not_json)
    except json.JSONDecodeError as exc:
        raise ValueError(f"{what} {path} is not valid JSON: {exc}") from None
    except _NotJSON as exc:
        raise ValueError(f"{what} {path} is not valid JSON: it holds {exc}, which JSON does not "
                         "have") from None
    except RecursionError:
        raise ValueError(f"{what} {path} is nested too deeply to be a data file") from None


def _header_field(name):
    return name.replace(" ", "")


def read_csv(path, columns, what="CSV file", exact=True, min_rows=2):
    """Read the named numeric columns of a CSV file.

    Parameters
    ----------
    path : path
    columns : sequence of str
        Columns to read, in the order wanted.
    what : str
        What the file is, for messages ("LUT file", "TII CSV", ...).
    exact : bool
        The header must be exactly ``columns`` (True), or must contain them among others.
    min_rows : int
        Fewest data rows accepted.

    Returns
    -------
    values : ndarray, shape (rows, len(columns))
        Finite numbers, in file order.
    lines : ndarray of int, shape (rows,)
        The line number of each row (1-based), for the caller's own messages.
    """
    path = Path(path)
    columns = tuple(columns)
    header = ",".join(columns)
    numbered = [(n, s) for n, s in enumerate(read_text(path, what).splitlines(), 1)
                if s.strip() and not s.lstrip().startswith(COMMENT)]
    if not numbered:
        raise ValueError(f"{path}: no header line '{header}' found")
    rows = csv.reader(s for _, s in numbered)
    names = [_header_field(f) for f in next(rows)]
    if exact and tuple(names) != columns:
        raise ValueError(f"{path}, line {numbered[0][0]}: expected the header '{header}', "
                         f"got '{numbered[0][1].strip()}'")
    missing = [c for c in columns if c not in names]
    if missing:
        raise ValueError(f"{path}: missing the columns {missing}; a {what} needs "
                         f"{list(columns)} (found {len(names)} columns)")
    index = [names.index(c) for c in columns]
    values, lines = [], []
    for (n, line), fields in zip(numbered[1:], rows):
        if exact and len(fields) != len(columns):
            raise ValueError(f"{path}, line {n}: expected {len(columns)} values ({header}), "
                             f"got '{line.strip()}'")
        try:
            row = [float(fields[i]) for i in index]
        except (IndexError, ValueError):
            raise ValueError(f"{path}, line {n}: expected numbers in the columns {header}, "
                             f"got '{line.strip()}'") from None
        if not np.all(np.isfinite(row)):
            raise ValueError(f"{path}, line {n}: NaN or infinite value in '{line.strip()}'")
        values.append(row)
        lines.append(n)
    if len(values) < min_rows:
        raise ValueError(f"{path}: needs at least {min_rows} data rows, found {len(values)}")
    return np.array(values, dtype=float), np.array(lines)


def check_increasing(path, name, values, lines):
    """Raise a ValueError naming the line where ``values`` (read by :func:`read_csv`) stops
    increasing strictly."""
    bad = np.flatnonzero(np.diff(values) <= 0.0)
    if bad.size:
        i = bad[0] + 1
        raise ValueError(f"{path}, line {lines[i]}: {name} must increase strictly (got "
                         f"{values[i]:g} s after {values[i - 1]:g} s)")
