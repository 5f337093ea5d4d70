"""Beamforming phases, eq. (ang_ref_opt) of the paper (docs/physics.md section 4)."""

from ..physics.geometry import coherent_phases


def phases(geometry, r_tx, r_rx, tx_distances=None):
    """Optimal reflection phase of every cell for a UE believed to be at ``r_rx``: the
    coherent phases of that point (:func:`~ris_predictive_control.physics.geometry.coherent_phases`),

    phi*_mn = mod(k0 (|r^t_mn| + |r^r_mn|) + pi, 2 pi) - pi.

    Parameters
    ----------
    geometry : RISGeometry
    r_tx : array_like, shape (3,)
        BS position, m.
    r_rx : array_like, shape (3,) or (K, 3)
        Predicted UE position(s), m.
    tx_distances : ndarray, shape (M*N,), optional
        Precomputed |r^t_mn| (it does not change while the BS and RIS are fixed).

    Returns
    -------
    ndarray, shape (M*N,) or (K, M*N)
        Phases in [-pi, pi), rad, flat cell index m*N + n.
    """
    return coherent_phases(geometry, r_tx, r_rx, tx_distances)
