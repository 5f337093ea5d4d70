"""The Localizer FMU's counter-based random numbers and fixes, in Python (the twin of
``fmu_src/Localizer/noise.c`` and of its live mode; docs/plant-fmus.md, "The noise generator").

Every number is a pure function of (seed, stream, counter), so fix q's noise and dropout depend
on (seed, q) only, never on how often the FMU is evaluated:

- ``mix(z)``: SplitMix64's finalizer, ``z ^= z >> 30; z *= MIX_1; z ^= z >> 27; z *= MIX_2;
  z ^= z >> 31`` (mod 2^64);
- ``word(seed, stream, i) = mix(mix(mix(seed) + stream) + GOLDEN (i + 1))``;
- ``uniform = ((word >> 12) + 0.5) 2^-52``, in (0, 1);
- fix q's normals: Box-Muller on the noise stream's uniforms 4q .. 4q+3,
  ``r1 = sqrt(-2 log u0)``, ``n = (r1 cos(2 pi u1), r1 sin(2 pi u1), sqrt(-2 log u2) cos(2 pi u3))``;
- fix q >= 1 is kept when the dropout stream's uniform q is >= ``dropout``.

The 64-bit part is exact integer arithmetic (Python integers here); the doubles use the same
operations in the same order as the C code, and ``math``'s log, sqrt, cos and sin are the C
library's, so on one platform the FMU and this module agree bit for bit.

>>> noise, kept = noise_and_mask(seed=7, count=3, dropout=0.5)
>>> noise.shape, bool(kept[0])
((3, 3), True)
"""

import math

import numpy as np

from ..physics.constants import MAX_COORDINATE, TWO_PI
from .tables import TIME_TOLERANCE

MASK_64 = 2**64 - 1
GOLDEN = 0x9E3779B97F4A7C15     # 2^64 / golden ratio: SplitMix64's increment (noise.h)
MIX_1 = 0xBF58476D1CE4E5B9      # SplitMix64's finalizer multipliers (noise.h)
MIX_2 = 0x94D049BB133111EB
NOISE_STREAM = 1                # the fixes' Gaussian noise (noise.h)
DROPOUT_STREAM = 2              # the fixes' dropouts (noise.h)
UNIFORMS_PER_FIX = 4            # two Box-Muller pairs, the last normal unused (noise.h)
LIVE, REPLAY = 1, 2             # the FMU's mode values
MAX_FIX_INDEX = 2**52           # the most fixes of one run (config.h)


def mix(z):
    """SplitMix64's finalizer of the 64-bit integer ``z``."""
    z = ((z ^ (z >> 30)) * MIX_1) & MASK_64
    z = ((z ^ (z >> 27)) * MIX_2) & MASK_64
    return z ^ (z >> 31)


def stream_key(seed, stream):
    """The key of ``stream`` of ``seed``: ``mix(mix(seed) + stream)``."""
    return mix((mix(seed & MASK_64) + stream) & MASK_64)


def word(seed, stream, counter, key=None):
    """The 64-bit word ``counter`` of ``stream`` of ``seed`` (``key``: its stream_key, if known)."""
    key = stream_key(seed, stream) if key is None else key
    return mix((key + GOLDEN * (counter + 1)) & MASK_64)


def uniform(seed, stream, counter, key=None):
    """That word as a double in (0, 1): ``((word >> 12) + 0.5) * 2**-52`` (exact)."""
    return (float(word(seed, stream, counter, key) >> 12) + 0.5) * 2.0**-52


def fix_noise(seed, q, key=None):
    """Fix q's three standard normals (Box-Muller), as noise.c's fixNoise: list of 3 floats."""
    key = stream_key(seed, NOISE_STREAM) if key is None else key
    u1, u2, u3, u4 = (uniform(seed, NOISE_STREAM, UNIFORMS_PER_FIX * q + i, key)
                      for i in range(UNIFORMS_PER_FIX))
    r1 = math.sqrt(-2.0 * math.log(u1))
    r2 = math.sqrt(-2.0 * math.log(u3))
    return [r1 * math.cos(TWO_PI * u2), r1 * math.sin(TWO_PI * u2), r2 * math.cos(TWO_PI * u4)]


def fix_kept(seed, q, dropout, key=None):
    """Whether fix q survives ``dropout`` (fix 0 always does), as noise.c's fixKept."""
    key = stream_key(seed, DROPOUT_STREAM) if key is None else key
    return q == 0 or uniform(seed, DROPOUT_STREAM, q, key) >= dropout


def noise_and_mask(seed, count, dropout=0.0):
    """The noise (count, 3) and the kept-fix mask (count,) bool of fixes 0 .. count-1."""
    noise_key = stream_key(seed, NOISE_STREAM)
    dropout_key = stream_key(seed, DROPOUT_STREAM)
    noise = np.array([fix_noise(seed, q, noise_key) for q in range(count)], float).reshape(-1, 3)
    kept = np.array([fix_kept(seed, q, dropout, dropout_key) for q in range(count)], bool)
    return noise, kept


def fix_step(q, T_M, T):
    """Fix q's step on the grid of T: round-half-even(q T_M / T), as fix_steps (an int)."""
    return round(q * T_M / T)


def localizer_fixes(t, p, T_M, sigma_n=0.0, seed=0, dropout=0.0, T=None):
    """The fixes the Localizer FMU (live mode, lag 0) takes in a run that evaluates it at the
    step times ``t`` (K,) s with the input ``p`` (K, 3) m: (fix_t (Q,) s, fix_y (Q, 3) m).

    Fix q is due at ``t[0] + fix_step(q) T`` (``T``: the FMU's parameter, default
    ``t[1] - t[0]``) and taken at the first step k with ``due <= t[k] + TIME_TOLERANCE``; of the
    fixes due at one step the newest kept one is taken, ``y = p[k] + sigma_n n_q``, stamped with
    its due time. A fix whose p[k] is not finite or beyond MAX_COORDINATE is not taken.
    """
    t = np.asarray(t, dtype=float).reshape(-1)
    p = np.asarray(p, dtype=float).reshape(-1, 3)
    t0 = float(t[0])
    T = float(t[1] - t[0]) if T is None else float(T)
    if not (0 < T <= T_M) or not 0 <= dropout < 1 or not sigma_n >= 0:
        raise ValueError("need 0 < T <= T_M, 0 <= dropout < 1 and sigma_n >= 0")
    last = float(t[-1]) + TIME_TOLERANCE
    steps, q = [], 0
    while t0 + fix_step(q, T_M, T) * T <= last and q < MAX_FIX_INDEX:
        steps.append(fix_step(q, T_M, T))
        q += 1
    steps = np.array(steps, dtype=float)
    due = t0 + steps * T
    is_fix = np.ones(len(steps), bool)
    is_fix[1:] = steps[1:] != steps[:-1]
    noise, kept = noise_and_mask(seed, len(steps), dropout)
    at_step = np.searchsorted(t + TIME_TOLERANCE, due, side="left")
    candidates = np.flatnonzero(is_fix & kept)
    # the newest candidate per step (candidates ascend, so the last one of each run of steps)
    newest = candidates[np.append(at_step[candidates][1:] != at_step[candidates][:-1], True)]
    k = at_step[newest]
    with np.errstate(invalid="ignore"):
        good = np.all(np.abs(p[k]) <= MAX_COORDINATE, axis=1)
    newest, k = newest[good], k[good]
    return due[newest], p[k] + sigma_n * noise[newest]
