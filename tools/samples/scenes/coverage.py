"""Coverage of the core glTF inputs the renderers read (issue 12 item 8, conformance/README.md "Coverage").

Every other sample is a metal (metallic 1) with a grey or white base colour and no base-colour
or metallic-roughness texture, reads TEXCOORD_0 only, has core normal maps of scale 1, and no
light but point lights in front of a plate (the only spot sits behind its plate): a renderer that
ignored any of those inputs passed them. Here each plate sets one input to a value where ignoring
it, or reading it wrongly, changes the plate's pixels:

(a) base colour: a factor (0.95, 0.5, 0.25) times a baseColorTexture (the invalid-texels map
    decoded as sRGB: black cells next to light ones), metallic, so F0 = base colour;
(b) dielectric: metallic 0, base colour (0.25, 0.5, 0.8): a diffuse lobe under F0 = 0.04;
(c) partly metallic: metallic 0.5 times the blue channel of a metallicRoughnessTexture
    (invalid-texels: 0 in the black cells, so those cells are dielectric);
(d) GGX roughness: distribution ggx, roughnessFactor 0.45 times the green channel of the same
    metallicRoughnessTexture (rough and smooth cells);
(e) core normal map scale: normalTexture (scratch-directional) with scale 0.35, deformation none;
(f) TEXCOORD_1: the scratch map reads texCoord 1, a set of its own (TEXCOORD_0 × 3);
(g) energyConserving true under a point light (linear deformation at |Δ| = 0.8, where the
    Jacobian factor is far from 1);
(h) CLAMP_TO_EDGE: the scratch map tiled 2 × 2 by the mesh's uv with a clamping sampler, so
    the outer three quarters of the plate repeat the edge texels;
(i) a spot light in front of the plate, its cone edges (inner 0.22, outer 0.38 rad) on it.

Plates (c)–(h) have a point light in front of their centre; a directional light from the front
lights every plate, (a) and (b) (diffuse and tinted F0 under a light in front) only by it. The
camera sees the row head-on from 7 m.
"""

from __future__ import annotations

import math


from .. import geometry
from .. import materials as m
from ..catalog import Sample
from ..scene_kit import (PLATE_CAMERA_DISTANCE, PLATE_LIGHT_CD, PLATE_LIGHT_DISTANCE, PLATE_MARGIN, Assets, camera,
                        directional, ortho_camera, plate_positions, point, spot, with_uv_scale)
from ..textures import TEXTURES, decode

CLAMP_TO_EDGE = 33071
AS_LOBE = (80.0, 80.0)           # a round, moderately sharp highlight: its shape shows every input change
TEXCOORD_1_SCALE = 3.0
SPOT_CONES = (0.22, 0.38)        # radians: at 0.75 m the edge band spans radii 0.17 … 0.30 m of the 1 m plate
SPOT_CD = 1.2
KEY_LUX = 2.0                    # the directional light (the samples' key light is 3 lux)
# The reference viewer draws at most 8 lights (viewer/renderer.py MAX_LIGHTS), a usual limit of
# forward renderers: 6 point lights, the spot and the directional light.


def _second_uv(mesh, scale: float):
    """The same mesh with TEXCOORD_1 = TEXCOORD_0 × scale: a set whose coordinates differ from TEXCOORD_0's."""
    return geometry.Mesh(mesh.positions, mesh.normals, mesh.tangents, [mesh.texcoords[0], mesh.texcoords[0] * scale],
                         mesh.indices, mesh.name)


def core_inputs(gltf, assets: Assets) -> None:
    checker = assets.texture("invalid-texels")
    directional_map = assets.texture("scratch-directional")
    constant = assets.texture("delta-080-000")
    clamped = assets.texture("scratch-directional", wrap=CLAMP_TO_EDGE)
    lobe = m.ashikhmin_shirley(*AS_LOBE, deformation="none")
    flat = geometry.plane(1.0, 1.0, segments=2)

    base_colour = m.scratched("a-base-colour", lobe, base_color=(0.95, 0.5, 0.25, 1.0))
    base_colour["pbrMetallicRoughness"]["baseColorTexture"] = m.texture_info(checker)
    dielectric = m.scratched("b-dielectric", lobe, base_color=(0.25, 0.5, 0.8, 1.0), metallic=0.0)
    partly = m.scratched("c-partly-metallic", lobe, base_color=(0.9, 0.75, 0.5, 1.0), metallic=0.5)
    partly["pbrMetallicRoughness"]["metallicRoughnessTexture"] = m.texture_info(checker)
    ggx = m.scratched("d-ggx-roughness", m.ggx(deformation="none"), roughness=0.45)
    ggx["pbrMetallicRoughness"]["metallicRoughnessTexture"] = m.texture_info(checker)
    normal_scale = m.scratched("e-normal-scale", m.ashikhmin_shirley(500.0, 40.0, deformation="none"),
                               normal_texture=m.texture_info(directional_map, scale=0.35))
    texcoord_1 = m.scratched("f-texcoord-1", m.ashikhmin_shirley(500.0, 40.0, deformation="smooth")
                             | m.scratch(directional_map, tex_coord=1))
    energy = m.scratched("g-energy-conserving", m.ashikhmin_shirley(50.0, 400.0, deformation="linear",
                                                                      energyConserving=True) | m.scratch(constant))
    clamp = m.scratched("h-clamp-to-edge", m.ashikhmin_shirley(500.0, 40.0, deformation="smooth")
                        | m.scratch(clamped))
    spot_lit = m.scratched("i-spot-cone", lobe)
    plates = [(base_colour, flat, None), (dielectric, flat, None), (partly, flat, "point"),
              (ggx, flat, "point"), (normal_scale, with_uv_scale(flat, (2.0, 2.0)), "point"),
              (texcoord_1, _second_uv(flat, TEXCOORD_1_SCALE), "point"), (energy, flat, "point"),
              (clamp, geometry.plane(1.0, 1.0, uv_scale=(2.0, 2.0), segments=2), "point"),
              (spot_lit, flat, "spot")]
    xs = plate_positions(len(plates))
    for x, (material, mesh, light) in zip(xs, plates):
        name = material["name"]
        index = gltf.mesh(name, [(gltf.geometry(mesh), gltf.material(material))])
        gltf.node(name=name, mesh=index, translation=(x, 0.0, 0.0))
        if light is None:
            continue
        if light == "point":
            point(gltf, (x, 0.0, PLATE_LIGHT_DISTANCE), candela=PLATE_LIGHT_CD, name=f"light-{name}")
        else:
            spot(gltf, (x, 0.0, PLATE_LIGHT_DISTANCE), (x, 0.0, 0.0), candela=SPOT_CD, cones=SPOT_CONES,
                 name=f"light-{name}")
    directional(gltf, (-0.2, 0.15, 1.0), lux=KEY_LUX)
    half_width = 0.5 * (xs[-1] - xs[0] + 1.0) + PLATE_MARGIN
    tan_half = max(half_width / assets.aspect, 0.5 + PLATE_MARGIN) / PLATE_CAMERA_DISTANCE
    camera(gltf, (0.0, 0.0, PLATE_CAMERA_DISTANCE), (0.0, 0.0, 0.0), yfov=2.0 * math.atan(tan_half),
           aspect=assets.aspect)


GRAZING = math.radians(75.0)     # the view's angle from the plate's normal: Schlick's (1 − VoH)⁵ = 0.22 there
GRAZING_EYE_DISTANCE = 4.0
GRAZING_LIGHT_DISTANCE = 1.2


def dielectric_grazing(gltf, assets: Assets) -> None:
    """A dark dielectric plate seen 75° from its normal, a point light at the mirror direction.

    At the mirror configuration h = n, so VoH = cos 75° and Schlick's F = 0.04 + 0.96 · 0.74⁵ ≈ 0.25:
    a renderer without the Fresnel term (F = F0 = 0.04) draws the highlight 6 × too dark. The base
    colour is dark (0.05) so that the diffuse lobe does not hide it.
    """
    _grazing_plate(gltf, assets, m.scratched("dark-dielectric", m.ashikhmin_shirley(*AS_LOBE, deformation="none"),
                                             base_color=(0.05, 0.05, 0.05, 1.0), metallic=0.0))


def black_dielectric_grazing(gltf, assets: Assets) -> None:
    """dielectric-grazing with a black base colour: no diffuse lobe at all, so under environment light
    the plate shows the specular lobe alone, F0 = 0.04 rising to F ≈ 0.25 at this view (what
    ``black-dielectric-grazing-outdoor-env-only`` judges: the dark dielectric's diffuse term under an
    environment is a different question, the one ``dielectric-grazing-outdoor-env-only`` asks)."""
    _grazing_plate(gltf, assets, m.scratched("black-dielectric", m.ashikhmin_shirley(*AS_LOBE, deformation="none"),
                                             base_color=(0.0, 0.0, 0.0, 1.0), metallic=0.0))


def _grazing_plate(gltf, assets: Assets, material: dict) -> None:
    """A 1 m plate facing +Z, the camera 75° from its normal, a point light at the mirror direction."""
    index = gltf.mesh("plate", [(gltf.geometry(geometry.plane(1.0, 1.0, segments=2)), gltf.material(material))])
    gltf.node(name="plate", mesh=index)
    view = (0.0, math.sin(GRAZING), math.cos(GRAZING))
    point(gltf, (0.0, -GRAZING_LIGHT_DISTANCE * view[1], GRAZING_LIGHT_DISTANCE * view[2]), candela=PLATE_LIGHT_CD,
          name="light")
    camera(gltf, tuple(GRAZING_EYE_DISTANCE * c for c in view), (0.0, 0.0, 0.0), yfov=0.2, aspect=assets.aspect)


ANISOTROPY_TEXTURE = "delta-040-090"     # decoded as KHR anisotropy: direction (0, 0.4) → +bitangent, strength 0.96
EMISSIVE_FACTOR = (0.8, 0.4, 0.2)
MIRROR_LOBE = (1e5, 1e5)                 # hard-exponents-extreme's sharpest lobe: about 0.2° wide


def texture_inputs(gltf, assets: Assets) -> None:
    """Three plates for the texture inputs core-inputs leaves out (issue 12 item 8):

    (a) KHR_materials_anisotropy's anisotropyTexture on a GGX plate (strength 0.8, roughness 0.5):
        the texture turns the anisotropy direction from the tangent to the bitangent (eq. (37)), so
        the highlight's long axis turns 90° when the texture is read, and its strength is × 0.96;
    (b) occlusionTexture (the invalid-texels map's red channel, 0 … 0.8, strength 1) on a metal:
        it darkens environment light only (glTF 2.0 §3.9.4), so the punctual case does not see it and
        the environment case proves it;
    (c) emissiveFactor (0.8, 0.4, 0.2) times an emissiveTexture (invalid-texels decoded as sRGB);
    (d) a near mirror (AS e = 1e5, no scratches): under environment light it shows the map's
        horizon across its middle, sharp to a fraction of a texel, so an engine that reads the
        environment from a coarser mip level than the base blurs it (the lod-off-by-one bug).

    A point light in front of each plate and a directional light from the front; camera head-on.
    """
    checker = assets.texture("invalid-texels")
    direction = assets.texture(ANISOTROPY_TEXTURE)
    anisotropy = {"anisotropyStrength": 0.8, "anisotropyTexture": m.texture_info(direction)}
    anisotropic = m.scratched("a-anisotropy-texture", m.ggx(deformation="none"), roughness=0.5, anisotropy=anisotropy)
    occluded = m.scratched("b-occlusion", m.ashikhmin_shirley(*AS_LOBE, deformation="none"))
    occluded["occlusionTexture"] = dict(m.texture_info(checker), strength=1.0)
    emissive = m.scratched("c-emissive", m.ashikhmin_shirley(*AS_LOBE, deformation="none"),
                           base_color=(0.3, 0.3, 0.3, 1.0))
    emissive["emissiveFactor"] = list(EMISSIVE_FACTOR)
    emissive["emissiveTexture"] = m.texture_info(checker)
    mirror = m.scratched("d-near-mirror", m.ashikhmin_shirley(*MIRROR_LOBE, deformation="none"))
    flat = geometry.plane(1.0, 1.0, segments=2)
    xs = plate_positions(4)
    for x, material in zip(xs, (anisotropic, occluded, emissive, mirror)):
        name = material["name"]
        index = gltf.mesh(name, [(gltf.geometry(flat), gltf.material(material))])
        gltf.node(name=name, mesh=index, translation=(x, 0.0, 0.0))
        point(gltf, (x, 0.0, PLATE_LIGHT_DISTANCE), candela=PLATE_LIGHT_CD, name=f"light-{name}")
    directional(gltf, (-0.2, 0.15, 1.0), lux=KEY_LUX)
    half_width = 0.5 * (xs[-1] - xs[0] + 1.0) + PLATE_MARGIN
    tan_half = max(half_width / assets.aspect, 0.5 + PLATE_MARGIN) / PLATE_CAMERA_DISTANCE
    camera(gltf, (0.0, 0.0, PLATE_CAMERA_DISTANCE), (0.0, 0.0, 0.0), yfov=2.0 * math.atan(tan_half),
           aspect=assets.aspect)


CLAMP_GRAZING_TEXTURE = "delta-080-000"   # Δ along the tangent (+X)
CLAMP_GRAZING_DELTA = 0.999               # clamped to 0.99 (eq. (22))
CLAMP_GRAZING_VIEW = math.radians(84.0)   # the view's angle from the normal, toward +X (the side Δ tilts to)
CLAMP_GRAZING_EXPONENT = 1e5          # a near mirror (0.2°): its mass stays near the peak that the clamp moves


def clamp_grazing_scale() -> float:
    """scratchTexture.scale giving |Δ| = CLAMP_GRAZING_DELTA from CLAMP_GRAZING_TEXTURE's texel (eqs. (18), (19))."""
    n = decode(TEXTURES[CLAMP_GRAZING_TEXTURE].pixels()[0, 0])
    target = CLAMP_GRAZING_DELTA
    return float(f"{n[2] * target / (math.hypot(n[0], n[1]) * math.sqrt(1.0 - target * target)):.6g}")


def delta_clamp_grazing(gltf, assets: Assets) -> None:
    """A plate whose constant Δ (|Δ| = 0.999 along +X, linear deformation, AS e = 1e5) is clamped,
    seen orthographically 84° from its normal from the +X side, lit by the environment.

    The deformed lobe peaks at h.xy = Δ: 81.9° from the normal once |Δ| is clamped to 0.99, 87.4°
    unclamped, and the linear warp squeezes a lobe this sharp against that peak. The view mirrored
    about the peak leaves at 79.8° (the sky just above the horizon) with the clamp and at the
    horizon or below without it. Measured with the viewer: without the clamp the plate's pixels
    change by 24 % on average, and the case's interior fails at 63 % (with e = 200 the lobe's
    inner half hardly moves and the change was 5 %, inside the budget). hard-delta-near-clamp's
    spheres show the difference only in a one-pixel crescent at their silhouettes, which the
    environment budget's edge allowance absorbs.
    """
    tex = assets.texture(CLAMP_GRAZING_TEXTURE)
    extension = (m.ashikhmin_shirley(CLAMP_GRAZING_EXPONENT, CLAMP_GRAZING_EXPONENT, deformation="linear")
                 | m.scratch(tex, scale=clamp_grazing_scale()))
    material = gltf.material(m.scratched("delta0.999-linear", extension))
    plate = geometry.plane(10.0, 0.5, segments=4)   # long in X: foreshortened by cos 84° ≈ 0.1 it looks 1.05 × 0.5 m
    index = gltf.mesh("plate", [(gltf.geometry(plate), material)])
    gltf.node(name="plate", mesh=index)
    view = (math.sin(CLAMP_GRAZING_VIEW), 0.0, math.cos(CLAMP_GRAZING_VIEW))
    ortho_camera(gltf, tuple(5.0 * c for c in view), (0.0, 0.0, 0.0), xmag=0.6, ymag=0.6 / assets.aspect)


SAMPLES = [
    Sample("core-inputs", "features",
           "one plate per core input: base colour, dielectric, partly metallic, GGX roughness, normal scale, "
           "TEXCOORD_1, energy flag, CLAMP_TO_EDGE, a spot cone",
           "Nine plates, each setting one input a wrong renderer would get wrong (module docstring of "
           "tools/samples/scenes/coverage.py): base colour factor × texture, metallic 0, metallic 0.5 × texture, "
           "GGX roughness factor × texture, normalTexture.scale 0.35, a scratch map on a distinct TEXCOORD_1, "
           "energyConserving under a point light, a CLAMP_TO_EDGE sampler, a spot whose cone edges lie on "
           "its plate; point lights in front, a directional light for all.",
           ("baseColorFactor", "baseColorTexture", "metallicFactor 0", "metallicFactor 0.5",
            "metallicRoughnessTexture", "roughnessFactor", "normalTexture.scale", "TEXCOORD_1",
            "energyConserving", "CLAMP_TO_EDGE", "spot light", "directional light"),
           core_inputs, textures=("invalid-texels", "scratch-directional", "delta-080-000"), size=(512, 68)),
    Sample("dielectric-grazing", "features",
           "a dark dielectric plate at a grazing view, the point light at its mirror direction",
           "One plate (metallic 0, base colour 0.05) seen 75° from its normal; the light sits where the "
           "plate mirrors the camera, so the highlight is Schlick's F at VoH = cos 75°, 0.25 against F0 = 0.04.",
           ("metallicFactor 0", "Fresnel", "grazing view"), dielectric_grazing, size=(160, 96)),
    Sample("black-dielectric-grazing", "features",
           "dielectric-grazing with a black base colour: the specular lobe alone, F0 = 0.04",
           "The plate of dielectric-grazing with base colour 0: no diffuse lobe, so under an environment "
           "the image is Schlick's Fresnel at a grazing view and nothing else.",
           ("metallicFactor 0", "Fresnel", "grazing view"), black_dielectric_grazing, size=(120, 72)),
    Sample("texture-inputs", "features",
           "KHR anisotropy texture, occlusion texture, emissive factor × texture, a near mirror: one plate each",
           "Three plates (module docstring of tools/samples/scenes/coverage.py, texture_inputs): GGX whose "
           "KHR_materials_anisotropy texture turns the anisotropy to the bitangent, a metal with an "
           "occlusionTexture (seen under environment light only), emissiveFactor × an sRGB emissiveTexture, "
           "a near mirror (e = 1e5) that shows the environment's base level.",
           ("KHR_materials_anisotropy anisotropyTexture", "occlusionTexture", "emissiveFactor", "emissiveTexture"),
           texture_inputs, textures=("invalid-texels", ANISOTROPY_TEXTURE), size=(448, 96)),
    Sample("delta-clamp-grazing", "hard",
           "|Δ| = 0.999 (clamped to 0.99) on a plate seen 84° from its normal, toward Δ",
           "One plate with a constant Δ along +X at |Δ| = 0.999, linear, AS e = 1e5, seen orthographically "
           "84° from its normal from +X: with the clamp the lobe mirrors the view to just above the horizon; "
           "without it, to the horizon or below.",
           ("|Δ| clamp", "grazing view", "orthographic camera"), delta_clamp_grazing,
           textures=(CLAMP_GRAZING_TEXTURE,), size=(96, 48)),
]
