"""Beamforming phases, eq. (ang_ref_opt) of the paper (docs/physics.md section 4)."""

from ..physics.geometry import coherent_phases


def phases(geometry, r_tx, r_rx, tx_distances=None):
    """Optimal reflection phase of every cell for a UE believed to be at ``r_rx`` (the
    predicted position), phi*_mn = mod(k0 (|r^t_mn| + |r^r_mn|) + pi, 2 pi) - pi: the coherent
    phases of that point. Arguments and result as
    :func:`~ris_predictive_control.physics.geometry.coherent_phases` (rad, flat cell index
    m*N + n)."""
    return coherent_phases(geometry, r_tx, r_rx, tx_distances)
