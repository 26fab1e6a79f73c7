"""Planted bugs for the coverage matrix (conformance/README.md "Coverage of the inputs").

Each one is a renderer that ignores or misreads one input of the asset: a scene hook that
changes what the viewer is given, the way a loader or material setup with that bug would
(the viewer's shaders stay correct). The matrix names, for every input the renderers read, a
case whose pixels change when the input is read wrongly, and the mutant here (or in
:data:`burnish.conformance.mutants.MUTANTS`) that fails it; ``conformance/tests/
test_coverage_matrix.py`` renders each pair.

They are punctual proofs only: each changes environment shading too, but no environment-only
case is claimed for them (``environment=False`` keeps them out of that test, which covers
:data:`~burnish.conformance.mutants.ALL_MUTANTS`).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from burnish.scene.model import CLAMP_TO_EDGE, REPEAT

from . import Mutant


def _refs(material):
    """Every TextureRef of a material (core slots, the scratch map, the KHR anisotropy texture)."""
    refs = [material.base_color_texture, material.metallic_roughness_texture, material.normal_texture,
            material.occlusion_texture, material.emissive_texture,
            material.scratched.scratch if material.scratched else None,
            material.anisotropy.texture if material.anisotropy else None]
    return [ref for ref in refs if ref is not None]


def _each_material(change):
    def hook(scene):
        for material in scene.materials:
            change(material)
    return hook


def _each_scratched(change):
    return _each_material(lambda material: change(material.scratched) if material.scratched else None)


def _each_light(kind, change):
    def hook(scene):
        for light in scene.lights:
            if light.type == kind:
                change(light)
    return hook


def _wrap_all(mode):
    def hook(scene):
        for material in scene.materials:
            for ref in _refs(material):
                ref.texture.wrap_s = ref.texture.wrap_t = mode
    return hook


def _texcoord_0(material):
    for ref in _refs(material):
        ref.texcoord = 0


def _swap(pair):
    return (pair[1], pair[0])


def _reverse_direction(light):
    light.world = light.world @ np.diag([-1.0, 1.0, -1.0, 1.0])   # local −Z (and X, to stay a rotation) reversed


def _as_directional(light):
    light.type = "directional"


def _as_point(light):
    light.type = "point"


def _set(name, value):
    def change(obj):
        setattr(obj, name, value)
    return change


def _base_colour_white(material):
    material.base_color = (1.0, 1.0, 1.0, material.base_color[3])


def _deformation(old, new):
    def change(scratched):
        if scratched.deformation == old:
            scratched.deformation = new
    return change


def _ward_as_ashikhmin_shirley(scratched):
    if scratched.distribution == "ward":
        scratched.distribution = "ashikhmin-shirley"


def _swap_exponents(scratched):
    scratched.exponents = _swap(scratched.exponents)


def _swap_ward_roughness(scratched):
    scratched.ward_roughness = _swap(scratched.ward_roughness)


def _no_khr_strength(material):
    if material.anisotropy is not None:
        material.anisotropy.strength = 0.0


def _flip_khr_rotation(material):
    if material.anisotropy is not None:
        material.anisotropy.rotation = -material.anisotropy.rotation


def _no_khr_texture(material):
    if material.anisotropy is not None:
        material.anisotropy.texture = None


def _emissive_factor_white(material):
    if material.emissive_texture is not None or any(material.emissive):
        material.emissive = (1.0, 1.0, 1.0)


def _srgb_encode(linear):
    """IEC 61966-2-1's encoding (the inverse of the decode every renderer applies to base colour)."""
    return np.where(linear <= 0.0031308, 12.92 * linear, 1.055 * np.power(linear, 1.0 / 2.4) - 0.055)


def _base_colour_as_linear(material):
    """Codes whose sRGB decode is the stored value read as linear: the bug of skipping the sRGB decode."""
    ref = material.base_color_texture
    if ref is not None:
        image = ref.texture.image
        top = float(np.iinfo(image.dtype).max)
        encoded = image.astype(np.float64) / top
        encoded[..., :3] = _srgb_encode(encoded[..., :3])
        ref.texture = dataclasses.replace(ref.texture, image=np.rint(encoded * top).astype(image.dtype))


def _coverage(name, description, hook):
    return Mutant(name, description, scene_hook=hook, environment=False)


COVERAGE_MUTANTS = (
    _coverage("ignored-base-colour-factor", "baseColorFactor taken as white",
              _each_material(_base_colour_white)),
    _coverage("ignored-base-colour-texture", "baseColorTexture not sampled", _each_material(_set("base_color_texture", None))),
    _coverage("linear-base-colour-texture", "baseColorTexture read as linear data (its sRGB decode skipped)",
              _each_material(_base_colour_as_linear)),
    _coverage("ignored-metallic-factor", "metallicFactor taken as 1 (every material a metal)",
              _each_material(_set("metallic", 1.0))),
    _coverage("ignored-roughness-factor", "roughnessFactor taken as 1 (GGX's α = 1)",
              _each_material(_set("roughness", 1.0))),
    _coverage("ignored-metallic-roughness-texture", "metallicRoughnessTexture not sampled",
              _each_material(_set("metallic_roughness_texture", None))),
    _coverage("ignored-normal-scale", "normalTexture.scale taken as 1",
              _each_material(lambda m: _set("scale", 1.0)(m.normal_texture) if m.normal_texture else None)),
    _coverage("texcoord-0-always", "every texture reads TEXCOORD_0, whatever its texCoord", _each_material(_texcoord_0)),
    _coverage("ignored-energy-flag", "energyConserving taken as false (eq. (31) not applied)",
              _each_scratched(_set("energy_conserving", False))),
    _coverage("smooth-for-linear", "the smooth warp where deformation linear is asked",
              _each_scratched(_deformation("linear", "smooth"))),
    _coverage("deformed-despite-none", "deformation none read as smooth (the scratch map deforms anyway)",
              _each_scratched(_deformation("none", "smooth"))),
    _coverage("ward-as-ashikhmin-shirley", "distribution ward read as ashikhmin-shirley (default exponents)",
              _each_scratched(_ward_as_ashikhmin_shirley)),
    _coverage("swapped-exponents", "exponents read as [e_y, e_x]", _each_scratched(_swap_exponents)),
    _coverage("swapped-ward-roughness", "wardRoughness read as [α_y, α_x]", _each_scratched(_swap_ward_roughness)),
    _coverage("ignored-khr-anisotropy-strength", "KHR_materials_anisotropy strength taken as 0 (GGX isotropic)",
              _each_material(_no_khr_strength)),
    _coverage("flipped-khr-anisotropy-rotation", "KHR_materials_anisotropy rotation turned clockwise",
              _each_material(_flip_khr_rotation)),
    _coverage("ignored-khr-anisotropy-texture", "KHR_materials_anisotropy's anisotropyTexture not sampled "
              "(direction the tangent, strength the factor)", _each_material(_no_khr_texture)),
    _coverage("ignored-occlusion-texture", "occlusionTexture not sampled (no ambient occlusion)",
              _each_material(_set("occlusion_texture", None))),
    _coverage("ignored-emissive-factor", "emissiveFactor taken as white wherever a material emits",
              _each_material(_emissive_factor_white)),
    _coverage("ignored-emissive-texture", "emissiveTexture not sampled", _each_material(_set("emissive_texture", None))),
    _coverage("wrap-always-repeat", "every sampler's wrap mode taken as REPEAT", _wrap_all(REPEAT)),
    _coverage("wrap-always-clamp", "every sampler's wrap mode taken as CLAMP_TO_EDGE", _wrap_all(CLAMP_TO_EDGE)),
    _coverage("directional-light-reversed", "directional lights shine along their node's +Z",
              _each_light("directional", _reverse_direction)),
    _coverage("point-light-as-directional", "point lights lose their position and falloff (shine along −Z)",
              _each_light("point", _as_directional)),
    _coverage("spot-cone-ignored", "spot lights drawn as point lights (no cone)", _each_light("spot", _as_point)),
)


def planted_bug(name: str) -> Mutant:
    """A planted bug of the coverage matrix: one of :data:`COVERAGE_MUTANTS` or of ``ALL_MUTANTS``, by name."""
    from . import ALL_MUTANTS

    for mutant in ALL_MUTANTS + COVERAGE_MUTANTS:
        if mutant.name == name:
            return mutant
    raise KeyError(f"no mutant {name!r}; known: {', '.join(m.name for m in ALL_MUTANTS + COVERAGE_MUTANTS)}")
