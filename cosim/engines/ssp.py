"""The ``ssp`` engine: the loop as the SSP system of :mod:`~ris_predictive_control.cosim.ssp`,
run by libcosim (the Open Simulation Platform's co-simulation library, an existing engine, FMI 2).

Per realization and controller mode, the system (UETrajectory -> Localizer -> RISController ->
RISChannel; with K > 1 UEs (TDMA, K <= 4) a UETrajectory and a Localizer per UE and a Scheduler
that passes the receiving UE's position on to the channel) is written unpacked into a scratch
folder and run with libcosim's fixed-step algorithm at the control period T; the channel's
``P_r`` and ``P_ideal`` and the controller's ``r_hat`` are read after every step and mapped
back to the reference's steps (docs/ssp.md, "Timing"). The localizer replays the run's own
fixes (``replay``, the default: the same numbers as every other engine) or draws its own seeded
noise (``live``: the Localizer FMU's generator, statistically equal). libcosimpy is imported
only when this engine runs.
"""

import shutil
import tempfile

import numpy as np

from ...plant.noise import localizer_fixes
from ..realization import Realization, draw_ues, localizer_seed_of, realization_seeds
from ..ssp import (CONTROLLER_LAG_STEPS, check_exportable, custom_lut, output_lag_steps, step_ns,
                   write_system)


def _libcosim():
    try:
        from libcosimpy.CosimEnums import CosimVariableType
        from libcosimpy.CosimExecution import CosimExecution
        from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
        from libcosimpy.CosimObserver import CosimObserver
    except ImportError:
        raise ValueError("the ssp engine needs libcosimpy (pip install libcosimpy; wheels for "
                         "CPython 3.11+ on x86-64 Linux)") from None
    log_output_level(CosimLogLevel.ERROR)
    return CosimExecution, CosimObserver, CosimVariableType.REAL


def localizer_seed(seeds, ue=1):
    """The Localizer FMU's seed (an FMI 2 Integer, 0 .. 2^31 - 1) of UE ``ue`` (1..K) from a
    realization's seeds (UE 1: the realization's own localizer seed, as for one UE)."""
    return int(localizer_seed_of(seeds[1], ue).generate_state(1)[0] & 0x7FFFFFFF)


def localizer_seeds(seeds, K):
    """The K Localizer FMUs' seeds (:func:`localizer_seed`): an int for K = 1, else a list."""
    out = [localizer_seed(seeds, ue) for ue in range(1, K + 1)]
    return out[0] if K == 1 else out


def live_draw(scenario, seeds):
    """:func:`~..realization.draw_ues` with every UE's fixes those of its live Localizer FMU
    (its Python twin, plant/noise.py)."""
    cfg = scenario.config
    drawn = draw_ues(scenario, seeds)
    drawn.fixes = [localizer_fixes(drawn.t, path, cfg.T_M, cfg.sigma_n,
                                   localizer_seed(seeds, ue), cfg.dropout)
                   for ue, path in enumerate(drawn.paths, start=1)]
    return drawn


def run_system(folder, n_steps, T, K=1):
    """Run the unpacked SSP in ``folder`` of ``K`` UEs for the reference's ``n_steps`` steps of
    ``T`` s.

    Returns (P_r (K,), P_ideal (K,), r_hat (K, 3)) on the reference's step grid.
    """
    CosimExecution, CosimObserver, REAL = _libcosim()
    execution = CosimExecution.from_ssp_file(ssp_path=str(folder), step_size=step_ns(T))
    total = n_steps + CONTROLLER_LAG_STEPS
    observer = CosimObserver.create_time_series(buffer_size=total + 1)
    execution.add_observer(observer=observer)
    index = {info.name.decode(): info.index for info in execution.slave_infos()}
    watched = {("channel", "P_r"), ("channel", "P_ideal"), ("controller", "r_hat[1]"),
               ("controller", "r_hat[2]"), ("controller", "r_hat[3]")}
    refs = {}
    for component in ("channel", "controller"):
        for v in execution.slave_variables(index[component]):
            if (component, v.name.decode()) in watched:
                refs[component, v.name.decode()] = (index[component], v.reference)
                observer.start_time_series(index[component], v.reference, REAL)
    if not execution.step(total):
        raise ValueError(f"libcosim stopped the SSP run: {execution.status()}")

    def series(component, name, lag):
        """The samples at t_lag .. t_(lag + K - 1): the reference's steps 0 .. K - 1."""
        # (time points, step numbers, values); libcosimpy trims the lists by counting step
        # numbers 0, so the samples asked for always start at step >= 1
        _, steps, values = observer.time_series_real_samples(*refs[component, name],
                                                             from_step=lag, sample_count=n_steps)
        if len(values) != n_steps or steps[0] != lag:
            raise ValueError(f"libcosim returned {len(values)} samples of {component}.{name} "
                             f"from step {steps[0] if steps else None}, expected {n_steps} "
                             f"from step {lag}")
        return np.asarray(values, dtype=float)

    r_hat = np.column_stack([series("controller", f"r_hat[{i}]", CONTROLLER_LAG_STEPS)
                             for i in (1, 2, 3)])
    return (series("channel", "P_r", output_lag_steps(K)),
            series("channel", "P_ideal", output_lag_steps(K)), r_hat)


class SSPEngine:
    """The SSP system run by libcosim (engine ``ssp``); used through
    :func:`~ris_predictive_control.cosim.run.simulate`.

    Parameters
    ----------
    scenario, modes, lut
        As every engine (the LUT travels inside the controller and channel FMUs).
    localizer : {'replay', 'live'}
        The Localizer FMU plays the run's fixes, or draws its own noise (its generator).
    """

    name = "ssp"

    def __init__(self, scenario, modes, lut, localizer="replay"):
        self.scenario, self.modes, self.localizer = scenario, modes, localizer
        self.lut = custom_lut(lut)       # decided once: the shipped table stays in the FMUs
        self.controller_modes = [m for m in modes if m != "ideal"]
        if not self.controller_modes:
            raise ValueError("the ssp engine runs the controller: give at least one mode "
                             "besides ideal (the ideal benchmark is the channel's P_ideal)")
        for mode in self.controller_modes:
            check_exportable(scenario.config, mode, localizer)
        _libcosim()
        self.extra = {"engines": {m: self.name for m in self.controller_modes},
                      "localizer": localizer}

    def realizations(self):
        """Yield (r, :class:`Realization`) for every realization, in order."""
        cfg = self.scenario.config
        for r, seeds in enumerate(realization_seeds(cfg)):
            drawn = (live_draw if self.localizer == "live" else draw_ues)(self.scenario, seeds)
            seed = localizer_seeds(seeds, cfg.K)
            power, r_hat = {}, {}
            for mode in self.controller_modes:
                folder = tempfile.mkdtemp(prefix="ris-ssp-run-")
                try:
                    write_system(folder, self.scenario, mode, drawn, localizer=self.localizer,
                                 seed=seed, lut=self.lut)
                    power[mode], ideal, r_hat[mode] = run_system(folder, cfg.n_steps, cfg.T,
                                                                 cfg.K)
                finally:
                    shutil.rmtree(folder, ignore_errors=True)
            if "ideal" in self.modes:
                power["ideal"], r_hat["ideal"] = ideal, drawn.p
            # as every engine: the receiving UE's path and UE 1's fixes
            yield r, Realization(drawn.t, drawn.p, *drawn.fixes[0],
                                 {m: r_hat[m] for m in self.modes},
                                 {m: power[m] for m in self.modes})
