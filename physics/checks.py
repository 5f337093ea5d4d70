"""Checks of the values users give: one validator per kind of value, with the unit in the message.

Every module of the controller, the plant and the co-simulation validates through these, so a
bad value gets the same clear ValueError wherever it enters.
"""

import math
import numbers

import numpy as np


def check_choice(name, value, choices):
    """Return ``value`` if it is one of ``choices``, else raise a ValueError naming them.

    >>> check_choice("power model", "paper", ("coherent", "paper"))
    'paper'
    """
    if not isinstance(value, str) or value not in choices:
        raise ValueError(f"unknown {name} {value!r}; expected one of {', '.join(choices)}")
    return value


def _is_number(value):
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def check_positive(name, value, unit="", allow_zero=False, allow_infinite=False, maximum=None):
    """Return ``value`` as a float if it is a number > 0 (>= 0 with ``allow_zero``), finite
    unless ``allow_infinite``, and <= ``maximum`` if given; else raise a ValueError that names
    ``name`` and ``unit``."""
    ok = _is_number(value) and (value >= 0 if allow_zero else value > 0) \
        and (math.isfinite(value) or (allow_infinite and value == math.inf))
    unit_text = f" {unit}" if unit else ""
    if not ok:
        bound = ">= 0" if allow_zero else "> 0"
        kind = "number" if allow_infinite else "finite number"
        raise ValueError(f"{name} must be a {kind} {bound}{unit_text}, got {value!r}")
    if maximum is not None and value > maximum:
        raise ValueError(f"{name} must be <= {maximum:g}{unit_text}, got {value!r}")
    return float(value)


def check_count(name, value, maximum=None):
    """Return ``value`` as an int if it is an integer >= 1 (and <= ``maximum``), else raise a
    ValueError; integral floats such as 30.0 are accepted."""
    ok = _is_number(value) and math.isfinite(value) and int(value) == value and value >= 1
    if not ok or (maximum is not None and value > maximum):
        limit = "" if maximum is None else f" and <= {maximum}"
        raise ValueError(f"{name} must be an integer >= 1{limit}, got {value!r}")
    return int(value)


def check_vector(name, value, unit="", limit=None):
    """Return ``value`` as a float array of shape (3,) if it holds 3 finite numbers (each of
    magnitude <= ``limit``), else raise a ValueError."""
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        v = None
    if v is None or v.shape != (3,) or not np.all(np.isfinite(v)) \
            or (limit is not None and not np.all(np.abs(v) <= limit)):
        within = "" if limit is None else f" within +/- {limit:g}{' ' + unit if unit else ''}"
        raise ValueError(f"{name} must be 3 finite numbers{within}, got {value!r}")
    return v
