"""The run commands of ``ris-cosim`` (``run``, ``scenarios``, ``fmu``, ``bench``), one function
each, called by :mod:`.cli` with the parsed arguments; the study commands are in
:mod:`.study_commands`. Bad user input raises ValueError (one line, exit status 2)."""

import json
import sys
from contextlib import closing

from tqdm import tqdm

from ..physics.checks import check_choice, check_count
from .bench import run_benchmarks, table
from .files import check_targets, output_folder
from .fmu_info import describe
from .report import RUN_FILES, loss_table, write_all
from .run import ENGINES, check_schemes, simulate
from .scenarios import DEFAULT_PROFILE, RunConfig, available_scenarios, load_scenario

# the options of `ris-cosim run` that set a run parameter: attribute -> (RunConfig field, flag)
RUN_OPTIONS = {"sigma_n": ("sigma_n", "--sigma-n"), "td": ("t_d", "--td"),
               "td_hat": ("t_d_hat", "--td-hat"), "tm": ("T_M", "--tm"),
               "duration": ("duration", "--duration"), "seed": ("seed", "--seed"),
               "realizations": ("realizations", "--realizations")}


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


def run(args):
    """``ris-cosim run``: one scenario through the controller; the result files."""
    check_choice("engine", args.engine, tuple(ENGINES))
    modes = check_schemes(args.modes)
    given = {}
    for attribute, (field, flag) in RUN_OPTIONS.items():
        if getattr(args, attribute) is not None:       # the option's own name in any error
            given[field] = RunConfig.check_field(field, getattr(args, attribute), flag)
    scenario = load_scenario(args.scenario, profile=args.profile or DEFAULT_PROFILE,
                             reflection=args.reflection, power=args.power, **given)
    if args.fmi is not None and args.engine != "fmu":
        raise ValueError(f"--fmi applies to the fmu engine only, not to {args.engine}")
    options = {} if args.fmi is None else {"fmi_version": args.fmi}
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
    print(f"wrote {out / 'summary.json'}, {out / 'timeseries.csv'}, {out / 'power.png'}, "
          f"{out / 'trajectory.png'}")


def scenarios(_args):
    """``ris-cosim scenarios``: the shipped scenarios, one line each."""
    for name in available_scenarios():
        print(f"{name:<14} {load_scenario(name).description}")


def fmu(_args):
    """``ris-cosim fmu``: the built FMUs and their interface."""
    print(describe())


def bench(args):
    """``ris-cosim bench``: the benchmarks, as a table or JSON."""
    results = run_benchmarks(repeat=check_count("--repeat", args.repeat, 1000), quick=args.quick)
    print(json.dumps(results, indent=2) if args.json else table(results))
