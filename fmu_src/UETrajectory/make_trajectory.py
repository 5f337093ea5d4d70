"""Writes the UETrajectory FMU's shipped table: UE1's true path of realization 0.

    python fmu_src/UETrajectory/make_trajectory.py [OUTPUT]

draws realization 0 of the ``ue1`` scenario (default profile) with cosim/realization.py, as every
engine does, and writes its step times t (s) and positions p (m) with plant/tables.py's
write_table to OUTPUT (default plant/data/trajectory_ue1.csv, the file the FMUs ship as
resources/trajectory.csv). Run it again after changing the scenario or the realization seeds.
"""

import sys
from pathlib import Path

from ris_predictive_control.cosim.realization import draw, realization_seeds
from ris_predictive_control.cosim.scenarios import load_scenario
from ris_predictive_control.plant.tables import write_table

DEFAULT_OUTPUT = Path(__file__).parents[2] / "plant" / "data" / "trajectory_ue1.csv"


def ue1_trajectory():
    """(t (K,) s, p (K, 3) m) of the ue1 scenario's realization 0."""
    scenario = load_scenario("ue1")
    t, p, _, _ = draw(scenario, realization_seeds(scenario.config)[0])
    return t, p


def main(argv):
    output = Path(argv[1]) if len(argv) > 1 else DEFAULT_OUTPUT
    write_table(output, *ue1_trajectory())
    print(f"wrote {output}")


if __name__ == "__main__":
    main(sys.argv)
