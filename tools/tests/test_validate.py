"""Tests of ``burnish validate``: the schema, its examples, the semantic rules, the GLB reader, the CLI.

The semantic rules run on small glTF documents built here and written to
``tmp_path``; each test breaks one thing in an otherwise clean asset and checks
the exact message.
"""

from __future__ import annotations

import base64
import copy
import json
import struct
from pathlib import Path

import pytest

from burnish import cli
from burnish.schema import CORE_SCHEMAS, INVALID_EXAMPLES, MATERIAL_SCHEMA, VALID_EXAMPLES
from burnish.tools.validate.check import validate_path
from burnish.tools.validate.reading import GLB_CHUNK_BIN, GLB_CHUNK_JSON
from burnish.tools.validate.report import EXTENSION, has_errors
from burnish.tools.validate.rules import validate_document
from burnish.tools.validate.schema import schema_registry
from burnish.tools.validate.values import loads

EXT_POINTER = f"/materials/0/extensions/{EXTENSION}"
VALID = sorted(VALID_EXAMPLES.glob("*.json"))
INVALID = sorted(INVALID_EXAMPLES.glob("*.json"))

# CONTRACT.md, "Extension properties": name -> (default, item range or None).
CONTRACT_DEFAULTS = {
    "distribution": "ashikhmin-shirley",
    "exponents": [100, 100],
    "wardRoughness": [0.2, 0.2],
    "rotation": 0,
    "deformation": "smooth",
    "energyConserving": False,
}
CONTRACT_ENUMS = {
    "distribution": ["ashikhmin-shirley", "ward", "ggx"],
    "deformation": ["none", "linear", "smooth"],
}


def expected_lines(example: Path) -> list[str]:
    sidecar = example.with_name(example.stem + ".expected.txt")
    return sidecar.read_text(encoding="utf-8").splitlines() if sidecar.exists() else []


def lines(diagnostics) -> list[str]:
    return [d.format(with_file=False) for d in diagnostics]


def clean_document() -> dict:
    """A glTF document with one material using the extension and one primitive that satisfies every rule."""
    return {
        "asset": {"version": "2.0"},
        "extensionsUsed": [EXTENSION],
        "materials": [{
            "pbrMetallicRoughness": {"metallicFactor": 1.0, "roughnessFactor": 0.5},
            "extensions": {EXTENSION: {
                "distribution": "ashikhmin-shirley",
                "exponents": [200, 50],
                "scratchTexture": {"index": 0, "texCoord": 0},
            }},
        }],
        "textures": [{"source": 0}],
        # A data URI, so the document is self-contained wherever a test writes it
        # (external URIs must name files that exist: see test_image_uris_must_stay_inside_the_folder),
        # and a real 1 × 1 RGB PNG, since validate runs the loader, which decodes it.
        "images": [{"uri": "data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAIAAACQd1PeAAAADElEQVR4nGNoaPgPAAODAgAApfuJAAAAAElFTkSuQmCC"}],
        "accessors": [
            {"type": "VEC3", "componentType": 5126, "count": 3},
            {"type": "VEC3", "componentType": 5126, "count": 3},
            {"type": "VEC4", "componentType": 5126, "count": 3},
            {"type": "VEC2", "componentType": 5126, "count": 3},
        ],
        "meshes": [{"primitives": [{
            "attributes": {"POSITION": 0, "NORMAL": 1, "TANGENT": 2, "TEXCOORD_0": 3},
            "material": 0,
        }]}],
    }


def scratch_texture(document: dict) -> dict:
    return document["materials"][0]["extensions"][EXTENSION]["scratchTexture"]


def write_gltf(tmp_path: Path, document: dict, name: str = "asset.gltf") -> Path:
    path = tmp_path / name
    path.write_text(json.dumps(document), encoding="utf-8")
    return path


def glb_bytes(document: dict, bin_data: bytes | None = None) -> bytes:
    """A GLB container: 12-byte header, space-padded JSON chunk, optional zero-padded BIN chunk."""
    text = json.dumps(document).encode("utf-8")
    text += b" " * (-len(text) % 4)
    body = struct.pack("<II", len(text), GLB_CHUNK_JSON) + text
    if bin_data is not None:
        bin_data += b"\0" * (-len(bin_data) % 4)
        body += struct.pack("<II", len(bin_data), GLB_CHUNK_BIN) + bin_data
    return b"glTF" + struct.pack("<II", 2, 12 + len(body)) + body


def check(path: Path) -> list[str]:
    return lines(validate_path(path))


# ------------------------------------------------------------------ the schema


def test_schema_files_are_draft_2020_12_with_ids_named_like_the_files():
    from jsonschema import Draft202012Validator

    for path in [MATERIAL_SCHEMA, *CORE_SCHEMAS.glob("*.schema.json")]:
        schema = json.loads(path.read_text(encoding="utf-8"))
        assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema", path.name
        assert schema["$id"] == path.name
        Draft202012Validator.check_schema(schema)


def test_schema_properties_document_defaults_and_ranges_of_the_contract():
    schema = json.loads(MATERIAL_SCHEMA.read_text(encoding="utf-8"))
    assert schema["allOf"] == [{"$ref": "glTFProperty.schema.json"}]
    properties = schema["properties"]
    for name, sub in properties.items():
        if name in ("extensions", "extras"):
            continue
        assert sub["description"] and sub["gltf_detailedDescription"], name
    for name, default in CONTRACT_DEFAULTS.items():
        assert properties[name]["default"] == default, name
    for name, values in CONTRACT_ENUMS.items():
        assert [branch["const"] for branch in properties[name]["anyOf"]] == values
    assert properties["exponents"]["items"] == {"type": "number", "minimum": 0, "maximum": 100000}
    assert properties["wardRoughness"]["items"] == {"type": "number", "exclusiveMinimum": 0, "maximum": 1}
    for name in ("exponents", "wardRoughness"):
        assert properties[name]["minItems"] == properties[name]["maxItems"] == 2
    assert properties["energyConserving"]["type"] == "boolean"
    assert properties["scratchTexture"]["allOf"] == [{"$ref": "material.normalTextureInfo.schema.json"}]


def test_schema_registry_resolves_core_refs_offline_and_nothing_else():
    from referencing.exceptions import Unresolvable

    resolver = schema_registry().resolver(base_uri=MATERIAL_SCHEMA.name)
    info = resolver.lookup("material.normalTextureInfo.schema.json").contents
    assert info["properties"]["scale"]["default"] == 1
    with pytest.raises(Unresolvable):
        resolver.lookup("https://registry.khronos.org/glTF/schema/2.0/mesh.schema.json")


# ---------------------------------------------------------------- the examples


def test_examples_cover_every_distribution_and_deformation():
    assert len(VALID) >= 6 and len(INVALID) >= 10
    seen = {"distribution": set(), "deformation": set()}
    for path in VALID:
        value = loads(path.read_text(encoding="utf-8"))
        extension = value.get("extensions", {}).get(EXTENSION, value)
        for name in seen:
            seen[name].add(extension.get(name, CONTRACT_DEFAULTS[name]))
    assert seen == {name: set(values) for name, values in CONTRACT_ENUMS.items()}


@pytest.mark.parametrize("example", VALID, ids=lambda p: p.stem)
def test_valid_example_is_accepted(example):
    diagnostics = validate_path(example)
    assert not has_errors(diagnostics)
    assert lines(diagnostics) == expected_lines(example)


@pytest.mark.parametrize("example", INVALID, ids=lambda p: p.stem)
def test_invalid_example_is_rejected_with_its_documented_message(example):
    expected = expected_lines(example)
    assert expected, f"{example.name} needs a sidecar {example.stem}.expected.txt"
    diagnostics = validate_path(example)
    assert has_errors(diagnostics)
    assert lines(diagnostics) == expected


# ------------------------------------------------------------- semantic rules


def test_clean_gltf_has_no_diagnostics(tmp_path):
    assert check(write_gltf(tmp_path, clean_document())) == []


def test_missing_tangent_is_an_error(tmp_path):
    document = clean_document()
    del document["meshes"][0]["primitives"][0]["attributes"]["TANGENT"]
    assert check(write_gltf(tmp_path, document)) == [
        f"/meshes/0/primitives/0/attributes: missing TANGENT (material 0 uses {EXTENSION}, "
        f"which needs NORMAL and TANGENT; `burnish tangents {tmp_path / 'asset.gltf'} -o OUT` writes MikkTSpace ones)"]


def test_missing_normal_is_an_error(tmp_path):
    document = clean_document()
    del document["meshes"][0]["primitives"][0]["attributes"]["NORMAL"]
    assert check(write_gltf(tmp_path, document))[0].startswith(
        "/meshes/0/primitives/0/attributes: missing NORMAL")


def test_tangent_accessor_must_be_vec4(tmp_path):
    document = clean_document()
    document["accessors"][2]["type"] = "VEC3"
    assert check(write_gltf(tmp_path, document)) == [
        '/accessors/2/type: "VEC3" is not a TANGENT accessor type '
        '(allowed: "VEC4": xyz the tangent, w the bitangent sign)']


def test_missing_texcoord_1_is_an_error(tmp_path):
    document = clean_document()
    scratch_texture(document)["texCoord"] = 1
    assert check(write_gltf(tmp_path, document)) == [
        "/meshes/0/primitives/0/attributes: missing TEXCOORD_1 (the scratch map of material 0 reads "
        "texCoord 1; allowed: add TEXCOORD_1 or use one of the primitive's sets: TEXCOORD_0)"]


def test_texture_transform_texcoord_overrides_the_texture_info(tmp_path):
    document = clean_document()
    scratch_texture(document)["extensions"] = {"KHR_texture_transform": {"texCoord": 1, "rotation": 0.5}}
    assert check(write_gltf(tmp_path, document))[0].startswith(
        "/meshes/0/primitives/0/attributes: missing TEXCOORD_1")


def test_texture_index_out_of_range_is_an_error(tmp_path):
    document = clean_document()
    scratch_texture(document)["index"] = 3
    assert check(write_gltf(tmp_path, document)) == [
        f"{EXT_POINTER}/scratchTexture/index: 3 is not a texture index "
        "(the asset has 1 texture; allowed: 0 … 0)"]


def test_image_index_out_of_range_is_an_error(tmp_path):
    document = clean_document()
    document["textures"][0]["source"] = 2
    assert check(write_gltf(tmp_path, document)) == [
        "/textures/0/source: 2 is not an image index (the asset has 1 image; allowed: 0 … 0)"]


def test_texture_without_image_is_an_error(tmp_path):
    document = clean_document()
    document["textures"][0] = {"sampler": 0}
    assert check(write_gltf(tmp_path, document)) == [
        '/textures/0: texture 0, the scratch map of material 0, has no image '
        '(allowed: a "source" index into /images)']


def test_nan_factor_anywhere_is_an_error_with_its_pointer(tmp_path):
    path = tmp_path / "nan.gltf"
    text = json.dumps(clean_document()).replace('"roughnessFactor": 0.5', '"roughnessFactor": NaN')
    path.write_text(text, encoding="utf-8")
    assert check(path) == [
        "/materials/0/pbrMetallicRoughness/roughnessFactor: NaN is not a finite number "
        "(allowed: finite numbers; JSON has no NaN or Infinity)"]


def test_overflowing_number_counts_as_infinity(tmp_path):
    path = tmp_path / "inf.gltf"
    path.write_text(json.dumps(clean_document()).replace("[200, 50]", "[200, -1e999]"), encoding="utf-8")
    assert check(path) == [f"{EXT_POINTER}/exponents/1: -1e999 overflows to -Infinity (allowed: finite numbers)"]


def test_extension_in_extensions_required_is_an_error(tmp_path):
    document = clean_document()
    document["extensionsRequired"] = ["KHR_texture_transform", EXTENSION]
    assert check(write_gltf(tmp_path, document)) == [
        f"/extensionsRequired/1: {EXTENSION} must not be required: renderers that do not know it "
        "fall back to the core material (allowed: list it in extensionsUsed only)"]


def test_extension_missing_from_extensions_used_is_an_error(tmp_path):
    document = clean_document()
    del document["extensionsUsed"]
    assert check(write_gltf(tmp_path, document)) == [
        f"material 0 uses {EXTENSION} but extensionsUsed does not list it "
        "(allowed: add it to extensionsUsed)"]


def test_schema_errors_inside_a_document_carry_the_full_pointer(tmp_path):
    document = clean_document()
    document["materials"][0]["extensions"][EXTENSION]["exponents"] = [100, -3]
    assert check(write_gltf(tmp_path, document)) == [
        f"{EXT_POINTER}/exponents/1: -3 is below 0 (allowed: 0 … 100000)"]


def test_distribution_mismatch_is_a_warning_only(tmp_path):
    document = clean_document()
    document["materials"][0]["extensions"][EXTENSION]["wardRoughness"] = [0.1, 0.1]
    diagnostics = validate_path(write_gltf(tmp_path, document))
    assert [(d.severity, d.pointer) for d in diagnostics] == [("warning", f"{EXT_POINTER}/wardRoughness")]


def test_malformed_gltf_structure_is_reported_not_raised(tmp_path):
    document = clean_document()
    document["meshes"] = {"primitives": []}
    assert check(write_gltf(tmp_path, document)) == ['/meshes: {"primitives": []} is an object, expected an array']


def test_invalid_json_names_the_byte_offset(tmp_path):
    path = tmp_path / "broken.gltf"
    path.write_bytes(b'{"asset": {"version": "2.0"},\n "materials": [}')
    assert check(path) == ["byte offset 45 (line 2, column 16): invalid JSON: Expecting value"]


# ------------------------------------------------------------------------ GLB


def test_clean_glb_has_no_diagnostics(tmp_path):
    path = tmp_path / "asset.glb"
    path.write_bytes(glb_bytes(clean_document()))
    assert check(path) == []


def test_truncated_glb_names_the_byte_offset(tmp_path):
    data = glb_bytes(clean_document())
    path = tmp_path / "cut.glb"
    path.write_bytes(data[:100])
    json_length = struct.unpack_from("<I", data, 12)[0]
    assert check(path) == [
        f"byte offset 12: JSON chunk declares {json_length} bytes but only 80 remain (truncated)"]


def test_glb_truncated_inside_the_header(tmp_path):
    path = tmp_path / "stub.glb"
    path.write_bytes(b"glTF\x02\x00")
    assert check(path) == ["byte offset 6: file ends inside the 12-byte GLB header (truncated)"]


def test_glb_with_wrong_magic(tmp_path):
    path = tmp_path / "wrong.glb"
    path.write_bytes(b"GLTF" + glb_bytes(clean_document())[4:])
    assert check(path) == ["byte offset 0: not a GLB file: magic is b'GLTF', expected b'glTF'"]


def test_glb_with_truncated_bin_chunk_still_checks_the_json(tmp_path):
    document = clean_document()
    document["buffers"] = [{"byteLength": 32}]
    document["materials"][0]["extensions"][EXTENSION]["exponents"] = [100, -3]
    data = glb_bytes(document, bytes(32))
    path = tmp_path / "short.glb"
    path.write_bytes(data[:-8])
    bin_header = len(data) - 32 - 8
    assert check(path) == [
        f"byte offset {len(data) - 8}: file ends here but the GLB header declares {len(data)} bytes (truncated)",
        f"byte offset {bin_header}: BIN chunk declares 32 bytes but only 24 remain (truncated)",
        f"{EXT_POINTER}/exponents/1: -3 is below 0 (allowed: 0 … 100000)"]


def test_glb_buffer_longer_than_its_bin_chunk(tmp_path):
    document = clean_document()
    document["buffers"] = [{"byteLength": 64}]
    path = tmp_path / "small-bin.glb"
    path.write_bytes(glb_bytes(document, bytes(32)))
    assert check(path) == ["/buffers/0/byteLength: 64 is more than the BIN chunk holds (allowed: 0 … 32)"]


# ------------------------------------------------------------------------ CLI


@pytest.fixture(autouse=True)
def only_validate_command(monkeypatch):
    """Run ``burnish.cli.main`` with this command alone, so other commands' imports cannot interfere."""
    assert "burnish.tools.validate.cli" in cli.COMMAND_MODULES
    monkeypatch.setattr(cli, "COMMAND_MODULES", ("burnish.tools.validate.cli",))


def run_cli(capsys, *args) -> tuple[int, str, str]:
    code = cli.main(["validate", *map(str, args)])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_cli_exit_codes_and_output_lines(tmp_path, capsys):
    good = write_gltf(tmp_path, clean_document(), "good.gltf")
    bad_document = clean_document()
    del bad_document["meshes"][0]["primitives"][0]["attributes"]["TANGENT"]
    bad = write_gltf(tmp_path, bad_document, "bad.gltf")

    code, out, err = run_cli(capsys, good)
    assert (code, out) == (0, "")
    assert "1 file checked: 0 errors, 0 warnings" in err

    code, out, err = run_cli(capsys, good, bad)
    assert code == 1
    assert out.splitlines() == [f"{bad}: /meshes/0/primitives/0/attributes: missing TANGENT "
                                f"(material 0 uses {EXTENSION}, which needs NORMAL and TANGENT; "
                                f"`burnish tangents {bad} -o OUT` writes MikkTSpace ones)"]
    assert "2 files checked: 1 error, 0 warnings" in err


def test_cli_warnings_alone_exit_zero(capsys):
    code, out, _ = run_cli(capsys, VALID_EXAMPLES / "warns-ward-with-exponents.json")
    assert code == 0
    assert ": /exponents: warning: exponents is ignored" in out


def test_cli_json_output_parses(capsys):
    code, out, err = run_cli(capsys, "--json", VALID_EXAMPLES / "defaults.json",
                             INVALID_EXAMPLES / "exponents-negative.json")
    assert code == 1 and err == ""
    assert json.loads(out) == [{
        "severity": "error",
        "file": str(INVALID_EXAMPLES / "exponents-negative.json"),
        "pointer": "/exponents/1",
        "message": "-3 is below 0 (allowed: 0 … 100000)",
    }]


def test_cli_missing_file_exits_2_with_one_line(tmp_path, capsys):
    code, out, err = run_cli(capsys, VALID_EXAMPLES / "defaults.json", tmp_path / "nope.gltf")
    assert (code, out) == (2, "")
    assert err == f"burnish: error: cannot read {tmp_path / 'nope.gltf'}: No such file or directory\n"


def test_cli_directory_exits_2(tmp_path, capsys):
    code, _, err = run_cli(capsys, tmp_path)
    assert code == 2 and "it is a directory" in err and "Traceback" not in err


def test_cli_as_overrides_detection(capsys):
    material = VALID_EXAMPLES / "material-ggx-with-khr-anisotropy.json"
    code, out, _ = run_cli(capsys, "--as", "extension", material)
    assert code == 0
    assert '/pbrMetallicRoughness: warning: unknown property "pbrMetallicRoughness"' in out


def test_cli_help_has_examples(capsys):
    with pytest.raises(SystemExit) as raised:
        cli.main(["validate", "--help"])
    assert raised.value.code == 0
    help_text = capsys.readouterr().out
    assert "examples:" in help_text and "--json" in help_text and "--as" in help_text


def test_document_rules_do_not_mutate_the_input():
    document = clean_document()
    document["materials"][0]["extensions"][EXTENSION]["exponents"] = [100, -3]
    before = copy.deepcopy(document)
    validate_document(document, file="x.gltf")
    assert document == before


@pytest.mark.parametrize("uri,message", [
    ("../outside.png", "leaves the asset's folder (a '..' segment)"),
    ("%2E%2E/outside.png", "leaves the asset's folder (a '..' segment)"),
    ("/etc/passwd", "is an absolute path"),
    ("file:///etc/passwd", "uses the scheme 'file:'"),
    ("http://example.invalid/x.png", "uses the scheme 'http:'"),
    ("missing.png", "file not found"),
    ("data:image/png;base64,###", "does not hold valid base64"),
])
def test_image_uris_must_stay_inside_the_folder(tmp_path, uri, message):
    document = clean_document()
    document["images"][0]["uri"] = uri
    problems = validate_path(write_gltf(tmp_path, document))
    assert [p.pointer for p in problems] == ["/images/0/uri"]
    assert message in problems[0].message


def test_existing_relative_uri_is_accepted(tmp_path):
    document = clean_document()
    document["images"][0]["uri"] = "textures/scratch%20map.png"
    (tmp_path / "textures").mkdir()
    (tmp_path / "textures" / "scratch map.png").write_bytes(base64.b64decode(clean_document()["images"][0]["uri"][22:]))
    assert validate_path(write_gltf(tmp_path, document)) == []
