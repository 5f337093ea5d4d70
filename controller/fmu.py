"""Where the controller FMUs built from ``fmu_src/`` are.

``pip install .`` builds ``RISController_fmi2.fmu`` and ``RISController_fmi3.fmu`` with CMake and
installs them into the ``fmu/`` folder of the installed ``ris_predictive_control.controller``
package. A development build (``cmake -S . -B build && cmake --build build``) leaves them in
``build/fmu_src``; point the environment variable ``RIS_FMU_DIR`` there to use them. The interface
and the timing contract are described in ``docs/fmu.md``.
"""

from pathlib import Path

from ..physics.fmu_files import ENV_VAR, FMI_VERSIONS, fmu_file, fmu_folder  # noqa: F401

MODEL_IDENTIFIER = "RISController"
FMI2_M = FMI2_N = 30         # FMI 2 has one scalar per cell voltage, so its RIS size is fixed
FMI2_K = 4                   # ... and per input, so it has the inputs of at most 4 UEs


def fmu_dir():
    """Folder that holds the controller FMUs.

    Returns
    -------
    pathlib.Path
        ``$RIS_FMU_DIR`` if that environment variable is set and not empty, else the ``fmu``
        folder next to this module (where ``pip install .`` puts the FMUs). The folder is not
        checked for existence.
    """
    return fmu_folder(Path(__file__).parent)


def fmu_path(fmi_version=2):
    """Path of the controller FMU for one FMI version.

    Parameters
    ----------
    fmi_version : {2, 3}
        FMI major version (``2``, ``3``, ``"2.0"`` and ``"3.0"`` are accepted).

    Returns
    -------
    pathlib.Path
        ``fmu_dir() / "RISController_fmi<version>.fmu"``.

    Raises
    ------
    ValueError
        If ``fmi_version`` is not 2 or 3.
    FileNotFoundError
        If the FMU file does not exist (not built yet, or ``RIS_FMU_DIR`` points elsewhere).

    Examples
    --------
    >>> fmu_path(3).name
    'RISController_fmi3.fmu'
    """
    return fmu_file(Path(__file__).parent, MODEL_IDENTIFIER, fmi_version, "controller FMU")
