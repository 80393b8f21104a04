"""Pose features: continuous, exact round trip to rotations, root rebuilt by integration."""

import numpy as np
from scipy.spatial.transform import Rotation

from lsopa_cli.features import (fit_spec, integrate_root, local_rotations, raw_features,
                                reference_rotations, standardise, unstandardise)
from lsopa_cli.motion_ops import yaw_matrix


def _walk(n=90, fps=30.0, joints=5, seed=0):
    """A synthetic clip: the root walks a curve while turning, joints swing smoothly."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / fps
    psi = 0.8 * t + 0.3                       # turning left steadily
    speed = 1.3
    vel = speed * np.stack([np.sin(psi), np.zeros(n), np.cos(psi)], axis=1)
    pos = np.cumsum(vel, axis=0) / fps + [0, 0.9, 0]
    pos[:, 1] += 0.02 * np.sin(2 * np.pi * t)
    rots = np.empty((n, joints, 3, 3))
    rots[:, 0] = yaw_matrix(psi) @ Rotation.from_euler("x", 5 * np.sin(4 * t)[:, None], degrees=True).as_matrix()
    axes = rng.normal(size=(joints, 3))
    for j in range(1, joints):
        rots[:, j] = Rotation.from_rotvec(np.outer(0.6 * np.sin(3 * t + j), axes[j] / np.linalg.norm(axes[j]))).as_matrix()
    return rots, pos, psi, fps


def test_features_round_trip_rotations_and_root():
    rots, pos, psi, fps = _walk()
    ref = reference_rotations([rots])
    raw = raw_features(rots, pos, fps, ref)
    spec = fit_spec(raw, ref)
    back = unstandardise(standardise(raw, spec), spec)
    np.testing.assert_allclose(back, raw, atol=1e-10)
    out = local_rotations(back, ref, psi)
    np.testing.assert_allclose(out, rots, atol=1e-10)
    # Integrating the velocity features rebuilds the trajectory (trapezoid on a smooth curve).
    rebuilt, rebuilt_psi = integrate_root(back, 1 / fps, pos[0], psi[0])
    np.testing.assert_allclose(rebuilt_psi, psi, atol=2e-3)
    assert np.abs(rebuilt - pos).max() < 0.02 * np.linalg.norm(pos[-1] - pos[0])


def test_constant_columns_are_dropped_and_restored():
    rots, pos, _, fps = _walk()
    rots[:, 2] = np.eye(3)                    # a joint without degrees of freedom
    ref = reference_rotations([rots])
    raw = raw_features(rots, pos, fps, ref)
    spec = fit_spec(raw, ref)
    assert not spec.keep[4 + 3 * 2: 4 + 3 * 3].any()     # joint 2's three columns
    assert spec.keep[4 + 3 * 1: 4 + 3 * 2].all()
    y = standardise(raw, spec)
    np.testing.assert_allclose(y.mean(0), 0, atol=1e-10)
    np.testing.assert_allclose(y.std(0), 1, atol=1e-10)
    np.testing.assert_allclose(unstandardise(y, spec), raw, atol=1e-10)


def test_features_are_continuous_through_a_full_turn():
    """Heading goes round more than 360 degrees: no feature may jump."""
    rots, pos, _, fps = _walk(n=300)
    raw = raw_features(rots, pos, fps, reference_rotations([rots]))
    steps = np.abs(np.diff(raw, axis=0)).max(axis=0)
    assert steps.max() < 0.5
