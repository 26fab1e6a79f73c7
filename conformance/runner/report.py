"""The HTML report of a run: ``DIR/index.html``, ``DIR/results.json`` and PNGs in ``DIR/images/``.

Per case: the reference, the candidate (both with the one fixed preview operator of
``burnish.conformance.reference.output.tone_map``: Reinhard x/(1+x), sRGB, exposure 1, NaN in
magenta), the FLIP heat map (black → red → yellow → white over FLIP 0 … 1) and the fail mask
(failing pixels red over the dimmed reference) side by side in one row, scaled to fit the window,
with the figures. Static: no server, no script.
"""

from __future__ import annotations

import html
import json
from pathlib import Path

import numpy as np


def heat(values: np.ndarray) -> np.ndarray:
    """(H, W) in [0, 1] → (H, W, 3) uint8, black → red → yellow → white."""
    x = np.clip(np.nan_to_num(values, nan=1.0), 0.0, 1.0)[..., None]
    stops = np.array([[0, 0, 0], [200, 0, 0], [255, 220, 0], [255, 255, 255]], np.float64)
    t = x * (len(stops) - 1)
    i = np.minimum(t.astype(int), len(stops) - 2)
    f = t - i
    rgb = stops[i[..., 0]] * (1 - f) + stops[i[..., 0] + 1] * f
    return rgb.astype(np.uint8)


def fail_overlay(reference_preview: np.ndarray, mask: np.ndarray) -> np.ndarray:
    out = (reference_preview.astype(np.float64) * 0.35).astype(np.uint8)
    out[mask] = (255, 32, 32)
    return out


def _upscale(image: np.ndarray, target: int = 256) -> np.ndarray:
    k = max(1, target // max(image.shape[0], image.shape[1] // 2, 1))
    return np.repeat(np.repeat(image, k, axis=0), k, axis=1) if k > 1 else image


def write_report(folder: Path, cases, comparisons, images) -> Path:
    """Write the report; ``images`` maps case id → (reference, candidate) radiance."""
    from burnish.conformance.reference.output import tone_map
    from burnish.png import write_png

    folder = Path(folder)
    (folder / "images").mkdir(parents=True, exist_ok=True)
    described = {c.id: c for c in cases}
    results = [c.summary() for c in comparisons]
    (folder / "results.json").write_text(json.dumps({"cases": results,
                                                     "passed": all(c.passed for c in comparisons)}, indent=1) + "\n")
    rows, sections = [], []
    for comparison in comparisons:
        cid = comparison.case
        s = comparison.stats
        status = "pass" if comparison.passed else "FAIL"
        rows.append(f"<tr class='{status.lower()}'><td><a href='#{cid}'>{cid}</a></td>"
                    f"<td>{s.get('flip_mean', float('nan')):.4f}</td><td>{s.get('flip_p99', float('nan')):.4f}</td>"
                    f"<td>{s.get('max_abs_error', float('nan')):.3g} at {s.get('max_abs_error_pixel', '-')}</td>"
                    f"<td>{100 * s.get('fail_share', 1.0):.3f} %</td><td>{status}</td></tr>")
        figures = []
        if cid in images:
            ref, cand = images[cid]
            previews = {"reference": tone_map(ref), "candidate": tone_map(cand)}
            if comparison.flip_map is not None:
                previews["FLIP"] = heat(comparison.flip_map)
            if comparison.fail_mask is not None:
                previews["fail mask"] = fail_overlay(previews["reference"], comparison.fail_mask)
            for label, pixels in previews.items():
                name = f"images/{cid}.{label.replace(' ', '-').lower()}.png"
                write_png(folder / name, np.ascontiguousarray(_upscale(pixels)))
                figures.append(f"<figure><img src='{name}' alt='{label} of {cid}'><figcaption>{label}</figcaption></figure>")
        case = described.get(cid)
        stats = "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(json.dumps(v))}</td></tr>" for k, v in s.items())
        reasons = "<br>".join(html.escape(r) for r in comparison.reasons) or "all tests within tolerance"
        sections.append(f"<section id='{cid}' class='case {status.lower()}'><h2>{cid}: {status}</h2>"
                        f"<p>{html.escape(case.data['description']) if case else ''}</p><p>{reasons}</p>"
                        f"<div class='row'>{''.join(figures)}</div><table class='stats'>{stats}</table></section>")
    passed = sum(c.passed for c in comparisons)
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>burnish conformance: {passed}/{len(comparisons)} pass</title>
<style>body{{font-family:sans-serif;margin:1.5em;background:#fafafa}} table{{border-collapse:collapse}}
td,th{{border:1px solid #ccc;padding:2px 6px;font-size:13px;text-align:left}} tr.fail td{{background:#fdd}}
.row{{display:grid;grid-template-columns:repeat(4,minmax(0,420px));gap:8px}} figure{{margin:0}}
img{{image-rendering:pixelated;width:100%;height:auto}}
section.fail h2{{color:#b00}} section{{border-top:1px solid #bbb;margin-top:1em}}</style></head><body>
<h1>burnish conformance: {passed}/{len(comparisons)} cases pass</h1>
<p>Previews: Reinhard x/(1+x), sRGB, exposure 1 (NaN magenta). FLIP: HDR, pinned parameters (see results.json
and conformance/runner/compare.py), black 0 → white 1. Fail mask: failing pixels red.</p>
<table><tr><th>case</th><th>mean FLIP</th><th>FLIP p99</th><th>max error</th><th>fail pixels</th><th>result</th></tr>
{''.join(rows)}</table>
{''.join(sections)}
</body></html>
"""
    path = folder / "index.html"
    path.write_text(page)
    return path
