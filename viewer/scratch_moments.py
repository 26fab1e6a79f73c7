"""The far-field textures of a scratch map, computed when the texture is loaded (spec §4.10).

Per base texel the viewer decodes the clamped perturbation Δ of spec eq. (18), (19), (22) (before
the texture-transform rotation and mirror of eq. (21): the shader turns the statistics,
farfield.glsl) at S × S points of the texel's cell of the *bilinear reconstruction* (the field
that the reference renderer's rays see, spec §6.5: for a map of independent texels it has about
(2/3)² of the texels' variance, so texel moments would over-widen the lobe 2.25×), and averages
their moments over the cell. Two float32 RGBA textures carry everything the far-field program
reads, so it fetches two textures where the per-texel program fetches one (the scratch texture
itself is not read):

- ``a`` = (the stored texel c/(2^b − 1), three channels, E[Δx]): its mipmapped normal gives the
  per-texel Δ exactly as the mipmapped scratch texture does (eq. (F10)'s magnified end);
- ``b`` = (E[Δy], E[Δx²], E[Δy²], E[ΔxΔy]).

GL builds the mip chains by box filtering: moments average linearly, so every level holds the
mean and second moment of Δ over its footprint (LEAN mapping, Olano & Baker 2010). No glTF
property is involved: the statistics come from the scratch map and the material's ``scale``.

Memory is bounded: maps up to :data:`MOMENT_MAX_SIZE` texels a side get the far field
(2048² · 32 B · 4/3 = 171 MiB at the bound); larger maps fall back to mipmapped Δ
(programs.material_defines). This is the viewer's own implementation (float32, chunked); the
float64 model of the same statistics is ``burnish.conformance.farfield.moments``.
"""

from __future__ import annotations

import numpy as np

#: Largest side of a scratch map that gets the far field: 2048² float32 RGBA × 2 with mip chains
#: is 171 MiB; the loader accepts images up to 16384² (burnish.scene.images.MAX_IMAGE_SIZE).
MOMENT_MAX_SIZE = 2048
#: Spec eq. (19): scaled decoded vectors shorter than 0.5 are invalid texels (Δ = 0).
SCRATCH_MIN_LENGTH2 = 0.25
#: Spec eq. (22): |Δ| ≤ 0.99.
DELTA_MAX = 0.99
#: Points per texel and axis at which the bilinear reconstruction is decoded (offsets (k + ½)/S − ½
#: texel from the centre).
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


def _cell_mean(image: np.ndarray, points: int) -> np.ndarray:
    """Mean over points × points blocks: the reconstruction points of each texel's cell."""
    h, w = image.shape[0] // points, image.shape[1] // points
    return image.reshape(h, points, w, points, image.shape[-1]).mean(axis=(1, 3), dtype=np.float32)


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
    """The base levels ``a``, ``b`` of the two far-field textures of a scratch map.

    Parameters
    ----------
    texels : (H, W, C) uint8 or uint16, the stored scratch map (row 0 = the image's first row),
        at most MOMENT_MAX_SIZE a side
    bits : 8 or 16
    scale : normalTextureInfo.scale of the material's scratch texture
    repeat_s, repeat_t : the sampler wraps (REPEAT) along u and v; otherwise the reconstruction
        clamps at the edges

    Returns
    -------
    a : (H, W, 4) float32, (c/(2^b − 1) three channels, E[Δx])
    b : (H, W, 4) float32, (E[Δy], E[Δx²], E[Δy²], E[ΔxΔy])
    """
    texels = np.asarray(texels)
    if texels.ndim == 2:
        texels = texels[..., None]
    h, w = texels.shape[:2]
    if max(h, w) > MOMENT_MAX_SIZE:
        raise ValueError(f"scratch map {w} × {h} exceeds the far field's {MOMENT_MAX_SIZE} texels a side")
    if texels.shape[-1] < 3:
        texels = np.repeat(texels[..., :1], 3, axis=-1)
    points = SUBSAMPLES
    step = max(1, _POINTS_PER_CHUNK // (w * points * points))
    maximum = np.float32((1 << bits) - 1)
    a_rows, b_rows = [], []
    for row in range(0, h, step):
        rows = np.arange(row - 1, min(row + step, h) + 1)
        rows = np.mod(rows, h) if repeat_t else np.clip(rows, 0, h - 1)
        unorm = texels[rows, :, :3].astype(np.float32) / maximum     # the chunk with one halo row each side
        field = _upsample(_upsample(unorm, 1, points, repeat_s), 0, points, repeat_t, padded=True)
        delta = texel_deltas(field * maximum, bits, scale)  # decode at each reconstruction point
        x, y = delta[..., 0], delta[..., 1]
        moments = _cell_mean(np.stack((x, y, x * x, y * y, x * y), axis=-1), points)
        a_rows.append(np.concatenate((unorm[1:-1], moments[..., :1]), axis=-1))
        b_rows.append(moments[..., 1:])
    return (np.ascontiguousarray(np.concatenate(a_rows), np.float32),
            np.ascontiguousarray(np.concatenate(b_rows), np.float32))
