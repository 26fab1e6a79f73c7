"""The shading frame of spec §3.1 (eq. (1), (2)): orthonormality, back faces, TANGENT.w, the core
normal map, and the degenerate-tangent guard, in conformance/model/frame.py."""

import numpy as np
import pytest

from burnish.conformance.model.frame import orthogonal_tangent, shading_frame


def _orthonormal(t, b, n):
    for a in (t, b, n):
        np.testing.assert_allclose(np.linalg.norm(a, axis=-1), 1.0, atol=1e-14)
    for a, c in ((t, b), (b, n), (n, t)):
        np.testing.assert_allclose(np.sum(a * c, axis=-1), 0.0, atol=1e-14)


def test_frame_pinned_values_with_a_non_orthogonal_tangent_and_negative_w():
    """N = (0, 0, 2) normalized, T0 = (1, 0, 1) made orthogonal → (1, 0, 0); w = −1 flips B to −Y."""
    t, b, n = shading_frame([0.0, 0.0, 2.0], [1.0, 0.0, 1.0], -1.0)
    np.testing.assert_allclose((t, b, n), ((1, 0, 0), (0, -1, 0), (0, 0, 1)), atol=1e-15)


def test_back_face_reflects_the_whole_frame():
    rng = np.random.default_rng(1)
    n0, t0 = rng.normal(size=(20, 3)), rng.normal(size=(20, 3))
    w = np.where(rng.random(20) < 0.5, -1.0, 1.0)
    front = shading_frame(n0, t0, w, True)
    back = shading_frame(n0, t0, w, False)
    for a, c in zip(front, back):
        np.testing.assert_allclose(c, -a, atol=1e-15)
    _orthonormal(*back)


def test_core_normal_map_tilts_n_and_keeps_the_sign():
    """Eq. (2): a texel leaning along +x tilts N toward T; B keeps the handedness of w."""
    t, b, n = shading_frame([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], -1.0, True, [0.6, 0.0, 0.8])
    np.testing.assert_allclose(n, (0.6, 0.0, 0.8), atol=1e-15)
    np.testing.assert_allclose(t, (0.8, 0.0, -0.6), atol=1e-15)
    np.testing.assert_allclose(np.dot(np.cross(n, t), b), -1.0, atol=1e-15)


@pytest.mark.parametrize("t0, expected", [
    ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0)),            # zero (MikkTSpace, degenerate UVs)
    ((0.0, 0.0, 3.0), (1.0, 0.0, 0.0)),            # parallel to N
    ((0.0, 0.0, -1.0), (1.0, 0.0, 0.0)),           # antiparallel
    ((1e-6, 0.0, 1.0), (1.0, 0.0, 0.0)),           # 1e-6 rad from N: still degenerate
    ((0.0, 1e-2, 1.0), (0.0, 1.0, 0.0)),           # 1e-2 rad: a tangent of its own
])
def test_degenerate_tangent_guard(t0, expected):
    """Spec §3.1: |T0 − (T0·N)N|² ≤ 1e-8 |T0|² uses the x axis (|N.x| < 0.9), else the y axis."""
    np.testing.assert_allclose(orthogonal_tangent(np.array([0.0, 0.0, 1.0]), np.array(t0)), expected, atol=1e-12)


def test_degenerate_guard_picks_y_when_n_is_near_x_and_stays_finite_for_any_input():
    n = np.array([1.0, 0.0, 0.0])
    np.testing.assert_allclose(orthogonal_tangent(n, np.zeros(3)), (0.0, 1.0, 0.0), atol=1e-15)
    rng = np.random.default_rng(2)
    n0 = rng.normal(size=(200, 3))
    t0 = np.where(rng.random((200, 1)) < 0.3, 0.0, rng.normal(size=(200, 3)))
    t0[::7] = n0[::7] * 2.0
    frame = shading_frame(n0, t0, np.ones(200))
    assert all(np.isfinite(a).all() for a in frame)
    _orthonormal(*frame)


def test_frame_broadcasts_over_leading_axes():
    n0 = np.broadcast_to([0.0, 0.0, 1.0], (2, 3, 3))
    t0 = np.broadcast_to([1.0, 0.0, 0.0], (2, 3, 3))
    t, b, n = shading_frame(n0, t0, -np.ones((2, 3)), np.array([[True] * 3, [False] * 3]))
    assert t.shape == b.shape == n.shape == (2, 3, 3)
    np.testing.assert_allclose(b[0], [[0.0, -1.0, 0.0]] * 3, atol=1e-15)
    np.testing.assert_allclose(n[1], [[0.0, 0.0, -1.0]] * 3, atol=1e-15)
