"""Which inputs become fixes: a changed (y, y_time) is screened before the observer takes it.

The Python twin of ``fmu_src/RISController/fixes.c``, rule for rule and in the same order (the
table in docs/reliability.md); the first rule that applies decides:

1. a component of y or y_time not finite: NOT_FINITE;
2. a coordinate of y beyond +/- MAX_COORDINATE: OUT_OF_RANGE;
3. y_time later than the current time by more than FUTURE_TOLERANCE T_M + 4 ulp: IN_FUTURE;
4. no accepted fix yet: ACCEPTED;
5. y_time equal to the newest fix's: NEWEST if y is equal too, else SAME_TIME;
6. y_time before the newest fix's: NOT_AFTER;
7. less than MIN_FIX_INTERVAL T_M after it: TOO_CLOSE;
8. while the newest fix is at most ``horizon`` old, y farther than ``outlier_gate`` from the
   prediction for y_time: OUTLIER;
9. the estimates after the update would not be finite: DEGENERATE;
10. otherwise ACCEPTED.

Inputs equal bit for bit to those screened last are UNCHANGED and not screened again. A
rejected fix leaves the estimator as it was, like a dropout.
"""

import copy
import enum
import math
import sys
from dataclasses import dataclass

import numpy as np

from ..physics import constants as k

_EPSILON = sys.float_info.epsilon


class FixVerdict(enum.Enum):
    """Outcome of screening the inputs; the value is the text the FMU logs."""

    UNCHANGED = "unchanged"
    ACCEPTED = "accepted"
    NEWEST = "the newest fix"
    NOT_FINITE = "y or y_time is not finite"
    OUT_OF_RANGE = "a coordinate of y exceeds the range"
    SAME_TIME = "y changed but y_time did not (a new fix needs a new time stamp)"
    NOT_AFTER = "y_time is not after the newest fix's"
    TOO_CLOSE = "y_time is less than 1e-6 T_M after the newest fix's"
    IN_FUTURE = "y_time is after the FMU's current time"
    OUTLIER = "y is farther than outlier_gate from the prediction"
    DEGENERATE = "the estimates from it would not be finite (interval too short)"

    @property
    def rejected(self):
        """True for the verdicts that refuse the inputs."""
        return self not in (FixVerdict.UNCHANGED, FixVerdict.ACCEPTED, FixVerdict.NEWEST)


@dataclass
class FixRules:
    """What the screening depends on: the nominal period T_M (s), the horizon (s) within which
    the outlier gate applies, and the gate itself (m, 0: off)."""

    T_M: float
    horizon: float
    outlier_gate: float


@dataclass
class FixScreen:
    """The screening's memory: the inputs screened last (bit patterns) and whether they are the
    newest accepted fix."""

    seen: bytes = None
    input_is_fix: bool = False
    residual: float = 0.0


def _screen(estimator, rules, y, y_time, time):
    """The verdict of rules 1-8 for inputs that changed; sets nothing."""
    if not (all(math.isfinite(c) for c in y) and math.isfinite(y_time)):
        return FixVerdict.NOT_FINITE, 0.0
    if not all(abs(c) <= k.MAX_COORDINATE for c in y):
        return FixVerdict.OUT_OF_RANGE, 0.0
    if y_time > time + k.FUTURE_TOLERANCE * rules.T_M + 4.0 * _EPSILON * abs(time):
        return FixVerdict.IN_FUTURE, 0.0
    if estimator.q < 0:
        return FixVerdict.ACCEPTED, 0.0
    newest_y, newest_t = estimator.newest
    age = y_time - newest_t
    if age == 0.0:
        same = all(a == b for a, b in zip(y, newest_y))
        return (FixVerdict.NEWEST if same else FixVerdict.SAME_TIME), 0.0
    if not age > 0.0:
        return FixVerdict.NOT_AFTER, 0.0
    if age < k.MIN_FIX_INTERVAL * rules.T_M:
        return FixVerdict.TOO_CLOSE, 0.0
    if rules.outlier_gate > 0.0 and age <= rules.horizon:
        d = [a - b for a, b in zip(y, estimator.position_after(age))]
        residual = math.sqrt((d[0] * d[0] + d[1] * d[1]) + d[2] * d[2])
        if not residual <= rules.outlier_gate:
            return FixVerdict.OUTLIER, residual
    return FixVerdict.ACCEPTED, 0.0


def take_fix(screen, estimator, rules, y, y_time, time):
    """Screen the inputs (y, y_time) at the current time ``time`` and, if accepted, update.

    Parameters
    ----------
    screen : FixScreen
        Updated in place.
    estimator : ObserverPredictor or KalmanPredictor
        The estimator the fix goes to; it needs ``q``, ``newest``, ``position_after`` and
        ``estimates_finite``.
    rules : FixRules
    y : sequence of 3 floats
        Fix, m.
    y_time : float
        Its time stamp, s.
    time : float
        The controller's current time, s.

    Returns
    -------
    verdict : FixVerdict
    estimator : the estimator after the fix (a new object when accepted, else the one given)
    """
    y = [float(c) for c in y]
    y_time = float(y_time)
    seen = np.array(y + [y_time]).tobytes()      # compared bit for bit, as the FMU does
    if screen.seen == seen:
        return FixVerdict.UNCHANGED, estimator
    screen.seen = seen
    verdict, screen.residual = _screen(estimator, rules, y, y_time, time)
    screen.input_is_fix = verdict is FixVerdict.NEWEST
    if verdict is not FixVerdict.ACCEPTED:
        return verdict, estimator
    trial = copy.deepcopy(estimator)
    trial.update(np.array(y), y_time)
    if not trial.estimates_finite():
        return FixVerdict.DEGENERATE, estimator
    screen.input_is_fix = True
    return FixVerdict.ACCEPTED, trial
