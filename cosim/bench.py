"""``ris-cosim bench``: measure, side by side on this machine, where the project stands.

First the targets of the issue "Performance, round 2", one row each with its baseline measured
in the same run, the ratio, the target and whether it is met (notes on what could not be
measured come before them):

1. ``ris-cosim report --engine batch`` from scratch (every study) wall time, against the
   ``--quick`` report from scratch; both take minutes, so they run only with ``--report``;
2. ``ris-cosim run ue1`` (whole command, as typed) against
   ``python -c "import numpy, fmpy, matplotlib"``, and ``ris-cosim --help`` against
   ``python -c pass`` (fresh interpreters, interleaved);
3. the controller FMU's step from C at 30 x 30 and 100 x 100 against a plain C loop of the same
   step built -O3 -march=native (``plain_step``, where it is built);
4. the pythonfmu peer against ours with both FMUs driven by the same C loop (``fmi2_bench`` for
   the FMI 2 peer and our FMI 2 FMU, ``fmu_bench`` for our FMI 3 one) at 10x10, 30x30, 100x100;
5. the noise study (13 sigma_n x 100 realisations x 1.5 s, naive/OPS/OPA, batch engine) against
   the reference engine on one of its points with a tenth of the realisations, scaled up to the
   whole study (an estimate: the full reference run takes several minutes).

Then the details:

a. controller FMU step (set inputs, doStep, read outputs) for M x N = 10x10, 30x30, 100x100:
   from C (``fmu_bench``, which loads the FMU binary through its FMI API) and through fmpy
   (the master's reused buffers); microseconds per step and nanoseconds per cell; and at 30 x 30
   the step of every mode from C, without and with a new fix;
b. the peer baseline: the Python reference controller packaged with pythonfmu (built for each
   size), from C (``fmi2_bench``, which hosts its CPython) and stepped by the same fmpy loop as
   ours, and the ratios;
c. ``ris-cosim run ue1`` (FMU engine, four modes, 1.5 s simulated, ``paper-fit``) wall time in
   the master; and what the whole command needs before any simulation: the imports of its
   figures (``import numpy, fmpy, matplotlib.figure``) and drawing its two figures;
d. the noise study's wall time and peak RSS;
e. the RISChannel plant FMU's step at 30 x 30 from C (``channel_bench``: set V, r_hat, p; read
   P_r, P_ideal, loss; doStep), ideal and varactor reflection;
plus the FMU's memory per instance for each size. Every timing is repeated; the median is
reported.
"""

import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import sysconfig
import tempfile
import time
from pathlib import Path

from fmpy import extract, read_model_description

from ..controller.fmu import fmu_path
from ..controller.observer import MODE_NUMBERS
from ..plant.fmu import plant_fmu_path
from .engines.fmu import ControllerFMU
from .plots import plot_power, plot_trajectory
from .run import simulate
from .scenarios import load_scenario
from .ssp import REFLECTION_NUMBERS

SIZES = ((10, 10), (30, 30), (100, 100))
BENCH_BINARY = Path(__file__).parent / "native" / "fmu_bench"
CHANNEL_BENCH = Path(__file__).parent / "native" / "channel_bench"
FMI2_BENCH = Path(__file__).parent / "native" / "fmi2_bench"
PLAIN_STEP = Path(__file__).parent / "native" / "plain_step"    # the step as a plain C loop
PEER_SOURCE = Path(__file__).parent / "peer" / "ris_controller_py.py"
PEER_SIZE_LINE = "SIZE = 30"   # in PEER_SOURCE; replaced to build the peer for each size
NOISE_SIGMAS = (0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100)
IMPORTS = "import numpy, fmpy, matplotlib"      # the yardstick of `ris-cosim run ue1`
FIGURE_IMPORTS = "import numpy, fmpy, matplotlib.figure"    # what any figure of a run needs
# `ris-cosim --help` as the console script runs it (the module imported, not run as __main__)
CLI_ENTRY = "import sys; from ris_predictive_control.cosim.cli import main; sys.exit(main())"


def _python(args, **kwargs):
    """Run this interpreter on ``args`` outside the current folder, so that a source checkout
    there does not shadow the installed packages (with their built FMUs and kernels)."""
    return subprocess.run([sys.executable, *args], cwd=tempfile.gettempdir(), **kwargs)


def _median_time(fn, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def _fmpy_step_us(unzipdir, model, M, N, steps, repeat, min_s=0.2):
    """Per-step time of one FMU instance driven by the master's step."""
    params = {"mode": "opa"}
    if model.fmiVersion.startswith("3"):
        params.update(M=M, N=N)
    inst = ControllerFMU(unzipdir, model, params, name=f"bench{M}x{N}")
    try:
        return _loop_step_us(inst, steps, repeat, min_s=min_s)
    finally:
        inst.close()


def _loop_step_us(inst, min_steps, repeat, T=1e-3, min_s=0.2):
    """Median microseconds per control step of ``inst`` (a ControllerFMU) in the fmpy loop:
    a fix every 100 steps on a 20 m circle (held in between, as the localizer holds it; the
    same sequence as ``fmu_bench``), set, get, doStep to exactly (k + 1) T. Each repeat runs at
    least ``min_steps`` steps and about ``min_s`` seconds, so that short stalls of the machine
    do not decide the median."""
    state = {"k": 0}

    def run(steps):
        for _ in range(steps):
            k = state["k"]
            t_fix = k // 100 * 100 * T
            inst.step((10.0 + 20.0 * math.cos(0.5 * t_fix), 50.0 + 20.0 * math.sin(0.5 * t_fix),
                       -30.0), t_fix, k * T, (k + 1) * T - k * T)
            state["k"] = k + 1
    trial = max(1, min(min_steps, 100))
    steps = max(min_steps, int(min_s / (_median_time(lambda: run(trial), 1) / trial)))
    return _median_time(lambda: run(steps), repeat) / steps * 1e6


def _c_step_us(unzipdir, M, N, steps, repeat, mode=None):
    if not BENCH_BINARY.exists():
        return None
    mode = [] if mode is None else [str(MODE_NUMBERS[mode])]
    out = subprocess.run([str(BENCH_BINARY), unzipdir, str(M), str(N), str(steps), str(repeat),
                          *mode], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def _mode_costs(unzipdir, steps, repeat):
    """Per mode at 30 x 30, from C: the step without a new fix and the step with one (us), and
    both against OPS's step without a fix."""
    rows = []
    for mode in MODE_NUMBERS:
        c = _c_step_us(unzipdir, 30, 30, steps, repeat, mode)
        rows.append({"mode": mode, "plain_us": c["us_plain_step"], "fix_us": c["us_fix_step"]})
    ops = next(r["plain_us"] for r in rows if r["mode"] == "ops")
    for r in rows:
        r["plain_vs_ops"], r["fix_vs_ops"] = r["plain_us"] / ops, r["fix_us"] / ops
    return rows


def _channel_step_us(steps, repeat):
    """RISChannel at 30 x 30 from C, per reflection model: [{reflection, c_us}], or a note."""
    if not CHANNEL_BENCH.exists():
        return [], f"C benchmark driver {CHANNEL_BENCH} not built: no RISChannel timing"
    try:
        fmu = plant_fmu_path("RISChannel", 3)
    except FileNotFoundError as exc:
        return [], str(exc)
    work = tempfile.mkdtemp(prefix="ris-bench-channel-")
    try:
        extract(str(fmu), work)
        rows = []
        for name, number in REFLECTION_NUMBERS.items():
            out = subprocess.run([str(CHANNEL_BENCH), work, "30", "30", str(steps), str(repeat),
                                  str(number)], capture_output=True, text=True, check=True)
            rows.append({"M": 30, "N": 30, "reflection": name,
                         "c_us": json.loads(out.stdout)["us_per_step"]})
        return rows, None
    finally:
        shutil.rmtree(work, ignore_errors=True)


def _runs(refs):
    """Value references as fmi2_bench's lists: runs of consecutive ones as first-last.

    >>> _runs([1000, 1001, 1002, 1050])
    '1000-1002,1050'
    """
    parts, first = [], 0
    for i in range(1, len(refs) + 1):
        if i == len(refs) or refs[i] != refs[i - 1] + 1:
            parts.append(str(refs[first]) if i - 1 == first else f"{refs[first]}-{refs[i - 1]}")
            first = i
    return ",".join(parts)


def _embedded_python():
    """What a C process needs to host the pythonfmu peer: (libpython, environment). pythonfmu's
    binary leaves the CPython API undefined for its host process to provide (it does not link
    libpython), so fmi2_bench preloads this interpreter's libpython; the interpreter it starts
    knows nothing of this (virtual) environment, so PYTHONHOME and PYTHONPATH name this one's
    standard library and packages (pythonfmu, numpy, ours). RuntimeError says why not."""
    if not sysconfig.get_config_var("Py_ENABLE_SHARED"):
        raise RuntimeError(f"this Python ({sys.executable}) is built without --enable-shared: "
                           "no libpython that a C process could load to host the pythonfmu peer")
    lib = Path(sysconfig.get_config_var("LIBDIR") or "") / (
        sysconfig.get_config_var("INSTSONAME") or sysconfig.get_config_var("LDLIBRARY") or "")
    if not lib.is_file():
        raise RuntimeError(f"this Python's libpython ({lib}) not found: the pythonfmu peer "
                           "cannot be hosted by a C process")
    here = os.getcwd()
    path = [p for p in sys.path if p and p != here and os.path.exists(p)]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(path),
               PYTHONHOME=os.pathsep.join(dict.fromkeys((sys.base_prefix, sys.base_exec_prefix))))
    return str(lib), env


def _fmi2_c_step(unzipdir, model, M, N, steps, repeat, min_s, embed=None):
    """fmi2_bench on an extracted FMI 2 FMU (ours or the peer): its JSON; ``embed`` is
    (libpython, environment) for the peer. RuntimeError with what the driver printed."""
    refs = {v.name: v.valueReference for v in model.modelVariables}
    # UE 1's inputs (ours has those of FMI 2's 4 UEs, y[k,i] and y_time[k]; the peer one UE's)
    names = (("y[1,1]", "y[1,2]", "y[1,3]", "y_time[1]") if "y_time[1]" in refs
             else ("y[1]", "y[2]", "y[3]", "y_time"))
    inputs = [refs[name] for name in names]
    outputs = [refs[f"r_hat[{i}]"] for i in (1, 2, 3)] + [
        refs[f"V[{m},{n}]"] for m in range(1, M + 1) for n in range(1, N + 1)]
    preload = ["--preload", embed[0]] if embed else []
    out = subprocess.run([str(FMI2_BENCH), *preload, unzipdir, model.coSimulation.modelIdentifier,
                          model.guid, _runs(inputs), _runs(outputs), str(steps), str(repeat),
                          str(min_s)], capture_output=True, text=True,
                         env=embed[1] if embed else None, cwd=tempfile.gettempdir())
    if out.returncode:
        why = "; ".join(line.strip() for line in out.stderr.splitlines() if line.strip())
        why = why or f"exit status {out.returncode}"
        raise RuntimeError(f"{FMI2_BENCH.name} on {model.coSimulation.modelIdentifier}: {why}")
    return json.loads(out.stdout)


def _build_peer(M, work):
    """The pythonfmu peer for an M x M RIS, built and extracted under ``work``:
    (folder, model description)."""
    source = PEER_SOURCE.read_text()
    if PEER_SIZE_LINE not in source:
        raise RuntimeError(f"{PEER_SOURCE} has no line '{PEER_SIZE_LINE}'")
    script = Path(work) / PEER_SOURCE.name
    script.write_text(source.replace(PEER_SIZE_LINE, f"SIZE = {M}"))
    out = _python(["-m", "pythonfmu", "build", "-f", str(script), "-d", work],
                  capture_output=True, text=True)
    if out.returncode:
        raise RuntimeError(f"pythonfmu build of the {M} x {M} peer failed: "
                           f"{(out.stderr.strip().splitlines() or ['?'])[-1]}")
    path = next(Path(work).glob("*.fmu"))
    unzip = os.path.join(work, "unzip")
    extract(str(path), unzip)
    return unzip, read_model_description(str(path))


def _peer_in_process(unzipdir, M, steps, repeat, min_s=0.2):
    """Time the extracted pythonfmu peer (M x M) in the fmpy loop (us per step)."""
    model = read_model_description(os.path.join(unzipdir, "modelDescription.xml"))
    inst = ControllerFMU(unzipdir, model, {"M": M, "N": M}, name="peer")
    try:
        return _loop_step_us(inst, steps, repeat, min_s=min_s)
    finally:
        inst.close()


def _peer_fmpy_us(unzipdir, M, steps, repeat, min_s):
    """The peer in the fmpy loop, in a fresh interpreter (pythonfmu hosts one version of a
    model class per process): (us, None) or (None, why)."""
    code = (f"from ris_predictive_control.cosim.bench import _peer_in_process\n"
            f"print('PEER', _peer_in_process({unzipdir!r}, {M}, {steps}, {repeat}, {min_s}))")
    out = _python(["-c", code], capture_output=True, text=True)
    lines = [line for line in out.stdout.splitlines() if line.startswith("PEER")]
    if out.returncode or not lines:
        return None, (f"peer {M} x {M} in the fmpy loop failed: "
                      f"{(out.stderr.strip().splitlines() or ['?'])[-1]}")
    return float(lines[0].split()[1]), None


def _peer_rows(ours, ours2, quick, repeat, min_s):
    """One row per size: the peer from C and through fmpy against ours (``ours``: the
    fmu_step rows; ``ours2``: our FMI 2 FMU at 30 x 30, {"c_us", "fmpy_us"}); and the notes."""
    notes = []
    try:
        import pythonfmu  # noqa: F401
    except ImportError:
        return [], ["pythonfmu not installed (pip install \".[bench]\"): no peer baseline "
                    "(target row 4 not measured)"]
    embed, why_c = None, None
    if not FMI2_BENCH.exists():
        why_c = f"C driver {FMI2_BENCH} not built"
    else:
        try:
            embed = _embedded_python()
        except RuntimeError as exc:
            why_c = str(exc)
    if why_c:
        notes.append(f"the pythonfmu peer is not timed from C ({why_c}): target row 4 not "
                     "measured; the fmpy-loop figures only")
    rows = []
    for r in ours:
        M = r["M"]
        work = tempfile.mkdtemp(prefix="ris-peer-")
        try:
            try:
                unzip, model = _build_peer(M, work)
            except RuntimeError as exc:
                notes.append(str(exc))
                break
            row = {"M": M, "N": M, "pythonfmu_c_us": None, "ours_c_us": r["c_us"],
                   "ratio_c": None}
            if embed:
                try:
                    c = _fmi2_c_step(unzip, model, M, M, 20 if quick else 100, repeat, min_s,
                                     embed)
                    row["pythonfmu_c_us"] = c["us_per_step"]
                except RuntimeError as exc:
                    notes.append(f"the pythonfmu peer could not be run from C: {exc}")
                    embed = None
            if row["pythonfmu_c_us"] is not None and r["c_us"]:
                row["ratio_c"] = row["pythonfmu_c_us"] / r["c_us"]
            peer, why = _peer_fmpy_us(unzip, M, 20, repeat, min_s)
            if why:
                notes.append(why)
            row.update(pythonfmu_fmpy_us=peer, ours_fmpy_us=r["fmpy_us"],
                       ratio_fmpy=None if peer is None else peer / r["fmpy_us"])
            if M == 30:     # the peer is an FMI 2 FMU: also against ours in FMI 2 (30 x 30 only)
                c2, f2 = ours2.get("c_us"), ours2["fmpy_us"]
                pc = row["pythonfmu_c_us"]
                row.update(ours_fmi2_c_us=c2, ratio_fmi2_c=pc / c2 if pc and c2 else None,
                           ours_fmi2_fmpy_us=f2, ratio_fmi2_fmpy=None if peer is None
                           else peer / f2)
            rows.append(row)
        finally:
            shutil.rmtree(work, ignore_errors=True)
    return rows, notes


def _subprocess_peak(code):
    """Run ``code`` in a fresh interpreter; returns (wall s, peak RSS MiB, its stdout)."""
    start = time.perf_counter()
    out = _python(["-c", code + "\nimport resource, sys\n"
                   "print('PEAK', resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)"],
                  capture_output=True, text=True, check=True)
    wall = time.perf_counter() - start
    peak = next(int(line.split()[1]) for line in out.stdout.splitlines() if line.startswith("PEAK"))
    return wall, peak / 1024, out.stdout


def _instance_memory_kib(version, M, N, count=50):
    """RSS growth per FMU instance (fresh process, ``count`` instances)."""
    code = f"""
import resource, tempfile
from fmpy import extract, read_model_description
from ris_predictive_control.controller.fmu import fmu_path
from ris_predictive_control.cosim.engines.fmu import ControllerFMU
path = fmu_path({version}); md = read_model_description(str(path)); d = tempfile.mkdtemp()
extract(str(path), d)
params = {{"M": {M}, "N": {N}}} if {version} == 3 else {{}}
first = ControllerFMU(d, md, params, name="warm")
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
keep = [ControllerFMU(d, md, params, name=f"i{{i}}") for i in range({count})]
after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print("KIB", (after - before) / {count})
"""
    _, _, out = _subprocess_peak(code)
    return float(next(line.split()[1] for line in out.splitlines() if line.startswith("KIB")))


def _plain_step_us(unzipdir, M, N, steps, repeat):
    """The same step as a plain C loop built -O3 -march=native (``plain_step``, given the
    extracted FMI 3 FMU): us per step, or None where it is not built."""
    if not PLAIN_STEP.exists():
        return None
    out = subprocess.run([str(PLAIN_STEP), unzipdir, str(M), str(N), str(steps), str(repeat)],
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout)["us_per_step"]


def _startup_times(repeat):
    """Wall times of whole commands in fresh interpreters (s, median of ``repeat``; the four
    interleaved, so that a drift of the machine's load hits all of them alike): ``ris-cosim
    run ue1`` as typed (into a new folder), its yardstick (IMPORTS) and the imports its figures
    need (FIGURE_IMPORTS), ``ris-cosim --help`` and ``python -c pass``."""
    times = {"run_ue1_s": [], "imports_s": [], "figure_imports_s": [], "help_s": [],
             "pass_s": []}
    for _ in range(repeat):
        out = tempfile.mkdtemp(prefix="ris-bench-run-")
        try:
            commands = {"run_ue1_s": ["-c", CLI_ENTRY, "run", "ue1", "--out",
                                      os.path.join(out, "out")],
                        "imports_s": ["-c", IMPORTS], "figure_imports_s": ["-c", FIGURE_IMPORTS],
                        "help_s": ["-c", CLI_ENTRY, "--help"],
                        "pass_s": ["-c", "pass"]}
            for key, args in commands.items():
                start = time.perf_counter()
                _python(args, check=True, capture_output=True)
                times[key].append(time.perf_counter() - start)
        finally:
            shutil.rmtree(out, ignore_errors=True)
    return {key: statistics.median(values) for key, values in times.items()}


def _plot_seconds(result, repeat):
    """Time to draw and write a run's two figures (``ris-cosim run``'s), s (median)."""
    out = tempfile.mkdtemp(prefix="ris-bench-plots-")
    try:
        return _median_time(lambda: (plot_power(result, out), plot_trajectory(result, out)),
                            repeat)
    finally:
        shutil.rmtree(out, ignore_errors=True)


def _noise_code(realizations, engine, sigmas=NOISE_SIGMAS, first_seed=0):
    """A fresh interpreter's script: the noise study's points ``sigmas`` (seeds counted from
    ``first_seed``), printing 'STUDY <s>' for the simulations alone."""
    return ("from ris_predictive_control.cosim.run import simulate\n"
            "from ris_predictive_control.cosim.scenarios import load_scenario\n"
            "import time\nt = time.perf_counter()\n"
            f"for i, s in enumerate({tuple(sigmas)!r}, {first_seed}):\n"
            f"    simulate(load_scenario('ue1', profile='paper-fit', sigma_n=s, t_d=0.02, "
            f"realizations={realizations}, seed=i), ('ideal', 'naive', 'ops', 'opa'), "
            f"{engine!r})\n"
            "print('STUDY', time.perf_counter() - t)")


def _study_seconds(out):
    return float(next(line.split()[1] for line in out.splitlines() if line.startswith("STUDY")))


def _noise_study(quick, repeat):
    """The study on the batch engine (median wall, peak RSS) and the reference engine's estimate
    for the same study: its middle point (sigma_n = 1 m) with a tenth of the realisations,
    scaled by the points and realisations (the reference engine's cost is linear in both)."""
    realizations = 10 if quick else 100
    runs = [_subprocess_peak(_noise_code(realizations, "batch")) for _ in range(1 if quick else 3)]
    study = [_study_seconds(out) for _, _, out in runs]
    point = NOISE_SIGMAS.index(1)
    few = max(1, realizations // 10)
    _, _, out = _subprocess_peak(_noise_code(few, "reference", NOISE_SIGMAS[point:point + 1],
                                             point))
    scale = len(NOISE_SIGMAS) * realizations / few
    return {"realizations": realizations, "wall_s": statistics.median(study),
            "peak_rss_mib": max(peak for _, peak, _ in runs),
            "reference_point_s": _study_seconds(out), "reference_realizations": few,
            "reference_scale": scale, "reference_estimate_s": _study_seconds(out) * scale}


def _report_times():
    """``ris-cosim report --engine batch`` from scratch (a new folder), full and --quick (s):
    the batch engine is the committed report's (the default, reference, would take hours)."""
    times = {}
    for key, extra in (("quick_s", ["--quick"]), ("full_s", [])):
        work = tempfile.mkdtemp(prefix="ris-bench-report-")
        try:
            start = time.perf_counter()
            _python(["-c", CLI_ENTRY, "report", "--engine", "batch", "--out",
                     os.path.join(work, "report"), "--no-progress", *extra], check=True,
                    capture_output=True)
            times[key] = time.perf_counter() - start
        finally:
            shutil.rmtree(work, ignore_errors=True)
    return times


def _target(row, what, value, unit, baseline, baseline_what, target, met, ratio=None,
            ratio_unit="x", note=None):
    """One row of the targets: ``met`` a function of (value, baseline, ratio), applied only when
    everything was measured; ratio value / baseline unless given."""
    measured = value is not None and baseline is not None
    if measured and ratio is None:
        ratio = value / baseline
    return {"row": row, "what": what, "value": value, "unit": unit, "baseline": baseline,
            "baseline_what": baseline_what, "ratio": ratio if measured else None,
            "ratio_unit": ratio_unit, "target": target,
            "met": bool(met(value, baseline, ratio)) if measured and not note else None,
            "note": note}


def _targets(results, quick):
    """The rows of the issue's table, from the measured results."""
    rows = []
    report = results.get("report")
    why = None if report else "not run (pass --report: minutes)"
    rows.append(_target("1", "ris-cosim report from scratch (every study)",
                        report and report["full_s"], "s", report and report["quick_s"],
                        "ris-cosim report --quick from scratch", "<= 300 s",
                        lambda v, b, r: v <= 300, note=why))
    st = results["startup"]
    rows.append(_target("2", "ris-cosim run ue1, whole command", st["run_ue1_s"], "s",
                        st["imports_s"], f'python -c "{IMPORTS}"', "<= 1.5x",
                        lambda v, b, r: r <= 1.5))
    rows.append(_target("2", "ris-cosim --help", st["help_s"], "s", st["pass_s"],
                        "python -c pass", "<= +0.15 s", lambda v, b, r: r <= 0.15,
                        ratio=st["help_s"] - st["pass_s"], ratio_unit="s"))
    plain_why = None if PLAIN_STEP.exists() else f"{PLAIN_STEP.name} not built"
    for r in results["fmu_step"]:
        if (r["M"], r["N"]) in ((30, 30), (100, 100)):
            rows.append(_target("3", f"FMU step from C, {r['M']} x {r['N']}", r["c_us"], "us",
                                r["plain_c_us"], "plain C loop, -O3 -march=native",
                                "<= 0.5x", lambda v, b, q: q <= 0.5, note=plain_why))
    peers = {p["M"]: p for p in results["peer"]}
    for M, _ in SIZES:
        p = peers.get(M, {})
        variants = [("FMI 3, fmu_bench", p.get("ours_c_us"))]
        if M == 30:
            variants.append(("FMI 2, fmi2_bench", p.get("ours_fmi2_c_us")))
        for label, ours in variants:
            peer = p.get("pythonfmu_c_us")
            rows.append(_target("4", f"ours vs the pythonfmu peer from C, {M} x {M} ({label})",
                                ours, "us", peer, "pythonfmu peer, fmi2_bench", ">= 100x",
                                lambda v, b, q: q >= 100,
                                ratio=peer / ours if peer and ours else None,
                                note=None if peer and ours else "not timed from C (see the notes)"))
    n = results["noise_study"]
    rows.append(_target("5", f"noise study, batch engine (13 x {n['realizations']} x 1.5 s)",
                        n["wall_s"], "s", n["reference_estimate_s"],
                        f"reference engine, 1 point x {n['reference_realizations']} "
                        f"realisations, scaled x{n['reference_scale']:.0f} (estimate)",
                        "<= 6 s", lambda v, b, q: v <= 6,
                        note="--quick: 10 realisations, not the target's study" if quick else None))
    return rows


def run_benchmarks(repeat=5, quick=False, report=False):
    """Measure everything; returns a dictionary (what ``--json`` prints). ``report``: also time
    ``ris-cosim report`` from scratch, full and --quick (minutes)."""
    steps = 200 if quick else 2000
    min_s = 0.02 if quick else 0.2      # per repeat of an fmpy loop timing
    results = {"machine": {"cpus": os.cpu_count(), "python": sys.version.split()[0]},
               "repeat": repeat, "fmu_step": [], "notes": []}
    if not BENCH_BINARY.exists():
        results["notes"].append(f"C benchmark driver {BENCH_BINARY} not built: no C timings")
    if not PLAIN_STEP.exists():
        results["notes"].append(f"{PLAIN_STEP} (the step as a plain C loop) not built: target "
                                "row 3 has no baseline")
    fmu3 = fmu_path(3)
    model3 = read_model_description(str(fmu3))
    work = tempfile.mkdtemp(prefix="ris-bench-")
    try:
        extract(str(fmu3), work)
        for M, N in SIZES:
            cells = M * N
            n = max(20, steps * 900 // cells) if not quick else max(20, steps * 100 // cells)
            row = {"M": M, "N": N,
                   "fmpy_us": _fmpy_step_us(work, model3, M, N, n, repeat, min_s)}
            # about min_s per repeat at the ~2 ns per cell (+ 0.2 us) the C step costs
            c_steps = max(n, int(min_s / (2e-9 * cells + 2e-7)))
            c = _c_step_us(work, M, N, c_steps, repeat)
            row["c_us"] = c["us_per_step"] if c else None
            row["c_fallback_cells"] = c.get("fallback_cells") if c else None
            row["plain_c_us"] = _plain_step_us(work, M, N, c_steps, repeat)
            for key in ("c_us", "fmpy_us"):
                if row[key] is not None:
                    row[key.replace("_us", "_ns_per_cell")] = row[key] * 1e3 / cells
            heap = c.get("heap_bytes_per_instance", -1) if c else -1
            row["fmu_heap_kib_per_instance"] = heap / 1024 if heap >= 0 else None
            row["fmpy_rss_kib_per_instance"] = _instance_memory_kib(3, M, N, 10 if quick else 50)
            results["fmu_step"].append(row)
        # the loop's own cost: a 1 x 1 RIS leaves only Python, ctypes and the FMI bookkeeping
        results["fmpy_floor_us"] = _fmpy_step_us(work, model3, 1, 1, steps, repeat, min_s)
        if BENCH_BINARY.exists():
            results["modes"] = _mode_costs(work, 2000 if quick else 50000, repeat)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    fmu2 = fmu_path(2)
    model2 = read_model_description(str(fmu2))
    work = tempfile.mkdtemp(prefix="ris-bench-")
    try:
        extract(str(fmu2), work)
        ours2 = {"fmpy_us": _fmpy_step_us(work, model2, 30, 30, steps, repeat, min_s),
                 "c_us": None}
        if FMI2_BENCH.exists():
            ours2["c_us"] = _fmi2_c_step(work, model2, 30, 30, steps, repeat,
                                         min_s)["us_per_step"]
    finally:
        shutil.rmtree(work, ignore_errors=True)
    results["peer"], notes = _peer_rows(results["fmu_step"], ours2, quick, repeat, min_s)
    results["notes"][:0] = notes        # up front: why the peer is missing or not from C
    ue1 = load_scenario("ue1", profile="paper-fit")
    results["ue1_fmu_run_s"] = _median_time(lambda: simulate(ue1, engine="fmu"),
                                            1 if quick else repeat)
    results["ue1_plots_s"] = _plot_seconds(simulate(load_scenario("ue1"), engine="fmu"),
                                           1 if quick else repeat)
    results["startup"] = _startup_times(1 if quick else repeat)
    results["noise_study"] = _noise_study(quick, repeat)
    results["channel_step"], why = _channel_step_us(200 if quick else 2000, repeat)
    if why:
        results["notes"].append(why)
    if report:
        results["report"] = _report_times()
    results["targets"] = _targets(results, quick)
    return results


def _quantity(value, unit):
    if value is None:
        return "-"
    if unit == "us":
        return f"{value:.2f} us" if value < 100 else f"{value:.0f} us"
    return f"{value:.2f} s" if value < 100 else f"{value:.0f} s"


def _target_lines(rows):
    lines = ['targets of "Performance, round 2", each against its baseline measured in this '
             'run (ratio: value / baseline; for the peer, the peer\'s time / ours):',
             f"  {'#':<2} {'what':<58} {'value':>9} {'ratio':>8}  {'target':<10} "
             f"{'status':<13} baseline"]
    for r in rows:
        if r["ratio"] is None:
            ratio = "-"
        elif r["ratio_unit"] == "s":
            ratio = f"{r['ratio']:+.2f} s"
        else:
            ratio = f"{r['ratio']:.2f}x" if r["ratio"] < 10 else f"{r['ratio']:.0f}x"
        status = {True: "met", False: "not met", None: "not measured"}[r["met"]]
        if r["note"] and r["value"] is not None and r["baseline"] is not None:
            status = "n/a"
        lines.append(f"  {r['row']:<2} {r['what']:<58} {_quantity(r['value'], r['unit']):>9} "
                     f"{ratio:>8}  {r['target']:<10} {status:<13} {r['baseline_what']}: "
                     f"{_quantity(r['baseline'], r['unit'])}"
                     + (f" ({r['note']})" if r["note"] else ""))
    return lines


def table(results):
    """The measured table as text: the notes first, then the targets, then the details."""
    lines = [f"note: {note}" for note in results["notes"]]
    lines += _target_lines(results["targets"])
    lines += ["", "controller FMU step (set y, y_time; read r_hat and V; doStep), median of "
              f"{results['repeat']}; memory per instance: the FMU's heap, and the RSS growth of "
              "an instance driven through fmpy (with fmpy's Python objects); plain: the same "
              "step as a plain C loop (-O3 -march=native); fallback: fmu_bench's fallback_cells, "
              "where it reports them:",
              f"  {'M x N':>9} {'C us':>9} {'C ns/cell':>10} {'fmpy us':>9} {'fmpy ns/cell':>12} "
              f"{'heap KiB':>9} {'RSS KiB':>8} {'plain us':>9} {'fallback':>8}"]
    for r in results["fmu_step"]:
        c = (f"{r['c_us']:9.2f} {r['c_ns_per_cell']:10.2f}" if r.get("c_us")
             else f"{'-':>9} {'-':>10}")
        heap = r.get("fmu_heap_kib_per_instance")
        heap = f"{heap:9.1f}" if heap is not None else f"{'-':>9}"
        plain = f"{r['plain_c_us']:9.2f}" if r["plain_c_us"] is not None else f"{'-':>9}"
        fallback = r["c_fallback_cells"]
        fallback = f"{fallback:>8}" if fallback is not None else f"{'-':>8}"
        lines.append(f"  {r['M']:>4} x {r['N']:<3} {c} {r['fmpy_us']:9.2f} "
                     f"{r['fmpy_ns_per_cell']:12.2f} {heap} {r['fmpy_rss_kib_per_instance']:8.1f} "
                     f"{plain} {fallback}")
    lines.append(f"fmpy loop floor (a 1 x 1 RIS: Python, ctypes and FMI bookkeeping per step): "
                 f"{results['fmpy_floor_us']:.2f} us")
    if results.get("modes"):
        lines.append("step cost per mode at 30 x 30, from C (a new fix every 100 steps; x: "
                     "against OPS's step without a fix):")
        for r in results["modes"]:
            lines.append(f"  {r['mode']:>9}: without a fix {r['plain_us']:6.2f} us "
                         f"({r['plain_vs_ops']:.2f}x), with one {r['fix_us']:6.2f} us "
                         f"({r['fix_vs_ops']:.2f}x)")
    lines.append("peer: the Python reference as a pythonfmu FMU (FMI 2), from C (fmi2_bench; ours "
                 "FMI 3 from fmu_bench, the same loop) and stepped by the same fmpy loop as ours "
                 "(FMI 3); the ratios peer / ours:")
    for p in results["peer"]:
        c = (f"from C: peer {p['pythonfmu_c_us']:8.1f} us/step, ours {p['ours_c_us']:6.2f}: "
             f"{p['ratio_c']:4.0f}x" if p["ratio_c"] is not None else "from C: -")
        if p.get("ratio_fmi2_c") is not None:
            c += f" (ours in FMI 2: {p['ours_fmi2_c_us']:.2f} us/step, {p['ratio_fmi2_c']:.0f}x)"
        f = (f"fmpy loop: peer {p['pythonfmu_fmpy_us']:8.1f} us/step, ours "
             f"{p['ours_fmpy_us']:6.2f}: {p['ratio_fmpy']:4.0f}x"
             if p["ratio_fmpy"] is not None else "fmpy loop: -")
        if p.get("ratio_fmi2_fmpy") is not None:
            f += (f" (ours in FMI 2: {p['ours_fmi2_fmpy_us']:.2f} us/step, "
                  f"{p['ratio_fmi2_fmpy']:.0f}x)")
        lines.append(f"  {p['M']:>4} x {p['N']:<3} peer, {c}; {f}")
    st = results["startup"]
    lines.append(f"ris-cosim run ue1 (FMU engine, 4 modes, paper-fit, 1.5 s simulated) in the "
                 f"master: {results['ue1_fmu_run_s']:.2f} s; the whole command as typed "
                 f"(default profile, start-up, plots): {st['run_ue1_s']:.2f} s; "
                 f"`{IMPORTS}` {st['imports_s']:.2f} s; --help {st['help_s']:.2f} s; "
                 f"python -c pass {st['pass_s']:.2f} s")
    floor = st["figure_imports_s"] + results["ue1_plots_s"]
    lines.append(f"  what the whole command cannot do without: `{FIGURE_IMPORTS}` "
                 f"{st['figure_imports_s']:.2f} s and drawing its two figures "
                 f"{results['ue1_plots_s']:.2f} s, {floor:.2f} s in all "
                 f"({floor / st['imports_s']:.2f}x the yardstick) before any simulation")
    n = results["noise_study"]
    lines.append(f"noise study (13 sigma_n x {n['realizations']} x 1.5 s, batch engine): "
                 f"{n['wall_s']:.1f} s, peak RSS {n['peak_rss_mib']:.0f} MiB; reference engine "
                 f"on sigma_n = 1 m x {n['reference_realizations']}: "
                 f"{n['reference_point_s']:.1f} s (x{n['reference_scale']:.0f}: "
                 f"{n['reference_estimate_s']:.0f} s)")
    for r in results.get("channel_step", []):
        lines.append(f"RISChannel plant FMU step at {r['M']} x {r['N']}, {r['reflection']} "
                     f"reflection, from C (set V, r_hat, p; read P_r, P_ideal, loss; doStep): "
                     f"{r['c_us']:.1f} us")
    if "report" in results:
        lines.append(f"ris-cosim report from scratch: {results['report']['full_s']:.0f} s; "
                     f"--quick: {results['report']['quick_s']:.0f} s")
    return "\n".join(lines)
