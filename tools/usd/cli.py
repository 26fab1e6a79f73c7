"""``burnish usd env``: the environment that makes the extension's Sdr node visible to other USD tools."""

from __future__ import annotations

import argparse
import json
import os
import shlex

DESCRIPTION = """\
Print the environment variables that make the EXT_materials_scratched_anisotropy shader
node discoverable by Sdr in any USD program (usdview, usdcat, a DCC), not only in Python
processes that import burnish (those register it themselves).

Sdr's filesystem discovery (usd-core 26.11) needs both variables:
  PXR_SDR_FS_PLUGIN_SEARCH_PATHS   the folder schema/usd/sdr of this installation (prepended
                                   to any value already set)
  PXR_SDR_FS_PLUGIN_ALLOWED_EXTS   usda (added to any value already set)
A node found this way has an empty source type; look it up with
Sdr.Registry().GetShaderNodeByIdentifier("EXT_materials_scratched_anisotropy").
"""

EPILOG = """\
examples:
  eval "$(burnish usd env)"            bash, zsh, sh
  burnish usd env --shell fish | source
  burnish usd env --shell json         {"NAME": "value", ...} for scripts
"""

SEARCH_PATHS = "PXR_SDR_FS_PLUGIN_SEARCH_PATHS"
ALLOWED_EXTS = "PXR_SDR_FS_PLUGIN_ALLOWED_EXTS"
EXTENSION = "usda"


def usd_environment(environ: dict | None = None) -> dict[str, str]:
    """The two variables' values, merged with what ``environ`` (default: this process) already has."""
    from burnish.schema import SDR_SEARCH_PATH

    environ = os.environ if environ is None else environ
    paths = [str(SDR_SEARCH_PATH)] + [p for p in environ.get(SEARCH_PATHS, "").split(os.pathsep)
                                       if p and p != str(SDR_SEARCH_PATH)]
    extensions = [e for e in environ.get(ALLOWED_EXTS, "").split(",") if e]
    if EXTENSION not in extensions:
        extensions.append(EXTENSION)
    return {SEARCH_PATHS: os.pathsep.join(paths), ALLOWED_EXTS: ",".join(extensions)}


def register(subparsers) -> None:
    parser = subparsers.add_parser("usd", help="USD helpers: the environment for other USD tools",
                                   description="USD helpers.", formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(title="commands", metavar="COMMAND")
    env = commands.add_parser("env", help="print the variables that make the shader node visible to Sdr",
                              description=DESCRIPTION, epilog=EPILOG,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    env.add_argument("--shell", choices=("sh", "fish", "powershell", "json"), default="sh",
                     help="syntax of the output (default: sh, for bash and zsh too)")
    env.set_defaults(func=run_env)
    parser.set_defaults(func=lambda args: parser.print_help() or 2)


def run_env(args: argparse.Namespace) -> int:
    values = usd_environment()
    if args.shell == "json":
        print(json.dumps(values, indent=2))
    for name, value in values.items() if args.shell != "json" else ():
        if args.shell == "sh":
            print(f"export {name}={shlex.quote(value)}")
        elif args.shell == "fish":
            print(f"set -gx {name} {shlex.quote(value)}")
        else:
            print(f"$env:{name} = '{value.replace(chr(39), chr(39) * 2)}'")
    return 0
