"""Rasterizer of the scratch-map generator: engraves ellipsoidal pits into a toroidal height field.

The surface model (paper §2.4; see :mod:`burnish.tools.scratches.generator` for the parameters): pit i
has centre (x_i, y_i), orientation θ_i, semi-axes a_i = s_i r_i along θ_i and b_i = r_i across,
and depth d_i. In its frame (u along θ, v across; scaled coordinates u' = u/a, v' = v/b,
q = u'² + v'²) its height is

    h_i = −d_i √(1 − q)   for q < 1, and no contribution outside,

and the surface is h = min(0, min_i h_i) on the torus (a pit crossing an edge continues on the
opposite side). All lengths and heights are in texels. Image frame: x to the right (column),
Y up (toward row 0); θ is counter-clockwise from +x in that frame, so the long axis of a pit at
θ = 90° points to the top of the image.

Two passes, both vectorized with numpy (no per-texel Python loops):

1. :func:`winners` bins every pit (and its periodic images) into the TILE × TILE tiles its
   bounding box overlaps, evaluates all pit-tile pairs in batches of (P, TILE, TILE) arrays and
   keeps, per texel, the deepest pit as a packed integer key (depth in the high bits, pit and
   image in the low bits), reduced with ``maximum.reduceat`` over the pairs of each tile.
2. :func:`shade` evaluates, strip by strip, the height and the analytic gradient of each
   texel's winning pit and returns them (heights in texels, normals as unit vectors).

Every operation is IEEE-754 basic arithmetic (add, multiply, divide, sqrt) on float64, so the
results are bit-identical on any machine; both passes compute q with the same expression, so
they agree on which texels a pit covers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Tile edge in texels. Pits in the presets span a few to a few tens of texels: 16 keeps the
# work wasted on tile corners a pit does not reach small while the per-batch numpy overhead
# stays well below the arithmetic (measured: 8 and 32 are 15-30 % slower on 2048² maps).
TILE = 16
# Texels evaluated per batch of pit-tile pairs: 2**18 float64 values (2 MiB) per temporary.
BATCH_TEXELS = 1 << 18
# Texels shaded per strip in pass 2.
STRIP_TEXELS = 1 << 18
# The cap slope |∇h| grows without bound at the rim (∂h/∂q ∝ 1/√(1 − q)); it is clamped here.
# |∇h| = 7 gives a normal with n.z = 1/√50 and |n.xy|/|n| = 7/√50 = 0.990, the largest
# perturbation |Δ| a consumer keeps (spec eq. (22)), so the clamp loses nothing a renderer
# would show and keeps every normal finite with n.z ≥ 0.141 > 0.
MAX_SLOPE = 7.0
# Floor under 1 − q before the square root in the gradient: keeps the division finite at the
# rim (q → 1); the slope there is clamped to MAX_SLOPE anyway, so the value does not matter.
RIM_FLOOR = 1e-300
# Periodic images per axis: a semi-axis up to the map size reaches at most one period away.
IMAGES = (-1, 0, 1)


@dataclass(frozen=True)
class PitArrays:
    """Per-pit geometry, float64 arrays of shape (n,), in texels (see the module docstring).

    ``x``/``y`` are the centre's column/row coordinates (texel centres at integer + 0.5),
    ``cos``/``sin`` the orientation θ, ``a``/``b`` the semi-axes (along/across θ) and
    ``depth`` the relative depth d/b, so d = depth · b.
    """

    x: np.ndarray
    y: np.ndarray
    cos: np.ndarray
    sin: np.ndarray
    a: np.ndarray
    b: np.ndarray
    depth: np.ndarray

    def __len__(self) -> int:
        return len(self.x)


def winners(size: int, pits: PitArrays, progress=None) -> np.ndarray:
    """Pass 1: which pit (and which periodic image of it) is deepest at every texel.

    Parameters
    ----------
    size : map size N in texels (the map is N × N and tiles toroidally).
    pits : the pits; every semi-axis must be ≤ N (the caller validates this).
    progress : optional ``tqdm`` bar; its total grows by the number of pit-tile pairs, and it
        advances as they are done.

    Returns
    -------
    (N, N) uint32 codes: 0 where no pit covers the texel, else 1 + 9·pit + image, with image =
    3·(ky + 1) + (kx + 1) the periodic image (x + kx·N, y + ky·N) of the winning pit.
    """
    n_tiles = -(-size // TILE)
    tiles = np.zeros((n_tiles * n_tiles, TILE, TILE), np.uint64)
    if len(pits):
        pit, cx, cy, tx, ty, img = _pit_tile_pairs(size, pits, n_tiles)
        order = np.argsort(ty * n_tiles + tx, kind="stable")
        pit, cx, cy, tx, ty, img = (arr[order] for arr in (pit, cx, cy, tx, ty, img))
        tile_id = ty * n_tiles + tx
        if progress is not None:
            progress.total += len(pit)
            progress.refresh()
        batch = max(1, BATCH_TEXELS // (TILE * TILE))
        lane = np.arange(TILE, dtype=np.float64)
        for start in range(0, len(pit), batch):
            sl = slice(start, start + batch)
            keys = _pair_keys(pits, pit[sl], cx[sl], cy[sl], tx[sl], ty[sl], img[sl], lane)
            ids = tile_id[sl]
            first = np.flatnonzero(np.r_[True, ids[1:] != ids[:-1]])
            reduced = np.maximum.reduceat(keys, first, axis=0)
            tiles[ids[first]] = np.maximum(tiles[ids[first]], reduced)
            if progress is not None:
                progress.update(len(ids))
    image = tiles.reshape(n_tiles, n_tiles, TILE, TILE).transpose(0, 2, 1, 3)
    image = image.reshape(n_tiles * TILE, n_tiles * TILE)[:size, :size]
    return (image & np.uint64(0xFFFFFFFF)).astype(np.uint32)


def _axis_entries(size: int, centre: np.ndarray, extent: np.ndarray):
    """Per pit and periodic image, the tiles along one axis that its bounding box overlaps.

    Texel i (centre i + 0.5) can be inside a pit image centred at c + kN only if
    |i + 0.5 − c − kN| < extent, so i runs over [ceil(c − e − 0.5), floor(c + e − 0.5)] + kN,
    clipped to the map. Returns (pit, k, tile) int64 arrays, sorted by pit.
    """
    lo0 = np.ceil(centre - extent - 0.5).astype(np.int64)
    hi0 = np.floor(centre + extent - 0.5).astype(np.int64)
    parts = []
    for k in IMAGES:
        lo = np.maximum(lo0 + k * size, 0)
        hi = np.minimum(hi0 + k * size, size - 1)
        first = lo // TILE
        count = np.where(lo <= hi, hi // TILE - first + 1, 0)
        pit = np.repeat(np.arange(len(centre)), count)
        offset = np.arange(len(pit)) - np.repeat(np.cumsum(count) - count, count)
        parts.append((pit, np.full(len(pit), k), first[pit] + offset))
    pit, k, tile = (np.concatenate(column) for column in zip(*parts))
    order = np.argsort(pit, kind="stable")
    return pit[order], k[order], tile[order]


def _pit_tile_pairs(size: int, pits: PitArrays, n_tiles: int):
    """All (pit image, tile) pairs whose tile may contain texels inside the pit image."""
    n = len(pits)
    # Half-widths of the bounding box of an ellipse with semi-axes a (along θ) and b.
    ex = np.sqrt((pits.a * pits.cos) ** 2 + (pits.b * pits.sin) ** 2)
    ey = np.sqrt((pits.a * pits.sin) ** 2 + (pits.b * pits.cos) ** 2)
    xp, xk, xt = _axis_entries(size, pits.x, ex)
    yp, yk, yt = _axis_entries(size, pits.y, ey)
    ny = np.bincount(yp, minlength=n)
    y_start = np.cumsum(ny) - ny
    # Cartesian product, per pit, of its x entries with its y entries.
    per_x = ny[xp]
    ex_index = np.repeat(np.arange(len(xp)), per_x)
    within = np.arange(len(ex_index)) - np.repeat(np.cumsum(per_x) - per_x, per_x)
    ey_index = y_start[xp[ex_index]] + within
    pit = xp[ex_index]
    kx, tx = xk[ex_index], xt[ex_index]
    ky, ty = yk[ey_index], yt[ey_index]
    cx = pits.x[pit] + kx * size
    cy = pits.y[pit] + ky * size
    # Cull tiles the ellipse cannot reach: project the tile's square of texel centres (half
    # side (TILE − 1)/2) on the pit's axes and compare with the semi-axes (conservative).
    c, s = pits.cos[pit], pits.sin[pit]
    dx = tx * TILE + TILE / 2 - cx
    dY = -(ty * TILE + TILE / 2 - cy)
    reach = (TILE - 1) / 2 * (np.abs(c) + np.abs(s))
    keep = (np.abs(dx * c + dY * s) < pits.a[pit] + reach) & (np.abs(dY * c - dx * s) < pits.b[pit] + reach)
    img = 3 * (ky + 1) + (kx + 1)
    return pit[keep], cx[keep], cy[keep], tx[keep], ty[keep], img[keep]


def _scaled_coords(pits: PitArrays, pit, dx, dY):
    """(u', v') = (u/a, v/b) of offsets (dx, dY) from the pit centre (x right, Y up).

    Pass 1 and pass 2 both call this with the same operand order, so q agrees bit for bit.
    """
    c, s, a, b = pits.cos[pit], pits.sin[pit], pits.a[pit], pits.b[pit]
    return dx * (c / a) + dY * (s / a), dY * (c / b) - dx * (s / b)


def _pair_keys(pits, pit, cx, cy, tx, ty, img, lane) -> np.ndarray:
    """(P, TILE, TILE) uint64 keys of pit-tile pairs: float32 bits of −h, then the pit code."""
    dx = (tx[:, None] * TILE + lane + 0.5) - cx[:, None]          # (P, TILE) along columns
    dY = -((ty[:, None] * TILE + lane + 0.5) - cy[:, None])       # (P, TILE) along rows
    p = pit[:, None, None]
    ux, vx = _scaled_coords(pits, p, dx[:, None, :], 0.0)
    uy, vy = _scaled_coords(pits, p, 0.0, dY[:, :, None])
    u = ux + uy
    v = vy + vx
    q = u * u + v * v
    neg_h = pits.depth[pit][:, None, None] * pits.b[pit][:, None, None] * np.sqrt(np.maximum(1.0 - q, 0.0))
    # −h ≥ 0, and the bit pattern of a non-negative float32 orders like its value, so the
    # integer maximum picks the deepest pit; ties go to the larger code (deterministic).
    depth_bits = neg_h.astype(np.float32).view(np.uint32).astype(np.uint64)
    code = (np.uint64(1) + np.uint64(9) * pit.astype(np.uint64) + img.astype(np.uint64))[:, None, None]
    return np.where(q < 1.0, (depth_bits << np.uint64(32)) | code, np.uint64(0))


def shade(size: int, pits: PitArrays, codes: np.ndarray, rows: slice):
    """Pass 2: height and slope of the winning pit on the rows ``rows`` of the map.

    Returns
    -------
    height : (R, N) float64, texels (≤ 0; 0 on the untouched plane).
    px, py : (R, N) float64, the normal's tilt −∂h/∂x and −∂h/∂Y (Y up), clamped to
        |(px, py)| ≤ MAX_SLOPE; the unit normal is (px, py, 1)/√(1 + px² + py²).
    """
    code = codes[rows].astype(np.int64)
    if len(pits) == 0:
        return np.zeros(code.shape), np.zeros(code.shape), np.zeros(code.shape)
    row0 = rows.start or 0
    covered = code > 0
    index = np.where(covered, code - 1, 0)
    pit, img = index // 9, index % 9
    kx, ky = img % 3 - 1, img // 3 - 1
    col = np.arange(size, dtype=np.float64)[None, :]
    row = np.arange(row0, row0 + code.shape[0], dtype=np.float64)[:, None]
    dx = (col + 0.5) - (pits.x[pit] + kx * size)
    dY = -((row + 0.5) - (pits.y[pit] + ky * size))
    u, v = _scaled_coords(pits, pit, dx, dY)
    q = u * u + v * v
    inside = covered & (q < 1.0)
    depth, b, a = pits.depth[pit], pits.b[pit], pits.a[pit]
    # "+ 0.0" below turns the −0.0 of zero-depth pits into 0.0 (same bits as the plane).
    height = np.where(inside, -(depth * b) * np.sqrt(np.maximum(1.0 - q, 0.0)), 0.0) + 0.0
    # ∂h/∂u = d u'/(a √(1 − q)), ∂h/∂v = d v'/(b √(1 − q)), with d = depth·b.
    root = np.sqrt(np.maximum(1.0 - q, RIM_FLOOR))
    hu = depth * (b / a) * u / root
    hv = depth * v / root
    c, s = pits.cos[pit], pits.sin[pit]
    hx = hu * c - hv * s            # rotate the gradient from the pit frame to (x, Y up)
    hY = hu * s + hv * c
    slope = np.sqrt(hx * hx + hY * hY)
    clamp = MAX_SLOPE / np.maximum(slope, MAX_SLOPE)
    px = np.where(inside, -hx * clamp, 0.0) + 0.0
    py = np.where(inside, -hY * clamp, 0.0) + 0.0
    return height, px, py
