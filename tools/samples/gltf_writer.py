"""A minimal glTF 2.0 writer with deterministic bytes: ``.gltf`` + ``.bin``, or ``.glb``.

We write the JSON ourselves (trimesh's exporter drops unknown material extensions, DESIGN §7).
Determinism: keys are sorted, floats in the JSON are rounded to :data:`JSON_DIGITS`
significant digits and written by Python's shortest round-trip ``repr`` (accessor bounds too:
12 digits are more than the 9 a float32 needs, so a bound read back as float32 equals the data),
and there is no time stamp or machine path anywhere. Each accessor gets its own buffer view, 4-byte aligned (glTF 2.0
§3.6.2.4: vertex attribute data must be aligned to its component size).

Example
-------
>>> from burnish.tools.samples.geometry import plane
>>> gltf = GltfBuilder("example")
>>> node = gltf.node(mesh=gltf.mesh("quad", [(gltf.geometry(plane()), None)]))
>>> json_bytes, bin_bytes = gltf.to_gltf("example.bin")
"""

from __future__ import annotations

import json
import math
import struct

import numpy as np

from .geometry import Mesh

# Significant digits for numbers in the JSON: enough for float32 data and exact for the
# values we type in, and few enough that a last-bit difference in a C library's cos()
# between machines does not reach the file.
JSON_DIGITS = 12
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963              # bufferView targets
FLOAT, UNSIGNED_SHORT, UNSIGNED_INT = 5126, 5123, 5125          # accessor component types
COMPONENT_TYPES = {np.dtype(np.float32): FLOAT, np.dtype(np.uint16): UNSIGNED_SHORT,
                   np.dtype(np.uint32): UNSIGNED_INT}
TYPES = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4"}
NEAREST, LINEAR, LINEAR_MIPMAP_LINEAR, REPEAT = 9728, 9729, 9987, 10497
MIRRORED_REPEAT = 33648
GLB_MAGIC, GLB_VERSION = 0x46546C67, 2                          # "glTF", glTF 2.0 §4.4
GLB_JSON, GLB_BIN = 0x4E4F534A, 0x004E4942
ALIGN = 4
GENERATOR = "burnish samples build"


def number(value):
    """A JSON number: ints stay ints, floats are rounded to JSON_DIGITS significant digits."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"non-finite number {value!r} in a sample asset")
    rounded = float(f"{value:.{JSON_DIGITS}g}")
    return 0.0 if rounded == 0.0 else rounded       # no "-0.0"


def clean(tree):
    """``tree`` with every number passed through :func:`number` (tuples become lists)."""
    if isinstance(tree, dict):
        return {str(key): clean(item) for key, item in tree.items()}
    if isinstance(tree, (list, tuple)):
        return [clean(item) for item in tree]
    if isinstance(tree, str) or tree is None:
        return tree
    return number(tree)


def dumps(document: dict) -> bytes:
    """The JSON text: sorted keys, one-space indent, UTF-8, a final newline."""
    return (json.dumps(document, sort_keys=True, indent=1, ensure_ascii=False, allow_nan=False) + "\n").encode()


def _pad(data: bytes | bytearray, fill: bytes = b"\0") -> bytes:
    return bytes(data) + fill * (-len(data) % ALIGN)


class GltfBuilder:
    """Collects a glTF document and its binary buffer; see the module docstring."""

    def __init__(self, name: str, *, copyright: str | None = None):
        self.asset = {"version": "2.0", "generator": GENERATOR}
        if copyright:
            self.asset["copyright"] = copyright
        self.name = name
        self.arrays: dict[str, list] = {key: [] for key in (
            "accessors", "bufferViews", "cameras", "images", "materials", "meshes", "nodes",
            "samplers", "textures")}
        self.lights: list[dict] = []
        self.roots: list[int] = []
        self.used: set[str] = set()
        self.binary = bytearray()
        self._geometry_cache: dict[int, dict] = {}
        self.extras: dict = {}

    # ------------------------------------------------------------------ buffers

    def _view(self, data: bytes, target: int | None) -> int:
        offset = len(self.binary)
        self.binary += data
        self.binary += b"\0" * (-len(self.binary) % ALIGN)
        view = {"buffer": 0, "byteOffset": offset, "byteLength": len(data)}
        if target is not None:
            view["target"] = target
        return self._add("bufferViews", view)

    def accessor(self, array: np.ndarray, *, target: int | None = ARRAY_BUFFER, bounds: bool = False) -> int:
        """Store ``array`` ((N,) or (N, C)) in its own buffer view; returns the accessor index."""
        array = np.ascontiguousarray(array)
        components = 1 if array.ndim == 1 else array.shape[1]
        kind = COMPONENT_TYPES[array.dtype]
        view = self._view(array.astype(array.dtype.newbyteorder("<"), copy=False).tobytes(), target)
        accessor = {"bufferView": view, "componentType": kind, "count": int(array.shape[0]),
                    "type": TYPES[components]}
        if bounds:
            lo = array.reshape(len(array), -1).min(axis=0)
            hi = array.reshape(len(array), -1).max(axis=0)
            accessor["min"] = [float(x) for x in lo]
            accessor["max"] = [float(x) for x in hi]
        return self._add("accessors", accessor)

    def geometry(self, mesh: Mesh) -> dict:
        """Accessors for a mesh's attributes and indices (stored once per Mesh object).

        Returns the primitive's ``{"attributes": ..., "indices": ...}`` part.
        """
        key = id(mesh)
        if key not in self._geometry_cache:
            indices = mesh.indices
            if mesh.vertex_count < 2**16:
                indices = indices.astype(np.uint16)
            attributes = {"POSITION": self.accessor(mesh.positions, bounds=True),
                          "NORMAL": self.accessor(mesh.normals),
                          "TANGENT": self.accessor(mesh.tangents)}
            for number_, texcoord in enumerate(mesh.texcoords):
                attributes[f"TEXCOORD_{number_}"] = self.accessor(texcoord)
            self._geometry_cache[key] = {
                "attributes": attributes,
                "indices": self.accessor(indices, target=ELEMENT_ARRAY_BUFFER),
                "_mesh": mesh,
            }
        return self._geometry_cache[key]

    # ---------------------------------------------------------------- objects

    def _add(self, kind: str, item: dict) -> int:
        self.arrays[kind].append(item)
        return len(self.arrays[kind]) - 1

    def mesh(self, name: str, primitives: list[tuple[dict, int | None]]) -> int:
        """A mesh of (geometry from :meth:`geometry`, material index or None) primitives."""
        prims = []
        for geometry, material in primitives:
            prim = {"attributes": dict(geometry["attributes"]), "indices": geometry["indices"], "mode": 4}
            if material is not None:
                prim["material"] = material
            prims.append(prim)
        return self._add("meshes", {"name": name, "primitives": prims})

    def material(self, material: dict) -> int:
        for name in material.get("extensions", {}):
            self.used.add(name)
        for slot in _texture_infos(material):
            for name in slot.get("extensions", {}):
                self.used.add(name)
        return self._add("materials", material)

    def sampler(self, *, mag: int = LINEAR, min_: int = LINEAR_MIPMAP_LINEAR, wrap: int = REPEAT) -> int:
        sampler = {"magFilter": mag, "minFilter": min_, "wrapS": wrap, "wrapT": wrap}
        if sampler in self.arrays["samplers"]:
            return self.arrays["samplers"].index(sampler)
        return self._add("samplers", sampler)

    def image_uri(self, uri: str, mime: str = "image/png") -> int:
        image = {"uri": uri, "mimeType": mime}
        if image in self.arrays["images"]:
            return self.arrays["images"].index(image)
        return self._add("images", image)

    def image_bytes(self, data: bytes, name: str, mime: str = "image/png") -> int:
        """An image stored in the binary buffer (for .glb files)."""
        for index, image in enumerate(self.arrays["images"]):
            if image.get("name") == name:
                return index
        return self._add("images", {"bufferView": self._view(data, None), "mimeType": mime, "name": name})

    def texture(self, image: int, sampler: int | None = None) -> int:
        texture = {"source": image} | ({"sampler": sampler} if sampler is not None else {})
        if texture in self.arrays["textures"]:
            return self.arrays["textures"].index(texture)
        return self._add("textures", texture)

    def camera_perspective(self, yfov: float, *, aspect: float | None = None, znear: float = 0.05,
                           zfar: float | None = 100.0, name: str = "camera") -> int:
        perspective = {"yfov": yfov, "znear": znear}
        if aspect is not None:
            perspective["aspectRatio"] = aspect
        if zfar is not None:
            perspective["zfar"] = zfar
        return self._add("cameras", {"name": name, "type": "perspective", "perspective": perspective})

    def camera_orthographic(self, xmag: float, ymag: float, *, znear: float = 0.05, zfar: float = 100.0,
                            name: str = "camera") -> int:
        return self._add("cameras", {"name": name, "type": "orthographic",
                                     "orthographic": {"xmag": xmag, "ymag": ymag, "znear": znear, "zfar": zfar}})

    def light(self, kind: str, *, intensity: float, color=(1.0, 1.0, 1.0), name: str = "light",
              range_: float | None = None, cones: tuple[float, float] | None = None) -> int:
        """A KHR_lights_punctual light (candela for point/spot, lux for directional)."""
        light = {"name": name, "type": kind, "color": list(color), "intensity": intensity}
        if range_ is not None:
            light["range"] = range_
        if cones is not None:
            light["spot"] = {"innerConeAngle": cones[0], "outerConeAngle": cones[1]}
        self.used.add("KHR_lights_punctual")
        self.lights.append(light)
        return len(self.lights) - 1

    def node(self, *, name: str = "", mesh: int | None = None, camera: int | None = None,
             light: int | None = None, translation=None, rotation=None, scale=None,
             children: list[int] | None = None, root: bool = True) -> int:
        node: dict = {"name": name} if name else {}
        if mesh is not None:
            node["mesh"] = mesh
        if camera is not None:
            node["camera"] = camera
        if light is not None:
            node["extensions"] = {"KHR_lights_punctual": {"light": light}}
        if translation is not None and any(float(x) != 0.0 for x in translation):
            node["translation"] = [float(x) for x in translation]
        if rotation is not None and tuple(float(x) for x in rotation) != (0.0, 0.0, 0.0, 1.0):
            node["rotation"] = [float(x) for x in rotation]
        if scale is not None and any(float(x) != 1.0 for x in scale):
            node["scale"] = [float(x) for x in scale]
        if children:
            node["children"] = children
        index = self._add("nodes", node)
        if root:
            self.roots.append(index)
        return index

    # ------------------------------------------------------------------ output

    def document(self, bin_uri: str | None) -> dict:
        """The glTF JSON tree; ``bin_uri`` None for a GLB (buffer 0 is the BIN chunk)."""
        doc: dict = {"asset": self.asset, "scene": 0, "scenes": [{"name": self.name, "nodes": self.roots}]}
        for key, items in self.arrays.items():
            if items:
                doc[key] = items
        if self.binary:
            buffer = {"byteLength": len(self.binary)}
            if bin_uri is not None:
                buffer["uri"] = bin_uri
            doc["buffers"] = [buffer]
        if self.lights:
            doc["extensions"] = {"KHR_lights_punctual": {"lights": self.lights}}
        if self.used:
            doc["extensionsUsed"] = sorted(self.used)
        if self.extras:
            doc["extras"] = self.extras
        return clean(doc)

    def to_gltf(self, bin_uri: str) -> tuple[bytes, bytes]:
        """``(.gltf JSON bytes, .bin bytes)``; the .bin is empty when there is no binary data."""
        return dumps(self.document(bin_uri if self.binary else None)), bytes(self.binary)

    def to_glb(self) -> bytes:
        """The whole asset as one GLB (glTF 2.0 §4.4): header, JSON chunk, BIN chunk."""
        json_chunk = _pad(dumps(self.document(None)), b" ")
        bin_chunk = _pad(self.binary)
        total = 12 + 8 + len(json_chunk) + (8 + len(bin_chunk) if bin_chunk else 0)
        out = struct.pack("<III", GLB_MAGIC, GLB_VERSION, total)
        out += struct.pack("<II", len(json_chunk), GLB_JSON) + json_chunk
        if bin_chunk:
            out += struct.pack("<II", len(bin_chunk), GLB_BIN) + bin_chunk
        return out


def _texture_infos(material: dict):
    """Every textureInfo object of a material (core slots and extension slots)."""
    found = []

    def walk(value):
        if isinstance(value, dict):
            if "index" in value and isinstance(value.get("index"), int):
                found.append(value)
            for item in value.values():
                walk(item)
        elif isinstance(value, list):
            for item in value:
                walk(item)

    walk(material)
    return found


# --------------------------------------------------------------------- placement


def look_at(eye, target, up=(0.0, 1.0, 0.0)) -> tuple[list[float], list[float]]:
    """Translation and rotation quaternion (x, y, z, w) of a node at ``eye`` whose −Z looks at ``target``.

    Cameras and spot/directional lights in glTF look down their local −Z with +Y up.
    """
    eye, target, up = (np.asarray(x, np.float64) for x in (eye, target, up))
    back = eye - target
    back /= np.linalg.norm(back)
    right = np.cross(up, back)
    right /= np.linalg.norm(right)
    true_up = np.cross(back, right)
    return list(eye), quaternion(np.stack([right, true_up, back], axis=1))


def quaternion(m: np.ndarray) -> list[float]:
    """Unit quaternion (x, y, z, w) of a 3×3 rotation matrix (Shepperd's method), w ≥ 0."""
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0.0:
        s = math.sqrt(trace + 1.0) * 2.0
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2.0
        q = [0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s]
    elif m[1, 1] > m[2, 2]:
        s = math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2.0
        q = [(m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s]
    else:
        s = math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2.0
        q = [(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s]
    q = np.array(q)
    q /= np.linalg.norm(q)
    if q[3] < 0.0:
        q = -q
    return [float(x) for x in q]


def axis_angle(axis, angle: float) -> list[float]:
    """Quaternion (x, y, z, w) of a rotation by ``angle`` radians about ``axis``."""
    axis = np.asarray(axis, np.float64)
    axis /= np.linalg.norm(axis)
    half = 0.5 * angle
    s = math.sin(half)
    return [float(axis[0] * s), float(axis[1] * s), float(axis[2] * s), math.cos(half)]
