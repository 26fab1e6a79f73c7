"""Measurement of ``burnish bench tradeoff``: converged references from the CPU reference
renderer (two seeds), the errors (mean FLIP, relative L1 and energy over the lobe), the
interleaved frame times and the Pareto front of one scene.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import statistics
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .scenes import (NOISE_RATIO, REFERENCE_SEEDS, REFERENCE_SPP, LOBE_THRESHOLD, LUMINANCE, Prepared,
                     TradeoffScene, is_default, is_old_default, prepare, settings_for)


# --- references ----------------------------------------------------------------------------------

def reference_images(case, prepared: Prepared, spp: int, cache: Path, label: str, workers: int, progress: bool):
    """(seed A image, seed B image, coverage) of the CPU reference renderer, cached on disk."""
    from burnish.conformance.reference import render
    from burnish.conformance.reference.render import code_hash

    seeds = REFERENCE_SEEDS if prepared.environment else REFERENCE_SEEDS[:1]
    key = json.dumps({"code": code_hash(), "case": case.parameters_digest(), "label": label,
                      "size": prepared.size, "ss": prepared.supersample, "seeds": seeds}, sort_keys=True)
    digest = hashlib.sha256(key.encode()).hexdigest()[:16]
    path = cache / f"{case.id}-{label}-{digest}-{spp}spp.npz"
    # A cached render with at least as many samples serves too (it is only more converged).
    cached = sorted(((int(f.stem.rsplit("-", 1)[1][:-3]), f) for f in cache.glob(f"{case.id}-{label}-{digest}-*spp.npz")
                     if int(f.stem.rsplit("-", 1)[1][:-3]) >= spp), reverse=True) if cache.is_dir() else []
    if cached:
        data = np.load(cached[0][1])
        return data["a"], data["b"], data["coverage"], float(data["seconds"])
    images, coverage, seconds = [], None, 0.0
    for seed in seeds:
        result = render(prepared.scene, camera=prepared.scene.cameras[prepared.camera], size=prepared.size,
                        supersample=prepared.supersample, env_samples=spp, seed=seed, technique="mdf",
                        workers=workers, progress=progress)
        images.append(result.radiance)
        coverage = result.coverage
        seconds += float(result.metadata.get("wall_time_s", 0.0))
    if len(images) == 1:
        images.append(images[0])
    cache.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    np.savez_compressed(tmp, a=images[0], b=images[1], coverage=coverage, seconds=seconds)
    os.replace(tmp, path)
    return images[0], images[1], coverage, seconds


# --- metrics -------------------------------------------------------------------------------------

def lobe_mask(reference: np.ndarray, coverage: np.ndarray) -> np.ndarray:
    """Interior pixels whose reference luminance is above LOBE_THRESHOLD of the bright end."""
    from burnish.conformance.runner.compare import INTERIOR

    y = reference[..., :3] @ LUMINANCE
    interior = coverage == INTERIOR
    if not interior.any():
        interior = coverage > 0
    bright = float(np.percentile(y[interior], 99.0)) if interior.any() else 0.0
    return interior & (y > LOBE_THRESHOLD * bright)


def errors(reference: np.ndarray, candidate: np.ndarray, mask: np.ndarray) -> dict:
    """Mean FLIP (whole image), relative L1 and energy error over ``mask`` (see the module doc)."""
    from burnish.conformance.runner.compare import flip_map

    _, mean_flip = flip_map(reference.astype(np.float32), candidate.astype(np.float32))
    r = reference[..., :3][mask].astype(np.float64)
    c = candidate[..., :3][mask].astype(np.float64)
    total = float(r.sum())
    if not total > 0.0:
        return {"flip": mean_flip, "rel_l1": float("nan"), "energy": float("nan")}
    return {"flip": mean_flip, "rel_l1": float(np.abs(c - r).sum() / total), "energy": float((c.sum() - total) / total)}


def noise_corrected(a: np.ndarray, b: np.ndarray, candidate: np.ndarray, mask: np.ndarray) -> dict:
    """The candidate's relative RMS error over ``mask`` with the reference's own noise removed.

    With the reference R = (A + B)/2 of two independent seeds and μ its expectation,
    E[(C − R)²] = (C − μ)² + Var R per pixel and channel, and E[((A − B)/2)²] = Var R, so
    S = Σ (C − R)² − Σ ((A − B)/2)² estimates Σ (C − μ)² without bias (C is the viewer's image,
    independent of the reference's seeds). Its standard error σ_S comes from the spread of the
    per-pixel terms (pixels independent). Returned:

    - ``rel_rmse``: √(max(S, 0) / Σ R²), the candidate's error against the reference's expectation;
    - ``rel_rmse_floor``: √(4 σ_S / Σ R²), the smallest error that the reference resolves with its
      noise under a quarter of it (S ≥ 4 σ_S, in squared units);
    - ``resolved``: S ≥ 4 σ_S; where False, the error is reported only as "below the floor".
    """
    r = 0.5 * (a[..., :3] + b[..., :3])[mask].astype(np.float64)
    c = candidate[..., :3][mask].astype(np.float64)
    half = 0.5 * (a[..., :3] - b[..., :3])[mask].astype(np.float64)
    terms = ((c - r) ** 2 - half ** 2).sum(axis=-1)          # one per pixel
    scale = float((r ** 2).sum())
    if terms.size < 2 or not scale > 0.0:
        return {"rel_rmse": float("nan"), "rel_rmse_floor": float("nan"), "resolved": False}
    total = float(terms.sum())
    if not np.any(half):   # a deterministic reference (punctual scene: one seed): nothing to remove
        return {"rel_rmse": math.sqrt(max(total, 0.0) / scale), "rel_rmse_floor": 0.0, "resolved": True}
    sigma = float(np.sqrt(terms.size * terms.var(ddof=1)))
    return {"rel_rmse": math.sqrt(max(total, 0.0) / scale), "rel_rmse_floor": math.sqrt(4.0 * sigma / scale),
            "resolved": bool(total >= 4.0 * sigma)}


def pareto_front(points: list[tuple[float, float]]) -> list[int]:
    """Indices of the points no other point beats in both time and error (lower is better),
    in order of increasing time."""
    order = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))
    front, best = [], math.inf
    for i in order:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front


# --- the measurement ------------------------------------------------------------------------------

@dataclass
class SceneResult:
    name: str
    case: str
    description: str
    size: tuple
    supersample: int
    environment: bool
    reference_spp: int
    reference_seconds: float
    reference_noise: dict
    rows: list = field(default_factory=list)   # dicts: key, axis, label, default, times, errors
    front: list = field(default_factory=list)  # keys on the Pareto front (frame time, mean FLIP)
    noise_ok: bool = True
    below_floor: dict = field(default_factory=dict)  # metric → keys of rows within the noise floor


def _process_cpu() -> float:
    """CPU seconds of this process, all threads (llvmpipe's rasterizer threads included): on a
    machine shared with other jobs the wall clock of a frame grows with the load, its CPU time
    much less, so the report gives both."""
    import resource

    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def _percentile(values, q):
    return float(np.percentile(np.asarray(values, np.float64), q))


def measure_scene(spec: TradeoffScene, quick: bool, rounds: int, cache: Path, workers: int,
                  progress: bool, log=print) -> SceneResult:
    from burnish.conformance.runner.cases import CASES_DIR, load_case

    from ..camera import choose_view
    from ..renderer import Renderer, RenderSettings, headless_context

    case = load_case(CASES_DIR / f"{spec.case}.json")
    base_prepared = prepare(case, quick)
    spp = REFERENCE_SPP["quick" if quick else "full"] if base_prepared.environment else 1
    settings = settings_for(base_prepared.scene, base_prepared.environment, quick)
    ctx = headless_context()
    width, height = base_prepared.size
    base = RenderSettings(width, height, supersample=base_prepared.supersample, conformance_sampling=True,
                          use_environment=base_prepared.environment, background=True)

    # One scene (and reference) per distribution variant.
    variants: dict[str | None, tuple] = {}
    noise_flip: dict[str | None, float] = {}
    for distribution in sorted({s.distribution for s in settings}, key=lambda d: d or ""):
        prepared = base_prepared if distribution is None else prepare(case, quick, distribution)
        label = distribution or "normative"
        log(f"  reference {spec.name} [{label}]: {prepared.size[0]}x{prepared.size[1]}, "
            f"{prepared.supersample}x{prepared.supersample} rays, {spp} spp x "
            f"{2 if prepared.environment else 1} seeds")
        a, b, coverage, seconds = reference_images(case, prepared, spp, cache, label, workers, progress)
        reference = 0.5 * (a + b)
        renderer = Renderer(ctx, prepared.scene)
        view = choose_view(prepared.scene, width / height, prepared.camera)
        variants[distribution] = (renderer, view, reference, a, coverage, seconds, b)
        noise_flip[distribution] = (errors(reference, a, lobe_mask(reference, coverage))["flip"]
                                    if prepared.environment else 0.0)

    # Reference noise: seed A against the two seeds' mean, whose difference (A − B)/2 has the
    # spread of the mean's own error.
    _, _, reference, a, coverage, ref_seconds, _ = variants[None]
    mask = lobe_mask(reference, coverage)
    noise = errors(reference, a, mask) if base_prepared.environment else {"flip": 0.0, "rel_l1": 0.0, "energy": 0.0}
    result = SceneResult(spec.name, spec.case, spec.description, (width, height), base_prepared.supersample,
                         base_prepared.environment, spp, ref_seconds, noise)

    # Images (untimed) and errors.
    for setting in settings:
        renderer, view, ref, _, cov, _, _ = variants[setting.distribution]
        image = renderer.render(view, setting.settings(base))[..., :3].astype(np.float64)
        if not np.all(np.isfinite(image)):
            raise RuntimeError(f"{spec.name} {setting.key}: the viewer produced NaN or Inf")
        variant_mask = lobe_mask(ref, cov)
        e = errors(ref, image, variant_mask)
        # FLIP cannot be corrected for the reference's noise: below 1/NOISE_RATIO × the noise's own
        # FLIP it is reported as "within the noise floor", not as a number (report, cli).
        flip_floor = noise_flip[setting.distribution] / NOISE_RATIO
        e.update(noise_corrected(variants[setting.distribution][3], variants[setting.distribution][6], image,
                                 variant_mask), flip_resolved=bool(e["flip"] >= flip_floor), flip_floor=flip_floor)
        result.rows.append({"key": setting.key, "axis": setting.axis, "label": setting.label,
                            "default": is_default(setting), "old_default": is_old_default(setting),
                            "render": dict(setting.render),
                            "distribution": setting.distribution, "times_ms": [], "cpu_ms": [], **e})
        log(f"    {setting.label:<22} FLIP {e['flip']:.4f}  rel L1 {e['rel_l1']:.4f}  energy {e['energy']:+.4f}")

    # Interleaved timing: round 0 warms up (compiles and JITs every program).
    for round_ in range(rounds + 1):
        for row, setting in zip(result.rows, settings):
            renderer, view = variants[setting.distribution][:2]
            start, cpu_start = time.perf_counter(), _process_cpu()
            renderer.draw(view, setting.settings(base))
            ctx.finish()
            elapsed = 1e3 * (time.perf_counter() - start)
            if round_ > 0:
                row["times_ms"].append(elapsed)
                row["cpu_ms"].append(1e3 * (_process_cpu() - cpu_start))
    for row in result.rows:
        t = row["times_ms"]
        row.update(time_ms=statistics.median(t), time_p25=_percentile(t, 25), time_p75=_percentile(t, 75),
                   cpu_median_ms=statistics.median(row["cpu_ms"]))
    for renderer, *_ in variants.values():
        renderer.release()

    # The front compares ways of rendering the same material: re-materialled rows stay off it.
    same = [r for r in result.rows if r["distribution"] is None]
    result.front = [same[i]["key"] for i in pareto_front([(r["time_ms"], r["flip"]) for r in same])]
    if base_prepared.environment:
        # Only resolved errors are reported as numbers (report, cli): the check holds for those
        # by construction; noise_ok says whether every setting's FLIP was resolved.
        smallest = {m: min(abs(r[m]) for r in result.rows) for m in ("flip", "rel_l1")}
        result.noise_ok = all(r["flip_resolved"] for r in result.rows)
        noise["smallest_error"] = smallest
        result.below_floor = {"flip": [r["key"] for r in result.rows if not r["flip_resolved"]],
                              "rel_rmse": [r["key"] for r in result.rows if not r["resolved"]]}
    return result


def machine_description(ctx) -> dict:
    import platform

    return {"gl_renderer": ctx.info["GL_RENDERER"], "gl_version": ctx.info["GL_VERSION"],
            "cpu_count": os.cpu_count(), "lp_num_threads": os.environ.get("LP_NUM_THREADS", "unset"),
            "platform": platform.platform(), "python": platform.python_version()}
