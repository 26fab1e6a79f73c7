"""The commands of ``burnish bench tradeoff`` (and ``python -m burnish.viewer.tradeoff``)."""

from __future__ import annotations

import argparse
import os
import sys
import time
from dataclasses import asdict
from pathlib import Path

from burnish.errors import UsageError

from .measure import SceneResult, machine_description, measure_scene
from .scenes import NOISE_RATIO, SCENES, default_setting_fields

EPILOG = """\
examples:
  burnish bench tradeoff                          every scene and setting, report in out/tradeoff
  burnish bench tradeoff --quick --out out/tq     small images, few settings (a minute or two)
  burnish bench tradeoff --scenes kettle-studio,fig15-studio --rounds 9
  burnish bench tradeoff --threads 2 --no-anchor --no-fig11
  burnish bench tradeoff --minification only --quick --out out/tm   the minification study alone

see also: python -m burnish.viewer.tradeoff.footprint_models (the far field's models on the reference's own rays)
"""


def add(sub) -> None:
    """Add the ``tradeoff`` benchmark to the ``burnish bench`` subcommands."""
    parser = sub.add_parser(
        "tradeoff", help="viewer frame time against error vs the CPU reference, per setting (HTML report)",
        description=_package_doc().split("\n\n")[1].replace("\n", " "),
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("out/tradeoff"), metavar="DIR",
                        help="report folder (default out/tradeoff); references are cached in DIR/references")
    parser.add_argument("--quick", action="store_true",
                        help="eighth-size images, one ray a pixel, a few settings, 64-spp references, 2 rounds (for tests)")
    parser.add_argument("--scenes", default=None, metavar="A,B",
                        help=f"comma-separated subset of {', '.join(s.name for s in SCENES)}")
    parser.add_argument("--rounds", type=int, default=None, metavar="N",
                        help="timed interleaved rounds (default 3, quick 2)")
    parser.add_argument("--threads", type=int, default=2, metavar="N",
                        help="LP_NUM_THREADS for llvmpipe, set before the GL context exists (default 2)")
    parser.add_argument("--workers", type=int, default=2, metavar="N", help="reference renderer processes (default 2)")
    parser.add_argument("--no-fig11", action="store_true", help="skip the paper's Fig. 11 measurement")
    parser.add_argument("--no-anchor", action="store_true", help="skip the pyrender comparison")
    parser.add_argument("--minification", choices=("off", "on", "only"), default="off",
                        help="scratches at 1…32 texels per pixel against a supersampled reference (issue 15; "
                             "viewer/tradeoff/minification.py): off (default), on, or only (nothing else)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.threads < 1:
        raise UsageError(f"--threads must be ≥ 1, got {args.threads}")
    # llvmpipe reads LP_NUM_THREADS when the context is created: set it first.
    os.environ["LP_NUM_THREADS"] = str(args.threads)
    names = [s.name for s in SCENES]
    chosen = names if args.scenes is None else [n.strip() for n in args.scenes.split(",") if n.strip()]
    study = getattr(args, "minification", "off")   # callers building a Namespace may leave it out
    if study == "only":
        chosen, args.no_fig11, args.no_anchor = [], True, True
    unknown = [n for n in chosen if n not in names]
    if unknown:
        raise UsageError(f"--scenes: unknown scene(s) {', '.join(unknown)}; choose from {', '.join(names)}")
    rounds = args.rounds if args.rounds is not None else (2 if args.quick else 3)
    if rounds < 1:
        raise UsageError(f"--rounds must be ≥ 1, got {rounds}")
    from ..renderer import headless_context
    from . import report as tradeoff_report

    ctx = headless_context()
    machine = machine_description(ctx)
    print(f"bench tradeoff: {machine['gl_renderer']}; LP_NUM_THREADS={machine['lp_num_threads']}; "
          f"{machine['cpu_count']} CPUs; {rounds} interleaved rounds{' (quick)' if args.quick else ''}")
    started = time.perf_counter()
    results = []
    for spec in SCENES:
        if spec.name not in chosen:
            continue
        print(f"scene {spec.name}: {spec.description}")
        result = measure_scene(spec, args.quick, rounds, args.out / "references", args.workers, progress=not args.quick)
        results.append(result)
        print_scene(result)
    extra = {}
    if not args.no_fig11:
        from . import fig11

        extra["fig11"] = fig11.measure(size=128 if args.quick else 512, frames=rounds + (0 if args.quick else 3))
        print(fig11.format_table(extra["fig11"]))
    if not args.no_anchor:
        from . import pyrender_anchor

        extra["anchor"] = pyrender_anchor.measure([s for s in SCENES if s.name in chosen], quick=args.quick,
                                                  frames=rounds)
        print(pyrender_anchor.format_table(extra["anchor"]))
    if study != "off":
        from . import minification

        images = {}
        extra["minification"] = minification.measure(args.quick, args.out / "references", args.workers,
                                                     progress=not args.quick, images=images)
        minification.write(args.out, extra["minification"], images)
        extra["sections"] = [minification.html_table(extra["minification"])]
        print(minification.format_table(extra["minification"]))
    payload = {"machine": machine, "rounds": rounds, "quick": args.quick, "seconds": time.perf_counter() - started,
               "defaults": default_setting_fields(), "scenes": [asdict(r) for r in results], **extra}
    path = tradeoff_report.write(args.out, payload)
    print(f"report: {path}")
    bad = [f"{r.name} ({len(r.below_floor.get('flip', []))})" for r in results if not r.noise_ok]
    if bad:
        print(f"note: settings whose FLIP lies within {1 / NOISE_RATIO:g} x the reference's own noise are reported "
              f"as below the floor, not as numbers: {', '.join(bad)}")
    return 0


def print_scene(result: SceneResult) -> None:
    n = result.reference_noise
    unresolved = result.below_floor.get("flip", [])
    check = "every setting's FLIP is above it" if not unresolved else \
        f"{len(unresolved)} setting(s) within the noise floor (FLIP shown as '<floor')"
    print(f"  reference noise (2 seeds, {result.reference_spp} spp): FLIP {n['flip']:.5f}, rel L1 {n['rel_l1']:.5f}, "
          f"energy {n['energy']:+.5f}: {check}")
    print(f"  {'setting':<24}{'ms median':>10}{'p25–p75':>16}{'CPU ms':>9}{'FLIP':>16}{'rel RMSE*':>16}{'energy':>9}  ")
    for row in sorted(result.rows, key=lambda r: r["time_ms"]):
        marks = ("*" if row["key"] in result.front else " ") + ("D" if row["default"] else " ")
        print(f"  {row['label']:<24}{row['time_ms']:>10.1f}{row['time_p25']:>8.1f}–{row['time_p75']:<7.1f}"
              f"{row.get('cpu_median_ms', float('nan')):>9.1f}{_floored(row, 'flip', 'flip_resolved', 'flip_floor'):>16}"
              f"{_floored(row, 'rel_rmse', 'resolved', 'rel_rmse_floor'):>16}{row['energy']:>+9.4f}  {marks}")
    print("  (* Pareto front of frame time vs mean FLIP, D the viewer's default; rel RMSE* over the lobe with "
          "the reference's noise removed; '<x' = below the noise floor x, where the reference's noise is not "
          f"under {NOISE_RATIO:g} of the error)")


def _floored(row: dict, metric: str, flag: str, floor: str) -> str:
    return f"{row[metric]:.4f}" if row.get(flag, True) else f"<{row.get(floor, float('nan')):.4f}"


def main(argv=None) -> int:
    """``python -m burnish.viewer.tradeoff [options]``."""
    parser = argparse.ArgumentParser(prog="burnish bench")
    add(parser.add_subparsers(required=True))
    args = parser.parse_args(["tradeoff"] + list(sys.argv[1:] if argv is None else argv))
    try:
        return args.func(args)
    except UsageError as error:
        print(f"burnish: error: {error}", file=sys.stderr)
        return error.exit_code


def _package_doc() -> str:
    from . import __doc__ as doc

    return doc
