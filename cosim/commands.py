"""The run commands of ``ris-cosim`` (``run``, ``scenarios``, ``fmu``, ``bench``), one function
each, called by :mod:`.cli` with the parsed arguments; the study commands are in
:mod:`.study_commands`. Bad user input raises ValueError (one line, exit status 2)."""

import json
import sys
from pathlib import Path

from tqdm import tqdm

from ..physics.checks import check_choice
from .bench import run_benchmarks, table
from .fmu_info import describe
from .report import loss_table, write_all
from .run import ENGINES, check_schemes, simulate
from .scenarios import DEFAULT_PROFILE, available_scenarios, load_scenario


def _progress(total):
    bar = tqdm(total=total, unit="run", desc="realisations", disable=total < 2, file=sys.stderr)

    def update(done, _total):
        bar.update(done - bar.n)
        if done == _total:
            bar.close()
    return update


def run(args):
    """``ris-cosim run``: one scenario through the controller; the result files."""
    check_choice("engine", args.engine, tuple(ENGINES))
    modes = check_schemes(args.modes)
    scenario = load_scenario(args.scenario, profile=args.profile or DEFAULT_PROFILE,
                             sigma_n=args.sigma_n, t_d=args.td,
                             t_d_hat=args.td_hat, T_M=args.tm, duration=args.duration,
                             reflection=args.reflection, power=args.power, seed=args.seed,
                             realizations=args.realizations)
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise ValueError(f"cannot write to output folder {out}: {exc.strerror}") from None
    options = {} if args.fmi is None else {"fmi_version": args.fmi}
    result = simulate(scenario, modes, args.engine, progress=_progress(
        scenario.config.realizations), **options)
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
    results = run_benchmarks(repeat=args.repeat, quick=args.quick)
    print(json.dumps(results, indent=2) if args.json else table(results))
