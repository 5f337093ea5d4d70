"""Benchmark: one UE1 run of the reference engine (3000 steps, 30 x 30 cells, four schemes).

Prints the median wall time of repeated runs. Usage: python benchmarks/ue1_reference.py [--repeat N]
"""

import argparse
import statistics
import time

from ris_predictive_control.cosim.run import simulate
from ris_predictive_control.cosim.scenarios import load_scenario


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    scenario = load_scenario("ue1", duration=3.0)
    cfg = scenario.config
    simulate(scenario)                               # warm-up: imports, LUT file, caches
    times = []
    for _ in range(args.repeat):
        start = time.perf_counter()
        simulate(scenario)
        times.append(time.perf_counter() - start)
    print(f"UE1 reference run: {cfg.n_steps} steps, {cfg.M} x {cfg.N} cells, 4 schemes "
          f"({cfg.power} power, {cfg.reflection} reflection)")
    print(f"median {statistics.median(times):.3f} s over {args.repeat} runs "
          f"(min {min(times):.3f}, max {max(times):.3f})")


if __name__ == "__main__":
    main()
