"""USD (``.usda``, ``.usdc``, ``.usd``, ``.usdz``) → glTF (``.gltf`` + ``.bin``, or ``.glb``).

The inverse of :mod:`burnish.tools.usd.from_gltf`, reading the stage with the USD
loader's own parts (:class:`burnish.scene.usd.StageReader`), so what ``burnish render`` draws
from the USD file is what the glTF file holds:

- every Xformable prim on the way to a drawn Mesh, Camera or light becomes a node with its
  local transform (``translation``/``rotation``/``scale`` when the prim's ops are exactly
  translate, orient, scale; else ``matrix``); a Scope passes its children through. A Mesh,
  Camera or light prim with an identity transform and no children joins its parent's node
  (several Mesh prims as the primitives of one glTF mesh), which undoes the layout
  ``burnish convert`` writes the other way;
- meshes as the loader triangulates them (normals, TANGENT from the tangent primvars, st back
  to uv), one primitive per material;
- materials, cameras and lights through :mod:`burnish.tools.usd.material_reader` and
  :mod:`burnish.tools.usd.lights_cameras`, with the extension and its ``pbrMetallicRoughness``
  fallback; texture files are referenced where they lie inside the output folder, else copied
  beside the output (``.glb`` embeds them).

A stage that is not Y-up in metres gets one root node with the correction. The result is
checked with ``burnish validate``'s rules; if it fails them, the files are removed again.
"""

from __future__ import annotations

import json
import struct
from pathlib import Path
from urllib.parse import quote

import numpy as np

from burnish.errors import UsageError
from burnish.outputs import NewFiles, replace_from_temporary
from burnish.tools.usd.conventions import JSON_KEY, kept_json

FLOAT, UNSIGNED_SHORT, UNSIGNED_INT = 5126, 5123, 5125
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963
GLB_JSON, GLB_BIN = 0x4E4F534A, 0x004E4942
KHR_LIGHTS_PUNCTUAL = "KHR_lights_punctual"
KHR_TEXTURE_TRANSFORM = "KHR_texture_transform"
IMAGE_MIME = {".png": "image/png", ".jpg": "image/jpeg", ".jpeg": "image/jpeg"}


def number(value):
    """A float written as a JSON int when it is integral (1.0 → 1), else unchanged."""
    if isinstance(value, float) and value.is_integer() and abs(value) < 2 ** 53:
        return int(value)
    return value


def _clean(tree):
    if isinstance(tree, dict):
        return {key: _clean(value) for key, value in tree.items()}
    if isinstance(tree, (list, tuple)):
        return [_clean(value) for value in tree]
    return number(tree)


class GltfWriter:
    """Accumulates glTF JSON and one binary buffer."""

    def __init__(self):
        self.json: dict = {"asset": {"version": "2.0", "generator": "burnish convert"}}
        self.binary = bytearray()
        self.used: set[str] = set()

    def add(self, key: str, item: dict) -> int:
        self.json.setdefault(key, []).append(item)
        return len(self.json[key]) - 1

    def view(self, data: bytes, target: int | None = None) -> int:
        self.binary += b"\0" * (-len(self.binary) % 4)
        view = {"buffer": 0, "byteOffset": len(self.binary), "byteLength": len(data)}
        if target is not None:
            view["target"] = target
        self.binary += data
        return self.add("bufferViews", view)

    def accessor(self, values: np.ndarray, *, kind: str, bounds: bool = False, indices: bool = False) -> int:
        if indices:
            component = UNSIGNED_SHORT if values.max(initial=0) < 65535 else UNSIGNED_INT
            data = values.astype("<u2" if component == UNSIGNED_SHORT else "<u4")
            target = ELEMENT_ARRAY_BUFFER
        else:
            component, data, target = FLOAT, np.ascontiguousarray(values, "<f4"), ARRAY_BUFFER
        accessor = {"bufferView": self.view(data.tobytes(), target), "componentType": component,
                    "count": len(values), "type": kind}
        if bounds:
            accessor["min"] = [float(v) for v in values.min(axis=0)]
            accessor["max"] = [float(v) for v in values.max(axis=0)]
        return self.add("accessors", accessor)

    def primitive(self, primitive, material: int | None) -> dict:
        attributes = {"POSITION": self.accessor(primitive.positions, kind="VEC3", bounds=True),
                      "NORMAL": self.accessor(primitive.normals, kind="VEC3")}
        if primitive.tangents is not None:
            attributes["TANGENT"] = self.accessor(primitive.tangents, kind="VEC4")
        for n, uv in enumerate(primitive.texcoords):
            attributes[f"TEXCOORD_{n}"] = self.accessor(uv, kind="VEC2")
        result = {"attributes": attributes, "indices": self.accessor(primitive.indices, kind="SCALAR", indices=True)}
        if material is not None:
            result["material"] = material
        return result

    def document(self, bin_uri: str | None) -> dict:
        document = _clean(self.json)
        used = sorted(self.used)
        if used:
            document["extensionsUsed"] = used
        if self.binary:
            buffer = {"byteLength": len(self.binary)}
            if bin_uri is not None:
                buffer["uri"] = bin_uri
            document["buffers"] = [buffer]
        return document


class _Node:
    def __init__(self, name: str):
        self.json: dict = {"name": name} if name else {}
        self.children: list[_Node] = []
        self.primitives: list[dict] = []


def _local(prim, time):
    """(TRS dict or None, 4×4 column-vector local matrix) of an Xformable prim."""
    from pxr import UsdGeom

    xformable = UsdGeom.Xformable(prim)
    ops = xformable.GetOrderedXformOps()
    matrix = np.array(xformable.GetLocalTransformation(time), np.float64).T
    kinds = [op.GetOpType() for op in ops]
    trs_kinds = [UsdGeom.XformOp.TypeTranslate, UsdGeom.XformOp.TypeOrient, UsdGeom.XformOp.TypeScale]
    if all(kind in trs_kinds for kind in kinds) and kinds == sorted(kinds, key=trs_kinds.index) \
            and len(set(kinds)) == len(kinds) and not any(op.IsInverseOp() for op in ops):
        trs = {}
        for op in ops:
            value = op.Get(time)
            if op.GetOpType() == UsdGeom.XformOp.TypeTranslate:
                trs["translation"] = [float(v) for v in value]
            elif op.GetOpType() == UsdGeom.XformOp.TypeOrient:
                x, y, z = (float(v) for v in value.GetImaginary())
                trs["rotation"] = [x, y, z, float(value.GetReal())]
            else:
                trs["scale"] = [float(v) for v in value]
        return trs, matrix
    return None, matrix


def usd_to_gltf(source: Path, target: Path) -> list[str]:
    """Convert; returns the warnings."""
    from pxr import UsdGeom

    from burnish.scene.usd import StageReader
    from burnish.tools.usd.lights_cameras import read_camera, read_light
    from burnish.tools.validate.check import validate_path
    from burnish.tools.validate.report import ERROR, WARNING

    reader = StageReader(source)
    writer = GltfWriter()
    time = reader.time
    placed = list(reader.prims())
    parts = {str(prim.GetPath()): reader.mesh_parts(prim) for prim, kind in placed if kind == "mesh"}
    double_sided = {part.material for path, mesh_parts in parts.items() for part in mesh_parts
                    if part.material and UsdGeom.Mesh(reader.stage.GetPrimAtPath(path)).GetDoubleSidedAttr().Get(time)}
    materials, table, material_index = reader.materials_json(double_sided)
    for material in materials:
        writer.add("materials", material)
        _note_extensions(material, writer.used)

    # Nodes for every Xformable ancestor of a placed prim.
    root = _Node("")
    nodes: dict[str, _Node] = {}

    def node_for(prim) -> _Node:
        """The node that children of ``prim`` hang under (Scopes and the pseudo-root pass through).

        Ancestors first, in a loop: a stage may nest prims thousands deep."""
        pending = []
        while not prim.IsPseudoRoot() and str(prim.GetPath()) not in nodes:
            pending.append(prim)
            prim = prim.GetParent()
        node = root if prim.IsPseudoRoot() else nodes[str(prim.GetPath())]
        for prim in reversed(pending):
            node = _node_of(prim, node)
        return node

    def _node_of(prim, parent: _Node) -> _Node:
        """Make (and remember) the node of ``prim`` under its parent's node ``parent``."""
        key = str(prim.GetPath())
        trs, matrix = _local(prim, time) if prim.IsA(UsdGeom.Xformable) else (None, None)
        stage_root = prim == default_prim and parent is root and np.array_equal(matrix, np.eye(4))
        if matrix is None or stage_root:       # a Scope, or /World: nothing to place
            nodes[key] = parent
            return parent
        node = _Node(prim.GetDisplayName() or prim.GetName())
        if trs is not None:
            node.json.update(trs)
        elif not np.allclose(matrix, np.eye(4), rtol=0, atol=0):
            node.json["matrix"] = [float(v) for v in matrix.T.reshape(-1)]
        parent.children.append(node)
        nodes[key] = node
        return node

    default_prim = reader.stage.GetDefaultPrim()
    lights: list[dict] = []
    for prim, kind in placed:
        _, matrix = _local(prim, time)
        parent_prim = prim.GetParent()
        attach = (np.array_equal(matrix, np.eye(4)) and not prim.GetChildren() and not parent_prim.IsPseudoRoot()
                  and parent_prim.IsA(UsdGeom.Xformable) and node_for(parent_prim) is not root)
        host = node_for(parent_prim) if attach else node_for(prim)
        if kind == "mesh":
            for part in parts[str(prim.GetPath())]:
                host.primitives.append(writer.primitive(part.primitive, material_index.get(part.material)))
        elif kind == "camera":
            if attach and "camera" in host.json:
                host = node_for(prim)
            host.json["camera"] = writer.add("cameras", read_camera(prim, reader.warn, reader.fail))
        else:
            light = read_light(prim, reader.warn)
            if light is None:
                continue
            if attach and "extensions" in host.json:
                host = node_for(prim)
            lights.append(light)
            host.json["extensions"] = {KHR_LIGHTS_PUNCTUAL: {"light": len(lights) - 1}}
    if lights:
        writer.json.setdefault("extensions", {})[KHR_LIGHTS_PUNCTUAL] = {"lights": lights}
        writer.used.add(KHR_LIGHTS_PUNCTUAL)

    correction = reader.correction
    roots = root.children
    if not np.array_equal(correction, np.eye(4)):
        wrapper = _Node("stage units and up axis")
        wrapper.json["matrix"] = [float(v) for v in correction.T.reshape(-1)]
        wrapper.children = roots
        roots = [wrapper]
    writer.json["scenes"] = [{"nodes": [_emit(writer, node) for node in roots]}]
    writer.json["scene"] = 0

    layer_data = reader.stage.GetRootLayer().customLayerData
    if JSON_KEY in layer_data:
        kept = kept_json(layer_data[JSON_KEY], str(source), f"customLayerData {JSON_KEY}")
        if "copyright" in kept:
            writer.json["asset"]["copyright"] = kept["copyright"]
        if "extras" in kept:
            writer.json["extras"] = kept["extras"]
    with NewFiles() as created:   # any failure below removes the textures and files written so far
        _write_textures(writer, table, target, reader, created)
        kind = "glb" if target.suffix.lower() == ".glb" else "gltf"
        bin_name = f"{target.stem}.bin"
        document = writer.document(None if kind == "glb" else bin_name)
        _save(document, writer, target, kind, bin_name, created)
        diagnostics = validate_path(target)
        errors = [d for d in diagnostics if d.severity == ERROR]
        if errors:
            raise UsageError(f"{source}: the converted glTF is invalid, nothing written: {errors[0].format()}")
    return reader.warnings() + [d.format() for d in diagnostics if d.severity == WARNING]


def _emit(writer: GltfWriter, top: _Node) -> int:
    """Add ``top`` and its descendants as glTF nodes, parents first (depth first, in a loop)."""
    stack, first = [(top, None)], None
    while stack:
        node, parent = stack.pop()
        item = dict(node.json)
        if node.primitives:
            item["mesh"] = writer.add("meshes", {"primitives": node.primitives, **({"name": item["name"]}
                                                                                  if "name" in item else {})})
        index = writer.add("nodes", item)
        if parent is None:
            first = index
        else:
            writer.json["nodes"][parent].setdefault("children", []).append(index)
        stack.extend((child, index) for child in reversed(node.children))
    return first


def _note_extensions(material: dict, used: set[str]) -> None:
    """Every extension name in a material, nested ones (KHR_texture_transform) included."""
    stack = [material]
    while stack:
        item = stack.pop()
        if isinstance(item, dict):
            used.update((item.get("extensions") or {}).keys())
            stack.extend(item.values())
        elif isinstance(item, list):
            stack.extend(item)


def _write_textures(writer: GltfWriter, table, target: Path, reader, created: NewFiles) -> None:
    """glTF textures, samplers and images for the stage's texture table.

    Every texture has passed the stage reader's confinement check (:mod:`burnish.scene.usd.confine`);
    it is read again here with the size limit of the asset's budget.
    """
    from burnish.scene.confine import ConfinementError, read_file
    from burnish.scene.usd import read_asset_bytes

    def read(source, packaged: bool) -> bytes:
        try:
            if packaged:
                return read_asset_bytes(source.asset, reader.budget.left)
            return read_file(Path(source.asset), reader.budget.left, name=f"texture @{source.authored}@")
        except (ConfinementError, OSError) as error:
            reader.fail(f"texture @{source.authored}@: {error}" if isinstance(error, OSError) else str(error))

    images: dict[str, int] = {}
    samplers: dict[tuple, int] = {}
    folder = target.parent.resolve()
    for source in table.sources:
        if source.asset not in images:
            packaged = source.asset.endswith("]") and "[" in source.asset
            path = Path(source.asset)
            suffix = Path(source.asset.rstrip("]").rpartition("[")[2] if packaged else source.asset).suffix.lower()
            if suffix not in IMAGE_MIME:
                reader.warn(f"texture @{source.authored}@ is a {suffix or 'suffix-less'} file; glTF allows PNG and "
                            "JPEG only, it is copied unchanged")
            if target.suffix.lower() == ".glb":
                data = read(source, packaged)
                image = {"bufferView": writer.view(data), "mimeType": IMAGE_MIME.get(suffix, "image/png")}
            elif not packaged and path.resolve().is_relative_to(folder):
                image = {"uri": quote(path.resolve().relative_to(folder).as_posix())}
            else:
                from burnish.tools.usd.from_gltf import copy_once

                name = Path(source.asset.rstrip("]").rpartition("[")[2]).name if packaged else path.name
                destination = folder / f"{target.stem}_textures" / name
                copy_once(read(source, packaged), destination, created)
                image = {"uri": quote(destination.relative_to(folder).as_posix())}
            images[source.asset] = writer.add("images", image)
        sampler = {"wrapS": source.wrap_s, "wrapT": source.wrap_t, **source.filters}
        key = tuple(sorted(sampler.items()))
        if key not in samplers:
            samplers[key] = writer.add("samplers", sampler)
        writer.add("textures", {"source": images[source.asset], "sampler": samplers[key]})


def _save(document: dict, writer: GltfWriter, target: Path, kind: str, bin_name: str, created: NewFiles) -> None:
    """Write the .glb, or the .gltf and its .bin (each atomically, each recorded in ``created``)."""
    text = json.dumps(document, indent=1, ensure_ascii=False).encode("utf-8")
    if kind == "glb":
        text += b" " * (-len(text) % 4)
        chunks = struct.pack("<II", len(text), GLB_JSON) + text
        if writer.binary:
            binary = bytes(writer.binary) + b"\0" * (-len(writer.binary) % 4)
            chunks += struct.pack("<II", len(binary), GLB_BIN) + binary
        _write(created, target, struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks)
        return
    if writer.binary:
        _write(created, target.parent / bin_name, bytes(writer.binary))
    _write(created, target, text)


def _write(created: NewFiles, path: Path, data: bytes) -> None:
    created.file(path)
    with replace_from_temporary(path) as partial:
        partial.write_bytes(data)
