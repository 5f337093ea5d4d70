"""The run commands of ``ris-cosim`` (``run``, ``scenarios``, ``fmu``, ``bench``, ``lut``), one
function each, called by :mod:`.cli` with the parsed arguments; the study commands are in
:mod:`.study_commands`. Bad user input raises ValueError (one line, exit status 2)."""

import dataclasses
import json
import sys
from contextlib import closing
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ..controller.lut import PhaseLUT
from ..physics.cell import reflection_coefficient
from ..physics.checks import check_choice, check_count
from ..physics.constants import NOISE_DBM
from .bench import run_benchmarks, table
from .files import check_targets, output_folder
from .engines.ssp import localizer_seeds
from .fmu_info import describe
from .realization import draw_ues, realization_seeds
from .report import RUN_FILES, loss_table, rate_table, write_all
from .run import ENGINES, check_schemes, simulate
from .scenarios import DEFAULT_PROFILE, RunConfig, available_scenarios, load_scenario
from .ssp import check_exportable, output_lag_steps, timing, write_archive

# the options of `ris-cosim run` that set a run parameter: attribute -> (RunConfig field, flag)
RUN_OPTIONS = {"sigma_n": ("sigma_n", "--sigma-n"), "td": ("t_d", "--td"),
               "td_hat": ("t_d_hat", "--td-hat"), "tm": ("T_M", "--tm"),
               "duration": ("duration", "--duration"), "seed": ("seed", "--seed"),
               "realizations": ("realizations", "--realizations"), "ues": ("K", "--ues"),
               "slot": ("slot", "--slot"), "bits": ("bits", "--bits")}


class _Progress:
    """Progress of the realisations as a callback ``(done, total)``: the bar appears with the
    first finished realisation (a run refused before it starts shows none) and is closed by
    :meth:`close`, also when the run fails, so that an error line starts a line of its own."""

    def __init__(self, total):
        self.total, self.bar = total, None

    def __call__(self, done, _total):
        if self.bar is None:
            self.bar = tqdm(total=self.total, unit="run", desc="realisations",
                            disable=self.total < 2, file=sys.stderr)
        self.bar.update(done - self.bar.n)

    def close(self):
        if self.bar is not None:
            self.bar.close()


def _scenario(args):
    """The scenario of the run options (``run`` and ``ssp``)."""
    given = {}
    for attribute, (field, flag) in RUN_OPTIONS.items():
        if getattr(args, attribute, None) is not None:   # the option's own name in any error
            given[field] = RunConfig.check_field(field, getattr(args, attribute), flag)
    if getattr(args, "switch", None) is not None:
        given["switch_ahead"] = args.switch == "ahead"
    return load_scenario(args.scenario, profile=args.profile or DEFAULT_PROFILE,
                         reflection=args.reflection, power=args.power, **given)


def run(args):
    """``ris-cosim run``: one scenario through the controller; the result files."""
    check_choice("engine", args.engine, tuple(ENGINES))
    modes = check_schemes(args.modes)
    scenario = _scenario(args)
    if args.fmi is not None and args.engine != "fmu":
        raise ValueError(f"--fmi applies to the fmu engine only, not to {args.engine}")
    if args.localizer is not None and args.engine != "ssp":
        raise ValueError(f"--localizer applies to the ssp engine only, not to {args.engine}")
    options = {} if args.fmi is None else {"fmi_version": args.fmi}
    if args.localizer is not None:
        options["localizer"] = args.localizer
    with output_folder(args.out) as out, closing(_Progress(scenario.config.realizations)) as bar:
        check_targets(out / name for name in RUN_FILES)      # before the run, not after it
        result = simulate(scenario, modes, args.engine, progress=bar, **options)
        bar.close()
        write_all(result, out)
    print(f"{scenario.name} ({scenario.profile}, engine {result.engine}"
          f"{', FMI ' + str(result.extra['fmi']) if 'fmi' in result.extra else ''}): "
          f"{scenario.config.n_steps} steps x {scenario.config.realizations} realisation(s) "
          f"in {result.wall_s:.2f} s")
    python = [m for m, e in result.extra["engines"].items() if e == "python"]
    if "fmi" in result.extra and python:
        print(f"note: the FMU has no mode {', '.join(python)}; ran in the Python controller")
    print("loss vs ideal (dB):")
    print(loss_table(result))
    rates = rate_table(result)
    if rates:
        print(f"spectral efficiency log2(1 + P / N), N = {NOISE_DBM:.2f} dBm (bit/s/Hz; whole: "
              "the sum rate):")
        print(rates)
    print(f"wrote {out / 'summary.json'}, {out / 'timeseries.csv'}, {out / 'power.png'}, "
          f"{out / 'trajectory.png'}")


def ssp(args):
    """``ris-cosim ssp``: the scenario's loop as an SSP archive (docs/ssp.md)."""
    scenario = _scenario(args)
    cfg = scenario.config
    localizer = args.localizer or "replay"
    check_exportable(cfg, args.mode, localizer)
    r = args.realization
    if r < 0:
        raise ValueError(f"--realization must be an integer >= 0, got {r}")
    seeds = realization_seeds(dataclasses.replace(cfg, realizations=r + 1))[r]
    drawn = draw_ues(scenario, seeds)        # live: the Localizers draw their own fixes
    path = Path(args.out)
    if path.suffix != ".ssp":
        raise ValueError(f"--out must name an .ssp file, got {args.out}")
    check_targets([path])
    write_archive(path, scenario, args.mode, drawn, localizer=localizer,
                  seed=localizer_seeds(seeds, cfg.K), lut=None)
    tm = timing(cfg)
    print(f"wrote {path}: {scenario.name} ({scenario.profile}), mode {args.mode}, realization "
          f"{r}, localizer {localizer}, {cfg.n_steps} steps of {cfg.T:g} s"
          + (f", {cfg.K} UEs (TDMA, slot {cfg.slot:g} s)" if cfg.K > 1 else ""))
    print(f"timing mapped for a fixed-step master (docs/ssp.md): localizer lag {tm['lag']:g} s, "
          f"controller t_d_hat {tm['t_d_hat']:g} s and horizon {tm['horizon']:g} s, channel "
          f"t_d {tm['t_d']:g} s; P_r read at t_(k+{output_lag_steps(cfg.K)}) is step k")


def scenarios(_args):
    """``ris-cosim scenarios``: the shipped scenarios, one line each."""
    for name in available_scenarios():
        print(f"{name:<14} {load_scenario(name).description}")


def fmu(_args):
    """``ris-cosim fmu``: the built FMUs and their interface."""
    print(describe())


def bench(args):
    """``ris-cosim bench``: the benchmarks, as a table or JSON."""
    results = run_benchmarks(repeat=check_count("--repeat", args.repeat, 1000), quick=args.quick,
                             report=args.report)
    print(json.dumps(results, indent=2) if args.json else table(results))


def lut(args):
    """``ris-cosim lut``: a LUT file of 2^B voltage states (or the continuous table) from the
    cell model, for the FMU's ``lut_file``; prints the states."""
    path = Path(args.out)
    check_targets([path])
    table = PhaseLUT.quantised(args.bits)
    kind = "continuous" if args.bits is None else f"{args.bits}-bit"
    try:
        table.save(path, f"{kind} table written by `ris-cosim lut` from the SMV1705 cell model "
                         "(docs/physics.md section 3)")
    except OSError as exc:
        raise ValueError(f"cannot write {path}: {exc.strerror or exc}") from None
    states = table.states
    print(f"{kind} LUT: {table.bins} bins, {len(states)} distinct voltages")
    if args.bits is not None:
        gamma = reflection_coefficient(states)
        print("  voltage_V   phase_deg   |Gamma|")
        for v, g in zip(states, gamma):
            print(f"  {v:9.3f}  {np.degrees(np.angle(g)):10.2f}  {abs(g):8.3f}")
    print(f"wrote {path}")
