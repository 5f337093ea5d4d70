"""Phase-to-voltage look-up table (docs/physics.md section 3).

The table has L uniform bins over [-pi, pi); bin i holds the voltage whose reflection phase is
nearest, in the wrapped sense, to the bin centre -pi + (i + 1/2) 2 pi / L. Phases the cell cannot
reach therefore map to the nearer end of its span. A look-up is O(1):
``i = floor((phi + pi) * (L / 2 pi))``, clamped to [0, L - 1] - the same expression as the C FMU.

File format (shared with the FMU's ``resources/lut.csv``)::

    # comment lines
    phase_rad,voltage_V
    <bin centre>,<voltage>     (L lines, in bin order)
"""

from pathlib import Path

import numpy as np

from ..physics import constants as k
from ..physics.cell import CellParameters, reflection_coefficient
from ..physics.datafiles import read_csv

DEFAULT_LUT_FILE = Path(__file__).parent / "data" / "lut_default.csv"
LUT_COLUMNS = ("phase_rad", "voltage_V")
CURVE_COLUMNS = ("voltage_V", "gamma_re", "gamma_im")
_CHUNK = 256         # bins per vectorised nearest-phase search


def bin_centres(bins):
    """Centres of ``bins`` uniform phase bins over [-pi, pi), rad, shape (bins,)."""
    return -k.PI + (np.arange(bins) + 0.5) * (k.TWO_PI / bins)


def _nearest_wrapped(targets, phases):
    """Index into ``phases`` of the nearest phase (wrapped distance) for each target."""
    out = np.empty(len(targets), dtype=np.intp)
    for start in range(0, len(targets), _CHUNK):
        t = targets[start:start + _CHUNK, None]
        dist = np.abs(np.angle(np.exp(1j * (t - phases[None, :]))))
        out[start:start + _CHUNK] = np.argmin(dist, axis=1)
    return out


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
    def default(cls):
        """The shipped table (``controller/data/lut_default.csv``, from the cell model)."""
        return cls.load(DEFAULT_LUT_FILE)

    @classmethod
    def load(cls, path):
        """Read a LUT file (format in the module docstring); ValueError if malformed."""
        rows, _ = read_csv(path, LUT_COLUMNS, "LUT file")
        expected = bin_centres(len(rows))
        off = np.abs(rows[:, 0] - expected)
        if off.max() > k.LUT_GRID_TOLERANCE:
            line = int(np.argmax(off))
            raise ValueError(f"{path}: bin {line} centre {rows[line, 0]!r} is not on the uniform "
                             f"grid (expected {expected[line]!r})")
        return cls(rows[:, 1])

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
