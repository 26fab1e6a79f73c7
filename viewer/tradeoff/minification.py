"""The minification study of ``burnish bench tradeoff --minification`` (issue 15 item 3).

One scratched plate (samples/minification-ladder.gltf) seen at 1, 2, 4, 8, 16 and 32 texels
per pixel, under its directional light and, lights off, under the studio map. At each level:

- **ground truth**: the CPU reference renderer (float64, base-level bilinear scratch map) with
  N × N stratum-centre rays per pixel, N = 2·max(8, texels per pixel), so neighbouring rays
  are at most half a texel apart: the pixel-footprint (box) average of the deformed lobe.
  Its convergence is measured against the same render at N/2 ("reference N/2 vs N" in the
  table; an upper bound of the N render's own error if the midpoint rule converges
  monotonically).
- **methods** (viewer, 1 sample per pixel): ``mip``, the mipmapped Δ of today's
  trilinear-filtered scratch map (``scratch_filter="mip"``); ``farfield``, the far-field lobe
  (issue 15 item 2, ``scratch_filter="farfield"``, when the viewer has the setting), and
  ``farfield2``, the same with 2 × 2 moment lookups per footprint (``farfield_taps=2``, spec eq.
  (F10)); the viewer's default is ``farfield`` under the punctual light and ``farfield2`` under
  the studio (programs.default_farfield_taps), both named explicitly here; ``base``,
  the base level only (``scratch_filter="base"`` with ``conformance_sampling``: bilinear, no
  mipmaps; the scene's only texture is the scratch map, so before the far field existed
  ``conformance_sampling`` alone was the same thing).
- **errors**: mean FLIP (the conformance suite's pinned parameters) and relative L1 of the
  radiance over the whole image (every pixel is plate).
- **temporal stability**: ``frames`` frames while the camera creeps back, each 1/64 of its
  distance further (image features off the axis slide ≈ 1/3 pixel a frame), on a small
  window off the axis; the mean frame-to-frame change |I_k+1 − I_k| over the mean radiance,
  for each method and for the ground truth at N/2 rays (the target: the change the motion
  itself makes; under the studio it also holds the reference's Monte Carlo noise).
- **frame time**: interleaved draws at ``time_size``² (``time_size_env``² under the studio) of
  every method (camera 3's view), median of the rounds after a warm-up round.

A level's image is the centre crop (FULL: 48 × 48; ``--quick``: 8 × 8, levels 1:1 and 8:1, few
rays) of the 64 × 64 image of camera N, so it always shows 2^N texels per pixel: a narrower
field of view keeps the pixel's angle. References are cached in OUT/references (keyed by the
reference code's hash and the asset's bytes).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import statistics
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

ASSET = Path(__file__).resolve().parents[2] / "samples" / "minification-ladder.gltf"
LEVELS = (0, 1, 2, 3, 4, 5)             # camera N: 2^N texels per pixel
FULL_SIZE = 64                          # the cameras' design size (tools/samples/scenes/minification.py)
#: Environment view: the studio turned 30° about +Y, lights off. Its key strip then lies just
#: outside the plate's mirror cone: at 1:1 the pits' walls catch it (bright streaks on a dark
#: plate), at a distance the footprint average is a grey sheen that a mean Δ of ≈ 0 loses.
ENV_FILE = "environments/studio.exr"
ENV_ROTATION_DEGREES = 30.0
SCENES = ("punctual", "studio")
METHODS = ("mip", "farfield", "farfield2", "base")
METHOD_LABELS = {"truth": "ground truth", "mip": "(a) mipmapped Δ", "farfield": "(b) far field",
                 "farfield2": "(b′) far field, 2 × 2 taps",
                 "base": "(c) base level, 1 spp"}
SEED = 20261217


@dataclass(frozen=True)
class Config:
    """Sizes and sample counts of one run (full or quick)."""

    size: int                 # image side (pixels), a centre crop of the 64 × 64 image
    min_rays: int             # N at least this (rays per pixel side) at 1:1
    env_spp: int              # reference environment samples per pixel (spread over the N² rays)
    frames: int               # temporal: frames of the camera creep
    window: int               # temporal: window side (pixels)
    time_size: int            # frame-time image side (punctual)
    rounds: int               # frame-time interleaved rounds
    levels: tuple = LEVELS
    viewer_samples: int | None = None   # viewer environment samples (None: the viewer's default)
    time_size_env: int | None = None    # frame-time image side under the environment (None: time_size)


#: Frame times at 512² punctual (shorter frames are mostly overhead: 128² gave −1 % and +54 % for the
#: far field in two runs) and 128² under the studio (MIS 512 takes seconds a frame on llvmpipe).
#: env_spp 4096 (was 512): at 512 the studio truth's Monte Carlo noise added 0.03 to the far field's
#: relative L1 at 8 : 1 (0.389 against 0.358 at 16384 samples; 0.360 at 4096).
FULL = Config(size=48, min_rays=8, env_spp=4096, frames=16, window=12, time_size=512, rounds=7, time_size_env=128)
QUICK = Config(size=8, min_rays=2, env_spp=8, frames=3, window=4, time_size=32, rounds=1,
               levels=(0, 3), viewer_samples=8)

#: Each temporal frame is this share of the camera's distance further than the one before.
CREEP = 1.0 / 64.0
#: The temporal window's centre: this angle (radians) off the axis along the image diagonal,
#: where the creep slides features by ≈ 0.34 pixel a frame (tan 0.21 / 64 over the pixel angle).
WINDOW_OFFSET = 0.15


def supersample(level: int, config: Config, half: bool = False) -> int:
    """N (rays per pixel side) of the ground truth: 2 · max(min_rays, texels per pixel)."""
    n = 2 * max(config.min_rays, 2 ** level)
    return n // 2 if half else n


def _has_setting(name: str) -> bool:
    """Whether this viewer's RenderSettings has the field ``name`` (older viewers lack some)."""
    from ..renderer import RenderSettings

    return name in RenderSettings.__dataclass_fields__


def has_farfield() -> bool:
    """Whether this viewer has the far-field scratch filter (RenderSettings.scratch_filter)."""
    return _has_setting("scratch_filter")


def has_farfield_taps() -> bool:
    """Whether this viewer has the far field's tap count (RenderSettings.farfield_taps)."""
    return _has_setting("farfield_taps")


def method_settings(method: str, base):
    """RenderSettings of a method over ``base`` (a RenderSettings)."""
    if has_farfield():
        filters = {"mip": "mip", "farfield": "farfield", "farfield2": "farfield", "base": "base"}
        conformance = method == "base"
        taps = {"farfield_taps": 2 if method == "farfield2" else 1} if has_farfield_taps() else {}
        return replace(base, scratch_filter=filters[method], conformance_sampling=conformance, **taps)
    if method in ("farfield", "farfield2"):
        raise ValueError("this viewer has no far-field scratch filter (RenderSettings.scratch_filter)")
    return replace(base, conformance_sampling=method == "base")


def methods() -> tuple[str, ...]:
    if not has_farfield():
        return tuple(m for m in METHODS if m not in ("farfield", "farfield2"))
    return METHODS if has_farfield_taps() else tuple(m for m in METHODS if m != "farfield2")


# --- scene and cameras ---------------------------------------------------------------------------

def load_scene(kind: str):
    """The ladder scene: "punctual" (its directional light) or "studio" (the map, lights off)."""
    from burnish.scene.environment import load_environment
    from burnish.scene.loading import load_any

    scene = load_any(str(ASSET))
    if kind == "studio":
        scene.lights = []
        scene.environment = load_environment(str(ASSET.parent / ENV_FILE), math.radians(ENV_ROTATION_DEGREES), 1.0)
    elif kind != "punctual":
        raise ValueError(f"scene {kind!r} is not one of {SCENES}")
    return scene


def level_camera(scene, level: int, size: int, *, creep: int = 0, offset: float = 0.0):
    """Camera of ``level`` showing a size × size window with the 64 × 64 image's pixel angle.

    creep : frames of the temporal creep (distance × (1 + CREEP)^creep); offset : the window's
    centre, radians off the axis along the image diagonal (0: the centre crop).
    """
    from burnish.conformance.reference.camera import camera_axes, look_at

    camera = scene.cameras[level]
    position, _, _, back = camera_axes(camera)      # the ladder's cameras look down −Z at the plate (z = 0)
    distance = float(position[2]) * (1.0 + CREEP) ** creep
    pixel = 2.0 * math.tan(0.5 * camera.yfov) / FULL_SIZE
    yfov = 2.0 * math.atan(0.5 * size * pixel)
    t = math.tan(offset) / math.sqrt(2.0)
    eye = np.array([position[0], position[1], distance])
    target = np.array([position[0] + t * distance, position[1] + t * distance, 0.0])
    return look_at(eye, target, yfov=yfov, znear=0.01 * distance)


# --- ground truth --------------------------------------------------------------------------------

def _asset_digest() -> str:
    digest = hashlib.sha256(ASSET.read_bytes())
    digest.update((ASSET.parent / "minification-ladder.bin").read_bytes())
    return digest.hexdigest()[:16]


def reference(scene, kind: str, camera, size: int, rays: int, spp: int, cache: Path, label: str, workers: int,
              progress: bool) -> tuple[np.ndarray, float]:
    """(radiance (H, W, 3) float64, seconds) of the CPU reference renderer, cached in ``cache``."""
    from burnish.conformance.reference import render
    from burnish.conformance.reference.render import code_hash

    key = json.dumps({"code": code_hash(), "asset": _asset_digest(), "kind": kind, "size": size, "rays": rays,
                      "spp": spp, "seed": SEED, "camera": np.round(np.asarray(camera.world), 12).tolist(),
                      "yfov": camera.yfov}, sort_keys=True)
    path = cache / f"minification-{label}-{hashlib.sha256(key.encode()).hexdigest()[:16]}.npz"
    if path.is_file():
        data = np.load(path)
        return data["radiance"], float(data["seconds"])
    result = render(scene, camera=camera, size=(size, size), supersample=rays, env_samples=spp, seed=SEED,
                    technique="mdf", workers=workers, progress=progress)
    cache.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    seconds = float(result.metadata["wall_time_s"])
    np.savez_compressed(tmp, radiance=result.radiance, seconds=seconds)
    os.replace(tmp, path)
    return result.radiance, seconds


# --- metrics -------------------------------------------------------------------------------------

def image_errors(truth: np.ndarray, candidate: np.ndarray) -> dict:
    """Mean FLIP (pinned parameters) and relative L1 of the radiance over the whole image."""
    from burnish.conformance.runner.compare import flip_map

    _, flip = flip_map(truth.astype(np.float32), candidate.astype(np.float32))
    total = float(np.abs(truth[..., :3]).sum())
    rel = float(np.abs(candidate[..., :3] - truth[..., :3]).sum() / total) if total > 0.0 else float("nan")
    return {"flip": flip, "rel_l1": rel}


def temporal_change(frames: list[np.ndarray]) -> float:
    """Mean |I_k+1 − I_k| over consecutive frames and pixels, over the frames' mean radiance."""
    stack = np.stack([f[..., :3] for f in frames]).astype(np.float64)
    mean = float(stack.mean())
    if not mean > 0.0:
        return float("nan")
    return float(np.abs(np.diff(stack, axis=0)).mean() / mean)


# --- the measurement -----------------------------------------------------------------------------

@dataclass
class LevelResult:
    scene: str
    level: int
    texels_per_pixel: int
    rays: int
    reference_seconds: float
    convergence: dict                      # N/2 vs N errors
    errors: dict = field(default_factory=dict)      # method → {flip, rel_l1}
    temporal: dict = field(default_factory=dict)    # "truth" and method → change
    time_ms: dict = field(default_factory=dict)     # method → median ms


def measure(quick: bool, cache: Path, workers: int = 2, progress: bool = True, log=print,
            images: dict | None = None, config: Config | None = None, scenes=None) -> dict:
    """Run the study; returns the JSON payload (and fills ``images`` with the level images).

    images : if a dict, ``images[scene][level][method or "truth"]`` gets each (H, W, 3) image.
    config : sizes and counts (default FULL, or QUICK when ``quick``); scenes : a subset of SCENES (default all).
    """
    from ..camera import scene_view
    from ..renderer import Renderer, RenderSettings, headless_context

    config = config or (QUICK if quick else FULL)
    ctx = headless_context()
    chosen = methods()
    rows: list[LevelResult] = []
    timing: dict = {}
    for kind in SCENES if scenes is None else scenes:
        scene = load_scene(kind)
        env = scene.environment is not None
        spp = config.env_spp if env else 1
        renderer = Renderer(ctx, scene)
        extra = {} if config.viewer_samples is None else {"samples": config.viewer_samples}
        base = RenderSettings(config.size, config.size, use_environment=env, background=False, **extra)
        for level in config.levels:
            camera = level_camera(scene, level, config.size)
            n = supersample(level, config)
            log(f"  {kind} {2 ** level}:1 ground truth: {config.size}², {n}×{n} rays"
                + (f", {spp} spp" if env else ""))
            truth, seconds = reference(scene, kind, camera, config.size, n, spp, cache, f"{kind}-{level}",
                                       workers, progress)
            half, _ = reference(scene, kind, camera, config.size, n // 2, spp, cache, f"{kind}-{level}-half",
                                workers, progress)
            row = LevelResult(kind, level, 2 ** level, n, seconds, image_errors(truth, half))
            view = scene_view(camera, 1.0)
            shown = {"truth": truth}
            for method in chosen:
                image = renderer.render(view, method_settings(method, base))[..., :3].astype(np.float64)
                if not np.all(np.isfinite(image)):
                    raise RuntimeError(f"minification {kind} {2 ** level}:1 {method}: NaN or Inf in the viewer's image")
                row.errors[method] = image_errors(truth, image)
                shown[method] = image
            if images is not None:
                images.setdefault(kind, {})[level] = shown
            # Temporal stability: the camera creeps back over a window off the axis.
            window = replace(base, width=config.window, height=config.window)
            cams = [level_camera(scene, level, config.window, creep=k, offset=WINDOW_OFFSET)
                    for k in range(config.frames)]
            truth_frames = [reference(scene, kind, cam, config.window, n // 2, spp, cache,
                                      f"{kind}-{level}-creep{k}", workers, False)[0] for k, cam in enumerate(cams)]
            row.temporal["truth"] = temporal_change(truth_frames)
            for method in chosen:
                frames = [renderer.render(scene_view(cam, 1.0), method_settings(method, window))[..., :3]
                          for cam in cams]
                row.temporal[method] = temporal_change(frames)
            rows.append(row)
            log("    " + "  ".join(f"{m} FLIP {row.errors[m]['flip']:.4f} L1 {row.errors[m]['rel_l1']:.4f}"
                                   for m in chosen)
                + f"  | reference N/2 vs N: FLIP {row.convergence['flip']:.4f} L1 {row.convergence['rel_l1']:.4f}")
        timing[kind] = frame_times(renderer, scene, base, config, chosen, ctx)
        for row in rows:
            if row.scene == kind:
                row.time_ms = timing[kind]
        renderer.release()
    return {"quick": quick, "config": config.__dict__,
            "frame_sizes": {kind: frame_side(config, kind != "punctual") for kind in timing},
            "methods": list(chosen), "has_farfield": "farfield" in chosen,
            "env": {"file": ENV_FILE, "rotation_degrees": ENV_ROTATION_DEGREES},
            "rows": [row.__dict__ for row in rows]}


def frame_side(config: Config, environment: bool) -> int:
    """The frame-time image side of a scene (time_size, or time_size_env under an environment)."""
    return config.time_size_env if environment and config.time_size_env else config.time_size


def frame_times(renderer, scene, base, config: Config, chosen, ctx) -> dict:
    """Median ms per method: interleaved draws at time_size² of camera 3's view; round 0 warms up."""
    from ..camera import scene_view

    side = frame_side(config, scene.environment is not None)
    settings = replace(base, width=side, height=side)
    view = scene_view(level_camera(scene, 3 if 3 in config.levels else config.levels[-1], FULL_SIZE), 1.0)
    times: dict = {m: [] for m in chosen}
    for round_ in range(config.rounds + 1):
        for method in chosen:
            s = method_settings(method, settings)
            start = time.perf_counter()
            renderer.draw(view, s)
            ctx.finish()
            if round_ > 0:
                times[method].append(1e3 * (time.perf_counter() - start))
    return {m: statistics.median(t) for m, t in times.items()}


# --- output --------------------------------------------------------------------------------------

def format_table(payload: dict) -> str:
    """The error-against-minification table (text): one line per scene and level."""
    chosen = payload["methods"]
    head = f"  {'scene':<9}{'min.':>5}{'rays':>6}"
    for m in chosen:
        head += f"{m + ' FLIP':>16}{m + ' L1':>14}"
    head += f"{'ref N/2 FLIP':>14}{'ref N/2 L1':>12}" + "".join(f"{'Δt ' + m:>14}" for m in ("truth", *chosen))
    lines = ["minification: error against the supersampled ground truth (FLIP mean, relative L1), "
             "reference convergence, temporal change (mean |ΔI| / mean I per frame)", head]
    for r in payload["rows"]:
        line = f"  {r['scene']:<9}{str(r['texels_per_pixel']) + ':1':>5}{r['rays']:>6}"
        for m in chosen:
            line += f"{r['errors'][m]['flip']:>16.4f}{r['errors'][m]['rel_l1']:>14.4f}"
        line += f"{r['convergence']['flip']:>14.4f}{r['convergence']['rel_l1']:>12.4f}"
        line += "".join(f"{r['temporal'][m]:>14.4f}" for m in ("truth", *chosen))
        lines.append(line)
    for scene in dict.fromkeys(r["scene"] for r in payload["rows"]):
        times = next(r["time_ms"] for r in payload["rows"] if r["scene"] == scene)
        lines.append(f"  frame time {scene} ({payload['frame_sizes'][scene]}², median of "
                     f"{payload['config']['rounds']}): " + ", ".join(f"{m} {t:.1f} ms" for m, t in times.items()))
    return "\n".join(lines)


def write(folder: Path, payload: dict, images: dict | None = None) -> list[Path]:
    """Write minification.json, minification.txt, the plot and (with images) the side-by-side picture."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = [folder / "minification.json", folder / "minification.txt"]
    paths += plot(payload, folder)
    if images:
        paths.append(picture(images, payload, folder / "minification-ladder.png"))
        payload["picture"] = paths[-1].name
    paths[0].write_text(json.dumps(payload, indent=1, sort_keys=True) + "\n")
    paths[1].write_text(format_table(payload) + "\n")
    return paths


def plot(payload: dict, folder: Path) -> list[Path]:
    """minification.png: error against minification per method (FLIP, rel L1, temporal change per
    scene) and frame time against error at 8:1 and beyond, in the report's style."""
    from .report import _pyplot

    plt = _pyplot()
    rows = payload["rows"]
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    colours = {"truth": "black", "mip": "tab:red", "farfield": "tab:blue", "farfield2": "tab:purple", "base": "tab:orange"}
    fig, axes = plt.subplots(len(scenes), 4, figsize=(16, 3.6 * len(scenes)), squeeze=False)
    for ax_row, scene in zip(axes, scenes):
        mine = [r for r in rows if r["scene"] == scene]
        x = [r["texels_per_pixel"] for r in mine]
        for ax, metric, name in ((ax_row[0], "flip", "mean FLIP"), (ax_row[1], "rel_l1", "relative L1")):
            for m in payload["methods"]:
                ax.plot(x, [max(r["errors"][m][metric], 1e-6) for r in mine], "o-", color=colours[m],
                        label=METHOD_LABELS[m])
            ax.plot(x, [max(r["convergence"][metric], 1e-6) for r in mine], ":", color="gray",
                    label="reference N/2 vs N")
            ax.set_ylabel(f"{name} vs ground truth")
        ax = ax_row[2]
        for m in ("truth", *payload["methods"]):
            ax.plot(x, [max(r["temporal"][m], 1e-6) for r in mine], "o-" if m != "truth" else "s--",
                    color=colours[m], label=METHOD_LABELS[m])
        ax.set_ylabel("frame-to-frame change (creep)")
        for ax in ax_row[:3]:
            ax.set_xscale("log", base=2)
            ax.set_yscale("log")
            ax.set_xlabel("texels per pixel")
            ax.set_title(scene, fontsize=9)
            ax.grid(True, which="both", lw=0.3, alpha=0.5)
        ax = ax_row[3]
        far = [r for r in mine if r["texels_per_pixel"] >= 8] or mine
        for m in payload["methods"]:
            error = statistics.mean(r["errors"][m]["flip"] for r in far)
            ax.scatter([mine[0]["time_ms"][m]], [error], s=30, color=colours[m], label=METHOD_LABELS[m], zorder=3)
            ax.annotate(m, (mine[0]["time_ms"][m], error), fontsize=7, xytext=(3, 2), textcoords="offset points")
        ax.margins(0.25)   # linear axes: the points lie within a few tens of per cent of each other
        ax.set_xlabel(f"frame time, ms ({payload['frame_sizes'][scene]}², median)")
        ax.set_ylabel("mean FLIP, minification ≥ 8:1")
        ax.set_title(scene, fontsize=9)
        ax.grid(True, which="both", lw=0.3, alpha=0.5)
    handles, names = axes[0][2].get_legend_handles_labels()
    h2, n2 = axes[0][0].get_legend_handles_labels()
    for h, n in zip(h2, n2):
        if n not in names:
            handles.append(h)
            names.append(n)
    fig.legend(handles, names, loc="lower center", ncol=len(names), fontsize=8, frameon=False)
    fig.suptitle("scratches at a distance: error against minification (samples/minification-ladder.gltf)", fontsize=10)
    fig.tight_layout(rect=(0, 0.06, 1, 0.96))
    paths = [folder / "minification.png", folder / "minification.svg"]
    fig.savefig(paths[0], dpi=72)
    fig.savefig(paths[1])
    plt.close(fig)
    return paths


#: Preview exposure per scene of the side-by-side picture (linear radiance scale before Reinhard).
PICTURE_EXPOSURE = {"punctual": 0.1, "studio": 1.5}
LABEL_WIDTH = 92
#: Row labels of the picture (ASCII: PIL's default bitmap font has no Δ).
PICTURE_LABELS = {"truth": "ground truth", "mip": "mipmapped delta", "farfield": "far field",
                  "farfield2": "far field 2x2", "base": "base, 1 spp"}


def picture(images: dict, payload: dict, path: Path) -> Path:
    """One PNG: per scene, rows ground truth and each method, columns the levels (near to far)."""
    from PIL import Image, ImageDraw

    from burnish.conformance.reference.output import tone_map

    blocks = []
    for scene, levels in images.items():
        order = ["truth", *payload["methods"]]
        rows = [np.concatenate([tone_map(levels[lv][key], PICTURE_EXPOSURE[scene]) for lv in sorted(levels)], axis=1)
                for key in order]
        blocks.append((scene, order, np.concatenate(rows, axis=0)))
    side = next(iter(next(iter(images.values())).values()))["truth"].shape[0]
    width = LABEL_WIDTH + blocks[0][2].shape[1]
    height = sum(b[2].shape[0] for b in blocks) + 14
    canvas = Image.new("RGB", (width, height), (255, 255, 255))
    draw = ImageDraw.Draw(canvas)
    levels = sorted(next(iter(images.values())))
    for i, lv in enumerate(levels):
        draw.text((LABEL_WIDTH + i * side + 4, 1), f"{2 ** lv}:1", fill=(0, 0, 0))
    y = 14
    for scene, order, block in blocks:
        canvas.paste(Image.fromarray(block), (LABEL_WIDTH, y))
        for k, key in enumerate(order):
            label = PICTURE_LABELS[key]
            draw.text((3, y + k * side + side // 2 - 12), scene, fill=(90, 90, 90))
            draw.text((3, y + k * side + side // 2), label, fill=(0, 0, 0))
        y += block.shape[0]
    canvas.quantize(colors=255).save(path, optimize=True)
    return path


def html_table(payload: dict) -> str:
    """The report's section: the plot, the picture and the table (report.html)."""
    import html

    chosen = payload["methods"]
    head = "".join(f"<th>{html.escape(METHOD_LABELS[m])} FLIP</th><th>rel. L1</th>" for m in chosen)
    head += "<th>reference N/2 vs N FLIP</th><th>rel. L1</th>"
    head += "".join(f"<th>Δ/frame {html.escape(METHOD_LABELS[m])}</th>" for m in ("truth", *chosen))
    out = ["<h2>Scratches at a distance (minification)</h2>",
           "<p>samples/minification-ladder.gltf, camera N at 2<sup>N</sup> texels per pixel, against the CPU "
           "reference renderer with N × N rays per pixel; temporal change = mean |I<sub>k+1</sub> − I<sub>k</sub>| "
           "over the mean radiance while the camera creeps back (module viewer/tradeoff/minification.py).</p>",
           "<p><img src='minification.png' style='width:100%'></p>"]
    if payload.get("picture"):
        out.append(f"<p><img src='{payload['picture']}' alt='near to far, the methods against the ground truth'></p>")
    out.append(f"<table><tr><th>scene</th><th>texels/pixel</th><th>rays N</th>{head}</tr>")
    for r in payload["rows"]:
        cells = "".join(f"<td>{r['errors'][m]['flip']:.4f}</td><td>{r['errors'][m]['rel_l1']:.4f}</td>" for m in chosen)
        cells += f"<td>{r['convergence']['flip']:.4f}</td><td>{r['convergence']['rel_l1']:.4f}</td>"
        cells += "".join(f"<td>{r['temporal'][m]:.4f}</td>" for m in ("truth", *chosen))
        out.append(f"<tr><td>{r['scene']}</td><td>{r['texels_per_pixel']}:1</td><td>{r['rays']}</td>{cells}</tr>")
    out.append("</table>")
    for scene in dict.fromkeys(r["scene"] for r in payload["rows"]):
        times = next(r["time_ms"] for r in payload["rows"] if r["scene"] == scene)
        out.append(f"<p>Frame time, {scene} ({payload['frame_sizes'][scene]}², median): "
                   + ", ".join(f"{html.escape(METHOD_LABELS[m])} {t:.1f} ms" for m, t in times.items()) + "</p>")
    return "\n".join(out)
