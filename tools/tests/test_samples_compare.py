"""The samples' "is current" comparison (tools/samples/compare.py): CPU-level last-bit noise passes,
real changes fail, for each kind of file under samples/."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from burnish.tools.samples import build, compare

SAMPLES = build.SAMPLES_DIR


def differs(tmp_path, name: str, old: bytes, new: bytes) -> str | None:
    (tmp_path / "a").mkdir(exist_ok=True)
    (tmp_path / "b").mkdir(exist_ok=True)
    (tmp_path / "a" / name).write_bytes(old)
    (tmp_path / "b" / name).write_bytes(new)
    return compare.difference(tmp_path / "a" / name, tmp_path / "b" / name,
                              current_root=tmp_path / "a", fresh_root=tmp_path / "b")


def test_json_floats_within_the_stated_tolerance_pass_and_beyond_fail(tmp_path):
    base = {"nodes": [{"rotation": [0.0, 0.17, 0.0, 0.9836972454816771], "mesh": 3}]}
    last_digit = json.loads(json.dumps(base))
    last_digit["nodes"][0]["rotation"][3] = 0.9836972454816769          # the twins' 2-ulp difference
    assert differs(tmp_path, "x.gltf", json.dumps(base).encode(), json.dumps(last_digit).encode()) is None
    moved = json.loads(json.dumps(base))
    moved["nodes"][0]["rotation"][3] *= 1 + 10 * compare.RTOL_FLOAT64
    assert "/nodes/0/rotation/3" in differs(tmp_path, "x.gltf", json.dumps(base).encode(), json.dumps(moved).encode())
    integer = json.loads(json.dumps(base))
    integer["nodes"][0]["mesh"] = 4                                       # integers are exact
    assert "/nodes/0/mesh" in differs(tmp_path, "x.gltf", json.dumps(base).encode(), json.dumps(integer).encode())



def test_json_nan_equals_nan_and_not_a_number(tmp_path):
    """samples/invalid/nan-factor.gltf holds a NaN on purpose: the same NaN is no difference."""
    assert differs(tmp_path, "n.gltf", b'{"f": NaN, "s": 1}', b'{"f": NaN,  "s": 1}') is None
    assert "/f" in differs(tmp_path, "n.gltf", b'{"f": NaN}', b'{"f": 0.5}')

def test_usd_twin_orient_last_digit_passes_and_a_changed_value_fails(tmp_path):
    pytest.importorskip("pxr")
    from pxr import Gf, Usd, UsdGeom

    def twin(w: float, name: str = "Camera") -> bytes:
        stage = Usd.Stage.CreateInMemory()
        xform = UsdGeom.Xform.Define(stage, f"/World/{name}")
        xform.AddOrientOp(UsdGeom.XformOp.PrecisionDouble).Set(Gf.Quatd(w, 0.0, 0.17, 0.0))
        xform.AddScaleOp(UsdGeom.XformOp.PrecisionFloat).Set(Gf.Vec3f(0.1, 1.0, 1.0))
        return stage.GetRootLayer().ExportToString().encode()

    assert differs(tmp_path, "t.usda", twin(0.9836972454816771), twin(0.9836972454816769)) is None
    assert "line" in differs(tmp_path, "t.usda", twin(0.9836972454816771), twin(0.98369725))
    assert "line" in differs(tmp_path, "t.usda", twin(0.9836972454816771), twin(0.9836972454816771, "Cam"))


def test_buffer_floats_one_ulp_apart_pass_and_other_bytes_are_exact(tmp_path):
    document = {"buffers": [{"uri": "m.bin", "byteLength": 24}],
                "bufferViews": [{"buffer": 0, "byteLength": 12}, {"buffer": 0, "byteOffset": 12, "byteLength": 12}],
                "accessors": [{"bufferView": 0, "componentType": 5126, "count": 1, "type": "VEC3"},
                              {"bufferView": 1, "componentType": 5125, "count": 3, "type": "SCALAR"}]}
    for side in "ab":
        (tmp_path / side).mkdir()
        (tmp_path / side / "m.gltf").write_text(json.dumps(document))
    floats = np.array([0.3, -1.0, 2.5], np.float32)
    indices = np.array([0, 1, 2], np.uint32)
    old = floats.tobytes() + indices.tobytes()
    assert differs(tmp_path, "m.bin", old, np.nextafter(floats, np.float32(9)).tobytes() + indices.tobytes()) is None
    assert "float32" in differs(tmp_path, "m.bin", old, (floats * np.float32(1.001)).tobytes() + indices.tobytes())
    assert "not float data" in differs(tmp_path, "m.bin", old, floats.tobytes() + np.array([0, 2, 1], np.uint32).tobytes())


def test_png_compares_decoded_pixels_exactly(tmp_path):
    from burnish.png import encode_png

    pixels = (np.arange(48, dtype=np.uint16).reshape(4, 4, 3) * 1000)
    assert differs(tmp_path, "s.png", encode_png(pixels, compress_level=1), encode_png(pixels, compress_level=9)) is None
    changed = pixels.copy()
    changed[2, 1, 0] += 1
    assert "1 pixels" in differs(tmp_path, "s.png", encode_png(pixels), encode_png(changed))



def test_png_data_uri_in_gltf_compares_decoded_pixels(tmp_path):
    """An invalid sample's embedded map: other PNG bytes of the same pixels pass, one code fails."""
    import base64

    from burnish.png import encode_png

    def gltf(data: bytes) -> bytes:
        return json.dumps({"images": [{"uri": compare.PNG_DATA_URI + base64.b64encode(data).decode()}]}).encode()

    pixels = np.tile(np.arange(0, 250, 10, dtype=np.uint8), 12).reshape(20, 5, 3)
    changed = pixels.copy()
    changed[1, 4, 2] += 1
    fast, small = encode_png(pixels, compress_level=0), encode_png(pixels, compress_level=9)
    assert fast != small
    assert differs(tmp_path, "i.gltf", gltf(fast), gltf(small)) is None
    assert "/images/0/uri: embedded PNG: pixels differ (1 pixels)" == \
        differs(tmp_path, "i.gltf", gltf(encode_png(pixels)), gltf(encode_png(changed)))

def test_exr_half_pixels_one_ulp_apart_pass_and_larger_fail(tmp_path):
    pytest.importorskip("OpenImageIO")
    from burnish.exr import write_exr

    pixels = np.linspace(0.01, 40.0, 48, dtype=np.float32).reshape(4, 4, 3)
    nudged = np.nextafter(pixels.astype(np.float16), np.float16(100)).astype(np.float32)
    for name, data in (("a", pixels), ("b", nudged), ("c", pixels * 1.01)):
        (tmp_path / name).mkdir()
        write_exr(tmp_path / name / "e.exr", data, pixel_type="half")
    same = compare.difference(tmp_path / "a" / "e.exr", tmp_path / "b" / "e.exr",
                              current_root=tmp_path / "a", fresh_root=tmp_path / "b")
    assert same is None
    worse = compare.difference(tmp_path / "a" / "e.exr", tmp_path / "c" / "e.exr",
                               current_root=tmp_path / "a", fresh_root=tmp_path / "c")
    assert worse is not None and "ulps" in worse


def test_committed_twin_compared_with_itself_rewritten_is_current(tmp_path):
    """A committed twin and a byte-different copy of the same content (text instead of binary) agree."""
    pytest.importorskip("pxr")
    from pxr import Sdf

    twin = SAMPLES / "usd" / "fig13-ashikhmin-shirley-object.usdc"
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    shutil.copyfile(twin, tmp_path / "a" / "t.usdc")
    Sdf.Layer.OpenAsAnonymous(str(twin)).Export(str(tmp_path / "b" / "t.usdc"), args={"format": "usda"})
    assert compare.difference(tmp_path / "a" / "t.usdc", tmp_path / "b" / "t.usdc",
                              current_root=tmp_path / "a", fresh_root=tmp_path / "b") is None
