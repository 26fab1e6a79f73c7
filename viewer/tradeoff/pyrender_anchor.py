"""An outside anchor: pyrender draws each scene's core-material fallback (spec §3.9: what a
viewer that does not know the extension shows) at the same size, beside burnish's core path.

burnish's core path is the same scene with the extension stripped (every material its
``pbrMetallicRoughness`` fallback, GGX), lit by the asset's KHR_lights_punctual lights only:
pyrender has no image-based lighting, so the environment is left out on both sides. Both sides
render one sample per pixel and are timed the same way: draw + read back (pyrender's
``OffscreenRenderer.render`` always reads back; burnish's ``Renderer.render``), frames
interleaved per renderer after a warm-up frame.

pyrender runs in a child process (``python -m burnish.viewer.tradeoff.pyrender_anchor``) with
``PYOPENGL_PLATFORM=egl`` set before it is imported: its EGL context and moderngl's must not
share a thread. The image difference is taken on display values (pyrender writes 8-bit,
gamma 2.2 encoded colour; burnish's linear radiance is clipped to [0, 1] and encoded the same way):
the mean absolute difference over the pixels either renderer covers, and the share of them that
differ by more than :data:`DIFF_THRESHOLD`.
"""

from __future__ import annotations

import html
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

#: pyrender's fragment shader encodes colour with a plain 2.2 gamma.
DISPLAY_GAMMA = 2.2
#: Display-value difference counted as "visibly different" (about 25 of 255 codes).
DIFF_THRESHOLD = 0.1


def strip_extension(scene) -> None:
    """Every material to its core fallback, in place (what an unaware viewer renders)."""
    for material in scene.materials:
        material.scratched = None


def load_core_scene(asset: Path):
    """The asset with its own lights and no environment, materials stripped to the core fallback."""
    from burnish.scene.loading import load_any

    scene = load_any(asset)
    scene.environment = None
    strip_extension(scene)
    return scene


def _pyrender_texture(ref, pyrender):
    if ref is None:
        return None
    image = np.asarray(ref.texture.image)
    if image.ndim == 2:
        image = image[..., None]
    if image.dtype == np.uint16:
        image = (image >> 8).astype(np.uint8)
    channels = {1: "R", 2: "RG", 3: "RGB", 4: "RGBA"}[image.shape[2]]
    if channels in ("R", "RG"):
        image = np.repeat(image[..., :1], 3, axis=2)
        channels = "RGB"
    return pyrender.Texture(source=np.ascontiguousarray(image), source_channels=channels)


def pyrender_scene(scene, camera_index: int, aspect: float):
    """A pyrender.Scene of a burnish scene model: meshes, core materials, lights, one camera."""
    import pyrender

    out = pyrender.Scene(bg_color=np.zeros(4), ambient_light=np.zeros(3))
    meshes = {}
    for instance in scene.instances:
        prim = instance.primitive
        key = id(prim)
        if key not in meshes:
            material = scene.material_of(prim)
            pm = pyrender.MetallicRoughnessMaterial(
                baseColorFactor=np.asarray(material.base_color, np.float64),
                metallicFactor=float(material.metallic), roughnessFactor=float(material.roughness),
                emissiveFactor=np.asarray(material.emissive, np.float64),
                baseColorTexture=_pyrender_texture(material.base_color_texture, pyrender),
                metallicRoughnessTexture=_pyrender_texture(material.metallic_roughness_texture, pyrender),
                normalTexture=_pyrender_texture(material.normal_texture, pyrender),
                doubleSided=bool(material.double_sided))
            normals = None if prim.normals is None else np.asarray(prim.normals, np.float32)
            tangents = None if prim.tangents is None else np.asarray(prim.tangents, np.float32)
            uv = np.asarray(prim.texcoords[0], np.float32) if prim.texcoords else None
            primitive = pyrender.Primitive(positions=np.asarray(prim.positions, np.float32), normals=normals,
                                           tangents=tangents, texcoord_0=uv,
                                           indices=np.asarray(prim.indices, np.uint32).reshape(-1, 3),
                                           material=pm)
            meshes[key] = pyrender.Mesh([primitive])
        out.add(meshes[key], pose=np.asarray(instance.world, np.float64))
    for light in scene.lights:
        color = np.asarray(light.color, np.float64)
        if light.type == "directional":
            node = pyrender.DirectionalLight(color=color, intensity=light.intensity)
        elif light.type == "point":
            node = pyrender.PointLight(color=color, intensity=light.intensity, range=light.range)
        else:
            outer = min(float(light.outer_cone), np.pi / 2.0 - 1e-3)
            inner = min(float(light.inner_cone), outer - 1e-3)
            node = pyrender.SpotLight(color=color, intensity=light.intensity, range=light.range,
                                      innerConeAngle=max(inner, 0.0), outerConeAngle=outer)
        out.add(node, pose=np.asarray(light.world, np.float64))
    cam = scene.cameras[camera_index]
    if cam.type == "orthographic":
        camera = pyrender.OrthographicCamera(xmag=cam.xmag, ymag=cam.ymag, znear=cam.znear, zfar=cam.zfar or 1e4)
    else:
        camera = pyrender.PerspectiveCamera(yfov=cam.yfov, aspectRatio=aspect, znear=cam.znear, zfar=cam.zfar)
    out.add(camera, pose=np.asarray(cam.world, np.float64))
    return out


def _worker(jobs: list[dict], frames: int, images_path: str) -> dict:
    """In the child: render each job with pyrender, time ``frames`` frames, save the images."""
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    import pyrender

    results, images = [], {}
    renderer = None
    for job in jobs:
        scene = load_core_scene(Path(job["asset"]))
        width, height = job["size"]
        if renderer is None or (renderer.viewport_width, renderer.viewport_height) != (width, height):
            if renderer is not None:
                renderer.delete()
            renderer = pyrender.OffscreenRenderer(width, height)
        pr_scene = pyrender_scene(scene, job["camera"], width / height)
        color, depth = renderer.render(pr_scene)    # warm-up: uploads and compiles
        times = []
        for _ in range(frames):
            start = time.perf_counter()
            color, depth = renderer.render(pr_scene)
            times.append(1e3 * (time.perf_counter() - start))
        images[job["name"]] = np.asarray(color)
        images[job["name"] + ".depth"] = np.asarray(depth)
        results.append({"name": job["name"], "times_ms": times})
    if renderer is not None:
        renderer.delete()
    np.savez_compressed(images_path, **images)
    return {"results": results}


def run_pyrender(jobs: list[dict], frames: int, timeout: float = 600.0) -> tuple[dict, dict]:
    """Run the pyrender child on ``jobs``; returns (timings per name, images per name)."""
    with tempfile.TemporaryDirectory() as tmp:
        images_path = str(Path(tmp) / "images.npz")
        env = dict(os.environ, PYOPENGL_PLATFORM="egl")
        spec = json.dumps({"jobs": jobs, "frames": frames, "images": images_path})
        proc = subprocess.run([sys.executable, "-m", "burnish.viewer.tradeoff.pyrender_anchor"], input=spec, text=True,
                              capture_output=True, env=env, timeout=timeout)
        if proc.returncode != 0:
            raise RuntimeError(f"pyrender child failed (exit {proc.returncode}):\n{proc.stderr[-4000:]}")
        timings = json.loads(proc.stdout.strip().splitlines()[-1])
        with np.load(images_path) as data:
            images = {k: data[k] for k in data.files}
    return timings, images


def display(linear: np.ndarray) -> np.ndarray:
    return np.clip(linear[..., :3], 0.0, 1.0) ** (1.0 / DISPLAY_GAMMA)


def measure(specs, quick: bool = False, frames: int = 5) -> dict:
    """Frame times and image differences of pyrender vs burnish's core path, per tradeoff scene."""
    from burnish.conformance.runner.cases import CASES_DIR, load_case

    from ..camera import choose_view
    from ..renderer import Renderer, RenderSettings, headless_context

    ctx = headless_context()
    jobs, burnish = [], {}
    for spec in specs:
        case = load_case(CASES_DIR / f"{spec.case}.json")
        width, height = case.size
        if quick:
            width, height = max(width // 2, 16), max(height // 2, 16)
        scene = load_core_scene(case.asset)
        if not scene.lights:
            continue       # nothing to compare without image-based lighting
        job = {"name": spec.name, "asset": str(case.asset), "camera": case.data["camera"], "size": [width, height]}
        jobs.append(job)
        renderer = Renderer(ctx, scene)
        view = choose_view(scene, width / height, case.data["camera"])
        settings = RenderSettings(width, height, use_environment=False, background=False)
        image = renderer.render(view, settings)
        times = []
        for _ in range(frames):
            start = time.perf_counter()
            renderer.render(view, settings)
            times.append(1e3 * (time.perf_counter() - start))
        renderer.release()
        burnish[spec.name] = (image, times)
    timings, images = run_pyrender(jobs, frames) if jobs else ({"results": []}, {})
    rows = []
    for entry in timings["results"]:
        name = entry["name"]
        image, times = burnish[name]
        theirs = images[name].astype(np.float64)[..., :3] / 255.0
        ours = display(image.astype(np.float64))
        covered = (image[..., 3] > 0) | (images[name + ".depth"] > 0)
        diff = np.abs(theirs - ours).max(axis=-1)[covered] if covered.any() else np.zeros(1)
        rows.append({"scene": name, "size": list(image.shape[1::-1]), "burnish_ms": statistics.median(times),
                     "pyrender_ms": statistics.median(entry["times_ms"]), "mean_abs_diff": float(diff.mean()),
                     "share_over": float((diff > DIFF_THRESHOLD).mean())})
    return {"frames": frames, "gl_renderer": ctx.info["GL_RENDERER"], "rows": rows}


def format_table(result: dict) -> str:
    lines = [f"pyrender anchor (core fallback, punctual lights, draw + read back, median of {result['frames']}):",
             f"{'scene':<18}{'size':>10}{'burnish ms':>12}{'pyrender ms':>13}{'mean |Δ|':>10}{f'> {DIFF_THRESHOLD:g}':>8}"]
    for r in result["rows"]:
        lines.append(f"{r['scene']:<18}{r['size'][0]:>5}x{r['size'][1]:<4}{r['burnish_ms']:>12.2f}{r['pyrender_ms']:>13.2f}"
                     f"{r['mean_abs_diff']:>10.3f}{100 * r['share_over']:>7.1f}%")
    return "\n".join(lines)


def html_table(result: dict) -> str:
    out = ["<h2>Outside anchor: pyrender</h2><p>Core-material fallback (spec §3.9), the assets' punctual lights "
           f"(no environment: pyrender has no IBL), one sample per pixel, draw + read back, median of "
           f"{result['frames']} frames. Difference on display values (gamma {DISPLAY_GAMMA:g}, clipped) over covered "
           f"pixels.</p><table><tr><th>scene</th><th>size</th><th>burnish core ms</th><th>pyrender ms</th>"
           f"<th>mean |Δ|</th><th>share &gt; {DIFF_THRESHOLD:g}</th></tr>"]
    for r in result["rows"]:
        out.append(f"<tr><td>{html.escape(r['scene'])}</td><td>{r['size'][0]}×{r['size'][1]}</td>"
                   f"<td>{r['burnish_ms']:.2f}</td><td>{r['pyrender_ms']:.2f}</td><td>{r['mean_abs_diff']:.3f}</td>"
                   f"<td>{100 * r['share_over']:.1f} %</td></tr>")
    out.append("</table>")
    return "\n".join(out)


if __name__ == "__main__":
    request = json.loads(sys.stdin.read())
    print(json.dumps(_worker(request["jobs"], request["frames"], request["images"])))
