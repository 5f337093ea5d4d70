"""Where the FMUs built from ``fmu_src/`` are: one rule for the controller's and the plant's.

``pip install .`` builds ``<Model>_fmi2.fmu`` and ``<Model>_fmi3.fmu`` of every model folder with
CMake and installs them into the ``fmu/`` folder of their package (``controller`` or ``plant``).
A development build (``cmake -S . -B build && cmake --build build``) leaves them all in
``build/fmu_src``; point the environment variable ``RIS_FMU_DIR`` there to use them.
"""

import os
from pathlib import Path

FMI_VERSIONS = (2, 3)
ENV_VAR = "RIS_FMU_DIR"


def fmi_major(fmi_version):
    """2 or 3 from ``2``, ``3``, ``"2.0"`` or ``"3.0"``; ValueError for anything else."""
    try:
        version = int(float(fmi_version))
    except (TypeError, ValueError):
        version = None
    if version not in FMI_VERSIONS or float(fmi_version) != version:
        raise ValueError(f"fmi_version must be 2 or 3, got {fmi_version!r}")
    return version


def fmu_folder(package_dir):
    """``$RIS_FMU_DIR`` if set and not empty, else ``package_dir / "fmu"`` (not checked)."""
    override = os.environ.get(ENV_VAR)
    return Path(override) if override else Path(package_dir) / "fmu"


def fmu_file(package_dir, model, fmi_version, what):
    """Path of ``<model>_fmi<version>.fmu`` in :func:`fmu_folder`; FileNotFoundError naming
    ``what`` (e.g. "controller FMU") when it is not there."""
    version = fmi_major(fmi_version)
    directory = fmu_folder(package_dir)
    path = directory / f"{model}_fmi{version}.fmu"
    if not path.is_file():
        raise FileNotFoundError(
            f"{what} for FMI {version} not found in {directory}; build it with "
            f"`pip install .` or set {ENV_VAR}")
    return path
