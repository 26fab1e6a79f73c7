"""glTF-Transform pipelines keep EXT_materials_scratched_anisotropy (tools/node/scratched-anisotropy.mjs).

Every sample goes through real glTF-Transform (one Node process for all, tools/node/pipeline.mjs):

* **copy**: read and write back as .gltf; every material's extension object must come back
  exactly (only ``scratchTexture.index`` may change, and what it points at must be the same pixels);
* **optimise and pack**: prune (keeping attributes), dedup, resize the scratch maps to at most
  64 × 64, write a .glb; the extension object of the material on every primitive must be exactly
  the original's (prune drops unused materials and dedup merges identical ones, so the comparison
  goes primitive by primitive), and the scratch maps must have been resized.

Each output must pass ``burnish validate`` with no errors. A last test pins glTF-Transform's default
prune behaviour, which drops TANGENT for an extension material without a scratch map.
"""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

from burnish.tools.material.asset import Asset
from burnish.tools.validate.check import validate_path
from burnish.tools.validate.report import EXTENSION

ROOT = Path(__file__).resolve().parents[2]
NODE_DIR = ROOT / "tools" / "node"
SAMPLES = sorted([*ROOT.glob("samples/*.gltf"), *ROOT.glob("samples/*.glb")])
RESIZE = 64
PIPELINE = ["prune-keep-attributes", "dedup", {"resize": [RESIZE, RESIZE], "slots": "scratchNormalTexture"}]

if shutil.which("node") is None or not (NODE_DIR / "node_modules" / "@gltf-transform").is_dir():
    pytest.skip("Node and tools/node/node_modules are needed (scripts/dev.sh setup)", allow_module_level=True)


def run_pipelines(jobs: list[dict]) -> None:
    answer = subprocess.run(["node", "pipeline.mjs"], input=json.dumps({"jobs": jobs}).encode(), cwd=NODE_DIR,
                            capture_output=True, timeout=600, check=True)
    failed = [r for r in json.loads(answer.stdout)["results"] if not r["ok"]]
    assert not failed, failed[0]["error"]


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("gltf-transform")
    jobs, made = [], {}
    for sample in SAMPLES:
        copy, packed = folder / f"{sample.stem}-copy.gltf", folder / f"{sample.stem}-optimised.glb"
        jobs.append({"input": str(sample), "output": str(copy), "steps": []})
        jobs.append({"input": str(sample), "output": str(packed), "steps": PIPELINE})
        made[sample.name] = (copy, packed)
    run_pipelines(jobs)
    return made


def scratch_images(asset: Asset) -> dict:
    """texture index -> decoded image, for every scratch map."""
    from burnish.scene.accessors import Buffers
    from burnish.scene.materials import Textures

    doc = asset.scene_document()
    textures = Textures(doc, Buffers(doc))
    return {index: textures.texture(index, "/").image for index in _scratch_indices(asset)}


def _scratch_indices(asset: Asset) -> set[int]:
    return {m["extensions"][EXTENSION]["scratchTexture"]["index"] for m in asset.json.get("materials", [])
            if "scratchTexture" in (m.get("extensions") or {}).get(EXTENSION, {})}


def extension_without_index(material: dict):
    extension = json.loads(json.dumps((material.get("extensions") or {}).get(EXTENSION)))
    if extension and "scratchTexture" in extension:
        extension["scratchTexture"].pop("index")
    return extension


def per_primitive(asset: Asset) -> list:
    materials = asset.json.get("materials", [])
    return [extension_without_index(materials[p["material"]]) if "material" in p else None
            for mesh in asset.json.get("meshes", []) for p in mesh["primitives"]]


@pytest.mark.parametrize("sample", SAMPLES, ids=lambda p: p.name)
def test_copy_keeps_the_extension_exactly(outputs, sample):
    copy, _ = outputs[sample.name]
    original, result = Asset.read(sample), Asset.read(copy)
    assert [extension_without_index(m) for m in result.json.get("materials", [])] == \
        [extension_without_index(m) for m in original.json.get("materials", [])]
    assert EXTENSION in result.json.get("extensionsUsed", []) or not _scratch_indices(original) and \
        EXTENSION not in original.json.get("extensionsUsed", [])
    before, after = scratch_images(original), scratch_images(result)
    for a, b in zip(original.json.get("materials", []), result.json.get("materials", [])):
        info_a = (a.get("extensions") or {}).get(EXTENSION, {}).get("scratchTexture")
        if info_a:
            index_b = b["extensions"][EXTENSION]["scratchTexture"]["index"]
            assert (after[index_b] == before[info_a["index"]]).all(), "the scratch map's pixels are unchanged"
    assert [d.format() for d in validate_path(copy) if d.severity == "error"] == []


@pytest.mark.parametrize("sample", SAMPLES, ids=lambda p: p.name)
def test_prune_dedup_resize_pack_keep_the_extension(outputs, sample):
    _, packed = outputs[sample.name]
    original, result = Asset.read(sample), Asset.read(packed)
    assert packed.read_bytes()[:4] == b"glTF"
    assert per_primitive(result) == per_primitive(original)
    for image in scratch_images(result).values():
        assert max(image.shape[:2]) <= RESIZE, "textureCompress resized the scratch map"
    assert [d.format() for d in validate_path(packed) if d.severity == "error"] == []


def test_default_prune_keeps_tangents_of_scratch_mapped_primitives_only(tmp_path):
    """glTF-Transform keeps TANGENT for texture slots named *normalTexture*: the extension names its
    slot scratchNormalTexture, so primitives with a scratch map keep TANGENT under plain prune
    (texture-tiling: every material has one); extension materials without a scratch map lose it
    (fig03-exponents: none has one), so pipelines need prune's keepAttributes or burnish tangents after."""
    mapped, unmapped = ROOT / "samples" / "texture-tiling.gltf", ROOT / "samples" / "fig03-exponents.gltf"
    run_pipelines([{"input": str(sample), "output": str(tmp_path / f"{sample.stem}.glb"), "steps": ["prune"]}
                   for sample in (mapped, unmapped)])
    for sample, kept in ((mapped, True), (unmapped, False)):
        result = Asset.read(tmp_path / f"{sample.stem}.glb")
        assert {"TANGENT" in p["attributes"] for mesh in result.json["meshes"] for p in mesh["primitives"]} == {kept}


def test_every_output_passes_the_khronos_validator(outputs):
    """The Khronos glTF-Validator (one Node run for all outputs): no errors, no warnings, and only the
    informations every asset with an unknown extension gets (khronos_validator.EXPECTED_INFOS)."""
    from burnish.tools.validate import khronos as khronos_validator

    paths = [path for pair in outputs.values() for path in pair]
    problems = {str(path): khronos_validator.unexpected(report)
                for path, report in zip(paths, khronos_validator.validate(paths))}
    assert {path: found for path, found in problems.items() if found} == {}
