"""The report of ``burnish bench tradeoff``: plots (PNG and SVG, matplotlib) and one HTML page.

- ``tradeoff.png`` / ``.svg``: mean FLIP against frame time, one panel per scene, the Pareto
  front joined, the viewer's default ringed; the README shows the PNG.
- ``scene-<name>.png`` / ``.svg``: the same per scene with every point labelled, and the
  relative L1 and energy error beside it.
- ``report.html``: the machine, the reference-noise check, per scene a table of every setting
  (frame time median and spread, the three errors, front and default marked), what each axis
  costs and buys, the paper's Fig. 11 and the pyrender anchor when they were measured.
"""

from __future__ import annotations

import html
import json
from pathlib import Path

#: Colour per setting axis (matplotlib's tab10, in a fixed order so plots match across runs).
AXIS_COLORS = {"samples": "tab:blue", "filter": "tab:orange", "lod-bias": "tab:green", "technique": "tab:red",
               "unwarp": "tab:purple", "energy": "tab:brown", "distribution": "tab:pink", "shading": "tab:gray",
               "mis": "tab:olive", "filtered": "tab:blue", "unfiltered": "tab:orange", "model base": "tab:cyan"}


def _pyplot():
    try:
        import matplotlib
    except ImportError as error:
        from burnish.errors import UsageError

        raise UsageError("matplotlib is not installed: pip install matplotlib (see scripts/constraints.txt)") from error
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _scatter(ax, scene: dict, labels: bool, metric: str = "flip") -> None:
    rows = scene["rows"]
    for axis in dict.fromkeys(r["axis"] for r in rows):
        pts = [r for r in rows if r["axis"] == axis]
        ax.scatter([r["time_ms"] for r in pts], [max(abs(r[metric]), 1e-6) for r in pts], s=22,
                   color=AXIS_COLORS.get(axis, "black"), label=axis, zorder=3)
        for r in pts:
            ax.plot([r["time_p25"], r["time_p75"]], [max(abs(r[metric]), 1e-6)] * 2,
                    color=AXIS_COLORS.get(axis, "black"), lw=0.8, alpha=0.6, zorder=2)
    front = [r for key in scene["front"] for r in rows if r["key"] == key] if metric == "flip" else []
    if front:
        ax.step([r["time_ms"] for r in front], [max(r["flip"], 1e-6) for r in front], where="post",
                color="black", lw=1.0, ls="--", label="Pareto front", zorder=1)
    for r in rows:
        if r["default"]:
            ax.scatter([r["time_ms"]], [max(abs(r[metric]), 1e-6)], s=140, facecolors="none",
                       edgecolors="black", lw=1.5, zorder=4, label="default")
        if r.get("old_default"):
            ax.scatter([r["time_ms"]], [max(abs(r[metric]), 1e-6)], s=140, marker="s", facecolors="none",
                       edgecolors="dimgray", lw=1.2, zorder=4, label="old default")
        if labels:
            ax.annotate(r["label"], (r["time_ms"], max(abs(r[metric]), 1e-6)), fontsize=6,
                        xytext=(3, 2), textcoords="offset points")
    noise = abs(scene["reference_noise"].get(metric, 0.0))
    if noise > 0.0:
        ax.axhline(noise, color="gray", lw=0.8, ls=":", label="reference noise")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("frame time, ms (median; bar: 25–75 %)")
    ax.grid(True, which="both", lw=0.3, alpha=0.5)


def plot_main(payload: dict, folder: Path) -> list[Path]:
    plt = _pyplot()
    scenes = payload["scenes"]
    columns = min(3, max(len(scenes), 1))
    rows = (len(scenes) + columns - 1) // columns
    fig, axes = plt.subplots(rows, columns, figsize=(4.2 * columns, 3.4 * rows), squeeze=False)
    for ax, scene in zip(axes.ravel(), scenes):
        _scatter(ax, scene, labels=False)
        ax.set_title(f"{scene['name']} ({scene['size'][0]}×{scene['size'][1]}, {scene['supersample']}² ss)", fontsize=9)
        ax.set_ylabel("mean FLIP vs CPU reference")
    for ax in axes.ravel()[len(scenes):]:
        ax.axis("off")
    handles, names = [], []
    for ax in axes.ravel()[:len(scenes)]:
        for h, n in zip(*ax.get_legend_handles_labels()):
            if n not in names:
                handles.append(h)
                names.append(n)
    fig.legend(handles, names, loc="lower center", ncol=min(len(names), 6), fontsize=8, frameon=False)
    machine = payload["machine"]
    fig.suptitle(f"burnish viewer: error against frame time ({machine['gl_renderer']}, "
                 f"LP_NUM_THREADS={machine['lp_num_threads']})", fontsize=10)
    fig.tight_layout(rect=(0, 0.08, 1, 0.96))
    paths = [folder / "tradeoff.png", folder / "tradeoff.svg"]
    fig.savefig(paths[0], dpi=80)
    fig.savefig(paths[1])
    plt.close(fig)
    _to_palette(paths[0])
    return paths


#: Colours of the palette PNG of the main plot (the README shows it): a dozen marker colours and
#: the antialiased edges of text, lines and markers fit; the RGBA PNG of the same plot is 2–3× larger.
PLOT_PALETTE_COLOURS = 128


def _to_palette(path: Path) -> None:
    """Rewrite an RGBA PNG as an optimized palette PNG (Pillow, which matplotlib depends on)."""
    from PIL import Image

    with Image.open(path) as image:
        palette = image.convert("RGB").quantize(colors=PLOT_PALETTE_COLOURS)
    palette.save(path, optimize=True)


def plot_scene(scene: dict, folder: Path) -> list[Path]:
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    for ax, metric, name in zip(axes, ("flip", "rel_l1", "energy"),
                                ("mean FLIP", "relative L1 over the lobe", "|energy error| over the lobe")):
        _scatter(ax, scene, labels=True, metric=metric)
        ax.set_ylabel(name)
    axes[0].legend(fontsize=7, loc="best")
    fig.suptitle(f"{scene['name']}: {scene['description']}", fontsize=10)
    fig.tight_layout()
    paths = [folder / f"scene-{scene['name']}.png", folder / f"scene-{scene['name']}.svg"]
    fig.savefig(paths[0], dpi=80)
    fig.savefig(paths[1])
    plt.close(fig)
    return paths


def _fmt(x, spec=".4f"):
    return "—" if x is None else format(x, spec)


def _scene_table(scene: dict) -> str:
    out = ["<table><tr><th>setting</th><th>axis</th><th>frame ms (median)</th><th>25–75 %</th>"
           "<th>mean FLIP</th><th>rel. L1</th><th>energy</th><th></th></tr>"]
    for r in sorted(scene["rows"], key=lambda r: r["time_ms"]):
        marks = " ".join(m for m, on in (("Pareto", r["key"] in scene["front"]), ("default", r["default"]),
                                         ("old default", r.get("old_default"))) if on)
        out.append(f"<tr><td>{html.escape(r['label'])}</td><td>{r['axis']}</td><td>{r['time_ms']:.1f}</td>"
                   f"<td>{r['time_p25']:.1f}–{r['time_p75']:.1f}</td><td>{r['flip']:.4f}</td>"
                   f"<td>{r['rel_l1']:.4f}</td><td>{r['energy']:+.4f}</td><td>{marks}</td></tr>")
    out.append("</table>")
    return "\n".join(out)


def axis_summary(scene: dict) -> list[str]:
    """One sentence per axis: its frame time and error relative to the default."""
    rows = scene["rows"]
    default = next((r for r in rows if r["default"]), None)
    if default is None:
        return []
    lines = []
    for axis in dict.fromkeys(r["axis"] for r in rows):
        pts = [r for r in rows if r["axis"] == axis and not r["default"]]
        if not pts:
            continue
        parts = [f"{html.escape(r['label'])}: ×{r['time_ms'] / default['time_ms']:.2f} time, "
                 f"FLIP {r['flip']:.4f} ({'better' if r['flip'] < default['flip'] else 'worse'})" for r in pts]
        lines.append(f"<b>{axis}</b> — " + "; ".join(parts))
    return lines


def write(folder: Path, payload: dict) -> Path:
    """Write results.json, the plots and report.html into ``folder``; returns the HTML path."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "results.json").write_text(json.dumps(payload, indent=1, default=float))
    if payload["scenes"]:   # none with --minification only
        plot_main(payload, folder)
    machine = payload["machine"]
    parts = [f"<!doctype html><meta charset='utf-8'><title>burnish: speed against error</title>",
             "<style>body{font-family:sans-serif;max-width:1200px;margin:auto}table{border-collapse:collapse;"
             "font-size:13px}td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}"
             "td:first-child{text-align:left}</style>",
             "<h1>Viewer speed against error</h1>",
             f"<p>Machine: {html.escape(machine['gl_renderer'])} ({html.escape(machine['gl_version'])}), "
             f"{machine['cpu_count']} CPUs, LP_NUM_THREADS={machine['lp_num_threads']}; {payload['rounds']} interleaved "
             f"timed rounds per setting after a warm-up round; frame time = wall clock around draw + glFinish. "
             f"Errors against the CPU reference renderer (float64); the reference is the mean of two seeds. "
             f"Run took {payload['seconds']:.0f} s{' (quick mode)' if payload['quick'] else ''}.</p>",
             "<p><img src='tradeoff.png' alt='error against frame time per scene'></p>"]
    for scene in payload["scenes"]:
        plot_scene(scene, folder)
        n = scene["reference_noise"]
        check = "under a quarter of the smallest error: ok" if scene["noise_ok"] else \
            "<b>NOT under a quarter of the smallest error</b>"
        parts += [f"<h2>{html.escape(scene['name'])}</h2><p>{html.escape(scene['description'])}; case "
                  f"<code>{scene['case']}</code>, {scene['size'][0]}×{scene['size'][1]} px, "
                  f"{scene['supersample']}×{scene['supersample']} samples per pixel. Reference: "
                  f"{scene['reference_spp']} spp × 2 seeds ({scene['reference_seconds']:.0f} s); its noise: FLIP "
                  f"{n['flip']:.5f}, rel. L1 {n['rel_l1']:.5f}, energy {n['energy']:+.5f} — {check}.</p>",
                  f"<p><img src='scene-{scene['name']}.png' style='width:100%'></p>", _scene_table(scene),
                  "<p>What each setting costs and buys (relative to the default):</p><ul>"]
        parts += [f"<li>{line}</li>" for line in axis_summary(scene)] + ["</ul>"]
    if "fig11" in payload:
        from .fig11 import html_table

        parts.append(html_table(payload["fig11"]))
    if "anchor" in payload:
        from .pyrender_anchor import html_table as anchor_table

        parts.append(anchor_table(payload["anchor"]))
    parts += payload.get("sections", [])   # HTML of other studies (bench tradeoff --minification)
    path = folder / "report.html"
    path.write_text("\n".join(parts))
    return path
