"""The reference renderer's texels: decoded on fetch through a code table, shared between materials.

Issue 10 measured 940 MB for 100 materials on one texture (a float64 copy per material and
slot) and 6 GiB for one 16384² texture. :class:`DecodedTexels` keeps only the stored codes; these
tests prove that it changes no value (so no reference pixel can change) and that one render
prepares an image once however many materials use it.
"""

from __future__ import annotations

import numpy as np
import pytest

from burnish.conformance.reference.materials import PreparedMaterial
from burnish.conformance.reference.textures import DECODES, DecodedTexels, texel_values
from burnish.scene.model import Material, Texture, TextureRef


@pytest.mark.parametrize("dtype", [np.uint8, np.uint16])
@pytest.mark.parametrize("channels", [1, 2, 3, 4])
@pytest.mark.parametrize("decode", DECODES)
def test_decoded_texels_equal_texel_values_exactly(dtype, channels, decode):
    """Every texel of a random image, every decode, 8 and 16 bits, 1–4 channels: the same float64, bit for bit."""
    rng = np.random.default_rng(10)
    image = rng.integers(0, np.iinfo(dtype).max + 1, (7, 5, channels), dtype=dtype)
    expected = texel_values(image, decode)
    texels = DecodedTexels(image, decode)
    j, i = np.meshgrid(np.arange(7), np.arange(5), indexing="ij")
    assert texels.shape == expected.shape
    np.testing.assert_array_equal(texels[j, i], expected)


def test_texels_shared_between_materials_of_one_render():
    """100 materials with the same image in two slots: one table per decode, and the codes are the scene's array."""
    image = np.zeros((64, 64, 4), np.uint8)
    texture = Texture(image=image)
    cache: dict = {}
    prepared = [PreparedMaterial(Material(name=f"m{n}", base_color_texture=TextureRef(texture),
                                          normal_texture=TextureRef(texture)), cache) for n in range(100)]
    assert len(cache) == 2                                          # srgb and normal, once each
    assert all(p.base_color.values is prepared[0].base_color.values for p in prepared)
    assert prepared[0].base_color.values.codes is image             # no copy of the stored codes
