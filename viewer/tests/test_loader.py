"""Tests of the glTF loader (``burnish.scene.gltf``) and the environment loader: what is read.

Every asset is built in ``tmp_path`` with ``gltf_builder``. This file checks what is read
(transforms, accessors, images, materials, cameras, lights, environment maps);
test_loader_hostile.py breaks a clean asset one way at a time.
"""

from __future__ import annotations

import copy
import json
import math
import os

import numpy as np
import pytest

from burnish.errors import UsageError
from burnish.scene.environment import load_environment
from burnish.scene.errors import SceneError
from burnish.scene.gltf import load
from burnish.scene.model import (CLAMP_TO_EDGE, MIRRORED_REPEAT, Environment, ScratchedAnisotropy,
                                 TextureTransform)

from .gltf_builder import (BYTE, EXTENSION, RGBA, SHORT, UNSIGNED_BYTE, UNSIGNED_SHORT, GltfBuilder,
                           constant_normal_map, cube, quad, quad_builder, scratched_quad, write_float_image,
                           write_png)


def single(scene):
    assert len(scene.instances) == 1
    return scene.instances[0].primitive


# ------------------------------------------------------------------ reading


def test_quad_gltf_reads_every_attribute_and_the_image_exactly(tmp_path):
    scene = load(quad_builder().write_gltf(tmp_path / "quad.gltf"))
    primitive, expected = single(scene), quad()
    np.testing.assert_array_equal(primitive.positions, expected.positions)
    np.testing.assert_array_equal(primitive.normals, expected.normals)
    np.testing.assert_array_equal(primitive.tangents, expected.tangents)
    np.testing.assert_array_equal(primitive.texcoords[0], expected.texcoords[0])
    np.testing.assert_array_equal(primitive.indices, expected.indices)
    assert primitive.positions.dtype == np.float32 and primitive.indices.dtype == np.uint32
    texture = scene.materials[primitive.material].base_color_texture.texture
    # Straight alpha, no premultiplication, no colour conversion.
    np.testing.assert_array_equal(texture.image, RGBA)
    assert texture.image.dtype == np.uint8 and texture.name == "image0.png"
    assert scene.warnings == []


def test_glb_with_image_in_buffer_view_matches_gltf(tmp_path):
    builder = GltfBuilder()
    texture = builder.texture(builder.image(RGBA, embed="buffer-view"))
    material = builder.material(pbrMetallicRoughness={"baseColorTexture": {"index": texture}})
    builder.scene([builder.node(mesh=builder.mesh(cube(), material=material))])
    glb, gltf = load(builder.write_glb(tmp_path / "cube.glb")), load(builder.write_gltf(tmp_path / "cube.gltf"))
    for a, b in zip((single(glb).positions, single(glb).indices, single(glb).tangents),
                    (single(gltf).positions, single(gltf).indices, single(gltf).tangents)):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(glb.materials[0].base_color_texture.texture.image, RGBA)
    assert glb.materials[0].base_color_texture.texture.name == "bufferView 0"
    assert len(single(glb).indices) == 36 and glb.warnings == []


def test_data_uri_buffer_and_image(tmp_path):
    builder = GltfBuilder()
    texture = builder.texture(builder.image(RGBA, embed="data-uri"))
    builder.scene([builder.node(mesh=builder.mesh(
        quad(), material=builder.material(emissiveTexture={"index": texture})))])
    path = builder.write_gltf(tmp_path / "embedded.gltf", buffer="data-uri")
    assert sorted(os.listdir(tmp_path)) == ["embedded.gltf"]   # nothing external
    scene = load(path)
    np.testing.assert_array_equal(single(scene).positions, quad().positions)
    np.testing.assert_array_equal(scene.materials[0].emissive_texture.texture.image, RGBA)


def test_16_bit_png_stays_uint16(tmp_path):
    scene = load(scratched_quad(tmp_path, delta=(0.3, -0.2)))
    image = scene.materials[0].scratched.scratch.texture.image
    assert image.dtype == np.uint16 and scene.materials[0].scratched.scratch.texture.bits == 16
    np.testing.assert_array_equal(image, constant_normal_map((0.3, -0.2)))


def test_jpeg_image_is_read(tmp_path):
    import OpenImageIO as oiio

    path = tmp_path / "grey.jpg"
    output = oiio.ImageOutput.create(str(path))
    output.open(str(path), oiio.ImageSpec(8, 8, 3, "uint8"))
    output.write_image(np.full((8, 8, 3), 128, np.uint8))
    output.close()
    builder = GltfBuilder()
    builder.json["images"] = [{"uri": "grey.jpg"}]
    texture = builder.texture(0)
    builder.scene([builder.node(mesh=builder.mesh(
        quad(), material=builder.material(pbrMetallicRoughness={"baseColorTexture": {"index": texture}})))])
    image = load(builder.write_gltf(tmp_path / "jpeg.gltf")).materials[0].base_color_texture.texture.image
    assert image.shape == (8, 8, 3) and image.dtype == np.uint8
    assert np.abs(image.astype(int) - 128).max() <= 1


def test_trs_and_matrix_compose_parent_first(tmp_path):
    builder = GltfBuilder()
    mesh = builder.mesh(quad())
    child_matrix = np.array([[1, 0, 0, 5], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], float)  # translate x by 5
    child = builder.node(mesh=mesh, matrix=child_matrix.T.reshape(-1), name="child")   # JSON is column-major
    half = math.sqrt(0.5)
    parent = builder.node(children=[child], translation=[1, 2, 3], rotation=[0, 0, half, half],  # 90° about +Z
                          scale=[2, 1, 1], name="parent")
    builder.scene([parent])
    instance = load(builder.write_gltf(tmp_path / "trs.gltf")).instances[0]
    translation = np.eye(4)
    translation[:3, 3] = (1, 2, 3)
    rotation = np.array([[0, -1, 0, 0], [1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], float)
    expected = translation @ rotation @ np.diag([2, 1, 1, 1]) @ child_matrix
    np.testing.assert_allclose(instance.world, expected, atol=1e-12)
    # The child's origin: x 5, scaled to 10, turned onto +Y, moved by (1, 2, 3).
    np.testing.assert_allclose(instance.world @ [0, 0, 0, 1], [1, 12, 3, 1], atol=1e-12)
    assert instance.node == "child"


def test_scene_selection_default_then_scene_0_then_roots(tmp_path):
    builder = GltfBuilder()
    meshes = [builder.mesh(quad(z=z)) for z in (0.0, 1.0)]
    nodes = [builder.node(mesh=mesh) for mesh in meshes]
    builder.scene([nodes[0]], default=False)
    builder.scene([nodes[1]], default=True)
    path = builder.write_gltf(tmp_path / "scenes.gltf")
    assert single(load(path)).positions[0, 2] == 1.0
    del builder.json["scene"]
    scene = load(builder.write_gltf(path))
    assert single(scene).positions[0, 2] == 0.0
    assert any("no default scene" in warning for warning in scene.warnings)
    del builder.json["scenes"]
    assert len(load(builder.write_gltf(path)).instances) == 2


def test_shared_mesh_is_decoded_once_and_placed_twice(tmp_path):
    builder = GltfBuilder()
    mesh = builder.mesh(quad())
    builder.scene([builder.node(mesh=mesh, translation=[0, 0, 0]), builder.node(mesh=mesh, translation=[3, 0, 0])])
    scene = load(builder.write_gltf(tmp_path / "twice.gltf"))
    assert scene.instances[0].primitive is scene.instances[1].primitive
    assert scene.instances[1].world[0, 3] == 3


@pytest.mark.parametrize(("component_type", "codes", "expected"), [
    (UNSIGNED_BYTE, [0, 128, 255], [0.0, 128 / 255, 1.0]),
    (UNSIGNED_SHORT, [0, 32768, 65535], [0.0, 32768 / 65535, 1.0]),
    (BYTE, [-128, -127, 64, 127], [-1.0, -1.0, 64 / 127, 1.0]),
    (SHORT, [-32768, -32767, 100, 32767], [-1.0, -1.0, 100 / 32767, 1.0]),
], ids=["unsigned-byte", "unsigned-short", "byte", "short"])
def test_normalized_integer_texcoords(tmp_path, component_type, codes, expected):
    builder = quad_builder(material={})
    uv = np.zeros((4, 2), np.int64)
    uv[:len(codes), 0] = codes
    accessor = builder.accessor(uv, component_type=component_type, normalized=True)
    builder.json["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = accessor
    decoded = single(load(builder.write_gltf(tmp_path / "uv.gltf"))).texcoords[0]
    assert decoded.dtype == np.float32
    np.testing.assert_allclose(decoded[:len(codes), 0], expected, rtol=1e-7)


def test_normalized_byte_normals_and_tangents(tmp_path):
    """KHR_mesh_quantization-style NORMAL/TANGENT as normalized BYTE, padded to 4 bytes by a stride."""
    builder = quad_builder(material={})
    attributes = builder.json["meshes"][0]["primitives"][0]["attributes"]
    attributes["NORMAL"] = builder.accessor(np.tile([0, 0, 127], (4, 1)).astype(np.int8), component_type=BYTE,
                                            normalized=True, stride=4)
    attributes["TANGENT"] = builder.accessor(np.tile([127, 0, 0, -127], (4, 1)).astype(np.int8),
                                             component_type=BYTE, normalized=True)
    builder.use_extension("KHR_mesh_quantization", required=True)
    scene = load(builder.write_gltf(tmp_path / "quantized.gltf"))
    np.testing.assert_array_equal(single(scene).normals, np.tile([0, 0, 1], (4, 1)))
    np.testing.assert_array_equal(single(scene).tangents, np.tile([1, 0, 0, -1], (4, 1)))
    assert scene.warnings == []


def test_byte_stride_and_accessor_offset(tmp_path):
    builder = quad_builder(material={})
    attributes = builder.json["meshes"][0]["primitives"][0]["attributes"]
    positions = quad().positions * 3
    attributes["POSITION"] = builder.accessor(positions, stride=20, byte_offset=8)
    view = builder.json["bufferViews"][builder.json["accessors"][attributes["POSITION"]]["bufferView"]]
    assert view["byteStride"] == 20 and view["byteLength"] == 8 + 20 * 3 + 12
    np.testing.assert_array_equal(single(load(builder.write_gltf(tmp_path / "stride.gltf"))).positions, positions)


def test_sparse_accessor_overrides_elements(tmp_path):
    builder = quad_builder(material={})
    position = builder.json["accessors"][0]
    position["sparse"] = {
        "count": 2,
        "indices": {"bufferView": builder.buffer_view(np.array([1, 3], "<u2").tobytes()), "componentType": 5123},
        "values": {"bufferView": builder.buffer_view(np.array([[9, 9, 9], [7, 7, 7]], "<f4").tobytes())},
    }
    positions = single(load(builder.write_gltf(tmp_path / "sparse.gltf"))).positions
    expected = quad().positions.copy()
    expected[1], expected[3] = 9, 7
    np.testing.assert_array_equal(positions, expected)


@pytest.mark.parametrize(("mode", "expected"), [(5, [0, 1, 2, 1, 3, 2]), (6, [1, 2, 0, 2, 3, 0])],
                         ids=["triangle-strip", "triangle-fan"])
def test_strips_and_fans_become_triangle_lists(tmp_path, mode, expected):
    data = quad()
    data.indices = None
    builder = quad_builder(material={}, data=data, mode=mode)
    assert single(load(builder.write_gltf(tmp_path / "strip.gltf"))).indices.tolist() == expected


def test_lines_are_skipped_with_a_warning_naming_the_primitive(tmp_path):
    builder = quad_builder(material={}, mode=1)
    path = builder.write_gltf(tmp_path / "lines.gltf")
    scene = load(path)
    assert scene.instances == []
    assert f"{path}: /meshes/0/primitives/0: mode 1 (LINES) is not supported, the primitive is skipped " \
           "(supported: 4 TRIANGLES, 5 TRIANGLE_STRIP, 6 TRIANGLE_FAN)" in scene.warnings


def test_missing_normals_become_flat_normals_with_a_warning(tmp_path):
    data = quad()
    data.normals = None
    path = quad_builder(material={}, data=data).write_gltf(tmp_path / "flat.gltf")
    scene = load(path)
    primitive = single(scene)
    assert len(primitive.positions) == 6 and primitive.indices.tolist() == list(range(6))
    np.testing.assert_array_equal(primitive.normals, np.tile([0, 0, 1], (6, 1)))
    np.testing.assert_array_equal(primitive.texcoords[0], quad().texcoords[0][quad().indices])
    assert f"{path}: /meshes/0/primitives/0/attributes: no NORMAL: flat normals are computed " \
           "(glTF 2.0 §3.7.2.1)" in scene.warnings


def test_missing_tangent_with_normal_map_warns(tmp_path):
    builder = GltfBuilder()
    normal_map = builder.texture(builder.image(constant_normal_map((0, 0), bits=8)))
    data = quad()
    data.tangents = None
    builder.scene([builder.node(mesh=builder.mesh(data, material=builder.material(
        normalTexture={"index": normal_map, "scale": 0.5})))])
    scene = load(builder.write_gltf(tmp_path / "notangent.gltf"))
    assert single(scene).tangents is None and scene.materials[0].normal_texture.scale == 0.5
    assert any("no TANGENT but material 0 uses normalTexture" in warning for warning in scene.warnings)


def test_texture_transform_on_every_slot(tmp_path):
    builder = GltfBuilder()
    texture = builder.texture(builder.image(constant_normal_map((0.1, 0.2), bits=8)),
                              sampler={"wrapS": CLAMP_TO_EDGE, "wrapT": MIRRORED_REPEAT, "magFilter": 9728})

    def info(n: int, **extra) -> dict:
        transform = {"offset": [0.1 * n, 0.5], "rotation": 0.25 * n, "scale": [2, -1]}
        if n == 3:
            transform["texCoord"] = 1    # overrides the slot's texCoord 0
        return {"index": texture, "texCoord": 0, **extra, "extensions": {"KHR_texture_transform": transform}}

    builder.use_extension("KHR_texture_transform")
    material = builder.material(
        pbrMetallicRoughness={"baseColorTexture": info(1), "metallicRoughnessTexture": info(2)},
        normalTexture=info(3, scale=2.0), occlusionTexture=info(4, strength=0.5), emissiveTexture=info(5),
        anisotropy={"anisotropyStrength": 0.5, "anisotropyTexture": info(6)},
        # ggx: the distribution that reads KHR_materials_anisotropy (the loader warns otherwise).
        scratched={"distribution": "ggx", "scratchTexture": info(7, scale=0.75)})
    data = quad()
    data.texcoords.append(data.texcoords[0] * 2)
    builder.scene([builder.node(mesh=builder.mesh(data, material=material))])
    scene = load(builder.write_gltf(tmp_path / "transforms.gltf"))
    m = scene.materials[0]
    slots = [m.base_color_texture, m.metallic_roughness_texture, m.normal_texture, m.occlusion_texture,
             m.emissive_texture, m.anisotropy.texture, m.scratched.scratch]
    for n, ref in enumerate(slots, start=1):
        assert ref.transform == TextureTransform(offset=(0.1 * n, 0.5), rotation=0.25 * n, scale=(2.0, -1.0))
        assert ref.texcoord == (1 if n == 3 else 0)
    assert (m.normal_texture.scale, m.occlusion_texture.scale, m.scratched.scratch.scale) == (2.0, 0.5, 0.75)
    texture_object = m.base_color_texture.texture
    assert all(ref.texture is texture_object for ref in slots)          # decoded once
    assert (texture_object.wrap_s, texture_object.wrap_t, texture_object.mag_filter) == \
        (CLAMP_TO_EDGE, MIRRORED_REPEAT, 9728)
    # uv' = T · R · S · uv (KHR_texture_transform, R = [[cos, sin], [-sin, cos]] in (u, v) as its
    # example and implementations use): (1, 0) → scale (2, 0) → rotate → offset.
    r = 0.25
    expected = np.array([0.1 + 2 * math.cos(r), 0.5 - 2 * math.sin(r), 1.0])
    np.testing.assert_allclose(m.base_color_texture.transform.matrix() @ [1, 0, 1], expected)
    assert scene.warnings == []


def test_core_material_factors_and_defaults(tmp_path):
    builder = GltfBuilder()
    builder.use_extension("KHR_materials_emissive_strength")
    material = builder.material(pbrMetallicRoughness={"baseColorFactor": [0.5, 0.25, 1, 0.5], "metallicFactor": 0,
                                                      "roughnessFactor": 0.3},
                                emissiveFactor=[1, 0.5, 0], alphaMode="MASK", alphaCutoff=0.25, doubleSided=True,
                                extensions={"KHR_materials_emissive_strength": {"emissiveStrength": 4}})
    builder.material()
    builder.scene([builder.node(mesh=builder.mesh(quad(), material=material))])
    scene = load(builder.write_gltf(tmp_path / "core.gltf"))
    m, default = scene.materials
    assert (m.base_color, m.metallic, m.roughness) == ((0.5, 0.25, 1.0, 0.5), 0.0, 0.3)
    assert (m.emissive, m.alpha_mode, m.alpha_cutoff, m.double_sided) == ((4.0, 2.0, 0.0), "MASK", 0.25, True)
    assert (default.base_color, default.metallic, default.roughness, default.scratched) == \
        ((1.0, 1.0, 1.0, 1.0), 1.0, 1.0, None)


def test_scratched_anisotropy_defaults_are_the_spec_defaults(tmp_path):
    scene = load(quad_builder(material={"scratched": {}}).write_gltf(tmp_path / "defaults.gltf"))
    scratched = scene.materials[0].scratched
    assert scratched == ScratchedAnisotropy()
    assert (scratched.distribution, scratched.exponents, scratched.ward_roughness, scratched.rotation,
            scratched.deformation, scratched.energy_conserving, scratched.scratch) == \
        ("ashikhmin-shirley", (100.0, 100.0), (0.2, 0.2), 0.0, "smooth", False, None)


def test_scratched_anisotropy_explicit_values_and_khr_anisotropy(tmp_path):
    extension = {"distribution": "ggx", "deformation": "linear", "energyConserving": True}
    anisotropy = {"anisotropyStrength": 0.6, "anisotropyRotation": 0.5}
    builder = quad_builder(material={"scratched": extension, "anisotropy": anisotropy,
                                     "pbrMetallicRoughness": {"roughnessFactor": 0.4}})
    m = load(builder.write_gltf(tmp_path / "ggx.gltf")).materials[0]
    assert (m.scratched.distribution, m.scratched.deformation, m.scratched.energy_conserving) == \
        ("ggx", "linear", True)
    assert (m.anisotropy.strength, m.anisotropy.rotation, m.anisotropy.texture, m.roughness) == (0.6, 0.5, None, 0.4)


def test_validator_warnings_reach_the_scene(tmp_path):
    builder = quad_builder(material={"scratched": {"distribution": "ward", "exponents": [10, 10]}})
    path = builder.write_gltf(tmp_path / "ward.gltf")
    assert f'{path}: /materials/0/extensions/{EXTENSION}/exponents: exponents is ignored with distribution ' \
           '"ward" (it applies to "ashikhmin-shirley" only)' in load(path).warnings


def test_cameras_and_lights(tmp_path):
    builder = GltfBuilder()
    perspective = builder.perspective(yfov=0.7, znear=0.05, zfar=None, aspect=1.5)
    orthographic = builder.orthographic(xmag=2, ymag=1, znear=0, zfar=50)
    half = math.sqrt(0.5)
    lights = [builder.light("directional", color=[1, 0.5, 0.25], intensity=2),
              builder.light("point", intensity=100, range=10),
              builder.light("spot", spot={"innerConeAngle": 0.1, "outerConeAngle": 0.5})]
    builder.scene([
        builder.node(camera=perspective, translation=[0, 0, 5], name="front"),
        builder.node(camera=orthographic, rotation=[-half, 0, 0, half], translation=[0, 10, 0]),  # looks down
        builder.node(light=lights[0], rotation=[-half, 0, 0, half]),   # local −Z turned to −Y: shines down
        builder.node(light=lights[1], translation=[1, 2, 3]),
        builder.node(light=lights[2]),
    ])
    path = builder.write_gltf(tmp_path / "cameras.gltf")
    scene = load(path)
    front, top = scene.cameras
    assert (front.type, front.yfov, front.aspect, front.znear, front.zfar, front.name) == \
        ("perspective", 0.7, 1.5, 0.05, None, "front")
    assert front.world[2, 3] == 5
    assert (top.type, top.xmag, top.ymag, top.znear, top.zfar, top.name) == \
        ("orthographic", 2.0, 1.0, 0.0, 50.0, "/nodes/1")
    np.testing.assert_allclose(-top.world[:3, 2], [0, -1, 0], atol=1e-12)
    sun, bulb, spot = scene.lights
    assert (sun.type, sun.color, sun.intensity, sun.range) == ("directional", (1.0, 0.5, 0.25), 2.0, None)
    np.testing.assert_allclose(sun.direction, [0, -1, 0], atol=1e-12)
    assert (bulb.type, bulb.intensity, bulb.range) == ("point", 100.0, 10.0)
    np.testing.assert_array_equal(bulb.position, [1, 2, 3])
    assert (spot.type, spot.inner_cone, spot.outer_cone, spot.intensity) == ("spot", 0.1, 0.5, 1.0)
    assert scene.warnings == [f"{path}: the scene draws no mesh"]


def test_unsupported_features_are_named_in_warnings(tmp_path):
    builder = quad_builder(material={})
    builder.use_extension("KHR_materials_clearcoat")
    primitive = builder.json["meshes"][0]["primitives"][0]
    primitive["attributes"]["COLOR_0"] = primitive["attributes"]["NORMAL"]
    primitive["attributes"]["JOINTS_0"] = primitive["attributes"]["TANGENT"]
    primitive["targets"] = [{"POSITION": primitive["attributes"]["NORMAL"]}]
    builder.json["nodes"][0]["weights"] = [0.5]
    builder.json["skins"] = [{"joints": [0]}]
    builder.json["animations"] = [{"channels": [], "samplers": []}, {"channels": [], "samplers": []}]
    path = builder.write_gltf(tmp_path / "unsupported.gltf")
    warnings = load(path).warnings
    prefix = f"{path}: "
    for expected in [
        '/extensionsUsed/0: extension "KHR_materials_clearcoat" is not supported and is ignored',
        "/animations: 2 animations are not supported; the scene is drawn in its rest pose",
        "/skins: 1 skin is not supported; skinned meshes are drawn as stored, unskinned",
        "/meshes/0/primitives/0/targets: morph targets are not supported; the base mesh is drawn",
        "/meshes/0/primitives/0/attributes/COLOR_0: attribute COLOR_0 is not supported and is ignored",
        "/meshes/0/primitives/0/attributes/JOINTS_0: attribute JOINTS_0 is ignored: skinning is not supported",
        "/nodes/0/weights: morph target weights are not supported and are ignored",
    ]:
        assert prefix + expected in warnings


def test_environment_argument_and_scene_error_is_a_usage_error(tmp_path):
    environment = write_float_image(tmp_path / "sky.exr", np.ones((4, 8, 3), np.float32))
    scene = load(quad_builder(material={}).write_gltf(tmp_path / "lit.gltf"), environment=environment)
    assert scene.environment.image.shape == (4, 8, 3)
    assert issubclass(SceneError, UsageError) and SceneError.exit_code == 2


# -------------------------------------------------------------- environment


@pytest.mark.parametrize("suffix", [".exr", ".hdr"])
def test_environment_reads_float32_rgb(tmp_path, suffix):
    pixels = np.linspace(0.0, 4.0, 16 * 8 * 3, dtype=np.float32).reshape(8, 16, 3)
    environment = load_environment(write_float_image(tmp_path / f"sky{suffix}", pixels), rotation=0.5, intensity=2)
    assert isinstance(environment, Environment)
    assert environment.image.shape == (8, 16, 3) and environment.image.dtype == np.float32
    # RGBE keeps 8 mantissa bits per texel; EXR float keeps everything.
    np.testing.assert_allclose(environment.image, pixels, rtol=0 if suffix == ".exr" else 1 / 64, atol=1e-6)
    assert (environment.rotation, environment.intensity, environment.name) == (0.5, 2.0, f"sky{suffix}")
    assert environment.warnings == []


def test_environment_grey_is_repeated_and_negative_texels_clamped(tmp_path):
    pixels = np.full((4, 8, 1), 0.5, np.float32)
    pixels[0, 0] = -1
    path = write_float_image(tmp_path / "grey.exr", pixels)
    environment = load_environment(path)
    assert environment.image.shape == (4, 8, 3) and environment.image[0, 0].tolist() == [0, 0, 0]
    assert environment.image[1, 1].tolist() == [0.5, 0.5, 0.5]
    assert environment.warnings == [f"{path}: 1 texel with negative radiance set to 0"]


@pytest.mark.parametrize(("name", "shape", "edit", "message"), [
    ("square.exr", (8, 8, 3), None, "is 8 × 8 pixels; an equirectangular environment is 2:1"),
    ("nan.exr", (4, 8, 3), "nan", "texel (x 3, y 1) is NaN (1 such texels; allowed: finite radiance)"),
    ("sky.png", (4, 8, 3), None, "an environment is an equirectangular image (allowed: .hdr, .exr)"),
    ("missing.hdr", None, None, "file not found"),
    ("two.exr", (4, 8, 2), None, "has 2 channels"),
])
def test_environment_errors(tmp_path, name, shape, edit, message):
    path = tmp_path / name
    if shape is not None:
        pixels = np.ones(shape, np.float32)
        if edit == "nan":
            pixels[1, 3, 0] = np.nan
        if path.suffix == ".png":
            write_png(path, np.ones(shape, np.uint8))
        else:
            write_float_image(path, pixels)
    with pytest.raises(SceneError) as raised:
        load_environment(path)
    assert str(raised.value).startswith(f"{path}: ") and message in str(raised.value), str(raised.value)


def test_environment_rejects_bad_arguments(tmp_path):
    path = write_float_image(tmp_path / "sky.exr", np.ones((4, 8, 3), np.float32))
    with pytest.raises(SceneError, match="intensity -1 is not a finite number ≥ 0"):
        load_environment(path, intensity=-1)
    with pytest.raises(SceneError, match="rotation nan is not a finite number"):
        load_environment(path, rotation=float("nan"))
