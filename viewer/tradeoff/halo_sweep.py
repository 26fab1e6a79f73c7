"""The far field's line and halo (spec §4.10 eq. (F14)) over a grid of (w, β), rendered by the viewer.

``python -m burnish.viewer.tradeoff.halo_sweep`` renders the minification ladder (the study of
``burnish bench tradeoff --minification``: the same cameras, 48² images and cached ground truths) with
the far field at each (w, β), one moment lookup and 2 × 2 (eq. (F10)), and prints each error as a
share of mipmapped Δ's at 8, 16 and 32 : 1, with the issue's bar (a third) marked; then it judges the
two cases at a distance (the conformance level ``distance``) with each (w, β), by their box means and
budgets. Each (w, β) is a copy of ``viewer/shaders`` with ``HALO_WEIGHT`` and ``LINE_NARROWING``
replaced (as ``farfield_bench --parts`` and the conformance mutants patch theirs); the viewer's own
files are not touched. The ground truths come from ``--out``/references, where the minification study
keeps them; those missing are rendered first (minutes each on two cores at the full size).

This is how the model's HALO_WEIGHT and LINE_NARROWING were chosen (spec §4.10, *The rest as a
line and a halo*); ``footprint_models --halo`` scores the same grid on the reference's own rays.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

EPILOG = """\
examples:
  python -m burnish.viewer.tradeoff.halo_sweep                         the chosen point, one rest lobe and two more
  python -m burnish.viewer.tradeoff.halo_sweep --halo 0.07:0.6,0.1:0.65,0.1:0.7,0.15:0.8
  python -m burnish.viewer.tradeoff.halo_sweep --quick --out out/hs-quick   tiny images (seconds; not the study)
"""

#: The shader text each (w, β) replaces (viewer/shaders/farfield.glsl; a test keeps it current).
CONSTANTS = "const float HALO_WEIGHT = {w};\nconst float LINE_NARROWING = {b};\n"
#: The issue's bar at 8 : 1 and beyond: the far field's error at most a third of mipmapped Δ's.
BAR = 1.0 / 3.0
#: The ladder's levels the shares are taken at (2^level texels per pixel).
LEVELS = (3, 4, 5)


def _default_halos():
    from burnish.conformance.farfield import HALO_WEIGHT, LINE_NARROWING

    return [(HALO_WEIGHT, 0.0), (0.07, 0.6), (HALO_WEIGHT, LINE_NARROWING), (0.1, 0.7)]


def shader_copy(folder: Path, weight: float, narrowing: float) -> Path:
    """A copy of the viewer's shaders with the line and halo at (``weight``, ``narrowing``)."""
    from burnish.conformance.farfield import HALO_WEIGHT, LINE_NARROWING
    from burnish.viewer.programs import patched_shader_copy

    old = CONSTANTS.format(w=HALO_WEIGHT, b=LINE_NARROWING)
    new = CONSTANTS.format(w=float(weight), b=float(narrowing))
    return patched_shader_copy(folder, (("farfield.glsl", old, new),), "halo_sweep")


def _label(shape) -> str:
    return f"w {shape[0]:g} β {shape[1]:g}"


def sweep_ladder(halos, out: Path, quick: bool = False, scenes=("punctual", "studio"), levels=LEVELS,
                 progress: bool = True) -> list[dict]:
    """Per scene and level: each (w, β)'s FLIP and relative L1 with one lookup and 2 × 2, as shares
    of mipmapped Δ's on the same rungs."""
    from burnish.viewer.camera import scene_view
    from burnish.viewer.programs import ProgramCache
    from burnish.viewer.renderer import Renderer, RenderSettings, headless_context

    from . import minification as M

    config = M.QUICK if quick else M.FULL
    ctx = headless_context()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        copies = {shape: shader_copy(Path(tmp) / str(k), *shape) for k, shape in enumerate(halos)}
        for kind in scenes:
            scene = M.load_scene(kind)
            env = scene.environment is not None
            extra = {} if config.viewer_samples is None else {"samples": config.viewer_samples}
            base = RenderSettings(config.size, config.size, use_environment=env, background=False, **extra)
            plain = Renderer(ctx, scene)
            renderers = {shape: Renderer(ctx, scene, programs=ProgramCache(ctx, search_dirs=(folder,)))
                         for shape, folder in copies.items()}
            try:
                for level in levels:
                    camera = M.level_camera(scene, level, config.size)
                    truth, _ = M.reference(scene, kind, camera, config.size, M.supersample(level, config),
                                           config.env_spp if env else 1, out / "references", f"{kind}-{level}",
                                           2, progress)
                    view = scene_view(camera, 1.0)
                    mip = M.image_errors(truth, plain.render(view, M.method_settings("mip", base))[..., :3]
                                         .astype(np.float64))
                    row = {"scene": kind, "level": level, "texels_per_pixel": 2 ** level, "mip": mip, "halos": {}}
                    for shape, renderer in renderers.items():
                        cells = {}
                        for method in ("farfield", "farfield2"):
                            image = renderer.render(view, M.method_settings(method, base))[..., :3].astype(np.float64)
                            errors = M.image_errors(truth, image)
                            cells[method] = {**errors, "flip_share": errors["flip"] / mip["flip"],
                                             "rel_l1_share": errors["rel_l1"] / mip["rel_l1"]}
                        row["halos"][_label(shape)] = cells
                    rows.append(row)
                    if progress:
                        print(f"  {kind} {2 ** level}:1 done", file=sys.stderr, flush=True)
            finally:
                for renderer in (plain, *renderers.values()):
                    renderer.release()
    return rows


def sweep_distance_cases(halos) -> list[dict]:
    """Each case at a distance with each (w, β): passed, the box means outside their budget, and the range
    of the box means' relative error (rendered by the route's own render_case, judged by its compare, as
    conformance/tests/test_conform_distance)."""
    from burnish.conformance.runner.compare import compare
    from burnish.conformance.runner.distance import load_distance_cases
    from burnish.conformance.runner.references import load_reference
    from burnish.conformance.runner.viewer import render_case
    from burnish.viewer.programs import ProgramCache
    from burnish.viewer.renderer import headless_context

    ctx = headless_context()
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        copies = {shape: shader_copy(Path(tmp) / str(k), *shape) for k, shape in enumerate(halos)}
        for case in load_distance_cases():
            ref = load_reference(case)
            row = {"case": case.id, "halos": {}}
            for shape, folder in copies.items():
                image = render_case(case, programs=ProgramCache(ctx, search_dirs=(folder,)))
                judged = compare(case.id, ref.radiance, image, ref.coverage, case.tolerance, ref.variance,
                                 with_flip=False, candidate_variance=ref.candidate_variance(case.tolerance))
                errors, outside = [], 0
                for region in case.tolerance["regions"]:
                    x0, y0, x1, y1 = region["box"]
                    error = float(image[y0:y1, x0:x1].mean() / ref.radiance[y0:y1, x0:x1].mean() - 1.0)
                    errors.append(error)
                    outside += abs(error) > region["mean"]["rel"]
                row["halos"][_label(shape)] = {"passed": bool(judged.passed), "boxes_outside": int(outside),
                                               "boxes": len(errors), "min": min(errors), "max": max(errors)}
            results.append(row)
    return results


def format_report(ladder, cases) -> str:
    """The text tables: shares of mipmapped Δ's per (w, β), * over the bar; then the distance cases."""
    lines = []
    if ladder:
        lines.append(f"the far field's share of mipmapped Δ's error, one lookup and 2 × 2 (eq. (F10)); * above {BAR:.3f}")
        lines.append(f"  {'scene':8s}  {'min.':>5s}  {'w, β':14s}  {'FLIP':>7s}  {'L1':>7s}  {'FLIP 2×2':>8s}  {'L1 2×2':>7s}")
        for row in ladder:
            for label, cell in row["halos"].items():
                values = [cell[m][k] for m in ("farfield", "farfield2") for k in ("flip_share", "rel_l1_share")]
                text = "  ".join(f"{v:7.3f}{'*' if v > BAR else ' '}" for v in values)
                lines.append(f"  {row['scene']:8s}  {row['texels_per_pixel']:>3d}:1  {label:14s}  {text}")
    for row in cases:
        lines.append(f"{row['case']}: box means against the case's budget")
        for label, c in row["halos"].items():
            lines.append(f"  {label:14s}  {'pass' if c['passed'] else 'FAIL'}, {c['boxes_outside']} of {c['boxes']} "
                         f"outside, {100 * c['min']:+.0f} % … {100 * c['max']:+.0f} %")
    return "\n".join(lines)


def main(argv=None) -> int:
    from .footprint_models import parse_halos

    parser = argparse.ArgumentParser(prog="python -m burnish.viewer.tradeoff.halo_sweep",
                                     description=__doc__.split("\n\n")[0], epilog=EPILOG,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--halo", type=parse_halos, default=None, metavar="W:B,…",
                        help="the (w, β) to render (default: one rest lobe, 0.07:0.6, the model's, 0.1:0.7)")
    parser.add_argument("--scenes", default="punctual,studio", metavar="A,B",
                        help="ladder scenes (punctual, studio; default both)")
    parser.add_argument("--no-cases", action="store_true", help="skip the cases at a distance")
    parser.add_argument("--quick", action="store_true",
                        help="the minification study's quick configuration (8² images, levels 0 and 3: seconds, "
                             "a smoke test rather than a measurement)")
    parser.add_argument("--out", type=Path, default=Path("out/tm"), metavar="DIR",
                        help="where the minification study's ground truths are cached (DIR/references) and "
                             "halo-sweep.json is written (default out/tm, the study's)")
    args = parser.parse_args(argv)
    scenes = [s.strip() for s in args.scenes.split(",") if s.strip()]
    if not scenes or any(s not in ("punctual", "studio") for s in scenes):
        parser.error(f"--scenes takes punctual and studio, got {args.scenes!r}")
    halos = args.halo or _default_halos()
    levels = (3,) if args.quick else LEVELS
    ladder = sweep_ladder(halos, args.out, args.quick, scenes, levels)
    cases = [] if args.no_cases else sweep_distance_cases(halos)
    print(format_report(ladder, cases))
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "halo-sweep.json"
    path.write_text(json.dumps({"halos": halos, "quick": args.quick, "ladder": ladder, "cases": cases}, indent=1))
    print(f"report: {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
