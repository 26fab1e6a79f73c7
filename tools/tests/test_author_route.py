"""The author's route of the README ("Putting the extension on your own asset"), end to end.

Exactly the commands the README shows, as a user would run them, in a temporary folder:

1. a mesh made elsewhere: a trimesh torus written as OBJ (no UVs, no normals map, no tangents);
2. ``burnish material import`` with a generated scratch map sized to a physical density, ggx, and
   a KHR_materials_anisotropy direction texture painted by the author;
3. ``burnish validate``: 0 errors, 0 warnings;
4. ``burnish render``: a lit image;
5. ``burnish convert`` to USD and back: the extension object and the anisotropy texture intact;
6. a glTF-Transform pipeline (``node tools/node/pipeline.mjs``: prune, dedup, resize, GLB);
7. the result still valid, with the extension and the anisotropy texture intact.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from burnish.tools.material.asset import Asset
from burnish.png import encode_png
from burnish.tools.validate.report import EXTENSION, KHR_MATERIALS_ANISOTROPY

ROOT = Path(__file__).resolve().parents[2]
pytest.importorskip("pxr")


def burnish(folder: Path, *argv: str) -> str:
    result = subprocess.run([sys.executable, "-m", "burnish", *argv], cwd=folder, capture_output=True, text=True,
                            timeout=600)
    assert result.returncode == 0, f"burnish {' '.join(argv)}\n{result.stdout}\n{result.stderr}"
    return result.stdout + result.stderr


def materials_with_pixels(path: Path) -> list[dict]:
    """Materials JSON with each textureInfo index replaced by the decoded image's shape and bytes."""
    from burnish.scene.accessors import Buffers
    from burnish.scene.materials import Textures

    asset = Asset.read(path)
    doc = asset.scene_document()
    textures = Textures(doc, Buffers(doc))

    def replace(value):
        if isinstance(value, dict):
            out = {key: replace(item) for key, item in value.items()}
            if isinstance(value.get("index"), int):
                image = textures.texture(value["index"], "/").image
                out["index"] = (image.shape, image.tobytes())
            return out
        return [replace(item) for item in value] if isinstance(value, list) else value

    return replace(asset.json["materials"])


def test_author_route_from_the_readme(tmp_path):
    import trimesh

    assert shutil.which("node"), "Node is needed for the glTF-Transform step (scripts/dev.sh setup)"
    # 1. A mesh from elsewhere, 0.2 m across, without UVs or tangents.
    trimesh.creation.torus(major_radius=0.1, minor_radius=0.03).export(tmp_path / "torus.obj")
    # The author's anisotropy direction map: directions around the ring's axis, strength 0.5 … 1.
    y, x = (np.mgrid[0:32, 0:32] + 0.5) / 32
    angle = np.arctan2(y - 0.5, x - 0.5)
    direction = np.stack([0.5 + 0.5 * np.cos(angle), 0.5 + 0.5 * np.sin(angle), 0.5 + 0.5 * x], -1)
    (tmp_path / "direction.png").write_bytes(encode_png(np.round(255 * direction).astype(np.uint8)))

    # 2. The extension on it, in one step.
    out = burnish(tmp_path, "material", "import", "torus.obj", "-o", "work/torus.gltf", "--uv", "box",
                  "--distribution", "ggx", "--deformation", "smooth", "--scratch-preset", "brushed",
                  "--scratch-size", "128", "--texels-per-metre", "4000",
                  "--anisotropy-strength", "0.6", "--anisotropy-texture", "direction.png")
    assert "burnish validate: 0 errors, 0 warnings" in out
    asset = Asset.read(tmp_path / "work" / "torus.gltf")
    material = asset.json["materials"][0]
    assert material["extensions"][EXTENSION]["distribution"] == "ggx"
    assert "TANGENT" in asset.json["meshes"][0]["primitives"][0]["attributes"]

    # 3. Validate: nothing to fix.
    assert "0 errors, 0 warnings" in burnish(tmp_path, "validate", "work/torus.gltf")
    # 4. Render.
    burnish(tmp_path, "render", "work/torus.gltf", "-o", "torus.exr", "--size", "96", "96")
    from burnish.viewer.output import read_exr

    assert read_exr(tmp_path / "torus.exr")[..., :3].max() > 0.1, "the torus is lit"
    # 5. USD and back.
    burnish(tmp_path, "convert", "work/torus.gltf", "torus.usda")
    burnish(tmp_path, "convert", "torus.usda", "torus-back.gltf")
    original = materials_with_pixels(tmp_path / "work" / "torus.gltf")
    assert materials_with_pixels(tmp_path / "torus-back.gltf") == original
    # 6. A glTF-Transform pipeline.
    result = subprocess.run(["node", str(ROOT / "tools" / "node" / "pipeline.mjs"), "torus-back.gltf",
                             "final/torus.glb", "prune-keep-attributes", "dedup", "resize=64,64"],
                            cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    # 7. Still valid; the extension and the anisotropy texture intact (the scratch map now 64 × 64).
    assert "0 errors, 0 warnings" in burnish(tmp_path, "validate", "final/torus.glb")
    final = materials_with_pixels(tmp_path / "final" / "torus.glb")
    extension, khr = final[0]["extensions"][EXTENSION], final[0]["extensions"][KHR_MATERIALS_ANISOTROPY]
    assert khr == original[0]["extensions"][KHR_MATERIALS_ANISOTROPY]
    assert extension["scratchTexture"]["index"][0][:2] == (64, 64)
    expected = json.loads(json.dumps(Asset.read(tmp_path / "work" / "torus.gltf").json["materials"][0]
                                     ["extensions"][EXTENSION]))
    got = Asset.read(tmp_path / "final" / "torus.glb").json["materials"][0]["extensions"][EXTENSION]
    expected["scratchTexture"].pop("index"), got["scratchTexture"].pop("index")
    assert got == expected
