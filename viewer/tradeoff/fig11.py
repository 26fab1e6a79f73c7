"""The paper's Fig. 11 reproduced: cost of none / naive normal mapping / MDF deformation for
Ashikhmin–Shirley and Ward, relative to Gouraud shading of the same scene.

The scene is ``burnish bench viewer``'s (viewer/demo.py): a unit sphere filling the frame, AS
(e_x, e_y) = (20, 400) with the 512² directional scratch map tiled 4×2 (smooth deformation), one
directional light, no environment; the Ward column re-materials it with α = √(2/(e + 2))
(scenes.rematerial). Gouraud (gouraud.vert) lights each vertex once with the undeformed lobe of
the same distribution and interpolates. All eight programs are timed interleaved (one frame of
each per round after a warm-up round), wall clock around draw + glFinish.

The paper (§3) gives no numbers in its text, only the plot and the statement that MDF deformation
is "just slightly more expensive than usual normal mapping", measured in GLSL on a GeForce 9400M
with Gouraud shading as the unit; :data:`PAPER` records that claim.
"""

from __future__ import annotations

import html
import statistics
import time

TECHNIQUES = ("gouraud", "none", "normal-map", "mdf")
DISTRIBUTIONS = ("ashikhmin-shirley", "ward")
#: What the paper states about Fig. 11 (its text has no numeric values; the bars are an image).
PAPER = {"claim": "MDF deformation is just slightly more expensive than normal mapping; "
                  "Gouraud shading is the unit cost (GeForce 9400M, GLSL)",
         "labels": {"none": "Aniso", "normal-map": "N-map", "mdf": "MDF"}}


def measure(size: int = 512, frames: int = 10) -> dict:
    """Frame times (ms) per (distribution, technique) and their ratios to Gouraud."""
    from .. import demo
    from ..camera import scene_view
    from ..renderer import Renderer, RenderSettings, headless_context
    from .scenes import rematerial

    ctx = headless_context()
    setups = {}
    for distribution in DISTRIBUTIONS:
        scene = demo.scratched_sphere_scene()
        if distribution == "ward":
            rematerial(scene, "ward")
        setups[distribution] = (Renderer(ctx, scene), scene_view(scene.cameras[0], 1.0))
    settings = {t: RenderSettings(size, size, technique="none" if t == "gouraud" else t, use_environment=False,
                                  background=False, shading="gouraud" if t == "gouraud" else "pixel")
                for t in TECHNIQUES}
    times = {(d, t): [] for d in DISTRIBUTIONS for t in TECHNIQUES}
    for round_ in range(frames + 1):
        for d in DISTRIBUTIONS:
            renderer, view = setups[d]
            for t in TECHNIQUES:
                start = time.perf_counter()
                renderer.draw(view, settings[t])
                ctx.finish()
                if round_ > 0:
                    times[(d, t)].append(1e3 * (time.perf_counter() - start))
    for renderer, _ in setups.values():
        renderer.release()
    rows = []
    for d in DISTRIBUTIONS:
        unit = statistics.median(times[(d, "gouraud")])
        for t in TECHNIQUES:
            values = times[(d, t)]
            median = statistics.median(values)
            rows.append({"distribution": d, "technique": t, "median_ms": median, "min_ms": min(values),
                         "max_ms": max(values), "relative": median / unit})
    return {"size": size, "frames": frames, "gl_renderer": ctx.info["GL_RENDERER"], "rows": rows, "paper": PAPER}


def _ratio(result, d, a, b):
    by = {(r["distribution"], r["technique"]): r for r in result["rows"]}
    return by[(d, a)]["median_ms"] / by[(d, b)]["median_ms"]


def format_table(result: dict) -> str:
    lines = [f"Fig. 11: {result['size']}² scratched sphere, 1 light, {result['frames']} interleaved frames; "
             f"{result['gl_renderer']}",
             f"{'distribution':<19}{'technique':<12}{'median ms':>10}{'min':>8}{'max':>8}{'× Gouraud':>11}"]
    for r in result["rows"]:
        lines.append(f"{r['distribution']:<19}{r['technique']:<12}{r['median_ms']:>10.2f}{r['min_ms']:>8.2f}"
                     f"{r['max_ms']:>8.2f}{r['relative']:>11.2f}")
    for d in DISTRIBUTIONS:
        lines.append(f"{d}: mdf / normal-map = {_ratio(result, d, 'mdf', 'normal-map'):.3f}")
    lines.append(f"paper: {result['paper']['claim']} (no numbers in its text)")
    return "\n".join(lines)


def html_table(result: dict) -> str:
    out = [f"<h2>Paper Fig. 11 reproduced</h2><p>{result['size']}² scratched sphere, one directional light, "
           f"{result['frames']} interleaved frames per program on {html.escape(result['gl_renderer'])}. "
           f"The paper: {html.escape(result['paper']['claim'])}; its text has no numeric values.</p>",
           "<table><tr><th>distribution</th><th>technique (paper label)</th><th>median ms</th><th>min–max</th>"
           "<th>× Gouraud</th></tr>"]
    labels = result["paper"]["labels"]
    for r in result["rows"]:
        label = f"{r['technique']} ({labels.get(r['technique'], 'unit')})"
        out.append(f"<tr><td>{r['distribution']}</td><td>{label}</td><td>{r['median_ms']:.2f}</td>"
                   f"<td>{r['min_ms']:.2f}–{r['max_ms']:.2f}</td><td>{r['relative']:.2f}</td></tr>")
    out.append("</table>")
    out.append("<p>" + "; ".join(f"{d}: mdf / normal-map = {_ratio(result, d, 'mdf', 'normal-map'):.3f}"
                                 for d in DISTRIBUTIONS) + "</p>")
    return "\n".join(out)
