"""What the renderer hands the GPU, computed without GL: interleaved vertex data (with flat
normals and generated tangents where an asset has none), texel payloads, the KHR_texture_transform
matrix, column-major matrix bytes and the punctual lights' uniform arrays.
"""

from __future__ import annotations

import numpy as np

from burnish.scene.model import MIRRORED_REPEAT, Light, Primitive, TextureRef

# GL enums used with moderngl (same values as glTF's sampler enums).
GL_NEAREST, GL_LINEAR = 0x2600, 0x2601
GL_LINEAR_MIPMAP_LINEAR = 0x2703
GL_MIPMAP_FILTERS = (0x2700, 0x2701, 0x2702, 0x2703)

#: Must match MAX_LIGHTS in shaders/punctual.glsl.
MAX_LIGHTS = 8
LIGHT_TYPES = {"directional": 0, "point": 1, "spot": 2}
#: KHR_lights_punctual's guard on the spot cone's cosine difference.
SPOT_MIN_COS_DIFFERENCE = 0.001

#: The floats of one vertex: position 3, normal 3, tangent 4, texcoord0 2, texcoord1 2.
VERTEX_FORMAT = "3f 3f 4f 2f 2f"
VERTEX_ATTRIBUTES = ("a_position", "a_normal", "a_tangent", "a_texcoord0", "a_texcoord1")


# --- geometry -----------------------------------------------------------------------------------

def _flat_normals(positions: np.ndarray, indices: np.ndarray):
    """Unindexed triangles with face normals (glTF: no NORMAL means flat shading)."""
    tri = indices.reshape(-1, 3)
    p = positions[tri]                                    # (M, 3, 3)
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-30)
    return np.repeat(n, 3, axis=0).astype(np.float32), tri.reshape(-1)


def generated_tangents(positions, normals, uv, indices) -> np.ndarray:
    """Per-vertex tangents from UV gradients (Lengyel 2001), for primitives without TANGENT.

    Not MikkTSpace: good enough for the core normalTexture of an asset that omitted TANGENT
    (the extension itself requires TANGENT, so its shading never uses these). (N, 4) float32.
    """
    tri = indices.reshape(-1, 3)
    p, t = positions[tri].astype(np.float64), uv[tri].astype(np.float64)
    e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    d1, d2 = t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    r = np.where(np.abs(det) > 1e-20, 1.0 / np.where(det == 0, 1.0, det), 0.0)[:, None]
    sdir = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * r
    # glTF's v grows downward while B points up the image (+Y = −v): the bitangent is −∂p/∂v.
    tdir = -(e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * r
    tan, bit = np.zeros_like(positions, dtype=np.float64), np.zeros_like(positions, dtype=np.float64)
    for k in range(3):
        np.add.at(tan, tri[:, k], sdir)
        np.add.at(bit, tri[:, k], tdir)
    n = normals.astype(np.float64)
    tan -= n * np.sum(n * tan, axis=-1, keepdims=True)
    length = np.linalg.norm(tan, axis=-1, keepdims=True)
    tan = np.where(length > 1e-20, tan / np.where(length > 0, length, 1.0), 0.0)
    w = np.where(np.sum(np.cross(n, tan) * bit, axis=-1) < 0.0, -1.0, 1.0)
    return np.concatenate((tan, w[:, None]), axis=-1).astype(np.float32)


def vertex_data(primitive: Primitive, warnings: list[str] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Interleaved float32 vertices (N, 14) in VERTEX_FORMAT order and uint32 indices."""
    positions = np.asarray(primitive.positions, dtype=np.float32)
    indices = np.asarray(primitive.indices, dtype=np.uint32)
    texcoords = [np.asarray(t, dtype=np.float32) for t in primitive.texcoords[:2]]
    normals = primitive.normals
    tangents = primitive.tangents
    if normals is None:
        normals, order = _flat_normals(positions, indices)
        positions = positions[order]
        texcoords = [t[order] for t in texcoords]
        tangents = None if tangents is None else np.asarray(tangents)[order]
        indices = np.arange(len(order), dtype=np.uint32)
    normals = np.asarray(normals, dtype=np.float32)
    n = len(positions)
    while len(texcoords) < 2:
        texcoords.append(np.zeros((n, 2), np.float32))
    if tangents is None:
        if primitive.texcoords:
            tangents = generated_tangents(positions, normals, texcoords[0], indices)
        else:
            tangents = np.zeros((n, 4), np.float32)  # the shader picks a perpendicular
    tangents = np.asarray(tangents, dtype=np.float32)
    data = np.concatenate((positions, normals, tangents, texcoords[0], texcoords[1]), axis=1)
    return np.ascontiguousarray(data, dtype=np.float32), indices


# --- textures and uniforms ----------------------------------------------------------------------

def mat4_bytes(m: np.ndarray) -> bytes:
    """A column-vector numpy matrix as GLSL's column-major float32 bytes."""
    return np.ascontiguousarray(np.asarray(m, dtype=np.float64).T, dtype=np.float32).tobytes()


def texture_payload(image: np.ndarray, bits: int, srgb: bool) -> tuple[bytes, str]:
    """Texel bytes and moderngl dtype of a stored (H, W, C) uint8/uint16 image.

    - sRGB slots: decoded here to linear float32 (filtering then happens in linear space, as with
      GL's sRGB formats): llvmpipe's sRGB texture decode is an approximation, measured 0.2 % to
      2.5 % off the IEC 61966-2-1 curve on 8-bit values, too far for a reference viewer.
    - Linear data (scratch, normal, metallic-roughness, occlusion, anisotropy maps): 16-bit UNORM.
      An 8-bit code c is uploaded as 257 c, which is exactly c/255 in 16-bit UNORM (257 · 255 =
      65535), because llvmpipe rounds filtered UNORM8 results to whole 8-bit codes (DESIGN §9):
      bilinear filtering between codes 100 and 101 gave 2 values instead of a ramp, and an 8-bit
      fig12 scratch map failed 16.5 % of its interior pixels. Spec §6.5 holds filtering to
      2^-8 of the footprint's range, which whole-code rounding breaks.
    """
    if srgb:
        x = image.astype(np.float64) / float((1 << bits) - 1)
        linear = np.where(x <= 0.04045, x / 12.92, ((x + 0.055) / 1.055) ** 2.4)
        if image.shape[-1] in (2, 4):
            linear[..., -1] = x[..., -1]  # alpha is linear
        return np.ascontiguousarray(linear, np.float32).tobytes(), "f4"
    widened = image.astype(np.uint16) * np.uint16(257) if image.dtype != np.uint16 else image
    return np.ascontiguousarray(widened, np.uint16).tobytes(), "nu2"


def mirror_axes(ref: TextureRef) -> tuple[float, float]:
    """1 on the axes whose wrap mode is MIRRORED_REPEAT (textures.glsl sampleSlot), else 0."""
    return (float(ref.texture.wrap_s == MIRRORED_REPEAT), float(ref.texture.wrap_t == MIRRORED_REPEAT))


def uv_transform(ref: TextureRef) -> bytes:
    """KHR_texture_transform's lookup uv' = offset + R(−r) S uv (spec §3.4) as a GLSL mat3."""
    return mat4_bytes(np.eye(3) if ref.transform is None else ref.transform.matrix())


def light_uniforms(lights: list[Light]) -> dict[str, object]:
    """The u_Light_* values of punctual.glsl for the first MAX_LIGHTS lights (arrays padded with 0)."""
    lights = lights[:MAX_LIGHTS]
    types = np.zeros(MAX_LIGHTS, np.int32)
    position = np.zeros((MAX_LIGHTS, 3), np.float32)
    direction = np.zeros((MAX_LIGHTS, 3), np.float32)
    color = np.zeros((MAX_LIGHTS, 3), np.float32)
    ranges = np.zeros(MAX_LIGHTS, np.float32)
    cone = np.zeros((MAX_LIGHTS, 2), np.float32)
    for i, light in enumerate(lights):
        types[i] = LIGHT_TYPES[light.type]
        position[i] = light.position
        direction[i] = light.direction
        color[i] = np.asarray(light.color, np.float64) * light.intensity
        ranges[i] = 0.0 if light.range is None else light.range
        if light.type == "spot":
            cos_outer, cos_inner = np.cos(light.outer_cone), np.cos(light.inner_cone)
            scale = 1.0 / max(cos_inner - cos_outer, SPOT_MIN_COS_DIFFERENCE)
            cone[i] = (scale, -cos_outer * scale)
    return {"u_Light_count": len(lights), "u_Light_type": types, "u_Light_position": position,
            "u_Light_direction": direction, "u_Light_color": color, "u_Light_range": ranges,
            "u_Light_cone": cone}
