"""``burnish bench``: timings of burnish's tools, one subcommand per benchmark.

A benchmark is a function ``add(subparsers)`` in :data:`BENCHMARKS` that adds its subcommand
and sets ``func``; a later benchmark (``bench viewer``) adds its own the same way.
"""

from __future__ import annotations

import argparse
import time

EPILOG = """\
examples:
  burnish bench scratches                          2048x2048, 20,000 pits (the issue's target)
  burnish bench scratches --size 4096 --repeat 3   best of three
  burnish bench fuzz --count 200                   fuzz every reader with 200 inputs each
"""


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "bench",
        help="time burnish's tools (scratch-map generator, ...)",
        description="Benchmarks. Each prints one line per run and a summary.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(title="benchmarks", metavar="WHAT", required=True)
    for add in BENCHMARKS:
        add(sub)


def _add_scratches(sub) -> None:
    from burnish.tools.scratches.generator import PRESETS

    parser = sub.add_parser(
        "scratches",
        help="time the scratch-map generator",
        description="Time `burnish scratches` (generation: pass 1 rasterization and pass 2 "
                    "normals, to 16-bit codes) and, separately, the PNG encoding. Prints size, "
                    "pits, seconds and pits/s; the best of --repeat runs is the summary.",
        epilog="example:\n  burnish bench scratches --preset random --size 2048 --pits 20000",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--preset", choices=tuple(PRESETS), default="directional",
                        help="parameter set (default directional)")
    parser.add_argument("--size", type=int, default=2048, metavar="N", help="map size (default 2048)")
    parser.add_argument("--pits", type=int, default=20000, metavar="N", help="pit count (default 20000)")
    parser.add_argument("--seed", type=int, default=7, metavar="S", help="random seed (default 7)")
    parser.add_argument("--repeat", type=int, default=1, metavar="K", help="runs; the best is reported")
    parser.add_argument("--no-png", action="store_true", help="skip timing the PNG encoding")
    parser.set_defaults(func=_run_scratches)


def _run_scratches(args: argparse.Namespace) -> int:
    from burnish.errors import UsageError

    from burnish import png
    from burnish.tools.scratches import generator as scratches

    if args.repeat < 1:
        raise UsageError(f"--repeat must be ≥ 1, got {args.repeat}")
    if not 1 <= args.size <= scratches.MAX_SIZE:
        raise UsageError(f"--size must be from 1 to {scratches.MAX_SIZE}, got {args.size}")
    params = scratches.preset(args.preset, size=args.size, seed=args.seed, pits=args.pits)
    scratches.validate(params)
    best = None
    for run in range(args.repeat):
        start = time.perf_counter()
        scratch = scratches.generate(params, bits=16)
        seconds = time.perf_counter() - start
        png_seconds = None
        if not args.no_png:
            start = time.perf_counter()
            png.encode_png(scratch.normal)
            png_seconds = time.perf_counter() - start
        line = _line(params, seconds, png_seconds)
        if args.repeat > 1:
            print(f"run {run + 1}: {line}")
        if best is None or seconds < best[0]:
            best = (seconds, png_seconds)
    print(_line(params, *best))
    return 0


def _line(params, seconds: float, png_seconds: float | None) -> str:
    text = (f"scratches  preset {params.preset}  size {params.size}  pits {params.pit_count}  "
            f"seconds {seconds:.3f}  pits/s {params.pit_count / seconds:,.0f}")
    if png_seconds is not None:
        text += f"  (+ png16 encode {png_seconds:.3f} s)"
    return text


def _add_viewer(sub) -> None:
    from burnish.viewer.bench import add

    add(sub)


def _add_tradeoff(sub) -> None:
    from burnish.viewer.tradeoff.cli import add

    add(sub)


def _add_envcases(sub) -> None:
    from burnish.viewer.tradeoff.env_cases import add

    add(sub)


def _add_fuzz(sub) -> None:
    from burnish.tools.fuzz.cli import add

    add(sub)


def _add_cpp(sub) -> None:
    from burnish.tools.bench.cpp import add

    add(sub)


BENCHMARKS = [_add_scratches, _add_viewer, _add_tradeoff, _add_envcases, _add_fuzz, _add_cpp]
