"""KHR_texture_transform ⇄ UsdTransform2d under st = (u, 1 − v), checked by mapping sample coordinates.

The derivation is in ``burnish.tools.usd.conventions``: ρ = r (degrees), σ = s,
t = (o_x + s_y sin r, 1 − o_y − s_y cos r). Here both sides sample the same texel: for random
transforms and coordinates, glTF's ``uv' = M uv`` and USD's ``st' = T2d(st)`` satisfy
``st' = F(uv')`` with ``F(u, v) = (u, 1 − v)``, in both directions, and the matrix sign is pinned
by KHR_texture_transform's own example.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from pxr import Usd, UsdShade

from burnish.tools.usd.conventions import (khr_matrix, khr_to_transform2d, transform2d_matrix, transform2d_to_khr,
                                           uv_to_st)
from burnish.tools.usd.convert import convert
from burnish.viewer.tests.gltf_builder import scratched_quad

RNG_SEED = 20240607
CASES = 200            # random transforms
POINTS = 64            # sample coordinates per transform
FLOAT64_MAPPING = 1e-12


def flip(points: np.ndarray) -> np.ndarray:
    return np.stack((points[:, 0], 1.0 - points[:, 1]), axis=1)


def apply(matrix: np.ndarray, points: np.ndarray) -> np.ndarray:
    return (np.c_[points, np.ones(len(points))] @ matrix.T)[:, :2]


def random_transforms(rng):
    for _ in range(CASES):
        offset = rng.uniform(-2, 2, 2)
        rotation = rng.uniform(-2 * math.pi, 2 * math.pi)
        scale = rng.uniform(0.2, 4, 2) * rng.choice((-1, 1), 2)
        yield offset, rotation, scale


def test_transform2d_samples_the_same_texel_as_khr_texture_transform():
    rng = np.random.default_rng(RNG_SEED)
    for offset, rotation, scale in random_transforms(rng):
        uv = rng.uniform(-1, 2, (POINTS, 2))
        translation, degrees, usd_scale = khr_to_transform2d(offset, rotation, scale)
        gltf_side = flip(apply(khr_matrix(offset, rotation, scale), uv))              # F(M(uv))
        usd_side = apply(transform2d_matrix(translation, degrees, usd_scale), flip(uv))  # T2d(F(uv))
        np.testing.assert_allclose(usd_side, gltf_side, rtol=0, atol=FLOAT64_MAPPING)


def test_khr_texture_transform_from_transform2d_is_the_inverse_mapping():
    rng = np.random.default_rng(RNG_SEED + 1)
    for _ in range(CASES):
        translation, degrees, scale = rng.uniform(-3, 3, 2), rng.uniform(-400, 400), rng.uniform(0.2, 4, 2)
        offset, rotation, khr_scale = transform2d_to_khr(translation, degrees, scale)
        st = rng.uniform(-1, 2, (POINTS, 2))
        usd_side = apply(transform2d_matrix(translation, degrees, scale), st)
        gltf_side = flip(apply(khr_matrix(offset, rotation, khr_scale), flip(st)))
        np.testing.assert_allclose(gltf_side, usd_side, rtol=0, atol=FLOAT64_MAPPING)
        back = khr_to_transform2d(offset, rotation, khr_scale)
        np.testing.assert_allclose([*back[0], back[1], *back[2]], [*translation, degrees, *scale], atol=1e-9)


def test_khr_matrix_sign_matches_the_extensions_own_example():
    """KHR_texture_transform README: offset [0, 1], rotation π/2, scale ½ uses "the lower left quadrant of
    the source image, rotated clockwise 90°" — the unit square must land on u ∈ [0, ½], v ∈ [½, 1]."""
    corners = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    mapped = apply(khr_matrix((0, 1), math.pi / 2, (0.5, 0.5)), corners)
    np.testing.assert_allclose(mapped.min(0), [0, 0.5], atol=1e-12)
    np.testing.assert_allclose(mapped.max(0), [0.5, 1], atol=1e-12)
    # The quadrant's top-left corner (image uv 0, ½) is sampled at the surface's top-right corner (uv 1, 0),
    # its bottom-left (0, 1) at the surface's top-left (0, 0): the content turned clockwise by 90°.
    np.testing.assert_allclose(apply(khr_matrix((0, 1), math.pi / 2, (0.5, 0.5)), np.array([[1.0, 0.0], [0.0, 0.0]])),
                               [[0, 0.5], [0, 1]], atol=1e-12)
    translation, degrees, _ = khr_to_transform2d((0, 1), math.pi / 2, (0.5, 0.5))
    assert degrees == pytest.approx(90.0) and translation == pytest.approx((0.5, 0.0))


def test_st_flip_is_its_own_inverse_in_float32():
    uv = np.random.default_rng(RNG_SEED + 2).uniform(0, 1, (1000, 2)).astype(np.float32)
    back = uv_to_st(uv_to_st(uv))
    assert np.max(np.abs(back - uv)) <= 6e-8        # one float32 rounding of 1 − v each way
    np.testing.assert_array_equal(uv_to_st(uv)[:, 0], uv[:, 0])


@pytest.mark.parametrize("offset, rotation, scale", [((0.1, -0.2), 0.5, (2.0, 3.0)), ((0.0, 0.0), -2.5, (1.0, -1.0)),
                                                     ((0.75, 0.25), math.pi, (0.5, 0.5))])
def test_converter_writes_the_derived_transform2d_and_reads_the_glTF_values_back(tmp_path, offset, rotation, scale):
    transform = {"offset": list(offset), "rotation": rotation, "scale": list(scale)}
    source = scratched_quad(tmp_path, scratched={"scratchTexture": {"index": 0, "extensions": {
        "KHR_texture_transform": transform}}})
    target = tmp_path / "quad.usda"
    convert(source, target)
    stage = Usd.Stage.Open(str(target))
    shader = UsdShade.Shader(stage.GetPrimAtPath("/World/Looks/Material_0/ScratchTransform"))
    translation, degrees, usd_scale = khr_to_transform2d(offset, rotation, scale)
    assert tuple(shader.GetInput("translation").Get()) == pytest.approx(translation, abs=1e-6)
    assert shader.GetInput("rotation").Get() == pytest.approx(degrees, abs=1e-4)
    assert tuple(shader.GetInput("scale").Get()) == pytest.approx(usd_scale)
    # The stored float32 values alone (the kept JSON removed) map sample points like glTF does.
    st = np.random.default_rng(RNG_SEED + 3).uniform(0, 1, (POINTS, 2))
    stored = transform2d_matrix(shader.GetInput("translation").Get(), shader.GetInput("rotation").Get(),
                                shader.GetInput("scale").Get())
    gltf_side = flip(apply(khr_matrix(offset, rotation, scale), flip(st)))
    np.testing.assert_allclose(apply(stored, st), gltf_side, atol=2e-6)    # float32 attribute rounding

    from burnish.scene import usd

    ref = usd.load(target).materials[0].scratched.scratch
    assert (ref.transform.offset, ref.transform.rotation, ref.transform.scale) == (offset, rotation, scale)
