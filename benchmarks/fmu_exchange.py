"""Benchmark: what one control step of the controller FMU costs through Python (30 x 30).

Compares, per step of one instance, the same sequence (a fix every 100 steps; set y, y_time;
get r_hat and V; doStep):
- the master's step (``ControllerFMU.step``: bare ctypes functions with bound arguments, the
  fix set only when it changed, r_hat and V read in one call), and
- fmpy's convenience calls (``setReal``/``getReal`` or ``setFloat64``/``getFloat64`` with Python
  lists, ``doStep``), every call converting and checking its arguments;
then a whole UE1 run through the FMU engine.
Usage: python benchmarks/fmu_exchange.py [--fmi 2|3] [--steps N]
"""

import argparse
import math
import shutil
import statistics
import tempfile
import time

from fmpy import extract, read_model_description

from ris_predictive_control.controller.fmu import fmu_path
from ris_predictive_control.cosim.engines.fmu import ControllerFMU
from ris_predictive_control.cosim.run import simulate
from ris_predictive_control.cosim.scenarios import load_scenario

T = 1e-3


def fix(k):
    """The fix held at step k (as ``ris-cosim bench`` and ``fmu_bench`` use)."""
    t_fix = k // 100 * 100 * T
    return [10.0 + 20.0 * math.cos(0.5 * t_fix), 50.0 + 20.0 * math.sin(0.5 * t_fix), -30.0], t_fix


def per_step_us(step, steps, repeat=5):
    runs, k = [], 0
    for _ in range(repeat):
        start = time.perf_counter()
        for k in range(k, k + steps):
            step(k)
        k += 1
        runs.append((time.perf_counter() - start) / steps)
    return statistics.median(runs) * 1e6


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmi", type=int, default=2, choices=[2, 3])
    parser.add_argument("--steps", type=int, default=2000)
    args = parser.parse_args()
    path = fmu_path(args.fmi)
    md = read_model_description(str(path))
    tmp = tempfile.mkdtemp()
    try:
        extract(str(path), tmp)
        ours = ControllerFMU(tmp, md, {"mode": "opa"}, name="master")
        lists = ControllerFMU(tmp, md, {"mode": "opa"}, name="lists")
        f = lists.fmu
        vr_in = lists._fix.vr.tolist()
        vr_out = lists._outputs.vr.tolist()
        n_out = len(lists._outputs.values)

        def master_step(k):
            y, y_time = fix(k)
            ours.step(y, y_time, k * T, (k + 1) * T - k * T)

        def fmpy_step(k):
            y, y_time = fix(k)
            if lists.fmi3:
                f.setFloat64(vr_in, y + [y_time])
                f.getFloat64(vr_out, n_out)
            else:
                f.setReal(vr_in, y + [y_time])
                f.getReal(vr_out)
            f.doStep(k * T, (k + 1) * T - k * T)

        print(f"controller FMU (FMI {args.fmi}, 30 x 30), microseconds per control step "
              "(set y, y_time; get r_hat + 900 V; doStep; includes the controller's evaluation):")
        print(f"  master step (bare calls, bound arguments): {per_step_us(master_step, args.steps):8.2f}")
        print(f"  fmpy convenience calls with lists         : {per_step_us(fmpy_step, args.steps):8.2f}")
        ours.close()
        lists.close()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    res = simulate(load_scenario("ue1", profile="paper-fit"), engine="fmu", fmi_version=args.fmi)
    print(f"UE1 paper-fit, 1.5 s, 3 FMU instances + plant blocks: {res.wall_s:.2f} s wall")


if __name__ == "__main__":
    main()
