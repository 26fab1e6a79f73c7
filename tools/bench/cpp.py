"""``burnish bench cpp``: BRDF evaluations per second of the C++ library next to the numpy model
and the GLSL viewer, on the same inputs, and the C++ renderer's time per conformance case.

Rates are per second of CPU time (the C++ thread's; the whole process's for numpy and for GLSL,
where llvmpipe runs one rasterizer thread), so they hold on a loaded machine.

Inputs: every ``brdf`` case of conformance/vectors/brdf.json (11 materials × 5 mode/flag
combinations × 40 directions), each group tiled to a few thousand evaluations per call.

- C++: ``build/cpp/burnish-cpp-bench --json`` (BRDF_Scratched, float and double, one thread).
- numpy: :func:`burnish.conformance.model.brdf.brdf` on whole arrays, float64 and float32 (numpy
  runs elementwise kernels on one thread).
- GLSL: the viewer's own shader code through its vectors pass (viewer/tests/shaders/vectors.frag),
  one draw of 16384 evaluations per call, timed with glFinish; Mesa llvmpipe with
  LP_NUM_THREADS=1 unless set, so the figure is per core.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
CPP_BUILD = REPO / "build" / "cpp"
VECTORS = REPO / "conformance" / "vectors" / "brdf.json"
GLSL_WIDTH = 16384          # evaluations per GLSL draw (one row of an RGBA32F target)
NUMPY_TILE = 4096           # evaluations per numpy call

EPILOG = """\
examples:
  burnish bench cpp                                  evaluations/s: C++ float, numpy, GLSL
  burnish bench cpp --seconds 2 --no-glsl
  burnish bench cpp --manifest manifest.json        ... and the C++ renderer's time per case
"""


def add(sub) -> None:
    parser = sub.add_parser(
        "cpp",
        help="BRDF evaluations/s of the C++ library, the numpy model and the GLSL viewer",
        description=__doc__.split("\n\n")[0],
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--seconds", type=float, default=1.0, help="time per implementation (default 1)")
    parser.add_argument("--no-glsl", action="store_true", help="skip the GLSL viewer (needs EGL)")
    parser.add_argument("--manifest", metavar="FILE", help="also render these cases with burnish-cpp-render and print seconds per case")
    parser.set_defaults(func=run)


def _groups(cases):
    groups = {}
    for c in cases:
        key = (c["distribution"], tuple(c["params"]), c["rotation"], c["deformation"], c["energyConserving"],
               tuple(c["baseColor"]), c["metallic"])
        groups.setdefault(key, []).append(c)
    return groups


def _numpy_rate(groups, seconds, dtype):
    import numpy as np

    from burnish.conformance.model.brdf import Material, brdf

    prepared = []
    for (dist, params, rotation, mode, ec, base, metallic), cases in groups.items():
        reps = -(-NUMPY_TILE // len(cases))
        l = np.tile(np.array([c["l"] for c in cases], dtype), (reps, 1))
        v = np.tile(np.array([c["v"] for c in cases], dtype), (reps, 1))
        d = np.tile(np.array([c["delta"] for c in cases], dtype), (reps, 1))
        material = Material(dist, params, rotation, mode, ec, base, metallic)
        prepared.append((l, v, material, d))
    evals, start = 0, time.process_time()
    while time.process_time() - start < seconds:
        for l, v, material, d in prepared:
            brdf(l, v, material, d)
            evals += len(l)
    return evals / (time.process_time() - start)


def _glsl_rate(groups, seconds):
    os.environ.setdefault("LP_NUM_THREADS", "1")
    import moderngl
    import numpy as np

    from burnish.viewer.programs import DISTRIBUTION_DEFINES, SHADER_DIR, ProgramCache

    ctx = moderngl.create_context(standalone=True, backend="egl", require=410)
    cache = ProgramCache(ctx, (SHADER_DIR, REPO / "viewer" / "tests" / "shaders"))
    passes = []
    for (dist, params, rotation, mode, ec, base, metallic), cases in groups.items():
        reps = -(-GLSL_WIDTH // len(cases))
        rows = np.zeros((4, len(cases), 4), np.float32)
        rows[0, :, :3], rows[0, :, 3] = [c["l"] for c in cases], metallic
        rows[1, :, :3], rows[1, :, 3] = [c["v"] for c in cases], rotation
        rows[2, :, :2], rows[2, :, 2:] = [c["delta"] for c in cases], params
        rows[3, :, :3] = base
        rows = np.tile(rows, (1, reps, 1))[:, :GLSL_WIDTH]
        defines = ("VECTORS_BRDF", DISTRIBUTION_DEFINES[dist], "MATERIAL_SCRATCHED_ANISOTROPY",
                   f"DEFORMATION_{mode.upper()}") + (("ENERGY_CONSERVING",) if ec else ())
        program = cache.get("background.vert", "vectors.frag", defines)
        inputs = ctx.texture((GLSL_WIDTH, 4), 4, np.ascontiguousarray(rows).tobytes(), dtype="f4")
        inputs.filter = (moderngl.NEAREST, moderngl.NEAREST)
        target = ctx.texture((GLSL_WIDTH, 1), 4, dtype="f4")
        fbo = ctx.framebuffer([target])
        passes.append((program, inputs, fbo, ctx.vertex_array(program, [])))
    def draw(program, inputs, fbo, vao):
        inputs.use(location=0)
        program["u_Inputs"] = 0
        fbo.use()
        ctx.viewport = (0, 0, GLSL_WIDTH, 1)
        vao.render(moderngl.TRIANGLES, vertices=3)
    for p in passes:   # first draws compile and warm the shader cache
        draw(*p)
    ctx.finish()
    evals, start = 0, time.process_time()
    while time.process_time() - start < seconds:
        for p in passes:
            draw(*p)
            evals += GLSL_WIDTH
        ctx.finish()
    rate = evals / (time.process_time() - start)
    cache.release()
    return rate, os.environ.get("LP_NUM_THREADS")


def run(args: argparse.Namespace) -> int:
    from burnish.errors import UsageError

    binary = CPP_BUILD / "burnish-cpp-bench"
    if not binary.exists():
        raise UsageError(f"{binary.relative_to(REPO)} is missing: build it with "
                         "`cmake -S tools/cpp -B build/cpp && cmake --build build/cpp` (scripts/dev.sh test does)")
    groups = _groups(json.loads(VECTORS.read_text())["brdf"])
    cpp = json.loads(subprocess.run([str(binary), "--json", "--seconds", str(args.seconds), str(VECTORS)],
                                    check=True, capture_output=True, text=True).stdout)
    rows = [("C++ BRDF_Scratched float (1 thread)", cpp["all"]["float"]),
            ("C++ BRDF_Scratched double (1 thread)", cpp["all"]["double"]),
            ("numpy model brdf float64", _numpy_rate(groups, args.seconds, "float64")),
            ("numpy model brdf float32", _numpy_rate(groups, args.seconds, "float32"))]
    if not args.no_glsl:
        rate, threads = _glsl_rate(groups, args.seconds)
        rows.append((f"GLSL viewer, llvmpipe LP_NUM_THREADS={threads}", rate))
    print(f"BRDF evaluations per second on the {sum(len(c) for c in groups.values())} brdf vector inputs "
          f"({len(groups)} material/mode groups)")
    for name, rate in rows:
        print(f"  {name:<44} {rate:12.4g}   ({rate / rows[0][1]:.3g} × C++ float)")
    for dist in ("ashikhmin-shirley", "ward", "ggx"):
        print(f"  C++ float, {dist:<33} {cpp[dist]['float']:12.4g}")
    if args.manifest:
        render = CPP_BUILD / "burnish-cpp-render"
        out = REPO / "out" / "bench-cpp"
        print(f"C++ renderer, seconds per case ({render.relative_to(REPO)} {args.manifest} {out.relative_to(REPO)}):")
        subprocess.run([str(render), args.manifest, str(out)], check=True)
    return 0
