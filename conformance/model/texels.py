"""Scratch-map texel decoding to the perturbation Δ; spec §3.4, eq. (18)–(22)."""

from __future__ import annotations

import numpy as np

from ._common import as_real, norm2, quiet, rotate2

#: |Δ| clamp of spec eq. (22). The inverse warps are ill-conditioned as |Δ| → 1;
#: at 0.99 the float32 error of the stable unwarp is 2e-6 (DESIGN §3).
DELTA_MAX = 0.99

#: Texels whose scaled, decoded vector is shorter than 0.5 carry no usable
#: direction (a zero or corrupted texel); spec eq. (19) maps them to Δ = 0.
MIN_LENGTH2 = 0.25


@quiet
def decode_texel(c, bits=8):
    """Decode stored channel values to [-1, 1]: n = 2c / (2^bits - 1) - 1; spec eq. (18).

    Parameters
    ----------
    c : (..., 3) integer or float array
        Stored values, linear (never sRGB-decoded), 0 … 2^bits - 1.
    bits : {8, 16}

    Returns
    -------
    (..., 3) float64
    """
    if bits not in (8, 16):
        raise ValueError(f"bits must be 8 or 16, not {bits!r}")
    return 2.0 * as_real(c) / float((1 << bits) - 1) - 1.0


@quiet
def delta_from_normal(n, scale=1.0):
    """Δ_texel = n_s.xy / |n_s| with n_s = (scale·n.x, scale·n.y, n.z); spec eq. (18)–(19).

    Invalid texels (|n_s|² < 0.25 or n_s.z ≤ 0, and non-finite ones) give Δ = 0.

    Parameters
    ----------
    n : (..., 3) float64
        Decoded (possibly bilinearly filtered) texel vector.
    scale : float or (...) float64
        normalTextureInfo.scale.

    Returns
    -------
    (..., 2) float64
    """
    n, scale = as_real(n, scale)
    xy = n[..., :2] * scale[..., None]
    z = n[..., 2]
    length2 = norm2(xy) + z * z
    valid = (length2 >= MIN_LENGTH2) & (z > 0.0) & np.isfinite(length2)
    safe = np.where(valid, np.sqrt(np.where(valid, length2, 1.0)), 1.0)
    return np.where(valid[..., None], xy / safe[..., None], 0.0)


@quiet
def rotate_delta(delta, rotation=0.0, scale_sign=(1.0, 1.0)):
    """Carry Δ_texel into the (T, B) frame through KHR_texture_transform; spec eq. (21).

    Δ = diag(sgn s_x, sgn s_y) · R(-r) · Δ_texel. KHR_texture_transform turns the UVs
    with uv' = R(-r) S uv in plain (u, v) coordinates (its example that picks the lower
    left quadrant needs this sense, as do the Khronos Sample Viewer and three.js), so
    the image content turns by +r in (u, v), which is -r (clockwise) in the (T, B)
    frame, where v runs the other way; the perturbation turns with the content. The
    lookup scales before it rotates, so a mirror (negative scale) acts last. Scale
    magnitudes do not change Δ.

    Parameters
    ----------
    delta : (..., 2) float64
    rotation : float
        KHR_texture_transform.rotation in radians.
    scale_sign : (2,) float
        Signs of KHR_texture_transform.scale (zero counts as positive).
    """
    delta = as_real(delta)
    sign = np.where(np.asarray(scale_sign, dtype=np.float64) < 0.0, -1.0, 1.0)
    return rotate2(delta, -rotation) * sign


@quiet
def clamp_delta(delta, limit=DELTA_MAX):
    """Δ · min(1, limit / |Δ|); spec eq. (22). Returns (..., 2) float64."""
    delta = as_real(delta)
    length = np.sqrt(norm2(delta))
    factor = np.where(length > limit, limit / length, 1.0)
    return delta * factor[..., None]


@quiet
def scratch_delta(c, bits=8, scale=1.0, rotation=0.0, scale_sign=(1.0, 1.0)):
    """The whole texel pipeline of spec eq. (18)–(22): stored texel → clamped Δ in (T, B).

    Parameters
    ----------
    c : (..., 3) stored channel values
    bits : {8, 16}
    scale : normalTextureInfo.scale
    rotation, scale_sign : KHR_texture_transform rotation and signs of its scale

    Returns
    -------
    (..., 2) float64, |Δ| ≤ 0.99
    """
    n = decode_texel(c, bits)
    return clamp_delta(rotate_delta(delta_from_normal(n, scale), rotation, scale_sign))
