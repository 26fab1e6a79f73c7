"""Validation of EXT_materials_scratched_anisotropy assets: schema plus semantic rules.

The checks are the ones the spec's "Schema" section and CONTRACT.md define:

* every material's ``EXT_materials_scratched_anisotropy`` object against
  ``schema/material.EXT_materials_scratched_anisotropy.schema.json`` (JSON Schema
  draft 2020-12, ``$ref``s resolved offline against ``schema/core/``);
* the rules a schema cannot express: NORMAL and TANGENT on every primitive that
  uses the extension, the scratch map's ``TEXCOORD_n`` present on those
  primitives, texture and image indices that resolve, no NaN or Infinity
  anywhere in the JSON, the extension listed in ``extensionsUsed`` and never in
  ``extensionsRequired``;
* warnings (not errors) for properties that the chosen distribution ignores and
  for unknown properties (the schema, like the core glTF schemas, allows them).

Inputs are ``.gltf`` and ``.glb`` files (the GLB container is parsed and checked
byte by byte) and bare JSON files holding one material or one extension object,
as in ``schema/examples``. Each problem is a :class:`Diagnostic` whose text form
is ``FILE: /json/pointer: message (allowed: ...)``.

``jsonschema`` and ``referencing`` are imported when the first schema check runs.
"""

from __future__ import annotations

from pathlib import Path

from burnish.tools.validate.report import ERROR, EXTENSION, KHR_TEXTURE_TRANSFORM, Diagnostic, unique
from burnish.tools.validate.schema import validate_extension_object, validate_material
from burnish.tools.validate.values import (find_non_finite, index_message, json_type, non_finite_message,
                                           pointer_join, preview)


def _is_index(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value >= 0


def _object(value) -> dict:
    """``value`` if it is a JSON object, else an empty one (shape errors are reported elsewhere)."""
    return value if isinstance(value, dict) else {}


class _Document:
    """A glTF document's top-level arrays, each checked for shape once."""

    def __init__(self, document: dict, file: str):
        self.document, self.file = document, file
        self.diagnostics: list[Diagnostic] = []
        self._arrays: dict[str, list] = {}

    def array(self, name: str) -> list:
        if name not in self._arrays:
            value = self.document.get(name, [])
            if not isinstance(value, list):
                self.diagnostics.append(Diagnostic(
                    ERROR, self.file, f"/{name}", f"{preview(value)} is {json_type(value)}, expected an array"))
                value = []
            self._arrays[name] = value
        return self._arrays[name]

    def error(self, pointer: str, message: str) -> None:
        self.diagnostics.append(Diagnostic(ERROR, self.file, pointer, message))


def validate_document(document, *, file: str, glb: bool = False,
                      bin_chunk_bytes: int | None = None) -> list[Diagnostic]:
    """Check a parsed glTF document (a ``.gltf`` file or a GLB's JSON chunk).

    Parameters
    ----------
    document : object
        Parsed JSON; NaN and Infinity are reported by :func:`validate_json`, not here.
    file : str
        Name used in the diagnostics.
    glb : bool
        The document is a GLB's JSON chunk, so ``buffers[0]`` without ``uri`` is the BIN chunk.
    bin_chunk_bytes : int or None
        Length of the GLB's BIN chunk; None when it has none.
    """
    if not isinstance(document, dict):
        return [Diagnostic(ERROR, file, "", f"the glTF JSON is {json_type(document)}, expected an object")]
    doc = _Document(document, file)
    _check_asset(doc)
    users: dict[int, dict] = {}  # material index -> its extension object
    for index, material in enumerate(doc.array("materials")):
        extensions = _object(_object(material).get("extensions"))
        if EXTENSION not in extensions:
            continue
        users[index] = extension = extensions[EXTENSION]
        where = pointer_join("", "materials", index, "extensions", EXTENSION)
        doc.diagnostics += validate_extension_object(extension, file=file, pointer=where)
        texture_info = _object(extension).get("scratchTexture")
        if isinstance(texture_info, dict):
            _check_texture(doc, texture_info, pointer_join(where, "scratchTexture"), index)
    _check_extension_lists(doc, sorted(users))
    _check_primitives(doc, users)
    _check_uris(doc)
    if glb:
        _check_glb_buffer(doc, bin_chunk_bytes)
    return unique(doc.diagnostics)


def _check_uris(doc: _Document) -> None:
    """Buffer and image URIs: data URIs, or relative paths to files inside the asset's folder.

    The same rules as the loader's (burnish.scene.uris: no scheme other than data:, no
    absolute path, no '..' segment, no escape through a symbolic link, the file exists).
    """
    from burnish.scene.uris import UriError, decode_data_uri, is_data_uri, resolve_path

    folder = Path(doc.file).parent
    for name in ("buffers", "images"):
        for index, item in enumerate(doc.array(name)):
            uri = _object(item).get("uri")
            if not isinstance(uri, str):
                continue
            try:
                if is_data_uri(uri):
                    decode_data_uri(uri)
                else:
                    resolve_path(uri, folder)
            except UriError as error:
                doc.error(pointer_join("", name, index, "uri"), str(error))


def _check_asset(doc: _Document) -> None:
    asset = doc.document.get("asset")
    if asset is None:
        doc.error("", 'missing required property "asset"')
    elif not isinstance(asset, dict):
        doc.error("/asset", f"{preview(asset)} is {json_type(asset)}, expected an object")
    elif not (isinstance(asset.get("version"), str) and asset["version"].startswith("2.")):
        doc.error("/asset/version", f'glTF version {preview(asset.get("version"))} is not supported '
                                    '(allowed: "2.0" or another "2.x")')


def _check_texture(doc: _Document, texture_info: dict, pointer: str, material: int) -> None:
    """``texture_info.index`` names a texture whose image source exists."""
    index = texture_info.get("index")
    if not _is_index(index):
        return  # a schema error already
    textures = doc.array("textures")
    if index >= len(textures):
        doc.error(pointer_join(pointer, "index"), index_message(index, textures, "texture"))
        return
    texture = textures[index]
    where = f"/textures/{index}"
    if not isinstance(texture, dict):
        doc.error(where, f"{preview(texture)} is {json_type(texture)}, expected a texture object")
        return
    # The image comes from `source` or, with extensions such as KHR_texture_basisu
    # or EXT_texture_webp, from the `source` of one of the texture's extension objects.
    sources = [(pointer_join(where, "source"), texture["source"])] if "source" in texture else []
    for name, extension in _object(texture.get("extensions")).items():
        if isinstance(extension, dict) and "source" in extension:
            sources.append((pointer_join(where, "extensions", name, "source"), extension["source"]))
    if not sources:
        doc.error(where, f"texture {index}, the scratch map of material {material}, has no image "
                         '(allowed: a "source" index into /images)')
    images = doc.array("images")
    for source_pointer, source in sources:
        if not (_is_index(source) and source < len(images)):
            doc.error(source_pointer, index_message(source, images, "image"))


def _check_extension_lists(doc: _Document, users: list[int]) -> None:
    used = doc.array("extensionsUsed")
    if users and EXTENSION not in used:
        which = ", ".join(str(index) for index in users)
        doc.error("/extensionsUsed" if "extensionsUsed" in doc.document else "",
                  f"material{'s' if len(users) > 1 else ''} {which} use{'' if len(users) > 1 else 's'} "
                  f"{EXTENSION} but extensionsUsed does not list it (allowed: add it to extensionsUsed)")
    for position, name in enumerate(doc.array("extensionsRequired")):
        if name == EXTENSION:
            doc.error(f"/extensionsRequired/{position}",
                      f"{EXTENSION} must not be required: renderers that do not know it fall back to "
                      "the core material (allowed: list it in extensionsUsed only)")


def _scratch_tex_coord(extension) -> int | None:
    """The TEXCOORD set the scratch map reads (KHR_texture_transform may override it); None without one."""
    texture_info = _object(extension).get("scratchTexture")
    if not isinstance(texture_info, dict):
        return None
    tex_coord = texture_info.get("texCoord", 0)
    transform = _object(_object(texture_info.get("extensions")).get(KHR_TEXTURE_TRANSFORM))
    tex_coord = transform.get("texCoord", tex_coord)
    return tex_coord if _is_index(tex_coord) else None


def _check_primitives(doc: _Document, users: dict[int, dict]) -> None:
    """NORMAL, TANGENT and the scratch map's TEXCOORD_n on every primitive that uses the extension."""
    if not users:
        return
    accessors = doc.array("accessors")
    tex_coords = {index: _scratch_tex_coord(extension) for index, extension in users.items()}
    for mesh_index, mesh in enumerate(doc.array("meshes")):
        primitives = _object(mesh).get("primitives")
        for primitive_index, primitive in enumerate(primitives if isinstance(primitives, list) else []):
            material = _object(primitive).get("material")
            if not (_is_index(material) and material in users):
                continue
            where = f"/meshes/{mesh_index}/primitives/{primitive_index}/attributes"
            attributes = _object(primitive.get("attributes"))
            needed = {name: f"material {material} uses {EXTENSION}, which needs NORMAL and TANGENT; "
                            f"`burnish tangents {doc.file} -o OUT` writes MikkTSpace ones"
                      for name in ("NORMAL", "TANGENT")}
            tex_coord = tex_coords[material]
            if tex_coord is not None:
                sets = ", ".join(sorted(a for a in attributes if a.startswith("TEXCOORD_"))) or "none"
                needed[f"TEXCOORD_{tex_coord}"] = (
                    f"the scratch map of material {material} reads texCoord {tex_coord}; "
                    f"allowed: add TEXCOORD_{tex_coord} or use one of the primitive's sets: {sets}")
            for name, reason in needed.items():
                if name not in attributes:
                    doc.error(where, f"missing {name} ({reason})")
                    continue
                accessor = attributes[name]
                if not (_is_index(accessor) and accessor < len(accessors)):
                    doc.error(pointer_join(where, name), index_message(accessor, accessors, "accessor"))
                    continue
                kind = _object(accessors[accessor]).get("type")
                if name == "TANGENT" and kind not in (None, "VEC4"):
                    doc.error(f"/accessors/{accessor}/type",
                              f"{preview(kind)} is not a TANGENT accessor type "
                              '(allowed: "VEC4": xyz the tangent, w the bitangent sign)')


def _check_glb_buffer(doc: _Document, bin_chunk_bytes: int | None) -> None:
    """A GLB's first buffer without ``uri`` is its BIN chunk and must fit in it (glTF 2.0 §4.4.3.3)."""
    buffers = doc.array("buffers")
    if not buffers or not isinstance(buffers[0], dict) or "uri" in buffers[0]:
        return
    if bin_chunk_bytes is None:
        doc.error("/buffers/0", "buffer 0 has no uri, so it is the GLB's BIN chunk, but the file has no "
                                "BIN chunk")
        return
    length = buffers[0].get("byteLength")
    if isinstance(length, (int, float)) and not isinstance(length, bool) and length > bin_chunk_bytes:
        doc.error("/buffers/0/byteLength", f"{preview(length)} is more than the BIN chunk holds "
                                           f"(allowed: 0 … {bin_chunk_bytes})")


def validate_json(document, *, file: str, kind: str, bin_chunk_bytes: int | None = None) -> list[Diagnostic]:
    """All checks of one parsed JSON value read as ``kind`` ("gltf", "glb", "material", "extension")."""
    diagnostics = [Diagnostic(ERROR, file, where, non_finite_message(value))
                   for where, value in find_non_finite(document)]
    if kind in ("gltf", "glb"):
        diagnostics += validate_document(document, file=file, glb=kind == "glb",
                                         bin_chunk_bytes=bin_chunk_bytes)
    elif kind == "material":
        diagnostics += validate_material(document, file=file)
    else:
        diagnostics += validate_extension_object(document, file=file)
    from burnish.tools.validate.traps import refine  # authoring traps: near misses, the renderer's rules

    return refine(document, file=file, kind=kind, diagnostics=diagnostics)
