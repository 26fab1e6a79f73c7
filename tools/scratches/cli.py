"""``burnish scratches``: generate a seamless procedural scratch map (paper §2.4)."""

from __future__ import annotations

import argparse
import sys
import time

DESCRIPTION = """\
Engrave a seamless scratch map (the generator of the paper's §2.4, Fig. 10) and write it as a
glTF tangent-space normal map: linear RGB PNG, +X right, +Y up the image, 16-bit by default.
Each pit is a hemisphere of radius r scaled to depth d = depth*r and stretched by s along an
orientation; overlapping pits engrave (the surface is their minimum), pits crossing an edge
continue on the opposite side, and normals are the analytic gradient of the deepest pit.
A JSON sidecar (NAME.json beside NAME.png) records every parameter and the generator version;
`burnish scratches --from NAME.json -o NAME.png` regenerates the same pixels.

Units: lengths in texels; depth relative to the radius (1 = hemisphere); angles in degrees
counter-clockwise from +x with +Y up the image; density in pits per 1024x1024 texels.
Flags given with --preset or --from override that value on every layer (for `mixed`, which
has three layers, --pits/--density scale the total and keep the proportions).

presets:
{presets}
"""

EPILOG = """\
examples:
  burnish scratches --preset pits --size 1024 --seed 1 -o pits.png
  burnish scratches --preset random --size 1024 --seed 3 -o random.png
  burnish scratches --preset directional --size 1024 --seed 7 -o scratch.png
  burnish scratches --preset brushed --size 2048 --angle 90 --bits 8 -o brushed.png
  burnish scratches --preset mixed --size 4096 --height mixed-height.png -o mixed.png
  burnish scratches --orientation directional --angle 45 --spread 10 --radius 2 5 \\
      --stretch 4 10 --depth 0.3 0.6 --density 4000 --size 1024 -o custom.png
  burnish scratches --from scratch.json -o again.png      regenerate from a sidecar
  burnish bench scratches                                  time 2048x2048 with 20,000 pits
"""


def register(subparsers) -> None:
    from burnish.tools.scratches.generator import ORIENTATIONS, PRESETS

    presets = "\n".join(f"  {name:12s} {text}" for name, (text, _) in PRESETS.items())
    parser = subparsers.add_parser(
        "scratches",
        help="generate a seamless procedural scratch map (normal map PNG + JSON sidecar)",
        description=DESCRIPTION.format(presets=presets),
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("-o", "--output", required=True, metavar="PNG",
                        help="normal map to write (.png); the sidecar goes beside it as .json")
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--preset", choices=tuple(PRESETS), default=None,
                        help="parameter set to start from (default: random)")
    source.add_argument("--from", dest="sidecar", metavar="JSON",
                        help="start from the parameters recorded in a sidecar")
    parser.add_argument("--size", type=int, metavar="N", help="map size N (N x N texels, 1..8192; default 1024)")
    parser.add_argument("--seed", type=int, metavar="S", help="random seed, an integer >= 0 (default 0)")
    count = parser.add_mutually_exclusive_group()
    count.add_argument("--pits", type=int, metavar="N", help="total number of pits")
    count.add_argument("--density", type=float, metavar="D", help="pits per 1024x1024 texels")
    parser.add_argument("--radius", type=float, nargs="+", metavar="R",
                        help="pit radius in texels: R, or MIN MAX (> 0)")
    parser.add_argument("--stretch", type=float, nargs="+", metavar="S",
                        help="stretch along the orientation: S, or MIN MAX (>= 1)")
    parser.add_argument("--orientation", choices=ORIENTATIONS,
                        help="random (uniform over 180 degrees) or directional (angle +- spread)")
    parser.add_argument("--angle", type=float, metavar="DEG", help="mean orientation for directional")
    parser.add_argument("--spread", type=float, metavar="DEG",
                        help="half-width of the orientation range for directional, 0..90")
    parser.add_argument("--depth", type=float, nargs="+", metavar="D",
                        help="relative depth d/r: D, or MIN MAX (>= 0; 1 = hemisphere)")
    parser.add_argument("--bits", type=int, choices=(8, 16),
                        help="normal map bit depth (default 16, or the sidecar's with --from)")
    parser.add_argument("--height", metavar="PATH",
                        help="also write the height map: .png (16-bit gray) or .exr (float32, needs OpenImageIO)")
    parser.add_argument("--no-sidecar", action="store_true", help="do not write the JSON sidecar")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress bar or summary line")
    parser.set_defaults(func=run)


def params_from_args(args: argparse.Namespace):
    """The :class:`~burnish.tools.scratches.generator.ScratchParams` the flags ask for (validated), and
    the normal map's bit depth."""
    from burnish.errors import UsageError

    from burnish.tools.scratches import files as scratch_io, generator as scratches

    fields = {}
    for name in ("radius", "stretch", "depth"):
        values = getattr(args, name)
        if values is not None:
            if len(values) > 2:
                raise UsageError(f"--{name} takes one value or MIN MAX, got {len(values)} values")
            fields[name] = (values[0], values[-1])
    for name in ("orientation", "angle", "spread"):
        if getattr(args, name) is not None:
            fields[name] = getattr(args, name)
    bits = 16 if args.bits is None else args.bits
    if args.sidecar:
        base, record = scratch_io.load_sidecar(args.sidecar)
        version = str(record.get("generator_version", "?"))
        if args.bits is None:
            bits = (record.get("normal_map") or {}).get("bits", 16)
            if bits not in (8, 16):
                raise UsageError(f"{args.sidecar}: normal_map.bits must be 8 or 16, got {bits!r}")
        if version != scratches.GENERATOR_VERSION:
            print(f"burnish: warning: {args.sidecar} was written by generator version {version}; "
                  f"this is version {scratches.GENERATOR_VERSION}, so the pixels may differ",
                  file=sys.stderr)
        params = scratches.with_overrides(base, size=args.size, seed=args.seed, pits=args.pits,
                                          density=args.density, **fields)
    else:
        params = scratches.preset(args.preset or "random", size=1024 if args.size is None else args.size,
                                  seed=0 if args.seed is None else args.seed,
                                  pits=args.pits, density=args.density, **fields)
    scratches.validate(params)
    return params, bits


def run(args: argparse.Namespace) -> int:
    from burnish.tools.scratches import files as scratch_io, generator as scratches

    params, bits = params_from_args(args)
    normal_path = scratch_io.check_writable(args.output, (".png",), "the normal map")
    if args.height:
        height_path = scratch_io.check_writable(args.height, scratch_io.HEIGHT_FORMATS, "the height map")
        if height_path.suffix.lower() == ".exr":
            scratch_io.require_openimageio()
    start = time.perf_counter()
    scratch = scratches.generate(params, bits=bits, height=bool(args.height), progress=not args.quiet)
    seconds = time.perf_counter() - start
    written = scratch_io.save(scratch, params, normal_path, height_path=args.height,
                              sidecar=not args.no_sidecar)
    if not args.quiet:
        print(f"wrote {', '.join(str(path) for path in written)} "
              f"({params.size}x{params.size}, {bits}-bit, {params.pit_count} pits, {seconds:.2f} s)")
    return 0
