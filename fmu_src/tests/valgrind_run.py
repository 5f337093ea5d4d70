"""A short fmpy-driven run of the project's FMUs for valgrind (check_memory.sh).

    python valgrind_run.py RISController_fmi2.fmu RISChannel_fmi3.fmu ...
    python valgrind_run.py --report valgrind.xml

The first form drives each FMU: the controller like the fmu engine, cosim/engines/fmu.py (set
the fix, read r_hat, T_A, V and valid, doStep), with bad inputs among the fixes; a plant FMU
(UETrajectory, Localizer, RISChannel, Scheduler) with its inputs on a UE path and NaN positions
among them; each with a wrong doStep and an FMU state round trip. The second reads valgrind's
XML report and exits 1 if an error or a leak comes from an FMU: its first stack frame outside
libc, valgrind's preload and the host's call-back machinery (libffi, ctypes, libpython and the
anonymous callback trampolines: the FMI 2 memory callbacks run through them) is in one of the
FMUs' libraries. Records of the Python host itself are counted and ignored.
"""

import math
import sys
import xml.etree.ElementTree as ET
from collections import Counter


OURS = ("RISController", "RISChannel", "Localizer", "UETrajectory", "Scheduler")


def _start(path):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    from fmpy.fmi3 import FMU3Slave

    md = read_model_description(path)
    fmi3 = md.fmiVersion.startswith("3")
    folder = path + ".valgrind"          # kept: valgrind names the frames of the mapped library
    extract(path, folder)
    fmu = (FMU3Slave if fmi3 else FMU2Slave)(guid=md.guid, unzipDirectory=folder,
                                             modelIdentifier=md.coSimulation.modelIdentifier,
                                             instanceName="valgrind")
    fmu.instantiate()
    if fmi3:
        fmu.enterInitializationMode(startTime=0.0)
    else:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    return md, fmi3, fmu


def _finish(fmu, fmi3):
    """A wrong doStep, an FMU state round trip, terminate and free."""
    from fmpy.fmi1 import FMICallException

    try:
        fmu.doStep(5.0, 1e-3)                      # not the current time: an Error
    except FMICallException:
        pass
    get, put, free = ((fmu.getFMUState, fmu.setFMUState, fmu.freeFMUState) if fmi3 else
                      (fmu.getFMUstate, fmu.setFMUstate, fmu.freeFMUstate))
    state = get()
    blob = fmu.serializeFMUState(state) if fmi3 else fmu.serializeFMUstate(state)
    copy = fmu.deserializeFMUState(blob) if fmi3 else fmu.deSerializeFMUstate(blob)
    put(copy)
    free(state)
    free(copy)
    fmu.terminate()
    fmu.freeInstance()
    # no freeLibrary: the library stays mapped, so valgrind can name its frames at exit


# per plant model: its Float64 inputs and outputs as (name, length), FMI 3 arrays
PLANT_IO = {"UETrajectory": ([], [("p", 3)]),
            "Localizer": ([("p", 3)], [("y", 3), ("y_time", 1)]),
            "RISChannel": ([("V", 900), ("r_hat", 3), ("p", 3)],
                           [("P_r", 1), ("P_ideal", 1), ("loss", 1)]),
            "Scheduler": ([("p1", 3), ("p2", 3), ("p3", 3), ("p4", 3)], [("p", 3)])}


def _elements(refs, fmi3, variables):
    """Value references of (name, length) variables: FMI 3 one per array, FMI 2 one per
    element (p[1], V[1,1], ...)."""
    if fmi3:
        return [refs[name] for name, _ in variables]
    out = []
    for name, length in variables:
        if length == 1:
            out.append(refs[name])
        elif name == "V":
            out += [refs[f"V[{m},{n}]"] for m in range(1, 31) for n in range(1, 31)]
        else:
            out += [refs[f"{name}[{i}]"] for i in range(1, length + 1)]
    return out


def run_plant(path):
    """A plant FMU on its defaults: 80 steps of a UE path (NaN positions at two steps)."""
    md, fmi3, fmu = _start(path)
    refs = {v.name: v.valueReference for v in md.modelVariables}
    inputs, outputs = PLANT_IO[md.coSimulation.modelIdentifier]
    in_refs, out_refs = _elements(refs, fmi3, inputs), _elements(refs, fmi3, outputs)
    n_out = sum(length for _, length in outputs)
    for k in range(80):
        p = [10.0 + 0.02 * k, 50.0, -30.0]
        if k in (30, 31):
            p[k - 30] = math.nan                  # a bad position
        values = []
        for name, length in inputs:
            values += p if name != "V" else [4.0 + 0.01 * (c % 50) for c in range(length)]
        if fmi3 and values:
            fmu.setFloat64(in_refs, values)
        elif values:
            fmu.setReal(in_refs, values)
        fmu.getFloat64(out_refs, n_out) if fmi3 else fmu.getReal(out_refs)
        fmu.doStep(k * 1e-3, 1e-3)
    _finish(fmu, fmi3)


def run_controller(path):
    """The controller like the fmu engine: 80 steps of fixes, a bad one among them."""
    _, fmi3, fmu = _start(path)
    set_real = fmu.setFloat64 if fmi3 else fmu.setReal
    inputs = [1000, 1050] if fmi3 else [1000, 1001, 1002, 1050]     # UE 1's y and y_time
    outputs = [25, 9, 100] if fmi3 else [25, 26, 27, 9] + list(range(100, 1000))
    for k in range(80):
        q = k // 20
        fix = [10.0 + 2.0 * q, 50.0, -30.0, q * 0.02]
        if k % 20 == 5:
            fix[k // 20 % 4] = math.nan           # a bad fix, held for one step
        set_real(inputs, fix)
        fmu.getFloat64(outputs, 904) if fmi3 else fmu.getReal(outputs)
        fmu.getBoolean([36], 1) if fmi3 else fmu.getBoolean([36])
        fmu.doStep(k * 1e-3, 1e-3)
    _finish(fmu, fmi3)


RUNTIME = ("vgpreload", "libc.so", "libc-", "ld-linux", "libffi", "_ctypes", "libpython",
           "/bin/python")


def report(path):
    counts = Counter()
    ours = []
    for error in ET.parse(path).getroot().findall("error"):
        kind = error.findtext("kind")
        frames = [(f.findtext("obj") or "", f.findtext("fn") or "?")
                  for f in error.find("stack").findall("frame")]
        first = next((f for f in frames if f[0] and not any(r in f[0] for r in RUNTIME)),
                     ("", "?"))
        if any(name in first[0] for name in OURS):
            at = frames.index(first)
            ours.append(f"{kind}: {frames[0][1]} <- ... <- "
                        + " <- ".join(fn for _, fn in frames[at:at + 5]))
        else:
            counts[kind] += 1
    host = ", ".join(f"{n} {kind}" for kind, n in sorted(counts.items())) or "none"
    print(f"valgrind, fmpy-driven run: {len(ours)} errors / leaks from the FMU; host records "
          f"ignored: {host}")
    for line in ours:
        print("  " + line)
    return 1 if ours else 0


if __name__ == "__main__":
    if sys.argv[1:2] == ["--report"]:
        sys.exit(report(sys.argv[2]))
    from fmpy import read_model_description
    for fmu_file in sys.argv[1:]:
        model = read_model_description(fmu_file).coSimulation.modelIdentifier
        (run_controller if model == "RISController" else run_plant)(fmu_file)
    print("valgrind_run: done")
