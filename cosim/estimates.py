"""Numbers of the results report with their standard errors, read from sweep records.

A point's loss is the mean of its realizations' losses; its standard error is their sample
standard deviation over sqrt(R). A number that combines points (the mean over a range of the
grid) takes the mean of the points' means; its standard error is sqrt(sum se_i^2) / n when the
points have independent realizations (different seeds), and the upper bound mean(se_i) when
some share them (a study's ``common_seed``). A point of one realization has no standard error.
"""

import math
from typing import NamedTuple, Optional

import numpy as np


class Estimate(NamedTuple):
    """A loss (dB), its standard error (None: not estimable) and the realizations behind it."""

    value: float
    se: Optional[float]
    realizations: int


def standard_error(values):
    """Sample standard deviation over sqrt(n) of ``values`` (None for fewer than two)."""
    return float(np.std(values, ddof=1) / math.sqrt(len(values))) if len(values) > 1 else None


def sample_estimate(values):
    """The :class:`Estimate` of the mean of ``values`` (realizations' losses, dB)."""
    return Estimate(float(np.mean(values)), standard_error(values), len(values))


def point_estimate(record, mode, window):
    """The :class:`Estimate` of one record's ``mode`` loss in ``window`` (None if absent)."""
    value = record["losses_db"].get(mode, {}).get(window)
    if value is None:
        return None
    per = [v for v in record.get("per_realization", {}).get(mode, {}).get(window, [])
           if v is not None]
    return Estimate(float(value), standard_error(per), record["realizations"])


def paired_difference(record, mode, other, window):
    """The :class:`Estimate` of ``mode`` - ``other`` at one point: both see the same
    realizations, so the error is that of the paired per-realization differences."""
    per = record.get("per_realization", {})
    a, b = per.get(mode, {}).get(window), per.get(other, {}).get(window)
    if a is None or b is None:
        return None
    return sample_estimate([u - v for u, v in zip(a, b) if u is not None and v is not None])


def peak_estimate(record, mode, kind="fix_period"):
    """The :class:`Estimate` of a record's peak loss over time (see
    :func:`~ris_predictive_control.cosim.losses.peak_losses`), with the time it occurs as a
    second value: (Estimate, t) or None if the record has no peaks."""
    peak = record.get("peaks", {}).get(mode, {}).get(kind)
    if not peak or peak["db"] is None:
        return None
    return Estimate(peak["db"], peak["se"], record["realizations"]), peak["t"]


def mean_estimate(estimates, independent=True):
    """The mean of several points' estimates and its standard error (module docstring)."""
    estimates = [e for e in estimates if e is not None]
    if not estimates:
        return None
    n = len(estimates)
    value = float(np.mean([e.value for e in estimates]))
    ses = [e.se for e in estimates]
    if any(se is None for se in ses):
        se = None
    elif independent:
        se = math.sqrt(sum(s * s for s in ses)) / n
    else:
        se = float(np.mean(ses))
    return Estimate(value, se, sum(e.realizations for e in estimates))


def extreme_estimate(estimates, how):
    """The estimate of the point with the largest (``max``) or smallest (``min``) value."""
    estimates = [e for e in estimates if e is not None]
    if not estimates:
        return None
    return (max if how == "max" else min)(estimates, key=lambda e: e.value)


def independent_seeds(records):
    """True when no two records share a seed (their realizations are independent)."""
    seeds = [r["seed"] for r in records]
    return len(set(seeds)) == len(seeds)


def difference(a, b):
    """(a - b, its standard error, z = difference / se) of two independent estimates; se and z
    are None where either has no standard error (z is None too when se is 0)."""
    d = a.value - b.value
    if a.se is None or b.se is None:
        return d, None, None
    se = math.hypot(a.se, b.se)
    return d, se, (d / se if se > 0 else None)


def crossover(xs, a, b):
    """Where curve ``a`` - ``b`` (values at the increasing ``xs``) first changes sign from
    negative to non-negative, by linear interpolation in ``xs``: the x, or None if it never
    does. Used for "where naive becomes better than OPS"."""
    d = np.asarray(a, float) - np.asarray(b, float)
    for i in range(1, len(d)):
        if d[i - 1] < 0 <= d[i]:
            x0, x1 = xs[i - 1], xs[i]
            return float(x0 + (x1 - x0) * (-d[i - 1]) / (d[i] - d[i - 1]))
    return None


def format_estimate(e, fmt):
    """``4.316 +- 0.021`` (the value through ``fmt``, the error to two significant digits);
    the value alone where there is no standard error; ``-`` for None."""
    if e is None:
        return "-"
    if e.se is None:
        return fmt(e.value)
    return f"{fmt(e.value)} ± {e.se:.2g}"


def markdown_table(header, rows):
    """A Markdown table of ``header`` and ``rows`` (cells made strings)."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)
