"""The far-field statistics of a scratch map, computed when the texture is loaded (spec §4.10).

Per base texel the viewer decodes the clamped perturbation Δ of spec eq. (18), (19), (22) (before
the texture-transform rotation and mirror of eq. (21): the shader turns the statistics,
farfield.glsl) at S × S points of the texel's cell of the *bilinear reconstruction* (the field
that the reference renderer's rays see, spec §6.5: for a map of independent texels it has about
(2/3)² of the texels' variance, so texel moments would over-widen the lobe 2.25×), averages their
moments over the cell, and uploads two float32 textures, the first moments (Δx, Δy) and the second
moments (Δx², Δy², ΔxΔy, 0), whose mip chains GL builds by box filtering: moments average
linearly, so every level holds the mean and second moment of Δ over its footprint (LEAN mapping,
Olano & Baker 2010). No glTF property is involved: the statistics come from the scratch map and
the material's ``scale`` alone.

Memory is bounded: maps wider or taller than :data:`MOMENT_MAX_SIZE` texels are box-reduced by a
power of two first (the far field is then coarser than one base texel for footprints of fewer
than that many texels, where the per-texel Δ dominates the blend anyway: farfield.glsl).
At the bound the two textures with their chains hold 2048² · 24 B · 4/3 = 128 MiB.

This is the viewer's own implementation (float32, chunked); the float64 model of the same
statistics is ``burnish.conformance.farfield.moments``.
"""

from __future__ import annotations

import numpy as np

#: Largest side of the moment textures' base level. 2048² float32 RGBA + RG with mip chains is
#: 128 MiB; the loader accepts images up to 16384² (burnish.scene.images.MAX_IMAGE_SIZE).
MOMENT_MAX_SIZE = 2048
#: Spec eq. (19): scaled decoded vectors shorter than 0.5 are invalid texels (Δ = 0).
SCRATCH_MIN_LENGTH2 = 0.25
#: Spec eq. (22): |Δ| ≤ 0.99.
DELTA_MAX = 0.99
#: Points per texel and axis at which the bilinear reconstruction is decoded (offsets (k + ½)/S − ½
#: texel from the centre); maps reduced by f use S/f (at least 1).
SUBSAMPLES = 4
#: Reconstruction points decoded at once: bounds the float32 temporaries to ~200 MB.
_POINTS_PER_CHUNK = 1 << 22


def texel_deltas(texels: np.ndarray, bits: int, scale: float) -> np.ndarray:
    """Δ_texel of spec eq. (18), (19), (22) for stored texels (..., C) → (..., 2) float32.

    One- and two-channel images are read as the renderer's swizzle reads them (R in x, y and z).
    Invalid texels (|n_s|² < 0.25, n_s.z ≤ 0) give 0.
    """
    t = np.asarray(texels)
    if t.shape[-1] < 3:
        t = np.repeat(t[..., :1], 3, axis=-1)
    n = 2.0 * t[..., :3].astype(np.float32) / np.float32((1 << bits) - 1) - 1.0
    nx, ny, nz = np.float32(scale) * n[..., 0], np.float32(scale) * n[..., 1], n[..., 2]
    length2 = nx * nx + ny * ny + nz * nz
    valid = (length2 >= SCRATCH_MIN_LENGTH2) & (nz > 0.0) & np.isfinite(length2)
    inv = np.where(valid, 1.0 / np.sqrt(np.where(valid, length2, 1.0)), 0.0).astype(np.float32)
    delta = np.stack((nx * inv, ny * inv), axis=-1)
    length = np.sqrt(np.sum(delta * delta, axis=-1, keepdims=True))
    return np.where(length > DELTA_MAX, delta * (DELTA_MAX / np.maximum(length, DELTA_MAX)), delta).astype(np.float32)


def reduction_factor(width: int, height: int) -> int:
    """The power of two f with max(W, H)/f ≤ MOMENT_MAX_SIZE (1 for maps within the bound)."""
    factor = 1
    while max(width, height) > MOMENT_MAX_SIZE * factor:
        factor *= 2
    return factor


def _block_mean(image: np.ndarray, factor: int) -> np.ndarray:
    """Mean over factor × factor blocks (the last, partial blocks over the texels they have)."""
    if factor == 1:
        return image
    for axis in (0, 1):
        n = image.shape[axis]
        starts = np.arange(0, n, factor)
        counts = np.minimum(starts + factor, n) - starts
        shape = [1] * image.ndim
        shape[axis] = len(starts)
        image = np.add.reduceat(image, starts, axis=axis) / counts.reshape(shape).astype(np.float32)
    return image


def _upsample(unorm: np.ndarray, axis: int, points: int, repeat: bool, padded: bool = False) -> np.ndarray:
    """Bilinear values at ``points`` offsets per texel along ``axis`` (float32).

    With ``padded`` the first and last entries along the axis are neighbours only (the chunk's
    halo rows) and are dropped; otherwise the neighbours past the edges wrap (REPEAT) or repeat
    the edge texel (CLAMP_TO_EDGE, and MIRRORED_REPEAT, whose mirror image of texel −1 is texel 0).
    """
    a = np.moveaxis(unorm, axis, 0)
    if padded:
        prev, cur, nxt = a[:-2], a[1:-1], a[2:]
    elif repeat:
        prev, cur, nxt = np.roll(a, 1, axis=0), a, np.roll(a, -1, axis=0)
    else:
        prev = np.concatenate((a[:1], a[:-1]))
        cur, nxt = a, np.concatenate((a[1:], a[-1:]))
    outs = []
    for k in range(points):
        offset = np.float32((k + 0.5) / points - 0.5)
        outs.append(cur + offset * (cur - prev) if offset < 0 else cur + offset * (nxt - cur))
    stacked = np.stack(outs, axis=1)                       # (n, points, ...)
    merged = stacked.reshape((stacked.shape[0] * points,) + stacked.shape[2:])
    return np.moveaxis(merged, 0, axis)


def scratch_moments(texels: np.ndarray, bits: int, scale: float, repeat_s: bool = True,
                    repeat_t: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """The base levels of the two moment textures of a scratch map.

    Parameters
    ----------
    texels : (H, W, C) uint8 or uint16, the stored scratch map (row 0 = the image's first row)
    bits : 8 or 16
    scale : normalTextureInfo.scale of the material's scratch texture
    repeat_s, repeat_t : the sampler wraps (REPEAT) along u and v; otherwise the reconstruction
        clamps at the edges

    Returns
    -------
    first : (H', W', 2) float32, (Δx, Δy); second : (H', W', 4) float32, (Δx², Δy², ΔxΔy, 0)
        H' = ceil(H/f), W' = ceil(W/f) with f = :func:`reduction_factor`.
    """
    texels = np.asarray(texels)
    if texels.ndim == 2:
        texels = texels[..., None]
    h, w = texels.shape[:2]
    if texels.shape[-1] < 3:
        texels = np.repeat(texels[..., :1], 3, axis=-1)
    factor = reduction_factor(w, h)
    points = max(1, SUBSAMPLES // factor)
    rows_per_chunk = max(1, _POINTS_PER_CHUNK // (w * points * points))
    step = max(factor, (rows_per_chunk // factor) * factor)
    maximum = np.float32((1 << bits) - 1)
    firsts, seconds = [], []
    for row in range(0, h, step):
        rows = np.arange(row - 1, min(row + step, h) + 1)
        rows = np.mod(rows, h) if repeat_t else np.clip(rows, 0, h - 1)
        unorm = texels[rows, :, :3].astype(np.float32) / maximum     # the chunk with one halo row each side
        field = _upsample(_upsample(unorm, 1, points, repeat_s), 0, points, repeat_t, padded=True)
        delta = texel_deltas(field * maximum, bits, scale)  # decode at each reconstruction point
        x, y = delta[..., 0], delta[..., 1]
        second = np.stack((x * x, y * y, x * y, np.zeros_like(x)), axis=-1)
        firsts.append(_block_mean(delta, factor * points))
        seconds.append(_block_mean(second, factor * points))
    return (np.ascontiguousarray(np.concatenate(firsts), np.float32),
            np.ascontiguousarray(np.concatenate(seconds), np.float32))
