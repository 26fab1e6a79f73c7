"""``burnish bench tradeoff``: the viewer's frame time against its error, per setting and scene.

For a fixed set of scenes (each a conformance case: asset, camera, size, anti-aliasing,
environment), every viewer setting that trades speed for accuracy is rendered and measured in
the same run. Settings: environment sampling (filtered importance sampling of the lobe at 4 …
1024 samples and its LOD bias, unfiltered, and MIS of lobe and map), technique none / normal-map
/ mdf, the smooth warp's normative eq. (5) against 1, 2, 3, 12 Newton steps of the exact inverse,
the energy-conserving flag, the three distributions (punctual scene) and Gouraud shading.
Measured:

- **frame time**: the wall clock around ``Renderer.draw`` + ``ctx.finish()``, frames of all the
  scene's settings interleaved (one of each per round, after a warm-up round that compiles the
  programs), reported as the median with the 25th–75th percentile spread;
- **error** against a converged image of the CPU reference renderer (float64, spec §6): mean
  FLIP (HDR, the conformance suite's pinned parameters), the relative L1 of radiance over the lit
  interior pixels (Σ|c − r| / Σ r) and the energy error over the same pixels ((Σc − Σr) / Σr).

The reference of a Monte Carlo scene is the mean of two renders with different seeds; their
difference measures its own noise, which must stay under a quarter of the smallest error reported
for the scene (checked and printed). Settings that change the model rather than the estimator
(technique, energy flag, the exact smooth inverse, Gouraud) are judged against the same
normative reference: their error is how far the shortcut departs from the spec's image. A
distribution setting re-materials the scene (AS exponents matched to Ward/GGX widths at half
maximum, samples/README) and is judged against its own reference.

The results go to ``OUT/results.json`` and the report ``OUT/report.html`` (tradeoff_report.py);
references are cached in ``OUT/references`` (keyed by the reference code's hash and the scene).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import statistics
import sys
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from burnish.errors import UsageError

EPILOG = """\
examples:
  burnish bench tradeoff                          every scene and setting, report in out/tradeoff
  burnish bench tradeoff --quick --out /tmp/tq    small images, few settings (a minute or two)
  burnish bench tradeoff --scenes kettle-studio,fig15-studio --rounds 9
  burnish bench tradeoff --threads 2 --no-anchor --no-fig11
"""

#: Environment sample counts swept (filtered importance sampling).
SAMPLE_SWEEP = (4, 16, 64, 128, 256, 1024)
#: Sample counts swept for unfiltered importance sampling (level-0 lookups).
UNFILTERED_SWEEP = (64, 256, 1024)
#: Sample counts swept for multiple importance sampling of lobe and map (half each).
MIS_SWEEP = (32, 128, 256, 512, 1024)
#: The environment setting before issue 14 (filtered importance sampling, 128 samples, one level
#: of LOD bias), drawn in the plots for comparison.
OLD_DEFAULT = {"samples": 128, "ibl_sampling": "filtered", "lod_bias": 1.0}
#: The environment setting under the technique / exact-inverse / energy-flag rows of an
#: environment scene (filtered importance sampling, 128 samples, the footprint's own level).
MODEL_BASE = (("samples", 128), ("ibl_sampling", "filtered"), ("lod_bias", 0.0))
#: LOD biases swept for filtered importance sampling at 128 samples (and 1.0 at 1024).
LOD_BIAS_SWEEP = (0.0, 0.5, 1.0)
#: Newton steps of the exact smooth inverse (DESIGN §4: 3 at the median, 12 near the rim).
NEWTON_SWEEP = (1, 2, 3, 12)
#: Reference environment samples per pixel (full run, quick run). The issue asks for a reference
#: noise under a quarter of the smallest viewer error; every run checks and prints it. 2048 is
#: what 2 shared vCPUs render in minutes per scene; it does not meet that bar on the studio map
#: (the report says so), and a cached render with more samples is used when there is one.
REFERENCE_SPP = {"full": 2048, "quick": 64}
REFERENCE_SEEDS = (20261217, 20261218)
#: Image side divisor against the case's size (full run, quick run): llvmpipe on 2 vCPUs takes
#: ~25 s a round of every setting at half size, so the full run is at half size, ≤ 2×2 rays.
SCALE = {"full": 2, "quick": 8}
#: Required ratio of the reference's noise to the smallest error reported (the issue's quarter).
NOISE_RATIO = 0.25
#: Pixels count as the lobe when the reference's luminance there exceeds this share of the
#: scene's 99th-percentile luminance: dark pixels carry no lobe and would dilute the L1.
LOBE_THRESHOLD = 0.02
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])


@dataclass(frozen=True)
class TradeoffScene:
    """One fixed scene: a conformance case, optionally scaled down (``--quick``)."""

    name: str
    case: str
    description: str


SCENES = (
    TradeoffScene("plate-punctual", "fig12-scratched-plate-punctual",
                  "Fig. 12 scratched plate, AS smooth, one point light"),
    TradeoffScene("kettle-studio", "fig13-as-object-studio", "Fig. 13 kettles (AS) under the studio map"),
    TradeoffScene("fig15-studio", "fig15-close-up-cam1-studio", "Fig. 15 close-up, camera 1, studio map"),
    TradeoffScene("extreme-studio", "hard-exponents-extreme-studio",
                  "exponents 0 and 1e5 under the studio map (the hard case)"),
    TradeoffScene("ggx-outdoor", "khr-anisotropy-scratches-outdoor-env-only",
                  "anisotropic GGX tori under the outdoor map, environment only"),
)


@dataclass(frozen=True)
class Setting:
    """One viewer configuration: an axis, a label and the RenderSettings fields it changes."""

    axis: str
    label: str
    render: tuple = ()              # ((field, value), ...) over RenderSettings
    distribution: str | None = None  # re-material every extension material to this distribution

    @property
    def key(self) -> str:
        return f"{self.axis}:{self.label}"

    def settings(self, base):
        return replace(base, **dict(self.render))


def default_setting_fields() -> dict:
    """The viewer's defaults for the traded fields (RenderSettings), for marking the plots."""
    from .renderer import RenderSettings

    d = RenderSettings()
    return {"samples": d.samples, "ibl_sampling": d.ibl_sampling, "lod_bias": d.lod_bias,
            "technique": d.technique, "newton_steps": d.newton_steps, "energy_conserving": d.energy_conserving,
            "shading": d.shading}


def is_default(setting: Setting) -> bool:
    if setting.distribution is not None:
        return False
    fields = default_setting_fields()
    fields.update(dict(setting.render))
    return fields == default_setting_fields()


def is_old_default(setting: Setting) -> bool:
    """The environment setting before issue 14 (OLD_DEFAULT), on the default model."""
    if setting.distribution is not None:
        return False
    fields = default_setting_fields()
    fields.update(dict(setting.render))
    expected = {**default_setting_fields(), **OLD_DEFAULT}
    return fields == expected


def settings_for(scene_model, environment: bool, quick: bool) -> list[Setting]:
    """Every setting that applies to a scene (an environment sweeps samples, filtering, bias)."""
    from .renderer import RenderSettings

    default = RenderSettings()
    settings: list[Setting] = []
    if environment:
        for n in ((4, 32) if quick else SAMPLE_SWEEP):
            settings.append(Setting("filtered", f"filtered {n}", (("samples", n), ("ibl_sampling", "filtered"))))
        sweeps = ((128, (OLD_DEFAULT["lod_bias"],)),) if quick else ((128, LOD_BIAS_SWEEP), (1024, (1.0,)))
        for n, biases in sweeps:
            for bias in biases:
                if bias != default.lod_bias:
                    render = (("samples", n), ("ibl_sampling", "filtered"), ("lod_bias", bias))
                    settings.append(Setting("lod-bias", f"filtered {n} bias {bias:g}", render))
        for n in ((32,) if quick else UNFILTERED_SWEEP):
            settings.append(Setting("unfiltered", f"unfiltered {n}", (("samples", n), ("ibl_sampling", "unfiltered"))))
        for n in ((32, default.samples) if quick else MIS_SWEEP):
            settings.append(Setting("mis", f"mis {n}", (("samples", n), ("ibl_sampling", "mis"))))
        settings.append(Setting("samples", f"{default.ibl_sampling} {default.samples} (default)", ()))
    else:
        settings.append(Setting("samples", "punctual", ()))
        settings.append(Setting("shading", "gouraud", (("shading", "gouraud"),)))
    # The model's settings (technique, exact inverse, energy flag) on an environment scene are
    # measured on top of MODEL_BASE, so that their cost is not hidden under the default's.
    base, suffix = (MODEL_BASE, " @filtered 128") if environment else ((), "")
    if environment:
        settings.append(Setting("model base", "mdf" + suffix, base))
    for technique in ("none", "normal-map"):
        settings.append(Setting("technique", technique + suffix, base + (("technique", technique),)))
    extension = [m.scratched for m in scene_model.materials if m.scratched is not None and m.scratched.scratch is not None]
    if any(e.deformation == "smooth" for e in extension):
        for steps in ((3,) if quick else NEWTON_SWEEP):
            settings.append(Setting("unwarp", f"newton {steps}{suffix}", base + (("newton_steps", steps),)))
    if extension:
        settings.append(Setting("energy", "energy-conserving" + suffix, base + (("energy_conserving", True),)))
    if not environment:
        for distribution in ("ward", "ggx"):
            settings.append(Setting("distribution", distribution, (), distribution))
    # One row per distinct configuration (a sweep may pass through the default or another sweep).
    unique, seen = [], set()
    for setting in settings:
        fields = default_setting_fields()
        fields.update(dict(setting.render))
        identity = (tuple(sorted(fields.items())), setting.distribution)
        if identity not in seen:
            seen.add(identity)
            unique.append(setting)
    return unique


# --- scene preparation ---------------------------------------------------------------------------

def rematerial(scene, distribution: str) -> None:
    """Every extension material to ``distribution``, matched at half maximum (samples/README):
    Ward α = √(2/(e + 2)) per axis; GGX α the same, through core roughness and
    KHR_materials_anisotropy (α_t = mix(α_b, 1, s²) along the wider axis). In place."""
    from burnish.scene.model import Anisotropy

    for material in scene.materials:
        ext = material.scratched
        if ext is None:
            continue
        if ext.distribution == "ashikhmin-shirley":
            alpha = tuple(math.sqrt(2.0 / (e + 2.0)) for e in ext.exponents)
        else:
            alpha = tuple(ext.ward_roughness)
        if distribution == "ward":
            ext.distribution, ext.ward_roughness = "ward", alpha
        elif distribution == "ggx":
            wide, narrow = max(alpha), min(alpha)
            rotation = ext.rotation + (0.0 if alpha[0] >= alpha[1] else math.pi / 2.0)
            ext.distribution = "ggx"
            material.roughness = math.sqrt(narrow)
            material.metallic_roughness_texture = None
            material.anisotropy = Anisotropy(strength=math.sqrt((wide - narrow) / (1.0 - narrow)), rotation=rotation)
        else:
            raise ValueError(f"distribution {distribution!r} is not ward or ggx")


@dataclass
class Prepared:
    scene: object
    camera: int
    size: tuple
    supersample: int
    environment: bool


def prepare(case, quick: bool, distribution: str | None = None) -> Prepared:
    """The scene of a case at 1/SCALE of its size (a quarter of its pixels; quick: 1/16, 1 ray)."""
    scene = case.scene()
    if distribution is not None:
        rematerial(scene, distribution)
    width, height = case.size
    scale = SCALE["quick" if quick else "full"]
    supersample = 1 if quick else min(case.data["supersample"], 2)
    return Prepared(scene, case.data["camera"], (max(width // scale, 16), max(height // scale, 16)), supersample,
                    scene.environment is not None)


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


def _percentile(values, q):
    return float(np.percentile(np.asarray(values, np.float64), q))


def measure_scene(spec: TradeoffScene, quick: bool, rounds: int, cache: Path, workers: int,
                  progress: bool, log=print) -> SceneResult:
    from burnish.conformance.runner.cases import CASES_DIR, load_case

    from .camera import choose_view
    from .renderer import Renderer, RenderSettings, headless_context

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
        variants[distribution] = (renderer, view, reference, a, coverage, seconds)

    # Reference noise: seed A against the two seeds' mean, whose difference (A − B)/2 has the
    # spread of the mean's own error.
    _, _, reference, a, coverage, ref_seconds = variants[None]
    mask = lobe_mask(reference, coverage)
    noise = errors(reference, a, mask) if base_prepared.environment else {"flip": 0.0, "rel_l1": 0.0, "energy": 0.0}
    result = SceneResult(spec.name, spec.case, spec.description, (width, height), base_prepared.supersample,
                         base_prepared.environment, spp, ref_seconds, noise)

    # Images (untimed) and errors.
    for setting in settings:
        renderer, view, ref, _, cov, _ = variants[setting.distribution]
        image = renderer.render(view, setting.settings(base))[..., :3].astype(np.float64)
        if not np.all(np.isfinite(image)):
            raise RuntimeError(f"{spec.name} {setting.key}: the viewer produced NaN or Inf")
        e = errors(ref, image, lobe_mask(ref, cov))
        result.rows.append({"key": setting.key, "axis": setting.axis, "label": setting.label,
                            "default": is_default(setting), "old_default": is_old_default(setting),
                            "render": dict(setting.render),
                            "distribution": setting.distribution, "times_ms": [], **e})
        log(f"    {setting.label:<22} FLIP {e['flip']:.4f}  rel L1 {e['rel_l1']:.4f}  energy {e['energy']:+.4f}")

    # Interleaved timing: round 0 warms up (compiles and JITs every program).
    for round_ in range(rounds + 1):
        for row, setting in zip(result.rows, settings):
            renderer, view = variants[setting.distribution][:2]
            start = time.perf_counter()
            renderer.draw(view, setting.settings(base))
            ctx.finish()
            elapsed = 1e3 * (time.perf_counter() - start)
            if round_ > 0:
                row["times_ms"].append(elapsed)
    for row in result.rows:
        t = row["times_ms"]
        row.update(time_ms=statistics.median(t), time_p25=_percentile(t, 25), time_p75=_percentile(t, 75))
    for renderer, *_ in variants.values():
        renderer.release()

    # The front compares ways of rendering the same material: re-materialled rows stay off it.
    same = [r for r in result.rows if r["distribution"] is None]
    result.front = [same[i]["key"] for i in pareto_front([(r["time_ms"], r["flip"]) for r in same])]
    if base_prepared.environment:
        smallest = {m: min(abs(r[m]) for r in result.rows) for m in ("flip", "rel_l1")}
        result.noise_ok = all(abs(noise[m]) < NOISE_RATIO * smallest[m] for m in smallest)
        noise["smallest_error"] = smallest
    return result


def machine_description(ctx) -> dict:
    import platform

    return {"gl_renderer": ctx.info["GL_RENDERER"], "gl_version": ctx.info["GL_VERSION"],
            "cpu_count": os.cpu_count(), "lp_num_threads": os.environ.get("LP_NUM_THREADS", "unset"),
            "platform": platform.platform(), "python": platform.python_version()}


def add(sub) -> None:
    """Add the ``tradeoff`` benchmark to the ``burnish bench`` subcommands."""
    parser = sub.add_parser(
        "tradeoff", help="viewer frame time against error vs the CPU reference, per setting (HTML report)",
        description=__doc__.split("\n\n")[1].replace("\n", " "),
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("out/tradeoff"), metavar="DIR",
                        help="report folder (default out/tradeoff); references are cached in DIR/references")
    parser.add_argument("--quick", action="store_true",
                        help="eighth-size images, one ray a pixel, a few settings, 64-spp references, 2 rounds (for tests)")
    parser.add_argument("--scenes", default=None, metavar="A,B",
                        help=f"comma-separated subset of {', '.join(s.name for s in SCENES)}")
    parser.add_argument("--rounds", type=int, default=None, metavar="N",
                        help="timed interleaved rounds (default 3, quick 2)")
    parser.add_argument("--threads", type=int, default=2, metavar="N",
                        help="LP_NUM_THREADS for llvmpipe, set before the GL context exists (default 2)")
    parser.add_argument("--workers", type=int, default=2, metavar="N", help="reference renderer processes (default 2)")
    parser.add_argument("--no-fig11", action="store_true", help="skip the paper's Fig. 11 measurement")
    parser.add_argument("--no-anchor", action="store_true", help="skip the pyrender comparison")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.threads < 1:
        raise UsageError(f"--threads must be ≥ 1, got {args.threads}")
    # llvmpipe reads LP_NUM_THREADS when the context is created: set it first.
    os.environ["LP_NUM_THREADS"] = str(args.threads)
    names = [s.name for s in SCENES]
    chosen = names if args.scenes is None else [n.strip() for n in args.scenes.split(",") if n.strip()]
    unknown = [n for n in chosen if n not in names]
    if unknown:
        raise UsageError(f"--scenes: unknown scene(s) {', '.join(unknown)}; choose from {', '.join(names)}")
    rounds = args.rounds if args.rounds is not None else (2 if args.quick else 3)
    if rounds < 1:
        raise UsageError(f"--rounds must be ≥ 1, got {rounds}")
    from .renderer import headless_context
    from . import tradeoff_report

    ctx = headless_context()
    machine = machine_description(ctx)
    print(f"bench tradeoff: {machine['gl_renderer']}; LP_NUM_THREADS={machine['lp_num_threads']}; "
          f"{machine['cpu_count']} CPUs; {rounds} interleaved rounds{' (quick)' if args.quick else ''}")
    started = time.perf_counter()
    results = []
    for spec in SCENES:
        if spec.name not in chosen:
            continue
        print(f"scene {spec.name}: {spec.description}")
        result = measure_scene(spec, args.quick, rounds, args.out / "references", args.workers, progress=not args.quick)
        results.append(result)
        print_scene(result)
    extra = {}
    if not args.no_fig11:
        from . import fig11

        extra["fig11"] = fig11.measure(size=128 if args.quick else 512, frames=rounds + (0 if args.quick else 3))
        print(fig11.format_table(extra["fig11"]))
    if not args.no_anchor:
        from . import pyrender_anchor

        extra["anchor"] = pyrender_anchor.measure([s for s in SCENES if s.name in chosen], quick=args.quick,
                                                  frames=rounds)
        print(pyrender_anchor.format_table(extra["anchor"]))
    payload = {"machine": machine, "rounds": rounds, "quick": args.quick, "seconds": time.perf_counter() - started,
               "defaults": default_setting_fields(), "scenes": [asdict(r) for r in results], **extra}
    path = tradeoff_report.write(args.out, payload)
    print(f"report: {path}")
    bad = [r.name for r in results if not r.noise_ok]
    if bad:
        print(f"WARNING: reference noise is not under {NOISE_RATIO:g} x the smallest error for: {', '.join(bad)}")
    return 0


def print_scene(result: SceneResult) -> None:
    n = result.reference_noise
    check = "ok" if result.noise_ok else "NOT under a quarter of the smallest error"
    smallest = n.get("smallest_error")
    extra = (f" (smallest errors: FLIP {smallest['flip']:.4f}, rel L1 {smallest['rel_l1']:.4f})" if smallest else "")
    print(f"  reference noise (2 seeds, {result.reference_spp} spp): FLIP {n['flip']:.5f}, rel L1 {n['rel_l1']:.5f}, "
          f"energy {n['energy']:+.5f}: {check}{extra}")
    print(f"  {'setting':<24}{'ms median':>10}{'p25–p75':>16}{'FLIP':>9}{'rel L1':>9}{'energy':>9}  ")
    for row in sorted(result.rows, key=lambda r: r["time_ms"]):
        marks = ("*" if row["key"] in result.front else " ") + ("D" if row["default"] else " ")
        print(f"  {row['label']:<24}{row['time_ms']:>10.1f}{row['time_p25']:>8.1f}–{row['time_p75']:<7.1f}"
              f"{row['flip']:>9.4f}{row['rel_l1']:>9.4f}{row['energy']:>+9.4f}  {marks}")
    print("  (* Pareto front of frame time vs mean FLIP, D the viewer's default)")


def main(argv=None) -> int:
    """``python -m burnish.viewer.tradeoff [options]``."""
    parser = argparse.ArgumentParser(prog="burnish bench")
    add(parser.add_subparsers(required=True))
    args = parser.parse_args(["tradeoff"] + list(sys.argv[1:] if argv is None else argv))
    try:
        return args.func(args)
    except UsageError as error:
        print(f"burnish: error: {error}", file=sys.stderr)
        return error.exit_code


if __name__ == "__main__":
    raise SystemExit(main())
