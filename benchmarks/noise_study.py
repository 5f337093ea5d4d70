"""The paper's noise study (Fig. PLs): UE1 loss vs localizer noise.

13 sigma_n values x 100 realisations x 1.5 s, naive / OPS / OPA, profile ``paper-fit``, whole
window, t_d = 20 ms, with the batch engine (default) or the reference engine. Each point is appended to the CSV as soon as it is done; prints the table and
the wall time, writes a plot. Usage: python benchmarks/noise_study.py [--realizations R] [--out DIR]
"""

import argparse
import time
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ris_predictive_control.cosim.run import ENGINES, simulate
from ris_predictive_control.cosim.scenarios import load_scenario

SIGMAS = (0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0)
MODES = ("naive", "ops", "opa")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--realizations", type=int, default=100)
    parser.add_argument("--profile", default="paper-fit")
    parser.add_argument("--out", default="out/noise-study")
    parser.add_argument("--engine", default="batch", choices=list(ENGINES))
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    csv = out / "noise_study.csv"
    csv.write_text("sigma_n_m," + ",".join(f"{m}_whole_dB,{m}_settled_dB" for m in MODES) + "\n")
    rows, start = [], time.perf_counter()
    print(f"{'sigma_n (m)':>12}" + "".join(f"{m:>10}" for m in MODES) + "   (whole window, dB)")
    for i, sigma in enumerate(SIGMAS):
        sc = load_scenario("ue1", profile=args.profile, sigma_n=sigma, t_d=0.02,
                           realizations=args.realizations, seed=i)
        losses = simulate(sc, ("ideal",) + MODES, args.engine).losses_db
        rows.append([losses[m]["whole"] for m in MODES])
        with csv.open("a") as f:
            f.write(f"{sigma:g}," + ",".join(f"{losses[m]['whole']:.6g},{losses[m]['settled']:.6g}"
                                             for m in MODES) + "\n")
        print(f"{sigma:>12g}" + "".join(f"{x:>10.3f}" for x in rows[-1]), flush=True)
    wall = time.perf_counter() - start
    print(f"wall time {wall:.1f} s ({args.engine} engine) for {len(SIGMAS)} x {args.realizations} "
          f"realisations; wrote {csv}")
    fig = Figure(figsize=(7, 4.5))
    ax = fig.subplots()
    for m, col in zip(MODES, np.array(rows).T):
        ax.semilogx(SIGMAS, col, "o-", label=m)
    ax.set(xlabel="sigma_n (m)", ylabel="average power loss (dB)",
           title=f"UE1 ({args.profile}), t_d = 20 ms, {args.realizations} realisations")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "noise_study.png", dpi=120)


if __name__ == "__main__":
    main()
