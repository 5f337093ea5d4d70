"""A short fmpy-driven run of the controller FMUs for valgrind (check_memory.sh).

    python valgrind_run.py RISController_fmi2.fmu RISController_fmi3.fmu
    python valgrind_run.py --report valgrind.xml

The first form drives each FMU like the fmu engine, cosim/engines/fmu.py (set the fix, read r_hat,
T_A, V and valid, doStep), with bad inputs among the fixes, a wrong doStep, and an FMU state round
trip. The second reads valgrind's XML report and exits 1 if an error or a leak comes from the FMU:
its first stack frame outside libc, valgrind's preload and the host's call-back machinery (libffi,
ctypes, libpython and the anonymous callback trampolines: the FMI 2 memory callbacks run through
them) is in RISController.so. Records of the Python host itself are counted and ignored.
"""

import math
import sys
import xml.etree.ElementTree as ET
from collections import Counter


def run(path):
    from fmpy import extract, read_model_description
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi2 import FMU2Slave
    from fmpy.fmi3 import FMU3Slave

    md = read_model_description(path)
    fmi3 = md.fmiVersion.startswith("3")
    folder = path + ".valgrind"          # kept: valgrind names the frames of the mapped library
    extract(path, folder)
    fmu = (FMU3Slave if fmi3 else FMU2Slave)(guid=md.guid, unzipDirectory=folder,
                                             modelIdentifier="RISController",
                                             instanceName="valgrind")
    fmu.instantiate()
    if fmi3:
        fmu.enterInitializationMode(startTime=0.0)
    else:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    set_real = fmu.setFloat64 if fmi3 else fmu.setReal
    inputs = [22, 8] if fmi3 else [22, 23, 24, 8]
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
        if "RISController" in first[0]:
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
    for fmu_file in sys.argv[1:]:
        run(fmu_file)
    print("valgrind_run: done")
