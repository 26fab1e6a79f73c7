// Material factors: the uniforms of core glTF and of the extensions that are not textures, and
// the SurfaceParams they make (composeMaterial). No texture fetch and no derivative, so every
// stage may include it: the Gouraud vertex stage (gouraud.vert) uses materialFactors() alone,
// the fragment stage adds the texture slots of material.glsl. Uniform names carry their extension
// (u_Material_* core glTF, u_ScratchedAniso_* EXT_materials_scratched_anisotropy,
// u_Anisotropy_* KHR_materials_anisotropy).

#include "math.glsl"
#include "lobe.glsl"
#include "anisotropy.glsl"

// Spec §3.2: Ward and GGX widths below α_min are raised to it before eq. (7), (8), (15), (35), (36):
// roughness 0 makes eq. (8) a delta function, and below ~1e-19 α_x α_y underflows (∞·0).
const float ALPHA_MIN = 1e-4;

uniform vec4 u_Material_baseColorFactor;
uniform float u_Material_metallicFactor;
uniform float u_Material_roughnessFactor;
uniform vec3 u_Material_emissiveFactor;
uniform float u_Material_alphaCutoff;

#if defined(MATERIAL_SCRATCHED_ANISOTROPY) && defined(DISTRIBUTION_ASHIKHMIN_SHIRLEY)
uniform vec2 u_ScratchedAniso_exponents;
#endif
#if defined(MATERIAL_SCRATCHED_ANISOTROPY) && defined(DISTRIBUTION_WARD)
uniform vec2 u_ScratchedAniso_wardRoughness;
#endif
#if defined(MATERIAL_SCRATCHED_ANISOTROPY) && !defined(DISTRIBUTION_GGX)
uniform float u_ScratchedAniso_rotation;         // radians CCW from T (spec eq. (3))
#endif
#if defined(MATERIAL_ANISOTROPY)
uniform float u_Anisotropy_strength;
uniform vec2 u_Anisotropy_rotation;              // (cos, sin) of anisotropyRotation
#endif

struct MaterialInputs {
    SurfaceParams surface;
    vec3 emissive;
    float occlusion;   // applies to environment light only (glTF core)
    float alpha;
};

// The material from the factors times what the textures gave: baseColor (factor × texel),
// metallic and roughness (factor × texel), the anisotropy texel's (direction, strength) or
// (1, 0, 1), the scratch perturbation Δ (0 without a scratch map), emissive and occlusion.
MaterialInputs composeMaterial(vec4 baseColor, float metallic, float roughness, vec3 directionStrength,
                               vec2 delta, vec3 emissive, float occlusion)
{
    MaterialInputs m;
    m.surface.baseColor = baseColor.rgb;
    m.surface.metallic = clamp(metallic, 0.0, 1.0);
    m.alpha = baseColor.a;

#if defined(MATERIAL_SCRATCHED_ANISOTROPY) && defined(DISTRIBUTION_ASHIKHMIN_SHIRLEY)
    m.surface.alpha = u_ScratchedAniso_exponents;
#elif defined(MATERIAL_SCRATCHED_ANISOTROPY) && defined(DISTRIBUTION_WARD)
    m.surface.alpha = max(u_ScratchedAniso_wardRoughness, vec2(ALPHA_MIN));
#else
    // GGX (core glTF or the extension with distribution "ggx"): α = roughness²; spec eq. (9).
    float r = clamp(roughness, 0.0, 1.0);
    m.surface.alpha = vec2(r * r);
#endif

#if defined(MATERIAL_SCRATCHED_ANISOTROPY) && !defined(DISTRIBUTION_GGX)
    m.surface.anisotropy = vec2(cos(u_ScratchedAniso_rotation), sin(u_ScratchedAniso_rotation));
#elif defined(MATERIAL_ANISOTROPY)
    // KHR_materials_anisotropy: direction and strength; α_t = mix(α, 1, s²), α_b = α; spec eq. (9), (10).
    vec4 anisotropy = anisotropyParameters(m.surface.alpha.y, u_Anisotropy_strength, u_Anisotropy_rotation,
                                           directionStrength);
    m.surface.alpha.x = anisotropy.x;
    m.surface.anisotropy = anisotropy.zw;
#else
    m.surface.anisotropy = vec2(1.0, 0.0);
#endif
#if defined(DISTRIBUTION_GGX)
    m.surface.alpha = max(m.surface.alpha, vec2(ALPHA_MIN));
#endif

    m.surface.delta = delta;
#if defined(USE_SCRATCH_FARFIELD)
    m.surface.farFieldScale = 1.0;   // material.glsl widens the lobe per fragment (farfield.glsl)
    m.surface.coreShare = 0.0;       // ... and adds the footprint's flat core
    m.surface.coreAlpha = m.surface.alpha;
    m.surface.coreAnisotropy = m.surface.anisotropy;
    // Both parts of the rest the one lobe, ½ D + ½ D = D (farfield.glsl gives them their weights).
    m.surface.restAlpha = m.surface.alpha.xyxy;
    m.surface.restAnisotropy = m.surface.anisotropy.xyxy;
    m.surface.restScale = vec2(0.5);
#endif
#if defined(TECHNIQUE_NORMAL_MAP)
    m.surface.tilt = tiltedFrame(m.surface.delta);
#endif
    m.emissive = emissive;
    m.occlusion = occlusion;
    return m;
}

// The material of the factors alone (no texture): what a per-vertex stage can evaluate.
MaterialInputs materialFactors()
{
    return composeMaterial(u_Material_baseColorFactor, u_Material_metallicFactor, u_Material_roughnessFactor,
                           vec3(1.0, 0.0, 1.0), vec2(0.0), u_Material_emissiveFactor, 1.0);
}
