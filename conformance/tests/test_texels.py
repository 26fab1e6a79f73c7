"""Scratch-map texel decoding (spec eq. (18)–(22)): values, invalid texels, the clamp,
the texture-transform rotation and mirroring, broadcasting and non-finite input."""

import math

import numpy as np
import pytest

from burnish.conformance.model.texels import (DELTA_MAX, clamp_delta, decode_texel, delta_from_normal,
                                              rotate_delta, scratch_delta)


def test_decode_8_and_16_bit():
    np.testing.assert_allclose(decode_texel([0, 255, 128], 8), [-1.0, 1.0, 1.0 / 255.0], atol=1e-15)
    np.testing.assert_allclose(decode_texel([0, 65535, 32768], 16), [-1.0, 1.0, 1.0 / 65535.0], atol=1e-15)
    with pytest.raises(ValueError, match="bits"):
        decode_texel([0, 0, 0], 10)


def test_delta_is_direction_of_scaled_normal():
    n = np.array([0.3, -0.4, math.sqrt(1 - 0.25)])
    np.testing.assert_allclose(delta_from_normal(n), [0.3, -0.4], atol=1e-15)
    scaled = delta_from_normal(n, 2.0)
    length = math.sqrt(0.36 + 0.64 + 0.75)
    np.testing.assert_allclose(scaled, [0.6 / length, -0.8 / length], atol=1e-15)
    np.testing.assert_array_equal(delta_from_normal(n, 0.0), [0.0, 0.0])


@pytest.mark.parametrize("n", [[0, 0, 0], [0.3, 0.3, 0.0], [0.2, 0.1, -0.9], [0.1, 0.1, 0.3],
                               [np.nan, 0, 1], [np.inf, 0, 1]])
def test_invalid_texels_give_zero(n, no_warnings):
    np.testing.assert_array_equal(delta_from_normal(np.array(n, dtype=float)), [0.0, 0.0])


def test_clamp():
    big = np.array([[3.0, 4.0], [0.5, 0.0], [0.99, 0.0]])
    out = clamp_delta(big)
    assert np.linalg.norm(out[0]) == pytest.approx(DELTA_MAX)
    np.testing.assert_allclose(out[0] / np.linalg.norm(out[0]), [0.6, 0.8])
    np.testing.assert_array_equal(out[1:], big[1:])
    # scale 10 pushes a moderately tilted texel towards |Δ| → 1, the clamp holds it
    assert np.linalg.norm(scratch_delta(np.array([255, 128, 200]), 8, 10.0)) <= DELTA_MAX + 1e-15


def test_texture_rotation_turns_delta_with_the_image():
    """KHR_texture_transform rotation r turns the image content by -r (clockwise) in (T, B); Δ follows (eq. 18)."""
    np.testing.assert_allclose(rotate_delta(np.array([0.5, 0.0]), math.pi / 2), [0.0, -0.5], atol=1e-15)
    np.testing.assert_allclose(rotate_delta(np.array([0.0, 0.5]), math.pi / 2), [0.5, 0.0], atol=1e-15)
    np.testing.assert_allclose(rotate_delta(np.array([0.3, 0.2]), 0.0, (-1.0, 1.0)), [-0.3, 0.2])
    np.testing.assert_allclose(rotate_delta(np.array([0.3, 0.2]), 0.0, (1.0, -1.0)), [0.3, -0.2])


def height_field_delta(rotation, scale, uv):
    """Δ of a transformed height field, from first principles.

    The texture holds height H(t) = sin(k·t) over texture coordinates t = (s, t_v) with
    v down; the surface samples it at t = R(-r) S uv (KHR_texture_transform as its
    implementations apply it). In the (T, B) = (u, -v) frame the surface height is
    h(x, y) = H(M (x, -y)), and the tilt of its normal, Δ ∝ -∇h, is what the texel
    stores after the same mapping.
    """
    c, s_ = math.cos(rotation), math.sin(rotation)
    m = np.array([[c, s_], [-s_, c]]) @ np.diag(scale)          # R(-r) S in (u, v)
    k = np.array([0.3, 1.1])
    t = m @ uv
    grad_t = math.cos(k @ t) * k                                   # ∇_t H
    grad_uv = m.T @ grad_t                                         # chain rule
    grad_xy = np.array([grad_uv[0], -grad_uv[1]])                  # (u, -v)
    return -grad_xy, -np.array([grad_t[0], -grad_t[1]])            # surface Δ, texel Δ (x right, y up)


@pytest.mark.parametrize("rotation", [0.0, 0.7, -2.1, math.pi / 2])
@pytest.mark.parametrize("scale", [(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-2.0, -0.5)])
def test_texture_transform_matches_a_transformed_height_field(rotation, scale):
    """Eq. (21) gives the direction of the slope of a height field seen through the transform.

    Only directions are compared (eq. (21) ignores scale magnitudes, which rescale
    slopes anisotropically); with |s_x| = |s_y| the directions agree exactly.
    """
    uv = np.array([0.37, 0.61])
    surface, texel = height_field_delta(rotation, scale, uv)
    got = rotate_delta(texel, rotation, np.sign(scale))
    if abs(abs(scale[0]) - abs(scale[1])) < 1e-12:
        np.testing.assert_allclose(got / np.linalg.norm(got), surface / np.linalg.norm(surface), atol=1e-12)
    else:
        # non-uniform scale: the spec keeps the texel's direction up to the mirror and rotation
        assert got @ surface > 0


def test_flat_texels_are_near_zero():
    # 8-bit "flat" (128, 128, 255) decodes to x = y = 1/255: Δ ≈ 0.0039, as for any normal map
    assert np.abs(scratch_delta(np.array([128, 128, 255]))).max() == pytest.approx(1 / 255, rel=1e-3)
    assert np.abs(scratch_delta(np.array([32768, 32768, 65535]), 16)).max() < 2e-5


def test_pipeline_broadcasts(rng):
    stored = rng.integers(0, 256, (4, 6, 3))
    out = scratch_delta(stored, 8, 1.5, 0.7, (1.0, -1.0))
    assert out.shape == (4, 6, 2)
    for i in range(4):
        for j in range(6):
            np.testing.assert_array_equal(out[i, j], scratch_delta(stored[i, j], 8, 1.5, 0.7, (1.0, -1.0)))
