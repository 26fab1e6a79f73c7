"""Building blocks shared by the sample scenes: textures, layouts, cameras and lights.

Layouts (world as glTF, +Y up, metres):
- a *row of plates*: 1 m plates facing +Z (T = +X, B = +Y) side by side along X, each with its
  own point light in front of its centre, seen head-on by a perspective camera far away;
- a *grid of spheres*: spheres in the XY plane facing an orthographic camera on +Z, so every
  sphere is seen from the same direction and only its material differs;
- *kettles*: the lathe-revolved kettle (body, lid knob, spout, handle) in a row along X.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import geometry
from .geometry import Mesh
from .gltf_writer import LINEAR, LINEAR_MIPMAP_LINEAR, NEAREST, REPEAT, GltfBuilder, axis_angle, look_at
from .mikktspace import with_tangents

# A tabletop plate is the XY-plane plate turned −90° about X: normal +Z → +Y, image-up +Y → −Z.
TABLETOP = axis_angle((1.0, 0.0, 0.0), -math.pi / 2)
PLATE_SPACING = 1.25
PLATE_MARGIN = 0.12              # metres of background around a row of plates
PLATE_LIGHT_DISTANCE = 0.75      # point light in front of each plate's centre
PLATE_CAMERA_DISTANCE = 7.0      # far enough that every plate is seen nearly head-on
KEY_LIGHT_LUX = 3.0              # directional key light (lux); E = 3 keeps AS peaks near 1e2
PLATE_LIGHT_CD = 0.6             # candela: E ≈ 1.1 at the plate's centre


@dataclass
class Assets:
    """What a scene needs from the build: texture lookup, and the aspect of its renders.

    Textures are added to ``gltf`` on demand. folder : the output folder (``samples/``);
    textures are read from it when ``embed`` (a .glb carries its images in its BIN chunk),
    otherwise referenced by relative URI. aspect : width/height of the sample's suggested
    render size; every camera of the scene uses it, so the framing is the one intended.
    """

    gltf: GltfBuilder
    folder: Path
    embed: bool = False
    aspect: float = 1.0

    def texture(self, name: str, *, nearest: bool = False, wrap: int = REPEAT) -> int:
        uri = f"textures/{name}.png"
        if self.embed:
            image = self.gltf.image_bytes((self.folder / uri).read_bytes(), name)
        else:
            image = self.gltf.image_uri(uri)
        sampler = (self.gltf.sampler(mag=NEAREST, min_=NEAREST, wrap=wrap) if nearest
                   else self.gltf.sampler(mag=LINEAR, min_=LINEAR_MIPMAP_LINEAR, wrap=wrap))
        return self.gltf.texture(image, sampler)


def fov_to_fit(half_extent: float, distance: float) -> float:
    """Vertical field of view (radians) that shows ±half_extent at ``distance``."""
    return 2.0 * math.atan(half_extent / distance)


def camera(gltf: GltfBuilder, eye, target, *, yfov: float, aspect: float, name: str = "camera") -> int:
    translation, rotation = look_at(eye, target)
    cam = gltf.camera_perspective(yfov, aspect=aspect, name=name)
    return gltf.node(name=name, camera=cam, translation=translation, rotation=rotation)


def ortho_camera(gltf: GltfBuilder, eye, target, *, xmag: float, ymag: float, up=(0.0, 1.0, 0.0),
                 name: str = "camera") -> int:
    translation, rotation = look_at(eye, target, up)
    cam = gltf.camera_orthographic(xmag, ymag, name=name)
    return gltf.node(name=name, camera=cam, translation=translation, rotation=rotation)


def directional(gltf: GltfBuilder, toward_light, *, lux: float = KEY_LIGHT_LUX, color=(1.0, 1.0, 1.0),
                name: str = "key") -> int:
    """A directional light shining from direction ``toward_light`` (it travels the opposite way)."""
    d = np.asarray(toward_light, np.float64)
    d = d / math.sqrt(float(geometry.dot3(d, d)))
    up = (0.0, 0.0, 1.0) if abs(d[1]) > 0.99 else (0.0, 1.0, 0.0)
    _, rotation = look_at(d, (0.0, 0.0, 0.0), up)
    light = gltf.light("directional", intensity=lux, color=color, name=name)
    return gltf.node(name=name, light=light, rotation=rotation)


def point(gltf: GltfBuilder, position, *, candela: float, color=(1.0, 1.0, 1.0), name: str = "point") -> int:
    light = gltf.light("point", intensity=candela, color=color, name=name)
    return gltf.node(name=name, light=light, translation=position)


def spot(gltf: GltfBuilder, position, target, *, candela: float, cones=(0.3, 0.5), name: str = "spot") -> int:
    translation, rotation = look_at(position, target)
    light = gltf.light("spot", intensity=candela, cones=cones, name=name)
    return gltf.node(name=name, light=light, translation=translation, rotation=rotation)


def with_uv_scale(mesh: Mesh, scale: tuple[float, float]) -> Mesh:
    """The same mesh with TEXCOORD_0 multiplied by ``scale`` (tangent directions are unchanged)."""
    uv = mesh.texcoords[0] * np.asarray(scale, np.float32)
    return Mesh(mesh.positions, mesh.normals, mesh.tangents, [uv, *mesh.texcoords[1:]], mesh.indices, mesh.name)


def with_second_uv(mesh: Mesh) -> Mesh:
    """The same mesh with TEXCOORD_1 a copy of TEXCOORD_0 (for texCoord overrides)."""
    return Mesh(mesh.positions, mesh.normals, mesh.tangents, [mesh.texcoords[0], mesh.texcoords[0].copy()],
                mesh.indices, mesh.name)


# ---------------------------------------------------------------------------- plates


def plate_positions(count: int, spacing: float = PLATE_SPACING) -> list[float]:
    return [(k - (count - 1) / 2) * spacing for k in range(count)]


def plate_row(gltf: GltfBuilder, aspect: float, materials: list[int], *, meshes: list[Mesh] | None = None,
              light_candela: float = PLATE_LIGHT_CD, names: list[str] | None = None) -> None:
    """1 m plates facing the camera along X, a point light in front of each, a camera on +Z.

    Each light hangs PLATE_LIGHT_DISTANCE in front of its plate's centre, so the highlight is
    centred on the plate and the half vector sweeps |p| up to ≈ 0.3 at the plate's edges; its
    neighbours' lights are 1.25 m to the side, far outside any lobe of the samples. The camera
    looks down −Z from PLATE_CAMERA_DISTANCE and fits the row (plus a margin) to ``aspect``.
    Plates: T = +X, B = +Y (the texture's up is the world's up).
    """
    count = len(materials)
    xs = plate_positions(count)
    flat = geometry.plane(1.0, 1.0, segments=2)
    for k, (x, material) in enumerate(zip(xs, materials)):
        mesh = meshes[k] if meshes is not None else flat
        name = names[k] if names else f"plate-{k}"
        index = gltf.mesh(name, [(gltf.geometry(mesh), material)])
        gltf.node(name=name, mesh=index, translation=(x, 0.0, 0.0))
        point(gltf, (x, 0.0, PLATE_LIGHT_DISTANCE), candela=light_candela, name=f"light-{k}")
    half_width = 0.5 * (xs[-1] - xs[0] + 1.0) + PLATE_MARGIN
    half_height = 0.5 + PLATE_MARGIN
    distance = PLATE_CAMERA_DISTANCE
    tan_half = max(half_width / aspect, half_height) / distance
    camera(gltf, (0.0, 0.0, distance), (0.0, 0.0, 0.0), yfov=2.0 * math.atan(tan_half), aspect=aspect)


# --------------------------------------------------------------------------- spheres


def sphere_grid(gltf: GltfBuilder, aspect: float, materials: list[list[int]], *, radius: float = 0.4,
                spacing: float = 1.0, key=(-0.45, 0.55, 0.7), lux: float = KEY_LIGHT_LUX,
                sphere: Mesh | None = None, names: list[list[str]] | None = None) -> tuple[float, float]:
    """Spheres in rows (top row first) in the XY plane, an orthographic camera on +Z, a key light.

    The camera's xmag/ymag fit the grid (plus a margin) and equal ``aspect``. Returns them.
    ``key`` None leaves the scene without punctual lights.
    """
    sphere = sphere or geometry.uv_sphere(radius, 64, 32)
    geometry_ = gltf.geometry(sphere)
    rows, cols = len(materials), max(len(row) for row in materials)
    for i, row in enumerate(materials):
        for j, material in enumerate(row):
            name = names[i][j] if names else f"sphere-{i}-{j}"
            index = gltf.mesh(name, [(geometry_, material)])
            x = (j - (cols - 1) / 2) * spacing
            y = ((rows - 1) / 2 - i) * spacing
            gltf.node(name=name, mesh=index, translation=(x, y, 0.0))
    xmag = 0.5 * (cols - 1) * spacing + radius + 0.15
    ymag = 0.5 * (rows - 1) * spacing + radius + 0.15
    xmag, ymag = max(xmag, ymag * aspect), max(ymag, xmag / aspect)
    ortho_camera(gltf, (0.0, 0.0, 10.0), (0.0, 0.0, 0.0), xmag=xmag, ymag=ymag)
    if key is not None:
        directional(gltf, key, lux=lux)
    return xmag, ymag


# --------------------------------------------------------------------------- kettles

# Texture repeats over the kettle: u around (about 3.4 m at the belly), v along the profile
# (about 1.6 m), so scratches are about as long one way as the other.
KETTLE_UV_SCALE = (3.0, 1.5)


@functools.lru_cache(maxsize=1)
def kettle_meshes() -> tuple[Mesh, ...]:
    """Body and knob (lathe, analytic tangents), spout and handle (swept tubes, MikkTSpace).

    Cached: one Node run per build; callers must not modify the meshes."""
    body = with_uv_scale(geometry.kettle_body(), KETTLE_UV_SCALE)
    knob = with_uv_scale(geometry.knob(), (1.0, 1.0))
    spout = geometry.tube(np.array(geometry.SPOUT_PATH), (0.09, 0.04), 40, 24, uv_repeat=2.0, name="spout")
    handle = geometry.tube(np.array(geometry.HANDLE_PATH), (0.045, 0.045), 48, 20, uv_repeat=3.0, name="handle")
    spout_mesh, handle_mesh = with_tangents([(*spout, "spout"), (*handle, "handle")])
    return (body, knob, spout_mesh, handle_mesh)


def kettle(gltf: GltfBuilder, parts, material: int, *, name: str, translation, yaw: float = 0.0) -> int:
    """One kettle (four primitives sharing ``material``) placed by a node; returns the node."""
    index = gltf.mesh(name, [(gltf.geometry(part), material) for part in parts])
    return gltf.node(name=name, mesh=index, translation=translation,
                     rotation=axis_angle((0.0, 1.0, 0.0), yaw) if yaw else None)
