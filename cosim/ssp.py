"""``ris-cosim ssp``: a scenario's closed loop as an SSP 1.0 system of FMUs (docs/ssp.md).

The archive holds ``SystemStructure.ssd`` and, under ``resources/``, the four FMUs of the loop,
FMI 2 (what libcosim runs): UETrajectory (the realization's true path in its resources),
Localizer (the realization's fixes in its resources for ``replay``; its own seeded noise for
``live``), the controller RISController and RISChannel (delay line, cell model, received power).
With K > 1 UEs (TDMA, K <= 4) each UE has a trajectory and a localizer (instances of one FMU
file each, every UE's table in its resources) and two instances of the Scheduler FMU pass the
receiving UE's position to the channel and name the UE of each setting to the controller
(docs/ssp.md, "Several UEs: TDMA"). The parameter values are bound in the ``.ssd``.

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

from ..controller.fmu import FMI2_K, FMI2_M, FMI2_N, fmu_path
from ..controller.kalman import KALMAN_MODES, current_options
from ..controller.observer import MODE_NUMBERS
from ..plant.fmu import plant_fmu_path
from ..plant.tables import write_table
from .engines.kalman_parameters import check_fmu_ladders, kalman_parameters

LOCALIZER_LAG_STEPS = 1     # trajectory -> localizer
CONTROLLER_LAG_STEPS = 2    # trajectory -> localizer -> controller
CHANNEL_DELAY_STEPS = 1     # the delay line is this much shorter than t_d
OUTPUT_LAG_STEPS = 1        # the power read at t_(k+1) is the reference's step k
SCHEDULER_LAG_STEPS = 1     # K > 1: trajectory -> scheduler -> channel, one step more
LOCALIZER_MODES = {"replay": 2, "live": 1}    # the Localizer FMU's mode numbers
POWER_NUMBERS = {"coherent": 1, "paper": 2}
REFLECTION_NUMBERS = {"ideal": 1, "varactor": 2}
NS = 1_000_000_000          # libcosim's time unit: integer nanoseconds


def step_ns(T):
    """The control period T (s) in integer nanoseconds; ValueError when it is not one."""
    ns = round(T * NS)
    if ns < 1 or abs(ns / NS - T) > 1e-12 * T:
        raise ValueError(f"the SSP's step T = {T:g} s is not a whole number of nanoseconds "
                         "(libcosim's time unit)")
    return ns


def output_lag_steps(K):
    """Steps between the reference's step k and the power read for it: one, and with K > 1
    one more for the scheduler on the way of the position."""
    return OUTPUT_LAG_STEPS + (SCHEDULER_LAG_STEPS if K > 1 else 0)


def timing(cfg):
    """The components' timing parameters for the run ``cfg`` (docs/ssp.md, "Timing"):
    {"lag": s, "t_d_hat": s, "horizon": s, "t_d": s}, and with K > 1 UEs the scheduler's
    "scheduler_lag": s. ValueError for options it cannot map."""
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
    out = {"lag": LOCALIZER_LAG_STEPS * T,
           "t_d_hat": cfg.t_d_hat - CONTROLLER_LAG_STEPS * T,
           "horizon": cfg.horizon + CONTROLLER_LAG_STEPS * T,
           "t_d": cfg.t_d - CHANNEL_DELAY_STEPS * T}
    if cfg.K > 1:
        # the position arrives a step later too, so the setting's delay line keeps all of t_d
        out["t_d"] = cfg.t_d - (CHANNEL_DELAY_STEPS - SCHEDULER_LAG_STEPS) * T
        out["scheduler_lag"] = SCHEDULER_LAG_STEPS * T
    return out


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
    if cfg.K > FMI2_K:
        raise ValueError(f"the SSP uses the FMI 2 FMUs (what libcosim runs), whose controller "
                         f"serves at most {FMI2_K} UEs; the run has K = {cfg.K}")
    if localizer == "live" and cfg.jitter:
        raise ValueError("the Localizer FMU has no timing jitter: use the replay localizer, "
                         "which plays the run's own fixes")
    if mode == "adaptive":
        check_fmu_ladders(current_options(), "use another engine than ssp")
    timing(cfg)


def parameters(cfg, mode, localizer, seed):
    """Every component's parameter values (name -> value) for the run ``cfg``; ``seed``: the
    Localizer's seed, or with K > 1 UEs the K localizers' seeds."""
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
    seeds = [seed] if np.ndim(seed) == 0 else list(seed)
    if len(seeds) != cfg.K:
        raise ValueError(f"{len(seeds)} localizer seed(s) for K = {cfg.K} UEs")
    out = {}
    for u, ue_seed in zip(ue_suffixes(cfg.K), seeds):
        out[f"trajectory{u}"] = {"lead": 0.0}
        out[f"localizer{u}"] = {"mode": LOCALIZER_MODES[localizer], "T_M": cfg.T_M,
                                "T": cfg.T, "sigma_n": cfg.sigma_n, "seed": int(ue_seed),
                                "dropout": cfg.dropout, "lag": tm["lag"]}
        if u:       # K > 1: the UEs share one FMU file, each its own table in its resources
            out[f"trajectory{u}"]["trajectory_file"] = f"trajectory{u}.csv"
            if localizer == "replay":
                out[f"localizer{u}"]["fix_file"] = f"fixes{u}.csv"
    out["controller"] = controller
    if cfg.K > 1:
        controller.update({"K": cfg.K, "slot": cfg.slot, "switch_ahead": cfg.switch_ahead})
        out["scheduler"] = {"K": cfg.K, "slot": cfg.slot, "lag": tm["scheduler_lag"]}
        # the controller's own schedule runs two steps ahead of the reference's (and serves the
        # UE of t_0 - 2 T + t_d_hat at the start): the BS names the UE of t - 2 T (+ t_d_hat)
        out["announcer"] = {"K": cfg.K, "slot": cfg.slot, "lag": tm["scheduler_lag"],
                            "lead": cfg.t_d_hat if cfg.switch_ahead else 0.0}
    out["channel"] = channel
    return out


def _vector(name, values):
    return {f"{name}[{i + 1}]": float(v) for i, v in enumerate(values)}


def _scalars(name, n):
    return [f"{name}[{i + 1}]" for i in range(n)]


CELLS = [f"V[{m + 1},{n + 1}]" for m in range(FMI2_M) for n in range(FMI2_N)]
FIX = _scalars("y", 3) + ["y_time"]
INTEGER_CONNECTORS = {("announcer", "ue"), ("controller", "ue")}
CHANNEL_OUTPUTS = ["P_r", "P_ideal", "loss"]


def ue_suffixes(K):
    """The UEs' component name suffixes: "" for one UE (trajectory, localizer), 1..K with TDMA
    (trajectory1, localizer1, ...)."""
    return [""] if K == 1 else [str(k) for k in range(1, K + 1)]


def components(K):
    """The system's component names in order; K > 1 adds two Scheduler FMUs: ``scheduler``
    (the receiving UE's position) and ``announcer`` (the UE each setting is for)."""
    ues = ue_suffixes(K)
    return ([f"trajectory{u}" for u in ues] + [f"localizer{u}" for u in ues] + ["controller"]
            + ([] if K == 1 else ["scheduler", "announcer"]) + ["channel"])


def fmu_name(component):
    """The FMU file (under resources/) a component is an instance of: the UEs share theirs."""
    return "scheduler" if component == "announcer" else component.rstrip("0123456789")


def connections(K):
    """(from component, its connector, to component, its connector), one per scalar. With K > 1
    the receiving UE's position reaches the channel through the scheduler, and the announcer
    names the controller's UE (docs/ssp.md, "Several UEs: TDMA")."""
    out = []
    for k, u in enumerate(ue_suffixes(K), start=1):
        fix = [f"y[{k},{i + 1}]" for i in range(3)] + [f"y_time[{k}]"]
        out += [(f"trajectory{u}", c, f"localizer{u}", c) for c in _scalars("p", 3)]
        out += [(f"trajectory{u}", c, "channel" if K == 1 else "scheduler",
                 c if K == 1 else f"p{k}[{i + 1}]") for i, c in enumerate(_scalars("p", 3))]
        out += [(f"localizer{u}", c, "controller", d) for c, d in zip(FIX, fix)]
    if K > 1:
        out += [("scheduler", c, "channel", c) for c in _scalars("p", 3)]
        out.append(("announcer", "ue", "controller", "ue"))
    return out + [("controller", c, "channel", c) for c in _scalars("r_hat", 3) + CELLS]


# the one-UE system's connections (the controller's inputs of UE 1: it has those of FMI2_K UEs)
CONNECTIONS = connections(1)


def connectors(K):
    """Component -> its (connector, kind) in order: the ends of its connections and the
    channel's outputs."""
    out = {c: [] for c in components(K)}
    for a, ac, b, bc in connections(K):
        for name, connector, kind in ((b, bc, "input"), (a, ac, "output")):
            if (connector, kind) not in out[name]:
                out[name].append((connector, kind))
    out["channel"] += [(c, "output") for c in CHANNEL_OUTPUTS]
    return out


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


def _component_xml(name, source, values, ports):
    lines = [f'          <ssd:Connector name="{c}" kind="{kind}">'
             f'<ssc:{"Integer" if (name, c) in INTEGER_CONNECTORS else "Real"}/></ssd:Connector>'
             for c, kind in sorted(ports, key=lambda port: port[1] == "output")]
    parameter_lines = [f'                <ssv:Parameter name="{p}">{_value_xml(v)}</ssv:Parameter>'
                       for p, v in values.items()]
    return "\n".join([
        f'      <ssd:Component name="{name}" type="application/x-fmu-sharedlibrary" '
        f'source="{source}">',
        "        <ssd:Connectors>", *lines, "        </ssd:Connectors>",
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
    """The ``SystemStructure.ssd`` text of the loop with the parameter ``values`` (of
    :func:`parameters`: they name the components, so the UEs)."""
    K = sum(name.startswith("trajectory") for name in values)
    ports = connectors(K)
    elements = [_component_xml(c, f"resources/{fmu_name(c)}.fmu", values[c], ports[c])
                for c in components(K)]
    links = [f'      <ssd:Connection startElement="{a}" startConnector="{ac}" '
             f'endElement="{b}" endConnector="{bc}"/>' for a, ac, b, bc in connections(K)]
    return "\n".join([
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<ssd:SystemStructureDescription version="1.0" name={quoteattr(name)}',
        '  generationTool="ris-cosim ssp"',
        '  xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"',
        '  xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"',
        '  xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">',
        '  <ssd:System name="loop" description="UE trajectory -> localizer -> controller -> '
        'RIS channel (delay line, cell model, received power)">',
        "    <ssd:Elements>", *elements, "    </ssd:Elements>",
        "    <ssd:Connections>", *links, "    </ssd:Connections>",
        "  </ssd:System>",
        f'  <ssd:DefaultExperiment startTime="0" stopTime="{stop_time!r}"/>',
        "</ssd:SystemStructureDescription>", ""])


def custom_lut(lut):
    """``lut`` if it is not the shipped table (the FMUs' own resources/lut.csv), else None."""
    if lut is None or lut.is_shipped():
        return None
    return lut


def write_system(folder, scenario, mode, drawn, localizer="replay", seed=0, lut=None):
    """The loop of one realization (``drawn``, a :class:`~.realization.UEDraw`: every UE's
    path and fixes) as an unpacked SSP in ``folder`` (created); returns the ``.ssd`` path.
    ``seed``: the Localizer's seed (with K > 1 UEs: one per UE); ``lut``: a table to ship in
    the controller and channel FMUs (:func:`custom_lut`), None for their own."""
    cfg = scenario.config
    check_exportable(cfg, mode, localizer)
    values = parameters(cfg, mode, localizer, seed)
    folder = Path(folder)
    resources = folder / "resources"
    resources.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="ris-ssp-") as scratch:
        scratch = Path(scratch)
        luts = {}
        if lut is not None:
            lut.save(scratch / "lut.csv", "the run's LUT")
            luts = {"lut.csv": scratch / "lut.csv"}
        # one FMU file per model (a master may unpack an FMU once per GUID): the UEs' tables
        # side by side in its resources, trajectory.csv for one UE, trajectory<k>.csv for K
        tables, fixes = {}, {}
        for u, path, (fix_t, fix_y) in zip(ue_suffixes(cfg.K), drawn.paths, drawn.fixes):
            tables[f"trajectory{u}.csv"] = scratch / f"trajectory{u}.csv"
            fixes[f"fixes{u}.csv"] = scratch / f"fixes{u}.csv"
            write_table(tables[f"trajectory{u}.csv"], drawn.t, path)
            write_table(fixes[f"fixes{u}.csv"], fix_t, fix_y)
        _with_resources(plant_fmu_path("UETrajectory", 2), resources / "trajectory.fmu", tables)
        _with_resources(plant_fmu_path("Localizer", 2), resources / "localizer.fmu",
                        fixes if localizer == "replay" else {})
        _with_resources(fmu_path(2), resources / "controller.fmu", luts)
        if cfg.K > 1:
            shutil.copyfile(plant_fmu_path("Scheduler", 2), resources / "scheduler.fmu")
        _with_resources(plant_fmu_path("RISChannel", 2), resources / "channel.fmu", luts)
    # past the run: the reference's last setting is read from the controller at t_(K+1)
    lag = max(output_lag_steps(cfg.K), CONTROLLER_LAG_STEPS)
    stop = (cfg.n_steps + lag) * step_ns(cfg.T) / NS
    ssd = folder / "SystemStructure.ssd"
    ssd.write_text(system_xml(f"{scenario.name} {mode}", values, stop), encoding="utf-8")
    return ssd


def write_archive(path, scenario, mode, drawn, **options):
    """:func:`write_system` packed as the SSP archive ``path`` (a zip file, ``.ssp``)."""
    with tempfile.TemporaryDirectory(prefix="ris-ssp-") as folder:
        write_system(folder, scenario, mode, drawn, **options)
        tmp = Path(str(path) + ".part")
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as archive:
            for file in sorted(Path(folder).rglob("*")):
                if file.is_file():
                    archive.write(file, file.relative_to(folder).as_posix())
        shutil.move(tmp, path)
    return Path(path)
