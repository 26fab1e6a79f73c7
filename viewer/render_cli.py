"""``burnish render``: render a glTF asset headlessly (EGL) to a linear EXR or a display PNG."""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

from burnish.errors import UsageError

TECHNIQUES = ("mdf", "normal-map", "none")
SCRATCH_FILTERS = ("farfield", "mip", "base")   # viewer.programs.SCRATCH_FILTERS (checked by its test)
DEFAULT_FARFIELD_TAPS, ENVIRONMENT_FARFIELD_TAPS, MAX_FARFIELD_TAPS = 1, 2, 4  # viewer.programs' (same test)
DEFORMATIONS = ("none", "linear", "smooth")
TONEMAPS = ("clamp", "pbr-neutral")
from burnish.scene.loading import SUFFIXES as ASSET_SUFFIXES  # glTF and USD
MAX_SIZE = 16384          # llvmpipe's (and most GPUs') largest framebuffer side
MAX_SAMPLES = 4096

EPILOG = """\
examples:
  burnish render samples/fig13-ashikhmin-shirley-object.gltf -o out.png
      the asset's first camera (or an automatic one), its lights, 512x512 PNG
  burnish render samples/fig13-ashikhmin-shirley-object.gltf -o out.exr --env samples/environments/studio.exr
      linear float32 EXR (RGB radiance, A = coverage) lit by an environment too
  burnish render samples/khr-anisotropy-scratches.glb -o cmp.png --technique normal-map --orbit 30 20 3.5
      the paper's naive baseline, camera orbiting the scene's centre (yaw 30°, pitch 20°, 3.5 m)
  burnish render samples/khr-anisotropy-scratches.glb -o hi.png --size 1920 1080 --supersample 2 --exposure -1 --tonemap clamp
  burnish render samples/fig12-scratched-plate-point-light.gltf -o mip.png --orbit 0 60 12 --scratch-filter mip
      the scratch map from far away as plain mipmapping filters it (the default, farfield, keeps
      the scratches' dulling: spec §4.10)
  burnish render samples/minification-ladder.gltf -o far.png --camera 5 --size 256 256 --farfield-taps 2
      the scratched plate at 8 texels per pixel with the far field's 2 x 2 moment lookups (the
      default only under an environment; under its light alone the default, 1, reads a quarter
      of the lookups: spec §4.10)
  burnish render samples/usd/fig12-scratched-plate-point-light.usdc -o usd.png
      a USD stage (converted with `burnish convert`), through the same scene model
  burnish render samples/khr-anisotropy-scratches.glb -o case.exr --size 160 80 --supersample 2 \
      --env samples/environments/outdoor.exr --env-rotation 135 --no-lights --samples 512 --conformance-sampling
      one conformance case by hand (burnish conform list --json gives every case's values;
      burnish conform render does this for you)

notes:
  Techniques: mdf = the spec (MDF deformation, default); normal-map = naive normal mapping
  (spec eq. (42), comparison only); none = the scratch map ignored.
  A scene without lights and without --env gets one directional light over the camera's shoulder.
  PNG: linear x 2^EXPOSURE, tone map (pbr-neutral = Khronos PBR Neutral, clamp = none), sRGB.
  EXR: linear radiance, not exposed or tone mapped. The same inputs give the same pixels.
"""


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "render", help="render a glTF asset to PNG or EXR (headless)",
        description="Render a glTF 2.0 asset (.gltf or .glb) or a USD stage (.usda, .usdc, .usd, .usdz) with the reference viewer's shaders, "
                    "offscreen through EGL (no display needed).",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("asset", metavar="ASSET", help="a .gltf, .glb, .usda, .usdc, .usd or .usdz file")
    parser.add_argument("-o", "--output", metavar="OUT", required=True, help="output image, .png or .exr")
    parser.add_argument("--size", nargs=2, type=int, metavar=("W", "H"), default=(512, 512),
                        help="image size in pixels (default 512 512)")
    view = parser.add_mutually_exclusive_group()
    view.add_argument("--camera", type=int, metavar="N", help="use the asset's camera N (default 0)")
    view.add_argument("--orbit", nargs=3, type=float, metavar=("YAW", "PITCH", "DIST"),
                      help="orbit the scene's centre: degrees, degrees, distance in scene units")
    parser.add_argument("--env", metavar="FILE|none", default="none",
                        help="equirectangular .hdr or .exr environment, or none (default)")
    parser.add_argument("--env-rotation", type=float, default=0.0, metavar="DEG",
                        help="environment rotation about +Y in degrees (default 0)")
    parser.add_argument("--env-intensity", type=float, default=1.0, metavar="X",
                        help="environment radiance scale (default 1)")
    from .renderer import DEFAULT_ENV_SAMPLES

    parser.add_argument("--samples", type=int, default=DEFAULT_ENV_SAMPLES, metavar="N",
                        help="environment samples per shading point (multiple importance sampling of "
                             f"lobe and map; default {DEFAULT_ENV_SAMPLES})")
    parser.add_argument("--technique", choices=TECHNIQUES, default="mdf",
                        help="mdf (the spec, default), normal-map (naive baseline) or none")
    parser.add_argument("--deformation", choices=DEFORMATIONS, default=None,
                        help="override every extension material's deformation mode")
    parser.add_argument("--exposure", type=float, default=0.0, metavar="EV",
                        help="PNG only: multiply by 2^EV before tone mapping (default 0)")
    parser.add_argument("--tonemap", choices=TONEMAPS, default="pbr-neutral",
                        help="PNG only: pbr-neutral (Khronos PBR Neutral, default) or clamp")
    parser.add_argument("--supersample", type=int, default=1, metavar="K",
                        help="render at K times the size and box-filter down (default 1, at most 8): "
                             "K × K samples at the stratum centres of each pixel")
    parser.add_argument("--no-lights", action="store_true",
                        help="leave the asset's KHR_lights_punctual lights off (environment-only cases); "
                             "no headlight is added")
    parser.add_argument("--conformance-sampling", action="store_true",
                        help="read every texture bilinearly from its base level, ignoring the samplers' "
                             "filters (spec §6.5, what the conformance cases require)")
    parser.add_argument("--scratch-filter", choices=SCRATCH_FILTERS, default=None,
                        help="how a minified scratch map is filtered: farfield (the default: the footprint's "
                             "statistics of Δ widen the lobe, spec §4.10), mip (Δ from the mipmapped scratch "
                             "texture) or base (base level only: aliasing); with --conformance-sampling the "
                             "default is base (spec §6.5), an explicit farfield keeps the far field")
    parser.add_argument("--farfield-taps", type=int, default=None, metavar="N",
                        help=f"the far field's N × N moment lookups per pixel footprint (spec eq. (F10)), "
                             f"1 to {MAX_FARFIELD_TAPS}; 1 gives the footprint's variance, 2 also its box shape, "
                             f"closer to the footprint average at four times the lookups. Default: "
                             f"{ENVIRONMENT_FARFIELD_TAPS} where an environment lights the scene (there the lookups "
                             f"are a few %% of the frame), {DEFAULT_FARFIELD_TAPS} under punctual lights alone")
    parser.set_defaults(func=run)


def _check(args) -> None:
    """Turn every bad argument into one UsageError line (exit 2)."""
    width, height = args.size
    k = args.supersample
    if not 1 <= k <= 8:
        raise UsageError(f"--supersample must be from 1 to 8, got {k}")
    if width < 1 or height < 1 or width * k > MAX_SIZE or height * k > MAX_SIZE:
        raise UsageError(f"--size {width} {height} (x{k} supersampling) must be 1 to {MAX_SIZE} pixels per side")
    if not 1 <= args.samples <= MAX_SAMPLES:
        raise UsageError(f"--samples must be from 1 to {MAX_SAMPLES}, got {args.samples}")
    if args.farfield_taps is not None and not 1 <= args.farfield_taps <= MAX_FARFIELD_TAPS:
        raise UsageError(f"--farfield-taps must be from 1 to {MAX_FARFIELD_TAPS}, got {args.farfield_taps}")
    for name in ("env_rotation", "env_intensity", "exposure"):
        if not math.isfinite(getattr(args, name)):
            raise UsageError(f"--{name.replace('_', '-')} must be a finite number")
    if args.env_intensity < 0:
        raise UsageError(f"--env-intensity must be ≥ 0, got {args.env_intensity}")
    if args.orbit is not None:
        if not all(math.isfinite(x) for x in args.orbit) or args.orbit[2] <= 0:
            raise UsageError("--orbit YAW PITCH DIST: finite degrees and a distance > 0")
    output = Path(args.output)
    if output.suffix.lower() not in (".png", ".exr"):
        raise UsageError(f"{args.output}: output must end in .png or .exr")
    if output.parent.exists() and not output.parent.is_dir():
        raise UsageError(f"{args.output}: {output.parent} is a file, not a folder")
    asset = Path(args.asset)
    if asset.suffix.lower() not in ASSET_SUFFIXES:
        raise UsageError(f"{args.asset}: not a scene file (expected one of {', '.join(ASSET_SUFFIXES)})")
    if not asset.is_file():
        raise UsageError(f"{args.asset}: file not found")


def load_scene(asset: str, env: str = "none", env_rotation_deg: float = 0.0, env_intensity: float = 1.0):
    """The scene of ``asset`` with the environment of ``env`` (a file, or "none")."""
    from burnish.scene.environment import load_environment
    from burnish.scene.loading import load_any

    environment = None
    if env != "none":
        if not Path(env).is_file():
            raise UsageError(f"{env}: environment file not found (or use --env none)")
        environment = load_environment(env, math.radians(env_rotation_deg), env_intensity)
    return load_any(asset, environment=environment)


def run(args: argparse.Namespace) -> int:
    _check(args)
    from .camera import choose_view, headlight
    from .output import write_image
    from .renderer import Renderer, RenderSettings, headless_context

    scene = load_scene(args.asset, args.env, args.env_rotation, args.env_intensity)
    for warning in scene.warnings:
        print(f"burnish render: warning: {warning}", file=sys.stderr)
    if args.camera is not None and not 0 <= args.camera < len(scene.cameras):
        count = len(scene.cameras)
        raise UsageError(f"--camera {args.camera}: {args.asset} has {count} camera{'s' if count != 1 else ''}"
                         + (f" (0 to {count - 1})" if count else "; use --orbit or no --camera"))
    width, height = args.size
    view = choose_view(scene, width / height, args.camera,
                       tuple(args.orbit) if args.orbit is not None else None)
    if args.no_lights:
        scene.lights = []
    elif not scene.lights and scene.environment is None:
        scene.lights.append(headlight(view))
        print("burnish render: note: no lights and no --env: added a headlight", file=sys.stderr)
    settings = RenderSettings(width, height, technique=args.technique, deformation=args.deformation,
                              samples=args.samples, supersample=args.supersample,
                              conformance_sampling=args.conformance_sampling,
                              scratch_filter=args.scratch_filter, farfield_taps=args.farfield_taps)
    renderer = Renderer(headless_context(), scene)
    start = time.perf_counter()
    image = renderer.render(view, settings)
    seconds = time.perf_counter() - start
    for warning in renderer.warnings:
        print(f"burnish render: warning: {warning}", file=sys.stderr)
    renderer.release()
    from burnish.outputs import NewFiles, output_folder

    with NewFiles() as created:   # the folder is made only now, and removed again if the write fails
        write_image(output_folder(args.output, created), image, args.exposure, args.tonemap)
    print(f"wrote {args.output} ({width}x{height}, technique {args.technique}, {seconds:.2f} s)")
    return 0
