"""Hard cases: grazing view, extreme exponents, |Δ| at the clamp, invalid texels, lights behind,
tiny and huge scales (DESIGN §5's list of cases every implementation must survive)."""

from __future__ import annotations

import math

from .. import geometry
from .. import materials as m
from ..catalog import Sample, View
from ..scene_kit import (TABLETOP, Assets, camera, directional, plate_row, point, sphere_grid,
                        spot, with_uv_scale)
from ..textures import TEXTURES, decode

STUDIO = View(environment="studio")


def grazing_camera(gltf, assets: Assets) -> None:
    """A 4 m scratched plate seen 88° from its normal, lit from the far side (forward scattering)."""
    tex = assets.texture("scratch-mixed")
    material = gltf.material(m.scratched("grazing", m.ashikhmin_shirley(300.0, 40.0) | m.scratch(tex)))
    plate = with_uv_scale(geometry.plane(4.0, 4.0, segments=4), (4.0, 4.0))
    mesh = gltf.mesh("plate", [(gltf.geometry(plate), material)])
    gltf.node(name="plate", mesh=mesh, rotation=TABLETOP)
    camera(gltf, (0.0, 0.1, 2.2), (0.0, 0.0, -1.0), yfov=0.3, aspect=assets.aspect)
    point(gltf, (0.0, 0.22, -3.2), candela=8.0, name="far")


EXTREME = ((0.0, 0.0), (0.0, 1e5), (1e5, 0.0), (1e5, 1e5))


def exponents_extreme(gltf, assets: Assets) -> None:
    """e = 0 (a uniform lobe) and 1e5 (a near mirror; pow(z, e) loses precision, eq. (6) does not)."""
    tex = assets.texture("scratch-directional")
    row, names = [], []
    for ex, ey in EXTREME:
        name = f"ex{ex:g}-ey{ey:g}"
        row.append(gltf.material(m.scratched(name, m.ashikhmin_shirley(ex, ey))))
        names.append(name)
    row.append(gltf.material(m.scratched("ex1e+05-ey1e+05-scratched", m.ashikhmin_shirley(1e5, 1e5) | m.scratch(tex))))
    names.append("ex1e+05-ey1e+05-scratched")
    sphere_grid(gltf, assets.aspect, [row], names=[names])


CLAMP_TEXTURE = "delta-070-030"
CLAMP_TARGETS = (0.98, 0.99, 0.999)     # |Δ| after scaling; 0.999 is clamped to 0.99 (eq. (22))


def clamp_scale(target: float) -> float:
    """The scratchTexture.scale that turns the (decoded) texel of CLAMP_TEXTURE into |Δ| = target.

    With n the decoded texel and s the scale, |Δ| = s·|n.xy| / √(s²|n.xy|² + n.z²) (eqs. (18), (19)),
    so s = n.z · |Δ| / (|n.xy| √(1 − |Δ|²)). Rounded to 6 significant digits.
    """
    n = decode(TEXTURES[CLAMP_TEXTURE].pixels()[0, 0])
    xy = math.hypot(n[0], n[1])
    return float(f"{n[2] * target / (xy * math.sqrt(1.0 - target * target)):.6g}")


def delta_at_scale(scale: float) -> float:
    n = decode(TEXTURES[CLAMP_TEXTURE].pixels()[0, 0])
    xy = scale * math.hypot(n[0], n[1])
    return xy / math.hypot(xy, n[2])


def delta_near_clamp(gltf, assets: Assets) -> None:
    """Spheres with a constant Δ at 30° of |Δ| 0.98, 0.99, 0.999; rows linear, smooth.

    Light and camera share the view direction, so every point's half vector is its view vector
    and the displaced lobe (centre at Δ, |Δ| ≈ 1: near the horizon) lights a crescent near each
    sphere's silhouette.
    """
    tex = assets.texture(CLAMP_TEXTURE)
    rows, names = [], []
    for mode in ("linear", "smooth"):
        row, row_names = [], []
        for target in CLAMP_TARGETS:
            scale = clamp_scale(target)
            name = f"{mode}-delta{target:g}"
            extension = m.ashikhmin_shirley(200.0, 200.0, deformation=mode) | m.scratch(tex, scale=scale)
            row.append(gltf.material(m.scratched(name, extension)))
            row_names.append(name)
        rows.append(row)
        names.append(row_names)
    sphere_grid(gltf, assets.aspect, rows, key=(0.0, 0.0, 1.0), names=names)


def invalid_texels(gltf, assets: Assets) -> None:
    """Left: no scratches; right: a map whose checkerboard cells hold invalid texels (Δ = 0 there,
    so those cells must look exactly like the left plate). Sampled NEAREST, so no texel mixes."""
    tex = assets.texture("invalid-texels", nearest=True)
    extension = m.ashikhmin_shirley(400.0, 40.0)
    plain = gltf.material(m.scratched("no-scratches", dict(extension)))
    invalid = gltf.material(m.scratched("invalid-texels", extension | m.scratch(tex)))
    plate_row(gltf, assets.aspect, [plain, invalid], names=["no-scratches", "invalid-texels"])


def lights_behind(gltf, assets: Assets) -> None:
    """A one-sided scratched plate facing the camera with four lights behind or in its plane.

    The directional, point and spot lights behind it and the directional light in its plane all
    give NoL ≤ 0, so f = 0 (eq. (17)) whatever the scratch map does: only the weak front light
    (left, low) may light the plate. A renderer that tilts the normal by the scratches leaks
    light through the plate.
    """
    tex = assets.texture("scratch-mixed")
    material = gltf.material(m.scratched("scratched", m.ashikhmin_shirley(300.0, 30.0) | m.scratch(tex)))
    plate = geometry.plane(1.5, 1.5, segments=2)
    mesh = gltf.mesh("plate", [(gltf.geometry(plate), material)])
    gltf.node(name="plate", mesh=mesh)
    directional(gltf, (0.2, 0.3, -1.0), lux=5.0, name="behind-directional")
    directional(gltf, (1.0, 0.0, 0.0), lux=5.0, name="in-plane-directional")
    point(gltf, (0.3, 0.2, -0.6), candela=5.0, name="behind-point")
    spot(gltf, (-0.4, 0.0, -1.2), (0.0, 0.0, 0.0), candela=8.0, name="behind-spot")
    point(gltf, (-1.4, -0.6, 1.6), candela=0.6, name="front-fill")
    camera(gltf, (0.0, 0.0, 3.0), (0.0, 0.0, 0.0), yfov=0.6, aspect=assets.aspect)


SCRATCH_SCALES = (1.0, 0.001, 1000.0, -1.0)
TEXTURE_SCALES = (1.0, 0.001, 1000.0)


def scratch_scale(gltf, assets: Assets) -> None:
    """scratchTexture.scale 1 (reference), 0.001 (Δ ≈ 0), 1000 (|Δ| → 1, clamped), −1 (Δ flipped)."""
    tex = assets.texture("scratch-directional")
    materials, names = [], []
    for scale in SCRATCH_SCALES:
        name = f"scale{scale:g}"
        extension = m.ashikhmin_shirley(500.0, 40.0) | m.scratch(tex, scale=scale)
        materials.append(gltf.material(m.scratched(name, extension)))
        names.append(name)
    plate = with_uv_scale(geometry.plane(1.0, 1.0, segments=2), (2.0, 2.0))
    plate_row(gltf, assets.aspect, materials, meshes=[plate] * len(materials), names=names)


def texture_scale(gltf, assets: Assets) -> None:
    """KHR_texture_transform scale 1 (reference), 0.001 (one texel spans the plate: a constant Δ),
    1000 (the map minified 1000×: only a filtered or supersampled renderer converges)."""
    tex = assets.texture("scratch-directional")
    materials, names = [], []
    for scale in TEXTURE_SCALES:
        name = f"transform-scale{scale:g}"
        transform = None if scale == 1.0 else {"scale": [scale, scale]}
        extension = m.ashikhmin_shirley(500.0, 40.0) | m.scratch(tex, transform=transform)
        materials.append(gltf.material(m.scratched(name, extension)))
        names.append(name)
    plate_row(gltf, assets.aspect, materials, names=names)


SAMPLES = [
    Sample("hard-grazing-camera", "hard",
           "a scratched plate seen 88° from its normal",
           "Camera 0.1 m over a 4 m plate; a point light low on the far side. h.z → 0 and NoV → 0.",
           ("grazing view", "deformation smooth"), grazing_camera, textures=("scratch-mixed",),
           views=(View(), STUDIO), size=(256, 128)),
    Sample("hard-exponents-extreme", "hard",
           "exponents 0 and 1e5",
           "e = (0, 0), (0, 1e5), (1e5, 0), (1e5, 1e5), and (1e5, 1e5) with scratches: a uniform lobe, "
           "a line, a near mirror (the stable form, eq. (6), keeps float32 precision).",
           ("exponents 0", "exponents 1e5", "spec eq. (6)"), exponents_extreme, textures=("scratch-directional",),
           views=(View(), STUDIO), size=(360, 80)),
    Sample("hard-delta-near-clamp", "hard",
           "|Δ| ≈ 0.98, 0.99 and 0.999 (clamped to 0.99)",
           "A constant Δ at 30° scaled by scratchTexture.scale to |Δ| = 0.98, 0.99, 0.999; rows linear, "
           "smooth. The lobe sits near the horizon: a crescent at each silhouette.",
           ("clamp eq. (22)", "deformation linear", "deformation smooth", "scratchTexture.scale"),
           delta_near_clamp, textures=(CLAMP_TEXTURE,), views=(View(), STUDIO), size=(288, 192)),
    Sample("hard-invalid-texels", "hard",
           "a scratch map with invalid (zero-length, black, below-horizon, too short) texels",
           "Right plate: every other 16-texel cell holds invalid texels, which give Δ = 0 (eq. (19)), so "
           "those cells must match the unscratched left plate. NEAREST sampling.",
           ("invalid texels eq. (19)", "NEAREST sampler"), invalid_texels, textures=("invalid-texels",),
           size=(320, 176)),
    Sample("hard-lights-behind", "hard",
           "lights behind and in the plane of the surface",
           "Directional, point and spot lights behind a one-sided scratched plate, one directional light in "
           "its plane, and a weak front light: only the front light may show (f = 0 when NoL ≤ 0).",
           ("NoL ≤ 0", "spot light", "directional light", "point light"), lights_behind,
           textures=("scratch-mixed",), size=(256, 256)),
    Sample("hard-scratch-scale", "hard",
           "scratchTexture.scale 1, 0.001, 1000 and −1",
           "Tiny scale: Δ ≈ 0 (like no scratches). Huge: |Δ| → 1 at every texel with any tilt, clamped to "
           "0.99. −1: Δ flips (eq. (18)).",
           ("scratchTexture.scale", "clamp eq. (22)"), scratch_scale, textures=("scratch-directional",),
           size=(448, 128)),
    Sample("hard-texture-scale", "hard",
           "KHR_texture_transform scale 1, 0.001 and 1000",
           "0.001 magnifies one texel over the whole plate (a constant Δ); 1000 minifies the map 1000× "
           "(only filtering or supersampling converges).",
           ("KHR_texture_transform scale", "magnification", "minification"), texture_scale,
           textures=("scratch-directional",), size=(384, 144)),
]
