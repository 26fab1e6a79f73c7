"""The reference renderer under punctual lights: exact per-pixel values, frames, coverage, output, CLI.

Scenes are built from the scene model directly (a quad with T = +X, B = +Y, N = +Z and a
constant 16-bit scratch map); the expected values come from burnish.conformance.model.brdf
evaluated at rays derived here from glTF's camera conventions, independently of the renderer.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from burnish.cli import main
from burnish.conformance.model.brdf import Material as ModelMaterial
from burnish.conformance.model.brdf import brdf, ggx_alphas
from burnish.conformance.model.texels import scratch_delta
from burnish.conformance.reference import BACKGROUND, EDGE, INTERIOR, render, write
from burnish.conformance.reference.camera import look_at
from burnish.conformance.reference.lights import range_window, spot_attenuation
from burnish.conformance.reference.output import read_coverage, read_exr
from burnish.scene.model import (Anisotropy, Camera, Instance, Light, Material, Primitive, Scene,
                                 ScratchedAnisotropy, Texture, TextureRef)
from burnish.viewer.tests.gltf_builder import GltfBuilder, constant_normal_map, cube, scratched_quad

SIZE = 16
DISTANCE = 2.0
YFOV = 2.0 * math.atan(1.0 / DISTANCE)      # the 2 × 2 quad fills the frame vertically
DELTA = (0.3, 0.1)
IRRADIANCE = 3.0


def translation(x, y, z):
    world = np.eye(4)
    world[:3, 3] = (x, y, z)
    return world


def quad_primitive(material=0, size=2.0):
    h = size / 2
    return Primitive(positions=np.array([[-h, h, 0], [h, h, 0], [h, -h, 0], [-h, -h, 0]], np.float32),
                     indices=np.array([0, 3, 2, 0, 2, 1], np.uint32),
                     normals=np.tile(np.array([0, 0, 1], np.float32), (4, 1)),
                     tangents=np.tile(np.array([1, 0, 0, 1], np.float32), (4, 1)),
                     texcoords=[np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float32)], material=material)


def scratch_ref(delta=DELTA):
    return TextureRef(Texture(image=constant_normal_map(delta)))


def scene_with(material, lights, camera=None):
    camera = camera or Camera(world=translation(0, 0, DISTANCE), yfov=YFOV, znear=0.01)
    return Scene(instances=[Instance(quad_primitive(), np.eye(4))], materials=[material], cameras=[camera],
                 lights=lights)


def sun(direction=(0.0, 0.0, -1.0), intensity=IRRADIANCE):
    """A directional light travelling along ``direction`` (its node's −Z)."""
    back = -np.asarray(direction, float) / np.linalg.norm(direction)
    helper = np.array([0.0, 1.0, 0.0]) if abs(back[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
    right = np.cross(helper, back)
    right /= np.linalg.norm(right)
    world = np.eye(4)
    world[:3, 0], world[:3, 1], world[:3, 2] = right, np.cross(back, right), back
    return Light(type="directional", world=world, intensity=intensity)


def pixel_rays(size=SIZE, eye=(0.0, 0.0, DISTANCE), forward_sign=-1.0):
    """Pixel-centre rays of a camera at ``eye`` looking along ∓Z (glTF: −Z forward, +Y up, aspect 1)."""
    j, i = np.meshgrid(np.arange(size) + 0.5, np.arange(size) + 0.5, indexing="ij")
    x, y = 2 * i / size - 1, 1 - 2 * j / size
    tan = math.tan(0.5 * YFOV)
    # A camera turned 180° about +Y (looking along +Z) has right = −X.
    d = np.stack((x * tan * (1 if forward_sign < 0 else -1), y * tan, np.full_like(x, forward_sign)), axis=-1)
    eye = np.asarray(eye, float)
    t = -eye[2] / d[..., 2]
    return eye + t[..., None] * d, -d / np.linalg.norm(d, axis=-1, keepdims=True)


MATERIALS = {
    "ashikhmin-shirley": (dict(distribution="ashikhmin-shirley", exponents=(400.0, 50.0), rotation=0.3),
                          None, (400.0, 50.0), 0.3),
    "ward": (dict(distribution="ward", ward_roughness=(0.3, 0.1), rotation=-0.5), None, (0.3, 0.1), -0.5),
    "ggx": (dict(distribution="ggx"), Anisotropy(strength=0.6, rotation=0.4), ggx_alphas(0.5, 0.6), 0.4),
}


@pytest.mark.parametrize("mode", ["none", "linear", "smooth"])
@pytest.mark.parametrize("distribution", sorted(MATERIALS))
def test_flat_quad_under_a_directional_light_is_the_model_brdf(distribution, mode):
    extension, anisotropy, params, rotation = MATERIALS[distribution]
    material = Material(metallic=1.0, roughness=0.5, base_color=(0.9, 0.6, 0.3, 1.0), anisotropy=anisotropy,
                        scratched=ScratchedAnisotropy(deformation=mode, scratch=scratch_ref(), **extension))
    result = render(scene_with(material, [sun()]), size=(SIZE, SIZE), supersample=1, workers=1)
    _, v = pixel_rays()
    delta = scratch_delta(constant_normal_map(DELTA)[0, 0], 16)
    model = ModelMaterial(distribution, params, rotation, mode, False, (0.9, 0.6, 0.3), 1.0)
    expected = brdf(np.array([0.0, 0.0, 1.0]), v, model, delta) * IRRADIANCE
    assert expected.max() > 0.1
    np.testing.assert_allclose(result.radiance, expected, rtol=1e-12, atol=1e-300)
    assert result.variance is None and result.metadata["monte_carlo"] is False
    assert (result.coverage == INTERIOR).all()


def test_energy_conserving_and_dielectric_quad():
    material = Material(metallic=0.3, roughness=0.5, base_color=(0.2, 0.7, 0.4, 1.0),
                        scratched=ScratchedAnisotropy(exponents=(80.0, 20.0), energy_conserving=True,
                                                      scratch=scratch_ref()))
    light = sun(direction=(0.3, -0.2, -1.0))
    result = render(scene_with(material, [light]), size=(SIZE, SIZE), supersample=1, workers=1)
    _, v = pixel_rays()
    l = -light.direction
    model = ModelMaterial("ashikhmin-shirley", (80.0, 20.0), 0.0, "smooth", True, (0.2, 0.7, 0.4), 0.3)
    expected = brdf(l, v, model, scratch_delta(constant_normal_map(DELTA)[0, 0], 16)) * IRRADIANCE * l[2]
    np.testing.assert_allclose(result.radiance, expected, rtol=1e-12)


@pytest.mark.parametrize("kind", ["point", "spot"])
def test_point_and_spot_light_falloff_per_pixel(kind):
    position = np.array([0.3, -0.2, 1.5])
    world = translation(*position)
    light = Light(type=kind, world=world, intensity=5.0, range=4.0, inner_cone=0.2, outer_cone=0.7,
                  color=(1.0, 0.8, 0.5))
    material = Material(scratched=ScratchedAnisotropy(exponents=(60.0, 15.0), scratch=scratch_ref()))
    result = render(scene_with(material, [light]), size=(SIZE, SIZE), supersample=1, workers=1)
    p, v = pixel_rays()
    offset = position - p
    distance = np.linalg.norm(offset, axis=-1)
    l = offset / distance[..., None]
    e = 5.0 * range_window(distance, 4.0) / distance ** 2
    if kind == "spot":
        e = e * spot_attenuation(l[..., 2], 0.2, 0.7)      # the spot points along −Z: cd = l·(+Z)
    model = ModelMaterial("ashikhmin-shirley", (60.0, 15.0), 0.0, "smooth")
    delta = scratch_delta(constant_normal_map(DELTA)[0, 0], 16)
    expected = brdf(l, v, model, delta) * (e * l[..., 2])[..., None] * [1.0, 0.8, 0.5]
    assert expected.max() > 0.01
    np.testing.assert_allclose(result.radiance, expected, rtol=1e-12, atol=1e-300)


def test_core_normal_texture_tilts_the_frame_before_the_deformation():
    tilt = np.array([0.25, -0.15, 0.95])
    code = np.round((tilt / np.linalg.norm(tilt) + 1) / 2 * 65535).astype(np.uint16)
    normal_map = TextureRef(Texture(image=np.tile(code, (2, 2, 1))), scale=1.5)
    material = Material(normal_texture=normal_map,
                        scratched=ScratchedAnisotropy(exponents=(200.0, 40.0), scratch=scratch_ref()))
    light = sun(direction=(-0.2, 0.1, -1.0))
    result = render(scene_with(material, [light]), size=(SIZE, SIZE), supersample=1, workers=1)
    n = 2.0 * code / 65535 - 1
    n = np.array([1.5 * n[0], 1.5 * n[1], n[2]])
    normal = n / np.linalg.norm(n)
    tangent = np.array([1.0, 0, 0]) - normal * normal[0]
    tangent /= np.linalg.norm(tangent)
    frame = np.stack((tangent, np.cross(normal, tangent), normal))       # rows T, B, N
    _, v = pixel_rays()
    l = frame @ -light.direction
    model = ModelMaterial("ashikhmin-shirley", (200.0, 40.0), 0.0, "smooth")
    expected = brdf(l, v @ frame.T, model, scratch_delta(constant_normal_map(DELTA)[0, 0], 16)) * IRRADIANCE * l[2]
    np.testing.assert_allclose(result.radiance, expected, rtol=1e-12, atol=1e-300)


def test_back_face_of_a_double_sided_material_negates_the_frame():
    camera = Camera(world=translation(0, 0, -DISTANCE) @ np.diag([-1.0, 1.0, -1.0, 1.0]), yfov=YFOV, znear=0.01)
    light = sun(direction=(0.2, 0.3, 1.0))          # lights the back
    for double_sided in (False, True):
        material = Material(double_sided=double_sided,
                            scratched=ScratchedAnisotropy(exponents=(300.0, 30.0), rotation=0.5, scratch=scratch_ref()))
        result = render(scene_with(material, [light], camera), size=(SIZE, SIZE), supersample=1, workers=1)
        if not double_sided:
            assert (result.radiance == 0).all() and (result.coverage == BACKGROUND).all()
            continue
        _, v_world = pixel_rays(eye=(0, 0, -DISTANCE), forward_sign=1.0)
        frame = -np.eye(3)                          # rows T, B, N on the back: −X, −Y, −Z
        l = frame @ -light.direction
        model = ModelMaterial("ashikhmin-shirley", (300.0, 30.0), 0.5, "smooth")
        expected = brdf(l, v_world @ frame.T, model, scratch_delta(constant_normal_map(DELTA)[0, 0], 16))
        np.testing.assert_allclose(result.radiance, expected * IRRADIANCE * l[2], rtol=1e-12, atol=1e-300)
        assert (result.coverage == INTERIOR).all()


def test_coverage_classes_on_a_quad_edge():
    # 25 × 16 px: the quad spans x = 4.5 … 20.5 px, so columns 4 and 20 are half covered.
    material = Material(scratched=ScratchedAnisotropy(scratch=scratch_ref()))
    result = render(scene_with(material, [sun()]), size=(25, 16), supersample=4, workers=1)
    expected = np.full(25, INTERIOR)
    expected[:4] = expected[21:] = BACKGROUND
    expected[[4, 20]] = EDGE
    np.testing.assert_array_equal(result.coverage, np.tile(expected, (16, 1)))   # the diagonal is one primitive
    inner = result.radiance[:, 5]
    edge = result.radiance[:, 4]
    interior_right = result.radiance[:, 5]
    assert np.all(edge > 0) and np.all(edge < inner + 1e-12) and np.all(interior_right > 0)
    assert (result.radiance[:, :4] == 0).all()


def test_crease_inside_one_primitive_is_an_edge(tmp_path):
    builder = GltfBuilder()
    mesh = builder.mesh(cube(), material=builder.material(pbrMetallicRoughness={"roughnessFactor": 0.6}))
    builder.scene([builder.node(mesh=mesh)])
    from burnish.scene.gltf import load

    scene = load(builder.write_gltf(tmp_path / "cube.gltf"))
    scene.lights = [sun(direction=(-0.3, -0.5, -0.8))]
    camera = look_at([3.0, 3.0, 3.0], [0.0, 0.0, 0.0], yfov=0.9)
    result = render(scene, camera=camera, size=(33, 33), supersample=2, workers=1)
    assert result.coverage[16, 16] == EDGE          # the corner (1, 1, 1) where three faces meet
    assert (result.coverage == INTERIOR).sum() > 200 and (result.coverage == BACKGROUND).sum() > 100


def test_write_round_trip(tmp_path):
    material = Material(scratched=ScratchedAnisotropy(scratch=scratch_ref()))
    result = render(scene_with(material, [sun()]), size=(20, 12), supersample=2, workers=1)
    paths = write(result, tmp_path, "quad")
    assert set(paths) == {"radiance", "coverage", "metadata"}
    np.testing.assert_array_equal(read_exr(paths["radiance"]), result.radiance.astype(np.float32))
    np.testing.assert_array_equal(read_coverage(paths["coverage"]), result.coverage)
    meta = json.loads(paths["metadata"].read_text())
    assert meta["size"] == [20, 12] and meta["wall_time_s"] >= 0 and len(meta["code_sha256"]) == 64
    assert not any(p.name.startswith(".") for p in tmp_path.iterdir())      # no temporary files left


def test_render_rejects_bad_options():
    scene = scene_with(Material(), [sun()])
    with pytest.raises(ValueError, match="technique"):
        render(scene, technique="phong")
    with pytest.raises(ValueError, match="supersample"):
        render(scene, supersample=0)
    with pytest.raises(ValueError, match="no camera"):
        render(Scene(), size=(4, 4))


def test_cli_renders_an_asset(tmp_path, capsys):
    asset = scratched_quad(tmp_path)
    out = tmp_path / "out.exr"
    assert main(["reference", "render", str(asset), "-o", str(out), "--size", "16", "12", "--supersample", "1",
                 "--workers", "1", "--preview", str(tmp_path / "out.png")]) == 0
    printed = capsys.readouterr().out
    assert "wrote" in printed and (tmp_path / "out.coverage.png").exists() and (tmp_path / "out.png").exists()
    assert read_exr(out).shape == (12, 16, 3)


@pytest.mark.parametrize("arguments, message", [
    (["-o", "x.png"], "OUT.exr"),
    (["-o", "quad.gltf/x.exr"], "is a file, not a folder"),
    (["-o", "x.exr", "--spp", "0"], "--spp 0 is out of range"),
    (["-o", "x.exr", "--camera", "3"], "has 1 camera"),
    (["-o", "x.exr", "--env-intensity", "-1"], "below 0"),
])
def test_cli_errors_are_one_line(tmp_path, capsys, monkeypatch, arguments, message):
    monkeypatch.chdir(tmp_path)
    asset = scratched_quad(tmp_path)
    assert main(["reference", "render", str(asset), *arguments]) == 2
    error = capsys.readouterr().err.strip()
    assert message in error and "\n" not in error


def test_cli_reports_a_missing_asset(tmp_path, capsys):
    assert main(["reference", "render", str(tmp_path / "nope.gltf"), "-o", str(tmp_path / "x.exr")]) == 2
    assert "file not found" in capsys.readouterr().err
