"""Far-field models of a footprint's Δ, judged on the reference renderer's own rays (spec §4.10).

``python -m burnish.viewer.tradeoff.footprint_models`` renders the minification ladder's punctual
ground truth with the CPU reference renderer, exactly as the minification study does
(viewer/tradeoff/minification.py: the same cameras, N × N stratum-centre rays per pixel), and
records every ray: its pixel, half vector h, scratch perturbation Δ and the part of its radiance
that does not depend on the distribution, F·V·E·NoL (the ladder's plate is a metal under one
light, so a ray's radiance is that factor times D'(h; Δ); the recorder checks it). A model of the
footprint's distribution of Δ then gives an image from the very same rays: each ray's D'(h; Δ)
replaced by the model's distribution at its h, with the pixel's exact footprint statistics (the
moments of its own rays' Δ, eq. (F11), (F12): no mip chain, no texture filter, no GL). The
records rebuild the ground truth exactly (checked), so what differs between the images is the
model alone, and the viewer's own mip chain and lookups (F10) are left out of the comparison.

Models:

- ``mean Δ``: the lobe at the footprint's exact mean Δ, Σ = 0: the best that mipmapping Δ can do,
  and the baseline the shares are taken against;
- ``far field β``: the two-part far field of eq. (F13)–(F15) with the lines' share β of eq. (F14)
  (β = 0: one widened rest lobe), the mass ratio of eq. (F15) unless ``--no-mass-ratio``.

Per level (2^level texels per pixel) it prints mean FLIP and relative L1 of each model against
the ground truth and their shares of mean Δ's. ``--distance`` judges the punctual case at a
distance (conformance/cases/distance/minification-16to1-punctual.json: its camera, size and ray
count) through its 16 × 16 box means, against the case's budget. Records are cached in
``--out`` (keyed by the reference code's hash and the asset's bytes): a second run with other
models renders nothing.
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import json
import math
import sys
from pathlib import Path

import numpy as np

EPILOG = """\
examples:
  python -m burnish.viewer.tradeoff.footprint_models                       levels 3, 4, 5 at 48², beta 0 and 0.3
  python -m burnish.viewer.tradeoff.footprint_models --line-share 0,0.3,0.6 --no-mass-ratio
  python -m burnish.viewer.tradeoff.footprint_models --levels 3 --size 16 --rays 8 --out out/fm-quick
  python -m burnish.viewer.tradeoff.footprint_models --distance --levels none
"""

#: Rays modelled at once (a ray's model evaluation holds a few dozen float64 temporaries).
CHUNK = 1 << 18
#: The distance case this study can judge (its reference is a metal under one light).
DISTANCE_CASE = "minification-16to1-punctual"


class Records(dict):
    """Per-ray records of one render: ``pixel`` (n,) int, ``h`` (n, 3), ``delta`` (n, 2),
    ``factor`` (n, 3) (F·V·E·NoL), ``params`` (n, 2), ``rotation`` (n,), ``truth`` (H, W, 3) (the
    renderer's image); ``distribution``, ``deformation``, ``energy_conserving`` of the material."""

    @property
    def size(self) -> tuple[int, int]:
        return self["truth"].shape[1], self["truth"].shape[0]


@contextlib.contextmanager
def _recording(sink: list):
    """Swap the reference renderer's punctual shading for one that also appends each batch's
    (position, h, Δ, factor, radiance, params, rotation, material) to ``sink``."""
    import importlib

    from burnish.conformance.model.warp import d_deformed
    from burnish.conformance.reference.lights import light_irradiance
    from burnish.conformance.reference.shading import to_tangent

    # The module, not the package's render() of the same name.
    render_module = importlib.import_module("burnish.conformance.reference.render")
    original = render_module.punctual_radiance

    def recorded(lights, position, frame, v, material, delta, technique):
        value = original(lights, position, frame, v, material, delta, technique)
        if len(lights) != 1 or technique != "mdf":
            raise ValueError("the footprint study needs one light and the mdf technique")
        if not np.all(np.asarray(material.metallic) == 1.0):
            raise ValueError("the footprint study needs a metal: its radiance must be F·D′·V·E·NoL alone")
        _, to_light = light_irradiance(lights[0], position)
        half = to_tangent(to_light, frame) + v
        h = half / np.linalg.norm(half, axis=-1, keepdims=True)
        d = d_deformed(h[:, None, :], delta[:, None, :], material.d, material.deformation, material.rotation,
                       material.energy_conserving)[:, 0]
        if np.any(value[d <= 0.0] != 0.0):
            raise ValueError("radiance where D′ = 0: the material is not a pure specular lobe")
        factor = np.where(d[:, None] > 0.0, value / np.where(d > 0.0, d, 1.0)[:, None], 0.0)
        params = np.column_stack([np.broadcast_to(np.asarray(a)[:, 0], len(h)) for a in material.params])
        rotation = np.broadcast_to(np.asarray(material.rotation)[:, 0], len(h))
        sink.append((position.copy(), h, delta.copy(), factor, value.copy(), params, rotation.copy(),
                     (material.distribution, material.deformation, bool(material.energy_conserving))))
        return value

    render_module.punctual_radiance = recorded
    try:
        yield
    finally:
        render_module.punctual_radiance = original


def record(scene, camera, size: int, rays: int, progress: bool = False) -> Records:
    """Render ``scene`` through ``camera`` at size² with rays² rays per pixel (one process) and
    return its per-ray records. Raises ValueError where the records do not rebuild the image."""
    from burnish.conformance.reference import render
    from burnish.conformance.reference.camera import camera_axes

    from .minification import SEED

    sink: list = []
    with _recording(sink):
        result = render(scene, camera=camera, size=(size, size), supersample=rays, env_samples=1, seed=SEED,
                        technique="mdf", workers=1, progress=progress)
    if not sink:
        raise ValueError("no ray reached a lit surface")
    materials = {entry[7] for entry in sink}
    if len(materials) != 1:
        raise ValueError(f"the footprint study needs one material, found {sorted(materials)}")
    position, h, delta, factor, value, params, rotation = (np.concatenate([e[k] for e in sink]) for k in range(7))
    eye, right, up, back = camera_axes(camera)
    rel = position - eye
    depth = -(rel @ back)
    half_height = math.tan(0.5 * camera.yfov)
    col = np.floor(((rel @ right) / depth / half_height + 1.0) * 0.5 * size).astype(int)
    row = np.floor((1.0 - (rel @ up) / depth / half_height) * 0.5 * size).astype(int)
    pixel = np.clip(row, 0, size - 1) * size + np.clip(col, 0, size - 1)
    order = np.argsort(pixel, kind="stable")
    records = Records(pixel=pixel[order], h=h[order], delta=delta[order], factor=factor[order],
                      params=params[order], rotation=rotation[order], truth=result.radiance[..., :3].copy())
    records["distribution"], records["deformation"], records["energy_conserving"] = materials.pop()
    rebuilt = pixel_means(records, value[order])
    scale = max(float(np.abs(records["truth"]).max()), 1e-30)
    if np.max(np.abs(rebuilt - records["truth"])) > 1e-9 * scale:
        raise ValueError("the records do not rebuild the reference image (weighted or refined rays?)")
    return records


def pixel_means(records: Records, per_ray: np.ndarray) -> np.ndarray:
    """The mean of ``per_ray`` (n, C) over each pixel's rays, as an (H, W, C) image."""
    width, height = records.size
    count = np.bincount(records["pixel"], minlength=width * height).astype(np.float64)
    count = np.where(count > 0.0, count, 1.0)
    channels = [np.bincount(records["pixel"], per_ray[:, c], width * height) / count for c in range(per_ray.shape[1])]
    return np.stack(channels, axis=-1).reshape(height, width, per_ray.shape[1])


def footprint_statistics(records: Records):
    """Per pixel, from its own rays' Δ: (core share c, μ, Σ) of eq. (F11), (F12) and the mean Δ of all."""
    from burnish.conformance.farfield import footprint_statistics as statistics
    from burnish.conformance.farfield import mixture_moments

    width, height = records.size
    moments = pixel_means(records, mixture_moments(records["delta"])).reshape(width * height, -1)
    mean_delta = pixel_means(records, records["delta"]).reshape(width * height, 2)
    core, mu, sigma = statistics(moments, np.zeros((width * height, 2)), np.ones(width * height))
    return core, mu, sigma, mean_delta


def model_image(records: Records, model: str, line_share: float = 0.0, mass_ratio: bool = True,
                statistics=None) -> np.ndarray:
    """The image of ``model`` ("mean-delta" or "far-field") from the records' rays."""
    from burnish.conformance.farfield import d_far_field_mixture

    core, mu, sigma, mean_delta = statistics if statistics is not None else footprint_statistics(records)
    pixel, h = records["pixel"], records["h"]
    mode, ec, name = records["deformation"], records["energy_conserving"], records["distribution"]
    d = np.empty(len(h))
    for start in range(0, len(h), CHUNK):
        part = slice(start, start + CHUNK)
        p, params, rotation = pixel[part], records["params"][part], records["rotation"][part]
        if model == "mean-delta":     # c = 0, Σ = 0: exactly the per-texel lobe at the mean Δ
            d[part] = d_far_field_mixture(h[part], np.zeros(len(p)), mean_delta[p], np.zeros((len(p), 3)), name,
                                          params, rotation, mode, ec)
        elif model == "far-field":
            d[part] = d_far_field_mixture(h[part], core[p], mu[p], sigma[p], name, params, rotation, mode, ec,
                                          line_share=line_share, mass_ratio=mass_ratio)
        else:
            raise ValueError(f"model {model!r} is not one of ('mean-delta', 'far-field')")
    return pixel_means(records, records["factor"] * d[:, None])


def _cached_record(out: Path, label: str, scene, camera, size: int, rays: int) -> Records:
    from burnish.conformance.reference.render import code_hash

    from .minification import _asset_digest

    key = json.dumps({"code": code_hash(), "asset": _asset_digest(), "size": size, "rays": rays,
                      "camera": np.round(np.asarray(camera.world), 12).tolist(), "yfov": camera.yfov}, sort_keys=True)
    path = out / f"records-{label}-{hashlib.sha256(key.encode()).hexdigest()[:16]}.npz"
    if path.is_file():
        with np.load(path) as data:
            records = Records({k: data[k] for k in data.files if k != "material"})
            records["distribution"], records["deformation"], ec = (str(x) for x in data["material"])
            records["energy_conserving"] = ec == "True"
        return records
    print(f"  recording {label}: {size}² pixels, {rays}² rays each", file=sys.stderr, flush=True)
    records = record(scene, camera, size, rays, progress=True)
    out.mkdir(parents=True, exist_ok=True)
    material = np.array([records["distribution"], records["deformation"], str(records["energy_conserving"])])
    np.savez(path, material=material, **{k: v for k, v in records.items() if isinstance(v, np.ndarray)})
    return records


def _models(line_shares):
    return [("mean Δ", "mean-delta", 0.0)] + [(f"far field β {b:g}", "far-field", b) for b in line_shares]


def study_levels(levels, size: int, rays: int | None, line_shares, mass_ratio: bool, out: Path) -> list[dict]:
    """FLIP and relative L1 of each model at each level of the ladder (punctual), and shares of mean Δ's."""
    from . import minification as M

    scene = M.load_scene("punctual")
    rows = []
    for level in levels:
        camera = M.level_camera(scene, level, size)
        n = rays or M.supersample(level, M.FULL)
        records = _cached_record(out, f"level{level}", scene, camera, size, n)
        statistics = footprint_statistics(records)
        errors = {}
        for label, model, beta in _models(line_shares):
            image = model_image(records, model, beta, mass_ratio, statistics)
            errors[label] = M.image_errors(records["truth"], image)
        base = errors["mean Δ"]
        rows.append({"level": level, "texels_per_pixel": 2 ** level, "rays": n, "size": size, "errors": errors,
                     "shares": {k: {"flip": e["flip"] / base["flip"], "rel_l1": e["rel_l1"] / base["rel_l1"]}
                                for k, e in errors.items()}})
    return rows


def study_distance(line_shares, mass_ratio: bool, out: Path) -> dict:
    """Box means of each model on the punctual distance case against the case's budget."""
    from burnish.conformance.runner.distance import load_distance_cases

    from . import minification as M

    case = next(c for c in load_distance_cases() if c.id == DISTANCE_CASE)
    scene = M.load_scene("punctual")
    width, height = case.size
    if width != height:
        raise ValueError(f"{case.id}: the study renders square images, the case is {width} × {height}")
    camera = scene.cameras[case.data["camera"]]
    records = _cached_record(out, case.id, scene, camera, width, case.data["footprint"]["referenceSupersample"])
    statistics = footprint_statistics(records)
    truth = records["truth"]
    result = {"case": case.id, "models": {}}
    for label, model, beta in _models(line_shares)[1:]:
        image = model_image(records, model, beta, mass_ratio, statistics)
        boxes = []
        for region in case.tolerance["regions"]:
            x0, y0, x1, y1 = region["box"]
            error = image[y0:y1, x0:x1].mean() / truth[y0:y1, x0:x1].mean() - 1.0
            boxes.append({"box": region["box"], "error": float(error),
                          "outside": bool(abs(error) > region["mean"]["rel"])})
        result["models"][label] = boxes
    return result


def _print_levels(rows) -> None:
    labels = list(rows[0]["errors"])
    print("footprint models on the reference's own rays (the ladder, punctual): FLIP / relative L1, "
          "share of mean Δ's in brackets")
    print(f"  {'texels/px':>9s}  {'rays':>4s}  " + "  ".join(f"{k:>26s}" for k in labels))
    for row in rows:
        cells = [f"{row['errors'][k]['flip']:.3f} / {row['errors'][k]['rel_l1']:.3f} "
                 f"({row['shares'][k]['flip']:.3f}, {row['shares'][k]['rel_l1']:.3f})" for k in labels]
        print(f"  {row['texels_per_pixel']:>7d}:1  {row['rays']:>4d}  " + "  ".join(f"{c:>26s}" for c in cells))


def _print_distance(result) -> None:
    print(f"{result['case']}: box means' relative error (%), * outside the case's budget")
    for label, boxes in result["models"].items():
        side = int(round(math.sqrt(len(boxes))))
        outside = sum(b["outside"] for b in boxes)
        print(f"  {label}: {outside} of {len(boxes)} outside, "
              f"{100 * min(b['error'] for b in boxes):+.0f} % … {100 * max(b['error'] for b in boxes):+.0f} %")
        for r in range(side):
            print("    " + " ".join(f"{100 * b['error']:+5.0f}{'*' if b['outside'] else ' '}"
                                    for b in boxes[r * side:(r + 1) * side]))


def _floats(text: str) -> list[float]:
    try:
        values = [float(x) for x in text.split(",") if x.strip()]
    except ValueError as error:
        raise argparse.ArgumentTypeError(f"not a comma-separated list of numbers: {text!r}") from error
    if not values or any(not 0.0 <= v <= 1.0 for v in values):
        raise argparse.ArgumentTypeError(f"line shares are numbers in [0, 1], got {text!r}")
    return values


def _levels(text: str) -> list[int]:
    if text == "none":
        return []
    try:
        values = [int(x) for x in text.split(",") if x.strip()]
    except ValueError as error:
        raise argparse.ArgumentTypeError(f"not a comma-separated list of levels: {text!r}") from error
    if any(not 0 <= v <= 5 for v in values):
        raise argparse.ArgumentTypeError(f"the ladder's levels are 0 … 5, got {text!r}")
    return values


def main(argv=None) -> int:
    from burnish.conformance.farfield import LINE_SHARE

    parser = argparse.ArgumentParser(
        prog="python -m burnish.viewer.tradeoff.footprint_models", description=__doc__.split("\n\n")[0],
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--levels", type=_levels, default=[3, 4, 5], metavar="A,B",
                        help="ladder levels (2^level texels per pixel; default 3,4,5; 'none' for --distance alone)")
    parser.add_argument("--size", type=int, default=48, help="image side in pixels (default 48, the study's)")
    parser.add_argument("--rays", type=int, default=None, metavar="N",
                        help="N × N rays per pixel (default: the study's, 2·max(8, texels per pixel))")
    parser.add_argument("--line-share", type=_floats, default=[0.0, LINE_SHARE], metavar="B,C",
                        help=f"the far field's β values (eq. (F14); default 0,{LINE_SHARE:g})")
    parser.add_argument("--no-mass-ratio", action="store_true", help="the far field without eq. (F15)")
    parser.add_argument("--distance", action="store_true", help=f"also judge {DISTANCE_CASE} by its box means")
    parser.add_argument("--out", type=Path, default=Path("out/footprint-models"), metavar="DIR",
                        help="records cache and footprint-models.json (default out/footprint-models)")
    args = parser.parse_args(argv)
    if not 4 <= args.size <= 256:
        parser.error(f"--size must be from 4 to 256, got {args.size}")
    if args.rays is not None and not 1 <= args.rays <= 128:
        parser.error(f"--rays must be from 1 to 128, got {args.rays}")
    if not args.levels and not args.distance:
        parser.error("nothing to do: give --levels or --distance")
    mass_ratio = not args.no_mass_ratio
    report = {"line_shares": args.line_share, "mass_ratio": mass_ratio}
    if args.levels:
        report["levels"] = study_levels(args.levels, args.size, args.rays, args.line_share, mass_ratio, args.out)
        _print_levels(report["levels"])
    if args.distance:
        report["distance"] = study_distance(args.line_share, mass_ratio, args.out)
        _print_distance(report["distance"])
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "footprint-models.json").write_text(json.dumps(report, indent=1))
    print(f"report: {args.out / 'footprint-models.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
