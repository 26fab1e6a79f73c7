"""Material inputs at shading points: texture fetches, the model's parameters, and the lobe sampler.

From a :class:`burnish.scene.model.Material` and the hit points' TEXCOORD sets this module
computes, per point: base colour (factor × sRGB-decoded texture), metallic and roughness
(factors × the linear metallicRoughness texture's B and G), occlusion (1 + strength (R − 1)),
emissive (factor × sRGB texture; KHR_materials_emissive_strength is already folded in by the
loader), the scratch perturbation Δ (spec eq. (18)–(22)) and the distribution's parameters:

- EXT_materials_scratched_anisotropy with ashikhmin-shirley or ward: ``exponents`` or
  ``wardRoughness``, the extension's ``rotation``;
- ggx (the extension's, or core glTF without it): α = roughness² (spec eq. (9)), with
  KHR_materials_anisotropy's strength, rotation and texture when present
  (α_t = mix(α, 1, s²), α_b = α; the texture's RG is a direction in (T, B), turned by
  anisotropyRotation and not by a KHR_texture_transform, its B multiplies the strength;
  :func:`burnish.conformance.model.lookup.khr_anisotropy`, spec eq. (10)).

Ward and GGX widths are floored at the model's ``ALPHA_MIN`` (1e-4), as the model's
:class:`~burnish.conformance.model.brdf.Material` does.

The model's :class:`~burnish.conformance.model.brdf.Material` holds scalars; textures make the
parameters vary per point, so :class:`FieldMaterial` carries arrays that broadcast against the
(points, samples) axes of the model's functions (all of them broadcast their parameters).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from burnish.conformance.model.brdf import ALPHA_MIN, DISTRIBUTIONS, Material
from burnish.conformance.model.distributions import d_ashikhmin_shirley, d_ggx, d_ward
from burnish.conformance.model.lookup import khr_anisotropy
from burnish.conformance.model.warp import MODES
from burnish.scene.model import Material as SceneMaterial

from .textures import SlotSampler, normal_texture_at, scratch_delta_at

_D = {"ashikhmin-shirley": d_ashikhmin_shirley, "ward": d_ward, "ggx": d_ggx}


@dataclass(frozen=True, eq=False)
class FieldMaterial(Material):
    """A model :class:`Material` whose ``params``, ``rotation``, ``base_color`` and ``metallic``
    are arrays over shading points, shaped to broadcast against (n, K) sample axes:
    params and rotation (n, 1), metallic (n, 1, 1), base_color (n, 1, 3)."""

    def __post_init__(self):
        if self.distribution not in DISTRIBUTIONS:
            raise ValueError(f"distribution {self.distribution!r} is not one of {DISTRIBUTIONS}")
        if self.deformation not in MODES:
            raise ValueError(f"deformation {self.deformation!r} is not one of {MODES}")
        d = _D[self.distribution]
        a, b = self.params
        if self.distribution != "ashikhmin-shirley":     # the model's floor on Ward and GGX widths
            a, b = np.maximum(a, ALPHA_MIN), np.maximum(b, ALPHA_MIN)
            object.__setattr__(self, "params", (a, b))
        object.__setattr__(self, "_d", lambda p: d(p, a, b))


class PreparedMaterial:
    """A scene material with its texture slots decoded once (see :mod:`.textures`)."""

    def __init__(self, material: SceneMaterial):
        self.material = material
        scratched = material.scratched
        anisotropy = material.anisotropy

        def slot(ref, decode):
            return SlotSampler(ref, decode) if ref is not None else None

        self.base_color = slot(material.base_color_texture, "srgb")
        self.metallic_roughness = slot(material.metallic_roughness_texture, "linear")
        self.normal = slot(material.normal_texture, "normal")
        self.occlusion = slot(material.occlusion_texture, "linear")
        self.emissive = slot(material.emissive_texture, "srgb")
        self.scratch = slot(scratched.scratch if scratched else None, "normal")
        self.anisotropy = slot(anisotropy.texture if anisotropy else None, "linear")
        self.distribution = scratched.distribution if scratched else "ggx"
        self.deformation = scratched.deformation if scratched else "none"
        self.energy_conserving = bool(scratched.energy_conserving) if scratched else False


@dataclass
class Inputs:
    """Per-point material inputs (n points)."""

    base_color: np.ndarray     # (n, 3) linear
    metallic: np.ndarray       # (n,)
    roughness: np.ndarray      # (n,)
    occlusion: np.ndarray      # (n,)
    emissive: np.ndarray       # (n, 3)
    delta: np.ndarray          # (n, 2) clamped Δ in (T, B)
    params: tuple              # ((n,), (n,)) distribution parameters
    rotation: np.ndarray       # (n,) anisotropy rotation θ, radians
    prepared: PreparedMaterial

    def model_material(self) -> FieldMaterial:
        """The model's material for these points, shaped for (n, K) sample axes."""
        p = self.prepared
        return FieldMaterial(distribution=p.distribution, params=tuple(a[:, None] for a in self.params),
                             rotation=self.rotation[:, None], deformation=p.deformation,
                             energy_conserving=p.energy_conserving, base_color=self.base_color[:, None, :],
                             metallic=self.metallic[:, None, None])


def material_inputs(prepared: PreparedMaterial, texcoords, count: int) -> Inputs:
    """Evaluate a prepared material at ``count`` points with TEXCOORD sets ``texcoords`` (list of (n, 2))."""
    m = prepared.material
    base = np.tile(np.asarray(m.base_color[:3], dtype=np.float64), (count, 1))
    if prepared.base_color is not None:
        base = base * prepared.base_color.sample(texcoords)[:, :3]
    metallic = np.full(count, float(m.metallic))
    roughness = np.full(count, float(m.roughness))
    if prepared.metallic_roughness is not None:
        mr = prepared.metallic_roughness.sample(texcoords)
        roughness, metallic = roughness * mr[:, 1], metallic * mr[:, 2]
    metallic, roughness = np.clip(metallic, 0.0, 1.0), np.clip(roughness, 0.0, 1.0)
    occlusion = np.ones(count)
    if prepared.occlusion is not None:
        occlusion = 1.0 + prepared.occlusion.ref.scale * (prepared.occlusion.sample(texcoords)[:, 0] - 1.0)
    emissive = np.tile(np.asarray(m.emissive, dtype=np.float64), (count, 1))
    if prepared.emissive is not None:
        emissive = emissive * prepared.emissive.sample(texcoords)[:, :3]
    delta = np.zeros((count, 2))
    if prepared.scratch is not None:
        delta = scratch_delta_at(prepared.scratch, texcoords)

    scratched = m.scratched
    if prepared.distribution == "ashikhmin-shirley":
        params = tuple(np.full(count, float(e)) for e in scratched.exponents)
        rotation = np.full(count, float(scratched.rotation))
    elif prepared.distribution == "ward":
        params = tuple(np.full(count, float(a)) for a in scratched.ward_roughness)
        rotation = np.full(count, float(scratched.rotation))
    else:
        params, rotation = _ggx_parameters(prepared, roughness, texcoords, count)
    return Inputs(base, metallic, roughness, occlusion, emissive, delta, params, rotation, prepared)


def _ggx_parameters(prepared, roughness, texcoords, count):
    """(α_t, α_b) and the rotation of GGX with optional KHR_materials_anisotropy; spec eq. (9)."""
    anisotropy = prepared.material.anisotropy
    if anisotropy is None:
        alpha = roughness * roughness
        return (alpha, alpha.copy()), np.zeros(count)
    texel = prepared.anisotropy.sample(texcoords)[:, :3] if prepared.anisotropy is not None else None
    alpha_t, alpha_b, axis = khr_anisotropy(roughness, float(anisotropy.strength), float(anisotropy.rotation), texel)
    return (alpha_t, alpha_b), np.arctan2(axis[:, 1], axis[:, 0])


def core_normal(prepared: PreparedMaterial, texcoords):
    """Tangent-space normal (n, 3) of the core normalTexture, or None without one."""
    if prepared.normal is None:
        return None
    return normal_texture_at(prepared.normal, texcoords)
