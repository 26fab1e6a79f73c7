"""The samples' scratch maps: made by the scratch generator, or by hand for the hard cases.

All are 16-bit linear PNG tangent-space normal maps (spec eq. (18); +X right, +Y up the image)
in ``samples/textures/``, each with a JSON sidecar saying how it was made. Generator maps carry
the generator's ``params`` (so ``burnish scratches --from NAME.json -o NAME.png`` makes the
same pixels, before any step listed under ``post``). Sizes are what the scenes need: 512² for
maps seen up close or over a whole object, 256² or less for tiled or coarse ones, 4² for
constant perturbations.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from burnish import __version__, png
from burnish.outputs import write_atomic
from burnish.tools.scratches import generator as scratches
from burnish.tools.scratches.files import NORMAL_ENCODING, pixels_sha256
from burnish.tools.scratches.generator import PitLayer, ScratchParams

BITS = 16
TOP = 2**BITS - 1
CONSTANT_SIZE = 4           # constant maps: a few texels, so any filter returns the constant
INVALID_MAP_DENSITY = 40000.0   # pits per 1024² texels: dense, so the valid cells are busy
MID = 32768                 # decodes to +1.5e-5 per channel: a zero-length normal


def encode(n: np.ndarray) -> np.ndarray:
    """Normals (..., 3), any length, as 16-bit codes c = round((n + 1)/2 · 65535) (eq. (18) inverted)."""
    return np.rint((np.clip(n, -1.0, 1.0) + 1.0) * 0.5 * TOP).astype(np.uint16)


def decode(codes: np.ndarray) -> np.ndarray:
    """Spec eq. (18): n = 2c/65535 − 1 per channel, float64."""
    return 2.0 * np.asarray(codes, np.float64) / TOP - 1.0


# Texels a conformant renderer must read as Δ = 0 (spec eq. (19): |n_s|² < 0.25 or n_s.z ≤ 0).
INVALID_TEXELS = {
    "zero-length": np.array([MID, MID, MID], np.uint16),      # n ≈ (1.5e-5, 1.5e-5, 1.5e-5)
    "black": np.array([0, 0, 0], np.uint16),                  # n = (−1, −1, −1): long enough, z < 0
    "below-horizon": encode(np.array([0.6, 0.0, -0.8])),     # unit, z < 0
    "too-short": encode(np.array([0.2, 0.2, 0.2])),          # |n|² = 0.12 < 0.25
}


@dataclass(frozen=True)
class TextureSpec:
    """One map: ``name`` (file stem), what it is, and how to make it."""

    name: str
    description: str
    params: ScratchParams | None = None       # generator maps
    post: str | None = None                   # a step after the generator, in words
    maker: str | None = None                  # hand-made maps: a function name in this module
    args: tuple = field(default_factory=tuple)
    bits: int = BITS                          # 16, or 8 for the re-quantized maps (issue 12 item 9)

    @property
    def file(self) -> str:
        return f"textures/{self.name}.png"

    def pixels(self) -> np.ndarray:
        if self.params is not None:
            normal = scratches.generate(self.params, bits=BITS).normal
            if self.post == "domes":
                normal = _domes(normal)
            return normal
        return globals()[self.maker](*self.args)

    def sidecar(self, pixels: np.ndarray) -> dict:
        record = {
            "description": self.description,
            "normal_map": {"file": Path(self.file).name, "bits": self.bits, "encoding": NORMAL_ENCODING,
                           "size": [int(pixels.shape[1]), int(pixels.shape[0])],
                           "pixels_sha256": pixels_sha256(pixels)},
            "made_by": f"burnish samples build (burnish {__version__}), tools/samples/textures.py",
        }
        if self.params is not None:
            record["generator"] = "burnish scratches"
            record["generator_version"] = scratches.GENERATOR_VERSION
            record["params"] = self.params.to_json()
            record["regenerate"] = f"burnish scratches --from {self.name}.json -o {self.name}.png"
        if self.post is not None:
            record["post"] = POST_STEPS[self.post]
        if self.maker is not None:
            record["maker"] = {"function": self.maker, "args": list(self.args)}
        return record


POST_STEPS = {"domes": "x and y negated (c → 65535 − c): the engraved pits become raised domes of the same shape"}


def _domes(normal: np.ndarray) -> np.ndarray:
    """Negate x and y exactly: n = 2c/65535 − 1, so c → 65535 − c maps n to −n."""
    out = normal.copy()
    out[..., :2] = TOP - out[..., :2]
    return out


def constant(magnitude: float, angle_degrees: float) -> np.ndarray:
    """A map whose every texel decodes to Δ = magnitude · (cos a, sin a) (a unit normal, eq. (19))."""
    a = math.radians(angle_degrees)
    dx, dy = magnitude * math.cos(a), magnitude * math.sin(a)
    n = np.array([dx, dy, math.sqrt(max(0.0, 1.0 - dx * dx - dy * dy))])
    return np.broadcast_to(encode(n), (CONSTANT_SIZE, CONSTANT_SIZE, 3)).copy()


def invalid_texels(size: int, cell: int, seed: int) -> np.ndarray:
    """Random scratches from the generator, with every other cell of a checkerboard made invalid.

    The invalid cells cycle through the kinds of :data:`INVALID_TEXELS`; a conformant renderer
    treats them as Δ = 0 (spec eq. (19)), i.e. like the unscratched surface.
    """
    params = scratches.preset("random", size=size, seed=seed, density=INVALID_MAP_DENSITY)
    normal = scratches.generate(params, bits=BITS).normal
    kinds = list(INVALID_TEXELS.values())
    cells = size // cell
    number = 0
    for i in range(cells):
        for j in range(cells):
            if (i + j) % 2:
                normal[i * cell:(i + 1) * cell, j * cell:(j + 1) * cell] = kinds[number % len(kinds)]
                number += 1
    return normal


def requantized_8bit(source: str) -> np.ndarray:
    """Another map of :data:`TEXTURES` re-quantized to 8 bits: c₈ = round((n + 1)/2 · 255) of its n.

    What nearly every real normal map is: the flat texel becomes (128, 128, 255), Δ ≈ 0.0055
    (spec §3.4), and a code step is 2/255 in n. Renderers must filter these as precisely as the
    16-bit original (spec §6.5): llvmpipe's UNORM8 filtering does not (DESIGN §9).
    """
    n = decode(TEXTURES[source].pixels())
    return np.rint((np.clip(n, -1.0, 1.0) + 1.0) * 0.5 * 255.0).astype(np.uint8)


BUMPS = ScratchParams(size=256, seed=2, preset=None,
                      layers=(PitLayer(count=12, radius=(20.0, 30.0), depth=(0.85, 1.0)),))

TEXTURES: dict[str, TextureSpec] = {spec.name: spec for spec in (
    TextureSpec("scratch-directional", "pits stretched within 30° ± 15° (Fig. 10d), 512², seed 7",
                params=scratches.preset("directional", size=512, seed=7)),
    TextureSpec("scratch-brushed", "long thin grooves along +x (image right), 512², seed 11",
                params=scratches.preset("brushed", size=512, seed=11)),
    TextureSpec("scratch-mixed", "brushed grooves, random scratches and a few pits, 512², seed 3",
                params=scratches.preset("mixed", size=512, seed=3)),
    TextureSpec("scratch-random", "pits stretched in random directions (Fig. 10c), 256², seed 5",
                params=scratches.preset("random", size=256, seed=5)),
    TextureSpec("bumps", "twelve large hemispherical domes (the illusory bumps of Fig. 5/9), 256², seed 2",
                params=BUMPS, post="domes"),
    TextureSpec("invalid-texels", "random scratches with every other 16-texel cell invalid (zero-length, "
                "black, below the horizon, too short): Δ = 0 there", maker="invalid_texels", args=(128, 16, 9)),
    TextureSpec("scratch-directional-8bit", "scratch-directional re-quantized to 8 bits (the usual normal-map "
                "depth)", maker="requantized_8bit", args=("scratch-directional",), bits=8),
    *(TextureSpec(f"delta-{round(m * 100):03d}-{a:03d}", f"constant Δ = {m:g} at {a}° (CCW from +x)",
                  maker="constant", args=(m, a))
      for m, a in ((0.2, 0), (0.4, 0), (0.6, 0), (0.4, 90), (0.4, 45), (0.8, 0), (0.7, 30))),
)}


def write(spec: TextureSpec, folder: Path) -> list[Path]:
    """Write ``textures/NAME.png`` and ``textures/NAME.json`` under ``folder``; returns both paths."""
    pixels = spec.pixels()
    image = folder / spec.file
    image.parent.mkdir(parents=True, exist_ok=True)
    png.write_png(image, pixels, compress_level=9)
    side = image.with_suffix(".json")
    write_atomic(side, (json.dumps(spec.sidecar(pixels), indent=2, sort_keys=True) + "\n").encode())
    return [image, side]
