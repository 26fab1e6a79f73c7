"""KHR_materials_anisotropy ``anisotropyTexture`` through glTF → USD → glTF (spec §5.2, §5.7).

The asset: samples/khr-anisotropy-scratches.glb (two ggx-style metals, one with the extension)
with an anisotropyTexture added to both materials: 64 × 64 texels, a swirl of directions and a
checkerboard strength mask (0.25 / 1.0), or one constant direction (1.1 rad) with the same mask.
The swirl must travel as a texture; the constant one is folded into anisotropyRotation.

What the tests prove: the texture and every material property come back identical (JSON and
decoded pixels); the viewer renders the USD stage and the glTF that comes back like the original
(float noise only); and the texture matters (the render without it, which is what the USD looked
like when the converter dropped the texture, differs on thousands of pixels).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from burnish import cli
from burnish.tools.material.asset import Asset
from burnish.png import encode_png
from burnish.tools.validate.report import KHR_MATERIALS_ANISOTROPY

pytest.importorskip("pxr")

ROOT = Path(__file__).resolve().parents[2]
SAMPLE = ROOT / "samples" / "khr-anisotropy-scratches.glb"
SIZE = ("64", "64")
CONSTANT_ANGLE = 1.1
# The USD path stores st = (u, 1 − v) in float32 and back (see test_usd_render.py): a few ulps of
# radiance on a pixel or two, far below one 8-bit step of the displayed image (1/255 of the peak).
RADIANCE_NOISE = 1e-6


def anisotropy_image(constant: bool, n: int = 64) -> np.ndarray:
    y, x = (np.mgrid[0:n, 0:n] + 0.5) / n
    angle = np.full_like(x, CONSTANT_ANGLE) if constant else np.arctan2(y - 0.5, x - 0.5) + np.pi / 2
    strength = 0.25 + 0.75 * (((x * 4).astype(int) + (y * 4).astype(int)) % 2)
    rgb = np.stack([0.5 + 0.5 * np.cos(angle), 0.5 + 0.5 * np.sin(angle), strength], -1)
    return np.round(rgb * 255).astype(np.uint8)


def textured_asset(path: Path, constant: bool, *, with_texture: bool = True) -> Path:
    asset = Asset.read(SAMPLE)
    if with_texture:
        view = asset.add_view(encode_png(anisotropy_image(constant)))
        asset.json["images"].append({"bufferView": view, "mimeType": "image/png", "name": "anisotropy"})
        asset.json["textures"].append({"source": len(asset.json["images"]) - 1, "sampler": 0})
        for material in asset.json["materials"]:
            material["extensions"][KHR_MATERIALS_ANISOTROPY]["anisotropyTexture"] = {
                "index": len(asset.json["textures"]) - 1}
    asset.write(path)
    return path


def burnish(*argv) -> None:
    assert cli.main([str(a) for a in argv]) == 0


def render(asset: Path) -> np.ndarray:
    from burnish.viewer.output import read_exr

    out = asset.with_name(asset.name + ".exr")
    burnish("render", asset, "-o", out, "--size", *SIZE)
    return read_exr(out)


def materials_with_pixels(path: Path) -> list[dict]:
    """The materials' JSON with every textureInfo ``index`` replaced by its decoded pixels' bytes
    (texture tables are renumbered by the round trip; what they hold must not change)."""
    from burnish.scene.accessors import Buffers
    from burnish.scene.materials import Textures

    asset = Asset.read(path)
    doc = asset.scene_document()
    textures = Textures(doc, Buffers(doc))

    def replace(value):
        if isinstance(value, dict):
            out = {key: replace(item) for key, item in value.items()}
            if isinstance(value.get("index"), int) and "index" in value:
                out["index"] = textures.texture(value["index"], "/").image.tobytes()
            return out
        if isinstance(value, list):
            return [replace(item) for item in value]
        return value

    return replace(asset.json["materials"])


@pytest.fixture(scope="module", params=[False, True], ids=["swirl", "constant-direction"])
def round_trip(request, tmp_path_factory):
    folder = tmp_path_factory.mktemp("anisotropy-texture")
    original = textured_asset(folder / "asset.glb", request.param)
    stage, back = folder / "asset.usda", folder / "back.gltf"
    burnish("convert", original, stage)
    burnish("convert", stage, back)
    return request.param, original, stage, back


def test_anisotropy_texture_comes_back_identical(round_trip):
    _, original, _, back = round_trip
    assert materials_with_pixels(back) == materials_with_pixels(original)


def test_usd_node_gets_the_texture_or_the_folded_direction(round_trip):
    from pxr import Usd, UsdShade

    constant, _, stage_path, _ = round_trip
    stage = Usd.Stage.Open(str(stage_path))
    node = UsdShade.Shader(stage.GetPrimAtPath("/World/Looks/khr_anisotropy_with_scratches/ScratchedAnisotropy"))
    texture = UsdShade.Shader(stage.GetPrimAtPath("/World/Looks/khr_anisotropy_with_scratches/AnisotropyTexture"))
    source, = node.GetInput("anisotropyTexture").GetConnectedSources()[0]
    assert source.source.GetPath() == texture.GetPath() and source.sourceName == "rgb"
    rotation = node.GetInput("anisotropyRotation").Get()
    scale, bias = tuple(texture.GetInput("scale").Get()), tuple(texture.GetInput("bias").Get())
    if constant:
        # The direction the 8-bit texel holds, not CONSTANT_ANGLE itself: (r, g) were rounded.
        r, g, _ = anisotropy_image(True)[0, 0] / 255.0
        assert rotation == pytest.approx(0.4 + math.atan2(2 * g - 1, 2 * r - 1), abs=1e-6)
        assert (scale, bias) == ((0, 0, 1, 1), (1, 0, 0, 0))
    else:
        assert rotation == pytest.approx(0.4, abs=1e-7)
        assert (scale, bias) == ((2, 2, 1, 1), (-1, -1, 0, 0))


def test_usd_and_round_tripped_gltf_render_like_the_original(round_trip, tmp_path):
    constant, original, stage, back = round_trip
    reference = render(original)
    assert reference.max() > 1.0, "the lit metal shows"
    for other in (render(stage), render(back)):
        assert np.abs(other - reference).max() <= RADIANCE_NOISE * reference.max()
    # Before this conversion existed the USD rendered as if the texture were deleted: that differs.
    dropped = render(textured_asset(tmp_path / "dropped.glb", constant, with_texture=False))
    changed = np.abs(dropped - reference).max(axis=-1) > 0.01 * reference.max()
    assert changed.sum() > 200, "the anisotropy texture changes the picture"
