"""The minification ladder (issue 15): one scratched plate seen at 1, 2, 4, … 32 texels per pixel.

Why cameras and not a row of plates or a long plate in perspective: a plate facing the camera
head-on, lit by a directional light, gives every pixel the same view and half vector whatever
the camera's distance, because a ray's direction depends on its pixel only. Camera N sits
2^N times as far as camera 0 with the same field of view, so image N differs from image 0
*only* in how many scratch-map texels fall into each pixel: 2^N at the image centre (and
within 9 % of it at the corners, the cos² of the half field of view). Every level is then
a clean measurement (the same highlight, the same reflected environment, one minification),
the levels side by side are the near-to-far picture, and a reference renderer can spend
its sub-pixel rays where they are needed (N × N rays per pixel grow with the level).

The plate is 8 m square with the scratch map repeated 8 × 8 times (4096 texels across, 512 a
metre), so even camera 5 (32:1, 2048 texels across at 64 pixels) sees only the plate.
The cameras look at a point slightly off the plate's centre (:data:`AIM`) so that no pixel
grid lines up with the texel grid.
"""

from __future__ import annotations

import math

import numpy as np

from .. import geometry
from .. import materials as m
from ..catalog import Sample, View
from ..scene_kit import Assets, camera, directional, with_uv_scale

#: The scratch map (512², pits stretched within 30° ± 15°, 1.5–4 texels across).
TEXTURE = "scratch-directional"
TEXTURE_SIZE = 512
PLATE_SIDE = 8.0                # metres
REPEATS = 8                     # the map 8 × 8 times over the plate: 4096 texels across
#: Image height (pixels) at which camera N shows 2^N texels per pixel; at another height H
#: it shows 2^N · SIZE / H.
SIZE = 64
LEVELS = 6                      # cameras 0 … 5: 1, 2, 4, 8, 16, 32 texels per pixel
YFOV = 0.6                      # radians: the highlight's half vectors span about ±0.15 rad
#: Exponents of the plate: lobe widths 1/√e ≈ 0.06 and 0.13 rad, narrow against the pits'
#: slopes (|Δ| up to ≈ 0.5), so a pixel covering many pits must look very unlike its mean Δ.
EXPONENTS = (1000.0, 200.0)
#: Toward the directional light: 0.1 rad right and above the view axis, so the undeformed
#: highlight sits a third of the way to the upper right corner, not on the exact backscatter.
LIGHT = (0.08, 0.12, 1.0)
LIGHT_LUX = 3.0
#: Every camera looks down −Z through this point of the plate (metres), not its centre: at the
#: centre a pixel corner would meet a texel corner, and at exactly 2:1 the bilinear base-level
#: lookup at the pixel centre *is* the 2 × 2 box of mip level 1 (the methods would tie by
#: alignment, not by merit). 63.2 and 29.0 texels off the centre break that at every level.
AIM = (0.1234, 0.0567)


def texels_per_metre() -> float:
    return TEXTURE_SIZE * REPEATS / PLATE_SIDE


def camera_distance(level: int) -> float:
    """Distance (m) at which a pixel at the image centre spans 2^level texels at SIZE pixels."""
    pixel_angle = 2.0 * math.tan(0.5 * YFOV) / SIZE
    return 2.0 ** level / (texels_per_metre() * pixel_angle)


def ladder(gltf, assets: Assets) -> None:
    """The plate (T = +X, B = +Y, facing +Z), six cameras on +Z, one directional light."""
    tex = assets.texture(TEXTURE)
    material = gltf.material(m.scratched("scratched", m.ashikhmin_shirley(*EXPONENTS) | m.scratch(tex)))
    plate = with_uv_scale(geometry.plane(PLATE_SIDE, PLATE_SIDE, segments=2), (float(REPEATS), float(REPEATS)))
    mesh = gltf.mesh("plate", [(gltf.geometry(plate), material)])
    gltf.node(name="plate", mesh=mesh)
    for level in range(LEVELS):
        d = camera_distance(level)
        camera(gltf, (AIM[0], AIM[1], d), (AIM[0], AIM[1], 0.0), yfov=YFOV, aspect=assets.aspect,
               name=f"camera-{2 ** level}-to-1")
    directional(gltf, np.asarray(LIGHT), lux=LIGHT_LUX, name="key")


SAMPLES = [
    Sample("minification-ladder", "hard",
           "one scratched plate at 1, 2, 4, 8, 16 and 32 texels per pixel (camera N: 2^N)",
           "A head-on plate under a directional light; camera N is 2^N times as far as camera 0 with the "
           "same field of view, so every pixel keeps its half vector and only the texels per pixel grow "
           "(2^N at 64 × 64). The ground truth at a distance is the footprint average of the deformed "
           "lobe (spec §6.7): the scratches' halo must stay while mipmapping averages Δ away.",
           ("minification", "deformation smooth", "several cameras", "directional light"), ladder,
           textures=(TEXTURE,), views=tuple(View(camera=level) for level in range(LEVELS))
           + tuple(View(camera=level, environment="studio", lights=False) for level in range(LEVELS)),
           size=(SIZE, SIZE)),
]
