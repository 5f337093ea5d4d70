"""One closed-loop run of a scenario, through any engine: :func:`simulate`.

The engines differ only in how they compute the predictions and the received powers of a
realization (:mod:`~ris_predictive_control.cosim.engines`):

* ``reference`` - numpy, vectorised over each run;
* ``batch`` - the same, organised for throughput (a C kernel, threads over realizations);
* ``fmu`` - the controller FMU (one instance per mode) stepped by an fmpy master, the plant in
  C around it (or in the block loop);
* ``blocks`` - the block loop with the Python controller.

Everything else is done here once: the schemes, the realizations, the loss windows and the
losses, the :class:`Result`. This module is the one place that maps an engine name to an engine.
"""

import inspect
import os
import time
import warnings
from dataclasses import dataclass, field

import numpy as np

from ..controller.lut import PhaseLUT
from ..controller.ris_controller import CONTROLLER_MODES
from ..physics.checks import check_choice
from .engines.batch import BatchEngine
from .engines.blocks import BlocksEngine
from .engines.fmu import FMUEngine
from .engines.reference import CHUNK_CELLS, ReferenceEngine
from .engines.ssp import SSPEngine
from .losses import loss_windows, losses_db, sum_rates
from .realization import check_path
from .scenarios import with_overrides

SCHEMES = ("ideal", "naive", "ops", "opa")
# the ideal beam (true UE position) with the run's quantised phases, in a run with ``bits``
QUANTISED_IDEAL = "ideal-q"
ENGINES = {e.name: e for e in (FMUEngine, ReferenceEngine, BatchEngine, BlocksEngine,
                               SSPEngine)}
# engine options for a run that is one of many running in parallel (a sweep's points): one
# thread each, and FMI 3, which takes any RIS size
PARALLEL_OPTIONS = {"batch": {"workers": 1}, "fmu": {"fmi_version": 3, "workers": 1}}


def available_memory():
    """Bytes of memory available to a new allocation (Linux MemAvailable), or None if unknown."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, AttributeError):
        return None


def memory_needed(config, n_schemes):
    """A generous estimate of a run's peak memory, bytes: the powers kept of every realization
    (R x K x S doubles), one realization's paths, fixes and predictions (~16 + 8 S doubles per
    step) and the engines' chunked channel terms (six complex arrays of CHUNK_CELLS)."""
    steps = config.n_steps
    return 8 * steps * (config.realizations * n_schemes + 16 + 8 * n_schemes) \
        + 6 * 16 * CHUNK_CELLS


def check_memory(config, n_schemes):
    """ValueError, before anything runs, when a run cannot fit in the memory available."""
    need, have = memory_needed(config, n_schemes), available_memory()
    if have is not None and need > have:
        raise ValueError(f"the run needs about {need / 2**30:.3g} GiB of memory "
                         f"({config.realizations} realisation(s) x {config.n_steps} steps x "
                         f"{n_schemes} schemes), more than the {have / 2**30:.3g} GiB available: "
                         f"shorten the duration or run fewer realisations")


def check_finite(scenario, r, realization):
    """ValueError when a realization's path leaves the controller's range or its powers or
    predicted positions are not finite (a geometry with no signal, e.g. a UE on a cell or a BS
    pattern that is zero towards the RIS)."""
    check_path(scenario, realization.t, realization.p)
    for m, power in realization.power_dbm.items():
        bad = np.flatnonzero(~np.isfinite(power))
        if bad.size:
            raise ValueError(f"scenario {scenario.name}: the received power of {m} is "
                             f"{power[bad[0]]} dBm at t = {realization.t[bad[0]]:g} s (realisation "
                             f"{r}); check r_tx, q, p_tx and the trajectory")
    for m, r_hat in realization.r_hat.items():
        if not np.all(np.isfinite(r_hat)):
            raise ValueError(f"scenario {scenario.name}: {m} predicted a position that is not "
                             f"finite (realisation {r})")


def result_modes(modes, quantised):
    """The schemes a run's losses are given for: ``modes`` ('ideal' left out), then
    :data:`QUANTISED_IDEAL` in a ``quantised`` run (one with ``bits``)."""
    return [m for m in modes if m != "ideal"] + ([QUANTISED_IDEAL] if quantised else [])


def run_lut(config, lut, engine_class):
    """The table a run's schemes use: ``lut`` (default: the shipped one) or, for a run with
    ``config.bits``, the B-bit table (:meth:`PhaseLUT.quantised`; the shipped, continuous one
    for "continuous"). ValueError for both, or for quantised ideal reflection in an engine
    that does not model it (the FMU and block loops apply ideal reflection's phases exactly)."""
    if config.bits is None:
        return lut if lut is not None else PhaseLUT.default()
    if lut is not None:
        raise ValueError("give either a LUT or the run parameter bits, not both")
    if config.bits == "continuous":
        return PhaseLUT.default()
    if config.reflection == "ideal" and not getattr(engine_class, "quantises_ideal", False):
        raise ValueError(f"engine {engine_class.name!r} does not quantise ideal reflection's "
                         "phases (bits); use the reference or batch engine, or varactor "
                         "reflection")
    return PhaseLUT.quantised(config.bits)


def continuous_ideal(scenario, engine_class, options):
    """The ideal beam's power with continuous phase, (R, K) dBm: the reference a run with
    ``bits`` measures its losses against (the same engine and reflection, the shipped table)."""
    cfg = scenario.config
    runner = engine_class(with_overrides(scenario, bits=None), ["ideal"], PhaseLUT.default(),
                          **options)
    power = np.empty((cfg.realizations, cfg.n_steps))
    for r, realization in runner.realizations():
        power[r] = realization.power_dbm["ideal"]
    return power


class RunWarning(UserWarning):
    """A run that works but probably not as meant (``ris-cosim`` prints it as one line)."""


def warn_if_never_acting(config):
    """A :class:`RunWarning` when the control delay is not shorter than the run: every setting
    arrives after the end, so each scheme keeps its first setting throughout."""
    if config.t_d >= config.duration:
        warnings.warn(f"t_d = {config.t_d:g} s is not shorter than the run ({config.duration:g} "
                      f"s): no setting after the first takes effect", RunWarning,
                      stacklevel=3)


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
    power_dbm : dict scheme -> (R, K) dBm (in a run with ``bits``: 'ideal' with continuous
    phase, :data:`QUANTISED_IDEAL` with the run's); losses_db : dict scheme -> {window: dB};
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
    engine : {'reference', 'batch', 'fmu', 'blocks', 'ssp'}
        How the loop is computed (the module docstring); the results agree to 1e-9 dB.
    lut : PhaseLUT, optional
        Phase-to-voltage table (default: the shipped one, or the run's ``bits`` table: then
        the result also holds :data:`QUANTISED_IDEAL`, and 'ideal' is the ideal beam with
        continuous phase, the reference of every loss).
    progress : callable, optional
        Called as ``progress(done, total)`` as realizations complete.
    **options
        Engine options: ``workers`` (batch and fmu: threads, default 2); ``fmi_version`` (fmu:
        2 or 3, default 2), ``fmu`` (fmu: an FMU file instead of the installed one) and
        ``plant`` (fmu: 'kernel', the default, or 'blocks'); ``localizer`` (ssp: 'replay', the
        default, or 'live').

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
    cfg = scenario.config
    check_memory(cfg, len(modes))
    warn_if_never_acting(cfg)
    runner = engine_class(scenario, modes, run_lut(cfg, lut, engine_class), **options)
    power = {m: np.empty((cfg.realizations, cfg.n_steps)) for m in modes}
    first = None
    for done, (r, realization) in enumerate(runner.realizations(), 1):
        check_finite(scenario, r, realization)
        for m in modes:
            power[m][r] = realization.power_dbm[m]
        if r == 0:
            first = realization
        if progress:
            progress(done, cfg.realizations)
    if cfg.bits is not None:        # the losses are against continuous phase
        power[QUANTISED_IDEAL] = power["ideal"]
        power["ideal"] = continuous_ideal(scenario, engine_class, options)
        first.r_hat[QUANTISED_IDEAL] = first.r_hat["ideal"]
        modes = ["ideal"] + result_modes(modes, True)
    windows = loss_windows(scenario)
    if cfg.K > 1:
        runner.extra["rates"] = sum_rates(power, windows)
    return Result(scenario, modes, first.t, first.p, first.fix_t, first.fix_y, first.r_hat,
                  power, losses_db(power, windows), windows, engine,
                  time.perf_counter() - start, runner.extra)
