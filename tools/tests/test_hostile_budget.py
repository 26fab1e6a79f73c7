"""Assets that ask for more memory than the per-asset budget: refused before the allocation, within a memory limit.

The budget is :data:`burnish.scene.confine.MAX_DECODED_BYTES` (1 GiB, spec §4.9). Each test
loads a hostile asset in a fresh interpreter whose address space is limited to
:data:`LIMIT` (the budget plus the interpreter, numpy and OpenImageIO), so an allocation the
budget did not stop would end in ``MemoryError`` or a kill, not in the clean one-line refusal
the test expects. Sparse files stand in for huge buffers (they take no disk space).
"""

from __future__ import annotations

import json
import os
import textwrap

import pytest

from burnish.scene.confine import MAX_DECODED_BYTES

from . import hostile_assets as h

# The budget plus 512 MiB for the interpreter with numpy and OpenImageIO (a glTF load peaks at
# about 200 MB of address space without the asset's data, VmPeak measured on this machine).
LIMIT = MAX_DECODED_BYTES + (512 << 20)

LOAD = textwrap.dedent("""
    import sys
    from burnish.scene.errors import SceneError
    from burnish.scene.gltf import load
    try:
        scene = load(sys.argv[1] if len(sys.argv) > 1 else "scene.gltf")
    except SceneError as error:
        print("REFUSED", error)
    else:
        print("LOADED", len(scene.instances))
""")


def _load(folder) -> str:
    result = h.run_python(LOAD, cwd=folder, limit=LIMIT)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "Traceback" not in result.stderr, result.stderr[-3000:]
    return result.stdout.strip()


def _sparse(path, size: int, head: bytes = b"") -> None:
    with open(path, "wb") as stream:
        stream.write(head)
        stream.truncate(size)


def test_buffer_of_2_to_the_40_bytes_is_refused_before_reading(tmp_path):
    """A 1 TiB (sparse) buffer file with byteLength 2^40: the budget refuses it at /buffers/0/byteLength, unread."""
    _sparse(tmp_path / "tri.bin", 1 << 40, h.triangle_bin())
    h.write_gltf(tmp_path, h.gltf_triangle(byte_length=1 << 40))
    out = _load(tmp_path)
    assert out.startswith("REFUSED") and "/buffers/0/byteLength" in out and "per-asset budget" in out, out


def test_3_gib_file_with_byte_length_480_reads_480_bytes(tmp_path):
    """A 3 GiB (sparse) file behind byteLength 480: only byteLength bytes are read, so it loads within the limit."""
    _sparse(tmp_path / "tri.bin", 3 << 30, h.triangle_bin() + bytes(480 - 72))
    h.write_gltf(tmp_path, h.gltf_triangle(byte_length=480))
    assert _load(tmp_path) == "LOADED 1"


def test_zero_filled_accessors_share_one_budget(tmp_path):
    """16 primitives with 2^24-element zero-filled accessors (5 KB of JSON, 6 GiB if allocated): refused at the budget.

    Each accessor alone is within the per-accessor cap of 2^24 elements; the per-asset
    budget stops the third one (3 × 2^24 × 3 × (4 + 4) bytes > 1 GiB).
    """
    count = (1 << 24) - 1          # the cap, less one so that the triangles come out whole
    document = h.gltf_triangle()
    document["accessors"] += [{"componentType": 5126, "count": count, "type": "VEC3"} for _ in range(32)]
    document["meshes"][0]["primitives"] = [{"attributes": {"POSITION": 2 + 2 * n, "NORMAL": 3 + 2 * n}}
                                           for n in range(16)]
    h.write_gltf(tmp_path, document, bin_data=h.triangle_bin())
    assert len(json.dumps(document)) < 5000
    out = _load(tmp_path)
    assert out.startswith("REFUSED") and "/accessors/" in out and "per-asset budget" in out, out


def test_many_accessors_on_one_buffer_view_share_the_budget(tmp_path):
    """2000 accessors decoding the same 600 KB view (2.4 GB decoded in all): refused at the budget, not allocated."""
    elements = 50_001
    data = bytes(elements * 12)
    (tmp_path / "big.bin").write_bytes(data)
    document = h.gltf_triangle()
    document["buffers"].append({"uri": "big.bin", "byteLength": len(data)})
    document["bufferViews"].append({"buffer": 1, "byteLength": len(data)})
    document["accessors"] += [{"bufferView": 2, "componentType": 5126, "count": elements, "type": "VEC3",
                               "min": [0, 0, 0], "max": [0, 0, 0]} for _ in range(2000)]
    document["meshes"][0]["primitives"] = [{"attributes": {"POSITION": 2 + n}} for n in range(2000)]
    h.write_gltf(tmp_path, document, bin_data=h.triangle_bin())
    out = _load(tmp_path)
    assert out.startswith("REFUSED") and "per-asset budget" in out, out


def test_image_pixels_are_charged_from_the_header_before_decoding(tmp_path):
    """A 64 × 64 RGB PNG (12 KiB of pixels) against a budget with 10 KiB left: refused, nothing charged or decoded.

    (A 16384² header with no pixel data behind it never gets this far: OpenImageIO itself
    refuses "a 1024 MB image from a 69 byte file", see the USD test below.)
    """
    from burnish.scene.confine import Budget
    from burnish.scene.images import ImageError, decode_file

    path = tmp_path / "small.png"
    path.write_bytes(h.png(64, 64, 3))
    budget = Budget(limit=10 << 10)
    with pytest.raises(ImageError, match=r"does not fit: the 64 × 64 image needs 12288 bytes"):
        decode_file(path, budget)
    assert budget.used == 0
    assert decode_file(path, Budget(limit=12288)).shape == (64, 64, 3)   # exactly the pixels: fits


def test_usd_texture_with_a_huge_header_is_refused_cleanly(tmp_path):
    """A 16384² RGBA texture header in a 69-byte file, through the USD loader: one clean refusal, no allocation."""
    (tmp_path / "huge.png").write_bytes(h.png(16384, 16384, 4, pixels=False))
    (tmp_path / "scene.usda").write_text(h.usda_stage("huge.png"))
    code = LOAD.replace("burnish.scene.gltf", "burnish.scene.usd")
    result = h.run_python(code.replace('"scene.gltf"', '"scene.usda"'), cwd=tmp_path)
    assert result.returncode == 0 and "Traceback" not in result.stderr, result.stderr[-3000:]
    assert result.stdout.startswith("REFUSED") and "@huge.png@" in result.stdout, result.stdout


def test_dev_zero_as_the_asset_itself_is_refused(tmp_path):
    """``burnish validate``'s loader on /dev/zero named as the .gltf: refused as not a regular file, not read."""
    from burnish.scene.errors import SceneError
    from burnish.scene.gltf import load

    link = tmp_path / "zero.gltf"
    os.symlink("/dev/zero", link)
    with pytest.raises(SceneError, match="not a regular file"):
        load(link)
