"""Drive the controller FMU alone with fmpy's ``simulate_fmu`` from a CSV of localizer fixes.

This is the path many users try first: no plant, no master of our own - just the FMU, a CSV of
fixes and fmpy. ``ue1_fixes.csv`` holds the fixes of UE1 (profile ``paper-fit``, sigma_n =
0.1 m, seed 0): columns ``time``, ``y[1]``, ``y[2]``, ``y[3]`` (m) and ``y_time`` (s), the
localizer's outputs; they feed the FMU's inputs of UE 1, ``y[1,1..3]`` and ``y_time[1]`` (the FMI 2
FMU has the inputs of 4 UEs; with K = 1 it serves UE 1). Each fix appears twice at its instant -
the value before and after - which fmpy reads as a step (an input event), so the inputs are held
between fixes like a sample-and-hold.

Timing note: ``simulate_fmu`` applies the inputs at t_k, calls ``doStep(t_k, T)`` and records the
outputs at t_k + T. The controller's outputs are the setting for the FMU's current time from the
inputs as set, so each recorded row at t_{k+1} is the prediction for t_{k+1} made from the fixes
applied up to t_k: a fix that arrives at t_{k+1} shows from the row at t_{k+2} on. A master that
sets the inputs and reads the outputs *before* each doStep (the ``fmu`` engine,
``ris_predictive_control.cosim.engines.fmu``) has no such lag.

Run:  python examples/simulate_fmu_from_csv.py [--mode ops] [--fmi 2]
(``--write-fixes`` regenerates ue1_fixes.csv from the scenario.)
"""

import argparse
from pathlib import Path

import numpy as np
from fmpy import simulate_fmu
from fmpy.util import read_csv

from ris_predictive_control.controller.fmu import fmu_path
from ris_predictive_control.controller.observer import MODE_NUMBERS
from ris_predictive_control.cosim.scenarios import load_scenario
from ris_predictive_control.plant.localizer import sample_fixes

HERE = Path(__file__).parent
FIXES = HERE / "ue1_fixes.csv"


def write_fixes(path=FIXES):
    """Write UE1's fixes (paper-fit, sigma_n = 0.1 m, seed 0) in the step format described above."""
    sc = load_scenario("ue1", profile="paper-fit", sigma_n=0.1, seed=0)
    t, p = sc.true_positions()
    fix_t, fix_y = sample_fixes(t, p, sc.config.T_M, sc.config.sigma_n, seed=0)
    rows = []
    for i, (tq, y) in enumerate(zip(fix_t, fix_y)):
        if i:
            rows.append((tq, *fix_y[i - 1], fix_t[i - 1]))   # value just before the new fix
        rows.append((tq, *y, tq))
    rows.append((t[-1] + sc.config.T, *fix_y[-1], fix_t[-1]))
    with open(path, "w") as f:
        f.write("time,y[1],y[2],y[3],y_time\n")
        f.writelines(",".join(f"{x:.17g}" for x in row) + "\n" for row in rows)


def run(mode="opa", fmi_version=2, fixes=FIXES, stop_time=1.5, step=1e-3):
    """Simulate the FMU with ``simulate_fmu``; returns fmpy's structured result array
    (``time`` and the outputs ``r_hat[1..3]`` (m), ``T_A`` (s))."""
    if fmi_version != 2:
        raise ValueError("this example feeds scalar inputs y[1,1..3]: use the FMI 2 FMU")
    signals = read_csv(fixes)
    signals.dtype.names = ("time", "y[1,1]", "y[1,2]", "y[1,3]", "y_time[1]")   # UE 1's inputs
    outputs = ["r_hat[1]", "r_hat[2]", "r_hat[3]", "T_A"]
    return simulate_fmu(str(fmu_path(fmi_version)), start_time=0.0, stop_time=stop_time,
                        step_size=step, output_interval=step, input=signals,
                        start_values={"mode": MODE_NUMBERS[mode]}, output=outputs)


def main():
    parser = argparse.ArgumentParser(description="controller FMU + fmpy.simulate_fmu + a CSV")
    parser.add_argument("--mode", default="opa", choices=sorted(MODE_NUMBERS))
    parser.add_argument("--fmi", type=int, default=2)
    parser.add_argument("--write-fixes", action="store_true")
    args = parser.parse_args()
    if args.write_fixes:
        write_fixes()
        print(f"wrote {FIXES}")
    result = run(args.mode, args.fmi)
    r = np.column_stack([result[f"r_hat[{i}]"] for i in (1, 2, 3)])
    print(f"{len(result)} rows; r_hat at t = {result['time'][-1]:.3f} s: {np.round(r[-1], 3)} m")


if __name__ == "__main__":
    main()
