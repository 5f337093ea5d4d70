"""The Kalman options as controller FMU parameters, for every master that sets them (the fmu
and ssp engines, the batch engine's Kalman runs in C)."""

from ...controller.kalman import OPTION_NAMES

FMU_LADDER = 5      # the controller FMU's adaptive bank: 5 CV and 5 CA filters (kalman.h)


def _ladders_fit(options):
    return len(options.cv_ladder) == len(options.ca_ladder) == FMU_LADDER


def check_fmu_ladders(options, remedy):
    """ValueError when the Kalman options' ladders do not fit the FMU's adaptive bank."""
    if not _ladders_fit(options):
        raise ValueError(f"the controller FMU's adaptive bank has ladders of {FMU_LADDER} filters "
                         f"each; the Kalman options have {len(options.cv_ladder)} and "
                         f"{len(options.ca_ladder)}: {remedy}")


def kalman_parameters(options):
    """The Kalman options as controller FMU parameters (name -> value); the ladders only where
    they fit the FMU's bank (only the adaptive mode uses them, and it is refused otherwise)."""
    values = {name: getattr(options, name) for name in OPTION_NAMES}
    if not _ladders_fit(options):
        values.pop("cv_ladder")
        values.pop("ca_ladder")
    return values
