"""Samples that reproduce the paper's figures (Figs. 3, 5/9, 8, 12, 13, 14, 15).

The paper compares three renderings of one anisotropic metal: the original surface, naive
normal mapping, and MDF deformation. The scenes hold three materials:

- original: the extension without a scratch map (Δ = 0 everywhere);
- normal map: the same map as the core ``normalTexture`` with ``deformation: "none"``: the
  whole tangent frame tilts with the normal (what a glTF author gets from a normal map), so
  the lobe keeps its anisotropy on the bumps. This is *not* the paper's naive baseline
  (eq. (3), spec eq. (42): the perturbed normal with φ of the unperturbed frame, which turns
  the lobe isotropic on the bumps); that one is a renderer technique, not an asset:
  ``burnish render --technique normal-map`` on the MDF material;
- MDF deformation: the map as ``scratchTexture``, ``deformation: "smooth"`` (normative).
"""

from __future__ import annotations

import math

from .. import geometry
from .. import materials as m
from ..catalog import Sample, View
from ..scene_kit import (Assets, TABLETOP, camera, directional, kettle, kettle_meshes, ortho_camera,
                        plate_row, point, sphere_grid, with_uv_scale)

STUDIO = View(environment="studio")
NO_ENVIRONMENT = View()


def comparison(gltf, assets: Assets, extension: dict, texture: str, *, scale: float | None = None,
               base_color=m.SILVER, prefix: str = "") -> list[int]:
    """[original, core normal map, MDF deformation] materials sharing one base ``extension``."""
    tex = assets.texture(texture)
    original = gltf.material(m.scratched(f"{prefix}original", dict(extension), base_color=base_color))
    naive = gltf.material(m.scratched(f"{prefix}normal-map", extension | {"deformation": "none"},
                                      base_color=base_color, normal_texture=m.texture_info(tex, scale=scale)))
    mdf = gltf.material(m.scratched(f"{prefix}mdf-deformation",
                                    extension | {"deformation": "smooth"} | m.scratch(tex, scale=scale),
                                    base_color=base_color))
    return [original, naive, mdf]


def fig03(gltf, assets: Assets) -> None:
    """Isotropic, then two anisotropic exponent pairs (the first material is the bare default)."""
    isotropic = gltf.material(m.scratched("isotropic-defaults", {}))      # {} = AS, e = (100, 100)
    along_t = gltf.material(m.scratched("ex20-ey800", m.ashikhmin_shirley(20.0, 800.0)))
    along_b = gltf.material(m.scratched("ex800-ey20", m.ashikhmin_shirley(800.0, 20.0)))
    sphere_grid(gltf, assets.aspect, [[isotropic, along_t, along_b]], radius=0.45, spacing=1.1,
                names=[["isotropic", "anisotropic-ex20-ey800", "anisotropic-ex800-ey20"]])


def fig05_fig09(gltf, assets: Assets) -> None:
    """Three plates: original, normal-mapped domes, MDF-deformed domes."""
    extension = m.ashikhmin_shirley(500.0, 40.0)
    plate_row(gltf, assets.aspect, comparison(gltf, assets, extension, "bumps"),
              names=["original", "normal-map", "mdf-deformation"])


FIG08_DELTAS = ("delta-020-000", "delta-040-000", "delta-040-045")
FIG08_MODES = ("linear", "smooth")
FIG08_LIGHT_HEIGHT = 0.2    # a point light this far over each plate's centre (see fig08's docstring)


def fig08(gltf, assets: Assets) -> None:
    """The MDF itself, drawn on plates: rows linear / smooth, columns three constant Δ.

    An orthographic camera looks straight down and a point light hangs 0.2 m over each plate's
    centre, so the half vector sweeps the projected disk across the plate (|p| up to ≈ 0.55 at
    the edges) and the highlight on the plate is a picture of D'(p), with image right = +T and
    image up = +B.
    """
    extension = m.ashikhmin_shirley(120.0, 25.0)
    flat = geometry.plane(1.0, 1.0, segments=2)
    spacing = 1.15
    for i, mode in enumerate(FIG08_MODES):
        for j, delta in enumerate(FIG08_DELTAS):
            tex = assets.texture(delta)
            name = f"{mode}-{delta}"
            material = gltf.material(m.scratched(name, extension | {"deformation": mode} | m.scratch(tex)))
            x, z = (j - 1) * spacing, (i - 0.5) * spacing
            mesh = gltf.mesh(name, [(gltf.geometry(flat), material)])
            gltf.node(name=name, mesh=mesh, translation=(x, 0.0, z), rotation=TABLETOP)
            point(gltf, (x, FIG08_LIGHT_HEIGHT, z), candela=0.15, name=f"light-{name}")
    xmag, ymag = spacing + 0.6, 0.5 * spacing + 0.6
    xmag, ymag = max(xmag, ymag * assets.aspect), max(ymag, xmag / assets.aspect)
    ortho_camera(gltf, (0.0, 5.0, 0.0), (0.0, 0.0, 0.0), xmag=xmag, ymag=ymag, up=(0.0, 0.0, -1.0))


def fig12(gltf, assets: Assets) -> None:
    """A scratched plate under a point light: core normal map (left) and MDF deformation (right)."""
    extension = m.ashikhmin_shirley(500.0, 40.0)
    _, naive, mdf = comparison(gltf, assets, extension, "scratch-directional")
    plate = with_uv_scale(geometry.plane(1.0, 1.0, segments=2), (2.0, 2.0))
    plate_row(gltf, assets.aspect, [naive, mdf], meshes=[plate, plate], names=["normal-map", "mdf-deformation"])


KETTLE_SPACING = 1.9


def _kettle_row(gltf, materials: list[int], names: list[str], aspect: float) -> None:
    parts = kettle_meshes()
    for k, (material, name) in enumerate(zip(materials, names)):
        kettle(gltf, parts, material, name=name, translation=((k - 1) * KETTLE_SPACING, 0.0, 0.0), yaw=-0.35)
    camera(gltf, (0.0, 1.2, 6.2), (0.0, 0.1, 0.0), yfov=0.44, aspect=aspect)
    directional(gltf, (-0.6, 0.7, 0.55))
    point(gltf, (2.8, 1.6, 2.2), candela=6.0, name="rim")


def fig13(gltf, assets: Assets) -> None:
    """Ashikhmin–Shirley kettles: original, core normal map, MDF deformation."""
    extension = m.ashikhmin_shirley(800.0, 40.0)
    _kettle_row(gltf, comparison(gltf, assets, extension, "scratch-directional"),
                ["original", "normal-map", "mdf-deformation"], assets.aspect)


def fig14(gltf, assets: Assets) -> None:
    """The same kettles with Ward's distribution, α from eq. (40) for e = (800, 40)."""
    alpha = (round(m.alpha_from_exponent(800.0), 4), round(m.alpha_from_exponent(40.0), 4))
    extension = m.ward(*alpha)
    _kettle_row(gltf, comparison(gltf, assets, extension, "scratch-directional"),
                ["original", "normal-map", "mdf-deformation"], assets.aspect)


def fig15(gltf, assets: Assets) -> None:
    """Four kettles (Ward normal map, Ward MDF, AS normal map, AS MDF), a close-up camera on each belly."""
    ward = m.ward(round(m.alpha_from_exponent(800.0), 4), round(m.alpha_from_exponent(40.0), 4))
    _, ward_nm, ward_mdf = comparison(gltf, assets, ward, "scratch-mixed", prefix="ward-")
    _, as_nm, as_mdf = comparison(gltf, assets, m.ashikhmin_shirley(800.0, 40.0), "scratch-mixed", prefix="as-")
    parts = kettle_meshes()
    spacing = 2.2
    places = [(-0.5, 0.5), (0.5, 0.5), (-0.5, -0.5), (0.5, -0.5)]
    labels = ["a-ward-normal-map", "b-ward-mdf", "c-as-normal-map", "d-as-mdf"]
    for (gx, gz), material, label in zip(places, (ward_nm, ward_mdf, as_nm, as_mdf), labels):
        x, z = gx * spacing, gz * spacing
        kettle(gltf, parts, material, name=label, translation=(x, 0.0, z))
    # Cameras in the order (a)–(d): 0.75 m in front of each belly, looking at its front face.
    for (gx, gz), label in zip(places, labels):
        x, z = gx * spacing, gz * spacing
        camera(gltf, (x + 0.25, 0.25, z + 0.55 + 0.75), (x, 0.05, z + 0.45), yfov=math.radians(28.0),
               aspect=assets.aspect, name=f"close-up-{label}")
        point(gltf, (x - 0.35, 0.75, z + 1.3), candela=2.0, name=f"light-{label}")


SAMPLES = [
    Sample("fig03-exponents", "paper",
           "isotropic vs two anisotropic exponent pairs",
           "Three spheres: e = (100, 100) from an empty extension object (every default), then "
           "(20, 800) and (800, 20); the highlight stretches along the axis with the lower exponent.",
           ("ashikhmin-shirley", "exponents", "defaults"), fig03, figure="Fig. 3",
           views=(NO_ENVIRONMENT, STUDIO), size=(384, 128)),
    Sample("fig05-fig09-illusory-bumps", "paper",
           "illusory hemispherical bumps on an anisotropic plate",
           "Original plate (Fig. 5a); the domes as a core normal map with deformation none (the frame tilts, "
           "the lobe stays anisotropic); the domes as a scratch map with MDF deformation (Fig. 9b). The paper's "
           "naive panels (Fig. 5b / 9a: isotropic-looking highlights on the bumps) are the MDF plate rendered "
           "with the viewer's --technique normal-map.",
           ("ashikhmin-shirley", "deformation smooth", "deformation none", "core normalTexture"),
           fig05_fig09, textures=("bumps",), figure="Fig. 5, Fig. 9", size=(384, 144)),
    Sample("fig08-linear-vs-smooth", "paper",
           "linear vs smooth deformation of the MDF, drawn on plates",
           "Top-down view; each plate shows D' over the projected disk. Rows: linear (eq. 20), "
           "smooth (eq. 24); columns: Δ = 0.2 along T, 0.4 along T, 0.4 at 45°. The lobe's centre moves to Δ; "
           "linear bends it more at the moved centre than smooth.",
           ("deformation linear", "deformation smooth", "constant Δ", "orthographic camera"), fig08,
           textures=FIG08_DELTAS, figure="Fig. 8", size=(288, 192)),
    Sample("fig12-scratched-plate-point-light", "paper",
           "a scratched plate under a point light: core normal map vs MDF",
           "Directional scratches as a core normal map (left) and as a scratch map with MDF deformation "
           "(right): the deformed MDF scatters light along the rim of the highlight (Fig. 12b). Fig. 12a is the "
           "right plate with --technique normal-map.",
           ("ashikhmin-shirley", "deformation smooth", "core normalTexture", "point light"), fig12,
           textures=("scratch-directional",), figure="Fig. 12", size=(320, 176)),
    Sample("fig13-ashikhmin-shirley-object", "paper",
           "Ashikhmin–Shirley kettles, with and without the studio environment",
           "Kettles (lathe body and knob with analytic tangents; spout and handle with MikkTSpace): original, "
           "core normal map, MDF deformation. One asset, two views: punctual lights only, and the studio.",
           ("ashikhmin-shirley", "deformation smooth", "core normalTexture", "MikkTSpace tangents",
            "environment lighting"), fig13, textures=("scratch-directional",), figure="Fig. 13",
           views=(NO_ENVIRONMENT, STUDIO), size=(440, 200)),
    Sample("fig14-ward-object", "paper",
           "the same kettles with Ward's distribution",
           "As Fig. 13 with distribution ward and α = √(2/(e + 2)) of the same exponents.",
           ("ward", "wardRoughness", "deformation smooth", "core normalTexture", "environment lighting"),
           fig14, textures=("scratch-directional",), figure="Fig. 14", views=(NO_ENVIRONMENT, STUDIO),
           size=(440, 200)),
    Sample("fig15-close-up", "paper",
           "close-up cameras on scratched kettles: Ward and AS, normal map vs MDF",
           "Four kettles and four cameras: (a) Ward with a core normal map, (b) Ward MDF, (c) AS with a core "
           "normal map, (d) AS MDF; the scratch map is magnified about 2× at 256².",
           ("ward", "ashikhmin-shirley", "deformation smooth", "core normalTexture", "several cameras"),
           fig15, textures=("scratch-mixed",), figure="Fig. 15",
           views=tuple(View(camera=k, environment="studio") for k in range(4)), size=(256, 256)),
]
