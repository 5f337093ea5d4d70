"""One closed-loop run of a scenario, through any engine: :func:`simulate`.

The engines differ only in how they compute the predictions and the received powers of a
realization (:mod:`~ris_predictive_control.cosim.engines`):

* ``reference`` - numpy, vectorised over each run;
* ``batch`` - the same, organised for throughput (a C kernel, threads over realizations);
* ``fmu`` - the controller FMU (one instance per mode) in the block loop, via fmpy;
* ``blocks`` - the same block loop with the Python controller.

Everything else is done here once: the schemes, the realizations, the loss windows and the
losses, the :class:`Result`. This module is the one place that maps an engine name to an engine.
"""

import inspect
import time
from dataclasses import dataclass, field

import numpy as np

from ..controller.lut import PhaseLUT
from ..controller.ris_controller import CONTROLLER_MODES
from ..physics.checks import check_choice
from .engines.batch import BatchEngine
from .engines.blocks import BlocksEngine
from .engines.fmu import FMUEngine
from .engines.reference import ReferenceEngine
from .losses import loss_windows, losses_db

SCHEMES = ("ideal", "naive", "ops", "opa")
ENGINES = {e.name: e for e in (FMUEngine, ReferenceEngine, BatchEngine, BlocksEngine)}
# engine options for a run that is one of many running in parallel (a sweep's points): one
# thread each, and FMI 3, which takes any RIS size
PARALLEL_OPTIONS = {"batch": {"workers": 1}, "fmu": {"fmi_version": 3}}


def check_schemes(modes):
    """Validate a list of schemes ('ideal' plus controller modes) -> ['ideal', ...] without
    repeats; 'ideal' is always computed, since losses are relative to it."""
    modes = list(dict.fromkeys(modes))
    for m in modes:
        check_choice("mode", m, ("ideal",) + CONTROLLER_MODES)
    return ["ideal"] + [m for m in modes if m != "ideal"]


@dataclass
class Result:
    """Outcome of a closed-loop run.

    Attributes
    ----------
    t : (K,) s; p : (K, 3) m, the true path (first realization);
    fix_t : (Q,) s and fix_y : (Q, 3) m, the fixes (first realization);
    r_hat : dict scheme -> (K, 3) m, the positions the settings were computed for (as computed,
    before the delay line; first realization);
    power_dbm : dict scheme -> (R, K) dBm; losses_db : dict scheme -> {window: dB};
    windows : dict name -> step slice; engine : str; wall_s : float, s;
    extra : dict, ``engines`` (mode -> where it ran: the engine, or 'python' for a mode the FMU
    lacks) and, for the FMU engine, ``fmi``.
    """

    scenario: object
    modes: list
    t: np.ndarray
    p: np.ndarray
    fix_t: np.ndarray
    fix_y: np.ndarray
    r_hat: dict
    power_dbm: dict
    losses_db: dict
    windows: dict
    engine: str = "reference"
    wall_s: float = 0.0
    extra: dict = field(default_factory=dict)


def simulate(scenario, modes=SCHEMES, engine="reference", lut=None, progress=None, **options):
    """Run the closed loop of ``scenario`` for the schemes ``modes``.

    Parameters
    ----------
    scenario : Scenario
        From :func:`~ris_predictive_control.cosim.scenarios.load_scenario`.
    modes : sequence of str
        'ideal' (always included: losses are relative to it), 'naive', 'ops', 'opa' and the
        reference predictors 'kf-cv', 'kf-ca', 'imm', 'adaptive'.
    engine : {'reference', 'batch', 'fmu', 'blocks'}
        How the loop is computed (the module docstring); the results agree to 1e-9 dB.
    lut : PhaseLUT, optional
        Phase-to-voltage table (default: the shipped one).
    progress : callable, optional
        Called as ``progress(done, total)`` as realizations complete.
    **options
        Engine options: ``workers`` (batch: threads, default 2); ``fmi_version`` (fmu: 2 or 3,
        default 2) and ``fmu`` (fmu: an FMU file instead of the installed one).

    Returns
    -------
    Result
    """
    start = time.perf_counter()
    modes = check_schemes(modes)
    engine_class = ENGINES[check_choice("engine", engine, tuple(ENGINES))]
    accepted = list(inspect.signature(engine_class).parameters)[3:]
    unknown = sorted(set(options) - set(accepted))
    if unknown:
        raise ValueError(f"engine {engine!r} does not take the option(s) {', '.join(unknown)}; "
                         f"it takes {', '.join(accepted) or 'none'}")
    runner = engine_class(scenario, modes, lut if lut is not None else PhaseLUT.default(),
                          **options)
    cfg = scenario.config
    power = {m: np.empty((cfg.realizations, cfg.n_steps)) for m in modes}
    first = None
    for done, (r, realization) in enumerate(runner.realizations(), 1):
        for m in modes:
            power[m][r] = realization.power_dbm[m]
        if r == 0:
            first = realization
        if progress:
            progress(done, cfg.realizations)
    windows = loss_windows(scenario)
    return Result(scenario, modes, first.t, first.p, first.fix_t, first.fix_y, first.r_hat,
                  power, losses_db(power, windows), windows, engine,
                  time.perf_counter() - start, runner.extra)
