"""``burnish material`` and ``burnish tangents`` (tools/material/).

Each test names the asset it edits and what must hold afterwards: the rest of the asset byte for
byte, the texture scale a density asks for on a mesh of known size, the eq. (29) fallback from the
reference model, tangents that pass the validator (split at a mirrored-UV seam where they must
differ), and errors that say what to fix.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from burnish import cli
from burnish.conformance.model.brdf import fallback_roughness
from burnish.errors import UsageError
from burnish.tools.material import edit as material_edit
from burnish.tools.material.asset import Asset
from burnish.tools.validate.check import validate_path
from burnish.tools.validate.report import EXTENSION, KHR_MATERIALS_ANISOTROPY, KHR_TEXTURE_TRANSFORM

ROOT = Path(__file__).resolve().parents[2]
LAMP = ROOT / "samples" / "khr-anisotropy-scratches.glb"


def burnish(*argv) -> int:
    return cli.main([str(a) for a in argv])


def test_set_on_a_glb_keeps_every_other_byte(tmp_path):
    """khr-anisotropy-scratches.glb, material 0 only: the BIN chunk grows at the end, nothing else moves."""
    out = tmp_path / "lamp.glb"
    assert burnish("material", "set", LAMP, "-o", out, "--material", "khr-anisotropy", "--distribution", "ggx",
                   "--scratch-preset", "pits", "--scratch-size", "128") == 0
    before, after = Asset.read(LAMP), Asset.read(out)
    assert bytes(after.glb_bin[:len(before.glb_bin)]) == bytes(before.glb_bin)
    for key in ("accessors", "bufferViews", "images", "textures", "samplers"):
        assert after.json[key][:len(before.json[key])] == before.json[key], key
    for key in set(before.json) - {"accessors", "bufferViews", "images", "textures", "samplers", "materials",
                                   "buffers", "extensionsUsed"}:
        assert after.json[key] == before.json[key], key
    assert after.json["materials"][1] == before.json["materials"][1], "the other material is untouched"
    edited = after.json["materials"][0]
    assert edited["extensions"][KHR_MATERIALS_ANISOTROPY] == before.json["materials"][0]["extensions"][
        KHR_MATERIALS_ANISOTROPY], "the other extension on the edited material is untouched"
    assert edited["extensions"][EXTENSION]["distribution"] == "ggx"
    assert edited["pbrMetallicRoughness"] == before.json["materials"][0]["pbrMetallicRoughness"], \
        "ggx keeps the core roughness"
    assert [d for d in validate_path(out) if d.severity == "error"] == []


def test_set_on_a_gltf_in_another_folder_copies_its_files_and_adds_one_buffer(tmp_path):
    out = tmp_path / "elsewhere" / "fig03.gltf"
    assert burnish("material", "set", ROOT / "samples" / "fig03-exponents.gltf", "-o", out,
                   "--material", "ex20-ey800", "--exponents", "50", "400") == 0
    document = json.loads(out.read_text())
    assert (out.parent / "fig03-exponents.bin").read_bytes() == (ROOT / "samples" / "fig03-exponents.bin").read_bytes()
    extension = document["materials"][1]["extensions"][EXTENSION]
    assert extension["exponents"] == [50.0, 400.0]
    # Spec eq. (29), computed by the reference model (not re-derived here).
    assert document["materials"][1]["pbrMetallicRoughness"]["roughnessFactor"] == \
        fallback_roughness("ashikhmin-shirley", (50.0, 400.0))
    assert [d for d in validate_path(out) if d.severity == "error"] == []


def test_invalid_parameters_are_refused_before_writing(tmp_path):
    out = tmp_path / "bad.glb"
    with pytest.raises(UsageError, match=r"/materials/1/extensions/EXT_materials_scratched_anisotropy/exponents/0: "
                                         r"-3 is below 0"):
        material_edit.apply_extension(Asset.read(LAMP), [1], {"exponents": [-3, 10]})
    assert not out.exists()


def test_choosing_materials_names_the_choices(tmp_path):
    asset = Asset.read(LAMP)
    assert material_edit.select_materials(asset, [], all_metallic=True) == [0, 1]
    assert material_edit.select_materials(asset, ["khr-anisotropy-with-scratches"]) == [1]
    with pytest.raises(UsageError, match=r"has 2 materials; choose with --material .* 0 'khr-anisotropy', "
                                         r"1 'khr-anisotropy-with-scratches'"):
        material_edit.select_materials(asset, [])
    with pytest.raises(UsageError, match="no material named or numbered 'steel'"):
        material_edit.select_materials(asset, ["steel"])


def _plane_obj(path: Path, width: float, depth: float) -> Path:
    """A width × depth metre plane in x–z, facing +y, two triangles, no UVs."""
    path.write_text(f"v 0 0 0\nv {width} 0 0\nv {width} 0 {-depth}\nv 0 0 {-depth}\nf 1 2 3\nf 1 3 4\n")
    return path


def test_density_becomes_the_texture_scale_on_a_plane_of_known_size(tmp_path):
    """2 m × 1 m plane, box UVs (1 UV unit = 1 m exactly on an axis-aligned plane), 128² map."""
    mesh = _plane_obj(tmp_path / "plane.obj", 2.0, 1.0)
    out = tmp_path / "plane.gltf"
    assert burnish("material", "import", mesh, "-o", out, "--scratch-preset", "directional", "--scratch-size", "128",
                   "--texels-per-metre", "512") == 0
    asset = Asset.read(out)
    assert material_edit.uv_scale(asset, 0) == pytest.approx(1.0, rel=1e-6)
    info = asset.json["materials"][0]["extensions"][EXTENSION]["scratchTexture"]
    # 512 texels per metre, 128 texels per repeat, 1 m per UV unit: 4 repeats per UV unit.
    assert info["extensions"][KHR_TEXTURE_TRANSFORM]["scale"] == pytest.approx([4.0, 4.0], rel=1e-6)
    assert KHR_TEXTURE_TRANSFORM in asset.json["extensionsUsed"]


def test_scratches_per_metre_uses_the_pit_count(tmp_path):
    """N scratches per metre = N² pits per m²: a map of P pits repeats N / √P times per metre."""
    mesh = _plane_obj(tmp_path / "plane.obj", 1.0, 1.0)
    params = material_edit.ScratchMap.generate("random", size=128, seed=0)
    out = tmp_path / "plane.glb"
    assert burnish("material", "import", mesh, "-o", out, "--scratch-preset", "random", "--scratch-size", "128",
                   "--scratches-per-metre", "300") == 0
    scale = Asset.read(out).json["materials"][0]["extensions"][EXTENSION]["scratchTexture"]["extensions"][
        KHR_TEXTURE_TRANSFORM]["scale"]
    assert scale == pytest.approx([300 / np.sqrt(params.pits)] * 2, rel=1e-6)


def _two_quads_sharing_a_mirrored_edge(path: Path) -> Path:
    """Two quads side by side sharing their middle edge's vertices, the right one with mirrored u.

    The shared vertices need tangent +x on the left and −x on the right, so MikkTSpace splits them.
    """
    positions = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0], [1, 1, 0], [2, 1, 0]], np.float32)
    normals = np.tile(np.array([0, 0, 1], np.float32), (6, 1))
    uv = np.array([[0, 1], [1, 1], [0, 1], [0, 0], [1, 0], [0, 0]], np.float32)    # u mirrored on the right
    indices = np.array([0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4], np.uint16)
    blobs = [positions, normals, uv, indices]
    data, views, offset = b"", [], 0
    for blob in blobs:
        raw = blob.tobytes()
        views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(raw)})
        data += raw + b"\0" * (-len(raw) % 4)
        offset = len(data)
    (path.parent / "quads.bin").write_bytes(data)
    document = {
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "buffers": [{"uri": "quads.bin", "byteLength": len(data)}], "bufferViews": views,
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 6, "type": "VEC3", "min": [0, 0, 0], "max": [2, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 6, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 6, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5123, "count": 12, "type": "SCALAR"}],
        "materials": [{"name": "steel", "pbrMetallicRoughness": {"metallicFactor": 1.0}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3,
                                    "material": 0}]}],
    }
    path.write_text(json.dumps(document))
    return path


def test_tangents_split_vertices_at_a_mirrored_seam_and_validate(tmp_path):
    source = _two_quads_sharing_a_mirrored_edge(tmp_path / "quads.gltf")
    out = tmp_path / "out" / "quads.gltf"
    assert burnish("material", "set", source, "-o", out, "--exponents", "400", "40") == 0
    assert [d.format() for d in validate_path(out) if d.severity == "error"] == []
    from burnish.scene.gltf import load

    primitive = load(out).instances[0].primitive
    assert len(primitive.positions) == 8, "the two shared vertices are split"
    left = primitive.positions[:, 0] < 1 - 1e-6
    right = primitive.positions[:, 0] > 1 + 1e-6
    assert np.allclose(primitive.tangents[left, 0], 1.0, atol=1e-5)
    assert np.allclose(primitive.tangents[right, 0], -1.0, atol=1e-5)


def test_tangents_without_seams_add_only_a_tangent_accessor(tmp_path):
    """missing-tangent.gltf: one quad; indices and every other accessor stay as they are."""
    source = ROOT / "samples" / "invalid" / "missing-tangent.gltf"
    out = tmp_path / "fixed.gltf"
    assert burnish("tangents", source, "-o", out) == 0
    before, after = json.loads(source.read_text()), json.loads(out.read_text())
    primitive = after["meshes"][0]["primitives"][0]
    assert {k: v for k, v in primitive["attributes"].items() if k != "TANGENT"} == \
        before["meshes"][0]["primitives"][0]["attributes"]
    assert after["accessors"][:len(before["accessors"])] == before["accessors"]
    assert [d for d in validate_path(out) if d.severity == "error"] == []


@pytest.mark.parametrize("suffix", [".stl", ".ply", ".obj"])
def test_import_reads_the_formats_trimesh_reads(tmp_path, suffix):
    """A trimesh icosphere written as STL, PLY and OBJ becomes a valid asset with the extension."""
    import trimesh

    mesh = tmp_path / f"ball{suffix}"
    trimesh.creation.icosphere(subdivisions=1, radius=0.05).export(mesh)
    out = tmp_path / "ball.glb"
    assert burnish("material", "import", mesh, "-o", out, "--exponents", "300", "30") == 0
    asset = Asset.read(out)
    assert asset.json["materials"][0]["extensions"][EXTENSION] == {"exponents": [300.0, 30.0]}
    assert EXTENSION in asset.json["extensionsUsed"]
    assert [d for d in validate_path(out)] == []
