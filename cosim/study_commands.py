"""The study commands of ``ris-cosim`` (``sweep``, ``delay-analysis``, ``report``), one function
each, called by :mod:`.cli` with the parsed arguments. Bad user input raises ValueError (one
line, exit status 2)."""

import sys
from pathlib import Path

from ..physics import constants as k
from ..physics.checks import check_choice, check_count, check_positive
from .delay_analysis import run_analysis, table_markdown
from .files import output_folder
from .results_report import run_report
from .run import ENGINES
from .scenarios import MAX_TIME, RunConfig
from .sweep.execute import run_sweep
from .sweep.store import summary_table
from .sweep.study import MAX_POINTS, available_studies, load_study

QUICK_REPORT_DIR = Path("out") / "results-quick"
FULL_REPORT_DIR = Path("out") / "results"    # the committed docs/results only by --out


def _max_points(args):
    """``--max-points`` (default :data:`MAX_POINTS`), checked."""
    value = args.max_points
    return MAX_POINTS if value is None else check_count("--max-points", value)


def sweep(args):
    """``ris-cosim sweep``: run (or resume) a study; ``list`` lists them."""
    check_choice("engine", args.engine, tuple(ENGINES))
    check_count("--workers", args.workers)
    if args.study == "list":
        for name in available_studies():
            study = load_study(name)
            print(f"{name:<14} {study.figure:<14} {study.description}")
        return
    max_points = _max_points(args)
    study = load_study(args.study, quick=args.quick, max_points=max_points)
    out = Path(args.out) if args.out else Path("out") / "studies" / study.name
    result = run_sweep(study, out, engine=args.engine, workers=args.workers,
                       scheduler=args.scheduler, progress=not args.no_progress,
                       force=args.force)
    print(f"{study.name} ({study.figure or 'study'}, engine {args.engine}): "
          f"{len(result.records)} points ({result.ran} run, {result.skipped} reused) "
          f"in {result.wall_s:.1f} s")
    print(f"loss vs ideal (dB, {study.plot.get('window', 'whole')} window):")
    print(summary_table(study, result.records))
    print(f"wrote {result.files['csv']}, {result.files['json']}, {result.files['plot']} "
          f"(points in {out / 'points.jsonl'})")


def delay_analysis(args):
    """``ris-cosim delay-analysis``: the predictors as filters, figures and table."""
    args.tm = k.T_M if args.tm is None else args.tm
    args.td = k.T_D if args.td is None else args.td
    for flag, value in (("--tm", args.tm), ("--td", args.td)):
        check_positive(flag, value, "s", maximum=MAX_TIME)
    for s in args.sigma_n:
        RunConfig.check_field("sigma_n", s, "--sigma-n")
    with output_folder(args.out) as out:
        result = run_analysis(out, T_M=args.tm, t_d=args.td, sigma_values=tuple(args.sigma_n))
    print(table_markdown(result["rows"]))
    print(f"wrote {', '.join(str(p) for p in result['figures'])}, {result['table_csv']}, "
          f"{result['table_md']}")


def report(args):
    """``ris-cosim report``: every study and the delay analysis -> the results report."""
    check_choice("engine", args.engine, tuple(ENGINES))
    check_count("--workers", args.workers)
    studies = None
    if args.studies:
        studies = [s.strip() for s in args.studies.split(",") if s.strip()]
        unknown = [s for s in studies if s not in available_studies()]
        if unknown:
            raise ValueError(f"unknown study {', '.join(unknown)}; available: "
                             f"{', '.join(available_studies())}")
    out = args.out or (QUICK_REPORT_DIR if args.quick else FULL_REPORT_DIR)
    path = run_report(out, quick=args.quick, engine=args.engine, workers=args.workers,
                      scheduler=args.scheduler, studies=studies, progress=not args.no_progress,
                      force=args.force, max_points=_max_points(args))
    print(f"wrote {path} (results in {out})", file=sys.stdout)
