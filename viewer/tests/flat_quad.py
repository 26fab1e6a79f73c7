"""The flat-quad setup shared by the shading and environment tests, and its float64 reference.

A quad in the plane z = 0 (N = +Z, tangent at TANGENT_ANGLE in the plane, bitangent sign −1)
fills the view of a tilted perspective camera, so every pixel sees a different half vector; one
directional light travels toward the mirror direction of the central view ray. The scratch map is
a constant 16-bit texel behind a KHR_texture_transform rotation and a mirrored scale, so spec
eq. (18)–(22) all act. :func:`pixel_geometry` gives l, v and the world position at every pixel
centre; :func:`reference_radiance` evaluates burnish.conformance.model.brdf there.
"""

from __future__ import annotations

import numpy as np

from burnish.conformance.model.brdf import Material as ModelMaterial
from burnish.conformance.model.brdf import brdf, brdf_core, ggx_alphas
from burnish.conformance.model.texels import scratch_delta
from burnish.scene.model import (Anisotropy, Instance, Light, Material, Primitive, ScratchedAnisotropy,
                                 Scene, Texture, TextureRef, TextureTransform)
from burnish.viewer.camera import View, look_at, perspective
from burnish.viewer.renderer import Renderer, RenderSettings

SIZE = 96
RTOL = 1e-3
SIGNIFICANT = 1e-4            # of the image peak
UNTILTED_POLE_RADIUS = 0.01   # |h.xy| below which the naive baseline's azimuth is ill-conditioned

TANGENT_ANGLE = 0.4           # the tangent's angle in the quad's plane (radians)
BITANGENT_SIGN = -1.0
LIGHT_IRRADIANCE = 2.5        # lux (directional light intensity)
EYE = np.array([0.35, -1.1, 1.6])
TARGET = np.array([0.0, 0.25, 0.0])
YFOV = 0.9

SCRATCH_TEXEL = (41000, 27000, 61000)   # 16-bit: Δ_texel ≈ (0.27, −0.19)
SCRATCH_SCALE = 1.7
UV_ROTATION = 0.7                         # KHR_texture_transform.rotation
UV_SCALE = (-2.0, 3.0)                    # the negative x mirrors Δ.x (spec eq. (21))

EXPONENTS = (30.0, 300.0)
WARD_ROUGHNESS = (0.12, 0.35)
EXT_ROTATION = 0.5
ROUGHNESS = 0.55
ANISOTROPY = (0.6, 0.3)                   # KHR_materials_anisotropy strength, rotation
BASE_COLOR = (0.9, 0.7, 0.5)
METALLIC = 1.0                              # no diffuse: the lobe alone decides what is significant


def tangent_frame():
    t = np.array([np.cos(TANGENT_ANGLE), np.sin(TANGENT_ANGLE), 0.0])
    n = np.array([0.0, 0.0, 1.0])
    return t, BITANGENT_SIGN * np.cross(n, t), n


def camera_view() -> View:
    return View(look_at(EYE, TARGET), perspective(YFOV, 1.0, 0.05, 100.0), np.append(EYE, 1.0))


def key_light() -> Light:
    # The mirror direction of the view ray at the image centre, so the highlight is in view.
    v = EYE - TARGET
    v /= np.linalg.norm(v)
    to_light = np.array([-v[0], -v[1], v[2]]) + np.array([0.15, 0.1, 0.0])
    to_light /= np.linalg.norm(to_light)
    z = to_light  # the node's +Z points back toward the light: the light travels along −Z
    x = np.cross((0.0, 1.0, 0.0), z)
    x /= np.linalg.norm(x)
    world = np.eye(4)
    world[:3, 0], world[:3, 1], world[:3, 2] = x, np.cross(z, x), z
    return Light("directional", world, (1.0, 1.0, 1.0), LIGHT_IRRADIANCE)


def quad_primitive(half=40.0) -> Primitive:
    t, _, n = tangent_frame()
    p = np.array([[-half, -half, 0], [half, -half, 0], [half, half, 0], [-half, half, 0]], np.float32)
    return Primitive(positions=p, indices=np.array([0, 1, 2, 0, 2, 3], np.uint32),
                     normals=np.tile(n, (4, 1)).astype(np.float32),
                     tangents=np.tile(np.append(t, BITANGENT_SIGN), (4, 1)).astype(np.float32),
                     texcoords=[(p[:, :2] / 8.0).astype(np.float32)], material=0)


def scratch_texture(texels: np.ndarray) -> TextureRef:
    return TextureRef(Texture(texels, name="constant scratch"), 0, SCRATCH_SCALE,
                      TextureTransform((0.1, 0.2), UV_ROTATION, UV_SCALE))


def constant_scratch() -> TextureRef:
    return scratch_texture(np.tile(np.array(SCRATCH_TEXEL, np.uint16), (4, 4, 1)))


def expected_delta() -> np.ndarray:
    sign = tuple(-1.0 if s < 0 else 1.0 for s in UV_SCALE)
    return scratch_delta(np.array(SCRATCH_TEXEL), 16, SCRATCH_SCALE, UV_ROTATION, sign)


def ext_material(distribution: str, deformation: str, ec: bool, scratch: TextureRef | None) -> Material:
    ext = ScratchedAnisotropy(distribution=distribution, exponents=EXPONENTS, ward_roughness=WARD_ROUGHNESS,
                              rotation=EXT_ROTATION, deformation=deformation, energy_conserving=ec,
                              scratch=scratch)
    aniso = Anisotropy(*ANISOTROPY) if distribution == "ggx" else None
    return Material(base_color=(*BASE_COLOR, 1.0), metallic=METALLIC, roughness=ROUGHNESS,
                    scratched=ext, anisotropy=aniso)


def model_material(distribution: str, deformation: str, ec: bool) -> ModelMaterial:
    if distribution == "ashikhmin-shirley":
        params, rotation = EXPONENTS, EXT_ROTATION
    elif distribution == "ward":
        params, rotation = WARD_ROUGHNESS, EXT_ROTATION
    else:
        params, rotation = ggx_alphas(ROUGHNESS, ANISOTROPY[0]), ANISOTROPY[1]
    return ModelMaterial(distribution, params, rotation, deformation, ec, BASE_COLOR, METALLIC)


def render(ctx, material: Material, technique: str = "mdf", size: int = SIZE) -> np.ndarray:
    scene = Scene(instances=[Instance(quad_primitive(), np.eye(4))], materials=[material], lights=[key_light()])
    renderer = Renderer(ctx, scene)
    try:
        image = renderer.render(camera_view(), RenderSettings(size, size, technique=technique))
    finally:
        renderer.release()
    assert np.all(np.isfinite(image)), "NaN or Inf in the render"
    assert np.all(image[..., 3] == 1.0), "the quad must cover every pixel"
    return image[..., :3].astype(np.float64)


def pixel_geometry(size: int = SIZE):
    """Tangent-frame l and v and the world position (size, size, 3) at the pixel centres (row 0 at
    the top)."""
    view = camera_view()
    inverse = np.linalg.inv(view.view_projection)
    centres = (np.arange(size) + 0.5) / size * 2.0 - 1.0
    x, y = np.meshgrid(centres, centres[::-1])
    def unproject(z):
        clip = np.stack((x, y, np.full_like(x, z), np.ones_like(x)), axis=-1) @ inverse.T
        return clip[..., :3] / clip[..., 3:]
    a, b = unproject(-1.0), unproject(0.0)
    direction = b - a
    s = -a[..., 2:] / direction[..., 2:]       # the ray meets the plane z = 0
    position = a + s * direction
    v = EYE - position
    v /= np.linalg.norm(v, axis=-1, keepdims=True)
    light = key_light()
    l = np.broadcast_to(-light.direction, v.shape)
    frame = np.stack(tangent_frame())                 # rows T, B, N
    return l @ frame.T, v @ frame.T, position


def reference_radiance(model: ModelMaterial, delta, technique: str = "mdf", core=None) -> np.ndarray:
    l, v, _ = pixel_geometry()
    if core is not None:
        f = brdf_core(l, v, *core)
        cosine = l[..., 2]
    else:
        f = brdf(l, v, model, delta, technique)
        if technique == "normal-map":
            d = np.asarray(delta, float)
            n_tilted = np.array([d[0], d[1], np.sqrt(1.0 - d @ d)])
            cosine = l @ n_tilted
        else:
            cosine = l[..., 2]
    return f * LIGHT_IRRADIANCE * np.maximum(cosine, 0.0)[..., None]


def assert_matches(got: np.ndarray, want: np.ndarray, label: str, judged: np.ndarray | None = None):
    """The issue's criterion on the pixels ``judged`` (all by default)."""
    peak = want.max()
    assert peak > 0.0, f"{label}: the reference image is black (check the test geometry)"
    significant = want > SIGNIFICANT * peak
    if judged is not None:
        significant &= judged[..., None]
    rel = np.abs(got - want) / np.where(significant, want, 1.0)
    worst = np.unravel_index(np.argmax(np.where(significant, rel, 0.0)), rel.shape)
    assert rel[significant].max() <= RTOL, (
        f"{label}: max relative error {rel[significant].max():.3g} at pixel {worst[:2]} "
        f"(got {got[worst]:.6g}, want {want[worst]:.6g}; {significant.mean():.0%} of values significant)")
    # Outside the significant set the viewer must not invent light either.
    assert np.abs(got - want)[~significant].max(initial=0.0) <= 2.0 * SIGNIFICANT * peak, f"{label}: stray light"
