"""``burnish bench envcases``: the viewer's default environment setting on every environment case
of the conformance suite (not those at a distance), against a converged CPU reference, with its
frame time.

Each case is rendered at half its size (a quarter of the pixels, ≤ 2 × 2 rays: a converged
float64 reference of every case at full size takes hours on 2 vCPUs) by the CPU reference
renderer with :data:`REFERENCE_SPP` samples per pixel and two seeds (their mean is the
reference; seed A against it is the reference's own noise), and by the viewer with its default
RenderSettings. Printed per case: mean FLIP, the lobe energy error (measure.lobe_mask), the
reference noise on both, and the median frame time (wall clock around draw + glFinish). The
issue's targets: FLIP ≤ 0.02, |energy| ≤ 1 %.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from pathlib import Path

from burnish.errors import UsageError

from .measure import errors, lobe_mask, reference_images
from .scenes import prepare

REFERENCE_SPP = 4096
FLIP_TARGET = 0.02
ENERGY_TARGET = 0.01

EPILOG = """\
examples:
  burnish bench envcases                               every environment case, default setting
  burnish bench envcases --cases 'fig15*' --samples 512 --lod-bias 0
"""


def add(sub) -> None:
    parser = sub.add_parser("envcases", help="default environment setting on every environment case vs a converged reference",
                            description=__doc__.split("\n\n")[1].replace("\n", " "), epilog=EPILOG,
                            formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cases", default=None, metavar="GLOB", help="only the cases whose id matches")
    parser.add_argument("--samples", type=int, default=None, metavar="N", help="override the default sample count")
    parser.add_argument("--lod-bias", type=float, default=None, metavar="B", help="override the default LOD bias")
    parser.add_argument("--spp", type=int, default=REFERENCE_SPP, metavar="N",
                        help=f"reference samples per pixel (default {REFERENCE_SPP})")
    parser.add_argument("--frames", type=int, default=3, metavar="N", help="timed frames per case (default 3)")
    parser.add_argument("--out", type=Path, default=Path("out/tradeoff"), metavar="DIR",
                        help="folder of the reference cache (DIR/references) and envcases.json")
    parser.add_argument("--threads", type=int, default=2, metavar="N", help="LP_NUM_THREADS (default 2)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    os.environ["LP_NUM_THREADS"] = str(args.threads)
    import numpy as np

    from burnish.conformance.runner.cases import load_cases

    from ..camera import choose_view
    from ..renderer import Renderer, RenderSettings, headless_context

    # Not the cases at a distance: their footprint average needs 16 × 16 rays a pixel, and what they
    # measure is the minified scratch map (burnish bench tradeoff --minification), not this setting.
    cases = [c for c in load_cases(args.cases, twins=False) if c.monte_carlo and not c.at_distance]
    if not cases:
        raise UsageError(f"--cases {args.cases!r}: no environment case matches")
    ctx = headless_context()
    overrides = {k: v for k, v in (("samples", args.samples), ("lod_bias", args.lod_bias)) if v is not None}
    rows = []
    print(f"envcases: {ctx.info['GL_RENDERER']}, LP_NUM_THREADS={args.threads}; viewer "
          f"{overrides or 'defaults'}; reference {args.spp} spp x 2 seeds, half size")
    print(f"{'case':<44}{'FLIP':>8}{'energy':>9}{'noise F':>9}{'noise E':>9}{'ms':>8}")
    for case in cases:
        prepared = prepare(case, False)
        a, b, coverage, _ = reference_images(case, prepared, args.spp, args.out / "references",
                                                      "normative", 2, False)
        reference = 0.5 * (a + b)
        mask = lobe_mask(reference, coverage)
        renderer = Renderer(ctx, prepared.scene)
        width, height = prepared.size
        view = choose_view(prepared.scene, width / height, prepared.camera)
        settings = RenderSettings(width, height, supersample=prepared.supersample, conformance_sampling=True,
                                  **overrides)
        image = renderer.render(view, settings)[..., :3].astype(np.float64)
        times = []
        for _ in range(args.frames):
            start = time.perf_counter()
            renderer.draw(view, settings)
            ctx.finish()
            times.append(1e3 * (time.perf_counter() - start))
        renderer.release()
        e = errors(reference, image, mask)
        noise = errors(reference, a, mask)
        row = {"case": case.id, "flip": e["flip"], "energy": e["energy"], "rel_l1": e["rel_l1"],
               "noise_flip": noise["flip"], "noise_energy": noise["energy"], "time_ms": statistics.median(times),
               "samples": settings.samples, "lod_bias": settings.lod_bias}
        rows.append(row)
        ok = "" if e["flip"] <= FLIP_TARGET and abs(e["energy"]) <= ENERGY_TARGET else "  (over target)"
        print(f"{case.id:<44}{e['flip']:>8.4f}{e['energy']:>+9.4f}{noise['flip']:>9.4f}{noise['energy']:>+9.4f}"
              f"{row['time_ms']:>8.0f}{ok}", flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "envcases.json").write_text(json.dumps(rows, indent=1))
    passed = sum(r["flip"] <= FLIP_TARGET and abs(r["energy"]) <= ENERGY_TARGET for r in rows)
    print(f"{passed}/{len(rows)} cases within FLIP ≤ {FLIP_TARGET} and |energy| ≤ {ENERGY_TARGET:.0%}")
    return 0
