"""Writing reference images: linear EXR, variance EXR, coverage PNG, metadata JSON, previews.

``write(result, folder, name)`` writes, each atomically (a temporary file in the same folder,
then a rename, so a reader never sees half a file):

- ``NAME.exr``: linear radiance, RGB float32 (ZIP compression);
- ``NAME.variance.exr``: the per-pixel variance of the Monte Carlo estimate, RGB float32
  (only for Monte Carlo renders);
- ``NAME.plain-variance.exr``: the variance a plain Monte Carlo estimate (independent samples,
  the same strategies) would have at the same samples per pixel, RGB float32 (only for Monte
  Carlo renders; ``conform check`` allows a candidate this much noise);
- ``NAME.coverage.png``: 8-bit grey, 0 background, 1 edge, 2 interior (the values of
  :data:`~.render.BACKGROUND`, :data:`~.render.EDGE`, :data:`~.render.INTERIOR`);
- ``NAME.json``: the metadata (options, sample counts, wall time, code hash).

OpenImageIO is imported when an EXR is written or read.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from burnish.outputs import write_atomic
from burnish.png import read_png, write_png

SUFFIXES = {"radiance": ".exr", "variance": ".variance.exr", "plain_variance": ".plain-variance.exr",
            "coverage": ".coverage.png", "metadata": ".json"}


def write(result, folder, name) -> dict:
    """Write a :class:`~.render.ReferenceImage` as NAME.exr, NAME.variance.exr, NAME.plain-variance.exr,
    NAME.coverage.png, NAME.json.

    Returns {"radiance": path, ...} of the files written.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"{folder}: no such folder")
    paths = {key: folder / f"{name}{suffix}" for key, suffix in SUFFIXES.items()}
    write_exr(paths["radiance"], result.radiance, {"burnish:kind": "radiance"})
    kinds = {"variance": "variance of the pixel estimate",
             "plain_variance": "variance of a plain Monte Carlo estimate at the same samples"}
    for key, kind in kinds.items():
        pixels = getattr(result, key)
        if pixels is not None:
            write_exr(paths[key], pixels, {"burnish:kind": kind})
        else:
            paths.pop(key)
            if (folder / f"{name}{SUFFIXES[key]}").exists():   # a stale one from a Monte Carlo run
                os.unlink(folder / f"{name}{SUFFIXES[key]}")
    write_png(paths["coverage"], np.ascontiguousarray(result.coverage, np.uint8))
    text = json.dumps(result.metadata, indent=1, sort_keys=True) + "\n"
    write_atomic(paths["metadata"], text.encode("utf-8"))
    return paths


def write_exr(path, pixels, attributes=None) -> None:
    """Write (H, W, C) pixels as a float32 EXR (R, G, B[, A]), atomically (burnish.exr)."""
    from burnish.exr import write_exr as write

    write(path, pixels, attributes=attributes)


def read_exr(path) -> np.ndarray:
    """Read an EXR as (H, W, C) float32 (for tests and the comparison)."""
    import OpenImageIO as oiio

    image = oiio.ImageInput.open(str(path))
    if image is None:
        raise OSError(f"{path}: cannot read: {oiio.geterror()}")
    try:
        spec = image.spec()
        pixels = image.read_image(0, 0, 0, spec.nchannels, "float")
    finally:
        image.close()
    return np.asarray(pixels, np.float32).reshape(spec.height, spec.width, spec.nchannels)


def read_coverage(path) -> np.ndarray:
    """The coverage classes (H, W) uint8 of a NAME.coverage.png."""
    return read_png(path)


def tone_map(radiance, exposure=1.0) -> np.ndarray:
    """A fixed preview operator: exposure, Reinhard x / (1 + x) per channel, sRGB encoding, 8 bits.

    radiance : (H, W, 3) linear; NaN shows as magenta so it cannot pass unnoticed.
    """
    x = np.asarray(radiance, dtype=np.float64) * exposure
    bad = ~np.all(np.isfinite(x), axis=-1)
    x = np.where(np.isfinite(x), np.maximum(x, 0.0), 0.0)
    y = x / (1.0 + x)
    encoded = np.where(y <= 0.0031308, 12.92 * y, 1.055 * y ** (1.0 / 2.4) - 0.055)
    out = np.clip(np.rint(encoded * 255.0), 0, 255).astype(np.uint8)
    out[bad] = (255, 0, 255)
    return out


def write_preview(path, radiance, exposure=1.0) -> Path:
    """Write the :func:`tone_map` of a radiance image as an 8-bit RGB PNG."""
    write_png(path, tone_map(radiance, exposure))
    return Path(path)
