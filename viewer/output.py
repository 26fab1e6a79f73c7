"""Writing renders: linear EXR (float32) and display-referred PNG (sRGB, exposure, tone map).

PNG pipeline, per pixel: linear radiance × 2^exposure → tone map → sRGB encoding (IEC 61966-2-1)
→ 8 bits (round half to even). Tone maps:

- ``clamp``: min(max(x, 0), 1) per channel (no tone mapping).
- ``pbr-neutral``: the Khronos PBR Neutral tone mapper, implemented from its published
  specification (KhronosGroup/ToneMapping, PBR_Neutral/README.md, 2024): with F90 = 0.04,
  K_s = 0.8 − F90, K_d = 0.15, x = min(R, G, B), f = x − x²/(4 F90) if x ≤ 2 F90 else F90,
  p = max(c − f), p_n = 1 − (1 − K_s)²/(p + 1 − 2K_s), g = 1/(K_d (p − p_n) + 1);
  out = c − f where p ≤ K_s, else (c − f)(p_n/p) g + p_n (1 − g).

Files are written atomically: to a temporary name in the target folder, then renamed.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from burnish.errors import UsageError

TONEMAPS = ("clamp", "pbr-neutral")
FORMATS = (".png", ".exr")

# Khronos PBR Neutral constants (specification symbols).
PBR_NEUTRAL_F90 = 0.04
PBR_NEUTRAL_KS = 0.8 - PBR_NEUTRAL_F90
PBR_NEUTRAL_KD = 0.15


def pbr_neutral(rgb: np.ndarray) -> np.ndarray:
    """Khronos PBR Neutral, (..., 3) non-negative linear Rec. 709 → (..., 3) in [0, 1]."""
    c = np.maximum(np.asarray(rgb, dtype=np.float64), 0.0)
    x = c.min(axis=-1, keepdims=True)
    f = np.where(x <= 2.0 * PBR_NEUTRAL_F90, x - x * x / (4.0 * PBR_NEUTRAL_F90), PBR_NEUTRAL_F90)
    shifted = c - f
    p = shifted.max(axis=-1, keepdims=True)
    p_n = 1.0 - (1.0 - PBR_NEUTRAL_KS) ** 2 / (p + 1.0 - 2.0 * PBR_NEUTRAL_KS)
    g = 1.0 / (PBR_NEUTRAL_KD * (p - p_n) + 1.0)
    safe_p = np.where(p > 0.0, p, 1.0)
    compressed = shifted * (p_n / safe_p) * g + p_n * (1.0 - g)
    return np.where(p <= PBR_NEUTRAL_KS, shifted, compressed)


def srgb_encode(linear: np.ndarray) -> np.ndarray:
    """The sRGB transfer function (IEC 61966-2-1) on [0, 1] values."""
    x = np.clip(linear, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1.0 / 2.4) - 0.055)


def display_rgb(rgba: np.ndarray, exposure: float = 0.0, tonemap: str = "pbr-neutral") -> np.ndarray:
    """Linear (H, W, ≥3) → display-referred (H, W, 3) uint8, sRGB encoded."""
    if tonemap not in TONEMAPS:
        raise ValueError(f"tone map {tonemap!r} is not one of {TONEMAPS}")
    rgb = np.asarray(rgba, dtype=np.float64)[..., :3] * (2.0 ** exposure)
    rgb = np.where(np.isfinite(rgb), rgb, 0.0)  # never NaN in a PNG; tests check the EXR for NaN
    mapped = pbr_neutral(rgb) if tonemap == "pbr-neutral" else np.clip(rgb, 0.0, 1.0)
    return np.rint(srgb_encode(mapped) * 255.0).astype(np.uint8)


def write_exr(path: str | Path, rgba: np.ndarray) -> None:
    """Linear radiance and coverage (H, W, 4) as a float32 OpenEXR (zip compression), atomically."""
    from burnish.exr import write_exr as write

    write(path, rgba, error=UsageError)


def write_png(path: str | Path, rgba: np.ndarray, exposure: float = 0.0,
              tonemap: str = "pbr-neutral") -> None:
    """Display-referred 8-bit sRGB PNG (RGB; the background is whatever was rendered there)."""
    write_display_png(path, display_rgb(rgba, exposure, tonemap))


def write_display_png(path: str | Path, rgb8: np.ndarray) -> None:
    """An already display-referred (H, W, 3) uint8 image (a window screenshot) as PNG, atomically."""
    from burnish.png import write_png as write

    try:
        write(path, np.ascontiguousarray(rgb8, dtype=np.uint8))
    except OSError as error:
        raise UsageError(f"{path}: cannot write image: {error.strerror or error}") from None


def write_image(path: str | Path, rgba: np.ndarray, exposure: float = 0.0,
                tonemap: str = "pbr-neutral") -> None:
    """Write by extension: .exr (linear; exposure and tone map do not apply) or .png."""
    suffix = Path(path).suffix.lower()
    if suffix == ".exr":
        write_exr(path, rgba)
    elif suffix == ".png":
        write_png(path, rgba, exposure, tonemap)
    else:
        raise UsageError(f"{path}: output must end in .png or .exr")


def read_exr(path: str | Path) -> np.ndarray:
    """Read an image written by :func:`write_exr` back as (H, W, C) float32 (for tests and tools)."""
    import OpenImageIO as oiio

    buf = oiio.ImageBuf(str(path))
    if buf.has_error:
        raise UsageError(f"{path}: {buf.geterror()}")
    return np.asarray(buf.get_pixels(oiio.FLOAT), dtype=np.float32)
