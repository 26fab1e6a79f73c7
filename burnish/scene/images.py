"""PNG and JPEG texture images decoded with OpenImageIO, keeping their stored values.

No colour conversion and no alpha premultiplication: an 8-bit PNG gives uint8, a 16-bit PNG
uint16, exactly as stored (the texture slot decides sRGB or linear; the scratch map is linear,
spec eq. (16)). OpenImageIO is imported when the first image is decoded. It reads only from
files, so embedded images (data URIs, buffer views) go through a temporary file.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
JPEG_SIGNATURE = b"\xff\xd8\xff"      # SOI marker followed by the first segment's marker
SUFFIXES = {"png": ".png", "jpeg": ".jpg"}
# Largest width or height accepted: the GL_MAX_TEXTURE_SIZE of current desktop GPUs and of
# llvmpipe. It also bounds the memory a hostile header can make the decoder allocate.
MAX_IMAGE_SIZE = 16384


class ImageError(ValueError):
    """An image that is not PNG or JPEG, too large, or does not decode; the message says which."""


def sniff(head: bytes) -> str | None:
    """``"png"``, ``"jpeg"`` or None from an image's first bytes (glTF allows only these two)."""
    if head.startswith(PNG_SIGNATURE):
        return "png"
    if head.startswith(JPEG_SIGNATURE):
        return "jpeg"
    return None


def decode_bytes(data: bytes, budget=None) -> np.ndarray:
    """Decode an embedded PNG or JPEG; see :func:`decode_file`."""
    kind = _check_kind(data[:len(PNG_SIGNATURE)])
    with tempfile.TemporaryDirectory(prefix="burnish-image-") as folder:
        path = Path(folder) / f"embedded{SUFFIXES[kind]}"
        path.write_bytes(data)
        return _decode(path, kind, budget)


def decode_file(path: Path, budget=None) -> np.ndarray:
    """Decode a PNG or JPEG file to ``(H, W, C)`` uint8 or uint16, row 0 the top, C in 1…4.

    Raises
    ------
    ImageError
        Not a PNG or JPEG (by its signature, whatever the file is called), larger than
        :data:`MAX_IMAGE_SIZE`, undecodable (truncated, corrupt), or its pixels do not fit ``budget``.

    ``path`` must have passed :func:`burnish.scene.confine.check_file`. ``budget`` (a
    :class:`~burnish.scene.confine.Budget`) is charged with the decoded size, read from the
    header, before the pixels are decoded; a file larger than what is left of it is refused unread.
    """
    try:
        with open(path, "rb") as stream:
            head = stream.read(len(PNG_SIGNATURE))
            size = os.fstat(stream.fileno()).st_size
    except OSError as error:
        raise ImageError(f"cannot read {path}: {error.strerror or error}") from None
    if budget is not None and size > budget.left:
        raise ImageError(f"is a {size}-byte file, more than the asset's remaining budget of {budget.left} bytes")
    return _decode(path, _check_kind(head), budget)


def _check_kind(head: bytes) -> str:
    kind = sniff(head)
    for name, signature in (("PNG", PNG_SIGNATURE), ("JPEG", JPEG_SIGNATURE)):
        if kind is None and head and signature.startswith(head):   # the start of a signature, then nothing
            raise ImageError(f"is a truncated or corrupt {name} image: it ends after {len(head)} bytes, "
                             f"inside the {len(signature)}-byte {name} signature")
    if kind is None:
        raise ImageError(f"is not a PNG or JPEG image (first bytes {head[:4].hex(' ')}; "
                         "allowed: image/png, image/jpeg)")
    return kind


def _decode(path: Path, kind: str, budget=None) -> np.ndarray:
    import OpenImageIO as oiio

    config = oiio.ImageSpec()
    # OpenImageIO premultiplies PNG alpha unless asked not to; glTF stores straight alpha.
    config.attribute("oiio:UnassociatedAlpha", 1)
    image = oiio.ImageInput.open(os.fspath(path), config)
    if image is None:
        raise ImageError(f"is a truncated or corrupt {kind.upper()} image ({first_line(oiio.geterror())})")
    try:
        spec = image.spec()
        if max(spec.width, spec.height) > MAX_IMAGE_SIZE or min(spec.width, spec.height) < 1:
            raise ImageError(f"is {spec.width} × {spec.height} pixels (allowed: 1 … {MAX_IMAGE_SIZE} "
                             "on each side)")
        if not 1 <= spec.nchannels <= 4:
            raise ImageError(f"has {spec.nchannels} channels (allowed: 1 … 4)")
        dtype = "uint16" if spec.format.basetype == oiio.UINT16 else "uint8"
        if budget is not None:
            from .confine import BudgetError

            try:
                budget.charge(spec.width * spec.height * spec.nchannels * (2 if dtype == "uint16" else 1),
                              f"the {spec.width} × {spec.height} image")
            except BudgetError as error:
                raise ImageError(f"does not fit: {error}") from None
        pixels = image.read_image(0, 0, 0, spec.nchannels, dtype)
        if pixels is None or image.has_error:
            raise ImageError(f"is a truncated or corrupt {kind.upper()} image ({first_line(image.geterror())})")
    finally:
        image.close()
        oiio.geterror()  # clear what libpng/libjpeg left behind, so it is not printed at exit
    return np.ascontiguousarray(pixels.reshape(spec.height, spec.width, spec.nchannels))


def first_line(text: str) -> str:
    """The first line of an OpenImageIO error (codecs append a line per library layer)."""
    return text.strip().splitlines()[0] if text.strip() else "unknown error"
