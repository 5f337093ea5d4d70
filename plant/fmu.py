"""Where the plant FMUs built from ``fmu_src/`` are (UETrajectory, Localizer, RISChannel,
Scheduler).

``pip install .`` installs them into the ``fmu/`` folder of the installed
``ris_predictive_control.plant`` package; ``RIS_FMU_DIR`` overrides it as for the controller
(:mod:`~ris_predictive_control.physics.fmu_files`). They mirror the Python blocks of this package,
which stay the reference; docs/ssp.md describes them.
"""

from pathlib import Path

from ..physics.fmu_files import fmu_file

PLANT_MODELS = ("UETrajectory", "Localizer", "RISChannel", "Scheduler")


def plant_fmu_path(model, fmi_version=2):
    """Path of the plant FMU ``model`` (one of :data:`PLANT_MODELS`) for FMI 2 or 3.

    Raises ValueError for an unknown model or version, FileNotFoundError when not built.
    """
    if model not in PLANT_MODELS:
        raise ValueError(f"unknown plant model {model!r}; the plant FMUs are "
                         f"{', '.join(PLANT_MODELS)}")
    return fmu_file(Path(__file__).parent, model, fmi_version, f"plant FMU {model}")
