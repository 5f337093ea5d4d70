"""``ris-cosim bench``: measure, side by side on this machine, where the project stands.

a. controller FMU step (set inputs, doStep, read outputs) for M x N = 10x10, 30x30, 100x100:
   from C (``fmu_bench``, which loads the FMU binary through its FMI API) and through fmpy
   (the master's reused buffers); microseconds per step and nanoseconds per cell; and at 30 x 30
   the step of every mode from C, without and with a new fix;
b. the peer baseline: the Python reference controller packaged with pythonfmu, stepped by the
   same fmpy loop, and the ratio to ours;
c. ``ris-cosim run ue1`` (FMU engine, four modes, 1.5 s simulated) wall time;
d. the noise study (13 sigma_n x 100 realisations x 1.5 s, naive/OPS/OPA, batch engine) wall time
   and peak RSS;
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
import tempfile
import time
from pathlib import Path

from fmpy import extract, read_model_description

from ..controller.fmu import fmu_path
from ..controller.observer import MODE_NUMBERS
from ..plant.fmu import plant_fmu_path
from .engines.fmu import ControllerFMU
from .run import simulate
from .scenarios import load_scenario
from .ssp import REFLECTION_NUMBERS

SIZES = ((10, 10), (30, 30), (100, 100))
BENCH_BINARY = Path(__file__).parent / "native" / "fmu_bench"
CHANNEL_BENCH = Path(__file__).parent / "native" / "channel_bench"
PEER_SOURCE = Path(__file__).parent / "peer" / "ris_controller_py.py"
PEER_SIZE_LINE = "SIZE = 30"   # in PEER_SOURCE; replaced to build the peer for each size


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


def _peer_in_process(M, steps, repeat, min_s=0.2):
    """Build the pythonfmu peer for an M x M RIS and time it in the fmpy loop (us per step)."""
    source = PEER_SOURCE.read_text()
    if PEER_SIZE_LINE not in source:
        raise RuntimeError(f"{PEER_SOURCE} has no line '{PEER_SIZE_LINE}'")
    work = tempfile.mkdtemp(prefix="ris-peer-")
    try:
        script = Path(work) / PEER_SOURCE.name
        script.write_text(source.replace(PEER_SIZE_LINE, f"SIZE = {M}"))
        _python(["-m", "pythonfmu", "build", "-f", str(script), "-d", work], check=True,
                capture_output=True)
        path = next(Path(work).glob("*.fmu"))
        model = read_model_description(str(path))
        unzip = os.path.join(work, "unzip")
        extract(str(path), unzip)
        inst = ControllerFMU(unzip, model, {"M": M, "N": M}, name="peer")
        try:
            return _loop_step_us(inst, steps, repeat, min_s=min_s)
        finally:
            inst.close()
    finally:
        shutil.rmtree(work, ignore_errors=True)


def _peer_step_us(M, steps, repeat, min_s=0.2):
    """The pythonfmu peer (FMI 2, M x M) stepped by the same fmpy loop, in a fresh interpreter
    (pythonfmu hosts one version of a model class per process); (us, None) or (None, why)."""
    try:
        import pythonfmu  # noqa: F401
    except ImportError:
        return None, "pythonfmu not installed (pip install \".[bench]\"): no peer baseline"
    code = (f"from ris_predictive_control.cosim.bench import _peer_in_process\n"
            f"print('PEER', _peer_in_process({M}, {steps}, {repeat}, {min_s}))")
    out = _python(["-c", code], capture_output=True, text=True)
    lines = [line for line in out.stdout.splitlines() if line.startswith("PEER")]
    if out.returncode or not lines:
        return None, f"peer {M} x {M} failed: {(out.stderr.strip().splitlines() or ['?'])[-1]}"
    return float(lines[0].split()[1]), None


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


def run_benchmarks(repeat=5, quick=False):
    """Measure everything; returns a dictionary (what ``--json`` prints)."""
    steps = 200 if quick else 2000
    min_s = 0.02 if quick else 0.2      # per repeat of an fmpy loop timing
    results = {"machine": {"cpus": os.cpu_count(), "python": sys.version.split()[0]},
               "repeat": repeat, "fmu_step": [], "notes": []}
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
            c = _c_step_us(work, M, N, max(n, int(min_s / (2e-9 * cells + 2e-7))), repeat)
            row["c_us"] = c["us_per_step"] if c else None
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
    if not BENCH_BINARY.exists():
        results["notes"].append(f"C benchmark driver {BENCH_BINARY} not built: no C timings")
    fmu2 = fmu_path(2)
    work = tempfile.mkdtemp(prefix="ris-bench-")
    try:
        extract(str(fmu2), work)
        ours2 = _fmpy_step_us(work, read_model_description(str(fmu2)), 30, 30, steps, repeat,
                              min_s)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    results["peer"] = []
    for row in results["fmu_step"]:
        M = row["M"]
        peer, why = _peer_step_us(M, 20, repeat, min_s)
        entry = {"M": M, "N": M, "pythonfmu_us": peer, "ours_fmpy_us": row["fmpy_us"],
                 "ratio": None if peer is None else peer / row["fmpy_us"]}
        if M == 30:   # the peer is an FMI 2 FMU: also against ours in FMI 2 (30 x 30 only)
            entry.update(ours_fmi2_us=ours2, ratio_fmi2=None if peer is None else peer / ours2)
        results["peer"].append(entry)
        if why:
            results["notes"].append(why)
            break
    ue1 = load_scenario("ue1", profile="paper-fit")
    results["ue1_fmu_run_s"] = _median_time(lambda: simulate(ue1, engine="fmu"),
                                            1 if quick else repeat)
    out = tempfile.mkdtemp(prefix="ris-bench-run-")
    try:
        start = time.perf_counter()
        _python(["-m", "ris_predictive_control.cosim.cli", "run", "ue1", "--profile", "paper-fit",
                 "--out", out],
                check=True, capture_output=True)
        results["ue1_cli_s"] = time.perf_counter() - start
    finally:
        shutil.rmtree(out, ignore_errors=True)
    realizations = 10 if quick else 100
    noise = ("from ris_predictive_control.cosim.run import simulate\n"
             "from ris_predictive_control.cosim.scenarios import load_scenario\n"
             "import time\nt = time.perf_counter()\n"
             "for i, s in enumerate((0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100)):\n"
             f"    simulate(load_scenario('ue1', profile='paper-fit', sigma_n=s, t_d=0.02, "
             f"realizations={realizations}, seed=i), ('ideal', 'naive', 'ops', 'opa'), "
             f"'batch')\n"
             "print('STUDY', time.perf_counter() - t)")
    runs = [_subprocess_peak(noise) for _ in range(1 if quick else 3)]
    study = [float(next(l.split()[1] for l in out.splitlines() if l.startswith("STUDY")))
             for _, _, out in runs]
    results["noise_study"] = {"realizations": realizations, "wall_s": statistics.median(study),
                              "peak_rss_mib": max(peak for _, peak, _ in runs)}
    results["channel_step"], why = _channel_step_us(200 if quick else 2000, repeat)
    if why:
        results["notes"].append(why)
    return results


def table(results):
    """The measured table as text."""
    lines = ["controller FMU step (set y, y_time; read r_hat and V; doStep), median of "
             f"{results['repeat']}; memory per instance: the FMU's heap, and the RSS growth of "
             "an instance driven through fmpy (with fmpy's Python objects):",
             f"  {'M x N':>9} {'C us':>9} {'C ns/cell':>10} {'fmpy us':>9} {'fmpy ns/cell':>12} "
             f"{'heap KiB':>9} {'RSS KiB':>8}"]
    for r in results["fmu_step"]:
        c = f"{r['c_us']:9.2f} {r['c_ns_per_cell']:10.2f}" if r.get("c_us") else f"{'-':>9} {'-':>10}"
        heap = r.get("fmu_heap_kib_per_instance")
        heap = f"{heap:9.1f}" if heap is not None else f"{'-':>9}"
        lines.append(f"  {r['M']:>4} x {r['N']:<3} {c} {r['fmpy_us']:9.2f} "
                     f"{r['fmpy_ns_per_cell']:12.2f} {heap} {r['fmpy_rss_kib_per_instance']:8.1f}")
    lines.append(f"fmpy loop floor (a 1 x 1 RIS: Python, ctypes and FMI bookkeeping per step): "
                 f"{results['fmpy_floor_us']:.2f} us")
    if results.get("modes"):
        lines.append("step cost per mode at 30 x 30, from C (a new fix every 100 steps; x: "
                     "against OPS's step without a fix):")
        for r in results["modes"]:
            lines.append(f"  {r['mode']:>9}: without a fix {r['plain_us']:6.2f} us "
                         f"({r['plain_vs_ops']:.2f}x), with one {r['fix_us']:6.2f} us "
                         f"({r['fix_vs_ops']:.2f}x)")
    lines.append("peer: the Python reference as a pythonfmu FMU (FMI 2), stepped by the same "
                 "fmpy loop; ours (FMI 3) and the ratio:")
    for p in results["peer"]:
        if p["pythonfmu_us"] is not None:
            line = (f"  {p['M']:>4} x {p['N']:<3} peer {p['pythonfmu_us']:8.1f} us/step, ours "
                    f"{p['ours_fmpy_us']:6.2f} us/step: {p['ratio']:4.0f}x")
            if "ours_fmi2_us" in p:
                line += f" (ours in FMI 2: {p['ours_fmi2_us']:.2f} us/step, {p['ratio_fmi2']:.0f}x)"
            lines.append(line)
    lines.append(f"ris-cosim run ue1 (FMU engine, 4 modes, 1.5 s simulated): "
                 f"{results['ue1_fmu_run_s']:.2f} s in the master, {results['ue1_cli_s']:.2f} s "
                 "for the whole command (start-up, plots)")
    n = results["noise_study"]
    lines.append(f"noise study (13 sigma_n x {n['realizations']} x 1.5 s, batch engine): "
                 f"{n['wall_s']:.1f} s, peak RSS {n['peak_rss_mib']:.0f} MiB")
    for r in results.get("channel_step", []):
        lines.append(f"RISChannel plant FMU step at {r['M']} x {r['N']}, {r['reflection']} "
                     f"reflection, from C (set V, r_hat, p; read P_r, P_ideal, loss; doStep): "
                     f"{r['c_us']:.1f} us")
    lines += [f"note: {note}" for note in results["notes"]]
    return "\n".join(lines)
