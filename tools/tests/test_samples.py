"""The sample assets under samples/: current, deterministic, valid, rejected where they must be.

The staleness check rebuilds *everything* (about 5 s on the CI machine: the scratch maps take
~0.1 s each, the environments ~2 s, MikkTSpace one Node run), so it compares the real bytes
rather than hashing generator parameters; PNG and EXR bytes depend on the zlib/OpenEXR builds,
which the pinned wheels fix.
"""

from __future__ import annotations

import json
import math
import struct
from pathlib import Path

import numpy as np
import pytest

from burnish.tools.validate import khronos as khronos_validator
from burnish.tools.samples import build, environments, geometry, materials, mikktspace, textures
from burnish.tools.samples.scenes import all_invalid, all_samples
from burnish.tools.samples.scenes.features import rotation_uv_transform
from burnish.tools.samples.scenes.hard import CLAMP_TARGETS, clamp_scale, delta_at_scale
from burnish.tools.samples.scenes.invalid import FOLDER, expected_text, loader_message
from burnish.tools.validate.check import validate_bytes, validate_path

REPO = build.REPO
SAMPLES = build.SAMPLES_DIR
VALID = all_samples()
INVALID = all_invalid()
EXTENSION = materials.EXTENSION
# Float32 data normalized in float64 then rounded: length and orthogonality within a few ulps.
UNIT_TOLERANCE = 1e-5


# ------------------------------------------------------------------- reading our assets


def read_asset(path: Path) -> tuple[dict, bytes]:
    """(glTF JSON, buffer 0 bytes) of a sample (.gltf with an external .bin, or .glb)."""
    data = path.read_bytes()
    if path.suffix == ".glb":
        json_length = struct.unpack_from("<I", data, 12)[0]
        document = json.loads(data[20:20 + json_length])
        bin_start = 20 + json_length
        bin_length = struct.unpack_from("<I", data, bin_start)[0]
        return document, data[bin_start + 8:bin_start + 8 + bin_length]
    document = json.loads(data)
    buffers = document.get("buffers", [])
    return document, (path.parent / buffers[0]["uri"]).read_bytes() if buffers else b""


COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}
DTYPES = {5126: "<f4", 5123: "<u2", 5125: "<u4"}


def accessor(document: dict, binary: bytes, index: int) -> np.ndarray:
    acc = document["accessors"][index]
    view = document["bufferViews"][acc["bufferView"]]
    n = COMPONENTS[acc["type"]]
    array = np.frombuffer(binary, DTYPES[acc["componentType"]], acc["count"] * n,
                          view.get("byteOffset", 0) + acc.get("byteOffset", 0))
    return array.reshape(acc["count"], n) if n > 1 else array


def sample_path(sample) -> Path:
    return SAMPLES / sample.file


# --------------------------------------------------------------------------- build


def test_committed_samples_are_current():
    result = build.check(SAMPLES)
    problems = ([f"stale {name} ({result.notes[name]})" for name in result.stale]
                + [f"missing {name}" for name in result.missing] + [f"not built {name}" for name in result.extra])
    assert result.ok, "run `burnish samples build`: " + "; ".join(problems)


def test_build_is_deterministic_for_a_cheap_subset(tmp_path):
    subset = ["fig03-exponents", "rotation-test", "khr-anisotropy-scratches", "hard-invalid-texels", "truncated"]
    first = build.build(tmp_path / "one", subset)
    second = build.build(tmp_path / "two", subset)
    assert sorted(first) == sorted(second)
    assert {"usd/fig03-exponents.usdc", "usd/khr-anisotropy-scratches.usdc"} <= set(first), "the USD twins too"
    for relative in first:
        assert (tmp_path / "one" / relative).read_bytes() == (tmp_path / "two" / relative).read_bytes(), relative


def test_only_rejects_unknown_names():
    from burnish.errors import UsageError

    with pytest.raises(UsageError, match="unknown sample: no-such-sample"):
        build.plan(["no-such-sample"])


def test_samples_fit_the_size_budget():
    assert build.total_bytes(SAMPLES) < build.BUDGET_BYTES


def test_cli_list_names_every_sample(capsys):
    from burnish.cli import main

    assert main(["samples", "list"]) == 0
    out = capsys.readouterr().out
    for sample in VALID:
        assert sample.name in out
    for sample in INVALID:
        assert f"invalid/{sample.name}" in out


# ----------------------------------------------------------------------- validation


@pytest.mark.parametrize("sample", VALID, ids=lambda s: s.name)
def test_valid_sample_passes_burnish_validate(sample):
    diagnostics = validate_path(sample_path(sample))
    assert [d.format() for d in diagnostics] == []


def test_valid_samples_pass_the_khronos_validator():
    missing = khronos_validator.available()
    assert missing is None, f"{missing} (CI runs scripts/dev.sh setup, which installs it)"
    reports = khronos_validator.validate([sample_path(s) for s in VALID])
    for sample, report in zip(VALID, reports):
        counts = khronos_validator.counts(report)
        assert counts["errors"] == 0 and counts["warnings"] == 0, (sample.name, khronos_validator.messages(report, 1))
        assert khronos_validator.unexpected(report) == [], sample.name


def _expected(sample, tool: str) -> list[str]:
    text = (SAMPLES / "invalid" / f"{sample.name}.expected.txt").read_text()
    lines = [line[len(tool) + 2:] for line in text.splitlines() if line.startswith(f"{tool}: ")]
    return [line for line in lines if not line.startswith("(no error")]


@pytest.mark.parametrize("sample", INVALID, ids=lambda s: s.name)
def test_invalid_sample_sidecar_matches_the_catalog(sample):
    assert (SAMPLES / "invalid" / f"{sample.name}.expected.txt").read_text() == expected_text(sample)


@pytest.mark.parametrize("sample", INVALID, ids=lambda s: s.name)
def test_invalid_sample_gets_the_documented_validate_messages(sample):
    path = SAMPLES / "invalid" / sample.file
    diagnostics = validate_bytes(path.read_bytes(), file=f"{FOLDER}/{sample.file}")
    assert [d.format() for d in diagnostics] == _expected(sample, "validate")


@pytest.mark.parametrize("sample", INVALID, ids=lambda s: s.name)
def test_invalid_sample_is_rejected_by_the_loader(sample, monkeypatch):
    from burnish.scene import gltf
    from burnish.scene.errors import SceneError

    monkeypatch.chdir(REPO)          # the message names the file as given: samples/invalid/FILE
    with pytest.raises(SceneError) as caught:
        gltf.load(f"{FOLDER}/{sample.file}")
    assert str(caught.value) == loader_message(sample)
    assert _expected(sample, "loader") == [loader_message(sample)]


def test_every_invalid_sample_is_rejected_by_validate_or_by_the_loader():
    for sample in INVALID:
        assert sample.validate or sample.loader, sample.name


# --------------------------------------------------------------------- asset content


def _documents():
    for sample in VALID:
        yield sample, *read_asset(sample_path(sample))


def test_primitives_with_the_extension_have_unit_orthogonal_tangents():
    for sample, document, binary in _documents():
        users = {i for i, mat in enumerate(document.get("materials", [])) if EXTENSION in mat.get("extensions", {})}
        for mesh in document.get("meshes", []):
            for prim in mesh["primitives"]:
                attributes = prim["attributes"]
                if prim.get("material") in users:
                    assert "NORMAL" in attributes and "TANGENT" in attributes, (sample.name, mesh["name"])
                if "TANGENT" not in attributes:
                    continue
                n = accessor(document, binary, attributes["NORMAL"]).astype(np.float64)
                t = accessor(document, binary, attributes["TANGENT"]).astype(np.float64)
                where = (sample.name, mesh["name"])
                assert np.abs(np.linalg.norm(n, axis=1) - 1.0).max() < UNIT_TOLERANCE, where
                assert np.abs(np.linalg.norm(t[:, :3], axis=1) - 1.0).max() < UNIT_TOLERANCE, where
                assert np.abs(np.sum(n * t[:, :3], axis=1)).max() < UNIT_TOLERANCE, where
                assert set(np.unique(t[:, 3])) <= {-1.0, 1.0}, where


def test_every_extension_material_has_the_core_fallback_of_eq_29():
    for sample, document, _ in _documents():
        assert EXTENSION in document["extensionsUsed"], sample.name
        assert EXTENSION not in document.get("extensionsRequired", []), sample.name
        for material in document["materials"]:
            extension = material.get("extensions", {}).get(EXTENSION)
            if extension is None:
                continue
            core = material["pbrMetallicRoughness"]
            # The extension and its fallback share metallic (spec eq. (16), (40)), so any value is a valid
            # fallback; core-inputs has 0 and 0.5 on purpose (issue 12 item 8), the other samples 1.
            assert 0 <= core.get("metallicFactor", 1.0) <= 1, (sample.name, material["name"])
            distribution = extension.get("distribution", "ashikhmin-shirley")
            if distribution == "ashikhmin-shirley":
                ex, ey = extension.get("exponents", [100, 100])
                want = (math.sqrt(2 / (ex + 2)) * math.sqrt(2 / (ey + 2))) ** 0.25
            elif distribution == "ward":
                ax, ay = extension.get("wardRoughness", [0.2, 0.2])
                want = (ax * ay) ** 0.25
            else:
                continue            # ggx: the core roughness is the input itself
            assert core["roughnessFactor"] == pytest.approx(want, rel=1e-9), (sample.name, material["name"])


def _aspect(camera: dict) -> float:
    if camera["type"] == "perspective":
        return camera["perspective"]["aspectRatio"]
    return camera["orthographic"]["xmag"] / camera["orthographic"]["ymag"]


def test_cameras_frame_the_suggested_render_size():
    for sample, document, _ in _documents():
        assert document.get("cameras"), sample.name
        for camera in document["cameras"]:
            assert _aspect(camera) == pytest.approx(sample.size[0] / sample.size[1], rel=1e-6), sample.name
        for view in sample.views:
            assert view.camera < len(document["cameras"])


def test_index_lists_every_sample_with_existing_files():
    index = json.loads((SAMPLES / "index.json").read_text())
    assert [s["name"] for s in index["samples"]] == [s.name for s in VALID]
    for record in index["samples"]:
        assert (SAMPLES / record["file"]).is_file()
        for view in record["views"]:
            assert view["environment"] is None or (SAMPLES / view["environment"]).is_file()
        for texture in record["textures"]:
            assert (SAMPLES / texture).is_file()


# ------------------------------------------------------------------------- geometry


MESHES = {"sphere": lambda: geometry.uv_sphere(1.0, 32, 16), "plane": lambda: geometry.plane(1.0, 1.0, segments=3),
          "slanted-plane": lambda: geometry.plane(1.0, 1.0, uv_angle=0.5, segments=2),
          "mirrored-plane": lambda: geometry.plane(1.0, 1.0, uv_scale=(-2.0, 2.0), segments=2),   # w = −1
          "torus": lambda: geometry.torus(1.0, 0.3, 32, 16), "kettle-body": geometry.kettle_body,
          "knob": geometry.knob, "bowl": geometry.bowl}


@pytest.mark.parametrize("name", sorted(MESHES))
def test_analytic_meshes_are_consistent_outward_and_follow_the_uv_frame(name):
    import trimesh

    mesh = MESHES[name]()
    faces = mesh.indices.reshape(-1, 3)
    tri = trimesh.Trimesh(mesh.positions, faces, process=False)
    assert tri.is_winding_consistent
    assert (tri.area_faces > 1e-12).all(), "degenerate triangles"
    # Face normals agree with the vertex normals (outward, counter-clockwise triangles).
    assert (np.sum(tri.face_normals * mesh.normals[faces].mean(axis=1), axis=1) > 0).all()
    # T follows +u and B = cross(N, T)·w follows −v (image up), per triangle.
    p, uv = mesh.positions.astype(np.float64), mesh.texcoords[0].astype(np.float64)
    e1, e2 = p[faces[:, 1]] - p[faces[:, 0]], p[faces[:, 2]] - p[faces[:, 0]]
    d1, d2 = uv[faces[:, 1]] - uv[faces[:, 0]], uv[faces[:, 2]] - uv[faces[:, 0]]
    det = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    ok = np.abs(det) > 1e-12
    dpdu = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) / np.where(ok, det, 1.0)[:, None]
    dpdv = (e2 * d1[:, :1] - e1 * d2[:, :1]) / np.where(ok, det, 1.0)[:, None]
    t = mesh.tangents[faces[:, 0]].astype(np.float64)
    b = np.cross(mesh.normals[faces[:, 0]].astype(np.float64), t[:, :3]) * t[:, 3:]
    assert (np.sum(t[:, :3] * dpdu, axis=1)[ok] > 0).all()
    assert (np.sum(b * -dpdv, axis=1)[ok] > 0).all()


def test_mikktspace_agrees_with_the_analytic_plane_tangents():
    """glTF-Transform's MikkTSpace (w flipped for glTF's v-down uv) gives T = +u, w = +1 on a plane,
    the same convention as the analytic meshes."""
    plane = geometry.plane(1.0, 1.0, uv_angle=0.3, segments=2)
    (mikk,) = mikktspace.with_tangents([(plane.positions, plane.normals, plane.texcoords[0],
                                         plane.indices.reshape(-1, 3), "plane")])
    assert np.allclose(mikk.tangents, plane.tangents[0], atol=1e-6)


def test_weld_keeps_first_appearance_order():
    plane = geometry.plane(1.0, 1.0, segments=1)
    corners = plane.indices
    flat = geometry.Mesh(plane.positions[corners], plane.normals[corners], plane.tangents[corners],
                         [plane.texcoords[0][corners]], np.arange(len(corners), dtype=np.uint32))
    welded = mikktspace.weld(flat)
    assert welded.vertex_count == 4
    assert np.array_equal(welded.positions[welded.indices], flat.positions)


# --------------------------------------------------------------- textures, environments


def test_invalid_texel_codes_decode_to_invalid_normals():
    """Each kind is rejected by spec eq. (19): |n|² < 0.25 or n.z ≤ 0."""
    for kind, code in textures.INVALID_TEXELS.items():
        n = textures.decode(code)
        assert float(n @ n) < 0.25 or n[2] <= 0.0, kind


def test_constant_maps_decode_to_their_delta():
    for spec in textures.TEXTURES.values():
        if spec.maker != "constant":
            continue
        magnitude, angle = spec.args
        n = textures.decode(spec.pixels()[0, 0])
        delta = n[:2] / np.linalg.norm(n)
        want = magnitude * np.array([math.cos(math.radians(angle)), math.sin(math.radians(angle))])
        assert np.allclose(delta, want, atol=5e-5), spec.name


def test_clamp_scales_reach_their_target_delta():
    for target in CLAMP_TARGETS:
        assert delta_at_scale(clamp_scale(target)) == pytest.approx(target, abs=1e-6)


def test_rotation_test_texture_transform_turns_about_the_plate_centre():
    """KHR_texture_transform (ratified GLSL): uv' = offset + [[c, s], [−s, c]] uv; the centre stays."""
    transform = rotation_uv_transform(math.radians(30.0))
    r = transform["rotation"]
    matrix = np.array([[math.cos(r), math.sin(r)], [-math.sin(r), math.cos(r)]])
    centre = np.array([0.5, 0.5])
    assert np.allclose(np.array(transform["offset"]) + matrix @ centre, centre)


def _read_exr(path: Path) -> np.ndarray:
    import OpenImageIO as oiio

    image = oiio.ImageInput.open(str(path))
    try:
        return image.read_image("float")
    finally:
        image.close()


def test_environments_are_equirectangular_and_have_their_range():
    for spec in environments.ENVIRONMENTS.values():
        image = _read_exr(SAMPLES / "environments" / f"{spec.name}.exr")
        height, width = image.shape[:2]
        assert width == 2 * height and width <= 1024, spec.name
        assert np.isfinite(image).all() and (image >= 0).all(), spec.name
    assert environments.dynamic_range_stops(_read_exr(SAMPLES / "environments" / "studio.exr")) >= 16.0
    assert (_read_exr(SAMPLES / "environments" / "white.exr") == 1.0).all()


def test_environment_directions_follow_the_scene_model_mapping():
    """burnish/scene/model.py: u = ½ + atan2(d.x, −d.z)/2π, v = acos(d.y)/π, row 0 the zenith."""
    height, width, s = 8, 16, environments.SUPERSAMPLE
    d = environments.directions(height, width, slice(2, 5))
    sub = (np.arange(s) + 0.5) / s
    v_want = ((np.arange(2, 5)[:, None] + sub) / height).ravel()
    u_want = ((np.arange(width)[:, None] + sub) / width).ravel()
    u = 0.5 + np.arctan2(d[..., 0], -d[..., 2]) / (2 * np.pi)
    v = np.arccos(np.clip(d[..., 1], -1, 1)) / np.pi
    assert np.allclose(v, v_want[:, None], atol=1e-12)
    assert np.allclose(np.mod(u - u_want[None, :] + 0.5, 1.0) - 0.5, 0.0, atol=1e-12)
