"""A small, deterministic PNG writer and reader for 8/16-bit gray, gray+alpha, RGB and RGBA.

Pillow cannot write 16-bit RGB and OpenImageIO is an optional dependency, so the scratch-map
generator writes its PNGs with this module (numpy and zlib only). The writer is deterministic:
the same pixels, compression level and filter give the same bytes with the same zlib build (a
different zlib, e.g. zlib-ng, may compress the same scanlines to different but equally valid
bytes; the decoded pixels are identical). No colour chunks are written: scratch maps are linear
data, decoded like glTF ``normalTexture`` (spec eq. (18)).

Format reference: PNG (Third Edition), W3C Recommendation, §7 (filtering), §11 (chunks).

Examples
--------
>>> import numpy as np
>>> rgb = np.zeros((4, 4, 3), np.uint16)
>>> decode_png(encode_png(rgb)).dtype
dtype('uint16')
"""

from __future__ import annotations

import io
import os
import struct
import tempfile
import zlib
from pathlib import Path
from typing import BinaryIO

import numpy as np

SIGNATURE = b"\x89PNG\r\n\x1a\n"
# PNG §11.2.2 colour types, keyed by channel count (palette images are not supported).
COLOUR_TYPE = {1: 0, 2: 4, 3: 2, 4: 6}
CHANNELS = {ctype: channels for channels, ctype in COLOUR_TYPE.items()}
FILTERS = {"none": 0, "sub": 1, "up": 2, "average": 3, "paeth": 4}
# Rows filtered and compressed per step: bounds the writer's working memory (five filtered
# copies of this many rows) without changing the output, which does not depend on it.
STRIP_BYTES = 1 << 22
# Largest IDAT chunk written; any size is valid PNG, this keeps chunks a few MiB.
IDAT_BYTES = 1 << 21


class PNGError(ValueError):
    """A PNG stream that this reader does not accept, with the reason."""


def write_atomic(path: str | os.PathLike, data: bytes | None = None, *, writer=None) -> None:
    """Write a file atomically: a temporary file in the same folder, then ``os.replace``.

    A reader never sees a half-written file, and a failure leaves any previous file intact.

    Parameters
    ----------
    path : path of the file to create or replace.
    data : the bytes to write; or
    writer : a callable ``writer(file)`` that streams the content into a binary file object.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        # mkstemp makes the file private (0600); give it the mode a plain open() would.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        with os.fdopen(fd, "wb") as file:
            if writer is not None:
                writer(file)
            else:
                file.write(data)
            file.flush()
            os.fsync(file.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def write_png(path: str | os.PathLike, pixels: np.ndarray, *, compress_level: int = 6,
              filter: str = "adaptive") -> None:
    """Write ``pixels`` as a PNG file, atomically (see :func:`write_atomic`).

    Parameters
    ----------
    path : output file.
    pixels : (H, W) or (H, W, C) uint8 or uint16, C in 1..4 (gray, gray+alpha, RGB, RGBA).
        Row 0 is the top of the image.
    compress_level : zlib level 0..9.
    filter : ``"adaptive"`` (per row, the filter with the smallest sum of absolute filtered
        bytes, the heuristic of PNG §12.8) or one of ``none``, ``sub``, ``up``, ``average``,
        ``paeth`` for every row.
    """
    pixels = _check_pixels(pixels)
    write_atomic(path, writer=lambda file: _write_stream(file, pixels, compress_level, filter))


def encode_png(pixels: np.ndarray, *, compress_level: int = 6, filter: str = "adaptive") -> bytes:
    """The PNG file :func:`write_png` would write, as bytes."""
    buffer = io.BytesIO()
    _write_stream(buffer, _check_pixels(pixels), compress_level, filter)
    return buffer.getvalue()


def read_png(path: str | os.PathLike) -> np.ndarray:
    """Read a non-interlaced 8/16-bit gray, gray+alpha, RGB or RGBA PNG.

    Returns
    -------
    (H, W) uint8/uint16 for gray images, (H, W, C) otherwise; row 0 is the top.
    """
    return decode_png(Path(path).read_bytes())


def decode_png(data: bytes) -> np.ndarray:
    """Decode PNG bytes; see :func:`read_png`. Raises :class:`PNGError` on anything unsupported."""
    if not data.startswith(SIGNATURE):
        raise PNGError("not a PNG file (bad signature)")
    pos, header, idat = len(SIGNATURE), None, []
    while True:
        if pos + 8 > len(data):
            raise PNGError("truncated PNG: no IEND chunk")
        length, ctype = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        crc = data[pos + 8 + length:pos + 12 + length]
        if len(body) != length or len(crc) != 4:
            raise PNGError(f"truncated PNG: chunk {ctype!r} is cut short")
        if struct.unpack(">I", crc)[0] != zlib.crc32(ctype + body):
            raise PNGError(f"corrupt PNG: CRC mismatch in chunk {ctype!r}")
        pos += 12 + length
        if ctype == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif ctype == b"IDAT":
            idat.append(body)
        elif ctype == b"IEND":
            break
        elif not ctype[0:1].islower():  # critical chunk we do not know (PNG §5.4)
            raise PNGError(f"unsupported critical chunk {ctype!r}")
    if header is None:
        raise PNGError("corrupt PNG: no IHDR chunk")
    width, height, bits, colour, compression, filter_method, interlace = header
    if colour not in CHANNELS:
        raise PNGError(f"unsupported colour type {colour} (palette images are not supported)")
    if bits not in (8, 16):
        raise PNGError(f"unsupported bit depth {bits} (8 and 16 are supported)")
    if compression != 0 or filter_method != 0:
        raise PNGError("unsupported compression or filter method")
    if interlace != 0:
        raise PNGError("interlaced PNGs are not supported")
    channels = CHANNELS[colour]
    bpp = channels * bits // 8
    try:
        raw = zlib.decompress(b"".join(idat))
    except zlib.error as error:
        raise PNGError(f"corrupt PNG image data: {error}") from None
    row_bytes = width * bpp
    if len(raw) != height * (row_bytes + 1):
        raise PNGError("corrupt PNG: image data has the wrong length")
    rows = np.frombuffer(raw, np.uint8).reshape(height, row_bytes + 1)
    recon = _unfilter(rows[:, 0], rows[:, 1:].reshape(height, width, bpp))
    dtype = np.dtype(">u2") if bits == 16 else np.dtype(np.uint8)
    pixels = recon.reshape(height, -1).view(dtype).astype(dtype.newbyteorder("="))
    shape = (height, width) if channels == 1 else (height, width, channels)
    return pixels.reshape(shape)


def _check_pixels(pixels: np.ndarray) -> np.ndarray:
    pixels = np.asarray(pixels)
    if pixels.dtype not in (np.uint8, np.uint16):
        raise ValueError(f"PNG pixels must be uint8 or uint16, got {pixels.dtype}")
    if pixels.ndim == 2:
        pixels = pixels[:, :, None]
    if pixels.ndim != 3 or pixels.shape[2] not in COLOUR_TYPE:
        raise ValueError(f"PNG pixels must be (H, W) or (H, W, C) with C in 1..4, got {pixels.shape}")
    if pixels.shape[0] < 1 or pixels.shape[1] < 1 or max(pixels.shape[:2]) >= 2**31:
        raise ValueError(f"PNG size must be 1 .. 2**31 - 1 per side, got {pixels.shape[:2]}")
    return pixels


def _chunk(file: BinaryIO, ctype: bytes, body: bytes) -> None:
    file.write(struct.pack(">I", len(body)) + ctype + body)
    file.write(struct.pack(">I", zlib.crc32(ctype + body)))


def _write_stream(file: BinaryIO, pixels: np.ndarray, compress_level: int, filter: str) -> None:
    if filter != "adaptive" and filter not in FILTERS:
        raise ValueError(f"unknown PNG filter {filter!r}; use adaptive or one of {sorted(FILTERS)}")
    height, width, channels = pixels.shape
    bits = pixels.dtype.itemsize * 8
    bpp = channels * pixels.dtype.itemsize
    file.write(SIGNATURE)
    _chunk(file, b"IHDR", struct.pack(">IIBBBBB", width, height, bits, COLOUR_TYPE[channels], 0, 0, 0))
    # PNG stores 16-bit samples big-endian (PNG §7.1).
    rows = pixels.astype(pixels.dtype.newbyteorder(">"), copy=False).reshape(height, width * channels)
    rows = rows.view(np.uint8).reshape(height, width * bpp)
    compressor = zlib.compressobj(compress_level)
    pending = b""
    strip = max(1, STRIP_BYTES // max(rows.shape[1], 1))
    prior = np.zeros(rows.shape[1], np.uint8)
    for start in range(0, height, strip):
        block = rows[start:start + strip]
        filtered = _filter_rows(block, prior, bpp, filter)
        prior = block[-1]
        pending += compressor.compress(filtered.tobytes())
        while len(pending) >= IDAT_BYTES:
            _chunk(file, b"IDAT", pending[:IDAT_BYTES])
            pending = pending[IDAT_BYTES:]
    pending += compressor.flush()
    for start in range(0, len(pending), IDAT_BYTES):
        _chunk(file, b"IDAT", pending[start:start + IDAT_BYTES])
    _chunk(file, b"IEND", b"")


def _filter_rows(block: np.ndarray, prior: np.ndarray, bpp: int, filter: str) -> np.ndarray:
    """Filter rows (PNG §7.3/§9): returns (n, 1 + row bytes) uint8 with the filter byte first."""
    x = block.astype(np.int16)
    b = np.concatenate([prior[None].astype(np.int16), x[:-1]])  # byte above
    a = np.zeros_like(x)
    a[:, bpp:] = x[:, :-bpp]                                     # byte to the left
    c = np.zeros_like(x)
    c[:, bpp:] = b[:, :-bpp]                                     # byte above-left
    candidates = {
        0: x,
        1: x - a,
        2: x - b,
        3: x - (a + b) // 2,
        4: x - _paeth(a, b, c),
    }
    if filter == "adaptive":
        # Sum of absolute values of the filtered bytes read as signed (PNG §12.8): a byte v
        # in 0..255 counts min(v, 256 − v). Ties go to the lower filter number.
        costs = []
        for k in range(5):
            v = candidates[k] & 0xFF
            candidates[k] = v
            costs.append(np.minimum(v, 256 - v).sum(axis=1, dtype=np.int64))
        choice = np.argmin(np.stack(costs), axis=0)
        filtered = np.empty(x.shape, np.uint8)
        for k in range(5):
            rows = choice == k
            filtered[rows] = candidates[k][rows]
    else:
        choice = np.full(len(block), FILTERS[filter])
        filtered = candidates[FILTERS[filter]].astype(np.uint8)
    return np.concatenate([choice.astype(np.uint8)[:, None], filtered], axis=1)


def _paeth(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Paeth predictor (PNG §9.4) on int16 arrays."""
    pa = np.abs(b - c)
    pb = np.abs(a - c)
    pc = np.abs(a + b - 2 * c)
    return np.where((pa <= pb) & (pa <= pc), a, np.where(pb <= pc, b, c))


def _unfilter(types: np.ndarray, filtered: np.ndarray) -> np.ndarray:
    """Undo the per-row filters: types (H,) uint8, filtered (H, W, bpp) uint8 -> uint8.

    Rows filtered with None/Sub/Up are reconstructed one vectorized row at a time; a run of
    Average/Paeth rows (each byte needs the reconstructed byte to its left) is reconstructed
    along anti-diagonals, so the number of numpy steps is rows + columns, not pixels.
    """
    height, width, bpp = filtered.shape
    if np.any(types > 4):
        raise PNGError(f"corrupt PNG: unknown filter type {int(types.max())}")
    recon = np.zeros((height + 1, width, bpp), np.uint8)   # row 0: the zero row above the image
    row = 0
    while row < height:
        kind = types[row]
        if kind in (3, 4):
            end = row
            while end < height and types[end] in (3, 4):
                end += 1
            recon[row + 1:end + 1] = _unfilter_diagonal(types[row:end], filtered[row:end], recon[row])
            row = end
            continue
        line = filtered[row]
        if kind == 0:
            recon[row + 1] = line
        elif kind == 1:
            recon[row + 1] = np.cumsum(line, axis=0, dtype=np.uint8)  # wraps modulo 256
        else:
            recon[row + 1] = line + recon[row]
        row += 1
    return recon[1:]


def _unfilter_diagonal(types: np.ndarray, filtered: np.ndarray, above: np.ndarray) -> np.ndarray:
    """Reconstruct rows of any filter types along anti-diagonals (see :func:`_unfilter`)."""
    height, width, bpp = filtered.shape
    # Padded with the row above (index 0) and a zero column on the left (index 0).
    out = np.zeros((height + 1, width + 1, bpp), np.int16)
    out[0, 1:] = above
    kinds = types.astype(np.int16)
    for k in range(height + width - 1):
        r = np.arange(max(0, k - width + 1), min(height - 1, k) + 1)
        x = k - r
        a = out[r + 1, x]
        b = out[r, x + 1]
        c = out[r, x]
        kind = kinds[r][:, None]
        pred = np.select(
            [kind == 1, kind == 2, kind == 3, kind == 4],
            [a, b, (a + b) // 2, _paeth(a, b, c)],
            0,
        )
        out[r + 1, x + 1] = (filtered[r, x].astype(np.int16) + pred) & 0xFF
    return out[1:, 1:].astype(np.uint8)
