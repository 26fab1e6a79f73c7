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

#: Colour and marker per setting axis (matplotlib's tab10 and a few named colours, fixed so that
#: plots match across runs): no two axes share both, so every series reads apart in the legend.
AXIS_STYLES = {"samples": ("black", "D"), "filtered": ("tab:blue", "o"), "unfiltered": ("tab:orange", "s"),
               "lod-bias": ("tab:green", "v"), "mis": ("tab:olive", "^"), "mis power": ("tab:cyan", ">"),
               "model base": ("goldenrod", "d"), "technique": ("tab:red", "X"), "unwarp": ("tab:purple", "p"),
               "energy": ("tab:brown", "h"), "distribution": ("tab:pink", "*"), "shading": ("tab:gray", "<"),
               "filter": ("darkslateblue", "8")}
#: The style of an axis the table above does not know.
OTHER_STYLE = ("black", "x")

#: Metric → (row key saying whether the value is above the reference's noise floor, row key of
#: that floor). Unresolved points are drawn hollow at their measured value, which is then an
#: upper bound set by the reference's own noise rather than the viewer's error.
RESOLVED = {"flip": ("flip_resolved", "flip_floor"), "rel_rmse": ("resolved", "rel_rmse_floor")}


def _pyplot():
    try:
        import matplotlib
    except ImportError as error:
        from burnish.errors import UsageError

        raise UsageError("matplotlib is not installed: pip install matplotlib (see scripts/constraints.txt)") from error
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def resolved(row: dict, metric: str) -> bool:
    """Whether ``row``'s ``metric`` lies above the reference's noise floor (always, for metrics
    without one or rows measured before the floor was recorded)."""
    key = RESOLVED.get(metric, (None,))[0]
    return bool(row.get(key, True)) if key else True


def _plotted(row: dict, metric: str) -> float:
    """Where a row's point goes: its value, or for a noise-corrected error within the floor (whose
    estimate may be 0) the floor itself, an upper bound; a FLIP within the floor stays at its
    measured value, which the reference's noise has raised."""
    value = abs(row[metric])
    if metric == "rel_rmse" and not resolved(row, metric):
        value = row.get(RESOLVED[metric][1], value)
    return max(value, 1e-6)


def _scatter(ax, scene: dict, labels: bool, metric: str = "flip") -> None:
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    rows = scene["rows"]
    for axis in dict.fromkeys(r["axis"] for r in rows):
        colour, marker = AXIS_STYLES.get(axis, OTHER_STYLE)
        pts = [r for r in rows if r["axis"] == axis]
        # A filled proxy carries the legend entry, whether or not the axis has resolved points.
        ax.scatter([], [], s=24, marker=marker, color=colour, label=axis)
        ax.scatter([r["time_ms"] for r in pts], [_plotted(r, metric) for r in pts], s=24, marker=marker,
                   facecolors=[colour if resolved(r, metric) else "none" for r in pts], edgecolors=colour,
                   zorder=3)
        for r in pts:
            ax.plot([r["time_p25"], r["time_p75"]], [_plotted(r, metric)] * 2,
                    color=colour, lw=0.8, alpha=0.6, zorder=2)
    front = [r for key in scene["front"] for r in rows if r["key"] == key] if metric == "flip" else []
    if front:
        ax.step([r["time_ms"] for r in front], [max(r["flip"], 1e-6) for r in front], where="post",
                color="black", lw=1.0, ls="--", label="Pareto front", zorder=1)
    for r in rows:
        if r["default"]:
            ax.scatter([r["time_ms"]], [_plotted(r, metric)], s=140, facecolors="none",
                       edgecolors="black", lw=1.5, zorder=4, label="default")
        if r.get("old_default"):
            ax.scatter([r["time_ms"]], [_plotted(r, metric)], s=140, marker="s", facecolors="none",
                       edgecolors="dimgray", lw=1.2, zorder=4, label="old default")
        if labels:
            ax.annotate(r["label"], (r["time_ms"], _plotted(r, metric)), fontsize=6,
                        xytext=(3, 2), textcoords="offset points")
    ax.set_xscale("log")
    ax.set_yscale("log")
    floors = [r.get(RESOLVED[metric][1], 0.0) for r in rows if r.get("distribution") is None] \
        if metric in RESOLVED else []
    floor = max(floors, default=0.0)
    if floor > 0.0:
        ax.axhline(floor, color="gray", lw=0.8, ls=":", label="noise floor (hollow: within it)")
        bottom, top = ax.get_ylim()
        ax.axhspan(min(bottom, 0.5 * floor), floor, color="gray", alpha=0.12, lw=0, zorder=0)
        ax.set_ylim(min(bottom, 0.5 * floor), max(top, 1.5 * floor))
    # Frame times as plain numbers at 1 and 3 × 10^k (log minor labels overlap on short ranges).
    ax.xaxis.set_major_locator(LogLocator(subs=(1.0, 3.0)))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _: f"{x:g}"))
    ax.xaxis.set_minor_formatter(NullFormatter())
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
    spare = axes.ravel()[len(scenes):]
    for ax in spare:
        ax.axis("off")
    handles, names = [], []
    for ax in axes.ravel()[:len(scenes)]:
        for h, n in zip(*ax.get_legend_handles_labels()):
            if n not in names:
                handles.append(h)
                names.append(n)
    machine = payload["machine"]
    fig.suptitle(f"burnish viewer: error against frame time ({machine['gl_renderer']}, "
                 f"LP_NUM_THREADS={machine['lp_num_threads']})", fontsize=10)
    if len(spare):   # the legend fills the first empty panel
        spare[0].legend(handles, names, loc="center", ncol=2, fontsize=8, frameon=False)
        fig.tight_layout(rect=(0, 0, 1, 0.96))
    else:
        ncol = min(len(names), 6)
        lines = -(-len(names) // ncol)
        fig.legend(handles, names, loc="lower center", ncol=ncol, fontsize=8, frameon=False)
        fig.tight_layout(rect=(0, 0.045 * lines + 0.02, 1, 0.96))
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
    for ax, metric, name in zip(axes, ("flip", "rel_rmse", "energy"),
                                ("mean FLIP", "rel. RMSE over the lobe, noise-corrected",
                                 "|energy error| over the lobe")):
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


def floored(row: dict, metric: str) -> str:
    """The row's value of ``metric``, or "< floor" (its noise floor) where the reference's noise
    is not under a quarter of it: such a number would measure the reference, not the viewer."""
    if metric not in row:
        return "—"
    if resolved(row, metric):
        return f"{row[metric]:.4f}"
    return f"&lt; {row.get(RESOLVED[metric][1], float('nan')):.4f} (floor)"


def _l1(row: dict, scene: dict) -> str:
    """The row's relative L1, or "< floor" under 4 × the reference's own (seed A against R)."""
    floor = abs(scene["reference_noise"].get("rel_l1", 0.0)) * 4.0 if row.get("distribution") is None else 0.0
    return f"{row['rel_l1']:.4f}" if row["rel_l1"] >= floor else f"&lt; {floor:.4f} (floor)"


def _scene_table(scene: dict) -> str:
    out = ["<table><tr><th>setting</th><th>axis</th><th>frame ms (median)</th><th>25–75 %</th><th>CPU ms</th>"
           "<th>mean FLIP</th><th>rel. RMSE (noise-corrected)</th><th>rel. L1</th><th>energy</th><th></th></tr>"]
    for r in sorted(scene["rows"], key=lambda r: r["time_ms"]):
        marks = " ".join(m for m, on in (("Pareto", r["key"] in scene["front"]), ("default", r["default"]),
                                         ("old default", r.get("old_default"))) if on)
        out.append(f"<tr><td>{html.escape(r['label'])}</td><td>{r['axis']}</td><td>{r['time_ms']:.1f}</td>"
                   f"<td>{r['time_p25']:.1f}–{r['time_p75']:.1f}</td><td>{_fmt(r.get('cpu_median_ms'), '.1f')}</td>"
                   f"<td>{floored(r, 'flip')}</td>"
                   f"<td>{floored(r, 'rel_rmse')}</td><td>{_l1(r, scene)}</td><td>{r['energy']:+.4f}</td>"
                   f"<td>{marks}</td></tr>")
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
                 + (f"FLIP {r['flip']:.4f} ({'better' if r['flip'] < default['flip'] else 'worse'})"
                    if resolved(r, "flip") and resolved(default, "flip") else
                    f"FLIP {floored(r, 'flip')} (not resolved against the default's {floored(default, 'flip')})")
                 for r in pts]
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
             f"timed rounds per setting after a warm-up round; frame time = wall clock around draw + glFinish "
             f"(CPU ms: the process's CPU time over the same frame, all llvmpipe threads, less sensitive to "
             f"other jobs on a shared machine). "
             f"Errors against the CPU reference renderer (float64); the reference is the mean of two seeds. "
             f"Run took {payload['seconds']:.0f} s{' (quick mode)' if payload['quick'] else ''}.</p>",
             "<p><b>The reference's own noise.</b> The reference R = (A + B)/2 of two seeds A, B still carries "
             "Monte Carlo noise (its size is that of (A − B)/2), and every error measured against it includes "
             "that noise. Two ways keep it from being read as the viewer's error: (1) mean FLIP cannot be "
             "corrected, so a setting whose FLIP is under 4 × the FLIP of seed A against R (the noise floor) "
             "is drawn hollow, inside the grey band, and given in the tables only as “&lt; floor”; (2) the "
             "relative RMSE over the lobe is corrected: Σ(C − R)² − Σ((A − B)/2)² estimates Σ(C − μ)² without "
             "bias (μ the reference's expectation), and it is given as a number only where it exceeds 4 × its "
             "own standard error, i.e. where the reference's noise is under a quarter of it. The uncorrected "
             "relative L1 is floored like FLIP (4 × seed A's against R). The energy errors are signed sums "
             "over the lobe; the reference's own energy noise is printed per scene beside them.</p>",
             "<p><img src='tradeoff.png' alt='error against frame time per scene'></p>"]
    for scene in payload["scenes"]:
        plot_scene(scene, folder)
        n = scene["reference_noise"]
        unresolved = scene.get("below_floor", {}).get("flip", [])
        check = ("under a quarter of every setting's FLIP" if not unresolved else
                 f"<b>not under a quarter of the FLIP of {len(unresolved)} setting(s)</b>, whose FLIP is "
                 f"given only as below the floor (hollow markers, grey band)")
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
