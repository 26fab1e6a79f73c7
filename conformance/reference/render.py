"""The CPU reference renderer: ``render(scene, ...) -> ReferenceImage``.

Per pixel, N × N sub-pixel rays (the fixed stratum centres of
:func:`~.camera.subpixel_offsets`); per hit, emission + punctual lights + occlusion × the
environment's Monte Carlo estimate (:mod:`.shading`); per missed ray, the environment seen
directly (exact, no Monte Carlo) or black. The pixel is the mean over its sub-pixel rays.

Determinism: the image is cut into square tiles (:data:`TILE` pixels a side, smaller when the
sample count is so high that a tile's random numbers would pass :data:`TILE_SAMPLES`); tile k
draws all its random numbers up front from ``SeedSequence(seed, spawn_key=(k,))`` (the digital
shifts of :func:`.sequences.replicated_uniforms`), one block per sub-pixel ray, before any
grouping by material. The result depends on the seed, the
options and the scene only, never on the number of workers or on the order tiles finish.

Adaptive samples (``refine``): after that first pass, a caller's rule may give pixels a sample
scale s (a power of two up to :data:`MAX_REFINE_SCALE`). Every pixel with s > 1 is rendered again
from fresh random streams (``SeedSequence(seed, spawn_key=(REFINE_STREAM, s, k))`` for its k-th
chunk) with s times the samples per ray, and that render replaces the first pass's there. The
first pass only chooses the pixels, it is not averaged in, so a pixel chosen because its first
estimate happened to be noisy is not biased by it.

Outputs, per pixel
------------------
- ``radiance`` (H, W, 3) float64, linear.
- ``variance`` (H, W, 3) float64, the variance of the pixel's Monte Carlo estimate given the
  fixed sub-pixel pattern: Σ_j occlusion_j² · v_j over its N² sub-pixel rays, divided by N⁴
  (v_j the variance of ray j's estimate, from its independent replicates: :mod:`.sequences`);
  None when nothing is Monte Carlo (no environment).
- ``plain_variance`` (H, W, 3) float64, the same with v_j = s_j² / K (s_j² the sample variance
  of ray j's K samples): what a plain Monte Carlo estimator with independent samples and the same
  strategies would have at the nominal samples per pixel (``env_samples_per_pixel``; a refined
  pixel's, measured at s times those, is multiplied by s), the noise ``conform check`` allows a
  candidate; None without an environment.
- ``coverage`` (H, W) uint8: :data:`BACKGROUND` (no sub-pixel ray hit), :data:`INTERIOR` (all
  hit the same primitive, with geometric normals within :data:`CREASE_DEGREES` of each other)
  or :data:`EDGE` (anything else: a silhouette, two primitives, a crease such as a cube's edge).
"""

from __future__ import annotations

import hashlib
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from burnish.conformance.model.brdf import TECHNIQUES
from burnish.scene.model import Material as SceneMaterial

from .camera import generate_rays, subpixel_offsets
from .environment import EnvironmentMap
from .geometry import intersect, prepare_geometry
from .surface import interpolate
from .materials import PreparedMaterial, core_normal, material_inputs
from .sequences import samples_per_ray, replicated_uniforms, replicates_for
from .shading import STRATEGIES, environment_radiance, punctual_radiance, shading_frame, to_tangent

BACKGROUND, EDGE, INTERIOR = 0, 1, 2
#: Tile side in pixels: the unit of work for the workers and of the random streams.
TILE = 16
#: Most Monte Carlo samples per tile (its random numbers take 48 bytes a sample: 48 MiB here).
TILE_SAMPLES = 1 << 20
#: Sub-pixel geometric normals further apart than this make a pixel an edge (a crease): the
#: shading jumps inside the pixel, so the pixel's value depends on the sub-pixel pattern.
CREASE_DEGREES = 30.0
#: Shading points × Monte Carlo samples evaluated together; bounds the temporaries of one
#: batch to some tens of MB per worker.
BATCH_SAMPLES = 16384
#: Fewest Monte Carlo samples per sub-pixel ray: the variance needs two.
MIN_SAMPLES_PER_RAY = 2
#: Largest sample scale of the adaptive pass (``refine``): a pixel gets at most this many times
#: the nominal samples (σ falls by its square root, 8 × here).
MAX_REFINE_SCALE = 64
#: First spawn-key word of the adaptive pass's random streams; tile indices stay far below it.
REFINE_STREAM = 1 << 30


@dataclass
class ReferenceImage:
    radiance: np.ndarray
    variance: np.ndarray | None
    coverage: np.ndarray
    metadata: dict = field(default_factory=dict)
    plain_variance: np.ndarray | None = None


@dataclass
class _Job:
    geometry: object
    materials: dict
    lights: list
    environment: EnvironmentMap | None
    camera: object
    size: tuple
    offsets: np.ndarray
    samples: int            # Monte Carlo samples per sub-pixel ray (0: no environment)
    technique: str
    seed: int
    tile: int = TILE


_JOB: _Job | None = None    # the job of a worker process (set by its initializer)


def render(scene, *, camera=None, size=(64, 64), supersample=4, env_samples=64, seed=0, technique="mdf",
           workers=2, progress=False, refine=None) -> ReferenceImage:
    """Render a scene with the float64 reference renderer.

    Parameters
    ----------
    scene : burnish.scene.model.Scene (its ``environment`` lights it, if set)
    camera : burnish.scene.model.Camera, or None for the scene's first camera
    size : (W, H) in pixels
    supersample : N, for N × N sub-pixel rays per pixel
    env_samples : Monte Carlo samples per pixel for the environment, spread over the N² rays
        (rounded up to a multiple of N², at least 2 per ray, and per ray to a multiple of the
        replicates, :func:`.sequences.samples_per_ray`); ignored without an environment
    seed : int, the random streams' seed
    technique : "mdf" (the spec), "normal-map" (the paper's naive baseline) or "none" (no scratches)
    workers : processes to use (1: this process)
    progress : show a tqdm bar (on stderr)
    refine : None, or a function of the first pass's ReferenceImage returning (H, W) integer
        sample scales, each 1 or a power of two up to :data:`MAX_REFINE_SCALE` (see the module
        docstring); ignored without an environment

    Returns
    -------
    ReferenceImage
        ``metadata`` records the options, the sample counts, the camera, the environment,
        the wall time (``wall_time_s``) and a hash of the renderer's and the model's code.
    """
    started = time.perf_counter()
    width, height = (int(s) for s in size)
    if width < 1 or height < 1:
        raise ValueError(f"size must be at least 1 × 1 pixels, not {width} × {height}")
    if technique not in TECHNIQUES:
        raise ValueError(f"technique {technique!r} is not one of {TECHNIQUES}")
    if not (isinstance(workers, (int, np.integer)) and workers >= 1):
        raise ValueError(f"workers must be an integer ≥ 1, not {workers!r}")
    if camera is None:
        if not scene.cameras:
            raise ValueError("the scene has no camera; pass one (camera=...)")
        camera = scene.cameras[0]
    offsets = subpixel_offsets(supersample)
    rays_per_pixel = len(offsets)
    environment = EnvironmentMap(scene.environment) if scene.environment is not None else None
    samples = 0
    if environment is not None:
        if not (isinstance(env_samples, (int, np.integer)) and env_samples >= 1):
            raise ValueError(f"env_samples must be an integer ≥ 1, not {env_samples!r}")
        samples = samples_per_ray(max(MIN_SAMPLES_PER_RAY, -(-int(env_samples) // rays_per_pixel)))
    geometry = prepare_geometry(scene)
    materials = {None: PreparedMaterial(SceneMaterial(name="default"))}   # glTF's default material
    for index, material in enumerate(scene.materials):
        materials[index] = PreparedMaterial(material)
    job = _Job(geometry, materials, list(scene.lights), environment, camera, (width, height), offsets, samples,
               technique, int(seed))
    prepared = time.perf_counter()

    side = _tile_side(rays_per_pixel, samples)
    job.tile = side
    tiles = [(ty, tx) for ty in range(0, height, side) for tx in range(0, width, side)]
    radiance = np.zeros((height, width, 3))
    variance = np.zeros((height, width, 3))
    plain_variance = np.zeros((height, width, 3))
    coverage = np.zeros((height, width), np.uint8)
    bar = None
    if progress:
        from tqdm import tqdm

        # delay: renders shorter than a second show no bar; disable=None: only on a terminal.
        bar = tqdm(total=len(tiles), desc="reference", unit="tile", leave=False, delay=1.0, disable=None)
    try:
        for (ty, tx), (rad, var, plain, cov) in zip(tiles, _run(job, _render_tile, tiles, workers)):
            radiance[ty:ty + side, tx:tx + side] = rad
            variance[ty:ty + side, tx:tx + side] = var
            plain_variance[ty:ty + side, tx:tx + side] = plain
            coverage[ty:ty + side, tx:tx + side] = cov
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    refined = {}
    if refine is not None and samples:
        scale = _refine_scales(refine(ReferenceImage(radiance, variance, coverage, {}, plain_variance)),
                               (height, width))
        refined = _refine(job, scale, radiance, variance, plain_variance, workers, progress)
    finished = time.perf_counter()
    metadata = {
        "renderer": "burnish.conformance.reference",
        "code_sha256": code_hash(),
        "size": [width, height],
        "supersample": int(supersample),
        "rays_per_pixel": rays_per_pixel,
        "env_samples_per_ray": samples,
        "env_samples_per_pixel": samples * rays_per_pixel,
        "strategies": list(_strategies(job, True)) if samples else [],   # cosine only where metallic < 1
        "mis": "power heuristic, beta 2, one direction per strategy per sample" if samples else None,
        "sampler": (f"Sobol' (Joe & Kuo) points with random digital shifts, {replicates_for(samples)} independent "
                    f"replicates of {samples // replicates_for(samples)} per ray") if samples else None,
        "environment_peak": None if environment is None else round(environment.peak, 3),
        "seed": int(seed),
        "technique": technique,
        "workers": int(workers),
        "tiles": len(tiles),
        "tile_size": side,
        "triangles": geometry.triangle_count,
        "instances": len(geometry.instances),
        "lights": [light.type for light in scene.lights],
        "camera": _describe_camera(camera),
        "environment": None if environment is None else {
            "name": environment.name, "size": list(environment.size),
            "rotation": environment.rotation, "intensity": environment.intensity},
        "shadows": "none",
        "monte_carlo": bool(samples),
        "refined": refined or None,
        "prepare_s": round(prepared - started, 3),
        "wall_time_s": round(finished - started, 3),
        "source": scene.source,
        "warnings": _warnings(scene),
    }
    return ReferenceImage(radiance, variance if samples else None, coverage, metadata,
                          plain_variance if samples else None)


def _run(job, function, items, workers):
    """function(item) for each item, in order, with ``job`` as the worker's job (in processes
    forked from this one when workers > 1)."""
    if workers == 1 or len(items) == 1:
        global _JOB
        previous, _JOB = _JOB, job
        try:
            for item in items:
                yield function(item)
        finally:
            _JOB = previous
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    context = multiprocessing.get_context(method)
    with ProcessPoolExecutor(max_workers=min(workers, len(items)), mp_context=context,
                             initializer=_set_job, initargs=(job,)) as pool:
        yield from pool.map(function, items)


def _tile_side(rays_per_pixel, samples):
    """Tile side: :data:`TILE`, or less where a tile would hold more than :data:`TILE_SAMPLES` samples."""
    per_pixel = rays_per_pixel * max(samples, 1)
    return int(max(1, min(TILE, math.isqrt(max(1, TILE_SAMPLES // per_pixel)))))


def _set_job(job):
    global _JOB
    _JOB = job


def _strategies(job, any_diffuse):
    names = ["lobe"]
    if job.environment is not None and job.environment.worth_sampling:
        names.append("env")
    if any_diffuse:
        names.append("cosine")
    return tuple(names)


def _render_tile(tile):
    job = _JOB
    ty, tx = tile
    width, height = job.size
    side = job.tile
    th, tw = min(side, height - ty), min(side, width - tx)
    s = len(job.offsets)
    jj, ii = np.meshgrid(np.arange(ty, ty + th), np.arange(tx, tx + tw), indexing="ij")
    tile_index = (ty // side) * (-(-width // side)) + tx // side
    rad, pixel_var, pixel_plain, owner, normals = _render_pixels(job, ii.ravel(), jj.ravel(), (tile_index,))
    return (rad.reshape(th, tw, 3), pixel_var.reshape(th, tw, 3), pixel_plain.reshape(th, tw, 3),
            _coverage(owner.reshape(th, tw, s), normals.reshape(th, tw, s, 3)))


def _render_pixels(job, ii, jj, spawn_key):
    """Pixels (ii[k], jj[k]): radiance, variance and plain variance (P, 3) and the sub-pixel rays'
    owners (P, N²) and facing normals (P, N², 3); random numbers from SeedSequence(seed, spawn_key)."""
    s = len(job.offsets)
    px = (ii.reshape(-1, 1) + job.offsets[None, :, 0]).ravel()
    py = (jj.reshape(-1, 1) + job.offsets[None, :, 1]).ravel()
    origin, direction, t_min, t_max = generate_rays(job.camera, job.size, px, py)
    hits = intersect(job.geometry, origin, direction, t_min, t_max)
    count = len(px)
    value = np.zeros((count, 3))
    var = np.zeros((count, 3))
    plain = np.zeros((count, 3))
    owner = np.full(count, -1, np.int64)
    owner[hits.hit] = job.geometry.instance[hits.triangle[hits.hit]]
    normals = np.zeros((count, 3))
    unit_dir = direction / np.linalg.norm(direction, axis=1, keepdims=True)
    u = None
    if job.samples:
        rng = np.random.default_rng(np.random.SeedSequence(job.seed, spawn_key=tuple(spawn_key)))
        u = replicated_uniforms(rng, count, job.samples, 2 * len(STRATEGIES)).reshape(
            count, job.samples, len(STRATEGIES), 2)
        missed = ~hits.hit
        value[missed] = job.environment.radiance(unit_dir[missed])
    for instance in np.unique(owner[owner >= 0]):
        rows = np.flatnonzero(owner == instance)
        batch = max(1, BATCH_SAMPLES // max(job.samples, 1))
        for begin in range(0, len(rows), batch):
            part = rows[begin:begin + batch]
            value[part], var[part], plain[part], normals[part] = _shade(job, int(instance), part, hits, unit_dir,
                                                                         None if u is None else u[part])
    pixels = len(ii)
    rad = value.reshape(pixels, s, 3).mean(axis=1)
    pixel_var = var.reshape(pixels, s, 3).sum(axis=1) / (s * s)
    pixel_plain = plain.reshape(pixels, s, 3).sum(axis=1) / (s * s)
    return rad, pixel_var, pixel_plain, owner.reshape(pixels, s), normals.reshape(pixels, s, 3)


def _refine_scales(scale, shape):
    """Check a refine rule's answer: (H, W) integers, each 1 or a power of two ≤ MAX_REFINE_SCALE."""
    scale = np.asarray(scale)
    if scale.shape != shape or not np.issubdtype(scale.dtype, np.integer):
        raise ValueError(f"refine must return {shape} integer sample scales, not {scale.shape} {scale.dtype}")
    bad = (scale < 1) | (scale > MAX_REFINE_SCALE) | ((scale & (scale - 1)) != 0)
    if bad.any():
        raise ValueError(f"refine's sample scales must be 1 or powers of two up to {MAX_REFINE_SCALE}, "
                         f"not {sorted(set(scale[bad].tolist()))[:5]}")
    return scale.astype(np.int64)


def _render_chunk(chunk):
    ii, jj, key = chunk
    rad, var, plain, _, _ = _render_pixels(_JOB, ii, jj, key)
    return rad, var, plain


def _refine(job, scale, radiance, variance, plain_variance, workers, progress):
    """The adaptive pass (module docstring): re-render every pixel with scale s > 1 at s × the
    samples into the three images; returns {str(s): pixels} for the metadata."""
    from dataclasses import replace

    counts = {}
    rays_per_pixel = len(job.offsets)
    for s in sorted(int(v) for v in np.unique(scale[scale > 1])):
        jj, ii = np.nonzero(scale == s)
        counts[str(s)] = int(len(ii))
        sub = replace(job, samples=job.samples * s)
        per_chunk = max(1, TILE_SAMPLES // (rays_per_pixel * sub.samples))
        chunks = [(ii[k:k + per_chunk], jj[k:k + per_chunk], (REFINE_STREAM, s, n))
                  for n, k in enumerate(range(0, len(ii), per_chunk))]
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=len(chunks), desc=f"reference ×{s}", unit="chunk", leave=False, delay=1.0, disable=None)
        try:
            for (ci, cj, _), (rad, var, plain) in zip(chunks, _run(sub, _render_chunk, chunks, workers)):
                radiance[cj, ci] = rad
                variance[cj, ci] = var
                plain_variance[cj, ci] = plain * s      # at the nominal samples (module docstring)
                if bar is not None:
                    bar.update(1)
        finally:
            if bar is not None:
                bar.close()
    return counts


def _shade(job, instance, rows, hits, unit_dir, u):
    geometry = job.geometry
    triangle = hits.triangle[rows]
    surface = interpolate(geometry, instance, geometry.local[triangle], hits.b1[rows], hits.b2[rows])
    d = unit_dir[rows]
    front = np.sum(surface.geometric * d, axis=-1) < 0.0
    prepared = job.materials[geometry.instances[instance].material]
    inputs = material_inputs(prepared, surface.texcoords, len(rows))
    frame = shading_frame(surface, front, core_normal(prepared, surface.texcoords))
    material = inputs.model_material()
    v = to_tangent(-d, frame)
    value = inputs.emissive + punctual_radiance(job.lights, surface.position, frame, v, material, inputs.delta,
                                                job.technique)
    var = np.zeros_like(value)
    plain = np.zeros_like(value)
    if u is not None:
        strategies = _strategies(job, bool(np.any(inputs.metallic < 1.0)))
        mean, variance, plain_variance = environment_radiance(job.environment, frame, v, material, inputs.delta,
                                                              job.technique, u, strategies)
        occlusion = inputs.occlusion[:, None]
        value = value + occlusion * mean
        var = occlusion * occlusion * variance
        plain = occlusion * occlusion * plain_variance
    facing = np.where(front, 1.0, -1.0)[:, None] * surface.geometric
    return value, var, plain, facing


def _coverage(owner, normals):
    """Coverage classes (h, w) from sub-pixel owners (h, w, s) and facing geometric normals (h, w, s, 3)."""
    hit = owner >= 0
    same = np.all(owner == owner[..., :1], axis=-1)
    aligned = np.all(np.sum(normals * normals[..., :1, :], axis=-1) >= math.cos(math.radians(CREASE_DEGREES)),
                     axis=-1)
    result = np.full(owner.shape[:2], EDGE, np.uint8)
    result[~hit.any(axis=-1)] = BACKGROUND
    result[hit.all(axis=-1) & same & aligned] = INTERIOR
    return result


def _warnings(scene):
    """What the reference does not render as the asset asks (besides the loader's own warnings)."""
    notes = list(scene.warnings)
    for index, material in enumerate(scene.materials):
        if material.alpha_mode != "OPAQUE":
            notes.append(f"material {index}: alphaMode {material.alpha_mode} is rendered as OPAQUE")
    return notes


def _describe_camera(camera):
    return {"name": camera.name, "type": camera.type, "world": np.asarray(camera.world).tolist(),
            "yfov": camera.yfov, "ymag": camera.ymag, "znear": camera.znear, "zfar": camera.zfar}


#: Modules whose edits cannot change a reference image (command lines and reports), left out of
#: :func:`code_hash` so that editing them does not mark every stored reference stale.
NOT_RENDERING = frozenset({"cli.py"})


def code_hash() -> str:
    """SHA-256 over the source of the reference model and this renderer (what a reference depends on)."""
    digest = hashlib.sha256()
    here = Path(__file__).resolve().parent
    for folder in (here.parent / "model", here):
        for path in sorted(folder.glob("*.py")):
            if path.name in NOT_RENDERING:
                continue
            digest.update(path.name.encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()
