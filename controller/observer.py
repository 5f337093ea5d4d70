"""Kinematic observers: velocity and acceleration from low-rate fixes (Algorithm 1; docs/physics.md
section 5).

* q = 0: v = a = 0.
* q = 1 (and every fix for OPS): v = (y[q] - y[q-1]) / T_M, a = 0.          eq. (OPS_v_2pt_m)
* q >= 2, OPA: v = (3 y[q] - 4 y[q-1] + y[q-2]) / (2 T_M),                  eq. (opa_v_3pt_m)
  a = (y[q] - 2 y[q-1] + y[q-2]) / T_M^2.                                  eq. (opa_accel_m)

Irregular fixes (jitter, dropouts) use the actual intervals: the two-point slope, and the first
and second derivative at t_q of the quadratic through the last three fixes. An interval within
``REGULAR_TOLERANCE * T_M`` of T_M counts as regular and takes the paper's formulas, so regular
runs stay bit-identical to the paper. ``naive`` estimates nothing (v = a = 0).

The step-by-step :class:`Observer` and the vectorised :func:`observe_run` evaluate the same
expressions, so they agree bit for bit; the C FMU (``fmu_src/.../observer.c``) does too.
"""

import numpy as np

from ..physics.checks import check_choice, check_positive
from ..physics.constants import REGULAR_TOLERANCE

MODES = ("naive", "ops", "opa")
MODE_NUMBERS = {"naive": 1, "ops": 2, "opa": 3,   # the FMU's `Mode` enumeration (observer.h)
                "kf-cv": 4, "kf-ca": 5, "imm": 6, "adaptive": 7}


def _regular(h, T_M):
    return np.abs(h - T_M) <= REGULAR_TOLERANCE * T_M


def _two_point(y, y1, h1, T_M, regular):
    """Velocity from the last two fixes, m/s."""
    return np.where(regular, (y - y1) / T_M, (y - y1) / h1)


def _three_point(y, y1, y2, h1, h2, T_M, regular):
    """(v, a) at the newest of three fixes: the quadratic through them, m/s and m/s^2."""
    v_reg = (3.0 * y - 4.0 * y1 + y2) / (2.0 * T_M)
    a_reg = (y - 2.0 * y1 + y2) / (T_M * T_M)
    d1 = (y - y1) / h1
    d2 = (y1 - y2) / h2
    dd = (d1 - d2) / (h1 + h2)
    return np.where(regular, v_reg, d1 + dd * h1), np.where(regular, a_reg, 2.0 * dd)


class Observer:
    """Step-by-step observer: call :meth:`update` once per new fix.

    Parameters
    ----------
    mode : {'naive', 'ops', 'opa'}
    T_M : float
        Nominal localizer period, s.

    Attributes
    ----------
    q : int
        Index of the newest fix (-1 before the first).
    y, t : ndarray (3,), float
        Newest fix, m, and its time stamp, s.
    v, a : ndarray, shape (3,)
        Velocity (m/s) and acceleration (m/s^2) estimates at the newest fix.
    """

    def __init__(self, mode, T_M):
        self.mode = check_choice("mode", mode, MODES)
        self.T_M = check_positive("T_M", T_M, "s")
        self.q = -1
        self._y = []     # newest first, at most three fixes
        self._t = []
        self.v = np.zeros(3)
        self.a = np.zeros(3)

    @property
    def y(self):
        """Newest fix, m, shape (3,)."""
        return self._y[0]

    @property
    def t(self):
        """Time stamp of the newest fix, s."""
        return self._t[0]

    @property
    def history_times(self):
        """Time stamps of the fixes the estimates use (at most three), newest first, s."""
        return tuple(self._t)

    def update(self, y, t):
        """Take a new fix ``y`` (3,) m with time stamp ``t`` s; returns (v, a)."""
        y = np.asarray(y, dtype=float).reshape(3)
        self._y = [y] + self._y[:2]
        self._t = [float(t)] + self._t[:2]
        self.q += 1
        zero = np.zeros(3)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            if self.mode == "naive" or self.q == 0:
                self.v, self.a = zero, zero
            elif self.q == 1 or self.mode == "ops":
                h1 = self._t[0] - self._t[1]
                self.v, self.a = _two_point(y, self._y[1], h1, self.T_M, _regular(h1, self.T_M)), zero
            else:
                h1, h2 = self._t[0] - self._t[1], self._t[1] - self._t[2]
                regular = _regular(h1, self.T_M) & _regular(h2, self.T_M)
                self.v, self.a = _three_point(y, self._y[1], self._y[2], h1, h2, self.T_M, regular)
        return self.v, self.a


def observe_run(mode, fix_y, fix_t, T_M):
    """Vectorised observer over all fixes of a run.

    Parameters
    ----------
    mode : {'naive', 'ops', 'opa'}
    fix_y : array_like, shape (Q, 3)
        Fixes in time order, m.
    fix_t : array_like, shape (Q,)
        Their time stamps, s (strictly increasing).
    T_M : float
        Nominal localizer period, s.

    Returns
    -------
    v, a : ndarray, shape (Q, 3)
        Estimates after each fix, m/s and m/s^2 (bit-identical to :class:`Observer`).
    """
    check_choice("mode", mode, MODES)
    T_M = check_positive("T_M", T_M, "s")
    y = np.asarray(fix_y, dtype=float).reshape(-1, 3)
    t = np.asarray(fix_t, dtype=float).reshape(-1)
    if len(t) != len(y):
        raise ValueError(f"fix_y has {len(y)} fixes but fix_t has {len(t)} time stamps")
    if len(t) > 1 and not np.all(np.diff(t) > 0):
        raise ValueError("fix time stamps must be strictly increasing")
    v = np.zeros_like(y)
    a = np.zeros_like(y)
    if mode == "naive" or len(y) < 2:
        return v, a
    h = np.diff(t)[:, None]                       # h[i] = t[i+1] - t[i]
    reg = _regular(h, T_M)
    v[1:] = _two_point(y[1:], y[:-1], h, T_M, reg)
    if mode == "opa" and len(y) > 2:
        v[2:], a[2:] = _three_point(y[2:], y[1:-1], y[:-2], h[1:], h[:-1], T_M, reg[1:] & reg[:-1])
    return v, a
