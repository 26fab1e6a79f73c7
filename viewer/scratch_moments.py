"""The far-field textures of a scratch map, computed when the texture is loaded (spec §4.10).

Per base texel the viewer decodes the clamped perturbation Δ of spec eq. (18), (19), (22) (before
the texture-transform rotation and mirror of eq. (21): the shader turns the statistics,
farfield.glsl) at S × S points of the texel's cell of the *bilinear reconstruction* (the field
that the reference renderer's rays see, spec §6.5: for a map of independent texels it has about
(2/3)² of the texels' variance, so texel moments would over-widen the lobe 2.25×), and averages
their moments over the cell, split into the flat core (|Δ| ≤ FLAT_DELTA) and the rest (spec
eq. (F11)). Two float32 textures (RGBA and RG) carry the six moments; the per-texel Δ of the magnified end
comes from the scratch texture itself, as in the per-texel program:

- ``a`` = (E[(1−f)Δx], E[(1−f)Δy], E[(1−f)Δx²], E[(1−f)Δy²]), f the flat indicator (RGBA);
- ``b`` = (E[(1−f)ΔxΔy], w = E[f]) (RG).

GL builds the mip chains by box filtering: moments average linearly, so every level holds the
mean and second moment of Δ over its footprint (LEAN mapping, Olano & Baker 2010). No glTF
property is involved: the statistics come from the scratch map and the material's ``scale``.

Memory is bounded: maps up to :data:`MOMENT_MAX_SIZE` texels a side get the far field
(2048² · 24 B · 4/3 = 128 MiB at the bound); larger maps fall back to mipmapped Δ
(programs.material_defines). This is the viewer's own implementation (float32, chunked); the
float64 model of the same statistics is ``burnish.conformance.farfield.moments``.
"""

from __future__ import annotations

import numpy as np

#: Largest side of a scratch map that gets the far field: 2048² float32 RGBA + RG with mip chains
#: is 128 MiB; the loader accepts images up to 16384² (burnish.scene.images.MAX_IMAGE_SIZE).
MOMENT_MAX_SIZE = 2048
#: Spec eq. (19): scaled decoded vectors shorter than 0.5 are invalid texels (Δ = 0).
SCRATCH_MIN_LENGTH2 = 0.25
#: Spec eq. (22): |Δ| ≤ 0.99.
DELTA_MAX = 0.99
#: Spec eq. (F11): the flat core, |Δ| ≤ FLAT_DELTA (burnish.conformance.farfield.FLAT_DELTA).
FLAT_DELTA = 0.01
#: Points per texel and axis at which the bilinear reconstruction is decoded (offsets (k + ½)/S − ½
#: texel from the centre); maps wider or taller than SUBSAMPLES_FULL_SIZE use SUBSAMPLES // 2, so
#: that a 2048² map loads in seconds (the midpoint rule's error on the within-texel variance
#: grows from ~6 % to ~25 %, a small part of a minified footprint's variance).
SUBSAMPLES = 4
SUBSAMPLES_FULL_SIZE = 1024
#: Reconstruction points decoded at once: 1 MiB arrays stay in cache (measured 1.2 s for a 512²
#: map against 2.0 s with 4 Mi-point chunks).
_POINTS_PER_CHUNK = 1 << 18


def unit_deltas(nx: np.ndarray, ny: np.ndarray, nz: np.ndarray, scale: float) -> tuple[np.ndarray, np.ndarray]:
    """Δ of spec eq. (18), (19), (22) from decoded components n = 2c/(2^b − 1) − 1 (float32 arrays
    of one shape) → (Δx, Δy). Invalid vectors (|n_s|² < 0.25, n_s.z ≤ 0, non-finite) give 0."""
    nx, ny = np.float32(scale) * nx, np.float32(scale) * ny
    length2 = nx * nx + ny * ny + nz * nz
    valid = (length2 >= SCRATCH_MIN_LENGTH2) & (nz > 0.0) & np.isfinite(length2)
    inv = np.where(valid, 1.0 / np.sqrt(np.where(valid, length2, np.float32(1.0))), np.float32(0.0))
    dx, dy = nx * inv, ny * inv
    norm = np.sqrt(dx * dx + dy * dy)
    clamp = np.where(norm > DELTA_MAX, np.float32(DELTA_MAX) / np.maximum(norm, np.float32(DELTA_MAX)), np.float32(1.0))
    return (dx * clamp).astype(np.float32), (dy * clamp).astype(np.float32)


def texel_deltas(texels: np.ndarray, bits: int, scale: float) -> np.ndarray:
    """Δ_texel of spec eq. (18), (19), (22) for stored texels (..., C) → (..., 2) float32.

    One- and two-channel images are read as the renderer's swizzle reads them (R in x, y and z).
    """
    t = np.asarray(texels)
    if t.shape[-1] < 3:
        t = np.repeat(t[..., :1], 3, axis=-1)
    n = 2.0 * t[..., :3].astype(np.float32) / np.float32((1 << bits) - 1) - 1.0
    return np.stack(unit_deltas(n[..., 0], n[..., 1], n[..., 2], scale), axis=-1)


def _cell_mean(image: np.ndarray, points: int) -> np.ndarray:
    """Mean over points × points blocks of a 2-D array: the reconstruction points of each cell."""
    h, w = image.shape[0] // points, image.shape[1] // points
    return image.reshape(h, points, w, points).sum(axis=3).sum(axis=1) * np.float32(1.0 / (points * points))


def _upsample(channel: np.ndarray, axis: int, points: int, repeat: bool, padded: bool = False) -> np.ndarray:
    """Bilinear values of a 2-D float32 array at ``points`` offsets (k + ½)/points − ½ per texel
    along ``axis``.

    With ``padded`` the first and last entries along the axis are neighbours only (the chunk's
    halo rows) and are dropped; otherwise the neighbours past the edges wrap (REPEAT) or repeat
    the edge texel (CLAMP_TO_EDGE, and MIRRORED_REPEAT, whose mirror image of texel −1 is texel 0).
    """
    a = channel if axis == 0 else channel.T
    if padded:
        prev, cur, nxt = a[:-2], a[1:-1], a[2:]
    elif repeat:
        prev, cur, nxt = np.roll(a, 1, axis=0), a, np.roll(a, -1, axis=0)
    else:
        prev = np.concatenate((a[:1], a[:-1]))
        cur, nxt = a, np.concatenate((a[1:], a[-1:]))
    out = np.empty((cur.shape[0], points) + cur.shape[1:], np.float32)
    for k in range(points):
        offset = np.float32((k + 0.5) / points - 0.5)
        out[:, k] = cur + offset * (cur - prev) if offset < 0 else cur + offset * (nxt - cur)
    merged = out.reshape((cur.shape[0] * points,) + cur.shape[1:])
    return merged if axis == 0 else np.ascontiguousarray(merged.T)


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
    a : (H, W, 4) float32, (E[(1−f)Δx], E[(1−f)Δy], E[(1−f)Δx²], E[(1−f)Δy²])
    b : (H, W, 2) float32, (E[(1−f)ΔxΔy], w)
    """
    texels = np.asarray(texels)
    if texels.ndim == 2:
        texels = texels[..., None]
    h, w = texels.shape[:2]
    if max(h, w) > MOMENT_MAX_SIZE:
        raise ValueError(f"scratch map {w} × {h} exceeds the far field's {MOMENT_MAX_SIZE} texels a side")
    if texels.shape[-1] < 3:
        texels = np.repeat(texels[..., :1], 3, axis=-1)
    points = SUBSAMPLES if max(h, w) <= SUBSAMPLES_FULL_SIZE else SUBSAMPLES // 2
    step = max(1, _POINTS_PER_CHUNK // (w * points * points))
    maximum = np.float32((1 << bits) - 1)
    a_rows, b_rows = [], []
    for row in range(0, h, step):
        rows = np.arange(row - 1, min(row + step, h) + 1)
        rows = np.mod(rows, h) if repeat_t else np.clip(rows, 0, h - 1)
        unorm = texels[rows, :, :3].astype(np.float32) / maximum     # the chunk with one halo row each side
        n = [2.0 * _upsample(_upsample(np.ascontiguousarray(unorm[..., c]), 1, points, repeat_s), 0, points,
                             repeat_t, padded=True) - 1.0 for c in range(3)]
        x, y = unit_deltas(n[0], n[1], n[2], scale)                  # Δ at each reconstruction point
        flat = (x * x + y * y <= np.float32(FLAT_DELTA * FLAT_DELTA)).astype(np.float32)
        rx, ry = x - flat * x, y - flat * y                          # (1 − f) Δ
        means = [_cell_mean(m, points) for m in (rx, ry, rx * x, ry * y, rx * y, flat)]
        a_rows.append(np.stack(means[:4], axis=-1))
        b_rows.append(np.stack(means[4:], axis=-1))
    return (np.ascontiguousarray(np.concatenate(a_rows), np.float32),
            np.ascontiguousarray(np.concatenate(b_rows), np.float32))
