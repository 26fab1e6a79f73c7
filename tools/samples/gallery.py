"""``burnish samples render``: every sample view through the reference viewer, as a gallery.

For each sample in ``samples/index.json`` and each of its views (camera, environment,
lights on or off), the viewer renders the spec's technique (``mdf``) next to the paper's
naive baseline (``normal-map``). The result is one PNG per view and technique, a contact
sheet per sample (baseline on the left, MDF on the right), and ``index.html``: an index of the
samples at the top, then each view with its description and the two images side by side, each
labelled ("naive normal mapping", "MDF deformation"); a click enlarges an image (CSS only, no
script); a click on the enlarged image, or the browser's back, closes it.
"""

from __future__ import annotations

import html
import json
import time
from pathlib import Path

import numpy as np

from burnish.errors import UsageError

SAMPLES = Path(__file__).resolve().parents[2] / "samples"
TECHNIQUES = ("normal-map", "mdf")
LABELS = {"normal-map": "naive normal mapping", "mdf": "MDF deformation"}
#: Environment samples per pixel in the gallery: enough for the studio's small bright
#: source to look clean at gallery sizes (the viewer's default is 128).
GALLERY_ENV_SAMPLES = 64


def _index(samples_dir: Path) -> dict:
    path = samples_dir / "index.json"
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise UsageError(f"{path}: not found; run `burnish samples build` first") from None


def _view_name(view: dict, number: int) -> str:
    env = Path(view["environment"]).stem if view.get("environment") else "lights"
    return f"view{number}-cam{view.get('camera', 0)}-{env}"


def render_gallery(out: Path, only=None, size_scale: float = 1.0, progress=True, samples_dir: Path = SAMPLES):
    """Render every sample view with both techniques into ``out``; returns the written pages.

    Parameters
    ----------
    out : folder for the PNGs and index.html (created).
    only : sample names to render, or None for all.
    size_scale : multiply each sample's suggested size (e.g. 0.5 for a quick look).
    """
    from tqdm import tqdm

    from burnish.scene import gltf
    from burnish.scene.environment import load_environment
    from burnish.viewer.camera import choose_view
    from burnish.viewer.output import display_rgb, write_display_png
    from burnish.viewer.renderer import Renderer, RenderSettings, headless_context

    index = _index(samples_dir)
    samples = [s for s in index["samples"] if only is None or s["name"] in only]
    if only is not None:
        missing = sorted(set(only) - {s["name"] for s in samples})
        if missing:
            raise UsageError(f"unknown sample(s): {', '.join(missing)} (see `burnish samples list`)")
    out.mkdir(parents=True, exist_ok=True)
    jobs = [(s, n, v) for s in samples for n, v in enumerate(s["views"])]
    environments = {}
    entries = []
    ctx = headless_context()
    start = time.perf_counter()
    for sample, number, view in tqdm(jobs, desc="rendering samples", unit="view", disable=not progress or None):
        scene = gltf.load(samples_dir / sample["file"])
        env_file = view.get("environment")
        if env_file and env_file not in environments:
            environments[env_file] = load_environment(samples_dir / env_file)
        scene.environment = environments.get(env_file) if env_file else None
        if not view.get("lights", True):
            scene.lights = []
        width, height = (max(1, round(x * size_scale)) for x in sample["size"])
        camera = view.get("camera", 0) if scene.cameras else None
        chosen = choose_view(scene, width / height, camera, None)
        renderer = Renderer(ctx, scene)
        images = []
        for technique in TECHNIQUES:
            settings = RenderSettings(width, height, technique=technique, samples=GALLERY_ENV_SAMPLES)
            images.append(display_rgb(renderer.render(chosen, settings)))
        renderer.release()
        name = f"{sample['name']}-{_view_name(view, number)}"
        for technique, image in zip(TECHNIQUES, images):
            write_display_png(out / f"{name}-{technique}.png", image)
        gap = np.full((height, 4, 3), 255, dtype=np.uint8)
        write_display_png(out / f"{name}.png", np.concatenate((images[0], gap, images[1]), axis=1))
        entries.append((sample, view, name))
    seconds = time.perf_counter() - start
    (out / "index.html").write_text(_page(entries, seconds), encoding="utf-8")
    return len(entries), seconds


STYLE = (
    "body{font:14px sans-serif;margin:2em;background:#222;color:#ddd}a{color:#9cf}"
    "nav ol{columns:2;margin:0 0 2em}section{margin:0 0 2.5em}h2{font-size:16px;margin:0 0 .3em}"
    ".pair{display:flex;gap:8px;flex-wrap:wrap}.shot{position:relative;margin:0}"
    ".shot img{display:block;image-rendering:pixelated;max-width:100%;cursor:zoom-in}"
    ".label{position:absolute;left:6px;top:6px;padding:2px 6px;background:rgba(0,0,0,.7);color:#fff;"
    "font-size:12px;font-weight:bold;pointer-events:none}"
    ".zoom{display:none}.zoom:target{display:flex;position:fixed;inset:0;background:rgba(0,0,0,.92);"
    "align-items:center;justify-content:center;flex-direction:column;cursor:zoom-out;z-index:1}"
    ".zoom img{image-rendering:pixelated;max-width:96vw;max-height:90vh;min-width:60vw;object-fit:contain}"
    ".zoom span{color:#fff;font-weight:bold;margin-top:.5em}")


def _page(entries, seconds: float) -> str:
    """The gallery page: index, then per view both techniques, labelled and click-to-enlarge."""
    links, sections = [], []
    for sample, view, name in entries:
        env = view.get("environment") or "punctual lights only"
        anchor = html.escape(name)
        links.append(f'<li><a href="#{anchor}">{html.escape(sample["name"])}</a> '
                     f'<small>({html.escape(env)})</small></li>')
        shots, zooms = [], []
        for technique in TECHNIQUES:
            image, label, zoom = html.escape(f"{name}-{technique}.png"), LABELS[technique], f"{anchor}-{technique}"
            shots.append(f'<figure class=shot><a href="#{zoom}"><img src="{image}" alt="{label}"></a>'
                         f'<span class=label>{label}</span></figure>')
            zooms.append(f'<a class=zoom id="{zoom}" href="#{anchor}"><img src="{image}" alt="{label}">'
                         f'<span>{html.escape(sample["name"])}: {label}</span></a>')
        sections.append(
            f'<section id="{anchor}"><h2>{html.escape(sample["name"])} '
            f'<small>({html.escape(sample.get("figure") or sample["group"])})</small></h2>'
            f'<p>{html.escape(sample["shows"])}<br><small>camera {view.get("camera", 0)}, {html.escape(env)}; '
            f'contact sheet: <a href="{anchor}.png">{anchor}.png</a></small></p>'
            f'<div class=pair>{"".join(shots)}</div>{"".join(zooms)}</section>')
    return ("<!doctype html><meta charset=utf-8><title>burnish samples</title>"
            f"<style>{STYLE}</style><h1>burnish samples through the reference viewer</h1>"
            f"<p>{len(entries)} views, rendered in {seconds:.1f} s. Left: naive normal mapping (the paper's "
            "baseline, spec eq. (30)); right: MDF deformation (the spec). Click an image to enlarge it.</p>"
            f"<nav><h2>Index</h2><ol>{''.join(links)}</ol></nav>" + "\n".join(sections))


def run_render(args) -> int:
    count, seconds = render_gallery(Path(args.out), args.only, args.scale)
    print(f"burnish samples render: {count} views (normal-map | mdf) in {seconds:.1f} s; "
          f"open {Path(args.out) / 'index.html'}")
    return 0


def add_parser(commands) -> None:
    import argparse

    render = commands.add_parser(
        "render", help="render every sample view (naive normal mapping | MDF) into a gallery",
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="examples:\n  burnish samples render --out out/gallery\n"
               "  burnish samples render --out out/two --only rotation-test fig08-linear-vs-smooth --scale 2\n")
    render.add_argument("--out", default="out/gallery", help="output folder (default out/gallery)")
    render.add_argument("--only", nargs="+", metavar="NAME", help="render only these samples")
    render.add_argument("--scale", type=float, default=1.0,
                        help="multiply each sample's suggested size (default 1)")
    render.set_defaults(func=run_render)


