"""Frame time of the viewer on conformance cases, this checkout's shaders against another shader folder.

Each case is drawn as ``burnish conform render`` draws it (its size and supersampling, the §6.5
sampling rule, environment on) at the given sample count, once with this checkout's shaders and,
with ``--against DIR``, once with the shaders in DIR (for example an older revision's, unpacked
in the repository's ignored out/: ``mkdir -p out/old && git archive REV viewer/shaders | tar -x
-C out/old``); the two are interleaved frame by frame, so that a change of the machine's load
hits both alike, after one warm-up frame each (shader compile, uploads). Timed: the wall clock
around draw + glFinish (GL timer queries are useless on llvmpipe, DESIGN §8). Printed: the
median, min and max per case and shader folder, the load average and LP_NUM_THREADS, which the
figures depend on.

Example::

    mkdir -p out/old && git archive 0a325b6 viewer/shaders | tar -x -C out/old
    LP_NUM_THREADS=2 python -m burnish.viewer.case_bench --against out/old/viewer/shaders \\
        --samples 256 dielectric-grazing-outdoor-env-only fig13-as-object-studio
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path


def measure(case, samples: int, frames: int, folders: dict) -> dict:
    """{label: [seconds per frame]} for ``case`` drawn with each shader folder (None: this checkout's)."""
    from .camera import choose_view
    from .programs import ProgramCache
    from .renderer import Renderer, RenderSettings, headless_context

    ctx = headless_context()
    width, height = case.size
    settings = RenderSettings(width, height, samples=samples, supersample=case.data["supersample"],
                              conformance_sampling=True, use_environment=True, background=False)
    setups = {}
    try:
        for label, folder in folders.items():
            scene = case.scene()
            view = choose_view(scene, width / height, case.data["camera"])
            programs = ProgramCache(ctx) if folder is None else ProgramCache(ctx, search_dirs=(Path(folder),))
            setups[label] = (Renderer(ctx, scene, programs=programs), programs, view)
        times = {label: [] for label in setups}
        for round_ in range(frames + 1):
            for label, (renderer, _, view) in setups.items():
                start = time.perf_counter()
                renderer.draw(view, settings)
                ctx.finish()
                if round_ > 0:          # round 0 compiles the programs (and JITs them on llvmpipe)
                    times[label].append(time.perf_counter() - start)
    finally:
        for renderer, programs, _ in setups.values():
            renderer.release()
            programs.release()
    return times


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m burnish.viewer.case_bench",
                                     description=__doc__.split("\n\n")[0],
                                     epilog=__doc__.split("Example::", 1)[1],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("cases", nargs="+", metavar="CASE", help="case ids or globs (conformance/cases)")
    parser.add_argument("--samples", type=int, default=256, metavar="N", help="environment samples (default 256)")
    parser.add_argument("--frames", type=int, default=6, metavar="N", help="timed frames per folder (default 6)")
    parser.add_argument("--against", type=Path, default=None, metavar="DIR", help="a second shader folder")
    args = parser.parse_args(argv)
    if args.against is not None and not (args.against / "surface.frag").is_file():
        parser.error(f"--against {args.against}: no surface.frag there (pass the folder that holds the shaders)")
    from burnish.conformance.runner.cases import load_cases

    folders = {"this checkout": None}
    if args.against is not None:
        folders[str(args.against)] = args.against
    print(f"LP_NUM_THREADS={os.environ.get('LP_NUM_THREADS', 'unset')}, {args.samples} samples, "
          f"{args.frames} interleaved frames per folder")
    for pattern in args.cases:
        for case in load_cases(pattern, twins=False):
            times = measure(case, args.samples, args.frames, folders)
            for label, values in times.items():
                print(f"{case.id:45} {label:>30}: median {statistics.median(values):.3f} s "
                      f"(min {min(values):.3f}, max {max(values):.3f})", flush=True)
    print("load average (1, 5, 15 min): " + ", ".join(f"{x:.2f}" for x in os.getloadavg()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
