"""``ris-cosim``: run scenarios through the controller, studies, reports, benchmarks.

This module only parses the command line; the commands are in :mod:`.commands` and
:mod:`.study_commands`, imported when one runs, so that ``ris-cosim --help`` and a usage error
load nothing of the model and each command only what it uses. Values are
validated where they are used (one validator per kind, with the unit in the message).

Errors in what the user gave (unknown scenario, bad option values, unreadable files) print one
line ``ris-cosim: error: ...`` and exit with status 2, without a traceback; so do errors of the
machine (a full disk, too little memory). Warnings print one line ``ris-cosim: warning: ...``.
Ctrl-C and SIGTERM stop a command cleanly (its temporary files and folders are removed): status
130 and 143.
"""

import argparse
import gc
import importlib
import os
import select
import signal
import sys
import warnings

STUDY_COMMANDS = ("sweep", "delay-analysis", "report")
ENGINE_HELP = ("fmu: the controller FMU via fmpy; reference: the Python closed loop, "
               "vectorised; batch: the same, organised for throughput; blocks: the fmu engine's "
               "loop with the Python controller; ssp: the loop as an SSP of FMUs run by libcosim")


class UsageError(Exception):
    """A problem with the command line: reported in one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(message)


def _modes(text):
    modes = [m.strip() for m in text.split(",") if m.strip()]
    if not modes:
        raise argparse.ArgumentTypeError(f"no mode given in {text!r}")
    return modes


def _bits(text):
    """``--bits``: 1..4 or 'continuous' (None); the range is checked again by PhaseLUT."""
    if text.strip().lower() == "continuous":
        return None
    try:
        bits = int(text)
    except ValueError:
        bits = 0
    if not 1 <= bits <= 4:
        raise argparse.ArgumentTypeError(f"expected 1, 2, 3, 4 or continuous, got {text!r}")
    return bits


def _run_bits(text):
    """``run --bits``: 1..4 or 'continuous' (RunConfig.bits)."""
    return _bits(text) or "continuous"


def _run_options(command):
    """The scenario and its run options, shared by ``run`` and ``ssp``."""
    command.add_argument("scenario", help="shipped scenario name (see `ris-cosim scenarios`) or "
                                          ".json file")
    command.add_argument("--profile",
                         help="as-printed (default) or paper-fit (docs/physics.md 9)")
    command.add_argument("--sigma-n", type=float, help="localizer noise std, m")
    command.add_argument("--td", type=float, help="control delay t_d, s")
    command.add_argument("--td-hat", type=float, help="estimated control delay, s (default t_d)")
    command.add_argument("--tm", type=float, help="localizer period T_M, s")
    command.add_argument("--duration", type=float, help="simulated time, s")
    command.add_argument("--reflection", choices=["ideal", "varactor"])
    command.add_argument("--power", choices=["coherent", "paper"])
    command.add_argument("--seed", type=int)
    command.add_argument("--ues", type=int, help="TDMA: number of UEs K served in turn (a "
                                                 "scenario's ues in turn, or copies of its UE)")
    command.add_argument("--slot", type=float, help="TDMA: round-robin slot length, s")
    command.add_argument("--switch", choices=["ahead", "now"],
                         help="TDMA: set the beam for the UE scheduled at t + t_d_hat (ahead, "
                              "default) or at t (now: the naive switch)")
    command.add_argument("--localizer", choices=["replay", "live"],
                         help="ssp: the Localizer FMU replays the run's fixes (default) or draws "
                              "its own seeded noise")


def _run_parser(sub):
    run = sub.add_parser("run", help="co-simulate one scenario and write results")
    _run_options(run)
    run.add_argument("--modes", type=_modes, default=["ideal", "naive", "ops", "opa"],
                     help="comma list, e.g. ideal,naive,ops,opa (also kf-cv, kf-ca, imm, "
                          "adaptive)")
    run.add_argument("--engine", default="fmu", help=ENGINE_HELP + " (default fmu)")
    run.add_argument("--fmi", type=int, choices=[2, 3],
                     help="FMI version of the controller FMU (fmu engine; default 2)")
    run.add_argument("--realizations", type=int)
    run.add_argument("--bits", type=_run_bits,
                     help="RIS phase resolution, 1..4 or continuous: every scheme quantised, "
                          "the losses against the continuous-phase ideal, and ideal-q "
                          "(docs/physics.md 3)")
    run.add_argument("--out", default="out", help="output folder (default ./out)")

    ssp = sub.add_parser("ssp", help="write a scenario's closed loop as an SSP archive of FMUs "
                                     "(docs/ssp.md)")
    _run_options(ssp)
    ssp.add_argument("--mode", default="opa",
                     help="controller mode (default opa; naive, ops, kf-cv, kf-ca, imm, adaptive)")
    ssp.add_argument("--realization", type=int, default=0,
                     help="which realization's trajectory and fixes (default 0)")
    ssp.add_argument("--out", required=True, help="the archive to write, FILE.ssp")


def _study_parsers(sub):
    sweep = sub.add_parser("sweep", help="run a study (a grid of runs) and plot it")
    sweep.add_argument("study", help="shipped study name (see docs/studies.md) or .json file; "
                                     "'list' lists them")
    sweep.add_argument("--engine", default="reference", help=ENGINE_HELP + " (default reference)")
    sweep.add_argument("--out", help="output folder (default out/studies/STUDY)")
    sweep.add_argument("--workers", type=int, default=2,
                       help="local worker processes (default 2; 1 runs in this process)")
    sweep.add_argument("--scheduler", help="address of a running Dask scheduler, e.g. "
                                           "tcp://10.0.0.5:8786 (instead of local workers)")
    sweep.add_argument("--quick", action="store_true",
                       help="the study's reduced variant (few points and realizations)")
    sweep.add_argument("--no-progress", action="store_true", help="no progress bar")
    sweep.add_argument("--force", action="store_true",
                       help="replace the results of a full sweep of another study or engine, or "
                            "of a full sweep by a --quick one (the stored points stay)")
    sweep.add_argument("--max-points", type=int, help="largest grid run (default 10000)")

    delay = sub.add_parser("delay-analysis",
                           help="frequency response and noise gain of the predictors")
    delay.add_argument("--out", default="out/delay-analysis", help="output folder")
    delay.add_argument("--tm", type=float, help="localizer period T_M, s (default the paper's)")
    delay.add_argument("--td", type=float, help="control delay t_d, s (default the paper's)")
    delay.add_argument("--sigma-n", type=float, nargs="+", default=[0.1, 1.0],
                       help="noise levels (m) of the steady-state Kalman filters")

    report = sub.add_parser("report", help="run every study and write the results report")
    report.add_argument("--out", help="folder of the studies' results; the report is OUT.md "
                                      "(default out/results; out/results-quick with --quick; "
                                      "--out docs/results refreshes the committed report)")
    report.add_argument("--quick", action="store_true", help="reduced studies (for a smoke test)")
    report.add_argument("--engine", default="reference", help=ENGINE_HELP + " (default reference)")
    report.add_argument("--workers", type=int, default=2)
    report.add_argument("--scheduler", help="address of a running Dask scheduler")
    report.add_argument("--studies", help="comma list of studies (default: all)")
    report.add_argument("--no-progress", action="store_true", help="no progress bar")
    report.add_argument("--force", action="store_true",
                        help="replace a full report by a --quick one, one of another engine, or "
                             "one of fewer studies")
    report.add_argument("--max-points", type=int, help="largest study grid run (default 10000)")


def parser():
    """The argument parser of ``ris-cosim`` (errors raise :class:`UsageError`)."""
    p = _Parser(prog="ris-cosim", description="Predictive RIS beamforming co-simulation")
    sub = p.add_subparsers(dest="command", required=True)
    _run_parser(sub)
    sub.add_parser("scenarios", help="list the shipped scenarios")
    sub.add_parser("fmu", help="paths, versions and interface of the built FMUs (controller, "
                              "plant)")
    bench = sub.add_parser("bench", help="measure FMU step cost, the peer baseline, run times")
    bench.add_argument("--json", action="store_true", help="print the results as JSON")
    bench.add_argument("--quick", action="store_true", help="short runs (a smoke test)")
    bench.add_argument("--repeat", type=int, default=5)
    bench.add_argument("--report", action="store_true",
                       help="also time `ris-cosim report` from scratch, full and --quick "
                            "(minutes)")
    lut = sub.add_parser("lut", help="write a phase-to-voltage LUT file for 1- to 4-bit RIS "
                                     "hardware or the continuous cell (the FMU's lut_file)")
    lut.add_argument("--bits", type=_bits, required=True,
                     help="1..4 (2^B voltage states, docs/physics.md 3) or continuous")
    lut.add_argument("--out", default="lut.csv", help="LUT file to write (default ./lut.csv)")
    _study_parsers(sub)
    return p


class Terminated(BaseException):
    """SIGTERM arrived: unwinds like Ctrl-C, so that every clean-up runs."""


def _on_sigterm(main_pid):
    def handler(_signum, _frame):
        if os.getpid() != main_pid:             # a forked worker: die as SIGTERM means
            signal.signal(signal.SIGTERM, signal.SIG_DFL)
            os.kill(os.getpid(), signal.SIGTERM)
        raise Terminated
    return handler


def _stdout_reader_gone():
    """True when stdout is a pipe whose reader has exited (poll's POLLERR on its write end);
    where poll is missing (Windows), a broken pipe is taken to be stdout's."""
    if not hasattr(select, "poll"):
        return True
    try:
        fd = sys.stdout.fileno()
    except (OSError, ValueError):       # stdout replaced by an object without a descriptor
        return False
    poller = select.poll()
    poller.register(fd, select.POLLOUT)
    return any(events & select.POLLERR for _, events in poller.poll(0))


def _warning_printer(default):
    def show(message, category, filename, lineno, file=None, line=None):
        if category.__name__ == "RunWarning":      # ours: one line; others as Python shows them
            print(f"ris-cosim: warning: {message}", file=sys.stderr)
        else:
            default(message, category, filename, lineno, file, line)
    return show


def _os_error(exc):
    where = f" ({exc.filename})" if exc.filename else ""
    print(f"ris-cosim: error: {exc.strerror or exc}{where}", file=sys.stderr)
    return 2


def main(argv=None):
    """Entry point; returns the exit status."""
    previous = signal.signal(signal.SIGTERM, _on_sigterm(os.getpid()))
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _warning_printer(warnings.showwarning)
            args = parser().parse_args(argv)
            module = ".study_commands" if args.command in STUDY_COMMANDS else ".commands"
            commands = importlib.import_module(module, __package__)
            if argv is None:    # the console command: what it imported lives as long as it
                gc.freeze()     # does, so the collector need not walk it (~0.1 s of a run)
            getattr(commands, args.command.replace("-", "_"))(args)
            sys.stdout.flush()      # a closed pipe fails here, not at interpreter exit
    except BrokenPipeError as exc:
        if not _stdout_reader_gone():   # another pipe's: an error like any OSError
            return _os_error(exc)
        # stdout piped into e.g. `head`, which has exited: stop quietly, with the status of a
        # process stopped by SIGPIPE
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except (UsageError, ValueError, FileNotFoundError) as exc:
        print(f"ris-cosim: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:            # the machine's, not the input's: a full disk, a lost mount
        return _os_error(exc)
    except MemoryError:
        print("ris-cosim: error: out of memory; shorten the run or use fewer realisations",
              file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("ris-cosim: interrupted", file=sys.stderr)
        return 130
    except Terminated:
        print("ris-cosim: terminated", file=sys.stderr)
        return 143
    finally:
        signal.signal(signal.SIGTERM, previous)
    return 0


if __name__ == "__main__":
    sys.exit(main())
