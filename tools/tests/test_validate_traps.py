"""The authoring traps of ``burnish validate`` (tools/validate_traps.py), each with its message.

Every test starts from samples/khr-anisotropy-scratches.glb (two metals with
KHR_materials_anisotropy, material 1 also with the extension on ggx), breaks one thing the way an
author would, and checks the exact diagnostic. Where the renderer refuses the asset, the test
also loads it with the renderer's loader and checks that it refuses it with the same message, so
`validate` and `render` agree.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from burnish.scene.errors import SceneError
from burnish.tools.material.asset import Asset
from burnish.png import encode_png, read_png
from burnish.tools.validate.check import validate_path
from burnish.tools.validate.report import EXTENSION, KHR_MATERIALS_ANISOTROPY, KHR_TEXTURE_TRANSFORM
from burnish.tools.validate.traps import normal_map_statistics

ROOT = Path(__file__).resolve().parents[2]
SAMPLE = ROOT / "samples" / "khr-anisotropy-scratches.glb"
EXT1 = f"/materials/1/extensions/{EXTENSION}"
KHR1 = f"/materials/1/extensions/{KHR_MATERIALS_ANISOTROPY}"


def edited(tmp_path: Path, edit, name: str = "asset.glb") -> Path:
    asset = Asset.read(SAMPLE)
    edit(asset)
    out = tmp_path / name
    asset.write(out)
    return out


def found(path: Path) -> list[tuple[str, str, str]]:
    return [(d.severity, d.pointer, d.message) for d in validate_path(path)]


def refused_by_loader(path: Path) -> str:
    from burnish.scene.gltf import load

    with pytest.raises(SceneError) as caught:
        load(path)
    return str(caught.value)


def test_the_unbroken_sample_has_no_diagnostics():
    """The baseline: every trap below is caused by its edit, not by the sample."""
    assert found(SAMPLE) == []


def test_near_miss_extension_name_is_an_error_with_did_you_mean(tmp_path):
    """EXT_material_scratched_anisotropy (one s missing), in the material and in extensionsUsed."""
    wrong = "EXT_material_scratched_anisotropy"

    def misspell(asset):
        extensions = asset.json["materials"][1]["extensions"]
        extensions[wrong] = extensions.pop(EXTENSION)
        used = asset.json["extensionsUsed"]
        used[used.index(EXTENSION)] = wrong

    diagnostics = found(edited(tmp_path, misspell))
    message = (f'extension "{wrong}" is unknown: did you mean "{EXTENSION}"? Renderers ignore it as written')
    assert ("error", "/extensionsUsed/0", message) in diagnostics
    assert ("error", f"/materials/1/extensions/{wrong}", message) in diagnostics


def test_other_khronos_extensions_are_not_near_misses(tmp_path):
    """KHR_materials_specular is a real extension, not a typo of KHR_materials_anisotropy."""
    def add(asset):
        asset.json["materials"][0]["extensions"]["KHR_materials_specular"] = {"specularFactor": 0.5}
        asset.use_extension("KHR_materials_specular")

    assert found(edited(tmp_path, add)) == []


def test_unknown_property_near_miss_alone_is_an_error(tmp_path):
    """"exponent" without "exponents": the value meant is lost, so an error that names the property."""
    def typo(asset):
        extension = asset.json["materials"][1]["extensions"][EXTENSION]
        extension["distribution"] = "ashikhmin-shirley"
        extension["exponent"] = [10, 500]
        del asset.json["materials"][1]["extensions"][KHR_MATERIALS_ANISOTROPY]

    (severity, pointer, message), = found(edited(tmp_path, typo))
    assert (severity, pointer) == ("error", f"{EXT1}/exponent")
    assert message.startswith('unknown property "exponent": did you mean "exponents"? As written it is ignored '
                              'and "exponents" takes its default (allowed: distribution, exponents,')


def test_unknown_property_far_from_every_name_stays_a_warning(tmp_path):
    def stray(asset):
        asset.json["materials"][1]["extensions"][EXTENSION]["authoredBy"] = "me"

    (severity, pointer, message), = found(edited(tmp_path, stray))
    assert (severity, pointer) == ("warning", f"{EXT1}/authoredBy")
    assert "did you mean" not in message


def test_khr_anisotropy_strength_5_is_an_error_render_refuses_too(tmp_path):
    def strong(asset):
        asset.json["materials"][1]["extensions"][KHR_MATERIALS_ANISOTROPY]["anisotropyStrength"] = 5

    path = edited(tmp_path, strong)
    message = "5 is above 1 (allowed: 0 … 1)"
    assert found(path) == [("error", f"{KHR1}/anisotropyStrength", message)]
    assert refused_by_loader(path) == f"{path}: {KHR1}/anisotropyStrength: {message}"


def test_khr_anisotropy_texture_index_99_is_an_error_render_refuses_too(tmp_path):
    def dangling(asset):
        asset.json["materials"][1]["extensions"][KHR_MATERIALS_ANISOTROPY]["anisotropyTexture"] = {"index": 99}

    path = edited(tmp_path, dangling)
    message = "99 is not a texture index (the asset has 1 texture; allowed: 0 … 0)"
    assert found(path) == [("error", f"{KHR1}/anisotropyTexture/index", message)]
    assert refused_by_loader(path) == f"{path}: {KHR1}/anisotropyTexture/index: {message}"


def test_scratch_map_texture_transform_is_checked_like_the_renderer(tmp_path):
    """KHR_texture_transform on the scratch map with a 3-number scale."""
    def bad_transform(asset):
        info = asset.json["materials"][1]["extensions"][EXTENSION]["scratchTexture"]
        info["extensions"] = {KHR_TEXTURE_TRANSFORM: {"scale": [2, 2, 2]}}
        asset.use_extension(KHR_TEXTURE_TRANSFORM)

    path = edited(tmp_path, bad_transform)
    pointer = f"{EXT1}/scratchTexture/extensions/{KHR_TEXTURE_TRANSFORM}/scale"
    message = "[2, 2, 2] is not an array of 2 numbers"
    assert found(path) == [("error", pointer, message)]
    assert refused_by_loader(path) == f"{path}: {pointer}: {message}"


@pytest.mark.parametrize("distribution", [None, "ashikhmin-shirley"])
def test_khr_anisotropy_without_ggx_warns(tmp_path, distribution):
    """The default distribution is ashikhmin-shirley, which ignores KHR_materials_anisotropy."""
    def not_ggx(asset):
        extension = asset.json["materials"][1]["extensions"][EXTENSION]
        del extension["distribution"]
        if distribution:
            extension["distribution"] = distribution

    said = f'is "{distribution}"' if distribution else 'defaults to "ashikhmin-shirley"'
    assert found(edited(tmp_path, not_ggx)) == [(
        "warning", f"{EXT1}/distribution",
        f"the material has {KHR_MATERIALS_ANISOTROPY}, but distribution {said}, which ignores it: the scratches "
        f'deform a different lobe (allowed: "distribution": "ggx" to scratch the {KHR_MATERIALS_ANISOTROPY} lobe)')]


def _photo(size: int = 64) -> np.ndarray:
    """A colour photo stand-in: smooth colour gradients plus sensor noise, 8-bit sRGB-like values."""
    rng = np.random.default_rng(3)
    y, x = np.mgrid[0:size, 0:size] / size
    rgb = np.stack([0.3 + 0.5 * x, 0.5 + 0.3 * np.sin(6 * y), 0.2 + 0.4 * x * y], axis=-1)
    return np.clip(255 * (rgb + rng.normal(0, 0.05, rgb.shape)), 0, 255).astype(np.uint8)


def _height_map(size: int = 64) -> np.ndarray:
    """A grey height map (r = g = b) exported as the scratch map by mistake."""
    y, x = np.mgrid[0:size, 0:size] / size
    grey = (255 * (0.5 + 0.5 * np.sin(20 * x) * np.cos(13 * y))).astype(np.uint8)
    return np.repeat(grey[..., None], 3, axis=-1)


@pytest.mark.parametrize("image", [_photo, _height_map], ids=["colour-photo", "grey-height-map"])
def test_a_photo_as_scratch_map_warns(tmp_path, image):
    pixels = image()
    invalid, length_error = normal_map_statistics(pixels)

    def swap(asset):
        asset.json["images"][0] = {"bufferView": asset.add_view(encode_png(pixels)), "mimeType": "image/png"}

    (severity, pointer, message), = found(edited(tmp_path, swap))
    assert (severity, pointer) == ("warning", f"{EXT1}/scratchTexture/index")
    assert message.startswith(f"the scratch map bufferView 6 does not look like a tangent-space normal map: "
                              f"{invalid:.0%} of its texels decode to |n| < 0.5 or z <= 0")
    assert length_error > 0.2, "the stand-ins are as far from unit normals as real photos"


def test_authored_and_deliberately_invalid_scratch_maps_do_not_warn():
    """The thresholds' other side: every map the samples ship, the half-invalid one included."""
    for path in sorted((ROOT / "samples" / "textures").glob("*.png")):
        invalid, length_error = normal_map_statistics(read_png(path))
        assert invalid <= 0.5 and length_error < 1e-3, path.name
