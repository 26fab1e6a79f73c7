"""``burnish validate``: check assets and extension objects against the schema and the spec's rules."""

from __future__ import annotations

import argparse
import json
import sys

DESCRIPTION = """\
Check EXT_materials_scratched_anisotropy in glTF assets, materials and bare extension objects.

Every material's extension object is checked against
schema/material.EXT_materials_scratched_anisotropy.schema.json (JSON Schema 2020-12,
offline), then against the rules a schema cannot express: NORMAL and TANGENT on every
primitive that uses the extension, the scratch map's TEXCOORD_n on those primitives,
texture and image indices that resolve, no NaN or Infinity anywhere in the JSON, the
extension in extensionsUsed and never in extensionsRequired. Properties that the chosen
distribution ignores, and unknown properties, are warnings.

Input kinds (--as auto picks one per file):
  .glb, or any file starting with the GLB magic   a binary glTF; its header, JSON and BIN
                                                  chunks are checked too
  .gltf, or JSON with an "asset" property          a glTF document
  .usda, .usdc, .usd, .usdz                        a USD stage: usd-core's UsdValidation validators
                                                  (the node registered) and the same rules for
                                                  the extension's node, its scratch map and the
                                                  meshes bound to it; problems name the prim and
                                                  attribute: FILE: </Prim>.attribute: message
  JSON with a core material property, or with
    extensions.EXT_materials_scratched_anisotropy  one material
  any other JSON                                   one extension object

Each problem is printed as FILE: /json/pointer: message (allowed: ...), warnings as
FILE: /json/pointer: warning: message; a summary goes to stderr.
Exit status: 0 no errors (warnings allowed), 1 errors, 2 a file cannot be read or a bad
argument (then nothing is checked).
"""

EPILOG = """\
examples:
  burnish validate samples/fig03-exponents.gltf samples/khr-anisotropy-scratches.glb
  burnish validate samples/usd/fig03-exponents.usdc    a USD stage using the extension's Sdr node
  burnish validate schema/examples/valid/*.json
  burnish validate --as extension schema/examples/valid/defaults.json   read the file as one extension object
  burnish validate --json samples/*.gltf               results as a JSON list of
                                               {severity, file, pointer, message}
"""


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "validate",
        help="check assets, materials or extension objects against the schema and the spec's rules",
        description=DESCRIPTION,
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("assets", nargs="+", metavar="ASSET",
                        help=".gltf, .glb, .usda/.usdc/.usd/.usdz, or .json holding a material or an "
                             "extension object")
    parser.add_argument("--as", dest="kind", default="auto",
                        choices=("auto", "gltf", "glb", "material", "extension"),
                        help="how to read every ASSET (default: auto, see above)")
    parser.add_argument("--json", action="store_true",
                        help="print a JSON list of {severity, file, pointer, message} instead of text")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from burnish.errors import CheckFailed
    from burnish.tools.validate.check import validate_bytes
    from burnish.tools.validate.reading import USD_SUFFIXES, read_bytes
    from burnish.tools.validate.report import ERROR, WARNING

    # Read every file before checking any, so a typo in one name fails fast with exit code 2.
    # USD stages (by suffix) go to the USD validator, which opens them itself.
    contents = [(name, None if Path(name).suffix.lower() in USD_SUFFIXES else read_bytes(Path(name)))
                for name in args.assets]
    for name, data in contents:
        if data is None:
            _check_readable(Path(name))
    diagnostics = []
    for name, data in contents:
        if data is None:
            from burnish.tools.usd.validate import validate_stage

            diagnostics += validate_stage(Path(name), file=name)
        else:
            diagnostics += validate_bytes(data, file=name, kind=args.kind)

    if args.json:
        json.dump([d.as_dict() for d in diagnostics], sys.stdout, indent=2, ensure_ascii=False)
        sys.stdout.write("\n")
    else:
        for diagnostic in diagnostics:
            print(diagnostic.format())
    errors = sum(d.severity == ERROR for d in diagnostics)
    warnings = sum(d.severity == WARNING for d in diagnostics)
    files = len(contents)
    summary = (f"{files} file{'s' if files != 1 else ''} checked: "
               f"{errors} error{'s' if errors != 1 else ''}, {warnings} warning{'s' if warnings != 1 else ''}")
    if errors:
        raise CheckFailed("" if args.json else f"validate: {summary}")
    if not args.json:
        print(f"burnish: validate: {summary}", file=sys.stderr)
    return 0


def _check_readable(path) -> None:
    """Exit 2 (UsageError) for a stage that does not exist or cannot be opened, as for other files."""
    from burnish.errors import UsageError

    try:
        with open(path, "rb") as stream:
            stream.read(1)
    except IsADirectoryError:
        raise UsageError(f"cannot read {path}: it is a directory") from None
    except OSError as error:
        raise UsageError(f"cannot read {path}: {error.strerror or error}") from None
