"""Texture sampling of the reference renderer, as the spec's conformance section defines it.

- Stored texel values are decoded per slot first: sRGB → linear for base colour and
  emissive (the exact IEC 61966-2-1 curve, alpha stays linear), c / (2^b − 1) for every other
  slot, and spec eq. (16) (:func:`~burnish.conformance.model.texels.decode_texel`) for the
  scratch map and the core normal map. Decoding comes before filtering, as a GPU does with
  sRGB and UNORM textures.
- Bilinear filtering of level 0 only (no mipmaps: conformance cases keep textures magnified or
  near 1:1). Texel i has its centre at u = (i + 0.5) / W; row 0 of the image is v = 0 (glTF
  UVs start at the top left). The sampler's minFilter/magFilter are ignored.
- Wrap modes REPEAT, CLAMP_TO_EDGE and MIRRORED_REPEAT apply to the integer texel indices of
  the 2 × 2 footprint, as OpenGL does (GL 4.6 §8.14.2).
- KHR_texture_transform maps the UVs before the lookup: uv' = T · R · S · (u, v, 1)
  (:meth:`burnish.scene.model.TextureTransform.matrix`).

The scratch map then goes through spec eq. (17)–(19): Δ_texel of the *filtered* decoded
vector, carried into (T, B) by the transform's rotation and scale signs, clamped to 0.99.
"""

from __future__ import annotations

import numpy as np

from burnish.conformance.model.texels import clamp_delta, decode_texel, delta_from_normal, rotate_delta
from burnish.scene.model import CLAMP_TO_EDGE, MIRRORED_REPEAT, REPEAT, TextureRef

#: How the stored values of a slot are decoded before filtering.
DECODES = ("srgb", "linear", "normal")
WRAP_MODES = {REPEAT: "REPEAT", CLAMP_TO_EDGE: "CLAMP_TO_EDGE", MIRRORED_REPEAT: "MIRRORED_REPEAT"}

# sRGB EOTF constants (IEC 61966-2-1): the linear segment below 0.04045, then the 2.4 power.
SRGB_KNEE = 0.04045
SRGB_SLOPE = 12.92
SRGB_OFFSET = 0.055
SRGB_GAMMA = 2.4


def srgb_to_linear(c):
    """The sRGB transfer function's inverse (IEC 61966-2-1), c in [0, 1] → linear. (...) float64."""
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= SRGB_KNEE, c / SRGB_SLOPE, ((c + SRGB_OFFSET) / (1.0 + SRGB_OFFSET)) ** SRGB_GAMMA)


def wrap_index(i, size, mode):
    """Integer texel index i (any integer) → index in [0, size) for a glTF wrap mode.

    REPEAT: i mod size. CLAMP_TO_EDGE: clamp to [0, size − 1]. MIRRORED_REPEAT: period 2·size,
    the second half reversed (… 1 0 | 0 1 … size−1 | size−1 … 0 | 0 …), GL 4.6 §8.14.2.
    """
    i = np.asarray(i, dtype=np.int64)
    if mode == REPEAT:
        return np.mod(i, size)
    if mode == CLAMP_TO_EDGE:
        return np.clip(i, 0, size - 1)
    if mode == MIRRORED_REPEAT:
        m = np.mod(i, 2 * size)
        return np.where(m < size, m, 2 * size - 1 - m)
    raise ValueError(f"wrap mode {mode!r} is not one of {sorted(WRAP_MODES)} ({', '.join(WRAP_MODES.values())})")


def texel_values(image, decode):
    """Decoded texels of a stored image, (H, W, 4) float64 RGBA.

    image : (H, W, C) uint8 or uint16, C in 1…4 (grey, grey + alpha, RGB, RGBA; grey fills RGB).
    decode : "srgb" (RGB through :func:`srgb_to_linear`), "linear" (c / (2^b − 1)) or "normal"
        (spec eq. (16), n = 2c / (2^b − 1) − 1 on RGB; alpha c / (2^b − 1)).
    Missing alpha is 1.
    """
    if decode not in DECODES:
        raise ValueError(f"decode {decode!r} is not one of {DECODES}")
    image = np.asarray(image)
    if image.ndim == 2:
        image = image[..., None]
    bits = 16 if image.dtype == np.uint16 else 8
    top = float((1 << bits) - 1)
    channels = image.shape[2]
    colour = image[..., :3] if channels >= 3 else np.repeat(image[..., :1], 3, axis=2)
    if decode == "normal":
        rgb = decode_texel(colour, bits)
    else:
        rgb = colour / top
        if decode == "srgb":
            rgb = srgb_to_linear(rgb)
    if channels in (2, 4):
        alpha = image[..., channels - 1:channels] / top
    else:
        alpha = np.ones(image.shape[:2] + (1,))
    return np.concatenate((rgb, alpha), axis=2).astype(np.float64)


def bilinear(values, uv, wrap_s=REPEAT, wrap_t=REPEAT):
    """Bilinear lookup of decoded texels at UVs.

    Parameters
    ----------
    values : (H, W, C) float64, row 0 at v = 0.
    uv : (..., 2) float64 texture coordinates (texel i's centre at (i + 0.5) / W).
    wrap_s, wrap_t : glTF wrap modes along u and v.

    Returns
    -------
    (..., C) float64. Non-finite UVs give NaN.
    """
    uv = np.asarray(uv, dtype=np.float64)
    height, width = values.shape[:2]
    finite = np.all(np.isfinite(uv), axis=-1)
    x = np.where(finite, uv[..., 0], 0.0) * width - 0.5
    y = np.where(finite, uv[..., 1], 0.0) * height - 0.5
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = (x - x0)[..., None], (y - y0)[..., None]
    i0, j0 = x0.astype(np.int64), y0.astype(np.int64)
    i = wrap_index(i0, width, wrap_s), wrap_index(i0 + 1, width, wrap_s)
    j = wrap_index(j0, height, wrap_t), wrap_index(j0 + 1, height, wrap_t)
    top = values[j[0], i[0]] * (1.0 - fx) + values[j[0], i[1]] * fx
    bottom = values[j[1], i[0]] * (1.0 - fx) + values[j[1], i[1]] * fx
    result = top * (1.0 - fy) + bottom * fy
    return np.where(finite[..., None], result, np.nan)


def transform_uv(uv, transform):
    """KHR_texture_transform: uv' = M (u, v, 1) with M from :class:`~burnish.scene.model.TextureTransform`.

    uv : (..., 2) float64; transform : TextureTransform or None (identity).
    """
    uv = np.asarray(uv, dtype=np.float64)
    if transform is None:
        return uv
    m = transform.matrix()
    return uv @ m[:2, :2].T + m[:2, 2]


class SlotSampler:
    """A texture slot ready to sample: decoded texels, wrap modes, texCoord set and transform.

    Parameters
    ----------
    ref : burnish.scene.model.TextureRef
    decode : one of :data:`DECODES` (the slot decides: "srgb" for base colour and emissive).
    """

    def __init__(self, ref: TextureRef, decode: str):
        self.ref = ref
        self.decode = decode
        self.values = texel_values(ref.texture.image, decode)
        self.wrap = (ref.texture.wrap_s, ref.texture.wrap_t)
        for mode in self.wrap:
            if mode not in WRAP_MODES:
                raise ValueError(f"texture {ref.texture.name or '?'}: wrap mode {mode} is not one of "
                                 f"{sorted(WRAP_MODES)}")

    @property
    def texcoord(self) -> int:
        return self.ref.texcoord

    def uv(self, texcoords):
        """The slot's UVs from the primitive's TEXCOORD sets (list of (..., 2)), transformed."""
        if self.ref.texcoord >= len(texcoords):
            raise ValueError(f"the texture reads TEXCOORD_{self.ref.texcoord}, which the primitive does not have")
        return transform_uv(texcoords[self.ref.texcoord], self.ref.transform)

    def sample(self, texcoords):
        """Filtered, decoded RGBA (..., 4) float64 at the primitive's TEXCOORD sets."""
        return bilinear(self.values, self.uv(texcoords), *self.wrap)


def scratch_delta_at(sampler: SlotSampler, texcoords):
    """Clamped Δ (..., 2) in (T, B) from a scratch-map slot; spec eq. (16)–(19).

    The decoded texels (eq. (16)) are filtered bilinearly, then Δ_texel = n_s.xy/|n_s|
    (eq. (17), with normalTextureInfo.scale), the KHR_texture_transform rotation and scale
    signs (eq. (18)) and the 0.99 clamp (eq. (19)).
    """
    if sampler.decode != "normal":
        raise ValueError("a scratch map is decoded as a normal map (decode='normal'), never as colour")
    n = sampler.sample(texcoords)[..., :3]
    transform = sampler.ref.transform
    rotation = transform.rotation if transform is not None else 0.0
    signs = tuple(transform.scale) if transform is not None else (1.0, 1.0)
    return clamp_delta(rotate_delta(delta_from_normal(n, sampler.ref.scale), rotation, signs))


def normal_texture_at(sampler: SlotSampler, texcoords):
    """Unit tangent-space normal (..., 3) of the core normalTexture (glTF 2.0 §3.9.3).

    n = normalize((scale · n.x, scale · n.y, n.z)) of the filtered decoded texel; a zero-length
    result (a corrupt texel) gives the unperturbed (0, 0, 1).
    """
    if sampler.decode != "normal":
        raise ValueError("a normal map is decoded with decode='normal'")
    n = sampler.sample(texcoords)[..., :3].copy()
    n[..., :2] *= sampler.ref.scale
    length = np.linalg.norm(n, axis=-1, keepdims=True)
    ok = np.isfinite(length) & (length > 0.0)
    return np.where(ok, n / np.where(ok, length, 1.0), np.array([0.0, 0.0, 1.0]))
