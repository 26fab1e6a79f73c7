"""Planted bugs ("mutants") in the reference viewer, to prove the tolerances discriminate.

Each mutant changes the viewer the way a real implementation bug would, without touching the
viewer's files: shader bugs are text substitutions in a temporary copy of ``viewer/shaders``
(handed to the renderer through its ``ProgramCache(search_dirs=...)``) or a remapped define;
the naive baseline is the viewer's own ``normal-map`` technique. A substitution that no longer
matches the shader raises, so a mutant cannot silently turn into the correct viewer.

The bugs (:data:`MUTANTS`, in this order):

- ``naive-normal-map``: the scratch map tilts the shading normal (paper eq. 2, spec eq. (42))
  instead of deforming the MDF; the viewer's own ``--technique normal-map``.
- ``linear-for-smooth``: the linear warp (eq. (23), (27)) where deformation ``smooth`` asks for
  eq. (24), (28); the define ``DEFORMATION_SMOOTH`` is compiled as ``DEFORMATION_LINEAR``.
- ``flipped-rotation``: the extension's ``rotation`` turns the anisotropy axes clockwise (sin θ
  negated in eq. (3)).
- ``flipped-texture-rotation``: Δ turned by +r instead of −r under KHR_texture_transform (eq. (21)).
- ``ignored-bitangent-sign``: TANGENT.w ignored, B = cross(N, T) always (eq. (1)); wrong only
  where w = −1, i.e. on mirrored uv (the ``mirrored-uv`` sample).
- ``srgb-scratch-map``: the scratch map decoded as if sRGB-encoded (a 2.2 power before eq. (18),
  which says linear).
- ``missing-fresnel``: F = F0, Schlick's term dropped (eq. (11)).
- ``wrong-as-normalization``: Blinn–Phong's √((e_x+2)(e_y+2))/(2π) in place of Ashikhmin–
  Shirley's √((e_x+1)(e_y+1))/(2π) (eq. (5)).
- ``ignored-scale``: ``scratchTexture.scale`` taken as 1 (eq. (18)).
- ``dropped-clamp``: the |Δ| ≤ 0.99 clamp of eq. (22) left out.

Environment lighting (:data:`ENVIRONMENT_MUTANTS`; they change nothing under punctual lights):

- ``pdf-without-jacobian``: the deformed sampler's pdf without the forward warp's Jacobian
  (eq. (37): pdf(h') = pdf(h) z(p') / (z(p) |J_T(p)|), the |J_T| dropped).
- ``flipped-environment-rotation``: the environment turned by −rotation (R_y(+rotation) d looked up
  instead of R_y(−rotation) d).
- ``lod-off-by-one``: every specular environment lookup one mip level coarser than meant: filtered
  importance sampling one above its footprint's level, multiple importance sampling (the viewer's
  default) level 1 where the base level is meant.
- ``flipped-environment-rows``: the map loaded upside down (row 0 taken as the nadir).
- ``diffuse-fresnel-at-nov``: the environment's diffuse term weighted by 1 − F(NoV) instead of
  1 − F(VoH) at each incident direction (eq. (16)): the split of most real-time IBL, which
  multiplies an irradiance by one view-dependent Fresnel factor.

Every mutant names the cases that prove it (``punctual_proof``, ``environment_proof``): it must
fail its punctual case if it can change punctual shading, and its environment-only case
(``lights: false``) if it can change environment shading, while the unmodified viewer passes
them (conformance/tests/test_conform_run.py renders exactly those; the names come from the
measured table, :mod:`.table`).
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass, field
from pathlib import Path


@dataclass(frozen=True)
class Mutant:
    name: str
    description: str
    #: (shader file, exact text, replacement), each must occur exactly once.
    patches: tuple = ()
    #: define → define applied to every program's define list.
    defines: dict = field(default_factory=dict)
    technique: str | None = None
    #: called with the loaded scene before drawing (bugs of a loader rather than a shader).
    scene_hook: object = None
    #: whether the bug can change environment lighting (all but none do).
    environment: bool = True
    #: whether the bug can change punctual lighting.
    punctual: bool = True
    #: The punctual case this bug fails (conformance/tests/test_conform_run.py renders it, and
    #: only it), for a bug that changes punctual lighting; the choice is from the measured table
    #: (conformance/mutants/table.json: the cheapest case the bug fails by a wide margin).
    punctual_proof: str | None = None
    #: The environment-only case (lights off) this bug fails, for a bug that changes environment
    #: lighting; chosen the same way.
    environment_proof: str | None = None
    #: Why a bug with ``environment=False`` cannot change the environment-lit image (the table says it).
    no_environment_proof: str = ""


def _flip_environment_rows(scene):
    if scene.environment is not None:
        scene.environment.image = scene.environment.image[::-1].copy()


MUTANTS = (
    Mutant("naive-normal-map", "naive normal mapping (spec eq. (42)) instead of the MDF deformation",
           punctual_proof="fig12-scratched-plate-punctual", environment_proof="delta-clamp-grazing-outdoor-env-only",
           technique="normal-map"),
    Mutant("linear-for-smooth", "the linear warp where deformation smooth is asked",
           punctual_proof="fig12-scratched-plate-punctual", environment_proof="hard-delta-near-clamp-outdoor-env-only",
           defines={"DEFORMATION_SMOOTH": "DEFORMATION_LINEAR"}),
    Mutant("flipped-rotation", "the extension's rotation turned clockwise (sign of sin θ flipped, eq. (3))",
           punctual_proof="rotation-test-punctual", environment_proof="rotation-test-outdoor-env-only",
           patches=(("material_factors.glsl", "sin(u_ScratchedAniso_rotation)", "-sin(u_ScratchedAniso_rotation)"),)),
    Mutant("flipped-texture-rotation", "Δ turned by +r instead of −r under KHR_texture_transform (eq. (21))",
           punctual_proof="rotation-test-punctual", environment_proof="rotation-test-outdoor-env-only",
           patches=(("texels.glsl", "return unrotate2(delta, rotation) * scaleSign;",
                     "return rotate2(delta, rotation) * scaleSign;"),)),
    Mutant("ignored-bitangent-sign", "TANGENT.w ignored: B = cross(N, T) always (eq. (1))",
           punctual_proof="mirrored-uv-punctual", environment_proof="mirrored-uv-outdoor-env-only",
           patches=(("frame.glsl", "float w = tangent.w < 0.0 ? -1.0 : 1.0;", "float w = 1.0;"),)),
    Mutant("srgb-scratch-map", "the scratch map decoded as an sRGB texture (eq. (18) says linear)",
           punctual_proof="fig12-scratched-plate-punctual", environment_proof="delta-clamp-grazing-outdoor-env-only",
           patches=(("material.glsl",
                     "decodeTexel(sampleSlot(u_ScratchedAniso_scratchTexture, uv, u_ScratchedAniso_scratchMirror).rgb)",
                     "decodeTexel(pow(sampleSlot(u_ScratchedAniso_scratchTexture, uv, u_ScratchedAniso_scratchMirror).rgb,"
                     " vec3(2.2)))"),)),
    Mutant("missing-fresnel", "Fresnel dropped: F = F0 (eq. (11))",
           punctual_proof="dielectric-grazing-punctual", environment_proof="black-dielectric-grazing-outdoor-env-only",
           patches=(("brdf.glsl", "return f0 + (1.0 - f0) * (m2 * m2 * m);", "return f0;"),)),
    # environment=False: the environment estimator weighs f/pdf with the sampler's pdf, which carries
    # the same normalization, so it cancels (measured on fig12-scratched-plate-outdoor-env-only: at
    # most 0.18 % change, p99 5e-5, all of it through the mip level the pdf picks).
    Mutant("wrong-as-normalization", "Blinn–Phong's √((e_x+2)(e_y+2))/(2π) instead of √((e_x+1)(e_y+1))/(2π) (eq. (5))",
           punctual_proof="exponent-grid-punctual",
           environment=False, no_environment_proof="the normalization cancels in f/pdf: the sampler's pdf carries it "
           "too (≤ 0.18 % change on fig12-scratched-plate-outdoor-env-only)",
           patches=(("brdf.glsl", "sqrt((e.x + 1.0) * (e.y + 1.0)) * INV_TWO_PI",
                     "sqrt((e.x + 2.0) * (e.y + 2.0)) * INV_TWO_PI"),)),
    Mutant("ignored-scale", "scratchTexture.scale ignored (taken as 1, eq. (18))",
           punctual_proof="deformation-modes-scale-punctual", environment_proof="hard-scratch-scale-outdoor-env-only",
           patches=(("material.glsl", "deltaFromNormal(n, u_ScratchedAniso_scratchScale)", "deltaFromNormal(n, 1.0)"),)),
    Mutant("dropped-clamp", "the |Δ| ≤ 0.99 clamp of eq. (22) dropped",
           punctual_proof="hard-delta-near-clamp-punctual", environment_proof="delta-clamp-grazing-outdoor-env-only",
           patches=(("material.glsl",
                     "return clampDelta(rotateDelta(delta, u_ScratchedAniso_scratchRotation, u_ScratchedAniso_scratchScaleSign));",
                     "return rotateDelta(delta, u_ScratchedAniso_scratchRotation, u_ScratchedAniso_scratchScaleSign);"),)),
)

ENVIRONMENT_MUTANTS = (
    Mutant("pdf-without-jacobian", "the deformed sampler's pdf without |J_T(p)| (eq. (37))",
           environment_proof="energy-furnace-white", punctual=False,
           patches=(("sampling.glsl", "float pdf = h.w * zw / (h.z * abs(jacobian));",
                     "float pdf = h.w * zw / h.z;"),)),
    Mutant("flipped-environment-rotation", "the environment turned the other way about +Y",
           environment_proof="mirrored-uv-outdoor-env-only", punctual=False,
           patches=(("environment.glsl", "return vec3(cs.x * d.x - cs.y * d.z, d.y, cs.y * d.x + cs.x * d.z);",
                     "return vec3(cs.x * d.x + cs.y * d.z, d.y, -cs.y * d.x + cs.x * d.z);"),)),
    # One bug in both of the viewer's estimators: filtered importance sampling (a non-default option)
    # picks one level above its footprint's, and multiple importance sampling (the default), whose
    # lookups are from level 0 (the base map, as the reference reads it), reads level 1. Only the
    # second is visible to the cases, which are rendered at the default.
    Mutant("lod-off-by-one", "environment lookups one mip level too coarse (filtered: footprint + 1; MIS: level 1 "
           "for the base level)",
           environment_proof="texture-inputs-outdoor-env-only", punctual=False,
           patches=(("ibl.glsl", "return clamp(0.5 * log2(omegaS / omegaP) + u_Environment_lodBias, 0.0, u_Environment_maxLod);",
                     "return clamp(0.5 * log2(omegaS / omegaP) + u_Environment_lodBias + 1.0, 0.0, u_Environment_maxLod);"),
                    ("ibl.glsl", "sum += environmentRadiance(lWorld, 0.0) * BRDF_specular(l, v, hp.xyz, s)",
                     "sum += environmentRadiance(lWorld, 1.0) * BRDF_specular(l, v, hp.xyz, s)"),
                    ("ibl.glsl", "vec3 radiance = environmentRadiance(dp.xyz, 0.0);",
                     "vec3 radiance = environmentRadiance(dp.xyz, 1.0);"))),
    Mutant("flipped-environment-rows", "the environment map read upside down (row 0 as the nadir)",
           environment_proof="mirrored-uv-outdoor-env-only", punctual=False,
           scene_hook=_flip_environment_rows),
    # Both of the viewer's diffuse estimators: the cosine-weighted samples (diffuseBRDF, also the
    # filtered path's) and the map's samples under multiple importance sampling.
    Mutant("diffuse-fresnel-at-nov", "the environment's diffuse term weighted by 1 − F(NoV), not 1 − F(VoH) "
           "per incident direction (eq. (16))",
           environment_proof="dielectric-grazing-outdoor-env-only", punctual=False,
           patches=(("ibl.glsl", "return F_Diffuse(s.baseColor, s.metallic, dot(v, sumLV) * inversesqrt(len2));",
                     "return F_Diffuse(s.baseColor, s.metallic, shadingCosine(v, s));"),
                    ("ibl.glsl", "f += F_Diffuse(s.baseColor, s.metallic, VoH) *",
                     "f += F_Diffuse(s.baseColor, s.metallic, shadingCosine(v, s)) *"))),
)

#: Every planted bug.
ALL_MUTANTS = MUTANTS + ENVIRONMENT_MUTANTS


def by_name(name: str) -> Mutant:
    for mutant in ALL_MUTANTS:
        if mutant.name == name:
            return mutant
    raise KeyError(f"no mutant {name!r}; known: {', '.join(m.name for m in ALL_MUTANTS)}")


def shader_folder(mutant: Mutant, folder: Path) -> Path:
    """Copy the viewer's shaders into ``folder`` and apply the mutant's patches there."""
    from burnish.viewer.programs import patched_shader_copy

    return patched_shader_copy(folder, mutant.patches, f"mutant {mutant.name}")


def program_cache(mutant: Mutant, ctx, folder: Path):
    """A ProgramCache that compiles the mutant's shaders with the mutant's define map."""
    from burnish.viewer.programs import ProgramCache

    class MutantCache(ProgramCache):
        def get(self, vertex, fragment, defines):
            return super().get(vertex, fragment, tuple(sorted({mutant.defines.get(d, d) for d in defines})))

    return MutantCache(ctx, search_dirs=(shader_folder(mutant, folder),))


def candidate_function(mutant: Mutant):
    """``case → (H, W, 3)`` rendering with the mutant viewer (a fresh shader folder per call); an
    optional ``samples`` replaces the case's environment sample count (the diagnosis's)."""
    from burnish.viewer.renderer import headless_context

    from burnish.conformance.runner.viewer import render_case

    def render(case, samples=None):
        with tempfile.TemporaryDirectory(prefix=f"burnish-mutant-{mutant.name}-") as tmp:
            cache = program_cache(mutant, headless_context(), Path(tmp))
            try:
                return render_case(case, programs=cache, technique=mutant.technique, scene_hook=mutant.scene_hook,
                                   samples=samples)
            finally:
                cache.release()

    return render
