"""Numbers an asset may hold and still render: the bounds both scene loaders enforce.

Every value here is finite once the JSON is read; what remains dangerous is a product of
finite values that overflows or vanishes in the renderers (float64 in the reference, float32 in
the GL viewer): node scales multiplied down a hierarchy, a light or camera whose node has no
scale (no direction to normalize), a light intensity near float32's largest value, an angle so
large that float32 cannot reduce it. The spec's implementation notes (§4.8) state these rules.

- World transforms: every entry finite and within ±:data:`MAX_WORLD`, every world-space vertex
  within ±:data:`MAX_WORLD` (refused otherwise).
- Mesh instances whose world transform squashes an axis below :data:`MIN_AXIS_SCALE` are not
  drawn (a warning): a zero scale is how assets hide a node, and the surface has no area.
- Cameras and lights need each axis of their world transform at least :data:`MIN_AXIS_SCALE`
  long (refused otherwise): their direction and frame come from it.
- Light intensities, emissive strength: at most :data:`MAX_INTENSITY` (refused otherwise).
- Angles (the extension's ``rotation``, ``anisotropyRotation``, KHR_texture_transform's
  ``rotation``): reduced to [−π, π] in float64 (``math.remainder``) before any renderer sees them.
"""

from __future__ import annotations

import math

import numpy as np

#: Largest world coordinate or transform entry, metres. Squared lengths (1e24) and products with
#: light intensities (≤ 1e10) stay far below float32's 3.4e38; no real scene is a billion km wide.
MAX_WORLD = 1e12
#: Smallest scale of a world axis: below it the inverse transpose used for normals (entries up to
#: 1e9) times a float32 normal still fits float32, and a direction can still be normalized.
MIN_AXIS_SCALE = 1e-9
#: Largest light intensity (lux or candela) and emissive strength: 10⁵ × the Sun's illuminance at
#: noon (1.2e5 lux). With BRDF peaks ≤ 1e5 the product stays below float32's range by 1e18.
MAX_INTENSITY = 1e10


def world_problem(world: np.ndarray) -> str | None:
    """Why a 4×4 world transform cannot be used, or None."""
    if not np.all(np.isfinite(world)):
        return "its world transform is not finite (the node scales multiply to an overflow)"
    largest = float(np.max(np.abs(world)))
    if largest > MAX_WORLD:
        return (f"its world transform has an entry of {largest:.3g} (allowed: ±{MAX_WORLD:.0e}; "
                "the scales and translations down the node hierarchy multiply to it)")
    return None


def axis_scales(world: np.ndarray) -> np.ndarray:
    """Singular values of the world transform's 3×3 part: how much it stretches each axis."""
    return np.linalg.svd(np.asarray(world, np.float64)[:3, :3], compute_uv=False)


def squashed(world: np.ndarray) -> bool:
    """True when the transform flattens some axis below MIN_AXIS_SCALE (zero scale included)."""
    return float(axis_scales(world)[-1]) < MIN_AXIS_SCALE


def frame_problem(world: np.ndarray, what: str) -> str | None:
    """Why a camera's or light's world transform gives it no frame, or None."""
    lengths = np.linalg.norm(np.asarray(world, np.float64)[:3, :3], axis=0)
    if float(lengths.min()) < MIN_AXIS_SCALE or squashed(world):
        return (f"a {what} node needs a non-zero scale on every axis (its world scale is "
                f"{float(axis_scales(world)[-1]):.3g}, allowed: ≥ {MIN_AXIS_SCALE:g}): its direction comes "
                "from the node's axes")
    return None


def reach_problem(positions: np.ndarray, world: np.ndarray) -> str | None:
    """Why a primitive placed by ``world`` reaches too far, or None."""
    if not len(positions):
        return None
    extent = float(np.max(np.abs(positions.astype(np.float64))))
    reach = extent * float(axis_scales(world)[0]) + float(np.max(np.abs(world[:3, 3])))
    if not reach <= MAX_WORLD:
        return f"its vertices reach {reach:.3g} m from the origin in world space (allowed: ±{MAX_WORLD:.0e})"
    return None


def reduce_angle(radians: float) -> float:
    """An angle in [−π, π] with the same sine and cosine, reduced exactly in float64."""
    return math.remainder(radians, 2.0 * math.pi)
