"""Frame time of the far-field scratch filter against the per-texel deformation (spec §4.10).

Interleaved draws of one scene at each filter, wall clock around ``Renderer.draw`` plus
``ctx.finish()`` (GL timer queries are useless on llvmpipe, DESIGN §8), median per filter after
one warm-up draw each (shader compile, moment textures). Prints one line per filter.

Examples
--------
    LP_NUM_THREADS=2 python -m burnish.viewer.farfield_bench samples/fig12-scratched-plate-point-light.gltf --size 512 --runs 15
    LP_NUM_THREADS=2 python -m burnish.viewer.farfield_bench samples/minification-ladder.gltf --camera 5 --size 256

(the ladder's camera N shows 2^N texels per pixel at 64²: camera 5 at 256² is 8 : 1, fully in the
far field; camera 3 at 512² is 1 : 1, where the far field renders the per-texel model)
"""

from __future__ import annotations

import argparse
import time

import numpy as np

FILTERS = ("mip", "farfield", "base")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter,
                                     epilog="example:\n  LP_NUM_THREADS=2 python -m burnish.viewer.farfield_bench "
                                            "samples/fig12-scratched-plate-point-light.gltf --size 512 --runs 15")
    parser.add_argument("asset", help="a glTF or USD scene with a scratched material")
    parser.add_argument("--size", type=int, default=512, help="square image side in pixels (default 512)")
    parser.add_argument("--runs", type=int, default=15, help="timed draws per filter (default 15)")
    parser.add_argument("--camera", type=int, default=None, metavar="N", help="the asset's camera N (default 0)")
    parser.add_argument("--orbit", type=float, nargs=3, default=None, metavar=("YAW", "PITCH", "DIST"),
                        help="camera orbiting the scene's centre (degrees, degrees, metres)")
    args = parser.parse_args(argv)

    from burnish.scene.loading import load_any

    from .camera import choose_view, headlight
    from .renderer import Renderer, RenderSettings, headless_context

    scene = load_any(args.asset)
    view = choose_view(scene, 1.0, args.camera, tuple(args.orbit) if args.orbit else None)
    if not scene.lights:
        scene.lights.append(headlight(view))
    ctx = headless_context()
    renderer = Renderer(ctx, scene)
    settings = {f: RenderSettings(args.size, args.size, use_environment=False, scratch_filter=f) for f in FILTERS}
    times = {f: [] for f in FILTERS}
    try:
        for f in FILTERS:                      # warm-up: compile, upload, build the moment textures
            renderer.draw(view, settings[f])
            ctx.finish()
        for _ in range(args.runs):
            for f in FILTERS:
                start = time.perf_counter()
                renderer.draw(view, settings[f])
                ctx.finish()
                times[f].append(time.perf_counter() - start)
    finally:
        renderer.release()
    reference = float(np.median(times["mip"]))
    for f in FILTERS:
        median = float(np.median(times[f]))
        low = min(times[f]) / min(times["mip"]) - 1.0
        print(f"{f:9s} median {median * 1e3:8.1f} ms  ({median / reference - 1.0:+.1%} against mip, "
              f"{args.runs} interleaved runs, {args.size}², min {min(times[f]) * 1e3:.1f} ms: {low:+.1%})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
