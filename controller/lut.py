"""Phase-to-voltage look-up table (docs/physics.md section 3).

The table has L uniform bins over [-pi, pi); bin i holds the voltage whose reflection phase is
nearest, in the wrapped sense, to the bin centre -pi + (i + 1/2) 2 pi / L. Phases the cell cannot
reach therefore map to the nearer end of its span. :meth:`PhaseLUT.quantised` builds the same
L-bin table for 1- to 4-bit hardware: only 2^B distinct voltages. A look-up is O(1):
``i = floor((phi + pi) * (L / 2 pi))``, clamped to [0, L - 1] - the same expression as the C FMU.

File format (shared with the FMU's ``resources/lut.csv``)::

    # comment lines
    phase_rad,voltage_V
    <bin centre>,<voltage>     (L lines, in bin order)

:func:`read_lut` reads it exactly as the FMU's ``lut.c`` does (docs/fmu.md, "The LUT file"): the
same limits, the same lines accepted, the same first problem reported, the same numbers.
"""

import functools
import math
import os
import re
from pathlib import Path

import numpy as np

from ..physics import constants as k
from ..physics.cell import CellParameters, reflection_coefficient
from ..physics.datafiles import read_csv, read_text

DEFAULT_LUT_FILE = Path(__file__).parent / "data" / "lut_default.csv"
LUT_COLUMNS = ("phase_rad", "voltage_V")
LUT_HEADER = ",".join(LUT_COLUMNS)
LUT_MAX_LINE = 4096             # bytes of a line, without its LF or CR LF (lut.h)
LUT_MAX_FILE_SIZE = 64 * 2**20  # bytes (lut.h; read_text refuses larger files too)
CURVE_COLUMNS = ("voltage_V", "gamma_re", "gamma_im")
_CHUNK = 256         # bins per vectorised nearest-phase search
_QUOTED = 60         # bytes of a bad line quoted in its message (lut.c: QUOTED)
_CONTROL = re.compile(r"[\x00-\x08\x0a-\x1f\x7f]")
# what Python's float() and C's strtod() both read, and read alike (lut.c's isDecimal)
_DECIMAL = re.compile(r"[ \t]*[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?[ \t]*")


def bin_centres(bins):
    """Centres of ``bins`` uniform phase bins over [-pi, pi), rad, shape (bins,)."""
    return -k.PI + (np.arange(bins) + 0.5) * (k.TWO_PI / bins)


def uniform_phase(phi, bits):
    """Each phase (array_like, rad) quantised to the nearest of the 2^``bits`` phases
    2 pi i / 2^bits, wrapped to [-pi, pi): a B-bit cell of unit amplitude and a full 2 pi span
    (ideal reflection with a quantised table, docs/physics.md section 3)."""
    step = k.TWO_PI / 2 ** int(bits)
    level = np.round(np.asarray(phi, dtype=float) / step) * step
    return np.mod(level + k.PI, k.TWO_PI) - k.PI


def quantisation_loss_db(bits):
    """The uniform phase-quantisation loss of a large array, dB: -20 log10(sinc(pi / 2^B)) with
    sinc(x) = sin(x) / x (the phase error is uniform over +-pi / 2^B; 3.92 dB for 1 bit)."""
    return float(-20.0 * np.log10(np.sinc(1.0 / 2 ** int(bits))))    # np.sinc(x): sin(pi x)/(pi x)


def _nearest_wrapped(targets, phases):
    """Index into ``phases`` of the nearest phase (wrapped distance) for each target."""
    out = np.empty(len(targets), dtype=np.intp)
    for start in range(0, len(targets), _CHUNK):
        t = targets[start:start + _CHUNK, None]
        dist = np.abs(np.angle(np.exp(1j * (t - phases[None, :]))))
        out[start:start + _CHUNK] = np.argmin(dist, axis=1)
    return out


def _lines(text):
    """(number, line) of each line of ``text``: split at LF, the CR of a CR LF dropped (a CR
    anywhere else stays, a control character)."""
    parts = text.split("\n")
    last = parts.pop()                      # after the final LF: "" or a line without one
    for n, line in enumerate(parts, 1):
        yield n, line[:-1] if line.endswith("\r") else line
    if last:
        yield len(parts) + 1, last


def _check_text(line):
    """Any line: at most LUT_MAX_LINE bytes, no control character but tab (lut.c's readLine
    and checkText; read_text has checked the UTF-8)."""
    size = len(line) if line.isascii() else len(line.encode("utf-8"))
    if size > LUT_MAX_LINE:
        raise ValueError(f"longer than {LUT_MAX_LINE} bytes (the LUT format's limit)")
    bad = _CONTROL.search(line)
    if bad:
        raise ValueError(f"control character 0x{ord(bad.group()):02X} (only tab is allowed in "
                         "a line; lines end with LF or CR LF)")


def _quote(line):
    """The start of a bad line, for its message: bytes of printable ASCII, the rest as '?'."""
    raw = line.strip(" \t").encode("utf-8")
    text = "".join(chr(b) if 0x20 <= b <= 0x7E else "?" for b in raw[:_QUOTED])
    return text + ("..." if len(raw) > _QUOTED else "")


def _parse_row(line):
    """A data line -> (phase, voltage) (lut.c's parseRow)."""
    fields = line.split(",")
    if len(fields) == 2 and all(_DECIMAL.fullmatch(f) for f in fields):
        phase, voltage = float(fields[0]), float(fields[1])
        if math.isfinite(phase) and math.isfinite(voltage):
            if voltage < 0.0:
                raise ValueError("negative voltage")
            return phase, voltage
    raise ValueError(f"expected 2 finite numbers '{LUT_HEADER}', got '{_quote(line)}'")


def _read_line(line, header):
    """None for a blank or comment line, "header", or the row (phase, voltage); ValueError
    with the problem."""
    _check_text(line)
    content = line.lstrip(" \t")
    if not content or content.startswith("#"):
        return None
    if header:
        return _parse_row(line)
    if line.replace(" ", "").replace("\t", "") != LUT_HEADER:
        raise ValueError(f"expected the header line '{LUT_HEADER}'")
    return "header"


def _check_grid(path, lines, phases):
    """The first bin centre more than LUT_GRID_TOLERANCE off the uniform grid is an error."""
    expected = bin_centres(len(phases))
    off = np.flatnonzero(~(np.abs(phases - expected) <= k.LUT_GRID_TOLERANCE))
    if off.size:
        i = off[0]
        raise ValueError(f"{path}, line {lines[i]}: bin {i} centre {phases[i]:.17g} rad is not "
                         f"on the uniform grid of {len(phases)} bins (expected {expected[i]:.17g} "
                         "rad)")


@functools.lru_cache(maxsize=1)
def _shipped_voltages():
    """The shipped table's voltages, read once per process (read-only)."""
    v = PhaseLUT.load(DEFAULT_LUT_FILE).voltages.copy()
    v.flags.writeable = False
    return v


def read_lut(path):
    """The voltages of a LUT file, ndarray (L,), read as the FMU's lut.c reads it; ValueError
    "<path>, line <n>: <problem>" (or "<path>: <problem>" for the whole file) otherwise."""
    try:
        size = os.stat(path).st_size
    except OSError:
        size = 0                            # read_text says what is wrong
    if size > LUT_MAX_FILE_SIZE:
        raise ValueError(f"{path}: larger than {LUT_MAX_FILE_SIZE} bytes (the LUT format's "
                         "limit)")
    header, rows = False, []
    for n, line in _lines(read_text(path, "LUT file")):
        try:
            item = _read_line(line, header)
            if isinstance(item, tuple) and len(rows) >= k.LUT_MAX_BINS:
                raise ValueError(f"more than {k.LUT_MAX_BINS} bins")
        except ValueError as exc:
            raise ValueError(f"{path}, line {n}: {exc}") from None
        header = header or item == "header"
        if isinstance(item, tuple):
            rows.append((n,) + item)
    if not header:
        raise ValueError(f"{path}: expected the header line '{LUT_HEADER}'")
    if len(rows) < 2:
        raise ValueError(f"{path}: needs at least 2 data lines, found {len(rows)}")
    lines, phases, voltages = (np.array(column) for column in zip(*rows))
    _check_grid(path, lines, phases)
    return voltages


class PhaseLUT:
    """Uniformly indexed phase -> varactor voltage table.

    Parameters
    ----------
    voltages : array_like, shape (L,)
        Voltage of each phase bin, V, L >= 2.
    """

    def __init__(self, voltages):
        v = np.asarray(voltages, dtype=float)
        if v.ndim != 1 or len(v) < 2 or not np.all(np.isfinite(v)) or np.any(v < 0):
            raise ValueError("LUT voltages must be a 1-D array of >= 2 finite, non-negative values")
        if len(v) > k.LUT_MAX_BINS:
            raise ValueError(f"LUT has {len(v)} bins, more than {k.LUT_MAX_BINS}")
        self.voltages = v
        self.bins = len(v)
        self._scale = self.bins / k.TWO_PI

    @property
    def centres(self):
        """Bin centre phases, rad, shape (L,)."""
        return bin_centres(self.bins)

    @property
    def bin_edges(self):
        """Bin edges -pi + i 2 pi / L, i = 0..L, rad, shape (L + 1,)."""
        return -k.PI + np.arange(self.bins + 1) * (k.TWO_PI / self.bins)

    def index(self, phi):
        """Bin index of each phase (array_like, rad) -> int array of the same shape."""
        i = np.floor((np.asarray(phi, dtype=float) + k.PI) * self._scale).astype(np.intp)
        return np.clip(i, 0, self.bins - 1)

    def voltage(self, phi):
        """Varactor voltage for each desired phase (array_like, rad) -> V, same shape."""
        return self.voltages[self.index(phi)]

    @classmethod
    def from_curve(cls, voltage, gamma, bins=k.LUT_BINS):
        """Build the table from a sampled Gamma(V) curve (model or measurement).

        Parameters
        ----------
        voltage : array_like, shape (S,)
            Voltages, V.
        gamma : array_like of complex, shape (S,)
            Reflection coefficient at each voltage.
        bins : int
            Number of phase bins L.
        """
        voltage = np.asarray(voltage, dtype=float)
        phases = np.angle(np.asarray(gamma, dtype=complex))
        if voltage.shape != phases.shape or voltage.ndim != 1 or len(voltage) < 2:
            raise ValueError("voltage and gamma must be 1-D arrays of the same length >= 2")
        return cls(voltage[_nearest_wrapped(bin_centres(bins), phases)])

    @classmethod
    def from_cell_model(cls, params=CellParameters(), bins=k.LUT_BINS,
                        samples=k.LUT_VOLTAGE_SAMPLES, v_min=k.V_MIN, v_max=k.V_MAX):
        """Build the table from the varactor cell model sampled at ``samples`` voltages."""
        v = np.linspace(v_min, v_max, samples)
        return cls.from_curve(v, reflection_coefficient(v, params), bins)

    @classmethod
    def quantised(cls, bits, params=CellParameters(), bins=k.LUT_BINS,
                  samples=k.LUT_VOLTAGE_SAMPLES, v_min=k.V_MIN, v_max=k.V_MAX):
        """A table of ``bins`` bins holding only 2^``bits`` voltage states (1- to 4-bit RIS
        hardware; ``bits=None`` is :meth:`from_cell_model`), docs/physics.md section 3.

        The N = 2^bits target phases are equally spaced, d = min(2 pi / N, S / (N - 1)) apart,
        and centred on the cell's unwrapped phase span S over [v_min, v_max]: uniform
        quantisation (2 pi / N apart) where the span allows it, else both span ends with equal
        steps between them. Each state is the sampled voltage whose phase is nearest to its
        target; each bin then gets the state whose phase is nearest to the bin centre (wrapped).
        """
        if bits is None:
            return cls.from_cell_model(params, bins, samples, v_min, v_max)
        if isinstance(bits, bool) or not isinstance(bits, (int, np.integer)) \
                or not 1 <= bits <= k.LUT_MAX_STATE_BITS:
            raise ValueError(f"bits must be an integer in 1..{k.LUT_MAX_STATE_BITS} or None "
                             f"(continuous), got {bits!r}")
        v = np.linspace(v_min, v_max, samples)
        phase = np.unwrap(np.angle(reflection_coefficient(v, params)))
        n = 2 ** int(bits)
        low, high = phase.min(), phase.max()
        step = min(k.TWO_PI / n, (high - low) / (n - 1))
        targets = 0.5 * (low + high) + (np.arange(n) - 0.5 * (n - 1)) * step
        states = v[np.argmin(np.abs(phase[None, :] - targets[:, None]), axis=1)]
        states = np.unique(states)          # ascending; a flat curve could merge two targets
        if len(states) < n:
            raise ValueError(f"the cell model gives only {len(states)} distinct states for "
                             f"{bits} bits: its phase span is too small")
        state_phase = np.angle(reflection_coefficient(states, params))
        return cls(states[_nearest_wrapped(bin_centres(bins), state_phase)])

    @property
    def states(self):
        """The distinct voltages of the table, V, ascending."""
        return np.unique(self.voltages)

    @classmethod
    def default(cls):
        """The shipped table (``controller/data/lut_default.csv``, from the cell model; the file
        is read once per process)."""
        return cls(_shipped_voltages().copy())

    def is_shipped(self):
        """True when this table holds the shipped table's voltages (what the FMUs carry in
        their resources), so an FMU needs no ``lut_file`` for it."""
        return np.array_equal(self.voltages, _shipped_voltages())

    @classmethod
    def load(cls, path):
        """Read a LUT file (:func:`read_lut`); ValueError if malformed."""
        return cls(read_lut(path))

    @classmethod
    def load_curve(cls, path, bins=k.LUT_BINS):
        """Build the table from a measured curve file (header ``voltage_V,gamma_re,gamma_im``)."""
        rows, _ = read_csv(path, CURVE_COLUMNS, "Gamma(V) curve file")
        return cls.from_curve(rows[:, 0], rows[:, 1] + 1j * rows[:, 2], bins)

    def save(self, path, comment="RIS phase-to-voltage LUT"):
        """Write the table in the shared file format (17 significant digits)."""
        lines = [f"# {comment}", f"# {self.bins} uniform bins over [-pi, pi); one line per bin centre",
                 ",".join(LUT_COLUMNS)]
        lines += [f"{p:.17g},{v:.17g}" for p, v in zip(self.centres, self.voltages)]
        Path(path).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    # regenerate the shipped table (in a checkout: python -m ris_predictive_control.controller.lut
    # controller/data/lut_default.csv, then reinstall)
    import sys
    target = sys.argv[1] if len(sys.argv) > 1 else DEFAULT_LUT_FILE
    PhaseLUT.from_cell_model().save(target, "generated by `python -m ris_predictive_control."
                                    "controller.lut` from the SMV1705 cell model "
                                    "(docs/physics.md sections 2-3)")
    print(f"wrote {target}")
