"""PNG files of linear data (scratch maps, coverage masks, previews) written and read with OpenImageIO.

8- or 16-bit grey, grey+alpha, RGB or RGBA, stored as given: no colour conversion, no alpha
premultiplication, and no colour chunks (no sRGB, gAMA, cHRM or iCCP), since scratch maps are
linear data decoded like glTF ``normalTexture`` (spec eq. (18)). Reading goes through the scene
loader's decoder (:mod:`burnish.scene.images`), so a map reads back here as the renderers see it.
Compare PNGs by their decoded pixels, not their bytes: another libpng or zlib build may compress
the same pixels differently. OpenImageIO is imported when the first PNG is written.

Examples
--------
>>> import numpy as np
>>> rgb = np.zeros((4, 4, 3), np.uint16)
>>> decode_png(encode_png(rgb)).dtype
dtype('uint16')
"""

from __future__ import annotations

import errno
import os
import tempfile
from pathlib import Path

import numpy as np

from burnish.outputs import give_default_mode, replace_from_temporary
from burnish.scene.images import PNG_SIGNATURE, ImageError, decode_bytes, decode_file, sniff

#: What reading raises for a file that is not a PNG this module can read (a ValueError).
PNGError = ImageError
#: The type OpenImageIO writes for each pixel dtype.
PIXEL_TYPES = {np.dtype(np.uint8): "uint8", np.dtype(np.uint16): "uint16"}


def write_png(path: str | os.PathLike, pixels: np.ndarray, *, compress_level: int = 6) -> None:
    """Write ``pixels`` as a PNG file, atomically (a temporary file beside it, then a rename).

    Parameters
    ----------
    path : output file (its folder must exist).
    pixels : (H, W) or (H, W, C) uint8 or uint16, C in 1..4 (grey, grey+alpha, RGB, RGBA);
        row 0 is the top of the image.
    compress_level : zlib level 0..9.

    Raises ``OSError`` (``filename`` the PNG, ``strerror`` OpenImageIO's reason) when writing
    fails; the file that was there before is left as it was.
    """
    import OpenImageIO as oiio

    pixels = _check_pixels(pixels)
    height, width, channels = pixels.shape
    spec = oiio.ImageSpec(width, height, channels, PIXEL_TYPES[pixels.dtype])
    if channels in (2, 4):
        spec.alpha_channel = channels - 1
    spec.attribute("png:compressionLevel", int(compress_level))
    # "Raw": data, not colour. Any other colour space makes OpenImageIO add sRGB, gAMA and cHRM
    # chunks (its default, sRGB) or a gAMA chunk (linear spaces), which readers may act on.
    spec.attribute("oiio:ColorSpace", "Raw")
    # Straight alpha in, straight alpha out (OpenImageIO would otherwise un-premultiply).
    spec.attribute("oiio:UnassociatedAlpha", 1)
    with replace_from_temporary(path) as temporary:
        out = oiio.ImageOutput.create("png")
        if out is None or not out.open(os.fspath(temporary), spec):
            raise OSError(errno.EIO, oiio.geterror() or "OpenImageIO cannot open it for writing", os.fspath(path))
        ok = out.write_image(pixels)
        message = "" if ok else out.geterror()
        out.close()
        if not ok:   # errno, strerror, filename: what commands put in their messages
            raise OSError(errno.EIO, message or "OpenImageIO cannot write it", os.fspath(path))
        give_default_mode(temporary)


def encode_png(pixels: np.ndarray, *, compress_level: int = 6) -> bytes:
    """The PNG file :func:`write_png` writes, as bytes (OpenImageIO writes only to files)."""
    with tempfile.TemporaryDirectory(prefix="burnish-png-") as folder:
        path = Path(folder) / "image.png"
        write_png(path, pixels, compress_level=compress_level)
        return path.read_bytes()


def read_png(path: str | os.PathLike) -> np.ndarray:
    """Read a PNG as stored: (H, W) uint8/uint16 for grey, (H, W, C) otherwise; row 0 the top.

    Raises :data:`PNGError` for a file that is not a PNG or does not decode.
    """
    path = Path(path)
    with open(path, "rb") as file:
        _require_png(file.read(len(PNG_SIGNATURE)))
    return _squeeze_grey(decode_file(path))


def decode_png(data: bytes) -> np.ndarray:
    """Decode PNG bytes; see :func:`read_png`."""
    _require_png(data[:len(PNG_SIGNATURE)])
    return _squeeze_grey(decode_bytes(data))


def _require_png(head: bytes) -> None:
    if sniff(head) == "jpeg":   # the scene decoder takes JPEG too; these callers want PNG only
        raise PNGError("is a JPEG image, not a PNG")


def _squeeze_grey(pixels: np.ndarray) -> np.ndarray:
    return pixels[:, :, 0] if pixels.shape[2] == 1 else pixels


def _check_pixels(pixels: np.ndarray) -> np.ndarray:
    pixels = np.asarray(pixels)
    if pixels.dtype not in PIXEL_TYPES:
        raise ValueError(f"PNG pixels must be uint8 or uint16, not {pixels.dtype}")
    if pixels.ndim == 2:
        pixels = pixels[:, :, None]
    if pixels.ndim != 3 or not 1 <= pixels.shape[2] <= 4 or 0 in pixels.shape:
        raise ValueError(f"PNG pixels must be (H, W) or (H, W, C) with C in 1..4 and H, W ≥ 1, "
                         f"not {pixels.shape}")
    return np.ascontiguousarray(pixels)

