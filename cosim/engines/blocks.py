"""The closed loop as connected blocks, stepped one control period at a time (the shape of an
FMU co-simulation): plant blocks from :mod:`ris_predictive_control.plant` and controller blocks.

Per step the blocks run in this order: UE motion -> localizer (sample and hold) -> per scheme
controller -> delay line -> backscatter at the true UE (docs/physics.md sections 5-8). The
controller of a scheme is the Python controller step (:class:`ReferenceController` around
:class:`~ris_predictive_control.controller.ris_controller.RISController`), the controller FMU (the
``fmu`` engine) or the ``ideal`` benchmark (:class:`IdealController`: the true position, no
delay).
"""

import numpy as np

from ...controller.beamformer import phases
from ...controller.lut import PhaseLUT
from ...controller.ris_controller import RISController
from ...physics.geometry import RISGeometry, distances
from ...plant.backscatter import Backscatter, Channel
from ...plant.blocks import Block, System
from ...plant.delay import DelayLine, delay_steps
from ...plant.localizer import Localizer
from ...plant.motion import AccelerationSource, PositionSource, UEMotion
from ...plant.tdma import FixBus, Scheduler
from ..realization import Realization, check_path, localizer_seed_of, realization_seeds
from ..scenarios import motion_path


class ReferenceController(Block):
    """The Python controller as a block: one :meth:`RISController.step` per control step.

    Inputs ``y`` (m) and ``y_time`` (s); outputs ``r_hat`` (m), ``V`` (V), ``v_hat`` (m/s),
    ``a_hat`` (m/s2), ``T_A`` (s) and ``valid`` (1 or 0), like the FMU. ``controller`` is an
    :class:`RISController`.
    """

    def __init__(self, controller, name="controller"):
        super().__init__(name)
        self.controller = controller
        self.parameter("mode", controller.mode, "", "prediction mode")
        K = controller.K
        self.input("y", "m", (3,) if K == 1 else (K, 3), "latest fix (of each UE)")
        self.input("y_time", "s", () if K == 1 else (K,), "its time stamp")
        self.output("r_hat", "m", (3,), "position the setting is computed for")
        self.output("V", "V", (controller.geometry.size,), "varactor voltages")
        self.output("v_hat", "m/s", (3,), "velocity estimate")
        self.output("a_hat", "m/s2", (3,), "acceleration estimate")
        self.output("T_A", "s", (), "look-ahead")
        self.output("valid", "", (), "1 when the outputs are the prediction from the inputs")

    def step(self, k, t):
        c = self.controller.step(t, self.u("y"), self.u("y_time"))
        for name in ("r_hat", "V", "v_hat", "a_hat", "T_A"):
            self.set_output(name, getattr(c, name))
        self.set_output("valid", float(c.valid))


class IdealController(Block):
    """The ideal benchmark: the setting for the true position ``p`` (m), with no delay."""

    def __init__(self, geometry, r_tx, lut, name="controller"):
        super().__init__(name)
        self.geometry, self.lut = geometry, lut
        self.r_tx = np.asarray(self.parameter("r_tx", r_tx, "m", "BS position"), float)
        self._d_t = distances(geometry.cells, self.r_tx)
        self.input("p", "m", (3,), "true UE position")
        self.output("r_hat", "m", (3,), "position the setting is computed for")
        self.output("V", "V", (geometry.size,), "varactor voltages")

    def step(self, k, t):
        p = self.u("p")
        self.set_output("r_hat", p)
        self.set_output("V", self.lut.voltage(phases(self.geometry, self.r_tx, p, self._d_t)))


def python_controller(cfg, lut):
    """Factory ``make(mode, name)`` of :class:`ReferenceController` blocks for a run config."""
    def make(mode, name):
        return ReferenceController(RISController(
            mode, cfg.T_M, cfg.t_d_hat, cfg.M, cfg.N, cfg.frequency, cfg.r_tx, lut=lut,
            horizon=cfg.horizon, sigma_n=cfg.sigma_n, K=cfg.K, slot=cfg.slot,
            switch_ahead=cfg.switch_ahead), name=name)
    return make


def build_loop(scenario, modes, controller=None, lut=None, realization=0):
    """The closed loop of several schemes side by side as connected blocks.

    Blocks, in execution order: ``accel`` + ``ue`` (UE motion) or ``ue`` (a position source),
    ``localizer``, then per scheme ``<mode>_controller``, ``<mode>_delay``, ``<mode>_backscatter``
    (output ``P``, dBm). All schemes see the same plant realization.

    Parameters
    ----------
    scenario : Scenario
    modes : sequence of str
        Schemes; 'ideal' uses the true position with no delay.
    controller : callable, optional
        ``controller(mode, name)`` -> a Block with inputs ``y``, ``y_time`` and outputs ``r_hat``,
        ``V``; default: the Python controller (:func:`python_controller`).
    lut : PhaseLUT, optional
        Default: the shipped table.
    realization : int
        Which realization of the run's seed to build.

    Returns
    -------
    System
    """
    cfg = scenario.config
    lut = lut if lut is not None else PhaseLUT.default()
    geometry = RISGeometry(cfg.M, cfg.N, cfg.frequency)
    controller = controller or python_controller(cfg, lut)
    blocks, links = ue_blocks(scenario, realization)
    receiving, fixes, _ = plant_signals(cfg)
    channel = Channel(geometry, cfg.r_tx, cfg.p_tx, cfg.q)
    settings = {"r_hat": ("m", (3,)), "V": ("V", (geometry.size,))}
    for m in modes:
        if m == "ideal":
            blocks += [IdealController(geometry, cfg.r_tx, lut, name="ideal_controller"),
                       DelayLine(0, settings, name="ideal_delay")]
            links.append((receiving, "ideal_controller.p"))
        else:
            blocks += [controller(m, f"{m}_controller"),
                       DelayLine(delay_steps(cfg.t_d, cfg.T), settings, name=f"{m}_delay")]
            links += [(f"{fixes}.y", f"{m}_controller.y"),
                      (f"{fixes}.y_time", f"{m}_controller.y_time")]
        blocks.append(Backscatter(channel, cfg.power, cfg.reflection, name=f"{m}_backscatter"))
        links += [(f"{m}_controller.r_hat", f"{m}_delay.r_hat"),
                  (f"{m}_controller.V", f"{m}_delay.V"),
                  (f"{m}_delay.r_hat", f"{m}_backscatter.r_hat"),
                  (f"{m}_delay.V", f"{m}_backscatter.V"), (receiving, f"{m}_backscatter.p")]
    return System(blocks, links)


def ue_blocks(scenario, realization=0):
    """The UEs and their localizers as blocks and links: ``accel`` + ``ue`` (UE motion) or
    ``ue`` (a position source), then ``localizer``; with K > 1 UEs (TDMA) the same per UE k
    (``ue<k>``, ``localizer<k>``, ...) and ``scheduler`` (the receiving UE, output ``p``) and
    ``fixes`` (the fixes as arrays, outputs ``y`` and ``y_time``)."""
    cfg = scenario.config
    trajectory_rng, localizer_seed = realization_seeds(cfg)[realization]
    blocks, links = [], []
    for ue in range(1, cfg.K + 1):
        suffix = "" if cfg.K == 1 else str(ue)
        motion = scenario.motion(trajectory_rng, ue)
        # the path is checked before any block computes with it
        check_path(scenario, scenario.step_times(), motion_path(motion, cfg.T))
        if motion[0] == "acceleration":
            blocks += [AccelerationSource(motion[2], name=f"accel{suffix}"),
                       UEMotion(motion[1], cfg.T, name=f"ue{suffix}")]
            links.append((f"accel{suffix}.u", f"ue{suffix}.u"))
        else:
            blocks.append(PositionSource(motion[1], name=f"ue{suffix}"))
        blocks.append(Localizer(cfg.n_steps, cfg.T, cfg.T_M, cfg.sigma_n,
                                localizer_seed_of(localizer_seed, ue), cfg.jitter, cfg.dropout,
                                name=f"localizer{suffix}"))
        links.append((f"ue{suffix}.p", f"localizer{suffix}.p"))
    if cfg.K > 1:
        blocks += [Scheduler(cfg.K, cfg.slot), FixBus(cfg.K)]
        for ue in range(1, cfg.K + 1):
            links += [(f"ue{ue}.p", f"scheduler.p{ue}"), (f"localizer{ue}.y", f"fixes.y{ue}"),
                      (f"localizer{ue}.y_time", f"fixes.y_time{ue}")]
    return blocks, links


def plant_signals(cfg):
    """Where :func:`ue_blocks`' plant gives (the receiving UE's position, the block whose fixes
    feed the controllers, the block whose fixes are recorded: UE 1's localizer)."""
    if cfg.K == 1:
        return "ue.p", "localizer", "localizer"
    return "scheduler.p", "fixes", "localizer1"


def run_loop(system, scenario, modes):
    """Step ``system`` (from :func:`build_loop`) over the run; the recorded true path, fixes,
    predictions and powers as a :class:`~ris_predictive_control.cosim.realization.Realization`."""
    cfg = scenario.config
    receiving, _, fixes = plant_signals(cfg)
    record = ([receiving, f"{fixes}.y", f"{fixes}.y_time"]
              + [f"{m}_backscatter.P" for m in modes] + [f"{m}_controller.r_hat" for m in modes])
    out = system.run(cfg.n_steps, cfg.T, record)
    fix_t, first = np.unique(out[f"{fixes}.y_time"], return_index=True)
    return Realization(out["t"], out[receiving], fix_t, out[f"{fixes}.y"][first],
                       {m: out[f"{m}_controller.r_hat"] for m in modes},
                       {m: out[f"{m}_backscatter.P"] for m in modes})


class BlocksEngine:
    """The closed loop stepped block by block with the Python controller (engine ``blocks``):
    the FMU engine's loop without the FMU; used through
    :func:`~ris_predictive_control.cosim.run.simulate`."""

    name = "blocks"

    def __init__(self, scenario, modes, lut):
        self.scenario, self.modes, self.lut = scenario, modes, lut
        self.extra = {"engines": {m: "python" for m in modes if m != "ideal"}}

    def realizations(self):
        """Yield (r, :class:`Realization`) for every realization, in order."""
        for r in range(self.scenario.config.realizations):
            system = build_loop(self.scenario, self.modes, lut=self.lut, realization=r)
            yield r, run_loop(system, self.scenario, self.modes)
