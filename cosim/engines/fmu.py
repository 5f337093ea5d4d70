"""The ``fmu`` engine: an fmpy co-simulation master stepping the controller FMU, one instance
per mode, side by side: at every control period T set ``y``, ``y_time`` (the held fix) -> read
``r_hat``, ``V`` (direct feedthrough: the setting for t_k) -> ``doStep(t_k, T)``.

The plant is computed around those steps in C (:mod:`.fmu_loop`, the default) or, with
``plant="blocks"``, the instances sit in the block loop of
:mod:`~ris_predictive_control.cosim.engines.blocks` (UE motion, localizer, controller, delay
line, backscatter, step by step); both give the reference loop's powers. The FMU offers every
mode of the project (naive, OPS, OPA and the Kalman modes, with the run's ``sigma_n`` and the
Kalman options in force); a mode an older or a user's FMU does not offer runs in the Python
controller, and the result says so (``extra["engines"]``). A step costs three FMI calls at most
(set the fix, get r_hat and V in one call, doStep), made through the FMU's C functions with
arguments built once per instance: fmpy's wrappers convert and check every argument on every
call, which cost several times the controller's own work at 30 x 30. Inputs keep their values
between steps (FMI 2 and 3), so a fix is set only when it changed.
"""

import contextvars
import os
import shutil
import sys
import tempfile
import threading
import weakref
from concurrent.futures import ThreadPoolExecutor
from functools import partial
from ctypes import POINTER, byref, c_bool, c_double, c_int, c_size_t, c_uint32, c_void_p

import numpy as np
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi1 import FMICallException, printLogMessage
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
from fmpy.fmi3 import FMU3Slave
from fmpy.logging import addLoggerProxy

from ...controller.fmu import FMI2_K, FMI2_M, FMI2_N, fmu_path
from ...controller.kalman import OPTION_NAMES, current_options
from ...controller.lut import PhaseLUT
from ...controller.observer import MODE_NUMBERS
from ...physics.checks import check_choice, check_count
from ...plant.blocks import Block
from ..realization import draw_ues, realization_seeds
from .batch import KernelRangeError, KernelPlant
from .blocks import build_loop, python_controller, run_loop
from .fmu_loop import kernel_realization
from .kalman_parameters import check_fmu_ladders, kalman_parameters


class _Buffer:
    """Value references and values of one FMU variable group, as ctypes-ready arrays."""

    def __init__(self, vrs, n_values):
        self.vr = np.ascontiguousarray(vrs, dtype=np.uint32)
        self.values = np.zeros(n_values)
        self.vr_ptr = self.vr.ctypes.data_as(POINTER(c_uint32))
        self.ptr = self.values.ctypes.data_as(POINTER(c_double))
        self.nvr, self.n_values = c_size_t(len(self.vr)), c_size_t(n_values)


def _dispatch_fmi2_message(environment, name, status, category, message):
    log = _FMI2_LOGS.get(environment or 0)
    if log is None:                 # an FMU on fmpy's default callbacks: fmpy's own printing
        printLogMessage(environment, name, status, category, message)
    else:
        log.record(name, status, message)


# fmpy formats FMI 2's variadic messages in a C proxy that keeps ONE Python logger in a global:
# that logger must live as long as the process, so it is this module-level dispatcher, which
# hands each message to the FMULog named by the instance's componentEnvironment.
_FMI2_LOGS = weakref.WeakValueDictionary()
_FMI2_LOGGER = fmi2CallbackLoggerTYPE(_dispatch_fmi2_message)
_FMI2_ALLOCATE = fmi2CallbackAllocateMemoryTYPE(calloc)
_FMI2_FREE = fmi2CallbackFreeMemoryTYPE(free)


# fmpy loads an FMU's library from inside its binaries folder: it changes the process's working
# directory and back, so instances are made one at a time (the fmu engine's threads)
_LIBRARY_LOAD = threading.Lock()


class FMULog:
    """Where the controller FMUs' log messages go: errors are kept, to become the one-line error
    the user sees (fmpy's default logger would print them to stdout, apart from the exception);
    warnings go to stderr."""

    ERROR = 3           # fmi2Error / fmi3Error

    def __init__(self):
        self.errors = []
        self._key = id(self)
        _FMI2_LOGS[self._key] = self
        self._fmi2 = fmi2CallbackFunctions(logger=_FMI2_LOGGER, allocateMemory=_FMI2_ALLOCATE,
                                           freeMemory=_FMI2_FREE, componentEnvironment=self._key)
        addLoggerProxy(byref(self._fmi2))

    def record(self, name, status, message):
        """Keep an error's message; print a warning's on stderr."""
        text = message.decode("utf-8", "replace") if isinstance(message, bytes) else str(message)
        if status >= self.ERROR:
            self.errors.append(text)
        elif status > 0:
            instance = name.decode("utf-8", "replace") if isinstance(name, bytes) else name
            print(f"controller FMU {instance}: warning: {text}", file=sys.stderr)

    def fmi2_callbacks(self):
        """The FMI 2 callback structure that logs here (it lives as long as this object)."""
        return self._fmi2

    def fmi3_logger(self, instance):
        """An FMI 3 ``logMessage`` function for the instance named ``instance``."""
        return lambda _env, status, _category, message: self.record(instance, status, message)

    def refusal(self, exc):
        """A ValueError for an FMI call that failed: the FMU's own message when it gave one."""
        reason = self.errors[-1] if self.errors else "it logged no reason"
        return ValueError(f"the controller FMU refused the run: {reason} ({exc})")


class ControllerFMU:
    """One controller FMU instance driven through fmpy's low-level API.

    Parameters
    ----------
    unzipdir : str
        Extracted FMU.
    model : fmpy.model_description.ModelDescription
    parameters : dict
        ``mode`` (an item of the FMU's ``mode`` enumeration), ``t_d_hat``, ``T_M`` (s), ``f``
        (Hz), ``r_tx`` (m), ``M``, ``N``, ``horizon``, ``sigma_n`` and the Kalman options
        (:data:`~ris_predictive_control.controller.kalman.OPTION_NAMES`), ``lut_file`` (a
        path), TDMA's ``K``, ``slot`` (s) and ``switch_ahead``; only the ones given are set.
    name : str
        Instance name.
    log : FMULog, optional
        Where the FMU's messages go (default: fmpy's logger, which prints them).

    The per-step path is :meth:`step`; it calls the FMU's C functions with arguments bound once
    (``functools.partial`` over new ctypes function objects: fmpy keeps its own, with their
    per-call conversion and checks, for everything else), and raises ``FMICallException`` for
    a status above Warning, as fmpy does.
    """

    def __init__(self, unzipdir, model, parameters, name="controller", start_time=0.0, log=None):
        self.model = model
        self.fmi3 = model.fmiVersion.startswith("3")
        cls = FMU3Slave if self.fmi3 else FMU2Slave
        with _LIBRARY_LOAD:
            self.fmu = cls(guid=model.guid, unzipDirectory=unzipdir,
                           modelIdentifier=model.coSimulation.modelIdentifier,
                           instanceName=name)
        self._vars = {v.name: v for v in model.modelVariables}
        self.size = int(parameters.get("M", 30)) * int(parameters.get("N", 30))
        self.K = int(parameters.get("K", 1))
        if log is None:
            self.fmu.instantiate()
        elif self.fmi3:     # FMI 3 logs nothing with loggingOn false: ask for the errors only
            self.fmu.instantiate(loggingOn=True, logMessage=log.fmi3_logger(name))
            self.fmu.setDebugLogging(True, ["logStatusError"])
        else:
            self.fmu.instantiate(callbacks=log.fmi2_callbacks())
        try:
            if self.fmi3:
                if {"M", "N", "K"} & set(parameters):
                    self._set_structural(parameters)
                self.fmu.enterInitializationMode(startTime=start_time)
            else:
                self.fmu.setupExperiment(startTime=start_time)
                self.fmu.enterInitializationMode()
            self._set_parameters(parameters)
            self.fmu.exitInitializationMode()
        except BaseException:
            self.fmu.freeInstance()          # a refused set-up leaves no instance behind
            raise
        self._fix = _Buffer(self._fix_refs(), 4 * self.K)
        self._outputs = _Buffer(self._refs("r_hat", 3) + self._refs("V", self.size), 3 + self.size)
        self._r_hat, self._V = self._outputs.values[:3], self._outputs.values[3:]
        self._bind_step_calls()
        self._last_fix = None

    def _bind_step_calls(self):
        prefix, real = ("fmi3", "Float64") if self.fmi3 else ("fmi2", "Real")
        self._names = (f"{prefix}Set{real}", f"{prefix}Get{real}", f"{prefix}DoStep")
        functions = [self.fmu.dll[name] for name in self._names]   # new objects, not fmpy's
        for f in functions:
            f.argtypes, f.restype = None, c_int
        set_, get, step = functions
        c, fix, out = c_void_p(self.fmu.component), self._fix, self._outputs
        n_fix, n_out = ((fix.n_values,), (out.n_values,)) if self.fmi3 else ((), ())
        self._set = partial(set_, c, fix.vr_ptr, fix.nvr, fix.ptr, *n_fix)
        self._get_at, self._n_out = partial(get, c, out.vr_ptr, out.nvr), n_out
        self._outputs_at = c_void_p(out.values.ctypes.data)
        self._t, self._h = c_double(), c_double()
        if self.fmi3:   # noSetFMUStatePriorToCurrentPoint; then the four output arguments
            self._step_out = [c_bool(), c_bool(), c_bool(), c_double()]
            self._step = partial(step, c, self._t, self._h, c_bool(True),
                                 *(byref(v) for v in self._step_out))
        else:
            self._step = partial(step, c, self._t, self._h, c_int(1))

    def _failed(self, index, status):
        raise FMICallException(function=self._names[index], status=status)

    def _fix_refs(self):
        """The K UEs' inputs: the FMI 3 arrays y, y_time or the FMI 2 scalars y[k,1..3] and
        y_time[k] of k = 1..K (an FMU with one UE's scalars y[1..3], y_time, as the pythonfmu
        peer: those)."""
        if "y_time[1]" in self._vars:
            ues = range(1, self.K + 1)
            names = [f"y[{k},{i}]" for k in ues for i in (1, 2, 3)] + [f"y_time[{k}]" for k in ues]
            return [self._vars[n].valueReference for n in names]
        return self._refs("y", 3) + self._refs("y_time", 1)

    def _refs(self, name, count):
        """Value references of a scalar or FMI 3 array variable, or of the FMI 2 scalars
        ``name[i]`` / ``name[i,j]`` in row-major order."""
        if name in self._vars:
            return [self._vars[name].valueReference]
        scalars = sorted((tuple(int(i) for i in n[len(name) + 1:-1].split(",")), v.valueReference)
                         for n, v in self._vars.items() if n.startswith(name + "["))
        if len(scalars) != count:
            raise ValueError(f"controller FMU has {len(scalars)} scalars {name}[...], expected {count}")
        return [vr for _, vr in scalars]

    def _set_structural(self, p):
        """FMI 3: the RIS size M, N and the number of UEs K are structural parameters, set in
        Configuration Mode."""
        self.fmu.enterConfigurationMode()
        sizes = {"M": p.get("M", 30), "N": p.get("N", 30), **({"K": p["K"]} if "K" in p else {})}
        for name, value in sizes.items():
            var = self._vars[name]
            getattr(self.fmu, f"set{var.type}")([var.valueReference], [int(value)])
        self.fmu.exitConfigurationMode()

    def _set_real(self, name, values):
        refs = self._refs(name, len(values))
        if self.fmi3:
            self.fmu.setFloat64(refs, list(values))
        else:
            self.fmu.setReal(refs, list(values))

    def _set_parameters(self, p):
        if "mode" in p:
            var = self._vars["mode"]
            setter = self.fmu.setInt64 if self.fmi3 else self.fmu.setInteger
            setter([var.valueReference], [mode_numbers(var)[p["mode"]]])
        for name in ("t_d_hat", "T_M", "f", "horizon", "sigma_n") + OPTION_NAMES:
            if name in p:
                self._set_real(name, np.atleast_1d(np.asarray(p[name], dtype=float)).tolist())
        if "r_tx" in p:
            self._set_real("r_tx", [float(x) for x in p["r_tx"]])
        if "K" in p and not self.fmi3:
            self.fmu.setInteger([self._vars["K"].valueReference], [int(p["K"])])
        if "slot" in p:
            self._set_real("slot", [float(p["slot"])])
        if "switch_ahead" in p:
            self.fmu.setBoolean([self._vars["switch_ahead"].valueReference],
                                [bool(p["switch_ahead"])])
        if "lut_file" in p:
            self.fmu.setString([self._vars["lut_file"].valueReference], [str(p["lut_file"])])

    def step(self, y, y_time, t, h):
        """One control step: set ``y`` (3,) or (K, 3) m and ``y_time`` s (scalar or (K,)), read
        the setting valid at the current time ``t``, then ``doStep(t, h)``.

        Returns (r_hat (3,) m, V (M*N,) V): views into a buffer the next call overwrites.
        """
        if self.K == 1:
            y = y.tolist() if isinstance(y, np.ndarray) else y
            fix = (y[0], y[1], y[2], y_time)
        else:
            fix = (*np.ravel(y).tolist(), *np.ravel(y_time).tolist())
        # FMU inputs keep their values and are screened at every step: set a changed fix only
        self.step_into(None if fix == self._last_fix else fix, t, h, self._outputs_at)
        self._last_fix = fix
        return self._r_hat, self._V

    def step_into(self, fix, t, h, out):
        """:meth:`step` for a master that keeps every step's outputs: ``fix`` the input values
        (y flattened, then y_time; None while the fix is held), and r_hat, V written to ``out``
        (a ``c_void_p`` to 3 + M N doubles)."""
        if fix is not None:
            self._fix.values[:] = fix
            status = self._set()
            if status > 1:
                self._failed(0, status)
            self._last_fix = None
        status = self._get_at(out, *self._n_out)
        if status > 1:
            self._failed(1, status)
        self._t.value, self._h.value = t, h
        status = self._step()
        if status > 1:
            self._failed(2, status)

    def close(self):
        """Terminate and free the instance."""
        self.fmu.terminate()
        self.fmu.freeInstance()


class FMUController(Block):
    """The controller FMU as a plant-side block: inputs ``y``, ``y_time``; outputs ``r_hat``, ``V``."""

    def __init__(self, instance, T, name):
        super().__init__(name)
        self.instance, self.T = instance, T
        K = instance.K
        self.input("y", "m", (3,) if K == 1 else (K, 3), "latest fix (of each UE)")
        self.input("y_time", "s", () if K == 1 else (K,), "its time stamp")
        self.output("r_hat", "m", (3,), "position the setting is computed for")
        self.output("V", "V", (instance.size,), "varactor voltages")

    def step(self, k, t):
        # step to exactly t_{k+1} = (k + 1) T, the next instant the plant blocks use
        r_hat, V = self.instance.step(self.u("y"), self.u("y_time"), t, (k + 1) * self.T - t)
        self.set_output("r_hat", r_hat)
        self.set_output("V", V)


def mode_numbers(var):
    """Mode name -> number of a controller FMU's ``mode`` variable: the items of the FMI 3
    enumeration, or the numbers in the FMI 2 Integer's [min, max] (FMI 2 importers such as
    libcosim ignore enumerations, so the FMI 2 FMU declares an Integer)."""
    if var.declaredType is not None and var.declaredType.items:
        return {item.name: int(item.value) for item in var.declaredType.items}
    low, high = int(var.min), int(var.max)
    return {name: number for name, number in MODE_NUMBERS.items() if low <= number <= high}


# what the master sets and reads (FMI 2 scalars name[i] count as name)
CONTROLLER_VARIABLES = ("mode", "t_d_hat", "y", "y_time", "r_hat", "V")


def fmu_modes(model):
    """The prediction modes a controller FMU offers; ValueError for an FMU without the
    controller's variables (another FMU, e.g. the plant's Localizer, which has a ``mode``)."""
    stems = {v.name.split("[")[0]: v for v in model.modelVariables}
    missing = [name for name in CONTROLLER_VARIABLES if name not in stems]
    if missing:
        raise ValueError(f"the FMU {model.modelName!r} has no variable {', '.join(missing)}: it "
                         "is not a controller FMU of this project")
    return tuple(mode_numbers(stems["mode"]))


class FMUEngine:
    """One controller FMU instance per mode, side by side in the block loop (engine ``fmu``);
    used through :func:`~ris_predictive_control.cosim.run.simulate`.

    Parameters
    ----------
    scenario, modes, lut
        As every engine; a ``lut`` other than the shipped one is written into the extracted FMU
        and given to each instance as its ``lut_file`` (the FMU reads the same format).
    fmi_version : {2, 3}
    fmu : path, optional
        An FMU file to use instead of the installed one.
    plant : {'kernel', 'blocks'}
        The plant in C around the FMU steps (:mod:`.fmu_loop`) or the block loop; the result's
        ``extra["plant"]`` says which ran ('blocks' also where positions leave the kernel's
        exact phase range).
    workers : int
        Threads over realizations with the plant in C (default 2).
    """

    name = "fmu"

    def __init__(self, scenario, modes, lut, fmi_version=2, fmu=None, plant="kernel",
                 workers=2):
        self.scenario, self.modes, self.lut = scenario, modes, lut
        cfg = scenario.config
        if fmi_version == 2 and (cfg.M, cfg.N) != (FMI2_M, FMI2_N):
            raise ValueError(f"the FMI 2 controller FMU has a fixed {FMI2_M} x {FMI2_N} RIS, the "
                             f"run has {cfg.M} x {cfg.N}: use the FMI 3 FMU (--fmi 3)")
        if fmi_version == 2 and cfg.K > FMI2_K:
            raise ValueError(f"the FMI 2 controller FMU serves at most {FMI2_K} UEs, the run has "
                             f"K = {cfg.K}: use the FMI 3 FMU (--fmi 3)")
        self.path = fmu if fmu is not None else fmu_path(fmi_version)
        self.model = read_model_description(str(self.path))
        offered = fmu_modes(self.model)
        self.extra = {"fmi": fmi_version, "engines": {
            m: "fmu" if m in offered else "python" for m in modes if m != "ideal"}}
        self.kalman = current_options()      # the Kalman options in force when the run starts
        self.extra["plant"] = check_choice("plant", plant, ("kernel", "blocks"))
        self.workers = check_count("workers", workers)
        if plant == "kernel":
            self._plant = KernelPlant(cfg, lut if lut is not None else PhaseLUT.default())
        if "adaptive" in modes and self.extra["engines"]["adaptive"] == "fmu":
            check_fmu_ladders(self.kalman, "use the reference or batch engine")

    def _kalman_parameters(self):
        """sigma_n and the Kalman options of the run (an FMU without the Kalman modes has none
        of these parameters; its naive, OPS and OPA do not need them)."""
        if "sigma_n" not in {v.name for v in self.model.modelVariables}:
            return {}
        return {"sigma_n": self.scenario.config.sigma_n, **kalman_parameters(self.kalman)}

    def _tdma_parameters(self):
        """K, slot and switch_ahead of a TDMA run (none for one UE: an FMU of one UE, such as
        the pythonfmu peer, has no such parameters)."""
        cfg = self.scenario.config
        if cfg.K == 1:
            return {}
        return {"K": cfg.K, "slot": cfg.slot, "switch_ahead": cfg.switch_ahead}

    def _instance(self, unzipdir, log, mode, name, lut_file):
        cfg = self.scenario.config
        return ControllerFMU(unzipdir, self.model, dict(
            mode=mode, t_d_hat=cfg.t_d_hat, T_M=cfg.T_M, f=cfg.frequency, r_tx=cfg.r_tx,
            M=cfg.M, N=cfg.N, horizon=cfg.horizon, **self._kalman_parameters(), **lut_file,
            **self._tdma_parameters()), name=name, log=log)

    def _kernel_run(self, seeds, new_instance):
        """The realization of ``seeds`` with the plant in C (:mod:`.fmu_loop`), or None where a
        position is beyond the kernel's phase range (the block loop then computes it)."""
        fmus = {}
        try:
            for m in (m for m in self.modes if self.extra["engines"].get(m) == "fmu"):
                fmus[m] = new_instance(m, f"{m}_controller")
            return kernel_realization(self.scenario, self.modes, self._plant,
                                      draw_ues(self.scenario, seeds), fmus)
        except KernelRangeError:
            self.extra["plant"] = "blocks"
            return None
        finally:
            for inst in fmus.values():
                inst.close()

    def _block_run(self, r, new_instance):
        """Realization r in the block loop, the FMU instances among the plant blocks."""
        cfg = self.scenario.config
        python = python_controller(cfg, self.lut)
        instances = []

        def controller(mode, name):
            if self.extra["engines"][mode] == "python":
                return python(mode, name)
            instances.append(new_instance(mode, name))
            return FMUController(instances[-1], cfg.T, name)
        try:
            system = build_loop(self.scenario, self.modes, controller, self.lut, r)
            return run_loop(system, self.scenario, self.modes)
        finally:
            for inst in instances:
                inst.close()

    def _realization(self, r, seeds, new_instance):
        """Realization r (its ``seeds``): with the plant in C where it can run, else in the
        block loop."""
        if self.extra["plant"] == "kernel":
            realization = self._kernel_run(seeds, new_instance)
            if realization is not None:
                return realization
        return self._block_run(r, new_instance)

    def realizations(self):
        """Yield (r, :class:`Realization`) for every realization, in order. With the plant in
        C, ``workers`` threads run realizations side by side, each with its own FMU instances
        (the FMU keeps no global state; the kernel and the FMU's C steps release the GIL)."""
        cfg = self.scenario.config
        log = FMULog()
        unzipdir = tempfile.mkdtemp(prefix="ris-fmu-")
        pool = None
        try:
            extract(str(self.path), unzipdir)
            lut_file = {}
            if self.lut is not None and not self.lut.is_shipped():
                path = os.path.join(unzipdir, "run_lut.csv")
                self.lut.save(path, "the run's LUT")
                lut_file = {"lut_file": path}
            new_instance = partial(self._instance, unzipdir, log, lut_file=lut_file)
            runs = [partial(self._realization, r, seeds, new_instance)
                    for r, seeds in enumerate(realization_seeds(cfg))]
            if self.workers > 1 and self.extra["plant"] == "kernel" and len(runs) > 1:
                pool = ThreadPoolExecutor(max_workers=self.workers)
                # each in a copy of the caller's context (e.g. kalman.options)
                runs = [pool.submit(contextvars.copy_context().run, run).result for run in runs]
            for r, run in enumerate(runs):
                try:
                    realization = run()
                except FMICallException as exc:
                    raise log.refusal(exc) from None
                yield r, realization
        finally:
            if pool is not None:
                pool.shutdown(cancel_futures=True)
            shutil.rmtree(unzipdir, ignore_errors=True)
