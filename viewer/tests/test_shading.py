"""The viewer's shading against the float64 reference model, pixel by pixel (flat_quad.py has
the setup). The issue's criterion: max relative error ≤ 1e-3 where the value exceeds 1e-4 of the
image peak; for every distribution × deformation mode (and the energy-conserving flag), the
comparison techniques, the core metallic-roughness BRDF, KHR_materials_anisotropy, the core
texture slots and the punctual light types.
"""

from __future__ import annotations

import numpy as np
import pytest

from burnish.scene.model import (Anisotropy, CLAMP_TO_EDGE, Instance, Light, Material, Scene, Texture, TextureRef,
                                 TextureTransform)
from burnish.viewer.renderer import Renderer, RenderSettings

from .flat_quad import (ANISOTROPY, BASE_COLOR, BITANGENT_SIGN, LIGHT_IRRADIANCE, METALLIC, ROUGHNESS, SCRATCH_TEXEL,
                        SIZE, UNTILTED_POLE_RADIUS, tangent_frame, key_light, quad_primitive, camera_view, assert_matches, brdf_core,
                        constant_scratch, expected_delta, ext_material, model_material, pixel_geometry,
                        reference_radiance, render)
CASES = [(d, m, ec) for d in ("ashikhmin-shirley", "ward", "ggx")
         for m, ec in (("none", False), ("linear", False), ("smooth", False), ("linear", True), ("smooth", True))]


@pytest.mark.parametrize("distribution, deformation, ec", CASES,
                         ids=[f"{d}-{m}{'-ec' if ec else ''}" for d, m, ec in CASES])
def test_shading_matches_model(ctx, distribution, deformation, ec):
    """Each distribution × deformation mode (and the energy-conserving flag) under one light."""
    got = render(ctx, ext_material(distribution, deformation, ec, constant_scratch()))
    want = reference_radiance(model_material(distribution, deformation, ec), expected_delta())
    assert_matches(got, want, f"{distribution} {deformation} ec={ec}")


@pytest.mark.parametrize("distribution", ["ashikhmin-shirley", "ward", "ggx"])
@pytest.mark.parametrize("technique", ["normal-map", "none"])
def test_shading_matches_model_comparison_techniques(ctx, distribution, technique):
    """The paper's naive baseline (spec eq. (42)) and `none` match the model's techniques too."""
    got = render(ctx, ext_material(distribution, "smooth", False, constant_scratch()), technique)
    want = reference_radiance(model_material(distribution, "smooth", False), expected_delta(), technique)
    # The baseline takes φ from the untilted frame, undefined at its pole: within |h.xy| < 0.01 a
    # float32 h (error ~1e-7) turns φ by up to 1e-5 rad, which moves D by up to e·1e-5.
    l, v, _ = pixel_geometry()
    h = l + v
    away_from_pole = np.hypot(h[..., 0], h[..., 1]) / np.linalg.norm(h, axis=-1) >= UNTILTED_POLE_RADIUS
    assert_matches(got, want, f"{distribution} technique {technique}",
                   away_from_pole if technique == "normal-map" else None)


def test_shading_core_metallic_roughness(ctx):
    """A material without the extension: glTF 2.0 appendix B (isotropic GGX)."""
    material = Material(base_color=(*BASE_COLOR, 1.0), metallic=0.3, roughness=0.45)
    got = render(ctx, material)
    want = reference_radiance(None, None, core=(BASE_COLOR, 0.3, 0.45))
    assert_matches(got, want, "core metallic-roughness")


def test_shading_core_khr_anisotropy(ctx):
    """Core material with KHR_materials_anisotropy: α_t = mix(α, 1, s²) along the rotated tangent."""
    material = Material(base_color=(*BASE_COLOR, 1.0), metallic=METALLIC, roughness=ROUGHNESS,
                        anisotropy=Anisotropy(*ANISOTROPY))
    got = render(ctx, material)
    want = reference_radiance(model_material("ggx", "none", False), (0.0, 0.0))
    assert_matches(got, want, "core + KHR_materials_anisotropy")


def _half_scratched_texture() -> TextureRef:
    """Left half of the image: the constant scratch texel; right half: flat, the 16-bit code
    (32768, 32768, 65535) closest to n = (0, 0, 1) (|Δ| = 2e-5)."""
    texels = np.empty((8, 8, 3), np.uint16)
    texels[:, :4] = SCRATCH_TEXEL
    texels[:, 4:] = (32768, 32768, 65535)
    ref = TextureRef(Texture(texels, name="half scratched", mag_filter=0x2600, min_filter=0x2600), 0, 1.0, None)
    return ref


def test_normal_map_differs_from_mdf_on_scratches_equals_where_flat(ctx):
    """Naive normal mapping ≠ MDF deformation on an anisotropic scratched material; = where flat.

    One tile of the map spans the quad, so both halves are in view. Where the map is flat
    (|Δ| = 2e-5) the techniques differ by O(e·ρ·|Δ|) ≈ 1e-3 at most; on the scratches
    (|Δ| ≈ 0.5) most lit pixels differ by more than 20 %.
    """
    ref = _half_scratched_texture()
    ref.texture.wrap_s = ref.texture.wrap_t = CLAMP_TO_EDGE
    material = ext_material("ashikhmin-shirley", "smooth", False, ref)
    scene_quad = quad_primitive()
    # One tile of the map across the view: u from the pixel's x world coordinate.
    scene_quad.texcoords = [np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]], np.float32)]
    scene_quad.positions = np.array([[-2, -1, 0], [2, -1, 0], [2, 3, 0], [-2, 3, 0]], np.float32)
    images = {}
    for technique in ("mdf", "normal-map"):
        scene = Scene(instances=[Instance(scene_quad, np.eye(4))], materials=[material], lights=[key_light()])
        renderer = Renderer(ctx, scene)
        images[technique] = renderer.render(camera_view(), RenderSettings(SIZE, SIZE, technique=technique))
        renderer.release()
    mdf, nm = images["mdf"][..., :3].astype(np.float64), images["normal-map"][..., :3].astype(np.float64)
    covered = images["mdf"][..., 3] == 1.0
    _, _, position = pixel_geometry()
    u = (position[..., 0] + 2.0) / 4.0        # the quad's u at each pixel
    margin = 0.05                             # stay clear of the texel edge
    scratched = covered & (u > margin) & (u < 0.5 - margin)
    flat = covered & (u > 0.5 + margin) & (u < 1.0 - margin)
    assert scratched.sum() > 200 and flat.sum() > 200, "both halves must be in view"
    peak = max(mdf.max(), nm.max())
    lit = (np.maximum(mdf, nm) > 1e-2 * peak).any(axis=-1)
    difference = np.abs(mdf - nm).max(axis=-1) / np.maximum(np.maximum(mdf, nm).max(axis=-1), 1e-30)
    assert np.percentile(difference[scratched & lit], 90) > 0.2, "normal-map should differ on scratches"
    assert difference[flat & lit].max() < 5e-3, "the techniques should agree where the map is flat"


def _srgb_to_linear(c8):
    x = np.asarray(c8, float) / 255.0
    return np.where(x <= 0.04045, x / 12.92, ((x + 0.055) / 1.055) ** 2.4)


def test_shading_core_texture_slots(ctx):
    """Core textures: sRGB base colour and emissive, metallicRoughness (G, B), and a constant
    normalTexture (with scale) that tilts the shading frame; constant images, so UVs do not matter."""
    def constant(rgb, dtype=np.uint8):
        return Texture(np.tile(np.array(rgb, dtype), (4, 4, 1)))
    base8, mr8, emissive8, normal8 = (200, 120, 60), (0, 150, 90), (30, 10, 0), (150, 100, 230)
    normal_scale = 0.8
    material = Material(base_color=(0.9, 1.0, 0.8, 1.0), metallic=0.7, roughness=0.9,
                        base_color_texture=TextureRef(constant(base8)),
                        metallic_roughness_texture=TextureRef(constant(mr8), texcoord=1),
                        emissive_texture=TextureRef(constant(emissive8)), emissive=(0.5, 0.5, 0.5),
                        normal_texture=TextureRef(constant(normal8), scale=normal_scale,
                                                  transform=TextureTransform(rotation=0.3)))
    quad = quad_primitive()
    quad.texcoords.append(quad.texcoords[0] * 0.5)
    scene = Scene(instances=[Instance(quad, np.eye(4))], materials=[material], lights=[key_light()])
    renderer = Renderer(ctx, scene)
    got = renderer.render(camera_view(), RenderSettings(SIZE, SIZE))[..., :3].astype(np.float64)
    renderer.release()
    base = np.array([0.9, 1.0, 0.8]) * _srgb_to_linear(base8)
    roughness, metallic = 0.9 * mr8[1] / 255.0, 0.7 * mr8[2] / 255.0
    emissive = 0.5 * _srgb_to_linear(emissive8)
    # The normal-mapped frame (glTF 2.0 §3.9.3), then T re-orthogonalized and B = (N × T)·w.
    t, b, n = tangent_frame()
    n_ts = 2.0 * np.array(normal8) / 255.0 - 1.0
    n_ts[:2] *= normal_scale
    n_ts /= np.linalg.norm(n_ts)
    n2 = n_ts[0] * t + n_ts[1] * b + n_ts[2] * n
    t2 = t - n2 * (n2 @ t)
    t2 /= np.linalg.norm(t2)
    b2 = BITANGENT_SIGN * np.cross(n2, t2)
    l_t, v_t, _ = pixel_geometry()
    frame = np.stack((t, b, n))
    new_frame = np.stack((t2, b2, n2))
    l2, v2 = (l_t @ frame) @ new_frame.T, (v_t @ frame) @ new_frame.T
    f = brdf_core(l2, v2, base, metallic, roughness)
    want = emissive + f * LIGHT_IRRADIANCE * np.maximum(l2[..., 2], 0.0)[..., None]
    assert_matches(got, want, "core texture slots")


def _light_at(kind, position, direction=(0.0, 0.0, -1.0), **properties) -> Light:
    z = -np.asarray(direction, float)
    z /= np.linalg.norm(z)
    x = np.cross((0.0, 1.0, 0.0), z) if abs(z[1]) < 0.99 else np.array([1.0, 0.0, 0.0])
    x /= np.linalg.norm(x)
    world = np.eye(4)
    world[:3, 0], world[:3, 1], world[:3, 2], world[:3, 3] = x, np.cross(z, x), z, position
    return Light(kind, world, (1.0, 0.9, 0.8), **properties)


def test_shading_point_and_spot_lights(ctx):
    """KHR_lights_punctual: point light with the recommended range window, spot light with the
    recommended cone attenuation, against the model BRDF at each pixel's position."""
    point = _light_at("point", (0.5, 0.8, 1.2), intensity=6.0, range=4.0)
    spot = _light_at("spot", (-0.6, 1.5, 1.0), direction=(0.4, -0.9, -0.8), intensity=9.0,
                     inner_cone=0.25, outer_cone=0.6)
    material = Material(base_color=(*BASE_COLOR, 1.0), metallic=0.4, roughness=0.5)
    scene = Scene(instances=[Instance(quad_primitive(), np.eye(4))], materials=[material], lights=[point, spot])
    renderer = Renderer(ctx, scene)
    got = renderer.render(camera_view(), RenderSettings(SIZE, SIZE))[..., :3].astype(np.float64)
    renderer.release()
    _, v_t, position = pixel_geometry()
    frame = np.stack(tangent_frame())
    want = np.zeros_like(got)
    for light in (point, spot):
        to_light = light.position - position
        distance = np.linalg.norm(to_light, axis=-1, keepdims=True)
        l_world = to_light / distance
        attenuation = 1.0 / distance[..., 0] ** 2
        if light.range is not None:
            attenuation *= np.clip(1.0 - (distance[..., 0] / light.range) ** 4, 0.0, 1.0)  # KHR text: not squared
        if light.type == "spot":
            cos_outer, cos_inner = np.cos(light.outer_cone), np.cos(light.inner_cone)
            scale = 1.0 / max(cos_inner - cos_outer, 0.001)
            cd = -(l_world @ light.direction)
            attenuation *= np.clip(cd * scale - cos_outer * scale, 0.0, 1.0) ** 2
        l_t = l_world @ frame.T
        f = brdf_core(l_t, v_t, BASE_COLOR, 0.4, 0.5)
        irradiance = np.asarray(light.color) * light.intensity
        want += f * irradiance * (attenuation * np.maximum(l_t[..., 2], 0.0))[..., None]
    assert_matches(got, want, "point + spot lights")


def test_mirrored_instance_renders_the_mirror_image(ctx):
    """A node with det < 0 (x → −x): winding, normal matrix and bitangent sign follow, so with the
    camera and the light mirrored too the image is the exact left-right flip, scratches included."""
    from burnish.viewer.camera import View, look_at, perspective

    mirror = np.diag([-1.0, 1.0, 1.0, 1.0])
    material = ext_material("ashikhmin-shirley", "smooth", False, constant_scratch())
    images = []
    for world, sign in ((np.eye(4), 1.0), (mirror, -1.0)):
        light = key_light()
        light.world = mirror @ light.world if sign < 0 else light.world
        eye = np.array([sign * 0.35, -1.1, 1.6])
        target = np.array([0.0, 0.25, 0.0])
        view = View(look_at(eye, target), perspective(0.9, 1.0, 0.05, 100.0), np.append(eye, 1.0))
        scene = Scene(instances=[Instance(quad_primitive(), world)], materials=[material], lights=[light])
        renderer = Renderer(ctx, scene)
        images.append(renderer.render(view, RenderSettings(SIZE, SIZE)))
        renderer.release()
    original, mirrored = images
    assert np.all(mirrored[..., 3] == 1.0), "the mirrored quad was culled"
    np.testing.assert_allclose(mirrored[:, ::-1, :3], original[..., :3], rtol=1e-3, atol=1e-4 * original.max())


def _tilt_texels(rng, size=8, max_tilt=0.6):
    """(size, size, 3) uint16 codes of random tilts, and the decoded (x, y) of each texel."""
    t = rng.uniform(-max_tilt, max_tilt, (size, size, 2))
    n = np.concatenate((t, np.ones((size, size, 1))), -1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    return np.rint((n + 1.0) / 2.0 * 65535.0).astype(np.uint16)


@pytest.mark.parametrize("rotation, scale, turn", [
    (np.pi / 2, (1.0, 1.0), "clockwise"), (0.0, (-1.0, 1.0), "mirror"), (np.pi / 2, (1.0, -1.0), "both")])
def test_texture_transform_turns_lookup_and_delta_together(ctx, rotation, scale, turn):
    """KHR_texture_transform on the scratch map (spec eq. (21)) equals the same map turned in the
    image, with its normals turned alike, and no transform: the lookup uv' = R(−r) S uv shows the
    image turned clockwise by r (a mirror for a negative scale), and Δ turns with it."""
    texels = _tilt_texels(np.random.default_rng(7))
    x, y, z = (texels[..., k].astype(np.int64) for k in range(3))
    neg = lambda c: 65535 - c  # noqa: E731 - exact: n(65535 − c) = −n(c) in spec eq. (18)
    if turn == "clockwise":      # displayed J[r, c] = I[W−1−c, r]; (x, y) → R(−90°)(x, y) = (y, −x)
        grid = lambda a: np.rot90(a, -1)  # noqa: E731
        x, y = grid(y), neg(grid(x))
    elif turn == "mirror":       # u → −u: J = I[:, ::-1], x → −x
        grid = lambda a: a[:, ::-1]  # noqa: E731
        x, y = neg(grid(x)), grid(y)
    else:                        # S = diag(1, −1) first, then R(−90°): J[r, c] = I[W−1−c, W−1−r]
        grid = lambda a: np.rot90(a, -1)[::-1]  # noqa: E731
        x, y = grid(y), grid(x)                # R(−90°): (x, y) → (y, −x), then y → −y: (y, x)
    turned = np.stack((x, y, grid(z)), axis=-1).astype(np.uint16)
    nearest = dict(mag_filter=0x2600, min_filter=0x2600)
    with_transform = TextureRef(Texture(texels, **nearest), 0, 1.0, TextureTransform((0.0, 0.0), rotation, scale))
    pre_turned = TextureRef(Texture(turned, **nearest), 0, 1.0, None)
    images = [render(ctx, ext_material("ashikhmin-shirley", "smooth", False, ref)) for ref in (with_transform, pre_turned)]
    same = np.isclose(images[0], images[1], rtol=1e-4, atol=1e-6 * images[1].max()).all(axis=-1)
    # Nearest-texel lookups that fall on a texel edge may pick either side after the transform.
    assert same.mean() > 0.98, f"{1 - same.mean():.1%} of pixels differ"
    assert not np.allclose(images[0], render(ctx, ext_material("ashikhmin-shirley", "smooth", False,
                                                               TextureRef(Texture(texels, **nearest))))), "test too weak"
