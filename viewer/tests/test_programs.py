"""Variant selection: each program carries only what its material uses (STYLE.md, issue 4).

The source handed to the driver is inspected after programs.build_source has resolved the
includes and the conditional directives, so what is checked is exactly what is compiled.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from burnish.scene.model import Anisotropy, Material, ScratchedAnisotropy, Texture, TextureRef
from burnish.viewer.programs import (SHADER_DIR, ProgramCache, ShaderError, ShadingOptions, build_source,
                                     material_defines)

DEFORMATION_FUNCTIONS = ("rayRatio", "unwarp", "unwarpLinear", "unwarpSmooth", "warpLinear", "warpSmooth",
                         "jacobianLinear", "jacobianSmooth", "jacobianUnwarpSmooth", "energyFactor",
                         "preimageSmooth", "unwarpSmoothNewton")
D_FUNCTIONS = {"ashikhmin-shirley": "D_AshikhminShirley", "ward": "D_Ward", "ggx": "D_GGX"}
V_FUNCTIONS = {"ashikhmin-shirley": "V_AshikhminShirley", "ward": "V_Ward", "ggx": "V_GGX"}
SAMPLERS = {"ashikhmin-shirley": "sampleAshikhminShirley", "ward": "sampleWard", "ggx": "sampleGGX"}


def _scratch() -> TextureRef:
    return TextureRef(Texture(np.full((2, 2, 3), 128, np.uint8)))


def ext_material(distribution="ashikhmin-shirley", deformation="smooth", ec=False, scratch=True) -> Material:
    return Material(scratched=ScratchedAnisotropy(distribution=distribution, deformation=deformation,
                                                  energy_conserving=ec, scratch=_scratch() if scratch else None))


def functions(defines) -> set[str]:
    """Names of the functions defined in the assembled fragment source (comments stripped)."""
    text = re.sub(r"//[^\n]*", "", build_source("surface.frag", defines).text)
    return set(re.findall(r"^\s*(?:float|vec[234]|mat3|bool|void)\s+(\w+)\s*\(", text, re.MULTILINE))


def test_core_material_compiles_no_deformation_code():
    defines = material_defines(Material(), ShadingOptions(use_ibl=True))
    assert defines == tuple(sorted(defines))
    assert not any(d.startswith(("MATERIAL_SCRATCHED", "DEFORMATION_", "TECHNIQUE_")) for d in defines)
    names = functions(defines)
    assert names.isdisjoint(DEFORMATION_FUNCTIONS), names & set(DEFORMATION_FUNCTIONS)
    assert "D_GGX" in names and "D_AshikhminShirley" not in names and "D_Ward" not in names
    assert "scratchDelta" not in names and "tiltedFrame" not in names


@pytest.mark.parametrize("distribution", ["ashikhmin-shirley", "ward", "ggx"])
def test_each_distribution_compiles_only_its_own_terms(distribution):
    for technique in ("mdf", "normal-map", "none"):
        defines = material_defines(ext_material(distribution), ShadingOptions(technique, use_ibl=True))
        names = functions(defines)
        for other, d in D_FUNCTIONS.items():
            assert (d in names) == (other == distribution), (technique, d, defines)
            assert (V_FUNCTIONS[other] in names) == (other == distribution), (technique, other)
            assert (SAMPLERS[other] in names) == (other == distribution), (technique, other)


@pytest.mark.parametrize("mode, present, absent", [
    ("none", (), DEFORMATION_FUNCTIONS),
    ("linear", ("rayRatio", "unwarpLinear", "warpLinear", "jacobianLinear"),
     ("unwarpSmooth", "warpSmooth", "jacobianSmooth", "jacobianUnwarpSmooth", "energyFactor")),
    # With IBL the smooth sampler inverts the normative unwarp (preimageSmooth, its Jacobian);
    # the forward smooth warp belongs to the exact-inverse comparison variant only.
    ("smooth", ("rayRatio", "unwarpSmooth", "preimageSmooth", "jacobianUnwarpSmooth"),
     ("unwarpLinear", "warpLinear", "jacobianLinear", "warpSmooth", "jacobianSmooth", "energyFactor")),
])
def test_each_deformation_mode_compiles_only_its_own_warp(mode, present, absent):
    defines = material_defines(ext_material(deformation=mode), ShadingOptions(use_ibl=True))
    assert f"DEFORMATION_{mode.upper()}" in defines
    names = functions(defines)
    assert set(present) <= names, set(present) - names
    assert names.isdisjoint(absent), names & set(absent)


def test_energy_conserving_flag_adds_only_the_jacobian_factor():
    plain = functions(material_defines(ext_material(deformation="smooth"), ShadingOptions()))
    ec = functions(material_defines(ext_material(deformation="smooth", ec=True), ShadingOptions()))
    assert ec - plain == {"energyFactor", "jacobianUnwarpSmooth"}


def test_techniques_select_their_variants():
    material = ext_material()
    nm = material_defines(material, ShadingOptions("normal-map"))
    none = material_defines(material, ShadingOptions("none"))
    assert "TECHNIQUE_NORMAL_MAP" in nm and not any(d.startswith("DEFORMATION_") for d in nm)
    assert functions(nm).isdisjoint(DEFORMATION_FUNCTIONS) and "tiltedFrame" in functions(nm)
    assert {"TECHNIQUE_NONE", "DEFORMATION_NONE"} <= set(none) and "HAS_SCRATCH_MAP" not in none
    assert functions(none).isdisjoint(DEFORMATION_FUNCTIONS) and "scratchDelta" not in functions(none)
    # The deformation override (the viewer's D key) replaces the material's mode.
    assert "DEFORMATION_LINEAR" in material_defines(material, ShadingOptions(deformation="linear"))
    # No scratch texture: Δ = 0, so every mode compiles as `none`.
    assert "DEFORMATION_NONE" in material_defines(ext_material(scratch=False), ShadingOptions())


def test_texture_and_feature_defines():
    ref = _scratch()
    material = Material(base_color_texture=ref, metallic_roughness_texture=ref, normal_texture=ref,
                        occlusion_texture=ref, emissive_texture=ref, alpha_mode="MASK",
                        anisotropy=Anisotropy(0.5, 0.1, ref))
    defines = material_defines(material, ShadingOptions(use_ibl=True, use_punctual=False))
    assert set(defines) == {"DISTRIBUTION_GGX", "MATERIAL_ANISOTROPY", "HAS_ANISOTROPY_MAP", "HAS_BASE_COLOR_MAP",
                            "HAS_METALLIC_ROUGHNESS_MAP", "HAS_NORMAL_MAP", "HAS_OCCLUSION_MAP",
                            "HAS_EMISSIVE_MAP", "ALPHA_MODE_MASK", "USE_IBL", "MATERIAL_DIFFUSE"}
    # KHR_materials_anisotropy is only a fallback when the extension picks AS or Ward.
    aniso_fallback = ext_material()
    aniso_fallback.anisotropy = Anisotropy(0.5)
    assert "MATERIAL_ANISOTROPY" not in material_defines(aniso_fallback, ShadingOptions())


def test_diffuse_environment_samples_only_where_f_d_can_be_nonzero():
    """MATERIAL_DIFFUSE (the diffuse term's own environment samples, ibl.glsl) for metallic < 1 or
    a metallic texture, under environment light only; a metal, a black base colour and punctual
    light alone compile without it, and without its functions."""
    ibl = ShadingOptions(use_ibl=True)
    metal = material_defines(Material(metallic=1.0), ibl)
    assert "MATERIAL_DIFFUSE" not in metal
    assert functions(metal).isdisjoint({"sampleCosine", "diffuseBRDF"})
    for material in (Material(metallic=0.0), Material(metallic=0.999), Material(metallic_roughness_texture=_scratch())):
        defines = material_defines(material, ibl)
        assert "MATERIAL_DIFFUSE" in defines, material
        assert {"sampleCosine", "diffuseBRDF"} <= functions(defines)
    assert "MATERIAL_DIFFUSE" not in material_defines(Material(base_color=(0.0, 0.0, 0.0, 1.0), metallic=0.0), ibl)
    assert "MATERIAL_DIFFUSE" not in material_defines(Material(metallic=0.0), ShadingOptions())


def test_no_feature_is_a_runtime_boolean_uniform():
    for path in SHADER_DIR.glob("*.*"):
        assert not re.search(r"uniform\s+bool", path.read_text()), path.name


def test_program_cache_compiles_each_define_set_once(ctx):
    cache = ProgramCache(ctx)
    try:
        a = cache.get("surface.vert", "surface.frag", material_defines(Material(), ShadingOptions()))
        b = cache.get("surface.vert", "surface.frag", tuple(reversed(material_defines(Material(), ShadingOptions()))))
        assert a is b and len(cache) == 1
        # The three techniques share the program of a material without the extension.
        for technique in ("normal-map", "none"):
            cache.get("surface.vert", "surface.frag", material_defines(Material(), ShadingOptions(technique)))
        assert len(cache) == 1
        for distribution in D_FUNCTIONS:
            for technique in ("mdf", "normal-map", "none"):
                cache.get("surface.vert", "surface.frag",
                          material_defines(ext_material(distribution, ec=True), ShadingOptions(technique, use_ibl=True)))
        assert len(cache) == 1 + 3 * 3
    finally:
        cache.release()


def test_preprocessor_rules(tmp_path):
    (tmp_path / "stage.frag").write_text(
        '#include "part.glsl"\n#if defined(A) && !(defined(B) || defined C)\nint a;\n#elif defined(B)\nint b;\n'
        "#else\nint c;\n#endif\n")
    (tmp_path / "part.glsl").write_text('#include "part.glsl"\nint part;\n')
    code = lambda defines: [line for line in build_source("stage.frag", defines, (tmp_path,)).text.splitlines()  # noqa: E731
                            if line.startswith("int")]
    assert code(("A",)) == ["int part;", "int a;"]          # and part.glsl only once
    assert code(("A", "B")) == ["int part;", "int b;"]
    assert code(("C",)) == ["int part;", "int c;"]
    (tmp_path / "bad.frag").write_text("#if X > 1\n#endif\n")
    with pytest.raises(ShaderError, match="unsupported #if"):
        build_source("bad.frag", (), (tmp_path,))
    (tmp_path / "bare.frag").write_text("#if X\n#endif\n")
    with pytest.raises(ShaderError, match="only defined"):
        build_source("bare.frag", (), (tmp_path,))
    (tmp_path / "error.frag").write_text('#ifndef NEED\n#error "NEED is required"\n#endif\n')
    with pytest.raises(ShaderError, match="NEED is required"):
        build_source("error.frag", (), (tmp_path,))
    assert "#define NEED" in build_source("error.frag", ("NEED",), (tmp_path,)).text


#: GLSL 4.10 §8.13.1: the derivative functions exist in the fragment stage only; a vertex stage
#: that calls one (or defines a function that does) fails to compile.
DERIVATIVES = re.compile(r"\b(dFdx|dFdy|fwidth)\s*\(")


@pytest.mark.parametrize("material", [
    ext_material("ashikhmin-shirley"), ext_material("ward", "linear", ec=True),
    Material(roughness=0.4, anisotropy=Anisotropy(0.5, 0.3, TextureRef(Texture(np.zeros((2, 2, 3), np.uint8))))),
    Material(base_color_texture=_scratch(), normal_texture=_scratch(), emissive_texture=_scratch()),
], ids=["as-smooth", "ward-linear-ec", "ggx-khr-anisotropy-map", "core-textured"])
def test_gouraud_vertex_stage_has_no_derivatives_and_compiles(gl, material):
    """gouraud.vert (per-vertex lighting, Fig. 11's unit) for materials with and without textures:
    its assembled source holds no derivative call (material_factors.glsl, not material.glsl's
    sampleSlot, which merging textures.glsl into it once broke), and the driver compiles it."""
    from burnish.viewer.programs import gouraud_defines

    defines = gouraud_defines(material, ShadingOptions())
    text = re.sub(r"//[^\n]*", "", build_source("gouraud.vert", defines).text)
    assert not DERIVATIVES.search(text), DERIVATIVES.search(text).group(0)
    cache = ProgramCache(gl)
    try:
        cache.get("gouraud.vert", "gouraud.frag", defines)
    finally:
        cache.release()
