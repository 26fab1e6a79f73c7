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
- ``lod-off-by-one``: filtered importance sampling reads one mip level coarser than its footprint.
- ``flipped-environment-rows``: the map loaded upside down (row 0 taken as the nadir).

The suite must fail at least one case for every mutant, and at least one environment-only case
(``lights: false``) for every mutant that changes environment shading, while the unmodified
viewer passes (conformance/tests/test_conform_run.py).
"""

from __future__ import annotations

import shutil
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


def _flip_environment_rows(scene):
    if scene.environment is not None:
        scene.environment.image = scene.environment.image[::-1].copy()


MUTANTS = (
    Mutant("naive-normal-map", "naive normal mapping (spec eq. (42)) instead of the MDF deformation",
           technique="normal-map"),
    Mutant("linear-for-smooth", "the linear warp where deformation smooth is asked",
           defines={"DEFORMATION_SMOOTH": "DEFORMATION_LINEAR"}),
    Mutant("flipped-rotation", "the extension's rotation turned clockwise (sign of sin θ flipped, eq. (3))",
           patches=(("material_factors.glsl", "sin(u_ScratchedAniso_rotation)", "-sin(u_ScratchedAniso_rotation)"),)),
    Mutant("flipped-texture-rotation", "Δ turned by +r instead of −r under KHR_texture_transform (eq. (21))",
           patches=(("texels.glsl", "return unrotate2(delta, rotation) * scaleSign;",
                     "return rotate2(delta, rotation) * scaleSign;"),)),
    Mutant("ignored-bitangent-sign", "TANGENT.w ignored: B = cross(N, T) always (eq. (1))",
           patches=(("frame.glsl", "float w = tangent.w < 0.0 ? -1.0 : 1.0;", "float w = 1.0;"),)),
    Mutant("srgb-scratch-map", "the scratch map decoded as an sRGB texture (eq. (18) says linear)",
           patches=(("material.glsl",
                     "decodeTexel(sampleSlot(u_ScratchedAniso_scratchTexture, uv, u_ScratchedAniso_scratchMirror).rgb)",
                     "decodeTexel(pow(sampleSlot(u_ScratchedAniso_scratchTexture, uv, u_ScratchedAniso_scratchMirror).rgb,"
                     " vec3(2.2)))"),)),
    Mutant("missing-fresnel", "Fresnel dropped: F = F0 (eq. (11))",
           patches=(("brdf.glsl", "return f0 + (1.0 - f0) * (m2 * m2 * m);", "return f0;"),)),
    # environment=False: the environment estimator weighs f/pdf with the sampler's pdf, which carries
    # the same normalization, so it cancels (measured on fig12-scratched-plate-outdoor-env-only: at
    # most 0.18 % change, p99 5e-5, all of it through the mip level the pdf picks).
    Mutant("wrong-as-normalization", "Blinn–Phong's √((e_x+2)(e_y+2))/(2π) instead of √((e_x+1)(e_y+1))/(2π) (eq. (5))",
           environment=False, patches=(("brdf.glsl", "sqrt((e.x + 1.0) * (e.y + 1.0)) * INV_TWO_PI",
                     "sqrt((e.x + 2.0) * (e.y + 2.0)) * INV_TWO_PI"),)),
    Mutant("ignored-scale", "scratchTexture.scale ignored (taken as 1, eq. (18))",
           patches=(("material.glsl", "deltaFromNormal(n, u_ScratchedAniso_scratchScale)", "deltaFromNormal(n, 1.0)"),)),
    Mutant("dropped-clamp", "the |Δ| ≤ 0.99 clamp of eq. (22) dropped",
           patches=(("material.glsl",
                     "return clampDelta(rotateDelta(delta, u_ScratchedAniso_scratchRotation, u_ScratchedAniso_scratchScaleSign));",
                     "return rotateDelta(delta, u_ScratchedAniso_scratchRotation, u_ScratchedAniso_scratchScaleSign);"),)),
)

ENVIRONMENT_MUTANTS = (
    Mutant("pdf-without-jacobian", "the deformed sampler's pdf without |J_T(p)| (eq. (37))", punctual=False,
           patches=(("sampling.glsl", "float pdf = h.w * zw / (h.z * abs(jacobian));",
                     "float pdf = h.w * zw / h.z;"),)),
    Mutant("flipped-environment-rotation", "the environment turned the other way about +Y", punctual=False,
           patches=(("environment.glsl", "return vec3(cs.x * d.x - cs.y * d.z, d.y, cs.y * d.x + cs.x * d.z);",
                     "return vec3(cs.x * d.x + cs.y * d.z, d.y, -cs.y * d.x + cs.x * d.z);"),)),
    Mutant("lod-off-by-one", "filtered importance sampling one mip level too coarse", punctual=False,
           patches=(("ibl.glsl", "return clamp(0.5 * log2(omegaS / omegaP) + u_Environment_lodBias, 0.0, u_Environment_maxLod);",
                     "return clamp(0.5 * log2(omegaS / omegaP) + u_Environment_lodBias + 1.0, 0.0, u_Environment_maxLod);"),)),
    Mutant("flipped-environment-rows", "the environment map read upside down (row 0 as the nadir)", punctual=False,
           scene_hook=_flip_environment_rows),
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
    from burnish.viewer.programs import SHADER_DIR

    target = Path(folder) / "shaders"
    shutil.copytree(SHADER_DIR, target)
    for name, old, new in mutant.patches:
        path = target / name
        text = path.read_text()
        if text.count(old) != 1:
            raise RuntimeError(f"mutant {mutant.name}: {name} contains {old!r} {text.count(old)} times, not once; "
                               "update the mutant to the current shader")
        path.write_text(text.replace(old, new))
    return target


def program_cache(mutant: Mutant, ctx, folder: Path):
    """A ProgramCache that compiles the mutant's shaders with the mutant's define map."""
    from burnish.viewer.programs import ProgramCache

    class MutantCache(ProgramCache):
        def get(self, vertex, fragment, defines):
            return super().get(vertex, fragment, tuple(sorted({mutant.defines.get(d, d) for d in defines})))

    return MutantCache(ctx, search_dirs=(shader_folder(mutant, folder),))


def candidate_function(mutant: Mutant):
    """``case → (H, W, 3)`` rendering with the mutant viewer (a fresh shader folder per call)."""
    from burnish.viewer.renderer import headless_context

    from burnish.conformance.runner.viewer import render_case

    def render(case):
        with tempfile.TemporaryDirectory(prefix=f"burnish-mutant-{mutant.name}-") as tmp:
            cache = program_cache(mutant, headless_context(), Path(tmp))
            try:
                return render_case(case, programs=cache, technique=mutant.technique, scene_hook=mutant.scene_hook)
            finally:
                cache.release()

    return render
