// Material inputs of the fragment stage: the texture slots (uniforms and fetches with
// KHR_texture_transform and MIRRORED_REPEAT, textures.glsl) and the scratch decode (texels.glsl)
// on top of the factors of material_factors.glsl, gathered into SurfaceParams for lobe.glsl.
// Which uniforms exist depends on the HAS_*_MAP defines. Fragment stage only: sampleSlot takes
// derivatives of the texture coordinates.

#include "material_factors.glsl"
#include "texels.glsl"
#include "textures.glsl"
#include "frame.glsl"

// Every texture slot: the sampler, its KHR_texture_transform as a 3×3 matrix (identity when
// absent), its TEXCOORD set and its MIRRORED_REPEAT axes (1 where mirrored; sampleSlot).
#if defined(HAS_BASE_COLOR_MAP)
uniform sampler2D u_Material_baseColorTexture;   // linear: gpu_data.texture_payload decodes sRGB on upload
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

#if defined(HAS_SCRATCH_MAP)
uniform sampler2D u_ScratchedAniso_scratchTexture;   // UNORM 8 or 16 bit, linear
#endif
#if defined(HAS_SCRATCH_MAP)
uniform mat3 u_ScratchedAniso_scratchUVTransform;
uniform int u_ScratchedAniso_scratchTexCoord;
uniform vec2 u_ScratchedAniso_scratchMirror;
uniform float u_ScratchedAniso_scratchScale;         // normalTextureInfo.scale
uniform vec2 u_ScratchedAniso_scratchRotation;       // (cos r, sin r), r = KHR_texture_transform.rotation
uniform vec2 u_ScratchedAniso_scratchScaleSign;      // signs of KHR_texture_transform.scale
#endif
#if defined(HAS_SCRATCH_MAP) && defined(USE_SCRATCH_FARFIELD)
// The far-field textures (spec §4.10, eq. (F11), viewer/scratch_moments.py), float32, trilinear
// with full mip chains, addressed like the scratch texture; moments of Δ before eq. (21), f the
// flat-core indicator. Read only where the footprint is minified (blend > 0); the scratch texture
// only where it is not fully (blend < 1).
uniform sampler2D u_ScratchedAniso_scratchMomentsA;  // (E[(1−f)Δx], E[(1−f)Δy], E[(1−f)Δx²], E[(1−f)Δy²])
uniform sampler2D u_ScratchedAniso_scratchMomentsB;  // (E[(1−f)ΔxΔy], w = E[f]), RG
uniform vec2 u_ScratchedAniso_scratchSize;           // base level of the scratch map, texels
#include "farfield.glsl"
#endif

#if defined(MATERIAL_ANISOTROPY) && defined(HAS_ANISOTROPY_MAP)
uniform sampler2D u_Anisotropy_texture;
uniform mat3 u_Anisotropy_UVTransform;
uniform int u_Anisotropy_texCoord;
uniform vec2 u_Anisotropy_mirror;
#endif

#if defined(HAS_NORMAL_MAP)
// Tangent-space normal of the core normalTexture (glTF 2.0 §3.9.3), unit length.
vec3 materialNormal(vec2 uv0, vec2 uv1)
{
    vec2 uv = slotUV(uv0, uv1, u_Material_normalTexCoord, u_Material_normalUVTransform);
    return normalize(decodeCoreNormal(sampleSlot(u_Material_normalTexture, uv, u_Material_normalMirror).rgb,
                                      u_Material_normalScale));
}
#endif

#if defined(HAS_SCRATCH_MAP) && !defined(USE_SCRATCH_FARFIELD)
// The clamped perturbation Δ in (T, B) of spec eq. (18)–(22) at this fragment.
vec2 scratchDelta(vec2 uv0, vec2 uv1)
{
    vec2 uv = slotUV(uv0, uv1, u_ScratchedAniso_scratchTexCoord, u_ScratchedAniso_scratchUVTransform);
    vec3 n = decodeTexel(sampleSlot(u_ScratchedAniso_scratchTexture, uv, u_ScratchedAniso_scratchMirror).rgb);
    vec2 delta = deltaFromNormal(n, u_ScratchedAniso_scratchScale);
    return clampDelta(rotateDelta(delta, u_ScratchedAniso_scratchRotation, u_ScratchedAniso_scratchScaleSign));
}
#endif

#if defined(HAS_SCRATCH_MAP) && defined(USE_SCRATCH_FARFIELD)
// Footprint blend of spec eq. (F10): 0 up to one texel per pixel (the per-texel Δ, exactly),
// 1 from two texels per pixel on (the footprint's moments), linear in the level of detail between.
// dx, dy are the footprint's axes in texels.
float farFieldBlend(vec2 dx, vec2 dy)
{
    float lod = 0.5 * log2(max(max(dot(dx, dx), dot(dy, dy)), 1e-30));   // GL 4.6 eq. (8.7), isotropic
    return clamp(lod, 0.0, 1.0);
}

// The footprint's axes scaled to the square of the same area (spec eq. (F10)): GL's isotropic
// level takes the longer axis, which at grazing angles averages Δ over far more texels than the
// pixel sees and over-widens the lobe; the far field reads its moments at the area's level.
void equalAreaFootprint(inout vec2 dx, inout vec2 dy)
{
    vec2 tx = dx * u_ScratchedAniso_scratchSize, ty = dy * u_ScratchedAniso_scratchSize;
    float longer2 = max(dot(tx, tx), dot(ty, ty));
    float area = abs(tx.x * ty.y - tx.y * ty.x);
    float shrink = longer2 > 0.0 ? sqrt(clamp(area / longer2, 0.0, 1.0)) : 1.0;
    dx *= shrink;
    dy *= shrink;
}

// Spec eq. (F10): the moments are read as FARFIELD_TAPS × FARFIELD_TAPS trilinear lookups at the
// centres of an N × N grid over the footprint, each with the footprint's axes times 1/(√3 N). A
// trilinear lookup at level k filters by a level-k texel (a box of 2^k base texels, variance
// 4^k/12 per axis) convolved with the bilinear tent (half-width 2^k, variance 4^k/6): 4^k/4. The
// grid's centres spread by W²(1 − 1/N²)/12 over a footprint W texels wide, and lookups at
// 2^k = W/(√3 N) add W²/(12 N²): together W²/12, the variance of the pixel's own box, which is
// what the footprint average integrates over (N = 1: one lookup at level log₂W − log₂√3). More
// taps give the box's shape as well as its variance: on the minification ladder at 8 : 1 under
// the studio, relative L1 against the footprint average 0.358 with one tap, 0.322 with 2 × 2
// (0.306 for the exact box of 32 × 32 base-level lookups); spec §4.10 has the cost. Default N = 1.
const float MOMENT_FOOTPRINT_SCALE = 0.57735026919;   // 1/√3
#if !defined(FARFIELD_TAPS)
#define FARFIELD_TAPS 1
#endif

// The filtered moment textures over the footprint (equal-area axes ex, ey in uv) by the N × N
// grid above: a = (E[(1−f)Δ], E[(1−f)Δx²], E[(1−f)Δy²]), b = (E[(1−f)ΔxΔy], w).
void footprintMoments(vec2 uv, vec2 ex, vec2 ey, out vec4 a, out vec2 b)
{
    vec2 gx = ex * (MOMENT_FOOTPRINT_SCALE / float(FARFIELD_TAPS));
    vec2 gy = ey * (MOMENT_FOOTPRINT_SCALE / float(FARFIELD_TAPS));
    a = vec4(0.0);
    b = vec2(0.0);
    for (int i = 0; i < FARFIELD_TAPS; ++i) {
        for (int j = 0; j < FARFIELD_TAPS; ++j) {
            vec2 cell = (vec2(i, j) + 0.5) / float(FARFIELD_TAPS) - 0.5;   // N = 1: the centre, 0
            vec2 t = uv + cell.x * ex + cell.y * ey;
            a += sampleSlotGrad(u_ScratchedAniso_scratchMomentsA, t, u_ScratchedAniso_scratchMirror, gx, gy);
            b += sampleSlotGrad(u_ScratchedAniso_scratchMomentsB, t, u_ScratchedAniso_scratchMirror, gx, gy).xy;
        }
    }
    float share = 1.0 / float(FARFIELD_TAPS * FARFIELD_TAPS);
    a *= share;
    b *= share;
}

// The two parts of this fragment's footprint in (T, B); spec eq. (F10)–(F12). Magnified
// (blend 0): the per-texel Δ of the scratch texture, exactly as scratchDelta of the per-texel
// program, Σ = 0 and no core. Each texture is read only where its part of the blend is used
// (explicit derivatives: the branches may differ between the fragments of a quad). llvmpipe runs
// both sides under a mask whatever the condition (farfield_bench --branch-probe), so there every
// fragment pays for the scratch lookup and all 2 N² moment lookups; spec §4.10 has the measured cost.
FootprintStatistics scratchStatistics(vec2 uv0, vec2 uv1)
{
    vec2 uv = slotUV(uv0, uv1, u_ScratchedAniso_scratchTexCoord, u_ScratchedAniso_scratchUVTransform);
    vec2 dx = dFdx(uv), dy = dFdy(uv);
    vec2 ex = dx, ey = dy;             // the equal-area footprint: the moments' level and the blend
    equalAreaFootprint(ex, ey);
    float blend = farFieldBlend(ex * u_ScratchedAniso_scratchSize, ey * u_ScratchedAniso_scratchSize);
    vec2 texelDelta = vec2(0.0);
    if (blend < 1.0) {   // scratchDelta of the per-texel program, with the derivatives taken above
        vec3 texel = decodeTexel(sampleSlotGrad(u_ScratchedAniso_scratchTexture, uv, u_ScratchedAniso_scratchMirror,
                                                dx, dy).rgb);
        texelDelta = clampDelta(rotateDelta(deltaFromNormal(texel, u_ScratchedAniso_scratchScale),
                                            u_ScratchedAniso_scratchRotation, u_ScratchedAniso_scratchScaleSign));
    }
    if (!(blend > 0.0)) return FootprintStatistics(0.0, texelDelta, vec3(0.0));   // the per-texel model
    vec4 a;
    vec2 b;
    footprintMoments(uv, ex, ey, a, b);
    return footprintStatistics(a, b, texelDelta, blend, u_ScratchedAniso_scratchRotation,
                               u_ScratchedAniso_scratchScaleSign);
}
#endif

MaterialInputs materialInputs(vec2 uv0, vec2 uv1)
{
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
    vec3 directionStrength = vec3(1.0, 0.0, 1.0);
#if defined(MATERIAL_ANISOTROPY) && defined(HAS_ANISOTROPY_MAP)
    directionStrength = anisotropyTexel(sampleSlot(u_Anisotropy_texture,
        slotUV(uv0, uv1, u_Anisotropy_texCoord, u_Anisotropy_UVTransform), u_Anisotropy_mirror).rgb);
#endif
    vec2 delta = vec2(0.0);
#if defined(HAS_SCRATCH_MAP) && defined(USE_SCRATCH_FARFIELD)
    FootprintStatistics footprint = scratchStatistics(uv0, uv1);
    delta = clampDelta(footprint.mu);
#elif defined(HAS_SCRATCH_MAP)
    delta = scratchDelta(uv0, uv1);
#endif
    vec3 emissive = u_Material_emissiveFactor;
#if defined(HAS_EMISSIVE_MAP)
    emissive *= sampleSlot(u_Material_emissiveTexture,
                           slotUV(uv0, uv1, u_Material_emissiveTexCoord, u_Material_emissiveUVTransform),
                           u_Material_emissiveMirror).rgb;
#endif
    float occlusion = 1.0;
#if defined(HAS_OCCLUSION_MAP)
    float ao = sampleSlot(u_Material_occlusionTexture,
                          slotUV(uv0, uv1, u_Material_occlusionTexCoord, u_Material_occlusionUVTransform),
                          u_Material_occlusionMirror).r;
    occlusion = 1.0 + u_Material_occlusionStrength * (ao - 1.0);
#endif
    MaterialInputs m = composeMaterial(baseColor, metallic, roughness, directionStrength, delta, emissive, occlusion);
#if defined(HAS_SCRATCH_MAP) && defined(USE_SCRATCH_FARFIELD)
    farFieldMixture(m.surface, footprint);   // once per fragment: every light and the environment see it
#endif
    return m;
}
