"""burnish/png.py: PNGs of linear data through OpenImageIO — exact round trips for 8/16-bit
grey, grey+alpha, RGB and RGBA, no colour chunks, PNG-only reading, clear errors, atomic writes."""

from __future__ import annotations

import os
import struct

import numpy as np
import pytest

from burnish import png

#: Chunks that tell a reader to colour-manage the pixels (PNG Third Edition §11.3.2); a scratch
#: map is data, so none may be written.
COLOUR_CHUNKS = {b"sRGB", b"gAMA", b"cHRM", b"iCCP", b"cICP"}


def _image(rng, dtype, channels, shape=(9, 11)):
    """Random codes over the whole range; alpha (where there is one) mostly 0, 1 or 2, where
    premultiplying or un-premultiplying would change the colour codes."""
    top = np.iinfo(dtype).max
    pixels = rng.integers(0, top, shape + (channels,), dtype=dtype, endpoint=True)
    if channels in (2, 4):
        pixels[..., -1] = rng.integers(0, 2, shape, dtype=dtype, endpoint=True)
    return pixels[:, :, 0] if channels == 1 else pixels


def _chunk_types(data: bytes) -> list[bytes]:
    """The chunk types of a PNG file in order (only the 8-byte headers are read)."""
    types, position = [], len(png.PNG_SIGNATURE)
    while position < len(data):
        length, kind = struct.unpack(">I4s", data[position:position + 8])
        types.append(kind)
        position += 12 + length
    return types


@pytest.mark.parametrize("dtype", [np.uint8, np.uint16])
@pytest.mark.parametrize("channels", [1, 2, 3, 4])
def test_png_round_trip_keeps_every_code(dtype, channels):
    """What is written is read back code for code, dtype and shape included ((H, W) for grey)."""
    pixels = _image(np.random.default_rng(channels), dtype, channels)
    decoded = png.decode_png(png.encode_png(pixels))
    assert decoded.dtype == dtype and decoded.shape == pixels.shape
    np.testing.assert_array_equal(decoded, pixels)


@pytest.mark.parametrize("dtype, bits", [(np.uint8, 8), (np.uint16, 16)])
def test_png_has_no_colour_chunks_and_the_stored_bit_depth(dtype, bits):
    """IHDR says 8 or 16 bits as given; no sRGB/gAMA/cHRM/iCCP chunk (OpenImageIO writes sRGB,
    gAMA and cHRM unless told the pixels are raw data)."""
    data = png.encode_png(_image(np.random.default_rng(2), dtype, 3))
    types = _chunk_types(data)
    assert types[0] == b"IHDR" and types[-1] == b"IEND" and b"IDAT" in types
    assert not COLOUR_CHUNKS & set(types), types
    assert data[8 + 8 + 8] == bits      # IHDR data: width (4), height (4), then the bit depth


def test_png_compression_level_changes_bytes_not_pixels():
    """A ramp (compressible, unlike random codes): level 9 is smaller than stored (level 0)."""
    pixels = np.repeat(np.tile(np.arange(0, 66000, 2000, dtype=np.uint16), (40, 1))[:, :, None], 3, axis=2)
    fast, small = png.encode_png(pixels, compress_level=0), png.encode_png(pixels, compress_level=9)
    assert len(small) < len(fast)
    np.testing.assert_array_equal(png.decode_png(fast), png.decode_png(small))


def test_png_reader_rejects_jpeg_and_broken_files(tmp_path):
    data = png.encode_png(np.zeros((4, 4, 3), np.uint8))
    with pytest.raises(png.PNGError, match="JPEG"):
        png.decode_png(b"\xff\xd8\xff\xe0" + data[4:])
    with pytest.raises(png.PNGError, match="not a PNG or JPEG"):
        png.decode_png(b"GIF89a" + data[6:])
    with pytest.raises(png.PNGError, match="truncated or corrupt"):
        png.decode_png(data[:40])
    broken = tmp_path / "broken.png"
    broken.write_bytes(data[:40])
    with pytest.raises(png.PNGError, match="truncated or corrupt"):
        png.read_png(broken)


@pytest.mark.parametrize("pixels", [np.zeros((2, 2), np.float32), np.zeros((2, 2, 5), np.uint8),
                                    np.zeros((0, 3), np.uint8)])
def test_png_writer_rejects_bad_arrays(pixels):
    with pytest.raises(ValueError):
        png.encode_png(pixels)


def test_write_png_file_round_trip_and_mode(tmp_path):
    path = tmp_path / "x.png"
    pixels = _image(np.random.default_rng(6), np.uint16, 4)
    png.write_png(path, pixels)
    np.testing.assert_array_equal(png.read_png(path), pixels)
    umask = os.umask(0)
    os.umask(umask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~umask   # not mkstemp's private 0600


def test_write_png_is_atomic(tmp_path, png_disk_full):
    """A failure mid-write leaves the old file untouched and no temporary file behind."""
    path = tmp_path / "x.png"
    path.write_bytes(b"old")
    with pytest.raises(OSError, match="No space left"):
        png.write_png(path, np.zeros((2, 2), np.uint8))
    assert path.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["x.png"]
