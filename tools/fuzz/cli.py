"""``burnish bench fuzz``: long fuzzing runs of burnish's readers (the engine is :mod:`burnish.tools.fuzz`)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

DESCRIPTION = """\
Feed seeded, structure-aware mutations of the samples (JSON, GLB/buffer bytes, USD text) to
burnish's readers and count what happens to each input: it loads, it is refused with one of
burnish's own clean errors (expected), or anything else happens (a finding): another
exception, a hang past --time-limit, bytes of a canary file outside the asset's folder in a
message or an output file, or (target validate) a file that `burnish validate` passes and the
loader refuses. Findings are saved as folders under --findings; copy one into
tools/tests/fuzz_regressions/ to make it a regression test.

targets: gltf-load (burnish.scene.gltf.load), validate (validate, then the loader),
usd-load (burnish.scene.usd.load), gltf-to-usd and usd-to-gltf (burnish convert).
Input i of target T under --seed S is the same on every run, so --start and --count split a
long run into pieces. Exit status: 0 no finding, 1 findings, 2 bad arguments.
"""

EPILOG = """\
examples:
  burnish bench fuzz --count 200                                  a quick run, every target
  burnish bench fuzz --targets gltf-load,validate --count 10000 --seed 1
  nice -n 19 burnish bench fuzz --count 10000 --findings out/fuzz  the long run
  burnish bench fuzz --replay tools/tests/fuzz_regressions         replay saved findings
"""


def add(sub) -> None:
    from . import DEFAULT_TIME_LIMIT_S, TARGETS

    parser = sub.add_parser("fuzz", help="fuzz the glTF/USD readers, validator and converters",
                            description=DESCRIPTION, epilog=EPILOG,
                            formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--targets", default=",".join(TARGETS), metavar="T,T",
                        help=f"comma-separated targets (default: all: {','.join(TARGETS)})")
    parser.add_argument("--count", type=int, default=1000, metavar="N", help="inputs per target (default 1000)")
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="random seed (default 0)")
    parser.add_argument("--start", type=int, default=0, metavar="I", help="first input index (default 0)")
    parser.add_argument("--findings", type=Path, default=Path("fuzz-findings"), metavar="DIR",
                        help="where findings are saved (default fuzz-findings/)")
    parser.add_argument("--time-limit", type=float, default=DEFAULT_TIME_LIMIT_S, metavar="S",
                        help=f"seconds one input may take before it counts as a hang (default {DEFAULT_TIME_LIMIT_S:g})")
    parser.add_argument("--replay", type=Path, metavar="DIR",
                        help="replay a saved finding, or every finding folder under DIR, instead of fuzzing")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from burnish.errors import CheckFailed, UsageError

    from . import TARGETS, Workspace, check_one, fuzz, read_regression

    if args.replay is not None:
        folders = [args.replay] if (args.replay / "finding.json").is_file() else \
            sorted(path.parent for path in args.replay.glob("*/finding.json"))
        if not folders:
            raise UsageError(f"{args.replay}: no finding.json there or in its subfolders")
        workspace, bad = Workspace(), 0
        try:
            for folder in folders:
                target, files = read_regression(folder)
                outcome = check_one(target, workspace, files, args.time_limit)
                bad += outcome.status == "finding"
                print(f"{folder}: {target}: {outcome.status}"
                      + (f" ({outcome.kind}: {outcome.message.splitlines()[0] if outcome.message else ''})"
                         if outcome.kind else ""))
        finally:
            workspace.close()
        if bad:
            raise CheckFailed(f"{bad} of {len(folders)} replayed inputs still fail")
        return 0
    targets = [name.strip() for name in args.targets.split(",") if name.strip()]
    unknown = [name for name in targets if name not in TARGETS]
    if unknown or not targets:
        raise UsageError(f"--targets: unknown target {', '.join(unknown) or '(none)'} (allowed: {', '.join(TARGETS)})")
    if args.count < 1:
        raise UsageError(f"--count must be ≥ 1, got {args.count}")
    tallies = fuzz(targets, args.count, args.seed, findings=args.findings, time_limit_s=args.time_limit,
                   start=args.start, progress=not args.no_progress,
                   on_finding=lambda line: print(f"finding: {line}", file=sys.stderr),
                   on_progress=(lambda line: print(f"so far: {line}", flush=True)) if args.no_progress else None)
    print(f"fuzz  seed {args.seed}  inputs {args.start} … {args.start + args.count - 1} per target")
    for target, tally in tallies.items():
        print(tally.line(target))
    found = sum(len(tally.findings) for tally in tallies.values())
    if found:
        raise CheckFailed(f"{found} unexpected outcome(s); inputs saved under {args.findings}/")
    return 0
