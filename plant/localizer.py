"""Localizer: sample-and-hold of the UE position every T_M with Gaussian noise (docs/physics.md
section 5).

Fix q is y[q] = p(t_q) + n[q], n ~ N(0, sigma_n^2 I), the first at t = 0. Optional timing jitter
(uniform, +/- ``jitter`` s, snapped to the step grid) and dropouts (each fix after the first lost
with probability ``dropout``) exercise the observer's irregular-fix path. Noise and timing come
from separate streams of one seed, so adding jitter does not change the noise of a fix.
"""

import numpy as np

from ..physics.checks import check_positive
from .blocks import Block


def _streams(seed):
    root = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
    noise, timing = root.spawn(2)
    return np.random.default_rng(noise), np.random.default_rng(timing)


def fix_steps(n_steps, T, T_M, jitter=0.0, dropout=0.0, rng=None):
    """Step indices at which fixes are taken, shape (Q,), strictly increasing, first 0.

    Parameters
    ----------
    n_steps : int
        Number of simulation steps.
    T, T_M : float
        Step and nominal localizer period, s.
    jitter : float
        Half-width of the uniform timing jitter, s (0: regular fixes).
    dropout : float
        Probability in [0, 1) that a fix after the first is lost.
    rng : numpy.random.Generator, optional
        Timing stream (needed when ``jitter`` or ``dropout`` is non-zero).
    """
    T, T_M = check_positive("T", T, "s"), check_positive("T_M", T_M, "s")
    if T_M < T:
        raise ValueError(f"T_M ({T_M} s) must not be shorter than the step T ({T} s)")
    if not (0 <= dropout < 1) or jitter < 0:
        raise ValueError("need 0 <= dropout < 1 and jitter >= 0")
    nominal = np.arange(0.0, n_steps * T, T_M)
    if jitter:
        nominal[1:] += rng.uniform(-jitter, jitter, len(nominal) - 1)
    steps = np.round(nominal / T).astype(int)
    keep = np.ones(len(steps), bool)
    if dropout:
        keep[1:] = rng.random(len(steps) - 1) >= dropout
    steps = steps[keep]
    steps = steps[(steps >= 0) & (steps < n_steps)]
    return np.unique(steps)


def sample_fixes(t, p, T_M, sigma_n=0.0, seed=0, jitter=0.0, dropout=0.0):
    """Vectorised localizer over a whole run.

    Parameters
    ----------
    t : array_like, shape (K,)
        Step times k T, s.
    p : array_like, shape (K, 3)
        True UE positions, m.
    T_M, sigma_n : float
        Nominal period (s) and noise standard deviation (m).
    seed : int or SeedSequence
        Seed of the noise and timing streams.
    jitter, dropout : float
        See :func:`fix_steps`.

    Returns
    -------
    fix_t : ndarray (Q,)
        Fix time stamps, s (the step times at which they were taken).
    fix_y : ndarray (Q, 3)
        Fixes, m.
    """
    t = np.asarray(t, dtype=float)
    p = np.asarray(p, dtype=float)
    T = t[1] - t[0] if len(t) > 1 else T_M
    steps, noise = _schedule(len(t), T, T_M, sigma_n, seed, jitter, dropout)
    return t[steps], p[steps] + sigma_n * noise


def _schedule(n_steps, T, T_M, sigma_n, seed, jitter, dropout):
    check_positive("sigma_n", sigma_n, "m", allow_zero=True)
    noise_rng, timing_rng = _streams(seed)
    steps = fix_steps(n_steps, T, T_M, jitter, dropout, timing_rng)
    return steps, noise_rng.standard_normal((len(steps), 3))


class Localizer(Block):
    """Sample-and-hold localizer block.

    Input ``p`` (m); outputs ``y`` (m), the held fix, and ``y_time`` (s), its time stamp.
    Parameters: ``T_M`` (s), ``sigma_n`` (m), ``seed``, ``jitter`` (s), ``dropout``; the schedule
    is drawn for ``n_steps`` steps of ``T`` s, exactly as :func:`sample_fixes` does.
    """

    def __init__(self, n_steps, T, T_M, sigma_n=0.0, seed=0, jitter=0.0, dropout=0.0,
                 name="localizer"):
        super().__init__(name)
        self.parameter("T_M", T_M, "s", "nominal localizer period")
        self.sigma_n = self.parameter("sigma_n", sigma_n, "m", "noise standard deviation")
        self.parameter("seed", seed, "", "noise and timing seed")
        self.parameter("jitter", jitter, "s", "timing jitter half-width")
        self.parameter("dropout", dropout, "", "probability of a lost fix")
        steps, self._noise = _schedule(n_steps, T, T_M, sigma_n, seed, jitter, dropout)
        self._fix_of_step = {int(s): i for i, s in enumerate(steps)}
        self.input("p", "m", (3,), "true UE position")
        self.output("y", "m", (3,), "held fix")
        self.output("y_time", "s", (), "time stamp of the held fix")

    def step(self, k, t):
        q = self._fix_of_step.get(k)
        if q is not None:
            self.set_output("y", self.u("p") + self.sigma_n * self._noise[q])
            self.set_output("y_time", t)
