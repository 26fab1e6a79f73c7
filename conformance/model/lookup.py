"""Texture lookups: KHR_texture_transform, wrap modes, bilinear filtering, KHR anisotropy.

Spec §3.4 (the transform of the lookup, eq. (21)), §3.2 (eq. (9), (10): roughness and
KHR_materials_anisotropy to widths and direction) and §6.5 (bilinear filtering of the base
level, the three wrap modes). The reference renderer samples every texture through these
functions; the test vectors' ``uvTransforms``, ``sampling``, ``scratchLookups`` and
``anisotropyLookups`` sections come from them.
"""

from __future__ import annotations

import numpy as np

from ._common import as_real, quiet, rotate2

#: glTF sampler wrap modes (the GL enums glTF stores in wrapS / wrapT).
REPEAT, CLAMP_TO_EDGE, MIRRORED_REPEAT = 10497, 33071, 33648
WRAP_MODES = {REPEAT: "REPEAT", CLAMP_TO_EDGE: "CLAMP_TO_EDGE", MIRRORED_REPEAT: "MIRRORED_REPEAT"}


@quiet
def transform_uv(uv, offset=(0.0, 0.0), rotation=0.0, scale=(1.0, 1.0)):
    """KHR_texture_transform: uv' = offset + R(−r) S uv in (u, v); spec §3.4, eq. (20).

    R(−r) = [[cos r, sin r], [−sin r, cos r]]: the sense of the extension's own example (offset
    (0, 1), rotation π/2, scale 0.5 selects the lower-left quadrant, rotated clockwise 90°).

    uv : (..., 2) float64; offset, scale : (2,) floats; rotation : float (radians).
    Returns (..., 2) float64.
    """
    uv = as_real(uv)
    scaled = uv * np.asarray(scale, dtype=np.float64)
    return rotate2(scaled, -float(rotation)) + np.asarray(offset, dtype=np.float64)


def wrap_index(i, size, mode):
    """Integer texel index i (any integer) → index in [0, size) for a glTF wrap mode; spec §6.5.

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


@quiet
def bilinear(values, uv, wrap_s=REPEAT, wrap_t=REPEAT):
    """Bilinear lookup of the base level at UVs; spec §6.5.

    Parameters
    ----------
    values : (H, W, C) float64, row 0 at v = 0 (the top row of the image).
    uv : (..., 2) float64 texture coordinates (texel (i, j) has its centre at
        ((i + ½)/W, (j + ½)/H)).
    wrap_s, wrap_t : glTF wrap modes along u and v (applied to the integer indices of the
        2 × 2 footprint).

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


@quiet
def khr_anisotropy(roughness, strength=0.0, rotation=0.0, texel=None):
    """GGX widths and direction from roughness and KHR_materials_anisotropy; spec eq. (9), (10).

    Parameters
    ----------
    roughness : (...) float64, the core roughness r (factor × G channel), clamped to [0, 1].
    strength, rotation : float or (...) float64, anisotropyStrength and anisotropyRotation.
    texel : (..., 3) float64 or None, the filtered anisotropyTexture value c/(2^b − 1) (RGB).
        Its RG is a direction in (T, B) *as stored*: a KHR_texture_transform on the texture
        moves the lookup but does not turn the direction (spec §3.8). A zero direction is
        (1, 0).

    Returns
    -------
    alpha_t, alpha_b : (...) float64, eq. (9) before the width floor of §3.2.
    axis : (..., 2) float64, (cos θ, sin θ) with θ of eq. (10).
    """
    r = np.clip(as_real(roughness), 0.0, 1.0)
    alpha = r * r
    s = np.asarray(strength, dtype=np.float64) * np.ones_like(alpha)
    direction = np.broadcast_to(np.array([1.0, 0.0]), alpha.shape + (2,))
    if texel is not None:
        texel = as_real(texel)
        raw = 2.0 * texel[..., :2] - 1.0
        length = np.sqrt(np.sum(raw * raw, axis=-1, keepdims=True))
        direction = np.where(length > 0.0, raw / np.where(length > 0.0, length, 1.0), direction)
        s = s * texel[..., 2]
    axis = rotate2(direction, np.asarray(rotation, dtype=np.float64))
    return alpha + (1.0 - alpha) * s * s, alpha, axis
