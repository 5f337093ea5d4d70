"""The ``fmu`` engine's loop with the plant in C: the controller FMU instances stepped in
lockstep by the master, the plant's signals from the batch kernel.

Nothing in the plant depends on the controller's outputs except the received power, and that
depends on nothing else downstream: the UE paths and the localizers' held fixes are the
realization's (:func:`~ris_predictive_control.cosim.realization.draw_ues`, the same numbers the
plant blocks give), the delay line is the index of the setting in effect, and the backscatter
block is a function of the true position and the setting in effect. So the master steps every
instance at every communication point with the fix its localizer holds, keeps each step's r_hat
and V, and the plant evaluates the power of a block of steps at a time in C (the batch kernel:
the channel terms of the true path, Gamma of the voltages the FMU set, by exact value, the cell
sums). Under ideal reflection the power comes from r_hat, as the backscatter block computes it.
The block loop (:mod:`.blocks`) is the same computation step by step in numpy; tests check that
the two give the same powers.
"""

from ctypes import c_void_p

import numpy as np

from ...controller.predictor import latest_fix
from ...plant.delay import delay_steps, delayed_index
from ..realization import Realization
from .batch import TrajectoryTerms
from .reference import predicted_positions

CHUNK_STEPS = 1024      # steps per block of the plant's evaluation (V kept for these only)


def fix_inputs(drawn):
    """Every step's controller inputs as the localizers hold them: (rows (S, 4K), y of the K
    UEs flattened then their y_time, and changed (S,), True where a row differs from the
    previous step's)."""
    ys, stamps = [], []
    for fix_t, fix_y in drawn.fixes:
        held = latest_fix(fix_t, drawn.t)       # >= 0: every localizer's first fix is at t = 0
        ys.append(fix_y[held])
        stamps.append(fix_t[held])
    rows = np.concatenate(ys + [np.stack(stamps, axis=1)], axis=1)
    changed = np.ones(len(rows), dtype=bool)
    changed[1:] = np.any(rows[1:] != rows[:-1], axis=1)
    return rows, changed


class _Outputs:
    """One instance's r_hat and V of the last d steps and of a block of steps: rows
    [0, d) the steps before the block (the delay line's contents), then the block's."""

    def __init__(self, d, size):
        self.d = d
        self.rows = np.empty((d + CHUNK_STEPS, 3 + size))
        base, stride = self.rows.ctypes.data, self.rows.strides[0]
        self.pointers = [c_void_p(base + i * stride) for i in range(len(self.rows))]

    def carry(self, n):
        """After a block of n steps: its last d rows become the rows before the next block."""
        if self.d:
            self.rows[:self.d] = self.rows[n:n + self.d]


def kernel_realization(scenario, modes, plant, drawn, fmus):
    """One realization with the FMU instances ``fmus`` (mode -> ControllerFMU) in the loop and
    the plant in C (``plant``: the batch engine's plant of the run); the other modes of
    ``modes`` but 'ideal' run the Python reference's predictors. Returns a Realization.

    The plant works on blocks of CHUNK_STEPS steps, so its memory does not grow with the run:
    the channel terms and the FMUs' V of one block (and of the d steps before it)."""
    cfg = scenario.config
    t, p, (fix_t, fix_y) = drawn.t, drawn.p, drawn.fixes[0]
    S, d = len(t), delay_steps(cfg.t_d, cfg.T)
    r_hat = {m: np.empty((S, 3)) for m in fmus}
    for m in modes:
        if m != "ideal" and m not in fmus:
            r_hat[m] = drawn.served_positions(
                lambda y, y_time, m=m: predicted_positions(m, y, y_time, t, cfg))
    by_voltage = list(fmus) if plant.v_keys is not None else []
    by_position = [m for m in modes if m != "ideal" and m not in by_voltage]
    sums = {m: np.empty(S, dtype=complex) for m in modes}
    applied = delayed_index(S, d)
    fixes, changed = fix_inputs(drawn)
    out = {m: _Outputs(d, cfg.M * cfg.N) for m in fmus}
    times, T = t.tolist(), cfg.T
    for k0 in range(0, S, CHUNK_STEPS):
        k1 = min(S, k0 + CHUNK_STEPS)
        _drive(fmus, out, fixes, changed, times, T, k0, k1, d)
        for m, o in out.items():
            r_hat[m][k0:k1] = o.rows[d:d + k1 - k0, :3]
        terms = TrajectoryTerms(plant, p[k0:k1])
        sums["ideal"][k0:k1] = terms.ideal
        a_re, a_im = terms.terms[2:]
        # the row in effect at step k is that of step max(k - d, 0); row i holds step k0 - d + i
        rows_in_effect = applied[k0:k1] - (k0 - d)
        for m in by_voltage:
            sums[m][k0:k1] = plant.voltage_sums(a_re, a_im, out[m].rows[:, 3:], rows_in_effect)
        if by_position:
            r = np.stack([r_hat[m][applied[k0:k1]] for m in by_position])
            for m, s in zip(by_position, plant.sums(terms, r)):
                sums[m][k0:k1] = s
        for o in out.values():
            o.carry(k1 - k0)
    r_hat["ideal"] = p
    return Realization(t, p, fix_t, fix_y, r_hat, {m: plant.sums_dbm(s) for m, s in sums.items()})


def _drive(fmus, out, fixes, changed, times, T, k0, k1, d):
    """Step every instance through steps k0..k1 - 1, in lockstep, each to exactly t_{k+1}."""
    pairs = [(fmus[m].step_into, out[m].pointers) for m in fmus]
    for k in range(k0, k1):
        fix, t, row = (fixes[k] if changed[k] else None), times[k], d + k - k0
        h = (k + 1) * T - t
        for step, pointers in pairs:
            step(fix, t, h, pointers[row])
