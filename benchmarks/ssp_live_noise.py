"""The Localizer FMU's own noise in the loop, against numpy's (docs/ssp.md, "What is checked").

    python benchmarks/ssp_live_noise.py [--realizations 100] [--sigma-n 0.5]

Runs UE1 (paper-fit, naive / OPS / OPA) through the ssp engine with the live Localizer (its
seeded generator draws the noise inside libcosim) and through the reference engine (numpy's
noise), the same seeds, and prints each scheme's mean settled and whole-window loss with its
standard error, the difference and its z-score. Not part of the test suite (a few minutes);
tests/cosim/test_ssp.py checks the same with the generator's Python twin in the reference
engine, and the twin against the FMU in libcosim sample by sample.
"""

import argparse
import time

import numpy as np

from ris_predictive_control.cosim.estimates import standard_error
from ris_predictive_control.cosim.losses import realization_losses
from ris_predictive_control.cosim.run import simulate
from ris_predictive_control.cosim.scenarios import load_scenario

MODES = ("ideal", "naive", "ops", "opa")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--realizations", type=int, default=100)
    parser.add_argument("--sigma-n", type=float, default=0.5)
    parser.add_argument("--seed", type=int, default=2026)
    args = parser.parse_args()
    scenario = load_scenario("ue1", profile="paper-fit", sigma_n=args.sigma_n,
                             realizations=args.realizations, seed=args.seed)
    runs = {}
    for engine, options in (("reference", {}), ("ssp", {"localizer": "live"})):
        start = time.perf_counter()
        result = simulate(scenario, MODES, engine, **options)
        runs[engine] = realization_losses(result.power_dbm, result.windows)
        print(f"{engine}: {args.realizations} realisations in {time.perf_counter() - start:.0f} s")
    print(f"UE1 paper-fit, sigma_n = {args.sigma_n} m, seed {args.seed}: mean loss (dB) +- one "
          "standard error")
    for mode in MODES[1:]:
        for window in ("settled", "whole"):
            a, b = runs["reference"][mode][window], runs["ssp"][mode][window]
            se = float(np.hypot(standard_error(a), standard_error(b)))
            z = (np.mean(b) - np.mean(a)) / se
            print(f"  {mode:5} {window:7}  numpy noise {np.mean(a):.4f} +- {standard_error(a):.4f}"
                  f"   Localizer FMU noise {np.mean(b):.4f} +- {standard_error(b):.4f}"
                  f"   difference {np.mean(b) - np.mean(a):+.4f} (z = {z:+.2f})")


if __name__ == "__main__":
    main()
