"""``burnish convert IN OUT``: glTF ⇄ USD with EXT_materials_scratched_anisotropy kept exactly."""

from __future__ import annotations

import argparse
import sys

DESCRIPTION = """\
Convert a glTF asset to a USD stage or back, with the extension on its USD binding.

glTF → USD: nodes as Xforms, meshes with points, normals, st = (u, 1 − v), the tangent
primvars tangents and bitangentSigns, cameras, KHR_lights_punctual as UsdLux lights,
materials as a Material with a UsdPreviewSurface fallback on outputs:surface and the
EXT_materials_scratched_anisotropy node on outputs:scratchedAnisotropy:surface, textures
as UsdUVTexture (KHR_texture_transform as UsdTransform2d). Images are copied beside the
output (embedded ones extracted); .usdz packs everything.

USD → glTF: the same, back, for stages that use this binding or plain UsdPreviewSurface
materials: the extension and its pbrMetallicRoughness fallback.

A round trip keeps every extension property bit for bit (the glTF numbers ride along in
customData). What cannot be converted is printed as a warning.
Exit status: 0 converted (warnings allowed), 2 bad arguments or an input that does not load.
"""

EPILOG = """\
examples:
  burnish convert samples/fig13-ashikhmin-shirley-object.gltf fig13.usda
  burnish convert fig13.usda fig13.glb
  burnish convert samples/khr-anisotropy-scratches.glb khr.usdz     one file, images inside
  burnish validate fig13.usda                                        check the USD twin
"""


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "convert",
        help="convert glTF to USD or USD to glTF, keeping the extension exactly",
        description=DESCRIPTION,
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("source", metavar="IN", help=".gltf, .glb, .usda, .usdc, .usd or .usdz")
    parser.add_argument("target", metavar="OUT", help="the other format's file (its suffix picks the format)")
    parser.add_argument("-q", "--quiet", action="store_true", help="do not print warnings")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from burnish.tools.usd.convert import convert

    warnings = convert(args.source, args.target)
    if not args.quiet:
        for warning in warnings:
            print(f"warning: {warning}", file=sys.stderr)
    count = len(warnings)
    print(f"burnish: convert: wrote {args.target} ({count} warning{'s' if count != 1 else ''})", file=sys.stderr)
    return 0
