"""Texture sampling of the reference renderer, as the spec's conformance section defines it.

- Stored texel values are decoded per slot first: sRGB → linear for base colour and
  emissive (the exact IEC 61966-2-1 curve, alpha stays linear), c / (2^b − 1) for every other
  slot, and spec eq. (18) (:func:`~burnish.conformance.model.texels.decode_texel`) for the
  scratch map and the core normal map. Decoding comes before filtering, as a GPU does with
  sRGB and UNORM textures.
- Bilinear filtering of level 0 only (:func:`burnish.conformance.model.lookup.bilinear`) (no mipmaps: conformance cases keep textures magnified or
  near 1:1). Texel i has its centre at u = (i + 0.5) / W; row 0 of the image is v = 0 (glTF
  UVs start at the top left). The sampler's minFilter/magFilter are ignored.
- Wrap modes REPEAT, CLAMP_TO_EDGE and MIRRORED_REPEAT apply to the integer texel indices of
  the 2 × 2 footprint, as OpenGL does (GL 4.6 §8.14.2).
- KHR_texture_transform maps the UVs before the lookup: uv' = offset + R(−r) S uv
  (:func:`burnish.conformance.model.lookup.transform_uv`, spec eq. (20)).
- MIRRORED_REPEAT only addresses texels: Δ is not mirrored in mirrored tiles (spec §3.4).

The scratch map then goes through spec eq. (19)–(22): Δ_texel of the *filtered* decoded
vector, carried into (T, B) by the transform's rotation and scale signs, clamped to 0.99.
"""

from __future__ import annotations

import functools

import numpy as np

from burnish.conformance.model.lookup import WRAP_MODES, bilinear, wrap_index  # noqa: F401 (re-exported)
from burnish.conformance.model.lookup import transform_uv as model_transform_uv
from burnish.conformance.model.texels import clamp_delta, decode_texel, delta_from_normal, rotate_delta
from burnish.scene.model import TextureRef

#: How the stored values of a slot are decoded before filtering.
DECODES = ("srgb", "linear", "normal")

# sRGB EOTF constants (IEC 61966-2-1): the linear segment below 0.04045, then the 2.4 power.
SRGB_KNEE = 0.04045
SRGB_SLOPE = 12.92
SRGB_OFFSET = 0.055
SRGB_GAMMA = 2.4


def srgb_to_linear(c):
    """The sRGB transfer function's inverse (IEC 61966-2-1), c in [0, 1] → linear. (...) float64."""
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= SRGB_KNEE, c / SRGB_SLOPE, ((c + SRGB_OFFSET) / (1.0 + SRGB_OFFSET)) ** SRGB_GAMMA)


def _decode_rgb(colour, bits: int, decode: str):
    """Decoded RGB of stored codes (..., 3): c / (2^b − 1), sRGB → linear of that, or eq. (18)."""
    if decode == "normal":
        return decode_texel(colour, bits)
    rgb = colour / float((1 << bits) - 1)
    return srgb_to_linear(rgb) if decode == "srgb" else rgb


@functools.lru_cache(maxsize=None)
def _tables(decode: str, bits: int) -> tuple[np.ndarray, np.ndarray]:
    """(RGB, alpha) decoded value of every code 0 … 2^b − 1, float64 (512 KiB each for 16 bits)."""
    codes = np.arange(1 << bits)
    return (np.ascontiguousarray(_decode_rgb(np.repeat(codes[:, None], 3, axis=1), bits, decode)[:, 0]),
            codes / float((1 << bits) - 1))


class DecodedTexels:
    """The decoded texels of a stored image, decoded where they are read: ``texels[j, i]`` is (..., 4) float64 RGBA.

    The texels stay the image's own integer codes (the scene's array, shared by every
    material and slot that reads the image: no copy), and a read maps each code through a
    table of its decoded float64 value. That is exactly the float64 decode of every texel,
    done before filtering as the spec requires, without holding a float64 copy of the
    texture per slot (8 bytes × 4 channels per texel: 100 materials once took 940 MB, a
    16384² texture 8 GiB). Nothing is kept in float32: the decoded values are float64 table
    entries and the filtering (:func:`~burnish.conformance.model.lookup.bilinear`) runs in
    float64, so the results are those of decoding the whole image in float64.

    image : (H, W, C) uint8 or uint16, C in 1…4 (grey, grey + alpha, RGB, RGBA; grey fills RGB),
        or (H, W). decode : one of :data:`DECODES`. Missing alpha is 1.
    """

    def __init__(self, image, decode: str):
        if decode not in DECODES:
            raise ValueError(f"decode {decode!r} is not one of {DECODES}")
        image = np.asarray(image)
        self.codes = image[..., None] if image.ndim == 2 else image
        self.shape = self.codes.shape[:2] + (4,)
        self.rgb, self.alpha = _tables(decode, 16 if self.codes.dtype == np.uint16 else 8)

    def __getitem__(self, index) -> np.ndarray:
        codes = self.codes[index]
        channels = codes.shape[-1]
        colour = codes[..., :3] if channels >= 3 else np.repeat(codes[..., :1], 3, axis=-1)
        alpha = self.alpha[codes[..., channels - 1:]] if channels in (2, 4) else np.ones(codes.shape[:-1] + (1,))
        return np.concatenate((self.rgb[colour], alpha), axis=-1)


def texel_values(image, decode):
    """Decoded texels of a stored image, (H, W, 4) float64 RGBA (all of :class:`DecodedTexels` at once).

    image : (H, W, C) uint8 or uint16, C in 1…4 (grey, grey + alpha, RGB, RGBA; grey fills RGB).
    decode : "srgb" (RGB through :func:`srgb_to_linear`), "linear" (c / (2^b − 1)) or "normal"
        (spec eq. (18), n = 2c / (2^b − 1) − 1 on RGB; alpha c / (2^b − 1)).
    Missing alpha is 1.
    """
    return DecodedTexels(image, decode)[:, :]


def transform_uv(uv, transform):
    """KHR_texture_transform (the model's :func:`~burnish.conformance.model.lookup.transform_uv`).

    uv : (..., 2) float64; transform : TextureTransform or None (identity).
    """
    uv = np.asarray(uv, dtype=np.float64)
    if transform is None:
        return uv
    return model_transform_uv(uv, transform.offset, transform.rotation, transform.scale)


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
        self.values = DecodedTexels(ref.texture.image, decode)   # shared codes, decoded when read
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
    """Clamped Δ (..., 2) in (T, B) from a scratch-map slot; spec eq. (18)–(22).

    The decoded texels (eq. (18)) are filtered bilinearly, then Δ_texel = n_s.xy/|n_s|
    (eq. (19), with normalTextureInfo.scale), the KHR_texture_transform rotation and scale
    signs (eq. (21)) and the 0.99 clamp (eq. (22)).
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
