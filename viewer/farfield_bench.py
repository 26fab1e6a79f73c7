"""Frame time of the far-field scratch filter against the per-texel deformation (spec §4.10).

Interleaved draws of one scene at each filter, wall clock around ``Renderer.draw`` plus
``ctx.finish()`` (GL timer queries are useless on llvmpipe, DESIGN §8), median per filter after
one warm-up draw each (shader compile, moment textures), with the process CPU time beside it
(llvmpipe's threads are the process's: other jobs on the machine inflate the wall clock, not it).

``--parts`` adds the far field with one part taken out at a time (text substitutions in a
temporary copy of ``viewer/shaders``, as the conformance mutants do; the viewer's files are not
touched), and the per-texel program with the far field's two moment lookups added: what each
part costs, and the floor that any far field reading these six moments pays on this renderer.
The ablated programs render wrong images; they are timings only.

``--branch-probe`` times a small shader on this GL: whether an ``if`` whose condition is false
for every fragment (uniform or not) is skipped, and whether a loop is left early.

Examples
--------
    LP_NUM_THREADS=2 python -m burnish.viewer.farfield_bench samples/fig12-scratched-plate-point-light.gltf --size 512 --runs 15
    LP_NUM_THREADS=2 python -m burnish.viewer.farfield_bench samples/minification-ladder.gltf --camera 5 --size 256 --parts
    LP_NUM_THREADS=2 python -m burnish.viewer.farfield_bench --branch-probe

(the ladder's camera N shows 2^N texels per pixel at 64²: camera 5 at 256² is 8 : 1, fully in the
far field; camera 3 at 512² is 1 : 1, where the far field renders the per-texel model)
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

FILTERS = ("mip", "farfield", "base")
#: A copy of viewer.programs.DEFAULT_FARFIELD_TAPS (--help loads without GL; test_farfield checks it).
DEFAULT_FARFIELD_TAPS = 1

def _moment_lookups(taps: int) -> str:
    """GLSL: the far field's taps × taps pairs of moment lookups (footprintMoments in material.glsl)
    written into the per-texel program, over the footprint axes ex, ey."""
    return (f"    vec4 a = vec4(0.0); vec2 b = vec2(0.0);\n"
            f"    for (int i = 0; i < {taps}; ++i) for (int j = 0; j < {taps}; ++j) {{\n"
            f"        vec2 c = (vec2(i, j) + 0.5) / {float(taps)} - 0.5;\n"
            f"        vec2 t = uv + {float(taps)} * (c.x * ex + c.y * ey);\n"
            f"        a += sampleSlotGrad(u_ScratchedAniso_scratchMomentsA, t, u_ScratchedAniso_scratchMirror, ex, ey);\n"
            f"        b += sampleSlotGrad(u_ScratchedAniso_scratchMomentsB, t, u_ScratchedAniso_scratchMirror, ex, ey).xy;\n"
            f"    }}\n")


def parts(taps: int = DEFAULT_FARFIELD_TAPS) -> dict:
    """name → (scratch filter, substitutions (shader file, exact text, replacement), what it
    measures) for the far field at ``taps`` × ``taps`` moment lookups. Stand-ins keep their inputs
    live (a constant would let the compiler fold the far field away)."""
    return {
        "no core lobe": ("farfield", (("lobe.glsl", "    if (s.coreShare > 0.0) d += s.coreShare * D_FarFieldCore(h, s);\n", ""),),
                         "the flat core's lobe per light (eq. (F13))"),
        "no widening": ("farfield", (("farfield.glsl", "    if (f.sigma != vec3(0.0)) {\n", "    if (false) {\n"),),
                        "the two lines and the widened lobes' parameters (eq. (F5)–(F8), (F14))"),
        "no halo": ("farfield", (("lobe.glsl", "    float d = D_Rest(pz.xy, pz.z, s);\n",
                                  "    float d = (s.restScale.x + s.restScale.y) * D_Distribution(unrotate2(pz.xy, "
                                  "s.restAnisotropy.xy), pz.z, s.restAlpha.xy);\n"),),
                    "the rest's halo per light (eq. (F14)), against its line alone"),
        "no statistics": ("farfield", (("material.glsl", "    return footprintStatistics(a, b, texelDelta, blend,",
                                        "    return FootprintStatistics(blend * b.y, texelDelta + a.xy, vec3(a.zw, b.x));\n"
                                        "    return footprintStatistics(a, b, texelDelta, blend,"),),
                          "eq. (F12) from the filtered moments"),
        "no scratch lookup": ("farfield", (("material.glsl", "    if (blend < 1.0) {   // scratchDelta", "    if (false) {   // scratchDelta"),),
                              "the per-texel lookup (exact where b = 1, from 2 texels per pixel on)"),
        "no moment lookups": ("farfield", (("material.glsl", "    footprintMoments(uv, ex, ey, a, b);\n",
                                            "    a = vec4(0.01 * fract(7.0 * uv), 0.01 + ex.x, 0.01 + ey.y);\n"
                                            "    b = vec2(0.001 * ex.y, fract(3.0 * uv.x));\n"),),
                              f"the {2 * taps * taps} trilinear float32 lookups"),
        "mip + moment lookups": ("mip", (
            ("material.glsl", "#if defined(HAS_SCRATCH_MAP) && !defined(USE_SCRATCH_FARFIELD)\n// The clamped",
             "#if defined(HAS_SCRATCH_MAP) && !defined(USE_SCRATCH_FARFIELD)\n"
             "uniform sampler2D u_ScratchedAniso_scratchMomentsA;\nuniform sampler2D u_ScratchedAniso_scratchMomentsB;\n"
             "#endif\n#if defined(HAS_SCRATCH_MAP) && !defined(USE_SCRATCH_FARFIELD)\n// The clamped"),
            ("material.glsl", "    vec2 delta = deltaFromNormal(n, u_ScratchedAniso_scratchScale);\n",
             "    vec2 delta = deltaFromNormal(n, u_ScratchedAniso_scratchScale);\n"
             "    vec2 ex = 0.577 * dFdx(uv) / {0}, ey = 0.577 * dFdy(uv) / {0};\n".format(float(taps)) + _moment_lookups(taps) +
             "    delta += 1e-20 * (a.xy + a.zw + b);\n")),
            f"the per-texel program plus the far field's {2 * taps * taps} lookups, nothing else: the lookups' floor"),
    }


#: The ablations at the viewer's default taps (what the bench's test checks against the shaders).
PARTS = parts()


def _branch_probe(size: int, runs: int) -> None:
    """Time `if (c) work` for c false everywhere (per fragment, or from uniforms alone), true
    everywhere, in coherent halves and in alternate columns, and a loop of 24 passes against one
    that every fragment leaves after its first. Where the if is not skipped, every row pays for
    its work, the loop rows included, and the loop rows add their own."""
    from .renderer import headless_context

    ctx = headless_context()
    vertex = "#version 410 core\nin vec2 p; void main() { gl_Position = vec4(p, 0.0, 1.0); }"
    fragment = """#version 410 core
uniform int u_mode; uniform float u_k; out vec4 o;
void main() {
    vec2 f = gl_FragCoord.xy;
    bool c = u_mode == 1 || (u_mode == 2 && f.x < SIZE / 2.0) || (u_mode == 3 && mod(floor(f.x), 2.0) == 0.0);
    float r = 0.0;
    if (u_mode == 6) c = u_k < 0.0;            // false, from uniforms alone
    if (c && u_mode != 4 && u_mode != 5) {     // straight-line work (the compiler unrolls the loop)
        for (int i = 0; i < 24; ++i) r += exp(sin(f.x * 0.01 + float(i) * u_k)) * log(2.0 + cos(r));
    }
    for (int i = 0; i < (u_mode == 4 || u_mode == 5 ? 24 : 0); ++i) {   // a loop the compiler keeps
        r += exp(sin(f.x * 0.01 + float(i) * u_k)) * log(2.0 + cos(r));
        if (u_mode == 5) break;                // every fragment leaves after one pass
    }
    o = vec4(r, 0.0, 0.0, 1.0);
}""".replace("SIZE", f"{float(size)}")
    program = ctx.program(vertex_shader=vertex, fragment_shader=fragment)
    buffer = ctx.buffer(np.array([-1, -1, 3, -1, -1, 3], "f4").tobytes())
    vao = ctx.vertex_array(program, [(buffer, "2f", "p")])
    fbo = ctx.simple_framebuffer((size, size), components=4, dtype="f4")
    fbo.use()
    program["u_k"].value = 0.37
    modes = ("if: false everywhere", "if: true everywhere", "if: true in the left half",
             "if: true in alternate columns", "loop: 24 passes", "loop: left after 1 pass",
             "if: false on a uniform condition")
    times = {m: [] for m in range(len(modes))}
    for _ in range(runs + 1):
        for m in times:
            program["u_mode"].value = m
            start = time.perf_counter()
            vao.render()
            ctx.finish()
            times[m].append(time.perf_counter() - start)
    print(f"branch probe ({ctx.info['GL_RENDERER']}, {size}², median of {runs}):")
    for m, label in enumerate(modes):
        print(f"  {label:32s} {np.median(times[m][1:]) * 1e3:8.1f} ms")
    for resource in (vao, buffer, program):
        resource.release()
    _lookup_probe(ctx, buffer_size=size, runs=runs, fbo=fbo)
    fbo.release()


def _lookup_probe(ctx, buffer_size: int, runs: int, fbo) -> None:
    """Time one full-screen trilinear textureGrad per format, two in a loop against two outside,
    and compare RGBA8 filtering with float32 filtering of the same texels (all mip levels)."""
    import moderngl

    n = 256
    rng = np.random.default_rng(5)
    texels = rng.integers(0, 256, (n, n, 4), dtype=np.uint8)
    textures = {"RGBA8": ctx.texture((n, n), 4, texels.tobytes())}
    textures["RGBA8"].build_mipmaps()
    levels, level, side = [], 0, n                       # GL's own RGBA8 mip chain, as float32
    while side >= 1:
        levels.append(np.frombuffer(textures["RGBA8"].read(level=level), np.uint8).reshape(side, side, 4))
        level, side = level + 1, side // 2
    textures["RGBA32F"] = ctx.texture((n, n), 4, dtype="f4")
    textures["RGBA32F"].build_mipmaps()
    for k, values in enumerate(levels):
        textures["RGBA32F"].write((values.astype(np.float32) / np.float32(255.0)).tobytes(), level=k)
    textures["RG32F"] = ctx.texture((n, n), 2, rng.random((n, n, 2)).astype(np.float32).tobytes(), dtype="f4")
    textures["RG32F"].build_mipmaps()
    for texture in textures.values():
        texture.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
    vertex = "#version 410 core\nin vec2 p; out vec2 uv; void main() { gl_Position = vec4(p, 0.0, 1.0); uv = 1.7 * p; }"
    bodies = {
        "no lookup": "o = vec4(uv, dx.x, dy.y);",
        "one lookup": "o = textureGrad(t0, uv, dx, dy);",
        "two lookups": "o = textureGrad(t0, uv, dx, dy) + textureGrad(t1, uv + 0.5, dx, dy);",
        "two lookups in a loop": "o = vec4(0.0); for (int i = 0; i < u_n; ++i) o += textureGrad(t0, uv + 0.5 * float(i), dx, dy);",
    }
    buffer = ctx.buffer(np.array([-1, -1, 3, -1, -1, 3], "f4").tobytes())
    fbo.use()
    print(f"lookup probe ({buffer_size}², trilinear textureGrad, {n}² textures, median of {runs}):")
    results = {}
    for label, body in bodies.items():
        fragment = ("#version 410 core\nin vec2 uv; uniform sampler2D t0, t1; uniform int u_n; out vec4 o;\n"
                    f"void main() {{ vec2 dx = dFdx(uv), dy = dFdy(uv); {body} }}")
        program = ctx.program(vertex_shader=vertex, fragment_shader=fragment)
        vao = ctx.vertex_array(program, [(buffer, "2f", "p")])
        for name in ("t0", "t1"):
            if name in program:
                program[name].value = 0 if name == "t0" else 1
        if "u_n" in program:
            program["u_n"].value = 2
        formats = ("RGBA8", "RG32F", "RGBA32F") if label == "one lookup" else ("RGBA32F",)
        for f in formats:
            textures[f].use(0)
            textures["RG32F"].use(1)
            times = []
            for _ in range(runs + 1):
                start = time.perf_counter()
                vao.render()
                ctx.finish()
                times.append(time.perf_counter() - start)
            results[f"{label} ({f})" if label != "no lookup" else label] = float(np.median(times[1:]))
        if label == "one lookup":                    # the same texels through both filter paths
            images = []
            for f in ("RGBA8", "RGBA32F"):
                textures[f].use(0)
                vao.render()
                images.append(np.frombuffer(fbo.read(components=4, dtype="f4"), np.float32))
            difference = np.abs(images[0] - images[1])
        vao.release()
        program.release()
    for label, seconds in results.items():
        print(f"  {label:32s} {seconds * 1e3:8.1f} ms")
    print(f"  RGBA8 against float32 filtering of the same texels: max {difference.max():.1e}, "
          f"mean {difference.mean():.1e} (unorm units)")
    buffer.release()
    for texture in textures.values():
        texture.release()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter,
                                     epilog="examples:\n  LP_NUM_THREADS=2 python -m burnish.viewer.farfield_bench "
                                            "samples/fig12-scratched-plate-point-light.gltf --size 512 --runs 15\n"
                                            "  LP_NUM_THREADS=2 python -m burnish.viewer.farfield_bench "
                                            "samples/minification-ladder.gltf --camera 5 --size 256 --parts\n"
                                            "  LP_NUM_THREADS=2 python -m burnish.viewer.farfield_bench --branch-probe")
    parser.add_argument("asset", nargs="?", help="a glTF or USD scene with a scratched material")
    parser.add_argument("--size", type=int, default=512, help="square image side in pixels (default 512)")
    parser.add_argument("--runs", type=int, default=15, help="timed draws per filter (default 15)")
    parser.add_argument("--camera", type=int, default=None, metavar="N", help="the asset's camera N (default 0)")
    parser.add_argument("--orbit", type=float, nargs=3, default=None, metavar=("YAW", "PITCH", "DIST"),
                        help="camera orbiting the scene's centre (degrees, degrees, metres)")
    parser.add_argument("--taps", type=int, default=DEFAULT_FARFIELD_TAPS, metavar="N",
                        help=f"the far field's N × N moment lookups (default {DEFAULT_FARFIELD_TAPS}, the viewer's default "
                             "under punctual lights alone, which this bench renders; 2, its default under an environment)")
    parser.add_argument("--parts", action="store_true",
                        help="also time the far field with one part taken out at a time (timings only)")
    parser.add_argument("--branch-probe", action="store_true",
                        help="time a small shader: does this GL skip an if that no fragment takes?")
    args = parser.parse_args(argv)
    if args.branch_probe:
        _branch_probe(args.size, args.runs)
        if args.asset is None:
            return 0
    if args.asset is None:
        parser.error("an asset is required (or --branch-probe alone)")
    if not 1 <= args.taps <= 4:
        parser.error(f"--taps must be from 1 to 4, got {args.taps}")

    from burnish.scene.loading import load_any

    from .camera import choose_view, headlight
    from .programs import ProgramCache, patched_shader_copy
    from .renderer import Renderer, RenderSettings, headless_context

    scene = load_any(args.asset)
    view = choose_view(scene, 1.0, args.camera, tuple(args.orbit) if args.orbit else None)
    if not scene.lights:
        scene.lights.append(headlight(view))
    ctx = headless_context()
    rows = [(f, f, None) for f in FILTERS]                # (label, scratch filter, renderer or None)
    with tempfile.TemporaryDirectory(prefix="burnish-farfield-bench-") as tmp:
        renderers = {None: Renderer(ctx, scene)}
        if args.parts:
            for k, (name, (scratch_filter, substitutions, _)) in enumerate(parts(args.taps).items()):
                shaders = patched_shader_copy(Path(tmp) / str(k), substitutions, "farfield_bench --parts (PARTS)")
                renderers[name] = Renderer(ctx, scene, programs=ProgramCache(ctx, search_dirs=(shaders,)))
                rows.append((name, scratch_filter, name))
        settings = {f: RenderSettings(args.size, args.size, use_environment=False, scratch_filter=f,
                                      farfield_taps=args.taps) for f in FILTERS}
        wall = {label: [] for label, _, _ in rows}
        cpu = {label: [] for label, _, _ in rows}
        try:
            for _, f, r in rows:                       # warm-up: compile, upload, build the moment textures
                renderers[r].draw(view, settings[f])
                ctx.finish()
            for _ in range(args.runs):
                for label, f, r in rows:
                    start, start_cpu = time.perf_counter(), time.process_time()
                    renderers[r].draw(view, settings[f])
                    ctx.finish()
                    wall[label].append(time.perf_counter() - start)
                    cpu[label].append(time.process_time() - start_cpu)
        finally:
            for renderer in renderers.values():
                renderer.release()
    reference, reference_cpu = float(np.median(wall["mip"])), float(np.median(cpu["mip"]))
    for label, _, _ in rows:
        median, median_cpu = float(np.median(wall[label])), float(np.median(cpu[label]))
        low = min(wall[label]) / min(wall["mip"]) - 1.0
        print(f"{label:21s} median {median * 1e3:8.1f} ms  ({median / reference - 1.0:+.1%} against mip; CPU "
              f"{median_cpu * 1e3:.1f} ms, {median_cpu / reference_cpu - 1.0:+.1%}; min {min(wall[label]) * 1e3:.1f} ms: "
              f"{low:+.1%}; {args.runs} interleaved runs, {args.size}²)")
    if args.parts:
        print("\n".join(f"  {name}: {what}" for name, (_, _, what) in parts(args.taps).items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
