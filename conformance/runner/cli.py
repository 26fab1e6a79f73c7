"""``burnish conform run | check | regenerate``: the conformance suite's command line."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from burnish.errors import CheckFailed, UsageError

EPILOG = """\
examples:
  burnish conform list                         one line per case (id, levels, size, lighting)
  burnish conform list --json > manifest.json  every case with every value resolved (the contract)
  burnish conform render 'fig12*' -o renders/  render cases with the reference viewer, by the contract
  burnish conform check renders/               judge the images of any engine (ID.exr per case)
  burnish conform check renders/ --level punctual   an engine without environment lighting
  burnish conform run --cases 'fig1*' --report out/conform   render + check in one step
  burnish conform regenerate --cases 'hard-*'  re-render references with the CPU reference renderer

Cases are conformance/cases/*.json, references conformance/references/; the contract (camera,
pixel grid, environment mapping, texture filtering, output) is conformance/README.md and spec
§6.4. Levels: punctual, environment, usd, distance (a claim judges the cases whose levels it
includes; distance: minified scratch maps against footprint averages, spec §6.7).
Exit status: 0 when every judged case passes, 1 when one fails, 2 on bad input.
"""


def register(subparsers) -> None:
    from .manifest import DEFAULT_CLAIM, LEVELS

    parser = subparsers.add_parser("conform", help="the rendering conformance suite",
                                   description="List, render, check and regenerate the conformance cases.",
                                   epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(title="conform commands", metavar="WHAT", required=True)
    listing = sub.add_parser("list", help="the cases, with every rendering parameter resolved",
                             epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    listing.add_argument("--json", action="store_true", help="print the manifest as JSON (conformance/README.md)")
    listing.add_argument("--cases", metavar="GLOB", help="case ids to list (default: all, USD twins included)")
    listing.set_defaults(func=_list)
    render = sub.add_parser("render", help="render cases with the reference viewer into a folder check accepts",
                            epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    render.add_argument("patterns", metavar="CASE", nargs="*", help="case ids or globs (default: every case)")
    render.add_argument("-o", "--output", metavar="DIR", required=True, help="folder for ID.exr (created)")
    render.add_argument("--technique", choices=("mdf", "normal-map", "none"),
                        help="override the cases' technique (normal-map: the naive baseline, which fails)")
    render.add_argument("--texture-filtering", choices=("bilinear-base-level", "trilinear"),
                        default="bilinear-base-level",
                        help="bilinear-base-level (spec §6.5, default) or trilinear mipmapping (fails; "
                             "for the diagnosis)")
    _samples(render)
    render.set_defaults(func=_render)
    run = sub.add_parser("run", help="render every case with the reference viewer and check it",
                         epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    run.add_argument("--cases", metavar="GLOB", help="case ids to run (default: all, USD twins included)")
    run.add_argument("-o", "--output", metavar="DIR", help="keep the rendered ID.exr here (default: a temporary folder)")
    _samples(run)
    _report(run)
    run.set_defaults(func=_run)
    check = sub.add_parser("check", help="judge a folder of images rendered by any engine",
                           epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    check.add_argument("folder", metavar="DIR", help="ID.exr (linear radiance, RGB) per judged case id")
    check.add_argument("--cases", metavar="GLOB", help="case ids to judge (default: every case of the claim)")
    check.add_argument("--level", action="append", choices=LEVELS, metavar="LEVEL",
                       help=f"a feature level claimed ({', '.join(LEVELS)}; repeat for several; default "
                            f"{' + '.join(DEFAULT_CLAIM)}): the cases whose levels all lie in the claim are judged")
    check.add_argument("--no-diagnose", action="store_true",
                       help="on failure, do not re-render the case with the reference viewer in known wrong "
                            "configurations (mipmaps, sRGB scratch map) to name the likely cause")
    _report(check)
    check.set_defaults(func=_check)
    regen = sub.add_parser("regenerate", help="re-render the stored references with the CPU reference renderer",
                           epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    regen.add_argument("--cases", metavar="GLOB", help="case ids to regenerate (default: all)")
    regen.add_argument("--force", action="store_true",
                       help="overwrite references even when the model's code hash and the case are unchanged")
    regen.add_argument("--workers", type=int, default=2, metavar="N", help="processes (default 2)")
    regen.set_defaults(func=_regenerate)


def _samples(parser):
    parser.add_argument("--samples", type=int, metavar="N",
                        help="the viewer's environment samples per shading point in place of each case's "
                             "viewer.samples (to try another count; environment cases only)")


def _report(parser):
    parser.add_argument("--report", metavar="DIR", help="write results.json and index.html (+ PNGs) here")
    parser.add_argument("--no-flip", action="store_true", help=argparse.SUPPRESS)


def _table(comparisons, seconds=None) -> str:
    head = f"{'case':44} {'FLIP':>7} {'p99':>7} {'max err':>9} {'at':>10} {'fail %':>7}  result"
    lines = [head, "-" * len(head)]
    for c in comparisons:
        s = c.stats
        at = s.get("max_abs_error_pixel")
        lines.append(f"{c.case:44} {s.get('flip_mean', float('nan')):7.4f} {s.get('flip_p99', float('nan')):7.4f} "
                     f"{s.get('max_abs_error', float('nan')):9.3g} {str(tuple(at)) if at else '-':>10} "
                     f"{100 * s.get('fail_share', 1.0):7.3f}  {'pass' if c.passed else 'FAIL: ' + '; '.join(c.reasons)}"
                     + (f"  ({seconds[c.case]:.1f} s)" if seconds else ""))
    return "\n".join(lines)


def judge(cases, candidate_of, report=None, with_flip=True, stream=None, diagnose=False, seconds_of=None,
          timed="rendering"):
    """Compare each case's candidate (``candidate_of(case)`` → (H, W, 3) or an exception) with its
    reference; print the table, write the report; returns the list of Comparisons. With
    ``diagnose``, a failing case is re-rendered in the known wrong configurations
    (:func:`.diagnose.diagnose_by_rendering`) to name the likely cause. The table's seconds are
    ``seconds_of[id]`` where given (renders made beforehand), else the time ``candidate_of`` took,
    and the summary line calls them ``timed``."""
    from .compare import Comparison, compare
    from .diagnose import diagnose_by_rendering
    from .references import load_reference

    stream = sys.stdout if stream is None else stream
    comparisons, seconds, images = [], {}, {}
    for case in cases:
        try:
            ref = load_reference(case)
        except UsageError as error:   # a case without its reference fails; the others are judged
            comparisons.append(Comparison(case.id, False, [str(error)]))
            seconds[case.id] = 0.0
            continue
        start = time.perf_counter()
        try:
            candidate = candidate_of(case)
        except UsageError as error:
            comparisons.append(Comparison(case.id, False, [str(error)]))
            seconds[case.id] = time.perf_counter() - start
            continue
        seconds[case.id] = time.perf_counter() - start
        result = compare(case.id, ref.radiance, candidate, ref.coverage, case.tolerance, ref.variance,
                         with_flip=with_flip, candidate_variance=ref.candidate_variance(case.tolerance))
        result.stats["seconds"] = round(seconds[case.id], 3)
        if diagnose and not result.passed and "fail_share_interior" in result.stats:
            def share_against(case, image, ref=ref, candidate=candidate):
                return compare(case.id, image, candidate, ref.coverage, case.tolerance, ref.variance, with_flip=False,
                               candidate_variance=ref.candidate_variance(case.tolerance)).stats["fail_share_interior"]

            causes = diagnose_by_rendering(case, candidate, result.stats["fail_share_interior"], share_against,
                                           reference=ref.radiance)
            if causes:
                result.reasons.append("likely cause: " + " | ".join(causes))
                result.stats.setdefault("likely_causes", []).extend(causes)
        comparisons.append(result)
        images[case.id] = (ref.radiance, candidate)
    seconds.update({k: v for k, v in (seconds_of or {}).items() if k in seconds})
    for result in comparisons:
        if "seconds" in result.stats:
            result.stats["seconds"] = round(seconds[result.case], 3)
    print(_table(comparisons, seconds), file=stream)
    failed = [c.case for c in comparisons if not c.passed]
    total = sum(seconds.values())
    slowest = sorted(seconds, key=seconds.get, reverse=True)[:3]
    print(f"{len(comparisons) - len(failed)}/{len(comparisons)} cases pass; {total:.1f} s {timed}; slowest: "
          + ", ".join(f"{k} {seconds[k]:.1f} s" for k in slowest), file=stream)
    if report is not None:
        from .report import write_report

        path = write_report(Path(report), cases, comparisons, images)
        print(f"wrote {path}", file=stream)
    return comparisons


def _finish(comparisons):
    failed = [c.case for c in comparisons if not c.passed]
    if failed:
        raise CheckFailed(f"{len(failed)} case(s) failed: {', '.join(failed)}")
    return 0


def _select(patterns, twins=True):
    """The cases matching any of ``patterns`` (globs; all when empty), in case order, once each."""
    from .cases import load_cases

    if not patterns:
        return load_cases(twins=twins)
    chosen = {}
    for pattern in patterns:
        for case in load_cases(pattern, twins=twins):
            chosen[case.id] = case
    return [c for c in load_cases(twins=twins) if c.id in chosen]


def _list(args) -> int:
    from .manifest import case_levels, check_finite, manifest

    cases = _select([args.cases] if args.cases else [])
    if args.json:
        data = manifest(cases)
        for entry in data["cases"]:
            check_finite(entry)
        print(json.dumps(data, indent=1, ensure_ascii=False))
        return 0
    for case in cases:
        env = case.data["environment"]
        light = ("lights" if case.data["lights"] else "no lights") + (
            f" + {Path(env['file']).stem} {env['rotationDegrees']:g}° ×{env['intensity']:g}" if env else "")
        print(f"{case.id:46} {','.join(case_levels(case)):22} {case.size[0]:>3}×{case.size[1]:<3} "
              f"N={case.data['supersample']}  {light}")
    print(f"{len(cases)} cases; burnish conform list --json for every parameter")
    return 0


def render_cases(cases, folder: Path, technique=None, texture_filtering="bilinear-base-level", stream=None,
                 samples=None):
    """Render ``cases`` with the reference viewer into ``folder``/ID.exr; returns {id: seconds}.
    samples : environment samples in place of each case's ``viewer.samples`` (None: the case's)."""
    from burnish.exr import write_exr

    from .viewer import render_case

    stream = sys.stdout if stream is None else stream
    folder.mkdir(parents=True, exist_ok=True)
    seconds = {}
    for number, case in enumerate(cases, 1):
        start = time.perf_counter()
        image = render_case(case, technique=technique, texture_filtering=texture_filtering, samples=samples)
        write_exr(folder / f"{case.id}.exr", image, error=UsageError)
        seconds[case.id] = time.perf_counter() - start
        print(f"[{number}/{len(cases)}] {case.id}: {seconds[case.id]:.1f} s", file=stream, flush=True)
    return seconds


def _render(args) -> int:
    cases = _select(args.patterns)
    folder = Path(args.output)
    _check_samples(args.samples)
    seconds = render_cases(cases, folder, args.technique, args.texture_filtering, samples=args.samples)
    print(f"wrote {len(cases)} image(s) to {folder} in {sum(seconds.values()):.1f} s; "
          f"judge them with: burnish conform check {folder}" + (" --level usd --level punctual --level environment"
                                                                if any(c.original for c in cases) else ""))
    return 0


def _run(args) -> int:
    import tempfile

    cases = _select([args.cases] if args.cases else [])
    with tempfile.TemporaryDirectory(prefix="burnish-conform-") as tmp:
        folder = Path(args.output) if args.output else Path(tmp)
        _check_samples(args.samples)
        rendered = render_cases(cases, folder, samples=args.samples)
        return _finish(judge(cases, lambda case: read_candidate(folder, case.id), args.report, not args.no_flip,
                             seconds_of=rendered))


def _check_samples(samples):
    if samples is not None and samples < 1:
        raise UsageError(f"--samples {samples}: must be at least 1")


def read_candidate(folder: Path, case_id: str):
    """The candidate image of ``case_id`` in ``folder``: ID.exr, linear radiance, RGB (alpha ignored)."""
    path = folder / f"{case_id}.exr"
    if not path.is_file():
        raise UsageError(f"{path}: missing (one linear EXR per case id; burnish conform list names them)")
    from burnish.conformance.reference.output import read_exr

    image = read_exr(path)
    if image.shape[2] < 3:
        raise UsageError(f"{path}: needs RGB channels, has {image.shape[2]}")
    return image[..., :3]


def _check(args) -> int:
    from .manifest import DEFAULT_CLAIM, judged_in

    folder = Path(args.folder)
    if not folder.is_dir():
        raise UsageError(f"{folder}: no such folder")
    claim = tuple(args.level) if args.level else DEFAULT_CLAIM
    cases = [c for c in _select([args.cases] if args.cases else []) if judged_in(c, claim)]
    if not cases:
        raise UsageError(f"no case of the claim {' + '.join(claim)} matches {args.cases!r}")
    print(f"claim: {' + '.join(claim)} ({len(cases)} cases)")
    return _finish(judge(cases, lambda case: read_candidate(folder, case.id), args.report, not args.no_flip,
                         diagnose=not args.no_diagnose, timed="reading the images"))


def _regenerate(args) -> int:
    from .cases import REFERENCES_DIR, load_cases
    from .references import is_current, regenerate_case

    if args.workers < 1:
        raise UsageError(f"--workers {args.workers} must be ≥ 1")
    cases = load_cases(args.cases, twins=False)   # USD twins reuse their originals' references
    todo = [c for c in cases if args.force or not is_current(c)]
    skipped = [c.id for c in cases if c not in todo]
    if skipped:
        print(f"up to date (model code hash and case unchanged; --force overwrites): {', '.join(skipped)}")
    if not todo:
        raise UsageError("every selected reference is up to date; refusing to overwrite without --force")
    times = {}
    for number, case in enumerate(todo, 1):
        print(f"[{number}/{len(todo)}] {case.id} {case.size[0]}×{case.size[1]}", flush=True)
        meta = regenerate_case(case, REFERENCES_DIR, workers=args.workers, progress=True)
        times[case.id] = meta["wall_time_s"]
        print(f"    {meta['wall_time_s']:.1f} s, {meta['rays_per_pixel']} rays/pixel"
              + (f", {meta['spp']} environment samples/pixel" if meta["monte_carlo"] else ""), flush=True)
    print(f"regenerated {len(todo)} reference(s) in {sum(times.values()):.1f} s; slowest: "
          + ", ".join(f"{k} {times[k]:.1f} s" for k in sorted(times, key=times.get, reverse=True)[:3]))
    print(json.dumps(times))
    return 0
