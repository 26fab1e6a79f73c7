"""Procedural scenes for the benchmark, the tests and quick looks: no files needed.

- :func:`uv_sphere`: a UV sphere with analytic normals, tangents (+u, along the latitudes) and
  glTF UVs (v grows downward from the north pole).
- :func:`sky_environment`: an equirect sky (gradient, bright sun disk, dark ground).
- :func:`scratched_sphere_scene`: the benchmark's scratched anisotropic sphere, one light.
"""

from __future__ import annotations

import numpy as np

from burnish.scene.model import (Camera, Environment, Instance, Light, Material, Primitive,
                                 ScratchedAnisotropy, Scene, Texture, TextureRef, TextureTransform)

from .environment import equirect_directions


def uv_sphere(radius: float = 1.0, rings: int = 64, segments: int = 128) -> Primitive:
    """A UV sphere: p = r (sin θ sin φ, cos θ, sin θ cos φ), u = φ/2π, v = θ/π.

    At φ = 0 the sphere faces +Z with T = +X (right) and B = +Y (up), TANGENT.w = +1.
    The seam column is duplicated so u runs 0 → 1 without wrapping.
    """
    theta = np.linspace(0.0, np.pi, rings + 1)
    phi = np.linspace(0.0, 2.0 * np.pi, segments + 1)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    normal = np.stack((np.sin(t) * np.sin(p), np.cos(t), np.sin(t) * np.cos(p)), axis=-1)
    tangent = np.stack((np.cos(p), np.zeros_like(p), -np.sin(p)), axis=-1)
    uv = np.stack((p / (2.0 * np.pi), t / np.pi), axis=-1)
    idx = np.arange((rings + 1) * (segments + 1)).reshape(rings + 1, segments + 1)
    a, b = idx[:-1, :-1], idx[1:, :-1]
    c, d = idx[1:, 1:], idx[:-1, 1:]
    # Counter-clockwise seen from outside: (a, b, c) and (a, c, d) with θ down, φ to the right.
    tris = np.stack((np.stack((a, b, c), -1), np.stack((a, c, d), -1)), axis=2).reshape(-1, 3)
    # Drop the degenerate triangles at the poles (zero area, their tangent is fine anyway).
    n = normal.reshape(-1, 3)
    edge1, edge2 = n[tris[:, 1]] - n[tris[:, 0]], n[tris[:, 2]] - n[tris[:, 0]]
    tris = tris[np.linalg.norm(np.cross(edge1, edge2), axis=-1) > 1e-12]
    return Primitive(
        positions=(radius * n).astype(np.float32),
        indices=tris.reshape(-1).astype(np.uint32),
        normals=n.astype(np.float32),
        tangents=np.concatenate((tangent.reshape(-1, 3), np.ones((n.shape[0], 1))), axis=1).astype(np.float32),
        texcoords=[uv.reshape(-1, 2).astype(np.float32)],
        material=0,
    )


def sky_environment(width: int = 512, sun_direction=(0.45, 0.55, 0.7), sun_radiance: float = 2000.0,
                    sun_angle: float = 0.03) -> Environment:
    """An outdoor equirect environment (width × width/2, float32 radiance).

    A blue-to-white sky gradient above the horizon, a grey-brown ground below, and a sun disk of
    angular radius ``sun_angle`` radians toward ``sun_direction`` (environment frame).
    """
    height = width // 2
    d, _ = equirect_directions(height, width)
    y = d[..., 1:2]
    zenith, horizon, ground = np.array([0.15, 0.3, 0.8]), np.array([0.9, 0.95, 1.0]), np.array([0.12, 0.1, 0.08])
    sky = horizon + (zenith - horizon) * np.clip(y, 0.0, 1.0) ** 0.5
    image = np.where(y > 0.0, sky, ground + (horizon - ground) * np.exp(40.0 * np.minimum(y, 0.0)))
    sun = np.asarray(sun_direction, float)
    sun /= np.linalg.norm(sun)
    cos_angle = d @ sun
    image = image + sun_radiance * (cos_angle > np.cos(sun_angle))[..., None] * np.array([1.0, 0.95, 0.85])
    return Environment(image=image.astype(np.float32), name="procedural sky")


def groove_scratch_map(size: int = 256, count: int = 24, depth: float = 0.6) -> np.ndarray:
    """A simple scratch map without tools/: sinusoidal grooves along the image's x axis.

    Returns (size, size, 3) uint16 normal-map codes; the tilt is ``depth`` at the steepest.
    """
    y = (np.arange(size) + 0.5) / size
    slope = depth * np.sin(2.0 * np.pi * count * y)                     # ∂h/∂y per row
    px = np.zeros((size, size))
    py = np.broadcast_to(-slope[:, None], (size, size))
    inv = 1.0 / np.sqrt(1.0 + px * px + py * py)
    n = np.stack((px * inv, py * inv, inv), axis=-1)
    return np.rint((n + 1.0) * 0.5 * 65535.0).astype(np.uint16)


def scratch_map(size: int = 512, seed: int = 7) -> np.ndarray:
    """A directional scratch map from burnish.tools.scratches (16-bit codes)."""
    from burnish.tools.scratches import generator as scratches

    return scratches.generate(scratches.preset("directional", size=size, seed=seed), bits=16).normal


def scratched_sphere_scene(exponents=(20.0, 400.0), distribution: str = "ashikhmin-shirley",
                           deformation: str = "smooth", scratch: np.ndarray | None = None,
                           tiling=(4.0, 2.0), light_direction=(-0.5, -0.4, -1.0),
                           light_intensity: float = 3.0, environment: Environment | None = None) -> Scene:
    """The benchmark scene: a unit sphere with a scratched anisotropic metal, one directional light,
    and a camera whose view the sphere fills.

    exponents : AS (e_x, e_y) (e_x along the latitudes), or Ward/GGX roughness pairs.
    scratch : (N, N, 3) uint16 codes; default :func:`scratch_map`.
    tiling : KHR_texture_transform scale of the scratch map over the sphere's UVs.
    light_direction : the direction the light travels (world).
    """
    if scratch is None:
        scratch = scratch_map()
    ext = ScratchedAnisotropy(distribution=distribution, deformation=deformation,
                              scratch=TextureRef(Texture(scratch, name="scratches"), 0, 1.0,
                                                 TextureTransform(scale=tuple(tiling))))
    if distribution == "ashikhmin-shirley":
        ext.exponents = tuple(exponents)
    elif distribution == "ward":
        ext.ward_roughness = tuple(exponents)
    material = Material(name="scratched metal", base_color=(0.95, 0.93, 0.88, 1.0), metallic=1.0,
                        roughness=0.3, scratched=ext)
    light_world = np.eye(4)
    direction = np.asarray(light_direction, float)
    direction /= np.linalg.norm(direction)
    # A node whose −Z is the light's direction.
    z = -direction
    x = np.cross((0.0, 1.0, 0.0), z)
    x = x / np.linalg.norm(x) if np.linalg.norm(x) > 1e-9 else np.array([1.0, 0.0, 0.0])
    light_world[:3, 0], light_world[:3, 1], light_world[:3, 2] = x, np.cross(z, x), z
    camera_world = np.eye(4)
    distance = 2.8
    camera_world[2, 3] = distance
    yfov = 2.0 * np.arcsin(1.0 / distance) * 1.02     # the sphere just fills the height
    return Scene(instances=[Instance(uv_sphere(), np.eye(4), "sphere")], materials=[material],
                 cameras=[Camera(camera_world, "perspective", yfov, None, 0.1, 10.0, name="front")],
                 lights=[Light("directional", light_world, (1.0, 1.0, 1.0), light_intensity, name="sun")],
                 environment=environment, source="procedural scratched sphere")
