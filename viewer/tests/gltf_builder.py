"""A small glTF 2.0 writer for tests: build an asset in a few lines, then break it on purpose.

Not a general exporter: it writes exactly the JSON it is told to, so a test can also write
what a real exporter never would (a stride too small, an index past the end, a hostile URI).
Images are PNGs written with OpenImageIO; numbers are little-endian as glTF requires.

Typical use
-----------
>>> builder = GltfBuilder()                                          # doctest: +SKIP
>>> scratch = builder.image(constant_normal_map((0.3, 0.0)))        # a 16-bit PNG, Δ = (0.3, 0)
>>> material = builder.material(scratched={"exponents": [400, 50],
...                                         "scratchTexture": {"index": builder.texture(scratch)}})
>>> mesh = builder.mesh(quad(), material=material)
>>> builder.scene([builder.node(mesh=mesh), builder.node(camera=builder.perspective(), translation=[0, 0, 3])])
>>> path = builder.write_gltf(tmp_path / "quad.gltf")               # or write_glb(...)

``scratched_quad(folder)`` does all of that (a screen-filling quad with a known tangent frame,
a camera, one directional light) for renderer tests. After building, ``builder.json`` is the
document as a plain dict, free to edit before ``write_*``.

Geometry conventions (CONTRACT.md): ``quad()`` lies in the XY plane facing +Z, with u along +X
and v growing downward (−Y), so T = +X, B = cross(N, T)·w = +Y with w = +1: +Y of a normal map
points along B.
"""

from __future__ import annotations

import base64
import json
import math
import struct
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

EXTENSION = "EXT_materials_scratched_anisotropy"
BYTE, UNSIGNED_BYTE, SHORT, UNSIGNED_SHORT, UNSIGNED_INT, FLOAT = 5120, 5121, 5122, 5123, 5125, 5126
DTYPES = {BYTE: "<i1", UNSIGNED_BYTE: "<u1", SHORT: "<i2", UNSIGNED_SHORT: "<u2", UNSIGNED_INT: "<u4",
          FLOAT: "<f4"}
TYPES = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4", 16: "MAT4"}
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963
GLB_JSON, GLB_BIN = 0x4E4F534A, 0x004E4942


# ----------------------------------------------------------------- geometry


@dataclass
class MeshData:
    """Vertex arrays of one primitive (float32) and its triangle indices (uint32, or None)."""

    positions: np.ndarray
    normals: np.ndarray | None = None
    tangents: np.ndarray | None = None
    texcoords: list[np.ndarray] = field(default_factory=list)
    indices: np.ndarray | None = None


def quad(size: float = 2.0, *, z: float = 0.0) -> MeshData:
    """A square of side ``size`` centred on the origin in the plane z, facing +Z; 4 vertices, 2 triangles.

    Vertex order: top-left, top-right, bottom-right, bottom-left; uv (0, 0) at the top left.
    """
    h = size / 2
    positions = np.array([[-h, h, z], [h, h, z], [h, -h, z], [-h, -h, z]], np.float32)
    normals = np.tile(np.array([0, 0, 1], np.float32), (4, 1))
    tangents = np.tile(np.array([1, 0, 0, 1], np.float32), (4, 1))
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float32)
    # Counter-clockwise seen from +Z (glTF front faces).
    indices = np.array([0, 3, 2, 0, 2, 1], np.uint32)
    return MeshData(positions, normals, tangents, [uv], indices)


def cube(size: float = 2.0) -> MeshData:
    """An axis-aligned cube centred on the origin: 24 vertices (4 per face, each face its own frame)."""
    faces = []
    # (normal, tangent): the tangent is +u on the face, the bitangent cross(N, T) is −v.
    for normal, tangent in (((1, 0, 0), (0, 0, -1)), ((-1, 0, 0), (0, 0, 1)), ((0, 1, 0), (1, 0, 0)),
                            ((0, -1, 0), (1, 0, 0)), ((0, 0, 1), (1, 0, 0)), ((0, 0, -1), (-1, 0, 0))):
        n, t = np.array(normal, float), np.array(tangent, float)
        b = np.cross(n, t)
        h = size / 2
        corners = [n * h - t * h + b * h, n * h + t * h + b * h, n * h + t * h - b * h, n * h - t * h - b * h]
        faces.append((corners, n, t))
    positions = np.array([c for corners, _, _ in faces for c in corners], np.float32)
    normals = np.repeat(np.array([n for _, n, _ in faces], np.float32), 4, axis=0)
    tangents = np.repeat(np.array([[*t, 1] for _, _, t in faces], np.float32), 4, axis=0)
    uv = np.tile(np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float32), (6, 1))
    indices = np.concatenate([np.array([0, 3, 2, 0, 2, 1], np.uint32) + 4 * face for face in range(6)])
    return MeshData(positions, normals, tangents, [uv], indices)


# ------------------------------------------------------------------- images


def constant_normal_map(delta: tuple[float, float], size: int = 4, bits: int = 16) -> np.ndarray:
    """A ``size``² RGB normal map whose every texel decodes (spec eq. (18)–(19)) to the perturbation ``delta``.

    n = (Δx, Δy, √(1 − |Δ|²)), stored as c = round((n + 1)/2 · (2^bits − 1)); uint16 or uint8.
    """
    dx, dy = delta
    n = np.array([dx, dy, math.sqrt(max(0.0, 1.0 - dx * dx - dy * dy))])
    top = (1 << bits) - 1
    texel = np.round((n + 1) / 2 * top).astype(np.uint16 if bits == 16 else np.uint8)
    return np.tile(texel, (size, size, 1))


def encode_png(pixels: np.ndarray) -> bytes:
    """PNG bytes of ``(H, W, C)`` uint8 or uint16 pixels (C in 1…4), written by OpenImageIO."""
    with tempfile.TemporaryDirectory() as folder:
        path = write_png(Path(folder) / "image.png", pixels)
        return path.read_bytes()


def write_png(path: Path, pixels: np.ndarray) -> Path:
    """Write ``pixels`` as a PNG, values unchanged (straight alpha, no colour conversion)."""
    import OpenImageIO as oiio

    pixels = np.ascontiguousarray(pixels if pixels.ndim == 3 else pixels[..., None])
    height, width, channels = pixels.shape
    spec = oiio.ImageSpec(width, height, channels, "uint16" if pixels.dtype == np.uint16 else "uint8")
    spec.attribute("oiio:UnassociatedAlpha", 1)
    output = oiio.ImageOutput.create(str(path))
    if output is None or not output.open(str(path), spec) or not output.write_image(pixels):
        raise RuntimeError(f"cannot write {path}: {oiio.geterror()}")
    output.close()
    return Path(path)


def write_float_image(path: Path, pixels: np.ndarray) -> Path:
    """Write float32 ``(H, W, C)`` pixels as ``.hdr`` or ``.exr`` (by suffix), for environment tests."""
    import OpenImageIO as oiio

    pixels = np.ascontiguousarray(pixels, np.float32)
    height, width, channels = pixels.shape
    output = oiio.ImageOutput.create(str(path))
    if output is None or not output.open(str(path), oiio.ImageSpec(width, height, channels, "float")) \
            or not output.write_image(pixels):
        raise RuntimeError(f"cannot write {path}: {oiio.geterror()}")
    output.close()
    return Path(path)


# ------------------------------------------------------------------ builder


class GltfBuilder:
    """Accumulates a glTF document (``self.json``) and one binary buffer (``self.binary``).

    Every ``add_*``/noun method returns the new object's index. Nothing is validated.
    """

    def __init__(self):
        self.json: dict = {"asset": {"version": "2.0", "generator": "burnish viewer tests"}}
        self.binary = bytearray()
        self.files: dict[str, bytes] = {}   # external files written beside the asset (images)

    # --------------------------------------------------------------- raw JSON

    def add(self, key: str, item: dict) -> int:
        """Append ``item`` to the top-level array ``key``; returns its index."""
        self.json.setdefault(key, []).append(item)
        return len(self.json[key]) - 1

    def use_extension(self, name: str, *, required: bool = False) -> None:
        """List ``name`` in extensionsUsed (and extensionsRequired when ``required``)."""
        for key in ("extensionsUsed",) + (("extensionsRequired",) if required else ()):
            names = self.json.setdefault(key, [])
            if name not in names:
                names.append(name)

    # ---------------------------------------------------------------- binary

    def buffer_view(self, data: bytes, *, stride: int | None = None, target: int | None = None) -> int:
        """Append ``data`` (4-byte aligned) to the buffer as a new bufferView."""
        self.binary += b"\0" * (-len(self.binary) % 4)
        view = {"buffer": 0, "byteOffset": len(self.binary), "byteLength": len(data)}
        if stride is not None:
            view["byteStride"] = stride
        if target is not None:
            view["target"] = target
        self.binary += data
        return self.add("bufferViews", view)

    def accessor(self, values, *, component_type: int = FLOAT, normalized: bool = False,
                 stride: int | None = None, byte_offset: int = 0, target: int | None = ARRAY_BUFFER,
                 min_max: bool = False, type: str | None = None) -> int:
        """A new accessor (and its own bufferView) holding ``values`` ((count,) or (count, n)).

        Floats in ``values`` are encoded for ``component_type``: as is for FLOAT, else
        ``round(v · max)`` when ``normalized`` (signed types use max = 2^(b−1) − 1), else cast.
        Integer arrays are stored as they are (raw codes, e.g. −128 for a normalized BYTE).
        ``stride`` interleaves padding after each element; ``byte_offset`` puts that many
        bytes before the first element inside the view.
        """
        values = np.asarray(values)
        columns = values.reshape(len(values), -1)
        dtype = np.dtype(DTYPES[component_type])
        if normalized and columns.dtype.kind == "f":
            info = np.iinfo(dtype)
            encoded = np.clip(np.round(columns.astype(np.float64) * info.max), info.min, info.max).astype(dtype)
        else:
            encoded = columns.astype(dtype)
        element = encoded.shape[1] * dtype.itemsize
        stride_bytes = stride or element
        data = bytearray(byte_offset + stride_bytes * (len(encoded) - 1) + element)
        for row, item in enumerate(encoded):
            start = byte_offset + row * stride_bytes
            data[start:start + element] = item.tobytes()
        view = self.buffer_view(bytes(data), stride=stride, target=target)
        accessor = {"bufferView": view, "componentType": component_type, "count": len(encoded),
                    "type": type or TYPES[encoded.shape[1]]}
        if byte_offset:
            accessor["byteOffset"] = byte_offset
        if normalized:
            accessor["normalized"] = True
        if min_max:
            accessor["min"] = columns.min(axis=0).astype(float).tolist()
            accessor["max"] = columns.max(axis=0).astype(float).tolist()
        return self.add("accessors", accessor)

    # ---------------------------------------------------------------- meshes

    def mesh(self, data: MeshData, *, material: int | None = None, mode: int | None = None,
             index_type: int = UNSIGNED_INT, name: str | None = None) -> int:
        """A one-primitive mesh from ``data``: POSITION (with min/max), NORMAL, TANGENT, TEXCOORD_n, indices."""
        attributes = {"POSITION": self.accessor(data.positions, min_max=True)}
        if data.normals is not None:
            attributes["NORMAL"] = self.accessor(data.normals)
        if data.tangents is not None:
            attributes["TANGENT"] = self.accessor(data.tangents)
        for n, uv in enumerate(data.texcoords):
            attributes[f"TEXCOORD_{n}"] = self.accessor(uv)
        primitive: dict = {"attributes": attributes}
        if data.indices is not None:
            primitive["indices"] = self.accessor(data.indices, component_type=index_type,
                                                 target=ELEMENT_ARRAY_BUFFER)
        if material is not None:
            primitive["material"] = material
        if mode is not None:
            primitive["mode"] = mode
        mesh: dict = {"primitives": [primitive]}
        if name:
            mesh["name"] = name
        return self.add("meshes", mesh)

    # ----------------------------------------------------------------- nodes

    def node(self, *, mesh: int | None = None, children=(), camera: int | None = None,
             light: int | None = None, name: str | None = None, **transform) -> int:
        """A node; ``transform`` is any of translation, rotation (x, y, z, w), scale, matrix (column-major)."""
        node: dict = {key: list(map(float, value)) for key, value in transform.items()}
        for key, value in (("mesh", mesh), ("camera", camera), ("name", name)):
            if value is not None:
                node[key] = value
        if children:
            node["children"] = list(children)
        if light is not None:
            node["extensions"] = {"KHR_lights_punctual": {"light": light}}
        return self.add("nodes", node)

    def scene(self, nodes, *, default: bool = True) -> int:
        """A scene of root ``nodes``; it becomes ``scene`` (the default) unless ``default`` is False."""
        index = self.add("scenes", {"nodes": list(nodes)})
        if default:
            self.json["scene"] = index
        return index

    def perspective(self, yfov: float = 0.8, znear: float = 0.1, zfar: float | None = 100.0,
                    aspect: float | None = None) -> int:
        body = {"yfov": yfov, "znear": znear}
        if zfar is not None:
            body["zfar"] = zfar
        if aspect is not None:
            body["aspectRatio"] = aspect
        return self.add("cameras", {"type": "perspective", "perspective": body})

    def orthographic(self, xmag: float = 1.0, ymag: float = 1.0, znear: float = 0.0, zfar: float = 100.0) -> int:
        return self.add("cameras", {"type": "orthographic",
                                    "orthographic": {"xmag": xmag, "ymag": ymag, "znear": znear, "zfar": zfar}})

    def light(self, type: str = "directional", **properties) -> int:
        """A KHR_lights_punctual light: color, intensity, range, spot={innerConeAngle, outerConeAngle}."""
        self.use_extension("KHR_lights_punctual")
        lights = self.json.setdefault("extensions", {}).setdefault("KHR_lights_punctual", {"lights": []})["lights"]
        lights.append({"type": type, **properties})
        return len(lights) - 1

    # -------------------------------------------------------------- materials

    def image(self, pixels: np.ndarray, *, embed: str = "file", name: str | None = None) -> int:
        """A PNG image: ``embed`` = "file" (written beside the asset), "data-uri" or "buffer-view"."""
        data = encode_png(pixels)
        index = len(self.json.get("images", []))
        if embed == "file":
            uri = name or f"image{index}.png"
            self.files[uri] = data
            return self.add("images", {"uri": uri})
        if embed == "data-uri":
            return self.add("images", {"uri": "data:image/png;base64," + base64.b64encode(data).decode()})
        if embed == "buffer-view":
            return self.add("images", {"bufferView": self.buffer_view(data), "mimeType": "image/png"})
        raise ValueError(f"embed {embed!r} (allowed: file, data-uri, buffer-view)")

    def texture(self, image: int, *, sampler: dict | None = None) -> int:
        texture: dict = {"source": image}
        if sampler is not None:
            texture["sampler"] = self.add("samplers", sampler)
        return self.add("textures", texture)

    def material(self, *, scratched: dict | None = None, anisotropy: dict | None = None, **core) -> int:
        """A material: ``core`` holds glTF material properties as JSON (pbrMetallicRoughness, normalTexture, ...).

        ``scratched`` is the EXT_materials_scratched_anisotropy object (``{}`` for all defaults),
        ``anisotropy`` the KHR_materials_anisotropy object; each is listed in extensionsUsed.
        """
        material = dict(core)
        extensions = {}
        if scratched is not None:
            extensions[EXTENSION] = scratched
            self.use_extension(EXTENSION)
        if anisotropy is not None:
            extensions["KHR_materials_anisotropy"] = anisotropy
            self.use_extension("KHR_materials_anisotropy")
        if extensions:
            material["extensions"] = extensions
        return self.add("materials", material)

    # ---------------------------------------------------------------- output

    def write_gltf(self, path: Path, *, buffer: str = "file") -> Path:
        """Write ``path`` (.gltf), its buffer (``buffer`` = "file": NAME.bin beside it, or "data-uri") and images."""
        path = Path(path)
        document = json.loads(json.dumps(self.json))
        if self.binary:
            if buffer == "file":
                uri = path.with_suffix(".bin").name
                (path.parent / uri).write_bytes(bytes(self.binary))
            else:
                uri = "data:application/octet-stream;base64," + base64.b64encode(bytes(self.binary)).decode()
            document["buffers"] = [{"uri": uri, "byteLength": len(self.binary)}]
        self._write_files(path.parent)
        path.write_text(json.dumps(document, indent=1), encoding="utf-8")
        return path

    def write_glb(self, path: Path) -> Path:
        """Write ``path`` (.glb): JSON chunk and BIN chunk, both padded to 4 bytes (glTF 2.0 §4.4)."""
        path = Path(path)
        document = json.loads(json.dumps(self.json))
        if self.binary:
            document["buffers"] = [{"byteLength": len(self.binary)}]
        text = json.dumps(document).encode("utf-8")
        text += b" " * (-len(text) % 4)
        chunks = struct.pack("<II", len(text), GLB_JSON) + text
        if self.binary:
            binary = bytes(self.binary) + b"\0" * (-len(self.binary) % 4)
            chunks += struct.pack("<II", len(binary), GLB_BIN) + binary
        path.write_bytes(struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks)
        self._write_files(path.parent)
        return path

    def _write_files(self, folder: Path) -> None:
        for name, data in self.files.items():
            (folder / name).parent.mkdir(parents=True, exist_ok=True)
            (folder / name).write_bytes(data)


# ------------------------------------------------------------- ready-made


def scratched_quad(folder: Path, *, delta: tuple[float, float] = (0.3, 0.0), scratched: dict | None = None,
                   size: float = 2.0, distance: float = 2.0, glb: bool = False, name: str = "quad") -> Path:
    """A complete asset: one quad with a known frame (T = +X, B = +Y, N = +Z), for renderer tests.

    - material 0: EXT_materials_scratched_anisotropy (``scratched`` overrides its properties;
      by default exponents [400, 50]) with a constant 16-bit scratch map of perturbation ``delta``
      (see :func:`constant_normal_map`), metallic 1, roughness 0.5;
    - camera 0: perspective on +Z at ``distance``, looking down −Z, yfov chosen so the quad
      fills the frame vertically (2·atan(size/2 / distance));
    - light 0: directional, intensity 3, travelling along −Z (the node's default orientation).

    Returns the path of ``NAME.gltf`` (or ``NAME.glb``) written in ``folder``.
    """
    builder = GltfBuilder()
    image = builder.image(constant_normal_map(delta), name=f"{name}-scratch.png")
    extension = {"exponents": [400, 50], "scratchTexture": {"index": builder.texture(image)}}
    extension.update(scratched or {})
    material = builder.material(pbrMetallicRoughness={"metallicFactor": 1.0, "roughnessFactor": 0.5},
                                scratched=extension)
    mesh = builder.mesh(quad(size), material=material)
    camera = builder.perspective(yfov=2 * math.atan(size / 2 / distance), znear=0.01, zfar=10 * distance)
    light = builder.light("directional", intensity=3.0)
    builder.scene([builder.node(mesh=mesh, name="quad"),
                   builder.node(camera=camera, translation=[0, 0, distance], name="camera"),
                   builder.node(light=light, name="sun")])
    folder = Path(folder)
    return builder.write_glb(folder / f"{name}.glb") if glb else builder.write_gltf(folder / f"{name}.gltf")


#: The 2 × 2 RGBA base colour image of quad_builder (every channel distinct, alpha below 255).
RGBA = np.array([[[200, 10, 20, 100], [0, 255, 128, 255]], [[1, 2, 3, 4], [5, 6, 7, 8]]], np.uint8)


def quad_builder(*, material: dict | None = None, data: MeshData | None = None, **mesh) -> GltfBuilder:
    """Accessors 0–4: POSITION, NORMAL, TANGENT, TEXCOORD_0, indices; material 0 with an RGBA base colour image."""
    builder = GltfBuilder()
    if material is None:
        material = {"pbrMetallicRoughness": {"baseColorTexture": {"index": builder.texture(builder.image(RGBA))}}}
    index = builder.material(**material)
    builder.scene([builder.node(mesh=builder.mesh(data or quad(), material=index, **mesh))])
    return builder
