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
- ``far field w … β …``: the two-part far field of eq. (F13)–(F15), its rest a line and a halo of
  weight w and narrowing β (eq. (F14); β = 0: one widened rest lobe), the mass ratio of eq. (F15)
  unless ``--no-mass-ratio``;
- ``two lines β``: the far field with the rest split as in an earlier eq. (F14) (two lines of the
  same mean turned ±δ about Σ's major axis, β the share of λ_min their angle explains; kept here
  to compare);
- ``N parts (S × B)`` (``--partitions``): the rest split into S sectors of Δ's direction × B bands of
  |Δ|, each part a widened lobe with its own exact moments (a finer Gaussian mixture of the same
  rays, which tends to the truth as the parts shrink).

``--studio-lights N`` scores the levels under the studio instead: the map is replaced by N directional
lights drawn from its own importance sampling (the same lights for the truth and every model), so
that each (ray, light) pair is again a factor times D′; at 12² pixels and 1024 lights the truth is
within 2 % of the studio's own mean radiance at 8 : 1 (5 % relative L1 per pixel).

``--decompose`` splits the far field's error on the punctual distance case, box by box, into its two
approximations: the footprint's own Δ through the far field's warp (its shift by μ and eq. (F15):
what is left is the warp's share) and Δ drawn from the far field's model of the footprint through
the exact warp (the model of Δ's distribution's share); on the boxes the far field fails it also
scores the partitions.

Per level (2^level texels per pixel) it prints mean FLIP and relative L1 of each model against
the ground truth and their shares of mean Δ's. ``--distance`` judges the punctual case at a
distance (conformance/cases/minification-16to1-punctual.json: its camera, size and ray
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
  python -m burnish.viewer.tradeoff.footprint_models                       levels 3, 4, 5 at 48²: one rest lobe,
                                                                           the line and halo, the two lines
  python -m burnish.viewer.tradeoff.footprint_models --halo 0.1:0.6,0.1:0.7,0.2:0.8 --line-share none
  python -m burnish.viewer.tradeoff.footprint_models --line-share 0.3,0.6 --no-mass-ratio
  python -m burnish.viewer.tradeoff.footprint_models --levels 3 --size 16 --rays 8 --out out/fm-quick
  python -m burnish.viewer.tradeoff.footprint_models --distance --levels none
  python -m burnish.viewer.tradeoff.footprint_models --decompose --levels none
  python -m burnish.viewer.tradeoff.footprint_models --partitions 1x1,2x2 --line-share 0.3
  python -m burnish.viewer.tradeoff.footprint_models --studio-lights 1024 --levels 3 --partitions 2x2
"""

#: Rays modelled at once (a ray's model evaluation holds a few dozen float64 temporaries).
CHUNK = 1 << 18
#: Records one study level may hold ((ray, light) pairs): the studio stand-in at 12², 16² rays and 1024
#: lights, 37.7 million, peaked at 16.7 GB (about 450 bytes each while recorded, sorted and checked).
MAX_PAIRS = 40_000_000
#: The distance case this study can judge (its reference is a metal under one light).
DISTANCE_CASE = "minification-16to1-punctual"
#: The finer Gaussian mixtures --decompose scores by default (sectors × bands of the rest's Δ).
DEFAULT_PARTITIONS = [(1, 1), (2, 2), (2, 3), (8, 3)]


class Records(dict):
    """Per-ray records of one render (per (ray, light) pair under several lights, every ray with one entry
    per light): ``pixel`` (n,) int, ``h`` (n, 3), ``delta`` (n, 2), ``factor`` (n, 3) (F·V·E·NoL, times the
    light count), ``params`` (n, 2), ``rotation`` (n,), ``truth`` (H, W, 3) (the renderer's image);
    ``distribution``, ``deformation``, ``energy_conserving`` of the material."""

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
        if not lights or technique != "mdf":
            raise ValueError("the footprint study needs lights and the mdf technique")
        if not np.all(np.asarray(material.metallic) == 1.0):
            raise ValueError("the footprint study needs a metal: its radiance must be F·D′·V·E·NoL alone")
        count = len(lights)
        params = np.column_stack([np.broadcast_to(np.asarray(a)[:, 0], len(position)) for a in material.params])
        rotation = np.broadcast_to(np.asarray(material.rotation)[:, 0], len(position))
        total = 0.0
        # One entry per (ray, light), all kept: every ray has `count` entries, so a pixel's mean over its
        # entries of count × (the light's part) is the ray-mean of the sum over the lights.
        for light in lights:
            value = original([light], position, frame, v, material, delta, technique)
            _, to_light = light_irradiance(light, position)
            half = to_tangent(to_light, frame) + v
            h = half / np.linalg.norm(half, axis=-1, keepdims=True)
            d = d_deformed(h[:, None, :], delta[:, None, :], material.d, material.deformation, material.rotation,
                           material.energy_conserving)[:, 0]
            if np.any(value[d <= 0.0] != 0.0):
                raise ValueError("radiance where D′ = 0: the material is not a pure specular lobe")
            factor = np.where(d[:, None] > 0.0, value / np.where(d > 0.0, d, 1.0)[:, None], 0.0)
            sink.append((position.copy(), h, delta.copy(), count * factor, count * value, params, rotation.copy(),
                         (material.distribution, material.deformation, bool(material.energy_conserving))))
            total = total + value
        return total

    render_module.punctual_radiance = recorded
    try:
        yield
    finally:
        render_module.punctual_radiance = original


def environment_lights(environment, count: int, seed: int = 20261218) -> list:
    """``count`` directional lights standing in for ``environment`` (a perfect square): the map's own
    importance sampling at jittered stratified points, each light of irradiance L(ω)/(count · pdf(ω)),
    so their sum is an unbiased estimate of the map's light for any surface. One fixed set lights the
    truth and every model alike."""
    from burnish.conformance.reference.environment import EnvironmentMap
    from burnish.scene.model import Light

    side = int(round(math.sqrt(count)))
    if side * side != count or side < 1:
        raise ValueError(f"the light count must be a perfect square, got {count}")
    source = EnvironmentMap(environment)
    rng = np.random.default_rng(seed)
    grid = np.stack(np.meshgrid(np.arange(side), np.arange(side)), axis=-1).reshape(-1, 2)
    directions, pdf = source.sample((grid + rng.random(grid.shape)) / side)
    irradiance = source.radiance(directions) / (count * pdf[:, None])
    lights = []
    for d, e in zip(directions, irradiance):
        x = np.cross((0.0, 1.0, 0.0) if abs(d[1]) < 0.9 else (1.0, 0.0, 0.0), d)
        x /= np.linalg.norm(x)
        world = np.eye(4)
        world[:3, 0], world[:3, 1], world[:3, 2] = x, np.cross(d, x), d     # the light shines along −Z
        lights.append(Light("directional", world, tuple(float(c) for c in e), 1.0))
    return lights


def record(scene, camera, size: int, rays: int, progress: bool = False) -> Records:
    """Render ``scene`` through ``camera`` at size² with rays² rays per pixel (one process) and
    return its per-ray records (per (ray, light) pair where the scene has several lights). Raises
    ValueError where the records do not rebuild the image."""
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


def two_lines(sigma, share: float):
    """An earlier eq. (F14), kept to compare: the rest's covariance as two lines of the same mean,
    Σ± = Σ ± k S, each turned by ±δ about Σ's major axis with the width (1 − β) λ_min across it;
    k = √(β λ_min (λ_max − λ_min + β λ_min)), S = [[−2Σxy, Σxx − Σyy], [Σxx − Σyy, 2Σxy]] /
    (λ_max − λ_min) (x where Σ is round). ½ (Σ₊ + Σ₋) = Σ."""
    sigma = np.asarray(sigma, dtype=np.float64)
    sxx, syy, sxy = sigma[..., 0], sigma[..., 1], sigma[..., 2]
    spread = np.hypot(sxx - syy, 2.0 * sxy)
    minor = np.maximum(0.5 * (sxx + syy - spread), 0.0)
    k = np.sqrt(share * minor * (spread + share * minor))
    round_ = spread <= 0.0
    safe = np.where(round_, 1.0, spread)
    a = np.where(round_, 0.0, -2.0 * sxy / safe)
    b = np.where(round_, 1.0, (sxx - syy) / safe)
    return tuple(np.stack((sxx + sign * k * a, syy - sign * k * a, sxy + sign * k * b), axis=-1)
                 for sign in (1.0, -1.0))


def _two_lines_mixture(h, core, mu, sigma, share, records, rays, mass_ratio):
    """The far field of eq. (F13), (F15) with the rest as :func:`two_lines` (equal weights)."""
    from burnish.conformance.farfield import d_far_field, d_far_field_mixture, warp_mass_ratio

    name, mode, ec = records["distribution"], records["deformation"], records["energy_conserving"]
    params, rotation = records["params"][rays], records["rotation"][rays]
    plus, minus = two_lines(sigma, share)
    rest = 0.5 * (d_far_field(h, mu, plus, name, params, rotation, mode, ec)
                  + d_far_field(h, mu, minus, name, params, rotation, mode, ec))
    if mass_ratio:
        rest = rest * warp_mass_ratio(mu, sigma, mode, ec)
    flat = d_far_field_mixture(h, np.ones(len(h)), mu, sigma, name, params, rotation, mode, ec)
    return core * flat + (1.0 - core) * rest


def model_image(records: Records, model: str, shape=None, mass_ratio: bool = True, statistics=None) -> np.ndarray:
    """The image of ``model`` from the records' rays: "mean-delta"; "far-field" with ``shape`` = (w, β)
    of eq. (F14) (default the model's HALO_WEIGHT, LINE_NARROWING); "two-lines" with ``shape`` = β of
    :func:`two_lines`."""
    from burnish.conformance.farfield import HALO_WEIGHT, LINE_NARROWING, d_far_field_mixture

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
            weight, narrowing = shape if shape is not None else (HALO_WEIGHT, LINE_NARROWING)
            d[part] = d_far_field_mixture(h[part], core[p], mu[p], sigma[p], name, params, rotation, mode, ec,
                                          halo_weight=weight, narrowing=narrowing, mass_ratio=mass_ratio)
        elif model == "two-lines":
            d[part] = _two_lines_mixture(h[part], core[p], mu[p], sigma[p], shape, records, part, mass_ratio)
        else:
            raise ValueError(f"model {model!r} is not one of ('mean-delta', 'far-field', 'two-lines')")
    return pixel_means(records, records["factor"] * d[:, None])



def _lobe(records, p) -> np.ndarray:
    """The material's undeformed D at the anisotropy-frame disk points p, one per ray."""
    from burnish.conformance.model._common import rotate2
    from burnish.conformance.model.distributions import d_ashikhmin_shirley, d_ggx, d_ward

    d = {"ashikhmin-shirley": d_ashikhmin_shirley, "ward": d_ward, "ggx": d_ggx}[records["distribution"]]
    params = records["params"]
    value = d(rotate2(p, -records["rotation"]), params[:, 0], params[:, 1])
    return np.where(np.sum(p * p, axis=-1) < 1.0, value, 0.0)


def _chunked(function, n: int) -> np.ndarray:
    """function(slice) for CHUNK rays at a time, concatenated: the models' temporaries stay bounded."""
    return np.concatenate([function(slice(start, start + CHUNK)) for start in range(0, n, CHUNK)]) if n else np.zeros(0)


def _core_lobe(records) -> np.ndarray:
    """D′ at Δ = 0 for every ray: the far field's core (eq. (F13))."""
    from burnish.conformance.farfield import d_far_field_mixture

    def part(s):
        n = len(records["h"][s])
        return d_far_field_mixture(records["h"][s], np.ones(n), np.zeros((n, 2)), np.zeros((n, 3)),
                                   records["distribution"], records["params"][s], records["rotation"][s],
                                   records["deformation"], records["energy_conserving"])

    return _chunked(part, len(records["h"]))


def shift_image(records: Records, statistics=None) -> np.ndarray:
    """The footprint's own Δ through the far field's warp: a flat ray (|Δ| ≤ FLAT_DELTA) as the core at
    Δ = 0, every other ray as the lobe at U(h; μ) − (Δ − μ), μ the pixel's rest mean, scaled by the
    mass ratio m of eq. (F15). The far field replaces these Δ by its Gaussian lines of the same μ and Σ,
    so this image differs from the far field's by the model of Δ's distribution alone, and from the
    truth by the far field's shift and (F15) (its eq. (F9) approximation of the warp) and the core's
    move to Δ = 0."""
    from burnish.conformance.farfield import FLAT_DELTA, warp_mass_ratio
    from burnish.conformance.model.warp import unwarp

    core, mu, sigma, _ = statistics if statistics is not None else footprint_statistics(records)
    pixel, h, delta = records["pixel"], records["h"], records["delta"]
    flat = np.sum(delta * delta, axis=-1) <= FLAT_DELTA * FLAT_DELTA
    centre = mu[pixel]
    q = unwarp(h, centre, records["deformation"]) - (delta - centre)
    mass = warp_mass_ratio(centre, sigma[pixel], records["deformation"], records["energy_conserving"])
    rest = _lobe(records, q) * mass
    return pixel_means(records, records["factor"] * np.where(flat, _core_lobe(records), rest)[:, None])


def sampled_model_image(records: Records, shape=None, statistics=None, draws: int = 4,
                        seed: int = 20261218) -> np.ndarray:
    """Δ drawn from the far field's model of each footprint (eq. (F12)–(F14): Δ = 0 with probability c,
    else the line N(μ, Σ_line) or, with probability w, the halo N(μ, Σ_halo); ``shape`` = (w, β),
    default the model's; clamped to |Δ| ≤ 0.99 as eq. (22)), ``draws`` per
    ray, through the exact warp D(T⁻¹(h; Δ)). This image differs from the truth by the model of Δ's
    distribution alone (and Monte Carlo noise), and from the far field's by its approximation of the
    warp."""
    from burnish.conformance.farfield import HALO_WEIGHT, LINE_NARROWING, halo_split
    from burnish.conformance.model.warp import d_deformed

    core, mu, sigma, _ = statistics if statistics is not None else footprint_statistics(records)
    pixel, h = records["pixel"], records["h"]
    rng = np.random.default_rng(seed)
    weight, narrowing = shape if shape is not None else (HALO_WEIGHT, LINE_NARROWING)
    line, halo = halo_split(sigma, weight, narrowing)
    total = np.zeros(len(h))
    for _ in range(draws):
        cov = np.where((rng.random(len(h)) < weight)[:, None], halo[pixel], line[pixel])
        a, b, c = cov[:, 0], cov[:, 1], cov[:, 2]
        l11 = np.sqrt(np.maximum(a, 0.0))
        l21 = np.where(l11 > 0.0, c / np.where(l11 > 0.0, l11, 1.0), 0.0)
        l22 = np.sqrt(np.maximum(b - l21 * l21, 0.0))
        z = rng.standard_normal((len(h), 2))
        delta = mu[pixel] + np.stack((l11 * z[:, 0], l21 * z[:, 0] + l22 * z[:, 1]), axis=-1)
        length = np.sqrt(np.sum(delta * delta, axis=-1))
        delta = delta * np.minimum(1.0, 0.99 / np.maximum(length, 1e-300))[:, None]
        delta = np.where((rng.random(len(h)) < core[pixel])[:, None], 0.0, delta)
        # The rotation θ is _lobe's: d_deformed turns by 0.
        total += d_deformed(h, delta, lambda p: _lobe(records, p), records["deformation"], 0.0,
                            records["energy_conserving"])
    return pixel_means(records, records["factor"] * (total / draws)[:, None])


def partition_image(records: Records, sectors: int, bands: int, axis: float = 0.0) -> np.ndarray:
    """The rest split into ``sectors`` equal sectors of Δ's direction, the first starting ``axis``
    radians from T (two sectors: the half-planes on either side of that axis), × ``bands`` radial bands
    (edges at the quantiles k/bands of the records' rest |Δ|), each part a widened lobe (eq. (F9), (F15)) with its
    own exact mean and covariance over the pixel's rays, weighted by its share; flat rays are the core
    of eq. (F13). 1 × 1 is the far field with one rest lobe (β = 0); more parts give a finer Gaussian
    mixture of the same rays, which tends to the exact expectation."""
    from burnish.conformance.farfield import FLAT_DELTA, covariance, d_far_field_mixture

    if sectors < 1 or bands < 1:
        raise ValueError(f"a partition needs at least one sector and one band, got {sectors} × {bands}")
    pixel, h, delta = records["pixel"], records["h"], records["delta"]
    width, height = records.size
    n = width * height
    radius = np.sqrt(np.sum(delta * delta, axis=-1))
    flat = radius <= FLAT_DELTA
    edges = np.quantile(radius[~flat], np.arange(1, bands) / bands) if np.any(~flat) else np.zeros(bands - 1)
    angle = (np.arctan2(delta[:, 1], delta[:, 0]) - axis) % (2.0 * np.pi)
    sector = np.minimum((angle / (2.0 * np.pi) * sectors).astype(int), sectors - 1)
    label = sector * bands + np.searchsorted(edges, radius)
    label = np.where(flat, -1, label)
    count = np.maximum(np.bincount(pixel, minlength=n).astype(np.float64), 1.0)
    value = (np.bincount(pixel, flat.astype(np.float64), n) / count)[pixel] * _core_lobe(records)
    x, y = delta[:, 0], delta[:, 1]
    for part in range(sectors * bands):
        inside = (label == part).astype(np.float64)
        mass = np.bincount(pixel, inside, n)
        if not np.any(mass > 0.0):
            continue
        safe = np.where(mass > 0.0, mass, 1.0)
        first = np.stack([np.bincount(pixel, inside * c, n) / safe for c in (x, y)], axis=-1)
        second = np.stack([np.bincount(pixel, inside * c, n) / safe for c in (x * x, y * y, x * y)], axis=-1)
        sigma = covariance(first, second)
        lobe = _chunked(lambda s: d_far_field_mixture(
            h[s], np.zeros(len(h[s])), first[pixel[s]], sigma[pixel[s]], records["distribution"], records["params"][s],
            records["rotation"][s], records["deformation"], records["energy_conserving"], narrowing=0.0), len(h))
        value += (mass / count)[pixel] * lobe
    return pixel_means(records, records["factor"] * value[:, None])


def shuffled_image(records: Records, seed: int = 20261218) -> np.ndarray:
    """The truth with each ray's Δ exchanged for another ray's of the same pixel (a random permutation per
    pixel) through the exact warp: the footprint's distribution of Δ is kept and its pairing with h is
    not, which is all a far field (statistics of the footprint, not of the ray) can reproduce."""
    from burnish.conformance.model.warp import d_deformed

    pixel = records["pixel"]
    order = np.argsort(pixel, kind="stable")
    shuffled = np.lexsort((np.random.default_rng(seed).random(len(pixel)), pixel))
    source = np.empty(len(pixel), dtype=np.int64)
    source[order] = shuffled
    value = d_deformed(records["h"], records["delta"][source], lambda p: _lobe(records, p), records["deformation"],
                       0.0, records["energy_conserving"])
    return pixel_means(records, records["factor"] * value[:, None])


def _parts_label(sectors: int, bands: int) -> str:
    return f"{sectors * bands} part{'s' if sectors * bands > 1 else ''} ({sectors} × {bands})"


def subset(records: Records, pixels) -> Records:
    """The records of the rays of ``pixels`` (flat indices) only; the truth image is kept whole."""
    keep = np.isin(records["pixel"], np.asarray(pixels))
    return Records({k: (v[keep] if isinstance(v, np.ndarray) and k != "truth" else v) for k, v in records.items()})

def _cached_record(out: Path, label: str, scene, camera, size: int, rays: int, lights: int | None = None) -> Records:
    """``record`` through a cache in ``out``; ``lights``: the studio stand-in's light count (part of the key)."""
    from burnish.conformance.reference.render import code_hash

    from .minification import _asset_digest

    fields = {"code": code_hash(), "asset": _asset_digest(), "size": size, "rays": rays,
              "camera": np.round(np.asarray(camera.world), 12).tolist(), "yfov": camera.yfov}
    if lights is not None:
        fields["environment_lights"] = lights
    key = json.dumps(fields, sort_keys=True)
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


def _halo_label(shape) -> str:
    return f"far field w {shape[0]:g} β {shape[1]:g}"


def _models(halos, line_shares):
    """(label, model, shape) of the mean Δ, each far field (w, β) and each of the two lines β."""
    return ([("mean Δ", "mean-delta", None)] + [(_halo_label(s), "far-field", s) for s in halos]
            + [(f"two lines β {b:g}", "two-lines", b) for b in line_shares])


def studio_stand_in(lights: int):
    """The ladder under ``lights`` directional lights that stand in for the studio map
    (:func:`environment_lights`), the map itself removed: every (ray, light) pair is linear in D′."""
    from . import minification as M

    scene = M.load_scene("studio")
    scene.lights = environment_lights(scene.environment, lights)
    scene.environment = None
    return scene


def study_levels(levels, size: int, rays: int | None, halos, line_shares, mass_ratio: bool, out: Path,
                 partitions=(), axis: float = 0.0, lights: int | None = None) -> list[dict]:
    """FLIP and relative L1 of each model at each level of the ladder, and shares of mean Δ's; under its
    punctual light, or with ``lights`` under that many lights standing in for the studio map
    (:func:`studio_stand_in`); ``partitions`` (sectors, bands) add :func:`partition_image` rows."""
    from . import minification as M

    scene = M.load_scene("punctual") if lights is None else studio_stand_in(lights)
    prefix = "level" if lights is None else f"studio{lights}-level"
    rows = []
    for level in levels:
        camera = M.level_camera(scene, level, size)
        n = rays or M.supersample(level, M.FULL)
        pairs = size * size * n * n * (lights or 1)
        if pairs > MAX_PAIRS:
            raise ValueError(f"level {level}: {size}² pixels × {n}² rays × {lights or 1} lights is {pairs:,} "
                             f"records, over {MAX_PAIRS:,}: give a smaller --size, --rays or --studio-lights")
        records = _cached_record(out, f"{prefix}{level}", scene, camera, size, n, lights)
        statistics = footprint_statistics(records)
        errors = {}
        for label, model, shape in _models(halos, line_shares):
            image = model_image(records, model, shape, mass_ratio, statistics)
            errors[label] = M.image_errors(records["truth"], image)
        for sectors, bands in partitions:
            image = partition_image(records, sectors, bands, axis)
            errors[_parts_label(sectors, bands)] = M.image_errors(records["truth"], image)
        base = errors["mean Δ"]
        rows.append({"level": level, "texels_per_pixel": 2 ** level, "rays": n, "size": size, "errors": errors,
                     "shares": {k: {"flip": e["flip"] / base["flip"], "rel_l1": e["rel_l1"] / base["rel_l1"]}
                                for k, e in errors.items()}})
    return rows


def _box_errors(regions, truth, image, only=None) -> list[dict]:
    """Each region's box mean against the truth's, and whether it is outside the region's relative budget
    (error None for the regions not in ``only``, when given)."""
    boxes = []
    for index, region in enumerate(regions):
        x0, y0, x1, y1 = region["box"]
        if only is not None and index not in only:
            boxes.append({"box": region["box"], "error": None, "outside": None})
            continue
        error = image[y0:y1, x0:x1].mean() / truth[y0:y1, x0:x1].mean() - 1.0
        boxes.append({"box": region["box"], "error": float(error), "outside": bool(abs(error) > region["mean"]["rel"])})
    return boxes


def _distance_records(out: Path):
    """The punctual distance case and its records (its camera, size and ray count; cached in ``out``)."""
    from burnish.conformance.runner.distance import load_distance_cases

    from . import minification as M

    case = next(c for c in load_distance_cases() if c.id == DISTANCE_CASE)
    scene = M.load_scene("punctual")
    width, height = case.size
    if width != height:
        raise ValueError(f"{case.id}: the study renders square images, the case is {width} × {height}")
    camera = scene.cameras[case.data["camera"]]
    return case, _cached_record(out, case.id, scene, camera, width, case.data["footprint"]["referenceSupersample"])


def study_distance(halos, line_shares, mass_ratio: bool, out: Path) -> dict:
    """Box means of each model on the punctual distance case against the case's budget."""
    case, records = _distance_records(out)
    statistics = footprint_statistics(records)
    truth = records["truth"]
    result = {"case": case.id, "models": {}}
    for label, model, shape in _models(halos, line_shares)[1:]:
        image = model_image(records, model, shape, mass_ratio, statistics)
        result["models"][label] = _box_errors(case.tolerance["regions"], truth, image)
    return result


def decomposition(records: Records, regions, shape, partitions, axis: float = 0.0) -> dict:
    """Where the far field's error on ``records`` comes from, box by box (``regions``: a case's
    tolerance regions, each with a ``box`` and a ``mean.rel`` budget): the far field's box means; with
    each ray's Δ exchanged within its pixel (:func:`shuffled_image`); with the footprint's own Δ through
    the far field's warp (:func:`shift_image`); with Δ drawn from its
    model through the exact warp (:func:`sampled_model_image`); and, on the boxes the far field fails
    only, with the rest partitioned into finer Gaussian mixtures (:func:`partition_image`,
    ``partitions`` a list of (sectors, bands)); ``shape`` = (w, β) of the far field's eq. (F14).
    Returns {"models": {label: boxes}}, a box's error None where it was not judged."""
    statistics = footprint_statistics(records)
    truth = records["truth"]
    far = _halo_label(shape)
    models = {far: model_image(records, "far-field", shape, statistics=statistics),
              "own Δ, shuffled in its pixel": shuffled_image(records),
              "own Δ, far field's warp": shift_image(records, statistics),
              "model Δ, exact warp": sampled_model_image(records, shape, statistics)}
    result = {"models": {k: _box_errors(regions, truth, v) for k, v in models.items()}}
    failing = {i for i, b in enumerate(result["models"][far]) if b["outside"]}
    if failing and partitions:
        width, _ = records.size
        pixels = [y * width + x for i in sorted(failing) for x0, y0, x1, y1 in [regions[i]["box"]]
                  for y in range(y0, y1) for x in range(x0, x1)]
        part = subset(records, pixels)
        for sectors, bands in partitions:
            result["models"][f"{_parts_label(sectors, bands)}, its failing boxes"] = _box_errors(
                regions, truth, partition_image(part, sectors, bands, axis), only=failing)
    return result


def study_decomposition(shape, partitions, out: Path, axis: float = 0.0) -> dict:
    """:func:`decomposition` on the punctual distance case (its records cached in ``out``)."""
    case, records = _distance_records(out)
    return {"case": case.id, **decomposition(records, case.tolerance["regions"], shape, partitions, axis)}


def _print_levels(rows, scene: str = "punctual") -> None:
    labels = list(rows[0]["errors"])
    print(f"footprint models on the reference's own rays (the ladder, {scene}): FLIP / relative L1, "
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
        judged = [b for b in boxes if b["error"] is not None]
        outside = sum(b["outside"] for b in judged)
        print(f"  {label}: {outside} of {len(judged)} outside, "
              f"{100 * min(b['error'] for b in judged):+.0f} % … {100 * max(b['error'] for b in judged):+.0f} %")
        for r in range(side):
            print("    " + " ".join("     · " if b["error"] is None else
                                    f"{100 * b['error']:+5.0f}{'*' if b['outside'] else ' '}"
                                    for b in boxes[r * side:(r + 1) * side]))


def _floats(text: str) -> list[float]:
    if text == "none":
        return []
    try:
        values = [float(x) for x in text.split(",") if x.strip()]
    except ValueError as error:
        raise argparse.ArgumentTypeError(f"not a comma-separated list of numbers: {text!r}") from error
    if not values or any(not 0.0 <= v <= 1.0 for v in values):
        raise argparse.ArgumentTypeError(f"line shares are numbers in [0, 1], got {text!r}")
    return values


def parse_halos(text: str) -> list[tuple[float, float]]:
    """``W:B,…`` (an argparse type): the (w, β) of eq. (F14), 0 < w < 1 and 0 ≤ β ≤ 1."""
    try:
        values = [tuple(float(v) for v in x.split(":")) for x in text.split(",") if x.strip()]
    except ValueError as error:
        raise argparse.ArgumentTypeError(f"not a comma-separated list of W:B: {text!r}") from error
    if not values or any(len(v) != 2 or not 0.0 < v[0] < 1.0 or not 0.0 <= v[1] <= 1.0 for v in values):
        raise argparse.ArgumentTypeError(f"halos are W:B with 0 < W < 1 and 0 ≤ B ≤ 1, got {text!r}")
    return values


def _partitions(text: str) -> list[tuple[int, int]]:
    if text == "none":
        return []
    try:
        values = [tuple(int(v) for v in x.lower().split("x")) for x in text.split(",") if x.strip()]
    except ValueError as error:
        raise argparse.ArgumentTypeError(f"not a comma-separated list of SECTORSxBANDS: {text!r}") from error
    if any(len(v) != 2 or not 1 <= v[0] <= 64 or not 1 <= v[1] <= 8 for v in values):
        raise argparse.ArgumentTypeError(f"partitions are SECTORSxBANDS, 1–64 sectors and 1–8 bands, got {text!r}")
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
    from burnish.conformance.farfield import HALO_WEIGHT, LINE_NARROWING

    parser = argparse.ArgumentParser(
        prog="python -m burnish.viewer.tradeoff.footprint_models", description=__doc__.split("\n\n")[0],
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--levels", type=_levels, default=[3, 4, 5], metavar="A,B",
                        help="ladder levels (2^level texels per pixel; default 3,4,5; 'none' for --distance alone)")
    parser.add_argument("--size", type=int, default=None,
                        help="image side in pixels (default 48, the study's; 12 with --studio-lights)")
    parser.add_argument("--studio-lights", type=int, default=None, metavar="N",
                        help="score the levels under N directional lights standing in for the studio map (its own "
                             "importance sampling, N a perfect square, e.g. 1024), not the punctual light; the "
                             "records are per (ray, light): at the default 12² and 1024 lights level 3 with three "
                             "partitions took 14 minutes and 17 GB; larger levels need a smaller --size or "
                             "fewer lights")
    parser.add_argument("--rays", type=int, default=None, metavar="N",
                        help="N × N rays per pixel (default: the study's, 2·max(8, texels per pixel))")
    parser.add_argument("--halo", type=parse_halos, default=[(HALO_WEIGHT, 0.0), (HALO_WEIGHT, LINE_NARROWING)],
                        metavar="W:B,…",
                        help="the far field's line and halo, weight W and narrowing B of eq. (F14) (B = 0: one rest "
                             f"lobe; default {HALO_WEIGHT:g}:0,{HALO_WEIGHT:g}:{LINE_NARROWING:g}, the model's last; "
                             "--decompose takes the last)")
    parser.add_argument("--line-share", type=_floats, default=[0.3], metavar="B,C",
                        help="the rest as an earlier eq. (F14)'s two lines at these β, to compare (default 0.3; "
                             "'none')")
    parser.add_argument("--no-mass-ratio", action="store_true", help="the far field without eq. (F15)")
    parser.add_argument("--distance", action="store_true", help=f"also judge {DISTANCE_CASE} by its box means")
    parser.add_argument("--decompose", type=_partitions, nargs="?", const=DEFAULT_PARTITIONS, default=None,
                        metavar="SxB,…",
                        help=f"split the far field's error on {DISTANCE_CASE} into its warp and its model of Δ, and "
                             "score finer Gaussian mixtures (S sectors × B bands of Δ) on the boxes it fails "
                             f"(default {','.join(f'{a}x{b}' for a, b in DEFAULT_PARTITIONS)}; 'none': no partitions)")
    parser.add_argument("--partitions", type=_partitions, default=[], metavar="SxB,…",
                        help="score these Gaussian mixtures of the rest (S sectors × B bands of Δ, as --decompose) "
                             "on every level too")
    parser.add_argument("--partition-axis", type=float, default=0.0, metavar="DEG",
                        help="where the partitions' first sector starts, degrees from T (default 0; two sectors "
                             "are the half-planes on either side of this axis)")
    parser.add_argument("--out", type=Path, default=Path("out/footprint-models"), metavar="DIR",
                        help="records cache and footprint-models.json (default out/footprint-models)")
    args = parser.parse_args(argv)
    if args.size is None:
        args.size = 48 if args.studio_lights is None else 12
    if not 4 <= args.size <= 256:
        parser.error(f"--size must be from 4 to 256, got {args.size}")
    if args.studio_lights is not None:
        side = int(round(math.sqrt(max(args.studio_lights, 0))))
        if not 1 <= args.studio_lights <= 4096 or side * side != args.studio_lights:
            parser.error(f"--studio-lights must be a perfect square from 1 to 4096, got {args.studio_lights}")
        if args.distance or args.decompose is not None:
            parser.error("--distance and --decompose judge the punctual distance case: not with --studio-lights")
    if args.rays is not None and not 1 <= args.rays <= 128:
        parser.error(f"--rays must be from 1 to 128, got {args.rays}")
    if not args.levels and not args.distance and args.decompose is None:
        parser.error("nothing to do: give --levels, --distance or --decompose")
    if not math.isfinite(args.partition_axis):
        parser.error(f"--partition-axis must be a finite angle, got {args.partition_axis}")
    mass_ratio = not args.no_mass_ratio
    report = {"halos": args.halo, "line_shares": args.line_share, "mass_ratio": mass_ratio}
    if args.decompose is not None or args.partitions:
        report["partition_axis_degrees"] = args.partition_axis
    if args.studio_lights is not None:
        report["studio_lights"] = args.studio_lights
    if args.levels:
        try:
            report["levels"] = study_levels(args.levels, args.size, args.rays, args.halo, args.line_share, mass_ratio,
                                            args.out, args.partitions, math.radians(args.partition_axis),
                                            args.studio_lights)
        except ValueError as error:
            parser.error(str(error))
        _print_levels(report["levels"], "punctual" if args.studio_lights is None else
                      f"studio as {args.studio_lights} lights")
    if args.distance:
        report["distance"] = study_distance(args.halo, args.line_share, mass_ratio, args.out)
        _print_distance(report["distance"])
    if args.decompose is not None:
        report["decomposition"] = study_decomposition(args.halo[-1], args.decompose, args.out,
                                                      math.radians(args.partition_axis))
        _print_distance(report["decomposition"])
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "footprint-models.json").write_text(json.dumps(report, indent=1))
    print(f"report: {args.out / 'footprint-models.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
