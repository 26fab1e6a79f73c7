"""Tests of the glTF loader (``burnish.scene.gltf``) on hostile and malformed assets.

Each case breaks a clean asset (gltf_builder.quad_builder) one way at a time and checks the
one-line error, its file and JSON pointer; a seeded fuzz run checks that nothing but
:class:`SceneError` ever escapes. What a clean asset reads as: test_loader.py.
"""

from __future__ import annotations

import copy
import json
import struct

import numpy as np
import pytest

from burnish.scene.errors import SceneError
from burnish.scene.gltf import load
from burnish.scene.model import CLAMP_TO_EDGE

from .gltf_builder import BYTE, EXTENSION, constant_normal_map, quad, quad_builder


# Each case edits a clean quad asset (accessors 0–4: POSITION, NORMAL, TANGENT, TEXCOORD_0,
# indices; bufferViews 0–4 the same; buffer 0 = NAME.bin; image 0 = image0.png) and names
# the JSON pointer and a fragment of the message it must produce.

CASES = {}


def case(pointer: str, message: str):
    def register(function):
        CASES[function.__name__] = (function, pointer, message)
        return function
    return register


def edit_json(path, change):
    document = json.loads(path.read_text())
    change(document)
    path.write_text(json.dumps(document))


def set_buffer_uri(uri):
    return lambda path: edit_json(path, lambda d: d["buffers"][0].update(uri=uri))


def write_clean(tmp_path, builder=None):
    return (builder or quad_builder()).write_gltf(tmp_path / "x.gltf")


for name, uri, reason in [
    ("uri_dotdot", "../x.bin", "leaves the asset's folder (a '..' segment), which is refused"),
    ("uri_percent_dotdot", "%2E%2E/x.bin", "leaves the asset's folder (a '..' segment)"),
    ("uri_nested_dotdot", "sub/%2e%2e/../x.bin", "leaves the asset's folder (a '..' segment)"),
    ("uri_backslash_dotdot", "..%5Cx.bin", "leaves the asset's folder (a '..' segment)"),
    ("uri_absolute", "/etc/passwd", "is an absolute path, which is refused"),
    ("uri_percent_absolute", "%2Fetc%2Fpasswd", "is an absolute path"),
    ("uri_windows_drive", "C:/x.bin", "is an absolute path"),
    ("uri_file_scheme", "file:///etc/passwd", "uses the scheme 'file:', which is refused (allowed: data: URIs"),
    ("uri_http_scheme", "http://example.com/x.bin", "uses the scheme 'http:', which is refused"),
    ("uri_missing_file", "missing.bin", "uri 'missing.bin': file not found"),
    ("uri_bad_base64", "data:application/octet-stream;base64,@@@@", "does not hold valid base64"),
]:
    def make(tmp_path, uri=uri):
        path = write_clean(tmp_path)
        set_buffer_uri(uri)(path)
        return path
    make.__name__ = name
    case("/buffers/0/uri", reason)(make)


@case("/buffers/0/uri", "resolves outside the asset's folder through a symbolic link")
def uri_symlink_out(tmp_path):
    folder = tmp_path / "asset"
    folder.mkdir()
    path = write_clean(folder)
    (tmp_path / "outside.bin").write_bytes((folder / "x.bin").read_bytes())
    (folder / "link.bin").symlink_to(tmp_path / "outside.bin")
    set_buffer_uri("link.bin")(path)
    return path


@case("/images/0/uri", "uri '../image0.png' leaves the asset's folder")
def image_uri_dotdot(tmp_path):
    path = write_clean(tmp_path)
    edit_json(path, lambda d: d["images"][0].update(uri="../image0.png"))
    return path


@case("/images/0/uri", "uri 'image0.png': file not found")
def image_missing(tmp_path):
    path = write_clean(tmp_path)
    (tmp_path / "image0.png").unlink()
    return path


@case("/images/0", "image 0 is not a PNG or JPEG image (first bytes 68 65 6c 6c")
def image_not_png(tmp_path):
    path = write_clean(tmp_path)
    (tmp_path / "image0.png").write_bytes(b"hello, world")
    return path


@case("/images/0", "image 0 is a truncated or corrupt PNG image")
def image_truncated_png(tmp_path):
    path = write_clean(tmp_path)
    data = (tmp_path / "image0.png").read_bytes()
    (tmp_path / "image0.png").write_bytes(data[:len(data) // 2])
    return path


@case("/buffers/0/byteLength", "bytes declared but 'x.bin' holds 100 (truncated)")
def buffer_truncated(tmp_path):
    path = write_clean(tmp_path)
    (tmp_path / "x.bin").write_bytes((tmp_path / "x.bin").read_bytes()[:100])
    return path


@case("/bufferViews/1", "byteOffset 48 + byteLength 1048 = 1096 exceeds buffer 0 byteLength")
def buffer_view_past_buffer(tmp_path):
    path = write_clean(tmp_path)
    edit_json(path, lambda d: d["bufferViews"][1].update(byteLength=1048))
    return path


@case("/accessors/0", "byteOffset 0 + stride 12 × (count 100 − 1) + element size 12 = 1200 exceeds "
                      "bufferView 0 byteLength 48")
def accessor_count_out_of_range(tmp_path):
    path = write_clean(tmp_path)
    edit_json(path, lambda d: d["accessors"][0].update(count=100))
    return path


@case("/accessors/3", "byteOffset 8 + stride 8 × (count 4 − 1) + element size 8 = 40 exceeds bufferView 3 "
                      "byteLength 32")
def accessor_offset_out_of_range(tmp_path):
    path = write_clean(tmp_path)
    edit_json(path, lambda d: d["accessors"][3].update(byteOffset=8))
    return path


@case("/bufferViews/0/byteStride", "8 is less than the element size 12 of accessor 0 (elements would overlap)")
def stride_too_small(tmp_path):
    path = write_clean(tmp_path)
    edit_json(path, lambda d: d["bufferViews"][0].update(byteStride=8))
    return path


@case("/meshes/0/primitives/0/indices", "index 7 at position 2 of accessor 4 is not below the vertex count 4 "
                                        "(allowed: 0 … 3)")
def index_out_of_range(tmp_path):
    data = quad()
    data.indices = np.array([0, 3, 7, 0, 2, 1], np.uint32)
    return write_clean(tmp_path, quad_builder(data=data))


@case("/meshes/0/primitives/0/indices", "accessor 4 has 5 indices, not a multiple of 3 (mode 4, TRIANGLES)")
def index_count_not_triangles(tmp_path):
    data = quad()
    data.indices = np.array([0, 3, 2, 0, 2], np.uint32)
    return write_clean(tmp_path, quad_builder(data=data))


@case("/accessors/0", "POSITION element 2 is NaN (allowed: finite numbers; NaN or Inf cannot be rendered)")
def position_nan(tmp_path):
    data = quad()
    data.positions[2, 1] = np.nan
    builder = quad_builder(data=data)
    del builder.json["accessors"][0]["min"], builder.json["accessors"][0]["max"]   # JSON has no NaN
    return write_clean(tmp_path, builder)


@case("/accessors/0", "POSITION element 1 is infinite")
def position_inf(tmp_path):
    data = quad()
    data.positions[1, 0] = np.inf
    builder = quad_builder(data=data)
    del builder.json["accessors"][0]["min"], builder.json["accessors"][0]["max"]
    return write_clean(tmp_path, builder)


@case("/meshes/0/primitives/0/attributes/NORMAL", "accessor 1 has 3 elements but POSITION (accessor 0) has 4 "
                                                  "(every attribute of a primitive has the same count)")
def attribute_counts_differ(tmp_path):
    data = quad()
    data.normals = data.normals[:3]
    return write_clean(tmp_path, quad_builder(data=data))


@case("/accessors/0/type", '"VEC2" is not a type for POSITION (allowed: VEC3)')
def position_wrong_type(tmp_path):
    path = write_clean(tmp_path)
    edit_json(path, lambda d: d["accessors"][0].update(type="VEC2"))
    return path


@case("/accessors/0/normalized", "true is not allowed with componentType 5126 (FLOAT)")
def normalized_float(tmp_path):
    path = write_clean(tmp_path)
    edit_json(path, lambda d: d["accessors"][0].update(normalized=True))
    return path


@case("/accessors/0/componentType", "9999 is not one of the allowed values (allowed: 5120 (BYTE)")
def unknown_component_type(tmp_path):
    path = write_clean(tmp_path)
    edit_json(path, lambda d: d["accessors"][0].update(componentType=9999))
    return path


@case("/accessors/0/sparse/indices", "index 9 is not below the accessor count 4")
def sparse_index_out_of_range(tmp_path):
    builder = quad_builder()
    builder.json["accessors"][0]["sparse"] = {
        "count": 1,
        "indices": {"bufferView": builder.buffer_view(np.array([9], "<u4").tobytes()), "componentType": 5125},
        "values": {"bufferView": builder.buffer_view(np.zeros(3, "<f4").tobytes())},
    }
    return write_clean(tmp_path, builder)


@case("/accessors/0/count", "16777217 elements without a bufferView is more than this loader allocates")
def zero_filled_accessor_too_large(tmp_path):
    path = write_clean(tmp_path)
    edit_json(path, lambda d: d["accessors"][0].update(count=(1 << 24) + 1) or d["accessors"][0].pop("bufferView"))
    return path


@case("/meshes/0/primitives/0/attributes", f"missing TANGENT (material 0 uses {EXTENSION}, which needs NORMAL "
                                           "and TANGENT; `burnish tangents")
def scratched_without_tangent(tmp_path):
    data = quad()
    data.tangents = None
    return write_clean(tmp_path, quad_builder(material={"scratched": {}}, data=data))


@case("/extensionsRequired/0", f"{EXTENSION} must not be required")
def scratched_required(tmp_path):
    builder = quad_builder(material={"scratched": {}})
    builder.use_extension(EXTENSION, required=True)
    return write_clean(tmp_path, builder)


@case("/extensionsRequired/0", 'extension "KHR_draco_mesh_compression" is required but not supported '
                               "(supported: EXT_materials_scratched_anisotropy, KHR_lights_punctual")
def unsupported_required_extension(tmp_path):
    builder = quad_builder()
    builder.use_extension("KHR_draco_mesh_compression", required=True)
    return write_clean(tmp_path, builder)


@case(f"/materials/0/extensions/{EXTENSION}/exponents/1", "-3 is below 0")
def scratched_schema_error(tmp_path):
    return write_clean(tmp_path, quad_builder(material={"scratched": {"exponents": [10, -3]}}))


@case("/nodes/0/translation/0", "NaN is not a finite number")
def json_nan(tmp_path):
    builder = quad_builder()
    builder.json["nodes"][0]["translation"] = [float("nan"), 0, 0]
    return write_clean(tmp_path, builder)


@case("", "invalid JSON: Expecting ',' delimiter")
def json_syntax(tmp_path):
    path = write_clean(tmp_path)
    path.write_text(path.read_text().replace(",", " ", 1))
    return path


@case("/meshes/0/primitives/0/material", "5 is not a material index (the asset has 1 material; allowed: 0 … 0)")
def material_index_out_of_range(tmp_path):
    path = write_clean(tmp_path)
    edit_json(path, lambda d: d["meshes"][0]["primitives"][0].update(material=5))
    return path


@case("/nodes/0/mesh", "3 is not a mesh index (the asset has 1 mesh; allowed: 0 … 0)")
def mesh_index_out_of_range(tmp_path):
    path = write_clean(tmp_path)
    edit_json(path, lambda d: d["nodes"][0].update(mesh=3))
    return path


@case("/accessors/1", '"NORMAL" is not an object')
def accessor_not_an_object(tmp_path):
    path = write_clean(tmp_path)
    edit_json(path, lambda d: d["accessors"].__setitem__(1, "NORMAL"))
    return path


@case("/nodes/2/children/0", "node 0 is already a child of node 1 (a node has at most one parent)")
def node_two_parents(tmp_path):
    path = write_clean(tmp_path)
    edit_json(path, lambda d: d["nodes"].extend([{"children": [0]}, {"children": [0]}]))
    return path


@case("/nodes/0/children/0", "node 0 lists itself as a child")
def node_own_child(tmp_path):
    path = write_clean(tmp_path)
    edit_json(path, lambda d: d["nodes"][0].update(children=[0]))
    return path


@case("/scenes/0/nodes/0", "node 0 is a child of node 1, so it cannot be a root of scene 0")
def scene_root_is_a_child(tmp_path):
    path = write_clean(tmp_path)
    edit_json(path, lambda d: d["nodes"].append({"children": [0]}))
    return path


@case("/nodes/0/rotation", "is not a rotation: the quaternion has zero length")
def zero_quaternion(tmp_path):
    path = write_clean(tmp_path)
    edit_json(path, lambda d: d["nodes"][0].update(rotation=[0, 0, 0, 0]))
    return path


@case("/nodes/0/matrix", "is not an affine transform")
def projective_matrix(tmp_path):
    path = write_clean(tmp_path)
    edit_json(path, lambda d: d["nodes"][0].update(matrix=[1, 0, 0, 1, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]))
    return path


@case("/cameras/0/perspective/zfar", "0.5 is not above znear 1")
def camera_zfar_below_znear(tmp_path):
    builder = quad_builder()
    builder.json["nodes"][0]["camera"] = builder.perspective(znear=1, zfar=0.5)
    return write_clean(tmp_path, builder)


@case("/extensions/KHR_lights_punctual/lights/0/spot/innerConeAngle", "0.6 is not below outerConeAngle 0.5")
def spot_cones_reversed(tmp_path):
    builder = quad_builder()
    light = builder.light("spot", spot={"innerConeAngle": 0.6, "outerConeAngle": 0.5})
    builder.json["nodes"][0]["extensions"] = {"KHR_lights_punctual": {"light": light}}
    return write_clean(tmp_path, builder)


@case("/samplers/0/wrapS", "1 is not one of the allowed values (allowed: 33071 (CLAMP_TO_EDGE)")
def sampler_bad_wrap(tmp_path):
    path = write_clean(tmp_path)
    edit_json(path, lambda d: d.update(samplers=[{"wrapS": 1}]) or d["textures"][0].update(sampler=0))
    return path


@case("/asset/minVersion", '"2.1" is newer than this loader reads (allowed: "2.0")')
def min_version(tmp_path):
    path = write_clean(tmp_path)
    edit_json(path, lambda d: d["asset"].update(minVersion="2.1"))
    return path


@case("", "file not found")
def asset_missing(tmp_path):
    return tmp_path / "nothing.gltf"


@case("", "file ends here but the GLB header declares")
def glb_truncated(tmp_path):
    path = quad_builder().write_glb(tmp_path / "x.glb")
    path.write_bytes(path.read_bytes()[:-40])
    return path


@case("", "bytes but only")
def glb_bin_chunk_truncated(tmp_path):
    """Truncated and the header's length patched to match: the BIN chunk itself is short."""
    path = quad_builder().write_glb(tmp_path / "x.glb")
    data = path.read_bytes()[:-40]
    path.write_bytes(data[:8] + struct.pack("<I", len(data)) + data[12:])
    return path


@case("", "byte offset 0: not a GLB file: magic is b'gltf', expected b'glTF'")
def glb_bad_magic(tmp_path):
    path = quad_builder().write_glb(tmp_path / "x.glb")
    path.write_bytes(b"gltf" + path.read_bytes()[4:])
    return path


@case("/buffers/1", 'missing required property "uri" (only buffer 0 of a GLB may use the BIN chunk)')
def glb_second_buffer_without_uri(tmp_path):
    builder = quad_builder()
    builder.json["buffers"] = [{"byteLength": len(builder.binary)}, {"byteLength": 4}]
    builder.json["bufferViews"][0]["buffer"] = 1
    path = builder.write_glb(tmp_path / "x.glb")
    # write_glb sets buffers from the binary; put the second one back.
    data = path.read_bytes()
    length = struct.unpack_from("<I", data, 12)[0]
    document = json.loads(data[20:20 + length])
    document["buffers"].append({"byteLength": 4})
    text = json.dumps(document).encode()
    text += b" " * (-len(text) % 4)
    rest = data[20 + length:]
    path.write_bytes(struct.pack("<4sII", b"glTF", 2, 20 + len(text) + len(rest))
                     + struct.pack("<II", len(text), 0x4E4F534A) + text + rest)
    return path


@pytest.mark.parametrize("name", sorted(CASES))
def test_hostile_and_malformed_assets_fail_with_one_line_naming_file_and_pointer(tmp_path, name):
    make, pointer, message = CASES[name]
    path = make(tmp_path)
    with pytest.raises(SceneError) as raised:
        load(path)
    text = str(raised.value)
    prefix = f"{path}: {pointer}: " if pointer else f"{path}: "
    assert text.startswith(prefix), text
    assert message in text, text
    assert "\n" not in text


def test_fuzzed_documents_raise_only_scene_error(tmp_path):
    """Random edits of a clean asset (seeded): each either loads or raises SceneError, nothing else."""
    builder = quad_builder(material={"scratched": {"scratchTexture": {"index": 0}},
                                     "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}})
    builder.texture(builder.image(constant_normal_map((0.2, 0.1))))
    builder.json["nodes"][0]["camera"] = builder.perspective()
    builder.json["nodes"].append({"extensions": {"KHR_lights_punctual": {"light": builder.light("spot", spot={})}},
                                  "children": []})
    builder.json["scenes"][0]["nodes"].append(1)
    clean = json.loads(json.dumps({**builder.json, "buffers": [{"uri": "x.bin", "byteLength": len(builder.binary)}]}))
    builder.write_gltf(tmp_path / "x.gltf")
    rng = np.random.default_rng(20240601)
    replacements = [-1, 0, 1, 3, 7, 2 ** 31, 0.5, -0.0, "x", "", None, True, [], {}, [0], {"index": 0}, 1e300]
    loaded = failed = 0
    for _ in range(250):
        document = copy.deepcopy(clean)
        for _ in range(rng.integers(1, 3)):
            parent, key = _random_slot(document, rng)
            if parent is None:
                continue
            if isinstance(parent, dict) and rng.random() < 0.3:
                del parent[key]
            else:
                parent[key] = copy.deepcopy(replacements[rng.integers(len(replacements))])
        (tmp_path / "fuzz.gltf").write_text(json.dumps(document))
        try:
            load(tmp_path / "fuzz.gltf")
            loaded += 1
        except SceneError as error:
            assert "\n" not in str(error) and str(error).startswith(f"{tmp_path / 'fuzz.gltf'}")
            failed += 1
    assert loaded > 10 and failed > 100   # the edits exercise both outcomes


def _random_slot(document, rng):
    """A random (container, key) inside the JSON tree, walking down from the root."""
    parent, key = None, None
    node = document
    while isinstance(node, (dict, list)) and len(node):
        keys = list(node) if isinstance(node, dict) else list(range(len(node)))
        parent, key = node, keys[rng.integers(len(keys))]
        node = node[key]
        if rng.random() < 0.25:
            break
    return parent, key
