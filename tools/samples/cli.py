"""``burnish samples``: build, check and list the sample assets under ``samples/``."""

from __future__ import annotations

import argparse
import sys
import time

DESCRIPTION = """\
Regenerate samples/ (glTF scenes, scratch maps, HDR environments, invalid assets, index.json and
the README tables) from the code in tools/samples/, deterministically: two builds give the same
bytes. Everything under samples/ is generated; a full build removes files it did not write.
"""

BUILD_EPILOG = """\
examples:
  burnish samples build                        rebuild every sample
  burnish samples build --only rotation-test   rebuild one sample (and the textures it uses)
  burnish samples build --check                exit 1, listing stale files, if samples/ is not current
"""


def register(subparsers) -> None:
    parser = subparsers.add_parser("samples", help="build, check or list the sample assets",
                                   description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(title="subcommands", metavar="SUBCOMMAND")
    build = commands.add_parser("build", help="regenerate samples/ (or check that it is current)",
                                description=DESCRIPTION, epilog=BUILD_EPILOG,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    build.add_argument("--only", nargs="+", metavar="NAME", help="build only these samples")
    build.add_argument("--check", action="store_true",
                       help="rebuild into a temporary folder and compare with samples/ instead of writing")
    build.set_defaults(func=run_build)
    listing = commands.add_parser("list", help="print each sample with a one-line description",
                                  epilog="example:\n  burnish samples list",
                                  formatter_class=argparse.RawDescriptionHelpFormatter)
    listing.set_defaults(func=run_list)
    from .gallery import add_parser as add_render

    add_render(commands)
    parser.set_defaults(func=lambda args: parser.print_help() or 2)


def run_build(args: argparse.Namespace) -> int:
    from burnish.errors import CheckFailed

    from . import build

    start = time.perf_counter()
    if args.check:
        result = build.check(build.SAMPLES_DIR, args.only, progress=True)
        if result.ok:
            print(f"burnish: samples: samples/ is current ({time.perf_counter() - start:.1f} s)", file=sys.stderr)
            return 0
        for name in result.stale:
            print(f"stale: samples/{name} ({result.notes.get(name, 'bytes differ')})")
        for name in result.missing:
            print(f"missing: samples/{name}")
        for name in result.extra:
            print(f"not made by the build: samples/{name}")
        count = len(result.stale) + len(result.missing) + len(result.extra)
        raise CheckFailed(f"samples: {count} file{'s' if count != 1 else ''} out of date; "
                          "run burnish samples build")
    written = build.build(build.SAMPLES_DIR, args.only, progress=True)
    size = build.total_bytes(build.SAMPLES_DIR)
    print(f"burnish: samples: wrote {len(written)} files in {time.perf_counter() - start:.1f} s; "
          f"samples/ holds {size / 2**20:.1f} MiB (budget {build.BUDGET_BYTES / 2**20:.0f} MiB)", file=sys.stderr)
    if size >= build.BUDGET_BYTES:
        raise CheckFailed("samples: samples/ is over its size budget")
    return 0


def run_list(args: argparse.Namespace) -> int:
    from .scenes import all_invalid, all_samples

    rows = [(s.name, s.title + (f" [{s.figure}]" if s.figure else "")) for s in all_samples()]
    rows += [(f"invalid/{s.name}", s.title) for s in all_invalid()]
    width = max(len(name) for name, _ in rows)
    for name, title in rows:
        print(f"{name:<{width}}  {title}")
    return 0
