"""Environment lighting data: the equirect map on the GPU (with mipmaps) and its sampling tables.

Files are read by the scene loader (:func:`burnish.scene.environment.load_environment`).

Orientation (the scene model's, burnish/scene/model.py): the map is rotated by ``rotation``
radians about +Y, right-handed (+Z turns toward +X): a feature at direction e of the map appears
in world direction R_y(rotation) e. A world direction d is therefore looked up at
e = R_y(−rotation) d, u = 0.5 + atan2(e.x, −e.z)/2π, v = acos(e.y)/π, with row 0 of the image at
v = 0 (the zenith); u = 0.5, the image centre, looks down −Z. The CPU reference renderer must
use the same mapping.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from burnish.scene.model import Environment

#: Rec. 709 luminance weights (ITU-R BT.709), for the sampling tables only.
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])
#: Texture units of the map-sampling tables (USE_IBL_MIS): the last ones of the 16 every GL 4.1
#: fragment stage has, clear of the material textures that count up from unit 1.
SAMPLING_UNITS = (13, 14, 15)

def equirect_directions(height: int, width: int) -> tuple[np.ndarray, np.ndarray]:
    """Unit directions (environment frame) at texel centres and their solid angles.

    Returns d : (H, W, 3) float64 and omega : (H, 1) float64 (2π/W · π/H · sin θ), so that
    ∑ omega over the image is 4π up to the midpoint rule's error.
    """
    v = (np.arange(height) + 0.5) / height
    u = (np.arange(width) + 0.5) / width
    theta = np.pi * v[:, None]
    phi = 2.0 * np.pi * (u[None, :] - 0.5)
    sin_t = np.sin(theta)
    # u = 0.5 + atan2(d.x, −d.z)/2π  ⇔  d.x = sin θ sin φ, d.z = −sin θ cos φ
    shape = (height, width)
    d = np.stack((sin_t * np.sin(phi), np.broadcast_to(np.cos(theta), shape),
                  -sin_t * np.cos(phi)), axis=-1)
    omega = (2.0 * np.pi / width) * (np.pi / height) * sin_t
    return d, omega


def solid_angle_mipmaps(image: np.ndarray) -> list[np.ndarray]:
    """The mip chain of an equirect map with each texel the solid-angle mean of its children.

    GL's own mipmaps average the four children equally, as if all texels were the same size;
    an equirect texel's solid angle is ∝ sin θ, so the polar rows would weigh as much as the
    horizon's and a filtered lookup would not keep ∫ L dω over its footprint: measured on the
    studio map, 2 % of the lobe energy lost at 128 samples, 17 % at 4 (bench tradeoff). Each
    level here halves both sides (a side of 1 stays 1, GL's rule) and keeps Σ L Ω exactly.

    image : (H, W, 3) float; returns [level 0, level 1, …, 1 × 1] as float64 arrays, or None when
    a side is not a power of two (GL's chain, which then stays, rounds odd sides down).
    """
    level = np.asarray(image, np.float64)
    h, w = level.shape[:2]
    _, omega = equirect_directions(h, w)
    weight = np.broadcast_to(omega, (h, w)).copy()
    levels = [level]
    while level.shape[0] > 1 or level.shape[1] > 1:
        h, w = level.shape[:2]
        fy, fx = (2 if h > 1 else 1), (2 if w > 1 else 1)
        if h % fy or w % fx:
            return None
        lw = (level * weight[..., None]).reshape(h // fy, fy, w // fx, fx, -1).sum(axis=(1, 3))
        weight = weight.reshape(h // fy, fy, w // fx, fx).sum(axis=(1, 3))
        level = lw / np.maximum(weight, 1e-300)[..., None]
        levels.append(level)
    return levels


def bilinear_footprint_max(values: np.ndarray) -> np.ndarray:
    """The maximum over each texel's 3 × 3 neighbourhood of an (H, W) image, wrapping in u (the
    map's REPEAT) and clamping in v (CLAMP_TO_EDGE at the poles): every texel whose bilinear
    footprint reaches into a cell."""
    across = np.maximum(values, np.maximum(np.roll(values, 1, axis=1), np.roll(values, -1, axis=1)))
    above = np.concatenate((across[:1], across[:-1]), axis=0)
    below = np.concatenate((across[1:], across[-1:]), axis=0)
    return np.maximum(across, np.maximum(above, below))


def sampling_tables(image: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Tables for importance sampling the map (USE_IBL_MIS in ibl.glsl): texel (i, j) is drawn with
    probability P ∝ Y(i, j) Ω(j) (Rec. 709 luminance times the row's solid angle
    Ω(j) = (cos θ_j − cos θ_{j+1}) 2π/W), then φ and cos θ uniformly inside it, so the density per
    solid angle is P/Ω(j), constant within the texel (PBRT 4th ed. §12.5 builds the same kind).

    Y is the largest luminance of the texel's 3 × 3 neighbourhood (bilinear_footprint_max): the
    lookups are bilinear, so a bright texel's radiance reaches half a texel into each neighbour,
    and with the texel's own Y the brightest neighbour of a cell on studio.exr is up to 2.5·10⁵
    times brighter than the cell (99.9th percentile: 143), so the map's density there is far below
    the radiance the lookups return and only the lobe's samples find that light (variance, not
    bias: the MIS weights stay exact). The CPU reference renderer dilates the same way
    (conformance/reference/environment.py), so both estimators place their map samples alike.

    Returns the marginal CDF over rows (H,), the conditional CDF of each row (H, W) and the density
    per solid angle (H, W), all float32. A black map gives the uniform sphere (1/4π).
    """
    height, width = image.shape[:2]
    cos_edges = np.cos(np.pi * np.arange(height + 1) / height)
    omega = (cos_edges[:-1] - cos_edges[1:]) * (2.0 * np.pi / width)            # (H,)
    luminance = np.maximum(np.asarray(image, np.float64)[..., :3] @ LUMINANCE, 0.0)
    weight = bilinear_footprint_max(luminance) * omega[:, None]
    total = float(weight.sum())
    if not (total > 0.0 and np.isfinite(total)):
        weight = np.broadcast_to(omega[:, None], (height, width)).copy()
        total = float(weight.sum())
    rows = weight.sum(axis=1)
    marginal = np.cumsum(rows) / total
    marginal[-1] = 1.0
    safe = np.where(rows > 0.0, rows, 1.0)[:, None]
    conditional = np.where(rows[:, None] > 0.0, np.cumsum(weight, axis=1) / safe,
                           (np.arange(width) + 1.0)[None, :] / width)
    conditional[:, -1] = 1.0
    density = weight / total / omega[:, None]
    return marginal.astype(np.float32), conditional.astype(np.float32), density.astype(np.float32)


def guide_tables(cdf: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Guide tables (Chen & Asau 1974, "index search") that bracket the CDF inversion of
    sampleEnvironment: for each row of ``cdf`` (..., n) and each bin b of u ∈ [b/n, (b + 1)/n),
    lo[b] is the first index k with cdf[k] > (b − ½)/n and hi[b] the first with cdf[k] > (b + 3/2)/n
    (n − 1 where none), so the first k with cdf[k] > u, for any u whose float32 bin int(u n) is b
    or a neighbour's by rounding (off by far less than ½ bin for n < 2²⁴), lies in [lo[b], hi[b]].
    The shader's binary search then runs over that bracket instead of the whole row and finds
    the same index: the samples, and the image, are unchanged (bit for bit on fig15's close-up
    under studio.exr). Measured there (56 × 56 px, 2 × 2 rays, MIS 512, balance heuristic): the
    frame's CPU time fell from 3.0–3.5 s to 2.7–2.9 s.

    cdf : (..., n) float32, non-decreasing, last entry 1; returns lo, hi : (..., n) float32 of
    whole indices (exact in float32 below 2²⁴).
    """
    cdf = np.asarray(cdf, np.float64)
    n = cdf.shape[-1]
    bins = np.arange(n, dtype=np.float64)
    flat = cdf.reshape(-1, n)
    lo = np.stack([np.searchsorted(row, (bins - 0.5) / n, side="right") for row in flat])
    hi = np.stack([np.searchsorted(row, (bins + 1.5) / n, side="right") for row in flat])
    shape = cdf.shape
    return (np.minimum(lo, n - 1).reshape(shape).astype(np.float32),
            np.minimum(hi, n - 1).reshape(shape).astype(np.float32))


@dataclass
class GpuEnvironment:
    """An environment uploaded for shading: the mipmapped map (and its sampling tables, on first use)."""

    texture: object            # moderngl.Texture, RGBA32F
    size: tuple[int, int]
    max_lod: float
    tables: tuple = ()         # marginal, conditional, density textures (R32F), made on first use
    image: np.ndarray | None = None

    @classmethod
    def upload(cls, ctx, environment: Environment) -> "GpuEnvironment":
        import moderngl

        image = np.asarray(environment.image, dtype=np.float32)
        h, w = image.shape[:2]
        rgba = np.concatenate((image[..., :3], np.ones((h, w, 1), np.float32)), axis=-1)
        # Row 0 (the zenith) goes first, so texture t = 0 is v = 0 of the mapping.
        texture = ctx.texture((w, h), 4, np.ascontiguousarray(rgba).tobytes(), dtype="f4")
        texture.build_mipmaps()    # allocates every level; the levels are then replaced:
        for level, data in enumerate((solid_angle_mipmaps(image[..., :3]) or [None])[1:], start=1):
            lh, lw = data.shape[:2]
            rgba_level = np.concatenate((data, np.ones((lh, lw, 1))), axis=-1).astype(np.float32)
            texture.write(np.ascontiguousarray(rgba_level).tobytes(), level=level)
        texture.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
        texture.repeat_x = True    # u wraps around the horizon
        texture.repeat_y = False   # v clamps at the poles
        max_lod = float(np.floor(np.log2(max(w, h))))
        return cls(texture, (w, h), max_lod, image=image)

    def _tables(self):
        if not self.tables:
            import moderngl

            marginal, conditional, density = sampling_tables(self.image)
            # The CDFs travel with their guide tables as (cdf, lo, hi) texels (environment.glsl).
            cdfs = [np.stack((cdf, *guide_tables(cdf)), axis=-1) for cdf in (marginal[None, :], conditional)]
            made = []
            for data in (*cdfs, density[..., None]):
                t = self.texture.ctx.texture((data.shape[1], data.shape[0]), data.shape[2],
                                             np.ascontiguousarray(data).tobytes(), dtype="f4")
                t.filter = (moderngl.NEAREST, moderngl.NEAREST)
                made.append(t)
            self.tables = tuple(made)
        return self.tables

    def bind(self, program, unit: int, rotation: float, intensity: float) -> None:
        """Set the u_Environment_* uniforms that ``program`` uses."""
        self.texture.use(location=unit)
        values = {
            "u_Environment_map": unit,
            "u_Environment_size": (float(self.size[0]), float(self.size[1])),
            "u_Environment_maxLod": self.max_lod,
            "u_Environment_rotation": (float(np.cos(rotation)), float(np.sin(rotation))),
            "u_Environment_intensity": float(intensity),
        }
        for name, value in values.items():
            if name in program:
                program[name].value = value
        if "u_Environment_marginal" in program:
            for name, table, table_unit in zip(("u_Environment_marginal", "u_Environment_conditional",
                                                 "u_Environment_density"), self._tables(), SAMPLING_UNITS):
                table.use(location=table_unit)
                program[name].value = table_unit

    def release(self) -> None:
        self.texture.release()
        for table in self.tables:
            table.release()
        self.tables = ()
