"""Procedural scratch maps: the engraving generator of the paper's §2.4 (Fig. 4, Fig. 10).

A scratch map is a height field engraved by pits. Each pit is a hemisphere of radius r, scaled
to depth d and stretched by s ≥ 1 along an orientation θ: an ellipsoidal cap with semi-axes
a = s·r along θ and b = r across. Overlapping pits engrave: the surface is the minimum of the
pits' heights and the untouched plane. The map tiles seamlessly (a pit crossing an edge
continues on the opposite side). The normals come from the analytic gradient of the winning
pit and are written as a glTF tangent-space normal map (linear; +X right, +Y up the image).

Units
-----
- Lengths (radius, map size, pit centres) and heights are in **texels**.
- ``depth`` is **relative**: the pit depth over its half-width, d = depth · r. ``depth = 1``
  engraves a true hemisphere (Fig. 10a/b), 0.25 a shallow dish. Because slopes scale as d/r,
  the normals of a pit depend on ``depth`` and ``stretch`` only, not on its size.
- Angles are in **degrees**, counter-clockwise from +x (image right) with +Y up the image, the
  sense of KHR_materials_anisotropy ``anisotropyRotation`` on the tangent frame (spec §2).
- Density counts pits per 1024 × 1024 texels, so a preset looks the same at any map size.

Layers
------
Parameters come as :class:`PitLayer` families; a map is the engraving of all layers' pits
(``mixed`` has three). :mod:`burnish.tools.scratches.pits` draws every pit's parameters up front,
in a fixed order, from ``numpy.random.Generator(PCG64(seed).jumped(layer))``; only IEEE basic
arithmetic follows, so the same parameters and seed give the same pixels on any machine.

Example
-------
>>> from burnish.tools.scratches import generator as scratches
>>> params = scratches.preset("directional", size=64, seed=7)
>>> scratches.generate(params).normal.shape
(64, 64, 3)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from burnish.errors import UsageError

from burnish.tools.scratches import pits as scratch_pits, raster as scratch_raster
from burnish.tools.scratches.params import PitLayer, ScratchParams  # noqa: F401  (re-exported: part of this API)
from burnish.tools.scratches.pits import Pits, sincos_deg  # noqa: F401  (re-exported: part of this API)

# Bump when the same parameters would give different pixels; the sidecar records it.
GENERATOR_VERSION = "1"
MAX_SIZE = 8192
# Pass 1 packs 1 + 9·pit + image into 32 bits; this also bounds memory to a few GB.
MAX_PITS = 20_000_000
DENSITY_AREA = 1024 * 1024          # density: pits per 1024 × 1024 texels
ORIENTATIONS = ("random", "directional")
MAX_DEPTH = 100.0                   # relative depth; beyond this every wall is at MAX_SLOPE


@dataclass(frozen=True)
class _PresetLayer:
    density: float                  # pits per DENSITY_AREA texels
    layer: PitLayer                 # with count 0; preset() fills it in


def _layer(density, radius, stretch=(1.0, 1.0), orientation="random", angle=0.0, spread=0.0,
           depth=(0.5, 0.5)) -> _PresetLayer:
    return _PresetLayer(density, PitLayer(0, radius, stretch, orientation, angle, spread, depth))


# Presets reproduce the paper's figures; "brushed" and "mixed" are common production looks.
PRESETS: dict[str, tuple[str, tuple[_PresetLayer, ...]]] = {
    "pits": ("round hemispherical pits, seamless (Fig. 10b)",
             (_layer(1400, (3.0, 10.0), depth=(0.6, 1.0)),)),
    "random": ("pits stretched in random directions (Fig. 10c)",
               (_layer(3000, (1.5, 4.0), (3.0, 8.0), depth=(0.3, 0.7)),)),
    "directional": ("pits stretched within a range of directions (Fig. 10d)",
                    (_layer(5000, (1.5, 4.0), (3.0, 8.0), "directional", 30.0, 15.0, (0.3, 0.7)),)),
    "brushed": ("long thin grooves along one direction",
                (_layer(3500, (0.8, 1.6), (25.0, 70.0), "directional", 0.0, 1.5, (0.2, 0.5)),)),
    "mixed": ("brushed grooves, random scratches and a few pits",
              (_layer(2500, (0.8, 1.6), (25.0, 70.0), "directional", 0.0, 1.5, (0.2, 0.4)),
               _layer(600, (1.2, 3.0), (4.0, 12.0), depth=(0.3, 0.6)),
               _layer(120, (2.0, 6.0), (1.0, 1.5), depth=(0.4, 0.8)))),
}


def preset(name: str, size: int = 1024, seed: int = 0, *, pits: int | None = None,
           density: float | None = None, **overrides) -> ScratchParams:
    """The parameters of a preset, with optional overrides.

    Parameters
    ----------
    name : one of :data:`PRESETS`.
    size, seed : map size in texels and RNG seed.
    pits : total pit count; or
    density : total pits per 1024 × 1024 texels (default: the preset's). Either one keeps the
        layers' proportions.
    **overrides : :class:`PitLayer` fields (radius, stretch, orientation, angle, spread, depth)
        set on every layer.
    """
    if name not in PRESETS:
        raise UsageError(f"unknown preset {name!r}; choose one of {', '.join(PRESETS)}")
    layers = PRESETS[name][1]
    base = ScratchParams(size=size, seed=seed, preset=name,
                         layers=tuple(item.layer for item in layers))
    if pits is None:
        total = sum(item.density for item in layers) if density is None else density
        pits = _count_for_density(total, size)
    return with_overrides(base, pits=pits, weights=[item.density for item in layers], **overrides)


def with_overrides(params: ScratchParams, *, size: int | None = None, seed: int | None = None,
                   pits: int | None = None, density: float | None = None,
                   weights: list[float] | None = None, **fields) -> ScratchParams:
    """``params`` with some values replaced (the command line's flags over a preset or sidecar).

    ``pits`` or ``density`` set the total pit count, split over the layers in proportion to
    ``weights`` (default: their current counts); ``fields`` are :class:`PitLayer` fields set on
    every layer.
    """
    unknown = set(fields) - {"radius", "stretch", "orientation", "angle", "spread", "depth"}
    if unknown:
        raise TypeError(f"unknown scratch parameters: {sorted(unknown)}")
    size = params.size if size is None else size
    seed = params.seed if seed is None else seed
    if density is not None:
        pits = _count_for_density(density, size)
    layers = params.layers
    if pits is not None:
        if not isinstance(pits, int) or pits < 0:
            raise UsageError(f"pit count must be an integer ≥ 0, got {pits}")
        weights = weights or [layer.count for layer in layers]
        if sum(weights) <= 0:
            weights = [1.0] * len(layers)
        layers = tuple(replace(layer, count=count) for layer, count in zip(layers, _split(pits, weights)))
    layers = tuple(replace(layer, **fields) for layer in layers)
    return replace(params, size=size, seed=seed, layers=layers)


def _count_for_density(density: float, size: int) -> int:
    if not (math.isfinite(density) and density >= 0):
        raise UsageError(f"density must be a finite number ≥ 0 (pits per 1024² texels), got {density}")
    return round(density * size * size / DENSITY_AREA)


def _split(total: int, weights: list[float]) -> list[int]:
    """Split ``total`` into integers proportional to ``weights`` (largest remainder)."""
    weight_sum = sum(weights)
    exact = [total * w / weight_sum for w in weights]
    counts = [math.floor(e) for e in exact]
    by_remainder = sorted(range(len(weights)), key=lambda i: (counts[i] - exact[i], i))
    for i in by_remainder[: total - sum(counts)]:
        counts[i] += 1
    return counts


def validate(params: ScratchParams) -> None:
    """Raise :class:`~burnish.errors.UsageError` naming the first bad parameter and its range."""
    if not isinstance(params.size, int) or not 1 <= params.size <= MAX_SIZE:
        raise UsageError(f"size must be an integer from 1 to {MAX_SIZE} texels, got {params.size}")
    if not isinstance(params.seed, int) or params.seed < 0:
        raise UsageError(f"seed must be an integer ≥ 0, got {params.seed}")
    if params.pit_count > MAX_PITS:
        raise UsageError(f"at most {MAX_PITS} pits, got {params.pit_count}")
    for number, layer in enumerate(params.layers, 1):
        where = f" (layer {number})" if len(params.layers) > 1 else ""

        def check_range(name, pair, lowest, strict, highest=math.inf):
            lo, hi = pair
            bound = "> " if strict else "≥ "
            for value in pair:
                if not math.isfinite(value) or value < lowest or (strict and value == lowest) or value > highest:
                    limit = f"{bound}{lowest:g}" + (f" and ≤ {highest:g}" if highest < math.inf else "")
                    raise UsageError(f"{name}{where}: {value:g} is out of range; it must be {limit}")
            if lo > hi:
                raise UsageError(f"{name}{where}: the minimum {lo:g} is above the maximum {hi:g}")

        if not isinstance(layer.count, int) or layer.count < 0:
            raise UsageError(f"pit count{where} must be an integer ≥ 0, got {layer.count}")
        check_range("radius", layer.radius, 0.0, True)
        check_range("stretch", layer.stretch, 1.0, False)
        check_range("depth", layer.depth, 0.0, False, MAX_DEPTH)
        if layer.orientation not in ORIENTATIONS:
            raise UsageError(f"orientation{where} must be one of {', '.join(ORIENTATIONS)}, "
                             f"got {layer.orientation!r}")
        if not math.isfinite(layer.angle):
            raise UsageError(f"angle{where} must be finite, got {layer.angle}")
        if not (math.isfinite(layer.spread) and 0.0 <= layer.spread <= 90.0):
            raise UsageError(f"spread{where}: {layer.spread:g} is out of range; it must be in [0, 90] degrees")
        longest = layer.radius[1] * layer.stretch[1]
        if layer.count and longest > params.size:
            raise UsageError(
                f"radius × stretch{where} reaches {longest:g} texels, more than the map size "
                f"{params.size}; use a larger --size or a smaller --radius/--stretch")


def draw_pits(params: ScratchParams) -> Pits:
    """Validate ``params`` and draw every pit (see the module docstring for the draw order)."""
    validate(params)
    return scratch_pits.draw_pits(params)


@dataclass(frozen=True)
class ScratchMap:
    """A generated map.

    normal : (N, N, 3) uint16 or uint8 glTF normal-map codes, c = round((n + 1)/2 · (2^bits − 1)).
    height : (N, N) float32 heights in texels (≤ 0), or None when not requested.
    max_depth : the deepest pit's depth d in texels (0 without pits): the height range.
    """

    normal: np.ndarray
    height: np.ndarray | None
    max_depth: float


def encode_normal(px: np.ndarray, py: np.ndarray, bits: int) -> np.ndarray:
    """Unit normals (px, py, 1)/√(1 + px² + py²) as glTF codes (spec eq. (18) inverted).

    px, py : (...,) float64 tilts -> (..., 3) uint16 (bits = 16) or uint8 (bits = 8).
    """
    inv = 1.0 / np.sqrt(1.0 + px * px + py * py)
    n = np.stack([px * inv, py * inv, inv], axis=-1)
    top = float(2**bits - 1)
    return np.rint((n + 1.0) * 0.5 * top).astype(np.uint16 if bits == 16 else np.uint8)


def surface(params: ScratchParams, pits: Pits | None = None):
    """Float64 height (N, N) in texels, unit normals (N, N, 3) and winner codes (N, N) uint32.

    For analysis and tests on small maps (three float64 images in memory); :func:`generate`
    is the memory-lean path for large maps.
    """
    pits = draw_pits(params) if pits is None else pits
    arrays = pits.arrays()
    size = params.size
    codes = scratch_raster.winners(size, arrays)
    height = np.empty((size, size))
    normal = np.empty((size, size, 3))
    for rows in _strips(size):
        h, px, py = scratch_raster.shade(size, arrays, codes, rows)
        inv = 1.0 / np.sqrt(1.0 + px * px + py * py)
        height[rows] = h
        normal[rows] = np.stack([px * inv, py * inv, inv], axis=-1)
    return height, normal, codes


def _strips(size: int):
    """Row slices of about STRIP_TEXELS texels: pass 2's temporaries stay in cache."""
    step = max(1, scratch_raster.STRIP_TEXELS // size)
    return [slice(start, min(size, start + step)) for start in range(0, size, step)]


def generate(params: ScratchParams, *, bits: int = 16, height: bool = False,
             progress: bool = False) -> ScratchMap:
    """Generate a scratch map.

    Parameters
    ----------
    params : see :func:`preset`; validated here.
    bits : 16 or 8, the normal map's code width.
    height : also return the float32 height field.
    progress : show a tqdm progress bar on stderr for maps that take more than a second.
    """
    if bits not in (8, 16):
        raise UsageError(f"bits must be 8 or 16, got {bits}")
    pits = draw_pits(params)
    arrays = pits.arrays()
    size = params.size
    bar = None
    if progress:
        from tqdm import tqdm

        # delay: only maps that take more than a second show a bar; disable=None: only on a
        # terminal. Units: pit-tile pairs of pass 1 (added by winners()), then rows of pass 2.
        bar = tqdm(total=size, desc="scratches", unit="step", delay=1.0, leave=False, disable=None)
    try:
        codes = scratch_raster.winners(size, arrays, bar)
        normal = np.empty((size, size, 3), np.uint16 if bits == 16 else np.uint8)
        heights = np.empty((size, size), np.float32) if height else None
        for rows in _strips(size):
            h, px, py = scratch_raster.shade(size, arrays, codes, rows)
            normal[rows] = encode_normal(px, py, bits)
            if heights is not None:
                heights[rows] = h
            if bar is not None:
                bar.update(rows.stop - rows.start)
    finally:
        if bar is not None:
            bar.close()
    max_depth = float(np.max(arrays.depth * arrays.b)) if len(arrays) else 0.0
    return ScratchMap(normal=normal, height=heights, max_depth=max_depth)
