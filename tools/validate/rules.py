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

import functools
import json
import math
import struct
import sys
from dataclasses import dataclass
from pathlib import Path

from burnish.errors import UsageError
from burnish.schema import CORE_SCHEMAS, MATERIAL_SCHEMA
from burnish.tools.json_limits import check_depth

EXTENSION = "EXT_materials_scratched_anisotropy"
KHR_TEXTURE_TRANSFORM = "KHR_texture_transform"
KHR_MATERIALS_ANISOTROPY = "KHR_materials_anisotropy"

ERROR = "error"
WARNING = "warning"

# USD stages: ``burnish validate`` hands these to ``burnish.tools.usd.validate`` (usd-core).
USD_SUFFIXES = (".usda", ".usdc", ".usd", ".usdz")

# Input kinds. "auto" picks one from the file name and contents (see detect_kind).
KINDS = ("auto", "gltf", "glb", "material", "extension")

# Top-level keys of a core glTF 2.0 material; any of them marks a bare JSON file
# as a material rather than an extension object.
CORE_MATERIAL_KEYS = frozenset({
    "name", "pbrMetallicRoughness", "normalTexture", "occlusionTexture", "emissiveTexture",
    "emissiveFactor", "alphaMode", "alphaCutoff", "doubleSided",
})

# Which distribution reads which property (CONTRACT.md property table).
DISTRIBUTION_PROPERTIES = {"exponents": "ashikhmin-shirley", "wardRoughness": "ward"}
DEFAULT_DISTRIBUTION = "ashikhmin-shirley"

# GLB container layout, glTF 2.0 specification §4.4 "Binary glTF Layout".
GLB_MAGIC = b"glTF"
GLB_VERSION = 2
GLB_HEADER_BYTES = 12          # uint32 magic, uint32 version, uint32 length
GLB_CHUNK_HEADER_BYTES = 8     # uint32 chunkLength, uint32 chunkType
GLB_ALIGNMENT = 4              # every chunk starts and ends on a 4-byte boundary
GLB_CHUNK_JSON = 0x4E4F534A    # "JSON" read as a little-endian uint32
GLB_CHUNK_BIN = 0x004E4942     # "BIN\0" read as a little-endian uint32

UTF8_BOM = b"\xef\xbb\xbf"
VALUE_PREVIEW_CHARS = 60       # longest JSON value quoted inside a message


@dataclass(frozen=True)
class Diagnostic:
    """One problem found in one file.

    Attributes
    ----------
    severity : str
        ``"error"`` or ``"warning"``.
    file : str
        The file as it was named on the command line.
    pointer : str
        RFC 6901 JSON pointer into the file's JSON (the GLB's JSON chunk);
        ``""`` for the whole file, e.g. a GLB container error whose message
        names the byte offset instead.
    message : str
        What is wrong, with the allowed values where there are any.
    """

    severity: str
    file: str
    pointer: str
    message: str

    def format(self, *, with_file: bool = True) -> str:
        """The text form: ``FILE: POINTER: [warning: ]MESSAGE``."""
        parts = [self.file] if with_file else []
        if self.pointer:
            parts.append(self.pointer)
        parts.append(f"warning: {self.message}" if self.severity == WARNING else self.message)
        return ": ".join(parts)

    def as_dict(self) -> dict:
        """The ``--json`` form: ``{severity, file, pointer, message}``."""
        return {"severity": self.severity, "file": self.file, "pointer": self.pointer,
                "message": self.message}


# --------------------------------------------------------------------------- JSON


class NonFinite(float):
    """A NaN or ±Infinity read from JSON, remembering how the file spelled it.

    Python's ``json`` accepts ``NaN``, ``Infinity`` and ``-Infinity`` (which
    JSON does not) and turns literals such as ``1e999`` into ``inf``; the
    parser hooks below return this subclass instead so the value can be found
    and reported by its JSON pointer.
    """

    text: str

    def __new__(cls, text: str) -> "NonFinite":
        value = super().__new__(cls, float(text))
        value.text = text
        return value


def _parse_float(text: str) -> float:
    value = float(text)
    return value if math.isfinite(value) else NonFinite(text)


def _parse_int(text: str) -> int:
    """An integer literal; one beyond float64's range (a 400-digit literal) becomes a NonFinite."""
    value = int(text)
    return value if abs(value) <= MAX_FLOAT_INTEGER else NonFinite(text)


MAX_FLOAT_INTEGER = int(sys.float_info.max)


def loads(text: str):
    """Parse JSON text, turning NaN, ±Infinity and overflowing literals into :class:`NonFinite`.

    Nesting beyond ``json_limits.MAX_DEPTH`` raises ``json_limits.TooDeep`` (a ``ValueError``)
    before parsing. Raises ``json.JSONDecodeError`` or ``ValueError`` like ``json.loads``.
    """
    check_depth(text)
    return json.loads(text, parse_constant=NonFinite, parse_float=_parse_float, parse_int=_parse_int)


def pointer_join(pointer: str, *tokens) -> str:
    """Append reference tokens to a JSON pointer, escaping ``~`` and ``/`` (RFC 6901 §3)."""
    for token in tokens:
        pointer += "/" + str(token).replace("~", "~0").replace("/", "~1")
    return pointer


def find_non_finite(document, pointer: str = "") -> list[tuple[str, NonFinite]]:
    """Every :class:`NonFinite` in a parsed JSON tree, as ``(pointer, value)`` in document order."""
    found = []
    stack = [(pointer, document)]
    while stack:
        where, value = stack.pop()
        if isinstance(value, NonFinite):
            found.append((where, value))
        elif isinstance(value, dict):
            stack.extend((pointer_join(where, key), item) for key, item in reversed(value.items()))
        elif isinstance(value, list):
            stack.extend((pointer_join(where, index), item)
                         for index, item in reversed(list(enumerate(value))))
    return found


def _non_finite_message(value: NonFinite) -> str:
    if value.text in ("NaN", "Infinity", "-Infinity"):
        return f"{value.text} is not a finite number (allowed: finite numbers; JSON has no NaN or Infinity)"
    text = value.text if len(value.text) <= 40 else f"{value.text[:20]}… ({len(value.text)} characters)"
    return f"{text} overflows to {'-' if value < 0 else ''}Infinity (allowed: finite numbers)"


def preview(value) -> str:
    """A value as it would appear in JSON, shortened for a message."""
    if isinstance(value, NonFinite):
        return value.text if len(value.text) <= VALUE_PREVIEW_CHARS else value.text[:VALUE_PREVIEW_CHARS - 1] + "…"
    if isinstance(value, bool) or value is None:
        return json.dumps(value)
    if isinstance(value, (int, float)):
        return _number(value)
    text = json.dumps(value, ensure_ascii=False, default=str)
    if len(text) > VALUE_PREVIEW_CHARS:
        text = text[:VALUE_PREVIEW_CHARS - 1] + "…"
    return text


def _number(value) -> str:
    """``0.0`` → ``0``, ``100000.0`` → ``100000``; other numbers as Python writes them."""
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e16:
        return str(int(value))
    return repr(value)


def _json_type(value) -> str:
    if isinstance(value, bool):
        return "a boolean"
    if value is None:
        return "null"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "an array"
    return "an object"


# ----------------------------------------------------------------- schema checks


@functools.lru_cache(maxsize=1)
def schema_registry():
    """An offline ``referencing`` registry of the extension schema and ``schema/core/*.schema.json``.

    Each schema is stored under its ``$id``. There is no retrieval function, so
    a ``$ref`` to anything else fails instead of going to the network.
    """
    from referencing import Registry, Resource

    resources = []
    for path in [*sorted(CORE_SCHEMAS.glob("*.schema.json")), MATERIAL_SCHEMA]:
        contents = json.loads(path.read_text(encoding="utf-8"))
        resources.append((contents["$id"], Resource.from_contents(contents)))
    return Registry().with_resources(resources)


@functools.lru_cache(maxsize=1)
def schema_validator():
    """The draft 2020-12 validator of one extension object, resolving ``$ref``s with :func:`schema_registry`."""
    from jsonschema import Draft202012Validator

    schema = json.loads(MATERIAL_SCHEMA.read_text(encoding="utf-8"))
    Draft202012Validator.check_schema(schema)
    return Draft202012Validator(schema, registry=schema_registry())


def _declared_properties(schema: dict) -> list[str]:
    """Names in ``properties`` of a schema and of the schemas it includes through ``allOf``/``$ref``."""
    names: dict[str, None] = {}

    def collect(node: dict, resolver) -> None:
        names.update(dict.fromkeys(node.get("properties", {})))
        for sub in node.get("allOf", []):
            if "$ref" in sub:
                resolved = resolver.lookup(sub["$ref"])
                collect(resolved.contents, resolved.resolver)
            else:
                collect(sub, resolver)

    root = schema_validator().schema
    collect(schema, schema_registry().resolver(base_uri=root["$id"]))
    return list(names)


def _allowed(schema: dict) -> str:
    """The values a (sub)schema allows, in words, for the ``(allowed: ...)`` part of a message."""
    consts = _enum_values(schema)
    if consts is not None:
        return ", ".join(preview(value) for value in consts)
    kind = schema.get("type")
    if kind in ("number", "integer"):
        return _range_text(schema)
    if kind == "boolean":
        return "true, false"
    if kind == "array":
        count = schema.get("minItems")
        items = schema.get("items", {})
        what = {"number": "numbers", "integer": "integers"}.get(items.get("type"), "values")
        if count is not None and count == schema.get("maxItems"):
            head = f"{count} {what}"
        else:
            head = f"an array of {what}"
        item_range = _range_text(items) if items.get("type") in ("number", "integer") else ""
        return f"{head}, each {item_range}" if item_range and "any" not in item_range else head
    return ""


def _range_text(schema: dict) -> str:
    """``0 … 100000``, ``0 < x ≤ 1``, ``integers 0, 1, 2, …`` or ``any finite number``."""
    low, low_strict = schema.get("minimum"), False
    if "exclusiveMinimum" in schema:
        low, low_strict = schema["exclusiveMinimum"], True
    high, high_strict = schema.get("maximum"), False
    if "exclusiveMaximum" in schema:
        high, high_strict = schema["exclusiveMaximum"], True
    integer = schema.get("type") == "integer"
    if low is None and high is None:
        return "any integer" if integer else "any finite number"
    if integer and high is None and not low_strict:
        first = int(low)
        return f"integers {first}, {first + 1}, {first + 2}, …"
    if low is not None and high is not None and not low_strict and not high_strict:
        text = f"{_number(low)} … {_number(high)}"
    elif low is not None and high is not None:
        text = f"{_number(low)} {'<' if low_strict else '≤'} x {'<' if high_strict else '≤'} {_number(high)}"
    elif low is not None:
        text = f"x {'>' if low_strict else '≥'} {_number(low)}"
    else:
        text = f"x {'<' if high_strict else '≤'} {_number(high)}"
    return f"integers {text}" if integer else text


def _enum_values(schema: dict):
    """The closed list of values of an ``enum`` or an ``anyOf`` made only of ``const``s, else None."""
    if "enum" in schema:
        return list(schema["enum"])
    branches = schema.get("anyOf")
    if branches and all("const" in branch for branch in branches):
        return [branch["const"] for branch in branches]
    return None


def _with_allowed(message: str, schema: dict) -> str:
    allowed = _allowed(schema)
    return f"{message} (allowed: {allowed})" if allowed else message


def _schema_error_message(error) -> list[str]:
    """Messages for one jsonschema ``ValidationError`` (``required`` may name several properties)."""
    keyword, limit, instance, schema = error.validator, error.validator_value, error.instance, error.schema
    if keyword == "minimum":
        return [_with_allowed(f"{preview(instance)} is below {_number(limit)}", schema)]
    if keyword == "maximum":
        return [_with_allowed(f"{preview(instance)} is above {_number(limit)}", schema)]
    if keyword == "exclusiveMinimum":
        return [_with_allowed(f"{preview(instance)} is not above {_number(limit)}", schema)]
    if keyword == "exclusiveMaximum":
        return [_with_allowed(f"{preview(instance)} is not below {_number(limit)}", schema)]
    if keyword == "type":
        expected = limit if isinstance(limit, str) else " or ".join(limit)
        if expected == "integer" and isinstance(instance, float):
            return [_with_allowed(f"{preview(instance)} is not an integer", schema)]
        article = "an" if expected[0] in "aeiou" else "a"
        return [_with_allowed(f"{preview(instance)} is {_json_type(instance)}, expected {article} {expected}",
                              schema)]
    if keyword in ("minItems", "maxItems"):
        low, high = schema.get("minItems"), schema.get("maxItems")
        if low is not None and low == high:
            want = f"exactly {low}"
        elif keyword == "minItems":
            want = f"at least {limit}"
        else:
            want = f"at most {limit}"
        count = len(instance)
        return [_with_allowed(f"has {count} item{'s' if count != 1 else ''}, expected {want}", schema)]
    if keyword == "required":
        return [f'missing required property "{name}"' for name in limit if name not in instance]
    if keyword in ("enum", "anyOf", "const") and _enum_values(schema) is not None:
        return [_with_allowed(f"{preview(instance)} is not one of the allowed values", schema)]
    return [error.message]


def _path_key(error) -> tuple:
    """Sort key putting errors in document order (array indices numerically)."""
    return tuple((0, token, "") if isinstance(token, int) else (1, 0, str(token))
                 for token in error.absolute_path)


def validate_extension_object(extension, *, file: str, pointer: str = "") -> list[Diagnostic]:
    """Check one ``EXT_materials_scratched_anisotropy`` object: schema, then the warnings.

    Parameters
    ----------
    extension : object
        The parsed JSON value (normally a dict).
    file : str
        Name used in the diagnostics.
    pointer : str
        JSON pointer of ``extension`` inside ``file``.

    NaN and Infinity are not reported here (the document-wide scan in
    :func:`validate_json` does that); schema errors about them are dropped.
    """
    diagnostics, extension, cut = _cut_long_arrays(extension, file, pointer)
    errors = sorted(schema_validator().iter_errors(extension), key=_path_key)
    for error in errors:
        if isinstance(error.instance, NonFinite):
            continue
        if error.validator == "maxItems" and tuple(error.absolute_path) in cut:
            continue   # reported by _cut_long_arrays with the array's true length
        where = pointer_join(pointer, *error.absolute_path)
        for message in _schema_error_message(error):
            diagnostics.append(Diagnostic(ERROR, file, where, message))
    if isinstance(extension, dict):
        diagnostics += _unknown_property_warnings(extension, schema_validator().schema, file, pointer)
        texture = extension.get("scratchTexture")
        if isinstance(texture, dict):
            texture_schema = schema_validator().schema["properties"]["scratchTexture"]
            diagnostics += _unknown_property_warnings(texture, texture_schema, file,
                                                      pointer_join(pointer, "scratchTexture"))
        diagnostics += _distribution_warnings(extension, file, pointer)
    return _unique(diagnostics)


def _cut_long_arrays(extension, file: str, pointer: str):
    """Arrays longer than the schema's ``maxItems``, reported and cut before the schema runs.

    jsonschema checks every item of an array even when its length alone is an error (about
    70 µs per item: a 10^6-item ``exponents`` took 70 s). Here such an array is reported
    once, with its true length, and only its first ``maxItems + 1`` items go to the schema,
    so the time does not grow with the array. Returns (diagnostics, the value to check, the
    cut paths).
    """
    if not isinstance(extension, dict):
        return [], extension, set()
    properties = schema_validator().schema.get("properties", {})
    diagnostics, cut, checked = [], set(), None
    for key, value in extension.items():
        limit = properties.get(key, {}).get("maxItems") if isinstance(properties.get(key), dict) else None
        if isinstance(value, list) and limit is not None and len(value) > limit:
            checked = dict(extension) if checked is None else checked
            checked[key] = value[:limit + 1]
            cut.add((key,))
            low = properties[key].get("minItems")
            want = f"exactly {limit}" if low == limit else f"at most {limit}"
            diagnostics.append(Diagnostic(ERROR, file, pointer_join(pointer, key),
                                          _with_allowed(f"has {len(value)} items, expected {want}", properties[key])))
    return diagnostics, (extension if checked is None else checked), cut


def _unknown_property_warnings(value: dict, schema: dict, file: str, pointer: str) -> list[Diagnostic]:
    known = _declared_properties(schema)
    allowed = ", ".join(known)
    return [Diagnostic(WARNING, file, pointer_join(pointer, name),
                       f'unknown property "{name}" is ignored (allowed: {allowed})')
            for name in value if name not in known]


def _distribution_warnings(extension: dict, file: str, pointer: str) -> list[Diagnostic]:
    distribution = extension.get("distribution", DEFAULT_DISTRIBUTION)
    if distribution not in _enum_values(schema_validator().schema["properties"]["distribution"]):
        return []  # already a schema error
    diagnostics = []
    for name, user in DISTRIBUTION_PROPERTIES.items():
        if name in extension and distribution != user:
            diagnostics.append(Diagnostic(
                WARNING, file, pointer_join(pointer, name),
                f'{name} is ignored with distribution "{distribution}" (it applies to "{user}" only)'))
    rotation = extension.get("rotation", 0)
    if (distribution == "ggx" and isinstance(rotation, (int, float))
            and not isinstance(rotation, (bool, NonFinite)) and rotation != 0):
        diagnostics.append(Diagnostic(
            WARNING, file, pointer_join(pointer, "rotation"),
            f'rotation is ignored with distribution "ggx" (ggx takes its rotation from '
            f'{KHR_MATERIALS_ANISOTROPY} anisotropyRotation)'))
    return diagnostics


def validate_material(material, *, file: str, pointer: str = "") -> list[Diagnostic]:
    """Check a bare material object: it must carry the extension, which is then checked."""
    if not isinstance(material, dict):
        return [Diagnostic(ERROR, file, pointer, f"{preview(material)} is {_json_type(material)}, "
                                                 "expected a material object")]
    extensions = material.get("extensions")
    if not isinstance(extensions, dict) or EXTENSION not in extensions:
        return [Diagnostic(ERROR, file, pointer_join(pointer, "extensions"),
                           f"the material has no {EXTENSION} object (nothing to check)")]
    return validate_extension_object(extensions[EXTENSION], file=file,
                                     pointer=pointer_join(pointer, "extensions", EXTENSION))


# -------------------------------------------------------------- document checks


def _is_index(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value >= 0


def _object(value) -> dict:
    """``value`` if it is a JSON object, else an empty one (shape errors are reported elsewhere)."""
    return value if isinstance(value, dict) else {}


def index_message(value, array: list, noun: str) -> str:
    """``5 is not a texture index (the asset has 2 textures; allowed: 0 … 1)``."""
    if not array:
        return f"{preview(value)} is not a {noun} index (the asset has no {noun}s)"
    count = f"{len(array)} {noun}{'' if len(array) == 1 else 's'}"
    return f"{preview(value)} is not a{'n' if noun[0] in 'aeiou' else ''} {noun} index " \
           f"(the asset has {count}; allowed: 0 … {len(array) - 1})"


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
                    ERROR, self.file, f"/{name}", f"{preview(value)} is {_json_type(value)}, expected an array"))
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
        return [Diagnostic(ERROR, file, "", f"the glTF JSON is {_json_type(document)}, expected an object")]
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
    return _unique(doc.diagnostics)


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
        doc.error("/asset", f"{preview(asset)} is {_json_type(asset)}, expected an object")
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
        doc.error(where, f"{preview(texture)} is {_json_type(texture)}, expected a texture object")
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


def _unique(diagnostics: list[Diagnostic]) -> list[Diagnostic]:
    """Drop repeats (two materials sharing one broken texture), keeping the first."""
    return list(dict.fromkeys(diagnostics))


# --------------------------------------------------------------------- reading


class GlbError(Exception):
    """A GLB container problem at a byte offset."""

    def __init__(self, offset: int, message: str):
        super().__init__(f"byte offset {offset}: {message}")
        self.offset = offset


@dataclass
class GlbChunks:
    """What :func:`parse_glb` found.

    Attributes
    ----------
    json_offset : int
        Byte offset of the JSON chunk's data in the file.
    json_bytes : bytes
        The JSON chunk's data (padding included).
    bin_length : int or None
        Declared length of the BIN chunk; None when there is none.
    bin_offset : int or None
        Byte offset of the BIN chunk's data in the file; None when there is none.
        The data may be shorter than ``bin_length`` when the file is truncated.
    problems : list of GlbError
        Container problems that still leave the JSON readable.
    """

    json_offset: int
    json_bytes: bytes
    bin_length: int | None
    problems: list[GlbError]
    bin_offset: int | None = None


def parse_glb(data: bytes) -> GlbChunks:
    """Split a GLB file into its chunks (glTF 2.0 §4.4 "Binary glTF Layout").

    Raises :class:`GlbError` when no JSON can be read (truncated header, wrong
    magic or version, a missing or truncated JSON chunk). Problems that leave
    the JSON readable (header length against file size, chunk alignment, a
    truncated BIN chunk, chunk order) come back in ``problems``.
    """
    problems: list[GlbError] = []
    if len(data) < GLB_HEADER_BYTES:
        raise GlbError(len(data), f"file ends inside the {GLB_HEADER_BYTES}-byte GLB header (truncated)")
    magic = data[:4]
    version, length = struct.unpack_from("<II", data, 4)
    if magic != GLB_MAGIC:
        raise GlbError(0, f"not a GLB file: magic is {magic!r}, expected b'glTF'")
    if version != GLB_VERSION:
        raise GlbError(4, f"GLB version {version} is not supported (allowed: {GLB_VERSION})")
    end = len(data)
    if length > len(data):
        problems.append(GlbError(len(data), f"file ends here but the GLB header declares {length} bytes "
                                            "(truncated)"))
    elif length < len(data):
        problems.append(GlbError(length, f"{len(data) - length} bytes after the {length} bytes that the "
                                         "GLB header declares"))
        end = length

    json_chunk = None
    bin_length = bin_offset = None
    offset, index = GLB_HEADER_BYTES, 0
    while offset < end:
        if end - offset < GLB_CHUNK_HEADER_BYTES:
            error = GlbError(offset, "file ends inside a chunk header (truncated)")
            if index == 0:
                raise error
            problems.append(error)
            break
        chunk_length, chunk_type = struct.unpack_from("<II", data, offset)
        start = offset + GLB_CHUNK_HEADER_BYTES
        name = {GLB_CHUNK_JSON: "JSON", GLB_CHUNK_BIN: "BIN"}.get(chunk_type, f"0x{chunk_type:08X}")
        if index == 0 and chunk_type != GLB_CHUNK_JSON:
            raise GlbError(offset, f"the first chunk is {name}, expected JSON")
        if index > 0 and chunk_type == GLB_CHUNK_JSON:
            problems.append(GlbError(offset, "a second JSON chunk (only the first is read)"))
        if chunk_type == GLB_CHUNK_BIN:
            if index != 1:
                problems.append(GlbError(offset, "the BIN chunk must be the second chunk"))
            elif bin_length is None:
                bin_length, bin_offset = chunk_length, start
        if chunk_length % GLB_ALIGNMENT:
            problems.append(GlbError(offset, f"{name} chunk length {chunk_length} is not a multiple of "
                                             f"{GLB_ALIGNMENT}"))
        if start + chunk_length > end:
            error = GlbError(offset, f"{name} chunk declares {chunk_length} bytes but only {end - start} "
                                     "remain (truncated)")
            if index == 0:
                raise error
            problems.append(error)
            break
        if index == 0:
            json_chunk = (start, data[start:start + chunk_length])
        # Chunks of unknown types are skipped, as the GLB layout asks of readers.
        offset, index = start + chunk_length, index + 1
    if json_chunk is None:
        raise GlbError(GLB_HEADER_BYTES, "the GLB has no JSON chunk")
    return GlbChunks(json_chunk[0], json_chunk[1], bin_length, problems, bin_offset)


def decode_json(data: bytes, file: str, base_offset: int = 0):
    """Parse UTF-8 JSON bytes; returns ``(document or None, diagnostics)``."""
    diagnostics = []
    if data.startswith(UTF8_BOM):
        diagnostics.append(Diagnostic(ERROR, file, "", f"byte offset {base_offset}: the JSON starts with "
                                                       "a UTF-8 byte-order mark, which glTF forbids"))
        data, base_offset = data[len(UTF8_BOM):], base_offset + len(UTF8_BOM)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        diagnostics.append(Diagnostic(ERROR, file, "", f"byte offset {base_offset + error.start}: "
                                                       "the JSON is not valid UTF-8"))
        return None, diagnostics
    try:
        return loads(text), diagnostics
    except json.JSONDecodeError as error:
        offset = base_offset + len(text[:error.pos].encode("utf-8"))
        diagnostics.append(Diagnostic(ERROR, file, "", f"byte offset {offset} (line {error.lineno}, "
                                                       f"column {error.colno}): invalid JSON: {error.msg}"))
    except RecursionError:
        diagnostics.append(Diagnostic(ERROR, file, "", "the JSON is nested too deeply to read"))
    except ValueError as error:  # e.g. an integer literal longer than Python's digit limit
        diagnostics.append(Diagnostic(ERROR, file, "", f"invalid JSON: {error}"))
    return None, diagnostics


def detect_kind(path: Path, data: bytes, document=None) -> str:
    """Pick how to read a file when ``--as auto``.

    ``.glb``, or any file starting with the GLB magic: GLB. ``.gltf``: glTF JSON.
    Other JSON: a glTF document if it has ``asset``; a material if it has a
    core material property or an ``extensions`` object holding the extension;
    else one extension object.
    """
    suffix = path.suffix.lower()
    if suffix == ".glb" or data.startswith(GLB_MAGIC):
        return "glb"
    if suffix == ".gltf":
        return "gltf"
    if isinstance(document, dict):
        if "asset" in document:
            return "gltf"
        extensions = document.get("extensions")
        if CORE_MATERIAL_KEYS & document.keys() or (isinstance(extensions, dict) and EXTENSION in extensions):
            return "material"
    return "extension"


def validate_json(document, *, file: str, kind: str, bin_chunk_bytes: int | None = None) -> list[Diagnostic]:
    """All checks of one parsed JSON value read as ``kind`` ("gltf", "glb", "material", "extension")."""
    diagnostics = [Diagnostic(ERROR, file, where, _non_finite_message(value))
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


def read_bytes(path: Path) -> bytes:
    """The file's bytes; :class:`UsageError` (exit 2) if it cannot be read."""
    try:
        return path.read_bytes()
    except IsADirectoryError:
        raise UsageError(f"cannot read {path}: it is a directory") from None
    except OSError as error:
        raise UsageError(f"cannot read {path}: {error.strerror or error}") from None


def validate_bytes(data: bytes, *, file: str, kind: str = "auto") -> list[Diagnostic]:
    """Validate a file's contents; ``file`` names it in the diagnostics and picks the kind."""
    if kind not in KINDS:
        raise UsageError(f"unknown input kind {kind!r} (allowed: {', '.join(KINDS)})")
    path = Path(file)
    if kind == "auto" and detect_kind(path, data) == "glb":
        kind = "glb"
    if kind == "glb":
        try:
            chunks = parse_glb(data)
        except GlbError as error:
            return [Diagnostic(ERROR, file, "", str(error))]
        diagnostics = [Diagnostic(ERROR, file, "", str(problem)) for problem in chunks.problems]
        document, decode_problems = decode_json(chunks.json_bytes, file, chunks.json_offset)
        diagnostics += decode_problems
        if document is None:
            return diagnostics
        diagnostics += validate_json(document, file=file, kind="glb", bin_chunk_bytes=chunks.bin_length)
        bin_chunk = None if chunks.bin_offset is None else data[chunks.bin_offset:chunks.bin_offset + chunks.bin_length]
        if not has_errors(diagnostics):   # the loader's own checks (tools/validate_core.py)
            from burnish.tools.validate.core import gltf_loader_diagnostics

            diagnostics += gltf_loader_diagnostics(document, file=file, glb_bin=bin_chunk)
        return diagnostics + scratch_map_warnings(document, file=file, kind="glb", glb_bin=bin_chunk,
                                                  diagnostics=diagnostics)
    document, diagnostics = decode_json(data, file)
    if document is None:
        return diagnostics
    if kind == "auto":
        kind = detect_kind(path, data, document)
    diagnostics += validate_json(document, file=file, kind=kind)
    if kind == "gltf" and not has_errors(diagnostics):   # the loader's own checks (tools/validate_core.py)
        from burnish.tools.validate.core import gltf_loader_diagnostics

        diagnostics += gltf_loader_diagnostics(document, file=file)
    return diagnostics + scratch_map_warnings(document, file=file, kind=kind, diagnostics=diagnostics)


def scratch_map_warnings(document, **context) -> list[Diagnostic]:
    """The scratch maps' pixels checked (burnish.tools.validate.traps); here, not in validate_json,
    so that the loader, which decodes them anyway, does not decode them twice."""
    from burnish.tools.validate.traps import scratch_map_warnings as check

    return check(document, **context)


def validate_path(path: Path | str, *, kind: str = "auto") -> list[Diagnostic]:
    """Read and validate one file.

    Raises
    ------
    UsageError
        The file does not exist or cannot be read (the command exits with 2).
    """
    path = Path(path)
    return validate_bytes(read_bytes(path), file=str(path), kind=kind)


def has_errors(diagnostics: list[Diagnostic]) -> bool:
    return any(d.severity == ERROR for d in diagnostics)
