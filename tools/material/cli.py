"""``burnish material`` (list, set, import) and ``burnish tangents``: put the extension on real assets."""

from __future__ import annotations

import argparse
import sys

MATERIAL_EPILOG = """\
examples:
  burnish material list samples/khr-anisotropy-scratches.glb
  burnish material set samples/fig03-exponents.gltf -o out/fig03.gltf --material 0 --exponents 50 400
  burnish material set samples/khr-anisotropy-scratches.glb -o out/lamp.glb --all-metallic \\
      --distribution ggx --scratch-preset directional --scratch-size 256 --texels-per-metre 2000
  burnish material import samples/khr-anisotropy-scratches.glb -o out/imported.gltf --uv box \\
      --scratch-preset brushed --scratches-per-metre 400      any mesh trimesh reads (OBJ, PLY, STL, GLB, ...)

`set` and `import` check the result with `burnish validate` and exit 1 if it has errors.
"""

SET_DESCRIPTION = """\
Add EXT_materials_scratched_anisotropy to chosen materials of a .gltf/.glb, or update it there.
Only the options given change; new objects take the spec's defaults for the rest. Primitives of
those materials without TANGENT get MikkTSpace tangents. With a scratch map and a density
(--texels-per-metre or --scratches-per-metre) the map is sized by KHR_texture_transform from the
mesh's measured metres of surface per UV unit. For ashikhmin-shirley and ward the core
roughnessFactor becomes the spec's eq. (29) fallback, so unaware renderers show a similar metal.
Everything else in the asset (other materials, extensions, buffers, images) is kept as it is.
"""

IMPORT_DESCRIPTION = """\
Make a glTF with the extension from a mesh file trimesh reads (OBJ, PLY, STL, OFF, GLB, ...):
one primitive with smooth normals, UVs (the file's, or a box projection in metres), MikkTSpace
tangents and one metallic material carrying the extension, set as for `burnish material set`.
"""

TANGENTS_EPILOG = """\
examples:
  burnish tangents samples/fig03-exponents.gltf -o out/fig03-tangents.gltf       no change: it has TANGENT
  burnish tangents samples/invalid/missing-tangent.gltf -o out/fixed.gltf     the fix validate names
"""


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "material", help="list materials; add or update the extension on a glTF, or import a mesh",
        description="Author EXT_materials_scratched_anisotropy on glTF assets.", epilog=MATERIAL_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(title="material commands", metavar="ACTION")

    listing = commands.add_parser("list", help="one line per material", epilog=MATERIAL_EPILOG,
                                  formatter_class=argparse.RawDescriptionHelpFormatter)
    listing.add_argument("asset", metavar="ASSET", help=".gltf or .glb")
    listing.set_defaults(func=run_list)

    edit = commands.add_parser("set", help="add or update the extension on chosen materials",
                               description=SET_DESCRIPTION, epilog=MATERIAL_EPILOG,
                               formatter_class=argparse.RawDescriptionHelpFormatter)
    edit.add_argument("asset", metavar="ASSET", help=".gltf or .glb")
    edit.add_argument("-o", "--output", required=True, metavar="OUT", help="asset to write (same kind as ASSET)")
    edit.add_argument("--material", action="append", default=[], metavar="NAME|INDEX",
                      help="a material to change (repeatable); default: the only one")
    edit.add_argument("--all-metallic", action="store_true",
                      help="every material with metallicFactor >= 0.5 (glTF default 1)")
    _extension_arguments(edit)
    edit.set_defaults(func=run_set)

    imports = commands.add_parser("import", help="a mesh file (OBJ, PLY, STL, ...) → glTF with the extension",
                                  description=IMPORT_DESCRIPTION, epilog=MATERIAL_EPILOG,
                                  formatter_class=argparse.RawDescriptionHelpFormatter)
    imports.add_argument("mesh", metavar="MESH", help="a file trimesh reads")
    imports.add_argument("-o", "--output", required=True, metavar="OUT", help=".gltf or .glb to write")
    imports.add_argument("--uv", choices=("auto", "mesh", "box"), default="auto",
                         help="auto: the file's UVs, else box projection (default); mesh: require them; box")
    imports.add_argument("--unit-scale", type=float, default=1.0, metavar="S",
                         help="metres per file unit (default 1; 0.001 for millimetres)")
    imports.add_argument("--name", default="scratched-metal", help="material name (default scratched-metal)")
    imports.add_argument("--base-color", type=float, nargs=3, default=(0.9, 0.9, 0.9), metavar=("R", "G", "B"),
                         help="linear base colour (default 0.9 0.9 0.9)")
    imports.add_argument("--roughness", type=float, default=0.4, metavar="R",
                         help="core roughnessFactor (default 0.4): ggx reads it; ashikhmin-shirley and ward get "
                              "the eq. (29) fallback instead")
    _extension_arguments(imports)
    imports.set_defaults(func=run_import)

    tangents = subparsers.add_parser(
        "tangents", help="add MikkTSpace TANGENT where primitives of the extension lack it",
        description="Write MikkTSpace tangents (glTF-Transform tangents() with the mikktspace module) on "
                    "primitives without TANGENT whose material uses EXT_materials_scratched_anisotropy, or "
                    "on every primitive with --all. Nothing else in the asset changes.",
        epilog=TANGENTS_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    tangents.add_argument("asset", metavar="ASSET", help=".gltf or .glb")
    tangents.add_argument("-o", "--output", required=True, metavar="OUT", help="asset to write (same kind)")
    tangents.add_argument("--all", action="store_true", help="every primitive, not only the extension's")
    tangents.set_defaults(func=run_tangents)
    parser.set_defaults(func=lambda args: parser.print_help() or 2)


def _extension_arguments(parser) -> None:
    group = parser.add_argument_group("extension properties (spec §2; only those given change)")
    group.add_argument("--distribution", choices=("ashikhmin-shirley", "ward", "ggx"))
    group.add_argument("--exponents", type=float, nargs=2, metavar=("EX", "EY"), help="ashikhmin-shirley, 0..100000")
    group.add_argument("--ward-roughness", type=float, nargs=2, metavar=("AX", "AY"), help="ward, 0 < a <= 1")
    group.add_argument("--rotation", type=float, metavar="RAD", help="anisotropy rotation, radians CCW")
    group.add_argument("--deformation", choices=("none", "linear", "smooth"))
    group.add_argument("--energy-conserving", action=argparse.BooleanOptionalAction, default=None)
    scratch = parser.add_argument_group("scratch map")
    source = scratch.add_mutually_exclusive_group()
    source.add_argument("--scratch-map", metavar="PNG", help="attach this normal map (its .json sidecar, if any, "
                                                             "gives the pit count)")
    source.add_argument("--scratch-preset", metavar="NAME",
                        help="generate one with `burnish scratches` presets (pits, random, directional, brushed, mixed)")
    scratch.add_argument("--scratch-size", type=int, default=1024, metavar="N", help="generated size (default 1024)")
    scratch.add_argument("--scratch-seed", type=int, default=0, metavar="S", help="generator seed (default 0)")
    scratch.add_argument("--scratch-scale", type=float, metavar="S", help="scratchTexture.scale (default 1)")
    scratch.add_argument("--texcoord", type=int, metavar="N", help="scratchTexture.texCoord (default 0)")
    khr = parser.add_argument_group("KHR_materials_anisotropy (read by distribution ggx)")
    khr.add_argument("--anisotropy-strength", type=float, metavar="S", help="anisotropyStrength, 0..1")
    khr.add_argument("--anisotropy-rotation", type=float, metavar="RAD", help="anisotropyRotation, radians CCW")
    khr.add_argument("--anisotropy-texture", metavar="PNG",
                     help="anisotropyTexture: linear RGB, rg = direction (2c - 1), b = strength factor")
    density = scratch.add_mutually_exclusive_group()
    density.add_argument("--texels-per-metre", type=float, metavar="R",
                         help="size the map to R texels per metre of surface (writes KHR_texture_transform)")
    density.add_argument("--scratches-per-metre", type=float, metavar="N",
                         help="size the map to N scratches per metre (N² pits per m²; needs the pit count)")


def _properties(args) -> dict:
    properties = {}
    for key, name in (("distribution", "distribution"), ("rotation", "rotation"), ("deformation", "deformation"),
                      ("energy_conserving", "energyConserving")):
        if getattr(args, key) is not None:
            properties[name] = getattr(args, key)
    if args.exponents is not None:
        properties["exponents"] = list(args.exponents)
    if args.ward_roughness is not None:
        properties["wardRoughness"] = list(args.ward_roughness)
    return properties


def _scratch(args):
    from burnish.tools.material.edit import ScratchMap

    if args.scratch_map:
        return ScratchMap.from_file(args.scratch_map)
    if args.scratch_preset:
        return ScratchMap.generate(args.scratch_preset, size=args.scratch_size, seed=args.scratch_seed)
    return None


def _finish(asset, materials, args, notes: list[str]) -> int:
    from burnish.tools.material import edit as material_edit
    from burnish.tools.material.tangents import ensure_tangents
    from burnish.tools.validate.check import validate_path
    from burnish.tools.validate.report import has_errors

    notes += ensure_tangents(asset, materials)
    notes += material_edit.apply_anisotropy(
        asset, materials, strength=args.anisotropy_strength, rotation=args.anisotropy_rotation,
        texture=material_edit.ScratchMap.from_file(args.anisotropy_texture) if args.anisotropy_texture else None)
    notes += material_edit.apply_extension(
        asset, materials, _properties(args), scratch=_scratch(args), scratch_scale=args.scratch_scale,
        texcoord=args.texcoord, texels_per_metre=args.texels_per_metre,
        scratches_per_metre=args.scratches_per_metre)
    written = asset.write(args.output)
    for note in notes:
        print(note)
    diagnostics = validate_path(written[0])
    for diagnostic in diagnostics:
        print(diagnostic.format(), file=sys.stderr)
    errors = sum(d.severity == "error" for d in diagnostics)
    print(f"wrote {', '.join(map(str, written))}; burnish validate: {errors} errors, "
          f"{len(diagnostics) - errors} warnings")
    return 1 if has_errors(diagnostics) else 0


def run_list(args) -> int:
    from burnish.tools.material.asset import Asset
    from burnish.tools.material.edit import material_table

    asset = Asset.read(args.asset)
    rows = material_table(asset)
    if not rows:
        print(f"{args.asset}: no materials (burnish material set adds one)")
    for row in rows:
        print(row.format())
    return 0


def run_set(args) -> int:
    from burnish.tools.material.asset import Asset
    from burnish.tools.material.edit import select_materials

    asset = Asset.read(args.asset)
    materials = select_materials(asset, args.material, all_metallic=args.all_metallic)
    return _finish(asset, materials, args, [])


def run_import(args) -> int:
    from pathlib import Path

    from burnish.tools.material.mesh_import import mesh_asset

    asset, notes = mesh_asset(args.mesh, uv=args.uv, scale=args.unit_scale, name=args.name,
                              base_color=args.base_color, roughness=args.roughness, out=Path(args.output))
    return _finish(asset, [0], args, notes)


def run_tangents(args) -> int:
    from burnish.tools.material.asset import Asset
    from burnish.tools.material.tangents import ensure_tangents
    from burnish.tools.validate.report import EXTENSION

    asset = Asset.read(args.asset)
    users = None if args.all else [i for i, m in enumerate(asset.json.get("materials", []))
                                   if EXTENSION in (m.get("extensions") or {})]
    notes = ensure_tangents(asset, users)
    written = asset.write(args.output)
    for note in notes or [f"{args.asset}: every primitive that needs TANGENT has one; nothing added"]:
        print(note)
    print(f"wrote {', '.join(map(str, written))}")
    return 0
