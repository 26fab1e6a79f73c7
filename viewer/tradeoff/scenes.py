"""The fixed scenes of ``burnish bench tradeoff`` and the viewer settings swept on each
(environment sampling, technique, exact smooth inverse, energy flag, distribution, Gouraud).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

SAMPLE_SWEEP = (4, 16, 64, 128, 256, 1024)
#: Sample counts swept for unfiltered importance sampling (level-0 lookups).
UNFILTERED_SWEEP = (64, 256, 1024)
#: Sample counts swept for multiple importance sampling of lobe and map (3/4 lobe, power heuristic).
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
    from ..renderer import RenderSettings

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
    from ..renderer import RenderSettings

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
