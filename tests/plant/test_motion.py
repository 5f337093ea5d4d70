"""UE motion, eq. (ss_linear)."""

import numpy as np
import pytest

from ris_predictive_control.plant.blocks import System
from ris_predictive_control.plant.motion import AccelerationSource, UEMotion, integrate_motion

T = 1e-3


def test_block_and_vectorised_agree_bit_for_bit():
    rng = np.random.default_rng(2)
    a = rng.normal(0, 3, (400, 3))
    x0 = rng.normal(0, 10, 6)
    p, v = integrate_motion(x0, a, T)
    out = System([AccelerationSource(a), UEMotion(x0, T)], [("accel.u", "ue.u")]).run(
        400, T, ["ue.p", "ue.v"])
    np.testing.assert_array_equal(out["ue.p"], p)
    np.testing.assert_array_equal(out["ue.v"], v)


def test_constant_acceleration_is_the_parabola():
    x0 = [10.0, 50.0, -30.0, 20.0, 0.0, 0.0]
    K = 3000
    p, v = integrate_motion(x0, np.tile([0.0, -4.0, 0.0], (K, 1)), T)
    t = np.arange(K) * T
    exact = np.array(x0[:3]) + np.outer(t, x0[3:]) + 0.5 * np.outer(t * t, [0.0, -4.0, 0.0])
    assert np.max(np.abs(p - exact)) < 1e-10
    np.testing.assert_allclose(v[:, 1], -4.0 * t, atol=1e-12)


def test_state_space_matrices():
    """One step equals x' = A x + B u with the paper's A, B."""
    I, Z = np.eye(3), np.zeros((3, 3))
    A = np.block([[I, T * I], [Z, I]])
    B = np.vstack([T * T / 2 * I, T * I])
    x0, u = np.arange(6.0), np.array([1.0, -2.0, 0.5])
    p, v = integrate_motion(x0, np.array([u, u]), T)
    np.testing.assert_allclose(np.concatenate([p[1], v[1]]), A @ x0 + B @ u, rtol=1e-15)
