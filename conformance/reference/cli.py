"""``burnish reference render``: render an asset with the float64 CPU reference renderer."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from burnish.errors import UsageError

RENDER_EPILOG = """\
Writes OUT.exr (linear radiance, float32), OUT.coverage.png (0 background, 1 edge,
2 interior), OUT.json (options, sample counts, wall time) and, when an environment
lights the scene, OUT.variance.exr (variance of each pixel's Monte Carlo estimate).
The asset's first camera is used (or --camera N); without one, the bounds are framed
from the front. No shadows. The result does not depend on --workers.

examples:
  burnish reference render samples/fig12-scratched-plate-point-light.gltf -o out/plate.exr
  burnish reference render quad.glb -o quad.exr --size 64 64 --supersample 2
  burnish reference render samples/fig03-exponents.gltf -o fig03.exr --env samples/environments/studio.exr \\
      --env-rotation 90 --env-intensity 0.5 --spp 256 --preview fig03.png
  burnish reference render samples/usd/fig03-exponents.usdc -o fig03-usd.exr   (a USD stage)
"""


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "reference", help="the float64 CPU reference renderer",
        description="The float64 CPU reference renderer (conformance/reference).")
    sub = parser.add_subparsers(title="reference commands", metavar="WHAT", required=True)
    render = sub.add_parser("render", help="render an asset to a linear EXR (+ variance, coverage, metadata)",
                            description="Render a glTF asset with the CPU reference renderer.",
                            epilog=RENDER_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    render.add_argument("asset", metavar="ASSET", help="a .gltf, .glb, .usda, .usdc or .usdz file")
    render.add_argument("-o", "--output", metavar="OUT.exr", required=True, help="the radiance EXR to write")
    render.add_argument("--size", nargs=2, type=int, metavar=("W", "H"), default=(128, 128),
                        help="image size in pixels (default 128 128)")
    render.add_argument("--supersample", type=int, default=4, metavar="N",
                        help="N × N sub-pixel rays per pixel (default 4)")
    render.add_argument("--spp", type=int, default=64, metavar="N",
                        help="environment Monte Carlo samples per pixel (default 64)")
    render.add_argument("--env", metavar="FILE", help="equirectangular environment (.hdr or .exr)")
    render.add_argument("--env-rotation", type=float, default=0.0, metavar="DEG",
                        help="environment rotation about +Y in degrees (default 0)")
    render.add_argument("--env-intensity", type=float, default=1.0, metavar="X",
                        help="environment radiance scale (default 1)")
    render.add_argument("--camera", type=int, metavar="N", help="use the asset's camera N (default: the first)")
    render.add_argument("--technique", choices=("mdf", "normal-map", "none"), default="mdf",
                        help="mdf (the spec, default), normal-map (the paper's naive baseline), none")
    render.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    render.add_argument("--workers", type=int, default=2, metavar="N", help="processes (default 2)")
    render.add_argument("--preview", metavar="PNG", help="also write a tone-mapped 8-bit preview")
    render.add_argument("--exposure", type=float, default=1.0, help="preview exposure scale (default 1)")
    render.set_defaults(func=_render)


def _render(args: argparse.Namespace) -> int:
    from burnish.scene.environment import load_environment
    from burnish.scene.loading import load_any as load

    from .camera import framing_camera
    from burnish.outputs import NewFiles

    from .output import SUFFIXES, write, write_preview
    from .render import render

    output = Path(args.output)
    if output.suffix.lower() != ".exr":
        raise UsageError(f"{output}: the output is a linear EXR; name it OUT.exr")
    if output.parent.exists() and not output.parent.is_dir():
        raise UsageError(f"{output}: {output.parent} is a file, not a folder")
    width, height = args.size
    _check_range("--size W", width, 1, 16384)
    _check_range("--size H", height, 1, 16384)
    _check_range("--supersample", args.supersample, 1, 64)
    _check_range("--spp", args.spp, 1, 1 << 20)
    _check_range("--workers", args.workers, 1, 256)
    for name, value in (("--env-rotation", args.env_rotation), ("--env-intensity", args.env_intensity),
                        ("--exposure", args.exposure)):
        if not math.isfinite(value):
            raise UsageError(f"{name} {value} is not a finite number")
    if args.env_intensity < 0:
        raise UsageError(f"--env-intensity {args.env_intensity} is below 0")

    scene = load(args.asset)
    if args.env is not None:
        scene.environment = load_environment(args.env, math.radians(args.env_rotation), args.env_intensity)
    camera = None
    if args.camera is not None:
        if not 0 <= args.camera < len(scene.cameras):
            raise UsageError(f"{args.asset}: --camera {args.camera}: the asset has {len(scene.cameras)} camera(s)"
                             + (f" (allowed: 0 … {len(scene.cameras) - 1})" if scene.cameras else ""))
        camera = scene.cameras[args.camera]
    elif not scene.cameras:
        camera = framing_camera(scene, width / height)
        print(f"{args.asset}: no camera; framing the bounds from the front")
    for warning in scene.warnings:
        print(f"warning: {warning}")
    result = render(scene, camera=camera, size=(width, height), supersample=args.supersample,
                    env_samples=args.spp, seed=args.seed, technique=args.technique, workers=args.workers,
                    progress=True)
    name = output.name[:-len(output.suffix)]
    with NewFiles() as created:   # all of the outputs or none: a failure removes what was written
        for suffix in SUFFIXES.values():
            created.file(output.parent / f"{name}{suffix}")
        if args.preview:
            created.file(args.preview)
        paths = write(result, output.parent, name)
        if args.preview:
            write_preview(args.preview, result.radiance, args.exposure)
            paths["preview"] = Path(args.preview)
    meta = result.metadata
    samples = (f", {meta['env_samples_per_pixel']} environment samples per pixel" if meta["monte_carlo"] else "")
    print(f"{width} × {height}, {meta['rays_per_pixel']} rays per pixel{samples}: {meta['wall_time_s']:.2f} s")
    for path in paths.values():
        print(f"wrote {path}")
    return 0


def _check_range(name, value, low, high):
    if not low <= value <= high:
        raise UsageError(f"{name} {value} is out of range (allowed: {low} … {high})")
