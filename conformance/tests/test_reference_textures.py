"""The reference renderer's texture sampler: decoding, bilinear filtering, wrap modes, transforms, Δ."""

from __future__ import annotations

import numpy as np
import pytest

from burnish.conformance.model.texels import scratch_delta
from burnish.conformance.reference.textures import (SlotSampler, bilinear, normal_texture_at, scratch_delta_at,
                                                    srgb_to_linear, texel_values, transform_uv, wrap_index)
from burnish.scene.model import CLAMP_TO_EDGE, MIRRORED_REPEAT, REPEAT, Texture, TextureRef, TextureTransform

# A 2 × 2 grey image, linear values 0, 1 (top row) and 0.2, 0.4 (bottom row).
GREY = np.array([[[0], [255]], [[51], [102]]], np.uint8)


def grey_values():
    return texel_values(GREY, "linear")


def test_wrap_index_pinned_for_each_mode():
    i = np.arange(-5, 9)
    assert wrap_index(i, 4, REPEAT).tolist() == [3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3, 0]
    assert wrap_index(i, 4, CLAMP_TO_EDGE).tolist() == [0, 0, 0, 0, 0, 0, 1, 2, 3, 3, 3, 3, 3, 3]
    # Mirrored: period 8, the second half reversed (GL 4.6 §8.14.2).
    assert wrap_index(i, 4, MIRRORED_REPEAT).tolist() == [3, 3, 2, 1, 0, 0, 1, 2, 3, 3, 2, 1, 0, 0]
    with pytest.raises(ValueError, match="wrap mode"):
        wrap_index(i, 4, 9729)


def test_texel_centres_return_the_texel_exactly_in_every_mode(rng):
    image = rng.integers(0, 65536, (5, 7, 4), dtype=np.uint16)
    values = texel_values(image, "linear")
    j, i = np.meshgrid(np.arange(5), np.arange(7), indexing="ij")
    uv = np.stack(((i + 0.5) / 7, (j + 0.5) / 5), axis=-1)
    for mode in (REPEAT, CLAMP_TO_EDGE, MIRRORED_REPEAT):
        np.testing.assert_array_equal(bilinear(values, uv, mode, mode), values)


def test_bilinear_pinned_values():
    values = grey_values()
    assert bilinear(values, [0.5, 0.5])[0] == pytest.approx((0.0 + 1.0 + 0.2 + 0.4) / 4, abs=1e-15)
    assert bilinear(values, [0.5, 0.25])[0] == pytest.approx(0.5, abs=1e-15)      # between 0 and 1
    assert bilinear(values, [0.25, 0.5])[0] == pytest.approx(0.1, abs=1e-15)      # between 0 and 0.2
    assert bilinear(values, [0.625, 0.25])[0] == pytest.approx(0.75, abs=1e-15)   # ¾ of the way to 1


def test_repeat_seam_blends_the_last_and_first_texel():
    values = grey_values()
    # u = 0 is half way between texel 1 (u centre 0.75 − 1) and texel 0 (0.25).
    assert bilinear(values, [0.0, 0.25], REPEAT, REPEAT)[0] == pytest.approx(0.5, abs=1e-15)
    assert bilinear(values, [1.0, 0.25], REPEAT, REPEAT)[0] == pytest.approx(0.5, abs=1e-15)
    # v seam: rows 0 and 1 blend across v = 0 too.
    assert bilinear(values, [0.25, 0.0], REPEAT, REPEAT)[0] == pytest.approx(0.1, abs=1e-15)


def test_repeat_is_periodic(rng):
    values = texel_values(rng.integers(0, 256, (6, 5, 3), dtype=np.uint8), "linear")
    uv = rng.random((200, 2))
    shifted = uv + rng.integers(-3, 4, (200, 2))
    np.testing.assert_allclose(bilinear(values, shifted), bilinear(values, uv), rtol=0, atol=1e-12)


def test_clamp_to_edge_holds_the_border_texel():
    values = grey_values()
    assert bilinear(values, [0.0, 0.25], CLAMP_TO_EDGE, CLAMP_TO_EDGE)[0] == 0.0
    assert bilinear(values, [-3.0, 0.25], CLAMP_TO_EDGE, CLAMP_TO_EDGE)[0] == 0.0
    assert bilinear(values, [5.0, 0.25], CLAMP_TO_EDGE, CLAMP_TO_EDGE)[0] == 1.0
    assert bilinear(values, [0.75, 7.0], CLAMP_TO_EDGE, CLAMP_TO_EDGE)[0] == pytest.approx(0.4, abs=1e-15)


def test_mirrored_repeat_reflects_at_each_edge():
    values = grey_values()
    assert bilinear(values, [0.0, 0.25], MIRRORED_REPEAT, MIRRORED_REPEAT)[0] == 0.0    # texel 0 twice
    assert bilinear(values, [1.0, 0.25], MIRRORED_REPEAT, MIRRORED_REPEAT)[0] == 1.0    # texel 1 twice
    for u in (0.1, 0.3, 0.55, 0.9):   # u and 2 − u read the same; −u too
        a = bilinear(values, [u, 0.25], MIRRORED_REPEAT, MIRRORED_REPEAT)[0]
        assert bilinear(values, [2.0 - u, 0.25], MIRRORED_REPEAT, MIRRORED_REPEAT)[0] == pytest.approx(a, abs=1e-15)
        assert bilinear(values, [-u, 0.25], MIRRORED_REPEAT, MIRRORED_REPEAT)[0] == pytest.approx(a, abs=1e-15)


def test_modes_apply_per_axis():
    values = grey_values()
    # REPEAT along u, CLAMP along v: the u seam blends, the v edge holds.
    assert bilinear(values, [0.0, 0.0], REPEAT, CLAMP_TO_EDGE)[0] == pytest.approx(0.5, abs=1e-15)


def test_bilinear_broadcasts_and_propagates_nan():
    values = grey_values()
    out = bilinear(values, np.full((3, 4, 2), 0.5))
    assert out.shape == (3, 4, 4)
    assert np.isnan(bilinear(values, [np.nan, 0.5])).all()


def test_srgb_decode_pinned():
    assert srgb_to_linear(0.0) == 0.0 and srgb_to_linear(1.0) == pytest.approx(1.0, abs=1e-15)
    assert srgb_to_linear(0.5) == pytest.approx(0.21404114048223255, abs=1e-15)
    assert srgb_to_linear(0.04) == pytest.approx(0.04 / 12.92, abs=1e-18)   # linear segment


def test_texel_values_decode_per_slot():
    rgba = np.array([[[255, 128, 0, 51]]], np.uint8)
    linear = texel_values(rgba, "linear")[0, 0]
    np.testing.assert_allclose(linear, [1.0, 128 / 255, 0.0, 0.2], atol=1e-15)
    srgb = texel_values(rgba, "srgb")[0, 0]
    np.testing.assert_allclose(srgb, [1.0, srgb_to_linear(128 / 255), 0.0, 0.2], atol=1e-15)  # alpha stays linear
    normal = texel_values(np.array([[[0, 65535, 32768]]], np.uint16), "normal")[0, 0]
    np.testing.assert_allclose(normal, [-1.0, 1.0, 2 * 32768 / 65535 - 1, 1.0], atol=1e-15)
    grey = texel_values(np.array([[[102]]], np.uint8), "linear")[0, 0]
    np.testing.assert_allclose(grey, [0.4, 0.4, 0.4, 1.0], atol=1e-15)
    grey_alpha = texel_values(np.array([[[102, 255]]], np.uint8), "srgb")[0, 0]
    np.testing.assert_allclose(grey_alpha[3], 1.0)


def test_decode_before_filtering_for_srgb():
    # Half way between sRGB 0 and 1: the mean of the decoded values, not the decode of the mean.
    image = np.array([[[0, 0, 0], [255, 255, 255]]], np.uint8)
    out = bilinear(texel_values(image, "srgb"), [0.5, 0.5], CLAMP_TO_EDGE, CLAMP_TO_EDGE)
    np.testing.assert_allclose(out[:3], 0.5, atol=1e-15)


def test_transform_uv_matches_the_scene_model_matrix(rng):
    transform = TextureTransform(offset=(0.25, -0.5), rotation=0.7, scale=(2.0, -0.5))
    uv = rng.random((10, 2))
    m = transform.matrix()
    expected = (np.c_[uv, np.ones(10)] @ m.T)[:, :2]
    np.testing.assert_allclose(transform_uv(uv, transform), expected, atol=1e-15)
    np.testing.assert_array_equal(transform_uv(uv, None), uv)


def _scratch_sampler(code, *, scale=1.0, transform=None, wrap=REPEAT, texcoord=0):
    image = np.tile(np.asarray(code, np.uint16), (4, 4, 1)) if np.ndim(code) == 1 else np.asarray(code, np.uint16)
    texture = Texture(image=image, wrap_s=wrap, wrap_t=wrap)
    return SlotSampler(TextureRef(texture, texcoord=texcoord, scale=scale, transform=transform), "normal")


def _code(n):
    n = np.asarray(n, float)
    return np.round((n / np.linalg.norm(n) + 1) / 2 * 65535).astype(np.uint16)


@pytest.mark.parametrize("rotation, scale", [(0.0, (1.0, 1.0)), (0.9, (1.0, 1.0)), (-2.1, (-1.0, 2.0)),
                                             (0.3, (0.5, -3.0))])
def test_scratch_delta_of_a_constant_map_is_the_texel_pipeline(rng, rotation, scale):
    code = _code([0.35, -0.2, 0.9])
    transform = TextureTransform(offset=(0.1, 0.2), rotation=rotation, scale=scale)
    sampler = _scratch_sampler(code, scale=0.7, transform=transform)
    uv = rng.random((50, 2)) * 3 - 1
    expected = scratch_delta(code, 16, 0.7, rotation, scale)
    np.testing.assert_allclose(scratch_delta_at(sampler, [uv]), np.broadcast_to(expected, (50, 2)), atol=1e-14)


def test_scratch_delta_rotation_turns_with_the_image_and_scale_sign_mirrors():
    # Spec eq. (21) as the model has it: Δ = diag(sgn s) · R(−r) · Δ_texel (the content turns by −r in (T, B)).
    code = _code([0.3, 0.0, 1.0])
    dx, dy = scratch_delta(code, 16)
    quarter = _scratch_sampler(code, transform=TextureTransform(rotation=np.pi / 2))
    np.testing.assert_allclose(scratch_delta_at(quarter, [np.zeros((1, 2))])[0], [dy, -dx], atol=1e-12)
    mirrored = _scratch_sampler(code, transform=TextureTransform(scale=(-1.0, 1.0)))
    np.testing.assert_allclose(scratch_delta_at(mirrored, [np.zeros((1, 2))])[0], [-dx, dy], atol=1e-12)


def test_scratch_delta_filters_the_decoded_vector_before_normalizing():
    # Texel 0: n = (0.6, 0, 0.8); texel 1: n = (−0.6, 0, 0.8). Half way the filtered n is (0, 0, 0.8): Δ = 0;
    # a quarter of the way it is (0.3, 0, 0.8) → Δ = 0.3 / |(0.3, 0, 0.8)|.
    image = np.array([[_code([0.6, 0.0, 0.8]), _code([-0.6, 0.0, 0.8])]], np.uint16)
    sampler = _scratch_sampler(image, wrap=CLAMP_TO_EDGE)
    n0 = 2.0 * image[0, 0] / 65535 - 1
    n1 = 2.0 * image[0, 1] / 65535 - 1
    np.testing.assert_allclose(scratch_delta_at(sampler, [np.array([[0.5, 0.5]])])[0],
                               (0.5 * (n0 + n1))[:2] / np.linalg.norm(0.5 * (n0 + n1)), atol=1e-15)
    quarter = 0.75 * n0 + 0.25 * n1
    np.testing.assert_allclose(scratch_delta_at(sampler, [np.array([[0.375, 0.5]])])[0],
                               quarter[:2] / np.linalg.norm(quarter), atol=1e-15)


def test_scratch_delta_clamps_and_rejects_invalid_texels():
    steep = _scratch_sampler(_code([0.999, 0.0, 0.02]))
    delta = scratch_delta_at(steep, [np.zeros((1, 2))])[0]
    assert np.linalg.norm(delta) == pytest.approx(0.99, abs=1e-15)
    flat_zero = _scratch_sampler(np.array([32768, 32768, 32768], np.uint16))   # n ≈ 0: invalid
    np.testing.assert_array_equal(scratch_delta_at(flat_zero, [np.zeros((1, 2))]), [[0.0, 0.0]])
    downward = _scratch_sampler(_code([0.2, 0.0, -0.9]))
    np.testing.assert_array_equal(scratch_delta_at(downward, [np.zeros((1, 2))]), [[0.0, 0.0]])


def test_scratch_map_must_be_decoded_as_a_normal_map():
    texture = Texture(image=np.zeros((2, 2, 3), np.uint8))
    with pytest.raises(ValueError, match="normal map"):
        scratch_delta_at(SlotSampler(TextureRef(texture), "srgb"), [np.zeros((1, 2))])


def test_texture_transform_picks_the_lower_left_quadrant_as_khr_example():
    # KHR_texture_transform README: offset (0, 1), rotation π/2, scale 0.5 uses the lower-left quadrant.
    transform = TextureTransform(offset=(0.0, 1.0), rotation=np.pi / 2, scale=(0.5, 0.5))
    corners = transform_uv(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]]), transform)
    assert np.all((corners[:, 0] > -1e-12) & (corners[:, 0] < 0.5 + 1e-12))
    assert np.all((corners[:, 1] > 0.5 - 1e-12) & (corners[:, 1] < 1.0 + 1e-12))


def test_slot_reads_its_texcoord_set():
    image = np.array([[_code([0.3, 0.0, 1.0]), _code([-0.3, 0.0, 1.0])]], np.uint16)
    sampler = _scratch_sampler(image, wrap=CLAMP_TO_EDGE, texcoord=1)
    uv0, uv1 = np.array([[0.25, 0.5]]), np.array([[0.75, 0.5]])
    assert scratch_delta_at(sampler, [uv0, uv1])[0, 0] < 0.0       # read from TEXCOORD_1
    with pytest.raises(ValueError, match="TEXCOORD_1"):
        sampler.sample([uv0])


def test_normal_texture_scale_and_flat_texel():
    flat = SlotSampler(TextureRef(Texture(image=np.tile(np.array([128, 128, 255], np.uint8), (2, 2, 1)))), "normal")
    n = normal_texture_at(flat, [np.zeros((1, 2))])[0]
    np.testing.assert_allclose(n, [0.0, 0.0, 1.0], atol=5e-3)
    code = _code([0.3, 0.4, 0.866])
    tilted = SlotSampler(TextureRef(Texture(image=np.tile(code, (2, 2, 1))), scale=2.0), "normal")
    decoded = 2.0 * code / 65535 - 1
    expected = np.array([2 * decoded[0], 2 * decoded[1], decoded[2]])
    np.testing.assert_allclose(normal_texture_at(tilted, [np.zeros((1, 2))])[0], expected / np.linalg.norm(expected),
                               atol=1e-15)


@pytest.mark.parametrize("dtype", [np.uint8, np.uint16])
@pytest.mark.parametrize("decode", ["srgb", "linear", "normal"])
def test_texels_decoded_when_read_equal_the_whole_image_decoded_in_float64(decode, dtype):
    """Every code of an 8- and a 16-bit RGBA image, read through the code table at random footprints, equals the
    direct float64 decode of the same codes (spec eq. (18), the sRGB curve, c / (2^b − 1)) to the last bit."""
    from burnish.conformance.model.texels import decode_texel
    from burnish.conformance.reference.textures import DecodedTexels

    rng = np.random.default_rng(7)
    top = np.iinfo(dtype).max
    image = rng.integers(0, top + 1, (9, 7, 4), dtype=dtype)
    colour = image[..., :3].astype(np.float64)
    expected_rgb = (decode_texel(image[..., :3], 16 if dtype == np.uint16 else 8) if decode == "normal"
                    else srgb_to_linear(colour / top) if decode == "srgb" else colour / top)
    j, i = rng.integers(0, 9, (5, 6)), rng.integers(0, 7, (5, 6))
    read = DecodedTexels(image, decode)[j, i]
    assert read.dtype == np.float64 and read.shape == (5, 6, 4)
    np.testing.assert_array_equal(read[..., :3], expected_rgb[j, i])
    np.testing.assert_array_equal(read[..., 3], image[j, i, 3] / float(top))


def test_materials_sharing_a_texture_share_its_texels():
    """Three materials, each reading one 64² RGBA8 image in three slots: every slot reads the scene's own array
    (no decoded copy per slot; issue 10 measured 940 MB for 100 materials), and a lookup through them is finite."""
    from burnish.conformance.reference.materials import PreparedMaterial
    from burnish.scene.model import Material

    image = np.random.default_rng(3).integers(0, 256, (64, 64, 4), dtype=np.uint8)
    texture = Texture(image=image)
    prepared = [PreparedMaterial(Material(base_color_texture=TextureRef(texture),
                                          metallic_roughness_texture=TextureRef(texture),
                                          normal_texture=TextureRef(texture))) for _ in range(3)]
    slots = [slot for material in prepared for slot in (material.base_color, material.metallic_roughness,
                                                        material.normal)]
    assert len(slots) == 9 and all(slot.values.codes is image for slot in slots)
    assert np.isfinite(prepared[0].base_color.sample([np.array([[0.3, 0.7]])])).all()
