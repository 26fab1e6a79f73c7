"""The ``burnish`` command: one entry point, one subcommand per module.

Each module in :data:`COMMAND_MODULES` has ``register(subparsers)``, which adds
its subcommand and sets ``func`` on the parsed namespace. Modules import their
heavy dependencies inside the functions that use them, so ``burnish --help``
stays fast and works without optional packages.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import sys

from burnish import __version__
from burnish.errors import CheckFailed, UsageError

COMMAND_MODULES = (
    "burnish.conformance.model.cli",
    "burnish.tools.validate.cli",
    "burnish.tools.scratches.cli",
    "burnish.tools.material.cli",
    "burnish.tools.bench.cli",
    "burnish.viewer.render_cli",
    "burnish.viewer.view_cli",
    "burnish.tools.samples.cli",
    "burnish.conformance.reference.cli",
    "burnish.tools.usd.convert_cli",
    "burnish.tools.usd.cli",
    "burnish.conformance.runner.cli",
)

EPILOG = """\
examples:
  burnish validate samples/*.gltf              check assets against the schema and the spec's rules
  burnish render samples/fig03-exponents.gltf -o fig03.png --env samples/environments/studio.exr
  burnish view samples/fig13-ashikhmin-shirley-object.gltf
  burnish scratches --preset directional --size 1024 --seed 7 -o scratch.png
  burnish samples render --out out/gallery      naive normal mapping next to MDF, every sample
  burnish convert samples/fig12-scratched-plate-point-light.gltf plate.usda
  burnish model energy                         the reference model's energy table
  burnish --allow-dir samples/textures render samples/usd/fig03-exponents.usdc -o scene.png   also read textures there
  burnish COMMAND --help                       help and examples for one command
"""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="burnish",
        description="Tools for the EXT_materials_scratched_anisotropy glTF/USD material extension.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"burnish {__version__}")
    parser.add_argument("--allow-dir", action="append", default=[], metavar="DIR",
                        help="also let assets read files under DIR (repeatable; by default a glTF or USD "
                             "asset may read only files inside its own folder)")
    subparsers = parser.add_subparsers(title="commands", metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not hasattr(args, "func"):
        parser.print_help()
        return 2
    try:
        # --allow-dir holds for this command only, so that in-process callers (tests) do not
        # pass one command's folders on to the next.
        allow = contextlib.nullcontext()
        if args.allow_dir:
            from burnish.scene.confine import allowed_folders

            allow = allowed_folders(args.allow_dir)
        with allow:
            code = int(args.func(args) or 0)
        sys.stdout.flush()   # a closed pipe shows up here, not at exit
        return code
    except BrokenPipeError:   # `burnish samples list | head`: the reader stopped; so do we, quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141            # what a shell reports for SIGPIPE (128 + 13)
    except UsageError as error:
        print(f"burnish: error: {error}", file=sys.stderr)
        return error.exit_code
    except CheckFailed as error:
        if str(error):
            print(f"burnish: {error}", file=sys.stderr)
        return error.exit_code
    except KeyboardInterrupt:
        print("burnish: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
