"""The study commands of ``ris-cosim``: ``sweep``, ``delay-analysis`` and ``report``.

:func:`add_commands` adds them to the CLI's subparsers; each sets ``func`` to a function of the
parsed arguments. Bad user input raises ValueError (printed as one line, exit status 2).
"""

import argparse
import sys
from pathlib import Path

from ..physics import constants as k
from ..physics.checks import check_count, check_positive
from .delay_analysis import run_analysis, table_markdown
from .results_report import run_report
from .run import ENGINES
from .sweep.execute import run_sweep
from .sweep.store import summary_table
from .sweep.study import available_studies, load_study


def _positive_int(text):
    try:
        return check_count("the value", int(text))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}") from None


def add_commands(subparsers):
    """Add ``sweep``, ``delay-analysis`` and ``report`` to an argparse subparsers object."""
    sweep = subparsers.add_parser("sweep", help="run a study (a grid of runs) and plot it")
    sweep.add_argument("study", help="shipped study name (see docs/studies.md) or .json file; "
                                     "'list' lists them")
    sweep.add_argument("--engine", default="reference", choices=list(ENGINES))
    sweep.add_argument("--out", help="output folder (default out/studies/STUDY)")
    sweep.add_argument("--workers", type=_positive_int, default=2,
                       help="local worker processes (default 2; 1 runs in this process)")
    sweep.add_argument("--scheduler", help="address of a running Dask scheduler, e.g. "
                                           "tcp://10.0.0.5:8786 (instead of local workers)")
    sweep.add_argument("--quick", action="store_true",
                       help="the study's reduced variant (few points and realisations)")
    sweep.add_argument("--no-progress", action="store_true", help="no progress bar")
    sweep.set_defaults(func=_sweep)

    delay = subparsers.add_parser("delay-analysis",
                                  help="frequency response and noise gain of the predictors")
    delay.add_argument("--out", default="out/delay-analysis", help="output folder")
    delay.add_argument("--tm", type=float, default=k.T_M, help="localizer period T_M, s")
    delay.add_argument("--td", type=float, default=k.T_D, help="control delay t_d, s")
    delay.add_argument("--sigma-n", type=float, nargs="+", default=[0.1, 1.0],
                       help="noise levels (m) of the steady-state Kalman filters")
    delay.set_defaults(func=_delay_analysis)

    report = subparsers.add_parser("report", help="run every study and write the results report")
    report.add_argument("--out", default="docs/results",
                        help="folder of the studies' results; the report is OUT.md")
    report.add_argument("--quick", action="store_true", help="reduced studies (for a smoke test)")
    report.add_argument("--engine", default="reference", choices=list(ENGINES))
    report.add_argument("--workers", type=_positive_int, default=2)
    report.add_argument("--scheduler", help="address of a running Dask scheduler")
    report.add_argument("--studies", help="comma list of studies (default: all)")
    report.add_argument("--no-progress", action="store_true", help="no progress bar")
    report.set_defaults(func=_report)
    return subparsers


def _sweep(args):
    if args.study == "list":
        for name in available_studies():
            study = load_study(name)
            print(f"{name:<14} {study.figure:<14} {study.description}")
        return
    study = load_study(args.study, quick=args.quick)
    out = Path(args.out) if args.out else Path("out") / "studies" / study.name
    result = run_sweep(study, out, engine=args.engine, workers=args.workers,
                       scheduler=args.scheduler, progress=not args.no_progress)
    print(f"{study.name} ({study.figure or 'study'}, engine {args.engine}): "
          f"{len(result.records)} points ({result.ran} run, {result.skipped} reused) "
          f"in {result.wall_s:.1f} s")
    print(f"loss vs ideal (dB, {study.plot.get('window', 'whole')} window):")
    print(summary_table(study, result.records))
    print(f"wrote {result.files['csv']}, {result.files['json']}, {result.files['plot']} "
          f"(points in {out / 'points.jsonl'})")


def _delay_analysis(args):
    check_positive("--tm", args.tm, "s")
    check_positive("--td", args.td, "s")
    for s in args.sigma_n:
        check_positive("--sigma-n", s, "m", allow_zero=True)
    result = run_analysis(args.out, T_M=args.tm, t_d=args.td, sigma_values=tuple(args.sigma_n))
    print(table_markdown(result["rows"]))
    print(f"wrote {', '.join(str(p) for p in result['figures'])}, {result['table_csv']}, "
          f"{result['table_md']}")


def _report(args):
    studies = None
    if args.studies:
        studies = [s.strip() for s in args.studies.split(",") if s.strip()]
        unknown = [s for s in studies if s not in available_studies()]
        if unknown:
            raise ValueError(f"unknown study {', '.join(unknown)}; available: "
                             f"{', '.join(available_studies())}")
    path = run_report(args.out, quick=args.quick, engine=args.engine, workers=args.workers,
                      scheduler=args.scheduler, studies=studies, progress=not args.no_progress)
    print(f"wrote {path} (results in {args.out})", file=sys.stdout)
