"""``samples/invalid/``: small assets that validators and loaders must reject.

Each is one self-contained file (buffers and the image as data URIs, except where the point is
a file reference) made from a small valid base scene, a scratched plate, by one change. The
expected messages are written next to each file in ``NAME.expected.txt`` (format in
``samples/invalid/README.md``) and checked by tools/tests/test_samples.py.
"""

from __future__ import annotations

import base64
import struct

from .. import geometry
from .. import materials as m
from ..catalog import InvalidSample
from ..gltf_writer import GltfBuilder, dumps
from ..scene_kit import camera, directional
from ..textures import TEXTURES

FOLDER = "samples/invalid"
NAN_MARK = "__burnish_nan__"          # a placeholder string replaced by a bare NaN in the JSON text


def _png_data_uri(name: str) -> str:
    from burnish.png import encode_png

    return "data:image/png;base64," + base64.b64encode(encode_png(TEXTURES[name].pixels(), compress_level=9)).decode()


def base_scene(*, data_uris: bool = True) -> GltfBuilder:
    """A 1 m plate with the extension (AS, a constant-Δ scratch map), a camera and a light."""
    gltf = GltfBuilder("invalid-base")
    image = gltf.image_uri(_png_data_uri("delta-040-000") if data_uris else "scratch.png")
    texture = gltf.texture(image, gltf.sampler())
    material = gltf.material(m.scratched("scratched", m.ashikhmin_shirley(200.0, 50.0) | m.scratch(texture)))
    mesh = gltf.mesh("plate", [(gltf.geometry(geometry.plane(1.0, 1.0)), material)])
    gltf.node(name="plate", mesh=mesh)
    camera(gltf, (0.0, 0.0, 2.5), (0.0, 0.0, 0.0), yfov=0.5, aspect=1.0)
    directional(gltf, (0.0, 0.3, 1.0))
    return gltf


def _document(gltf: GltfBuilder) -> dict:
    data = base64.b64encode(bytes(gltf.binary)).decode()
    return gltf.document(f"data:application/octet-stream;base64,{data}")


def _text(document: dict) -> bytes:
    return dumps(document).replace(f'"{NAN_MARK}"'.encode(), b"NaN")


def missing_tangent() -> bytes:
    doc = _document(base_scene())
    del doc["meshes"][0]["primitives"][0]["attributes"]["TANGENT"]
    return _text(doc)


def nan_factor() -> bytes:
    doc = _document(base_scene())
    doc["materials"][0]["pbrMetallicRoughness"]["roughnessFactor"] = NAN_MARK
    return _text(doc)


def negative_exponent() -> bytes:
    doc = _document(base_scene())
    doc["materials"][0]["extensions"][m.EXTENSION]["exponents"] = [-3, 100]
    return _text(doc)


def texture_index_out_of_range() -> bytes:
    doc = _document(base_scene())
    doc["materials"][0]["extensions"][m.EXTENSION]["scratchTexture"]["index"] = 3
    return _text(doc)


def uri_escape() -> bytes:
    """The image names a real sample texture through '..': a loader that followed it would succeed."""
    doc = _document(base_scene())
    doc["images"][0] = {"uri": "../textures/delta-040-000.png", "mimeType": "image/png"}
    return _text(doc)


def extension_required() -> bytes:
    doc = _document(base_scene())
    doc["extensionsRequired"] = [m.EXTENSION]
    return _text(doc)


TRUNCATE_BYTES = 100                  # cut from the end of a valid GLB: inside its BIN chunk


def truncated_glb() -> bytes:
    glb = base_scene().to_glb()
    return glb[:len(glb) - TRUNCATE_BYTES]


def truncated_messages() -> tuple[str, ...]:
    """What validate says about :func:`truncated_glb`, from the GLB layout (glTF 2.0 §4.4).

    Header 12 bytes, then the JSON chunk (8-byte header + data), then the BIN chunk: the file
    ends TRUNCATE_BYTES short of the header's length, inside the BIN chunk's data.
    """
    glb = base_scene().to_glb()
    json_length = struct.unpack_from("<I", glb, 12)[0]
    bin_header = 12 + 8 + json_length
    bin_length = struct.unpack_from("<I", glb, bin_header)[0]
    cut = len(glb) - TRUNCATE_BYTES
    file = f"{FOLDER}/truncated.glb"
    return (f"{file}: byte offset {cut}: file ends here but the GLB header declares {len(glb)} bytes (truncated)",
            f"{file}: byte offset {bin_header}: BIN chunk declares {bin_length} bytes but only "
            f"{bin_length - TRUNCATE_BYTES} remain (truncated)")


def _pointer_message(file: str, pointer: str, message: str) -> str:
    return f"{FOLDER}/{file}: {pointer}: {message}"


EXT_POINTER = f"/materials/0/extensions/{m.EXTENSION}"

SAMPLES = [
    InvalidSample(
        "missing-tangent", "missing-tangent.gltf", "a primitive using the extension without TANGENT",
        missing_tangent,
        validate=(_pointer_message("missing-tangent.gltf", "/meshes/0/primitives/0/attributes",
                                   f"missing TANGENT (material 0 uses {m.EXTENSION}, which needs NORMAL and TANGENT; "
                                   f"`burnish tangents {FOLDER}/missing-tangent.gltf -o OUT` writes MikkTSpace ones)"),)),
    InvalidSample(
        "nan-factor", "nan-factor.gltf", "roughnessFactor: NaN (not JSON, and not a number)", nan_factor,
        validate=(_pointer_message("nan-factor.gltf", "/materials/0/pbrMetallicRoughness/roughnessFactor",
                                   "NaN is not a finite number (allowed: finite numbers; JSON has no NaN or Infinity)"),)),
    InvalidSample(
        "negative-exponent", "negative-exponent.gltf", "exponents [-3, 100]", negative_exponent,
        validate=(_pointer_message("negative-exponent.gltf", f"{EXT_POINTER}/exponents/0",
                                   "-3 is below 0 (allowed: 0 … 100000)"),)),
    InvalidSample(
        "texture-index-out-of-range", "texture-index-out-of-range.gltf",
        "scratchTexture.index 3 in an asset with one texture", texture_index_out_of_range,
        validate=(_pointer_message("texture-index-out-of-range.gltf", f"{EXT_POINTER}/scratchTexture/index",
                                   "3 is not a texture index (the asset has 1 texture; allowed: 0 … 0)"),)),
    InvalidSample(
        "uri-escape", "uri-escape.gltf", "an image URI that leaves the asset's folder ('../')", uri_escape,
        validate=(_pointer_message("uri-escape.gltf", "/images/0/uri",
                                   "uri '../textures/delta-040-000.png' leaves the asset's folder (a '..' segment), "
                                   "which is refused (allowed: data: URIs and relative paths inside the asset's folder)"),),
        textures=("delta-040-000",)),
    InvalidSample(
        "extension-required", "extension-required.gltf", f"{m.EXTENSION} listed in extensionsRequired",
        extension_required,
        validate=(_pointer_message("extension-required.gltf", "/extensionsRequired/0",
                                   f"{m.EXTENSION} must not be required: renderers that do not know it fall back to "
                                   "the core material (allowed: list it in extensionsUsed only)"),)),
    InvalidSample(
        "truncated", "truncated.glb", f"a valid GLB with its last {TRUNCATE_BYTES} bytes cut off", truncated_glb,
        validate=truncated_messages()),
]


def expected_text(sample: InvalidSample) -> str:
    """The ``NAME.expected.txt`` sidecar (see samples/invalid/README.md for the format)."""
    lines = [f"# {sample.file}: {sample.title}",
             "# validate: the lines of `burnish validate samples/invalid/FILE` (run from the repository root)",
             "# loader: the message of burnish.scene.gltf.load's SceneError"]
    lines += [f"validate: {line}" for line in sample.validate]
    if not sample.validate:
        lines.append("validate: (no error: burnish validate does not check this)")
    lines.append(f"loader: {sample.loader if sample.loader is not None else sample.validate[0]}")
    return "\n".join(lines) + "\n"


def loader_message(sample: InvalidSample) -> str:
    """The loader's expected message: its own, or validate's first error (the loader runs validate first)."""
    return sample.loader if sample.loader is not None else sample.validate[0]

