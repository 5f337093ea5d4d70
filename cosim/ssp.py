"""``ris-cosim ssp``: a scenario's closed loop as an SSP 1.0 system of FMUs (docs/ssp.md).

The archive holds ``SystemStructure.ssd`` and, under ``resources/``, the four FMUs of the loop,
FMI 2 (what libcosim runs): UETrajectory (the realization's true path in its resources),
Localizer (the realization's fixes in its resources for ``replay``; its own seeded noise for
``live``), the controller RISController and RISChannel (delay line, cell model, received power).
The parameter values are bound in the ``.ssd``.

A fixed-step co-simulation master moves a value along a connection at communication points,
so a value computed at t_k reaches the next component at t_(k+1) (libcosim resolves the chain
at the start time only). The reference loop has no such delay. :func:`timing` maps the run's
options onto the components so that the co-simulation reproduces the reference step for step
(docs/ssp.md, "Timing"):

* the Localizer's input p arrives one step late: ``lag = T``;
* the controller's fixes arrive two steps late: it runs at t_(k+2) what the reference runs at
  t_k, so its look-ahead loses two steps (``t_d_hat - 2 T``) and its horizon gains them;
* the channel's setting arrives one step after the controller computed it and the power is read
  before the master moves the new one in: its delay line is ``t_d - T``, and the power read at
  t_(k+1) is the reference's P[k].
"""

import shutil
import tempfile
import zipfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from ..controller.fmu import FMI2_M, FMI2_N, fmu_path
from ..controller.kalman import KALMAN_MODES, current_options
from ..controller.observer import MODE_NUMBERS
from ..plant.fmu import plant_fmu_path
from ..plant.tables import write_table
from .engines.fmu import check_fmu_ladders, kalman_parameters

LOCALIZER_LAG_STEPS = 1     # trajectory -> localizer
CONTROLLER_LAG_STEPS = 2    # trajectory -> localizer -> controller
CHANNEL_DELAY_STEPS = 1     # the delay line is this much shorter than t_d
OUTPUT_LAG_STEPS = 1        # the power read at t_(k+1) is the reference's step k
LOCALIZER_MODES = {"replay": 2, "live": 1}    # the Localizer FMU's mode numbers
POWER_NUMBERS = {"coherent": 1, "paper": 2}
REFLECTION_NUMBERS = {"ideal": 1, "varactor": 2}
COMPONENTS = ("trajectory", "localizer", "controller", "channel")
NS = 1_000_000_000          # libcosim's time unit: integer nanoseconds


def step_ns(T):
    """The control period T (s) in integer nanoseconds; ValueError when it is not one."""
    ns = round(T * NS)
    if ns < 1 or abs(ns / NS - T) > 1e-12 * T:
        raise ValueError(f"the SSP's step T = {T:g} s is not a whole number of nanoseconds "
                         "(libcosim's time unit)")
    return ns


def timing(cfg):
    """The components' timing parameters for the run ``cfg`` (docs/ssp.md, "Timing"):
    {"lag": s, "t_d_hat": s, "horizon": s, "t_d": s}. ValueError for options it cannot map."""
    T = cfg.T
    step_ns(T)
    needs = {"t_d": (cfg.t_d, CHANNEL_DELAY_STEPS + 1,
                     "the channel's delay line gets t_d - T and needs at least one step"),
             "t_d_hat": (cfg.t_d_hat, CONTROLLER_LAG_STEPS,
                         "the controller sees the fixes two steps late and gets t_d_hat - 2 T"),
             "T_M": (cfg.T_M, CONTROLLER_LAG_STEPS + 1,
                     "the controller would see the second fix before the first setting "
                     "reached the channel")}
    for name, (value, steps, why) in needs.items():
        if value < steps * T * (1 - 1e-9):
            raise ValueError(
                f"the SSP export needs {name} >= {steps} T = {steps * T:g} s, got {value:g} s: "
                f"a co-simulation master moves each value one step along a connection, and "
                f"{why} (docs/ssp.md, 'Timing')")
    return {"lag": LOCALIZER_LAG_STEPS * T,
            "t_d_hat": cfg.t_d_hat - CONTROLLER_LAG_STEPS * T,
            "horizon": cfg.horizon + CONTROLLER_LAG_STEPS * T,
            "t_d": cfg.t_d - CHANNEL_DELAY_STEPS * T}


def check_exportable(cfg, mode, localizer):
    """ValueError for what the SSP export does not map (before anything is written)."""
    if localizer not in LOCALIZER_MODES:
        raise ValueError(f"localizer must be one of {', '.join(LOCALIZER_MODES)}, "
                         f"got {localizer!r}")
    if mode not in MODE_NUMBERS:
        raise ValueError(f"the SSP loop needs a controller mode ({', '.join(MODE_NUMBERS)}), "
                         f"got {mode!r} (the ideal benchmark is the channel's P_ideal output)")
    if (cfg.M, cfg.N) != (FMI2_M, FMI2_N):
        raise ValueError(f"the SSP uses the FMI 2 FMUs (what libcosim runs), which have a fixed "
                         f"{FMI2_M} x {FMI2_N} RIS; the run has {cfg.M} x {cfg.N}")
    if localizer == "live" and cfg.jitter:
        raise ValueError("the Localizer FMU has no timing jitter: use the replay localizer, "
                         "which plays the run's own fixes")
    if mode == "adaptive":
        check_fmu_ladders(current_options(), "use another engine than ssp")
    timing(cfg)


def parameters(cfg, mode, localizer, seed):
    """Every component's parameter values (name -> value) for the run ``cfg``."""
    tm = timing(cfg)
    controller = {"mode": MODE_NUMBERS[mode], "t_d_hat": tm["t_d_hat"], "T_M": cfg.T_M,
                  "f": cfg.frequency, "horizon": tm["horizon"], "sigma_n": cfg.sigma_n}
    controller.update(_vector("r_tx", cfg.r_tx))
    if mode in KALMAN_MODES:
        for name, value in kalman_parameters(current_options()).items():
            controller.update(_vector(name, value) if np.ndim(value) else {name: value})
    channel = {"f": cfg.frequency, "p_tx": cfg.p_tx, "q": cfg.q, "t_d": tm["t_d"],
               "power": POWER_NUMBERS[cfg.power], "reflection": REFLECTION_NUMBERS[cfg.reflection]}
    channel.update(_vector("r_tx", cfg.r_tx))
    localizer_parameters = {"mode": LOCALIZER_MODES[localizer], "T_M": cfg.T_M,
                            "T": cfg.T, "sigma_n": cfg.sigma_n, "seed": int(seed),
                            "dropout": cfg.dropout, "lag": tm["lag"]}
    return {"trajectory": {"lead": 0.0}, "localizer": localizer_parameters,
            "controller": controller, "channel": channel}


def _vector(name, values):
    return {f"{name}[{i + 1}]": float(v) for i, v in enumerate(values)}


def _scalars(name, n):
    return [f"{name}[{i + 1}]" for i in range(n)]


CELLS = [f"V[{m + 1},{n + 1}]" for m in range(FMI2_M) for n in range(FMI2_N)]
FIX = _scalars("y", 3) + ["y_time"]
# the controller's inputs of UE 1 (it has those of FMI2_K UEs; K = 1 uses the first)
UE1_FIX = [f"y[1,{i + 1}]" for i in range(3)] + ["y_time[1]"]
# (from component, its connector) -> (to component, its connector), one per scalar
CONNECTIONS = ([("trajectory", c, "localizer", c) for c in _scalars("p", 3)]
               + [("trajectory", c, "channel", c) for c in _scalars("p", 3)]
               + [("localizer", c, "controller", d) for c, d in zip(FIX, UE1_FIX)]
               + [("controller", c, "channel", c) for c in _scalars("r_hat", 3) + CELLS])
OUTPUTS = {"trajectory": _scalars("p", 3), "localizer": FIX,
           "controller": _scalars("r_hat", 3) + CELLS, "channel": ["P_r", "P_ideal", "loss"]}
INPUTS = {"localizer": _scalars("p", 3), "controller": UE1_FIX,
          "channel": _scalars("p", 3) + _scalars("r_hat", 3) + CELLS, "trajectory": []}


def _with_resources(fmu, out, files):
    """A copy of ``fmu`` at ``out`` whose resources/ also hold ``files`` (name -> path)."""
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as dst:
        replaced = {f"resources/{name}" for name in files}
        for item in src.infolist():
            if item.filename not in replaced:
                dst.writestr(item, src.read(item.filename))
        for name, path in files.items():
            dst.write(path, f"resources/{name}")


def _value_xml(value):
    if isinstance(value, str):
        return f"<ssv:String value={quoteattr(value)}/>"
    if isinstance(value, (bool, np.bool_)):
        return f"<ssv:Boolean value=\"{str(bool(value)).lower()}\"/>"
    if isinstance(value, (int, np.integer)):
        return f"<ssv:Integer value=\"{int(value)}\"/>"
    return f"<ssv:Real value=\"{float(value)!r}\"/>"


def _component_xml(name, source, values):
    connectors = [f'          <ssd:Connector name="{c}" kind="input"><ssc:Real/></ssd:Connector>'
                  for c in INPUTS[name]]
    connectors += [f'          <ssd:Connector name="{c}" kind="output"><ssc:Real/></ssd:Connector>'
                   for c in OUTPUTS[name]]
    parameter_lines = [f'                <ssv:Parameter name="{p}">{_value_xml(v)}</ssv:Parameter>'
                       for p, v in values.items()]
    return "\n".join([
        f'      <ssd:Component name="{name}" type="application/x-fmu-sharedlibrary" '
        f'source="{source}">',
        "        <ssd:Connectors>", *connectors, "        </ssd:Connectors>",
        "        <ssd:ParameterBindings>", "          <ssd:ParameterBinding>",
        "            <ssd:ParameterValues>",
        f'              <ssv:ParameterSet version="1.0" name="{name}">',
        "                <ssv:Parameters>" if parameter_lines else "",
        *parameter_lines,
        "                </ssv:Parameters>" if parameter_lines else "",
        "              </ssv:ParameterSet>", "            </ssd:ParameterValues>",
        "          </ssd:ParameterBinding>", "        </ssd:ParameterBindings>",
        "      </ssd:Component>"])


def system_xml(name, values, stop_time):
    """The ``SystemStructure.ssd`` text of the loop with the parameter ``values``."""
    components = [_component_xml(c, f"resources/{c}.fmu", values[c]) for c in COMPONENTS]
    connections = [f'      <ssd:Connection startElement="{a}" startConnector="{ac}" '
                   f'endElement="{b}" endConnector="{bc}"/>' for a, ac, b, bc in CONNECTIONS]
    return "\n".join([
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<ssd:SystemStructureDescription version="1.0" name={quoteattr(name)}',
        '  generationTool="ris-cosim ssp"',
        '  xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"',
        '  xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"',
        '  xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">',
        '  <ssd:System name="loop" description="UE trajectory -> localizer -> controller -> '
        'RIS channel (delay line, cell model, received power)">',
        "    <ssd:Elements>", *components, "    </ssd:Elements>",
        "    <ssd:Connections>", *connections, "    </ssd:Connections>",
        "  </ssd:System>",
        f'  <ssd:DefaultExperiment startTime="0" stopTime="{stop_time!r}"/>',
        "</ssd:SystemStructureDescription>", ""])


def custom_lut(lut):
    """``lut`` if it is not the shipped table (the FMUs' own resources/lut.csv), else None."""
    if lut is None or lut.is_shipped():
        return None
    return lut


def write_system(folder, scenario, mode, t, p, fix_t, fix_y, localizer="replay", seed=0,
                 lut=None):
    """The loop of one realization (t, p, fix_t, fix_y of :func:`~.realization.draw`) as an
    unpacked SSP in ``folder`` (created); returns the ``.ssd`` path. ``lut``: a table to ship in
    the controller and channel FMUs (:func:`custom_lut`), None for their own."""
    cfg = scenario.config
    check_exportable(cfg, mode, localizer)
    folder = Path(folder)
    resources = folder / "resources"
    resources.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="ris-ssp-") as scratch:
        scratch = Path(scratch)
        write_table(scratch / "trajectory.csv", t, p)
        write_table(scratch / "fixes.csv", fix_t, fix_y)
        luts = {}
        if lut is not None:
            lut.save(scratch / "lut.csv", "the run's LUT")
            luts = {"lut.csv": scratch / "lut.csv"}
        _with_resources(plant_fmu_path("UETrajectory", 2), resources / "trajectory.fmu",
                        {"trajectory.csv": scratch / "trajectory.csv"})
        _with_resources(plant_fmu_path("Localizer", 2), resources / "localizer.fmu",
                        {"fixes.csv": scratch / "fixes.csv"} if localizer == "replay" else {})
        _with_resources(fmu_path(2), resources / "controller.fmu", luts)
        _with_resources(plant_fmu_path("RISChannel", 2), resources / "channel.fmu", luts)
    # past the run: the reference's last setting is read from the controller at t_(K+1)
    stop = (cfg.n_steps + max(OUTPUT_LAG_STEPS, CONTROLLER_LAG_STEPS)) * step_ns(cfg.T) / NS
    ssd = folder / "SystemStructure.ssd"
    ssd.write_text(system_xml(f"{scenario.name} {mode}",
                              parameters(cfg, mode, localizer, seed), stop), encoding="utf-8")
    return ssd


def write_archive(path, scenario, mode, t, p, fix_t, fix_y, **options):
    """:func:`write_system` packed as the SSP archive ``path`` (a zip file, ``.ssp``)."""
    with tempfile.TemporaryDirectory(prefix="ris-ssp-") as folder:
        write_system(folder, scenario, mode, t, p, fix_t, fix_y, **options)
        tmp = Path(str(path) + ".part")
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as archive:
            for file in sorted(Path(folder).rglob("*")):
                if file.is_file():
                    archive.write(file, file.relative_to(folder).as_posix())
        shutil.move(tmp, path)
    return Path(path)
