// Material inputs: uniforms, texture fetches with KHR_texture_transform, and the scratch decode
// (texels.glsl), gathered into SurfaceParams for lobe.glsl. Uniform names carry their extension
// (u_Material_* core glTF, u_ScratchedAniso_* EXT_materials_scratched_anisotropy,
// u_Anisotropy_* KHR_materials_anisotropy); which exist depends on the HAS_*_MAP defines.

#include "math.glsl"
#include "lobe.glsl"
#include "texels.glsl"
#include "textures.glsl"
#include "frame.glsl"
#include "anisotropy.glsl"

// Spec §3.2: Ward and GGX widths below α_min are raised to it before eq. (7), (8), (15), (35), (36):
// roughness 0 makes eq. (8) a delta function, and below ~1e-19 α_x α_y underflows (∞·0).
const float ALPHA_MIN = 1e-4;

uniform vec4 u_Material_baseColorFactor;
uniform float u_Material_metallicFactor;
uniform float u_Material_roughnessFactor;
uniform vec3 u_Material_emissiveFactor;
uniform float u_Material_alphaCutoff;

// Every texture slot: the sampler, its KHR_texture_transform as a 3×3 matrix (identity when
// absent), its TEXCOORD set and its MIRRORED_REPEAT axes (1 where mirrored; sampleSlot).
#if defined(HAS_BASE_COLOR_MAP)
uniform sampler2D u_Material_baseColorTexture;   // linear: renderer.py decodes sRGB on upload
uniform mat3 u_Material_baseColorUVTransform;
uniform int u_Material_baseColorTexCoord;
uniform vec2 u_Material_baseColorMirror;
#endif
#if defined(HAS_METALLIC_ROUGHNESS_MAP)
uniform sampler2D u_Material_metallicRoughnessTexture;
uniform mat3 u_Material_metallicRoughnessUVTransform;
uniform int u_Material_metallicRoughnessTexCoord;
uniform vec2 u_Material_metallicRoughnessMirror;
#endif
#if defined(HAS_NORMAL_MAP)
uniform sampler2D u_Material_normalTexture;
uniform mat3 u_Material_normalUVTransform;
uniform int u_Material_normalTexCoord;
uniform vec2 u_Material_normalMirror;
uniform float u_Material_normalScale;
#endif
#if defined(HAS_OCCLUSION_MAP)
uniform sampler2D u_Material_occlusionTexture;
uniform mat3 u_Material_occlusionUVTransform;
uniform int u_Material_occlusionTexCoord;
uniform vec2 u_Material_occlusionMirror;
uniform float u_Material_occlusionStrength;
#endif
#if defined(HAS_EMISSIVE_MAP)
uniform sampler2D u_Material_emissiveTexture;    // linear: decoded on upload
uniform mat3 u_Material_emissiveUVTransform;
uniform int u_Material_emissiveTexCoord;
uniform vec2 u_Material_emissiveMirror;
#endif

#if defined(MATERIAL_SCRATCHED_ANISOTROPY) && defined(DISTRIBUTION_ASHIKHMIN_SHIRLEY)
uniform vec2 u_ScratchedAniso_exponents;
#endif
#if defined(MATERIAL_SCRATCHED_ANISOTROPY) && defined(DISTRIBUTION_WARD)
uniform vec2 u_ScratchedAniso_wardRoughness;
#endif
#if defined(MATERIAL_SCRATCHED_ANISOTROPY) && !defined(DISTRIBUTION_GGX)
uniform float u_ScratchedAniso_rotation;         // radians CCW from T (spec eq. (3))
#endif
#if defined(HAS_SCRATCH_MAP)
uniform sampler2D u_ScratchedAniso_scratchTexture;   // UNORM 8 or 16 bit, linear
uniform mat3 u_ScratchedAniso_scratchUVTransform;
uniform int u_ScratchedAniso_scratchTexCoord;
uniform vec2 u_ScratchedAniso_scratchMirror;
uniform float u_ScratchedAniso_scratchScale;         // normalTextureInfo.scale
uniform vec2 u_ScratchedAniso_scratchRotation;       // (cos r, sin r), r = KHR_texture_transform.rotation
uniform vec2 u_ScratchedAniso_scratchScaleSign;      // signs of KHR_texture_transform.scale
#endif

#if defined(MATERIAL_ANISOTROPY)
uniform float u_Anisotropy_strength;
uniform vec2 u_Anisotropy_rotation;              // (cos, sin) of anisotropyRotation
#if defined(HAS_ANISOTROPY_MAP)
uniform sampler2D u_Anisotropy_texture;
uniform mat3 u_Anisotropy_UVTransform;
uniform int u_Anisotropy_texCoord;
uniform vec2 u_Anisotropy_mirror;
#endif
#endif

struct MaterialInputs {
    SurfaceParams surface;
    vec3 emissive;
    float occlusion;   // applies to environment light only (glTF core)
    float alpha;
};

#if defined(HAS_NORMAL_MAP)
// Tangent-space normal of the core normalTexture (glTF 2.0 §3.9.3), unit length.
vec3 materialNormal(vec2 uv0, vec2 uv1)
{
    vec2 uv = slotUV(uv0, uv1, u_Material_normalTexCoord, u_Material_normalUVTransform);
    return normalize(decodeCoreNormal(sampleSlot(u_Material_normalTexture, uv, u_Material_normalMirror).rgb,
                                      u_Material_normalScale));
}
#endif

#if defined(HAS_SCRATCH_MAP)
// The clamped perturbation Δ in (T, B) of spec eq. (18)–(22) at this fragment.
vec2 scratchDelta(vec2 uv0, vec2 uv1)
{
    vec2 uv = slotUV(uv0, uv1, u_ScratchedAniso_scratchTexCoord, u_ScratchedAniso_scratchUVTransform);
    vec3 n = decodeTexel(sampleSlot(u_ScratchedAniso_scratchTexture, uv, u_ScratchedAniso_scratchMirror).rgb);
    vec2 delta = deltaFromNormal(n, u_ScratchedAniso_scratchScale);
    return clampDelta(rotateDelta(delta, u_ScratchedAniso_scratchRotation, u_ScratchedAniso_scratchScaleSign));
}
#endif

MaterialInputs materialInputs(vec2 uv0, vec2 uv1)
{
    MaterialInputs m;
    vec4 baseColor = u_Material_baseColorFactor;
#if defined(HAS_BASE_COLOR_MAP)
    baseColor *= sampleSlot(u_Material_baseColorTexture,
                            slotUV(uv0, uv1, u_Material_baseColorTexCoord, u_Material_baseColorUVTransform),
                            u_Material_baseColorMirror);
#endif
    float metallic = u_Material_metallicFactor;
    float roughness = u_Material_roughnessFactor;
#if defined(HAS_METALLIC_ROUGHNESS_MAP)
    vec4 mr = sampleSlot(u_Material_metallicRoughnessTexture,
                         slotUV(uv0, uv1, u_Material_metallicRoughnessTexCoord, u_Material_metallicRoughnessUVTransform),
                         u_Material_metallicRoughnessMirror);
    roughness *= mr.g;
    metallic *= mr.b;
#endif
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
    vec3 directionStrength = vec3(1.0, 0.0, 1.0);
#if defined(HAS_ANISOTROPY_MAP)
    directionStrength = anisotropyTexel(sampleSlot(u_Anisotropy_texture,
        slotUV(uv0, uv1, u_Anisotropy_texCoord, u_Anisotropy_UVTransform), u_Anisotropy_mirror).rgb);
#endif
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

#if defined(HAS_SCRATCH_MAP)
    m.surface.delta = scratchDelta(uv0, uv1);
#else
    m.surface.delta = vec2(0.0);
#endif
#if defined(TECHNIQUE_NORMAL_MAP)
    m.surface.tilt = tiltedFrame(m.surface.delta);
#endif

    m.emissive = u_Material_emissiveFactor;
#if defined(HAS_EMISSIVE_MAP)
    m.emissive *= sampleSlot(u_Material_emissiveTexture,
                             slotUV(uv0, uv1, u_Material_emissiveTexCoord, u_Material_emissiveUVTransform),
                             u_Material_emissiveMirror).rgb;
#endif
    m.occlusion = 1.0;
#if defined(HAS_OCCLUSION_MAP)
    float ao = sampleSlot(u_Material_occlusionTexture,
                          slotUV(uv0, uv1, u_Material_occlusionTexCoord, u_Material_occlusionUVTransform),
                          u_Material_occlusionMirror).r;
    m.occlusion = 1.0 + u_Material_occlusionStrength * (ao - 1.0);
#endif
    return m;
}
