"""The extension object against its JSON schema, with messages that name the allowed values.

Every material's ``EXT_materials_scratched_anisotropy`` object is checked against
``schema/material.EXT_materials_scratched_anisotropy.schema.json`` (JSON Schema draft 2020-12,
``$ref``s resolved offline against ``schema/core/``), then warned about for properties that the
chosen distribution ignores and for unknown properties (the schema, like the core glTF schemas,
allows them). ``jsonschema`` and ``referencing`` are imported when the first schema check runs.
"""

from __future__ import annotations

import functools
import json

from burnish.schema import CORE_SCHEMAS, MATERIAL_SCHEMA
from burnish.tools.validate.report import ERROR, EXTENSION, KHR_MATERIALS_ANISOTROPY, WARNING, Diagnostic, unique
from burnish.tools.validate.values import NonFinite, json_type, number, pointer_join, preview


# Which distribution reads which property (CONTRACT.md property table).
DISTRIBUTION_PROPERTIES = {"exponents": "ashikhmin-shirley", "wardRoughness": "ward"}
DEFAULT_DISTRIBUTION = "ashikhmin-shirley"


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
        text = f"{number(low)} … {number(high)}"
    elif low is not None and high is not None:
        text = f"{number(low)} {'<' if low_strict else '≤'} x {'<' if high_strict else '≤'} {number(high)}"
    elif low is not None:
        text = f"x {'>' if low_strict else '≥'} {number(low)}"
    else:
        text = f"x {'<' if high_strict else '≤'} {number(high)}"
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
        return [_with_allowed(f"{preview(instance)} is below {number(limit)}", schema)]
    if keyword == "maximum":
        return [_with_allowed(f"{preview(instance)} is above {number(limit)}", schema)]
    if keyword == "exclusiveMinimum":
        return [_with_allowed(f"{preview(instance)} is not above {number(limit)}", schema)]
    if keyword == "exclusiveMaximum":
        return [_with_allowed(f"{preview(instance)} is not below {number(limit)}", schema)]
    if keyword == "type":
        expected = limit if isinstance(limit, str) else " or ".join(limit)
        if expected == "integer" and isinstance(instance, float):
            return [_with_allowed(f"{preview(instance)} is not an integer", schema)]
        article = "an" if expected[0] in "aeiou" else "a"
        return [_with_allowed(f"{preview(instance)} is {json_type(instance)}, expected {article} {expected}",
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
    return unique(diagnostics)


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
        return [Diagnostic(ERROR, file, pointer, f"{preview(material)} is {json_type(material)}, "
                                                 "expected a material object")]
    extensions = material.get("extensions")
    if not isinstance(extensions, dict) or EXTENSION not in extensions:
        return [Diagnostic(ERROR, file, pointer_join(pointer, "extensions"),
                           f"the material has no {EXTENSION} object (nothing to check)")]
    return validate_extension_object(extensions[EXTENSION], file=file,
                                     pointer=pointer_join(pointer, "extensions", EXTENSION))
