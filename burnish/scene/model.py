"""Scene model dataclasses: what a renderer needs of a glTF (or USD) scene, already
resolved (node transforms multiplied out, accessors decoded, images decoded).

Conventions
-----------
- World space as glTF: right-handed, +Y up, metres. Matrices are 4×4 float64,
  column vectors (``world @ [x, y, z, 1]``).
- Vertex data are float32 arrays as decoded (normalized integers already mapped to
  [0, 1] or [-1, 1]); indices are uint32 triangles, three per face.
- Images keep their stored values (uint8 or uint16, no colour conversion): the slot
  decides whether a texture is sRGB (base colour, emissive) or linear (everything
  else, the scratch map in particular; spec eq. (18)).
- Equirectangular environments: direction d (world, unit) maps to
  u = 0.5 + atan2(d.x, -d.z) / 2π, v = acos(d.y) / π (row 0 is the zenith), after a
  rotation of the environment by ``rotation`` radians about +Y.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# glTF sampler wrap modes (OpenGL enums).
REPEAT, CLAMP_TO_EDGE, MIRRORED_REPEAT = 10497, 33071, 33648


@dataclass
class Texture:
    """A decoded image with its sampler."""

    image: np.ndarray                 # (H, W, C) uint8 or uint16, C in 1…4, row 0 = top
    wrap_s: int = REPEAT
    wrap_t: int = REPEAT
    mag_filter: int | None = None     # glTF enums; None = implementation's choice
    min_filter: int | None = None
    name: str = ""                    # for messages: the image URI or "bufferView 3"

    @property
    def bits(self) -> int:
        return 16 if self.image.dtype == np.uint16 else 8


@dataclass
class TextureTransform:
    """KHR_texture_transform: uv' = T(offset) · R(rotation) · S(scale) · uv."""

    offset: tuple[float, float] = (0.0, 0.0)
    rotation: float = 0.0
    scale: tuple[float, float] = (1.0, 1.0)

    def matrix(self) -> np.ndarray:
        """3×3 float64 matrix of the transform, acting on column vectors (u, v, 1).

        The rotation is [[cos r, sin r], [-sin r, cos r]] in (u, v): the sense that
        KHR_texture_transform's example (the lower-left quadrant, "rotated clockwise 90°")
        and its implementations use; its GLSL snippet gives this matrix when read row by
        row. Spec §3.4 explains what this means for Δ (eq. (21)).
        """
        c, s = np.cos(self.rotation), np.sin(self.rotation)
        translation = np.array([[1, 0, self.offset[0]], [0, 1, self.offset[1]], [0, 0, 1]], float)
        rotation = np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]], float)
        scale = np.diag([self.scale[0], self.scale[1], 1.0])
        return translation @ rotation @ scale


@dataclass
class TextureRef:
    """A textureInfo: which texture, which TEXCOORD set, its scale/strength and transform."""

    texture: Texture
    texcoord: int = 0
    scale: float = 1.0                # normalTextureInfo.scale, occlusion strength, else 1
    transform: TextureTransform | None = None


@dataclass
class ScratchedAnisotropy:
    """EXT_materials_scratched_anisotropy, with the spec's defaults."""

    distribution: str = "ashikhmin-shirley"
    exponents: tuple[float, float] = (100.0, 100.0)
    ward_roughness: tuple[float, float] = (0.2, 0.2)
    rotation: float = 0.0
    deformation: str = "smooth"
    energy_conserving: bool = False
    scratch: TextureRef | None = None


@dataclass
class Anisotropy:
    """KHR_materials_anisotropy."""

    strength: float = 0.0
    rotation: float = 0.0
    texture: TextureRef | None = None


@dataclass
class Material:
    name: str = ""
    base_color: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    base_color_texture: TextureRef | None = None
    metallic: float = 1.0
    roughness: float = 1.0
    metallic_roughness_texture: TextureRef | None = None
    normal_texture: TextureRef | None = None
    occlusion_texture: TextureRef | None = None
    emissive: tuple[float, float, float] = (0.0, 0.0, 0.0)
    emissive_texture: TextureRef | None = None
    alpha_mode: str = "OPAQUE"
    alpha_cutoff: float = 0.5
    double_sided: bool = False
    scratched: ScratchedAnisotropy | None = None
    anisotropy: Anisotropy | None = None


@dataclass
class Primitive:
    positions: np.ndarray             # (N, 3) float32
    indices: np.ndarray               # (3M,) uint32
    normals: np.ndarray | None = None        # (N, 3) float32
    tangents: np.ndarray | None = None       # (N, 4) float32, w = bitangent sign
    texcoords: list[np.ndarray] = field(default_factory=list)  # TEXCOORD_n: (N, 2) float32
    material: int | None = None       # index into Scene.materials; None = glTF default material


@dataclass
class Instance:
    """A primitive placed in the world by a node."""

    primitive: Primitive
    world: np.ndarray                 # (4, 4) float64
    node: str = ""                    # node name or "/nodes/3", for messages


@dataclass
class Camera:
    world: np.ndarray                 # (4, 4) float64; the camera looks down its local -Z, +Y up
    type: str = "perspective"         # or "orthographic"
    yfov: float = 0.8                 # radians (perspective)
    aspect: float | None = None       # None: use the image's
    znear: float = 0.01
    zfar: float | None = None         # None: infinite projection
    xmag: float = 1.0                 # half extents (orthographic)
    ymag: float = 1.0
    name: str = ""


@dataclass
class Light:
    """KHR_lights_punctual; direction is the node's local -Z."""

    type: str                         # "directional", "point" or "spot"
    world: np.ndarray                 # (4, 4) float64
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    intensity: float = 1.0            # lux (directional) or candela (point, spot)
    range: float | None = None
    inner_cone: float = 0.0
    outer_cone: float = np.pi / 4
    name: str = ""

    @property
    def position(self) -> np.ndarray:
        return self.world[:3, 3].copy()

    @property
    def direction(self) -> np.ndarray:
        """Unit direction the light travels in (local -Z in world space)."""
        d = -self.world[:3, 2]
        return d / np.linalg.norm(d)


@dataclass
class Environment:
    """Equirectangular environment lighting (see the module docstring for the mapping)."""

    image: np.ndarray                 # (H, W, 3) float32, linear radiance
    rotation: float = 0.0             # radians about +Y
    intensity: float = 1.0
    name: str = ""
    warnings: list[str] = field(default_factory=list)  # what the loader changed (e.g. negative texels)


@dataclass
class Scene:
    instances: list[Instance] = field(default_factory=list)
    materials: list[Material] = field(default_factory=list)
    cameras: list[Camera] = field(default_factory=list)
    lights: list[Light] = field(default_factory=list)
    environment: Environment | None = None
    warnings: list[str] = field(default_factory=list)
    source: str = ""

    def material_of(self, primitive: Primitive) -> Material:
        """The primitive's material, or glTF's default material."""
        if primitive.material is None:
            return Material(name="default")
        return self.materials[primitive.material]

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """World-space axis-aligned bounds (min, max) of every instance."""
        lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
        for instance in self.instances:
            p = instance.primitive.positions.astype(np.float64)
            world = p @ instance.world[:3, :3].T + instance.world[:3, 3]
            lo, hi = np.minimum(lo, world.min(0)), np.maximum(hi, world.max(0))
        return lo, hi
