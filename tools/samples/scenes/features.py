"""Feature matrices: exponents, rotation, deformation × scale, distributions, energy, tiling, GGX."""

from __future__ import annotations

import math

from .. import geometry
from .. import materials as m
from ..catalog import Sample, View
from ..gltf_writer import MIRRORED_REPEAT, REPEAT, axis_angle
from ..scene_kit import (Assets, camera, directional, plate_row, sphere_grid,
                        with_second_uv, with_uv_scale)

STUDIO = View(environment="studio")
OUTDOOR = View(environment="outdoor")

# --------------------------------------------------------------------- exponent grid

# e_x across (left to right), e_y down (top to bottom): 0 … 1e4, roughly ×3 per step.
GRID_EXPONENTS = (0.0, 10.0, 30.0, 100.0, 300.0, 1000.0, 10000.0)


def exponent_grid(gltf, assets: Assets) -> None:
    rows, names = [], []
    for ey in GRID_EXPONENTS:
        row, row_names = [], []
        for ex in GRID_EXPONENTS:
            name = f"ex{ex:g}-ey{ey:g}"
            row.append(gltf.material(m.scratched(name, m.ashikhmin_shirley(ex, ey))))
            row_names.append(name)
        rows.append(row)
        names.append(row_names)
    sphere_grid(gltf, assets.aspect, rows, radius=0.42, spacing=1.0, sphere=geometry.uv_sphere(0.42, 48, 24), names=names)


# --------------------------------------------------------------------- rotation test

SLANT = math.radians(30.0)


def rotation_uv_transform(rotation: float) -> dict:
    """KHR_texture_transform turning the scratch map by ``rotation`` about the plate's centre.

    KHR_texture_transform samples at uv' = offset + M(r)·uv with M(r) = [[cos r, sin r],
    [−sin r, cos r]] in (u, v) (its GLSL ``mat3(cos, −sin, 0, sin, cos, 0, 0, 0, 1)``, column-major):
    the image appears turned clockwise by r. ``offset = c − M c`` keeps the centre c = (½, ½) in place.
    """
    c, s = math.cos(rotation), math.sin(rotation)
    offset = (0.5 - 0.5 * (c + s), 0.5 - 0.5 * (c - s))
    return {"offset": [offset[0], offset[1]], "rotation": rotation}


def rotation_test(gltf, assets: Assets) -> None:
    """Five facing plates; (e) must look exactly like (a), and (c), (d) each undo half of (b).

    (a) reference: uv and tangents along +X;
    (b) uv and tangents slanted 30° CCW: lobe and scratches both turned 30°;
    (c) (b) + rotation −30°: the lobe is back along +X, the scratches stay slanted;
    (d) (b) + KHR_texture_transform rotation +30° on the scratch map: the scratches are back
        (their content by KHR_texture_transform, their perturbation Δ with it, spec eq. (21)),
        the lobe stays slanted;
    (e) both: identical to (a).
    A flipped sign shows: rotation → lobe at 60°; the texture rotation → scratches at 60°; the
    rotation of Δ in eq. (21) → the perturbation at 60° to the grooves (the highlight no longer
    breaks across them).
    """
    tex = assets.texture("scratch-brushed")
    base = m.ashikhmin_shirley(20.0, 1000.0, deformation="smooth")
    transform = rotation_uv_transform(SLANT)
    variants = [
        ("a-reference", {}, None, 0.0),
        ("b-slanted", {}, None, SLANT),
        ("c-slanted-rotation", {"rotation": -SLANT}, None, SLANT),
        ("d-slanted-texture-transform", {}, transform, SLANT),
        ("e-slanted-both", {"rotation": -SLANT}, transform, SLANT),
    ]
    materials, meshes, names = [], [], []
    for name, extra, uv_transform, slant in variants:
        materials.append(gltf.material(m.scratched(name, base | extra | m.scratch(tex, transform=uv_transform))))
        meshes.append(geometry.plane(1.0, 1.0, uv_angle=slant, segments=2))
        names.append(name)
    plate_row(gltf, assets.aspect, materials, meshes=meshes, names=names)


# ---------------------------------------------------------- deformation × scratch scale

DEFORMATION_MODES = ("none", "linear", "smooth")
SCRATCH_SCALES = (0.0, 0.5, 1.0, 2.0)


def deformation_modes(gltf, assets: Assets) -> None:
    tex = assets.texture("scratch-directional")
    rows, names = [], []
    for mode in DEFORMATION_MODES:
        row, row_names = [], []
        for scale in SCRATCH_SCALES:
            name = f"{mode}-scale{scale:g}"
            extension = m.ashikhmin_shirley(400.0, 60.0, deformation=mode) | m.scratch(tex, scale=scale)
            row.append(gltf.material(m.scratched(name, extension)))
            row_names.append(name)
        rows.append(row)
        names.append(row_names)
    sphere = with_uv_scale(geometry.uv_sphere(0.42, 64, 32), (2.0, 1.0))
    sphere_grid(gltf, assets.aspect, rows, sphere=sphere, names=names)


# ------------------------------------------------------------ matched distributions

AS_EXPONENTS = (30.0, 300.0)
# Half-maximum widths match when α_GGX = k · α_Beckmann: Beckmann falls to ½ at tan θ = α √(ln 2),
# GGX at tan θ = α √(√2 − 1), so k = √(ln 2 / (√2 − 1)) ≈ 1.294. AS and Ward match through eq. (40).
GGX_WIDTH_FACTOR = math.sqrt(math.log(2.0) / (math.sqrt(2.0) - 1.0))


def matched_ggx() -> tuple[float, float]:
    """(roughnessFactor, anisotropyStrength) giving α_t, α_b = k·α_x, k·α_y of AS_EXPONENTS (eq. (9))."""
    ax, ay = (GGX_WIDTH_FACTOR * m.alpha_from_exponent(e) for e in AS_EXPONENTS)
    # eq. (9): α_b = α = roughness², α_t = mix(α, 1, s²)  ⇒  s² = (α_t − α)/(1 − α).
    roughness = math.sqrt(ay)
    strength = math.sqrt((ax - ay) / (1.0 - ay))
    return round(roughness, 6), round(strength, 6)


def distributions(gltf, assets: Assets) -> None:
    tex = assets.texture("scratch-directional")
    ward_alpha = [round(m.alpha_from_exponent(e), 6) for e in AS_EXPONENTS]
    roughness, strength = matched_ggx()
    rows, names = [], []
    for scratched in (False, True):
        scratch = m.scratch(tex) if scratched else {}
        suffix = "-scratched" if scratched else ""
        as_ = gltf.material(m.scratched(f"ashikhmin-shirley{suffix}",
                                        m.ashikhmin_shirley(*AS_EXPONENTS) | scratch))
        ward = gltf.material(m.scratched(f"ward{suffix}", m.ward(*ward_alpha) | scratch))
        ggx = gltf.material(m.scratched(f"ggx{suffix}", m.ggx() | scratch, roughness=roughness,
                                        anisotropy={"anisotropyStrength": strength}))
        rows.append([as_, ward, ggx])
        names.append([f"ashikhmin-shirley{suffix}", f"ward{suffix}", f"ggx{suffix}"])
    sphere = with_uv_scale(geometry.uv_sphere(0.42, 64, 32), (2.0, 1.0))
    sphere_grid(gltf, assets.aspect, rows, sphere=sphere, names=names)


# --------------------------------------------------------------------------- furnace

FURNACE_COLUMNS = (("no-scratches", None, None), ("linear-0.4", "linear", "delta-040-000"),
                   ("smooth-0.4", "smooth", "delta-040-000"), ("linear-0.8", "linear", "delta-080-000"),
                   ("smooth-0.8", "smooth", "delta-080-000"))


def energy_furnace(gltf, assets: Assets) -> None:
    """White metal (F0 = 1) in the white environment, energyConserving off (top) and on (bottom)."""
    rows, names = [], []
    for energy in (False, True):
        row, row_names = [], []
        for label, mode, delta in FURNACE_COLUMNS:
            extension = m.ashikhmin_shirley(50.0, 400.0, energyConserving=energy)
            if delta is not None:
                extension |= {"deformation": mode} | m.scratch(assets.texture(delta))
            name = f"{label}-energy-{'on' if energy else 'off'}"
            row.append(gltf.material(m.scratched(name, extension, base_color=m.WHITE)))
            row_names.append(name)
        rows.append(row)
        names.append(row_names)
    sphere_grid(gltf, assets.aspect, rows, key=None, names=names)


# ------------------------------------------------------------------------- tiling


def texture_tiling(gltf, assets: Assets) -> None:
    """(a) uv × 4 in the mesh, (b) KHR_texture_transform scale 4 (must match a), (c) plus offset
    and a texCoord override to TEXCOORD_1, (d) scale (−4, 4): mirrored, so Δx flips (eq. (21))."""
    tex = assets.texture("scratch-random")
    extension = m.ashikhmin_shirley(500.0, 40.0)
    plain = geometry.plane(1.0, 1.0, segments=2)
    variants = [
        ("a-uv-times-4", None, None, with_uv_scale(plain, (4.0, 4.0))),
        ("b-transform-scale-4", {"scale": [4.0, 4.0]}, None, plain),
        ("c-offset-texcoord-1", {"offset": [0.25, 0.5], "scale": [4.0, 4.0], "texCoord": 1}, 0,
         with_second_uv(plain)),
        ("d-mirrored", {"scale": [-4.0, 4.0]}, None, plain),
    ]
    materials, meshes, names = [], [], []
    for name, transform, tex_coord, mesh in variants:
        extension_ = extension | m.scratch(tex, transform=transform, tex_coord=tex_coord)
        materials.append(gltf.material(m.scratched(name, extension_)))
        meshes.append(mesh)
        names.append(name)
    plate_row(gltf, assets.aspect, materials, meshes=meshes, names=names)


# ------------------------------------------------------------------- mirrored uv

MIRRORED_UV_SCALE = 2.0        # two repeats per plate, as on the Fig. 12 plate


def mirrored_uv(gltf, assets: Assets) -> None:
    """The same scratched plate twice; the right one's texture is mirrored in u (TANGENT.w = −1).

    (a) uv u = ½ + 2x: T = +X, B = cross(N, T) = +Y, w = +1;
    (b) u = ½ − 2x, the mirror image of (a) about the plate's vertical axis: +u, hence T, runs
        along −X while image-up stays +Y, so cross(N, T) = −Y and w = −1 gives B = +Y (spec
        eq. (1)); a texel's Δ = (Δx, Δy) then tilts the frame toward −Δx X + Δy Y, the mirror of (a).
    The scene is symmetric about x = 0 (plates, their lights and the camera), so the render must be
    too. A renderer that ignores w takes B = −Y on (b): every Δy flips there, and the lit side of each
    pit moves to the other end of the pit.
    """
    tex = assets.texture("scratch-directional")
    extension = m.ashikhmin_shirley(500.0, 40.0) | m.scratch(tex)
    variants = (("a-uv", 1.0), ("b-mirrored-u", -1.0))
    materials = [gltf.material(m.scratched(name, extension)) for name, _ in variants]
    meshes = [geometry.plane(1.0, 1.0, uv_scale=(sign * MIRRORED_UV_SCALE, MIRRORED_UV_SCALE), segments=2)
              for _, sign in variants]
    plate_row(gltf, assets.aspect, materials, meshes=meshes, names=[name for name, _ in variants])


def eight_bit_plate(gltf, assets: Assets) -> None:
    """Fig. 12's plates with the scratch map re-quantized to 8 bits (issue 12 item 9).

    Left: the 8-bit map as the core normalTexture (deformation none), right: as the scratch map
    (deformation smooth). Both 8-bit paths (core normal map and scratch map) are filtered as the
    16-bit original would be (spec §6.5); llvmpipe's UNORM8 filtering rounds them to whole codes.
    """
    tex = assets.texture("scratch-directional-8bit")
    extension = m.ashikhmin_shirley(500.0, 40.0)
    naive = gltf.material(m.scratched("normal-map-8bit", extension | {"deformation": "none"},
                                      normal_texture=m.texture_info(tex)))
    mdf = gltf.material(m.scratched("mdf-deformation-8bit", extension | {"deformation": "smooth"} | m.scratch(tex)))
    plate = with_uv_scale(geometry.plane(1.0, 1.0, segments=2), (2.0, 2.0))
    plate_row(gltf, assets.aspect, [naive, mdf], meshes=[plate, plate], names=["normal-map-8bit", "mdf-8bit"])


def mirrored_repeat(gltf, assets: Assets) -> None:
    """The scratch map tiled 2 × 2 with REPEAT (left) and MIRRORED_REPEAT (right).

    MIRRORED_REPEAT only addresses texels (spec §3.4): the second tile shows the image mirrored,
    and Δ keeps the texels' decoded direction (it is not flipped there, unlike a negative
    KHR_texture_transform scale, eq. (21)). A renderer that samples MIRRORED_REPEAT as REPEAT, or
    that flips Δ in mirrored tiles, changes the right plate's second tiles.
    """
    extension = m.ashikhmin_shirley(500.0, 40.0)
    materials = [gltf.material(m.scratched(name, extension | m.scratch(assets.texture("scratch-directional",
                                                                                       wrap=wrap))))
                 for name, wrap in (("repeat", REPEAT), ("mirrored-repeat", MIRRORED_REPEAT))]
    plate = with_uv_scale(geometry.plane(1.0, 1.0, segments=2), (2.0, 2.0))
    plate_row(gltf, assets.aspect, materials, meshes=[plate, plate], names=["repeat", "mirrored-repeat"])


# ------------------------------------------------------------- KHR anisotropy + GGX

KHR_ANISOTROPY = {"anisotropyStrength": 0.6, "anisotropyRotation": 0.4}
KHR_ROUGHNESS = 0.35


def khr_anisotropy(gltf, assets: Assets) -> None:
    """A KHR_materials_anisotropy torus (left) and the same material gaining scratches (right)."""
    tex = assets.texture("scratch-brushed")
    plain = gltf.material(m.core("khr-anisotropy", roughness=KHR_ROUGHNESS, anisotropy=dict(KHR_ANISOTROPY)))
    scratched = gltf.material(m.scratched("khr-anisotropy-with-scratches", m.ggx(deformation="smooth") | m.scratch(tex),
                                          roughness=KHR_ROUGHNESS, anisotropy=dict(KHR_ANISOTROPY)))
    torus = with_uv_scale(geometry.torus(0.55, 0.22, 72, 36), (4.0, 1.0))
    tilt = axis_angle((1.0, 0.0, 0.0), math.radians(55.0))
    for x, material, name in ((-0.85, plain, "khr-anisotropy"), (0.85, scratched, "with-scratches")):
        index = gltf.mesh(name, [(gltf.geometry(torus), material)])
        gltf.node(name=name, mesh=index, translation=(x, 0.0, 0.0), rotation=tilt)
    camera(gltf, (0.0, 0.4, 4.2), (0.0, 0.0, 0.0), yfov=0.42, aspect=assets.aspect)
    directional(gltf, (-0.4, 0.65, 0.65))


SAMPLES = [
    Sample("exponent-grid", "features",
           "7 × 7 spheres over e_x × e_y from 0 to 10⁴",
           "Like Khronos' AnisotropyStrengthTest: e_x grows left to right, e_y top to bottom "
           "(0, 10, 30, 100, 300, 1000, 10000); the diagonal is isotropic, e = 0 is a uniform lobe.",
           ("ashikhmin-shirley", "exponents", "orthographic camera"), exponent_grid,
           views=(View(), STUDIO, OUTDOOR), size=(256, 256)),
    Sample("rotation-test", "features",
           "tangents slanted 30°, undone by rotation, by KHR_texture_transform, by both",
           "Five plates: (a) reference, (b) uv and tangents slanted 30°, (c) undone for the lobe by "
           "rotation = −30°, (d) undone for the scratches by KHR_texture_transform rotation 30°, "
           "(e) both: must equal (a). A flipped sign turns something by 60°.",
           ("rotation", "KHR_texture_transform rotation", "spec eq. (3)", "spec eq. (21)"),
           rotation_test, textures=("scratch-brushed",), size=(560, 128)),
    Sample("deformation-modes-scale", "features",
           "deformation none / linear / smooth × scratch scale 0, 0.5, 1, 2",
           "Rows: deformation none (the scratch map is ignored: every sphere alike), linear, smooth; "
           "columns: scratchTexture.scale 0 (Δ = 0), 0.5, 1, 2.",
           ("deformation none", "deformation linear", "deformation smooth", "scratchTexture.scale"),
           deformation_modes, textures=("scratch-directional",), views=(View(), STUDIO), size=(320, 240)),
    Sample("distributions-matched", "features",
           "Ashikhmin–Shirley, Ward and GGX with matched highlight widths",
           "Columns AS e = (30, 300), Ward α = √(2/(e + 2)) = (0.25, 0.081), GGX from core roughness and "
           "KHR_materials_anisotropy strength, matched at half maximum; bottom row with the scratch map.",
           ("ashikhmin-shirley", "ward", "ggx", "KHR_materials_anisotropy", "fallback eq. (40)"),
           distributions, textures=("scratch-directional",), views=(View(), STUDIO), size=(288, 192)),
    Sample("energy-furnace", "features",
           "energyConserving off / on in the white furnace",
           "White metal (F0 = 1) lit only by the uniform white environment; columns: no scratches, linear and "
           "smooth at |Δ| = 0.4 and 0.8; top row energyConserving false, bottom true (eq. (31)).",
           ("energyConserving", "deformation linear", "deformation smooth", "constant Δ", "furnace"),
           energy_furnace, textures=("delta-040-000", "delta-080-000"),
           views=(View(environment="white", lights=False),), size=(320, 128)),
    Sample("texture-tiling", "features",
           "scratch-map tiling through KHR_texture_transform",
           "(a) mesh uv × 4, (b) KHR_texture_transform scale 4 (must match a), (c) offset and a texCoord "
           "override to TEXCOORD_1, (d) scale (−4, 4): the mirrored map flips Δx.",
           ("KHR_texture_transform scale", "KHR_texture_transform offset", "KHR_texture_transform texCoord",
            "TEXCOORD_1", "spec eq. (21) sign"), texture_tiling, textures=("scratch-random",),
           size=(448, 128)),
    Sample("khr-anisotropy-scratches", "features",
           "a KHR_materials_anisotropy material gaining scratches with distribution ggx (GLB)",
           "Two tori with the same core roughness and KHR_materials_anisotropy; the right one adds the "
           "extension with distribution ggx and a brushed scratch map. A .glb with the image embedded.",
           ("ggx", "KHR_materials_anisotropy", "GLB", "embedded image"), khr_anisotropy,
           textures=("scratch-brushed",), views=(View(), STUDIO, OUTDOOR), size=(384, 192), glb=True),
    Sample("mirrored-uv", "features",
           "a scratched plate and its mirror image: texture mirrored in u, TANGENT.w = −1",
           "Left: uv along +X, w = +1; right: the same plate with u → 1 − u, so T points along −X and "
           "w = −1 keeps B = cross(N, T)·w up the image. The render must be mirror-symmetric; ignoring w "
           "flips every Δy on the right plate, lighting the pits from the wrong side.",
           ("TANGENT.w = −1", "mirrored uv", "spec eq. (1)", "deformation smooth"), mirrored_uv,
           textures=("scratch-directional",), size=(320, 176)),
    Sample("eight-bit-scratches", "features",
           "Fig. 12's plates with an 8-bit scratch map and an 8-bit core normal map",
           "The directional scratch map re-quantized to 8 bits, as the core normalTexture (left) and as the "
           "scratch map (right). Filtered 8-bit values must keep their sub-code precision (spec §6.5).",
           ("8-bit scratch map", "8-bit core normalTexture", "deformation smooth"), eight_bit_plate,
           textures=("scratch-directional-8bit",), size=(320, 176)),
    Sample("mirrored-repeat", "features",
           "the scratch map tiled with REPEAT (left) and MIRRORED_REPEAT (right)",
           "Two plates, uv × 2. On the right the sampler mirrors every second tile; Δ is not flipped there "
           "(MIRRORED_REPEAT only addresses texels, spec §3.4).",
           ("MIRRORED_REPEAT", "REPEAT", "spec §3.4 wrap modes"), mirrored_repeat,
           textures=("scratch-directional",), size=(320, 176)),
]
