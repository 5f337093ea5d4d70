"""``ris-cosim``: run scenarios through the controller, list scenarios, show the FMUs.

Errors in what the user gave (unknown scenario, bad option values, unreadable files) print one
line ``ris-cosim: error: ...`` and exit with status 2, without a traceback.
"""

import argparse
import json
import os
import sys
from pathlib import Path

from tqdm import tqdm

from .bench import run_benchmarks, table
from .cli_studies import add_commands
from .fmu_info import describe
from .report import loss_table, write_all
from .run import ENGINES, SCHEMES, check_schemes, simulate
from .scenarios import DEFAULT_PROFILE, available_scenarios, load_profiles, load_scenario


class UsageError(Exception):
    """A problem with the user's input: reported in one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(message)


def _modes(text):
    modes = [m.strip() for m in text.split(",") if m.strip()]
    if not modes:
        raise argparse.ArgumentTypeError(f"no mode given in {text!r}")
    try:
        check_schemes(modes)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return modes


def _parser():
    p = _Parser(prog="ris-cosim", description="Predictive RIS beamforming co-simulation")
    sub = p.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="co-simulate one scenario and write results")
    run.add_argument("scenario", help="shipped scenario name (see `ris-cosim scenarios`) or .json file")
    run.add_argument("--profile", default=DEFAULT_PROFILE, choices=sorted(load_profiles()))
    run.add_argument("--modes", type=_modes, default=list(SCHEMES), help="comma list, e.g. ideal,naive,ops,opa")
    run.add_argument("--engine", default="fmu", choices=list(ENGINES),
                     help="fmu: the controller FMU via fmpy (default); reference: the Python "
                          "closed loop, vectorised; batch: the same, organised for throughput; "
                          "blocks: the FMU engine's loop with the Python controller")
    run.add_argument("--fmi", type=int, choices=[2, 3],
                     help="FMI version of the controller FMU (fmu engine; default 2)")
    run.add_argument("--sigma-n", type=float, help="localizer noise std, m")
    run.add_argument("--td", type=float, help="control delay t_d, s")
    run.add_argument("--td-hat", type=float, help="estimated control delay, s (default t_d)")
    run.add_argument("--tm", type=float, help="localizer period T_M, s")
    run.add_argument("--duration", type=float, help="simulated time, s")
    run.add_argument("--reflection", choices=["ideal", "varactor"])
    run.add_argument("--power", choices=["coherent", "paper"])
    run.add_argument("--seed", type=int)
    run.add_argument("--realizations", type=int)
    run.add_argument("--out", default="out", help="output folder (default ./out)")
    sub.add_parser("scenarios", help="list the shipped scenarios")
    sub.add_parser("fmu", help="paths, versions and interface of the built controller FMUs")
    bench = sub.add_parser("bench", help="measure FMU step cost, the peer baseline, run times")
    bench.add_argument("--json", action="store_true", help="print the results as JSON")
    bench.add_argument("--quick", action="store_true", help="short runs (a smoke test)")
    bench.add_argument("--repeat", type=int, default=5)
    add_commands(sub)               # sweep, delay-analysis, report
    return p


def _progress(total):
    bar = tqdm(total=total, unit="run", desc="realisations", disable=total < 2, file=sys.stderr)

    def update(done, _total):
        bar.update(done - bar.n)
        if done == _total:
            bar.close()
    return update


def _run(args):
    scenario = load_scenario(args.scenario, profile=args.profile, sigma_n=args.sigma_n, t_d=args.td,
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
        raise UsageError(f"cannot write to output folder {out}: {exc.strerror}") from None
    options = {} if args.fmi is None else {"fmi_version": args.fmi}
    result = simulate(scenario, args.modes, args.engine, progress=_progress(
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


def _scenarios(_args):
    for name in available_scenarios():
        print(f"{name:<14} {load_scenario(name).description}")


def _fmu(_args):
    print(describe())


def _bench(args):
    results = run_benchmarks(repeat=args.repeat, quick=args.quick)
    print(json.dumps(results, indent=2) if args.json else table(results))


def main(argv=None):
    """Entry point; returns the exit status."""
    try:
        args = _parser().parse_args(argv)
        commands = {"run": _run, "scenarios": _scenarios, "fmu": _fmu, "bench": _bench}
        commands.get(args.command, getattr(args, "func", None))(args)
    except (UsageError, ValueError, FileNotFoundError) as exc:
        print(f"ris-cosim: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("ris-cosim: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:         # output piped into e.g. `head`: stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
