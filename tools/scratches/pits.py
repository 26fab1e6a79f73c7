"""The random draw of the scratch-map generator: every pit's parameters, deterministically.

For each layer, in order, the generator draws all parameters up front from
``numpy.random.Generator(PCG64(seed).jumped(layer))``: one ``random((count, 6))`` array whose
row i holds pit i's (x, y, radius, stretch, orientation, depth) uniforms, mapped linearly onto
the layer's ranges. Adding pits to a layer keeps its earlier pits, and a layer's pits do not
depend on the other layers. Orientations are turned into (cos θ, sin θ) by :func:`sincos_deg`,
which uses basic IEEE arithmetic only, so the same seed gives the same bits on any machine.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from burnish.tools.scratches.params import ScratchParams
from burnish.tools.scratches.raster import PitArrays


def sincos_deg(degrees: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(sin, cos) of angles in degrees from +, ×, / only, so every machine gets the same bits.

    numpy's sin/cos may use different vendor libraries (SVML, libm) whose last bits differ;
    scratch maps must not. Range reduction to r ∈ [−45°, 45°] (exact in float64 for the angles
    used here), then Taylor series to x¹⁷/x¹⁶ (truncation < 5e-17 for |x| ≤ π/4).

    degrees : (n,) float64 -> two (n,) float64 arrays.
    """
    quarter = np.rint(np.asarray(degrees, np.float64) / 90.0)
    x = (degrees - 90.0 * quarter) * (math.pi / 180.0)
    x2 = x * x
    sin_r = np.zeros_like(x)
    cos_r = np.zeros_like(x)
    for k in range(8, -1, -1):          # Horner: Σ (−1)^k x^(2k+1)/(2k+1)!, Σ (−1)^k x^(2k)/(2k)!
        sin_r = sin_r * x2 + (-1) ** k / math.factorial(2 * k + 1)
        cos_r = cos_r * x2 + (-1) ** k / math.factorial(2 * k)
    sin_r = sin_r * x
    q = quarter.astype(np.int64) % 4     # sin(r + 90°q), cos(r + 90°q)
    sin = np.choose(q, [sin_r, cos_r, -sin_r, -cos_r])
    cos = np.choose(q, [cos_r, -sin_r, -cos_r, sin_r])
    return sin, cos


@dataclass(frozen=True)
class Pits:
    """The drawn pits: (n,) float64 arrays (texels; angles in degrees) and their layer index."""

    x: np.ndarray
    y: np.ndarray
    radius: np.ndarray
    stretch: np.ndarray
    angle: np.ndarray
    depth: np.ndarray
    layer: np.ndarray

    def arrays(self) -> PitArrays:
        sin, cos = sincos_deg(self.angle)
        return PitArrays(x=self.x, y=self.y, cos=cos, sin=sin, a=self.stretch * self.radius,
                         b=self.radius, depth=self.depth)


def draw_pits(params: ScratchParams) -> Pits:
    """Draw every pit's parameters, in the fixed order described in the module docstring.

    ``params`` must be valid (:func:`burnish.tools.scratches.generator.draw_pits` validates first).
    """
    columns = {name: [] for name in ("x", "y", "radius", "stretch", "angle", "depth", "layer")}
    for index, layer in enumerate(params.layers):
        rng = np.random.Generator(np.random.PCG64(params.seed).jumped(index))
        u = rng.random((layer.count, 6))

        def span(pair, column):
            return pair[0] + (pair[1] - pair[0]) * u[:, column]

        if layer.orientation == "random":
            angle = 180.0 * u[:, 4]           # a pit is symmetric under θ → θ + 180°
        else:
            angle = layer.angle + layer.spread * (2.0 * u[:, 4] - 1.0)
        values = {"x": params.size * u[:, 0], "y": params.size * u[:, 1],
                  "radius": span(layer.radius, 2), "stretch": span(layer.stretch, 3),
                  "angle": angle, "depth": span(layer.depth, 5),
                  "layer": np.full(layer.count, index, np.int16)}
        for name, value in values.items():
            columns[name].append(value)
    return Pits(**{name: np.concatenate(parts) if parts else np.zeros(0)
                   for name, parts in columns.items()})
