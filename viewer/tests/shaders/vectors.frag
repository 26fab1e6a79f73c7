// Test pass: evaluates one case of conformance/vectors/brdf.json per fragment with the viewer's
// own GLSL (no copy of the shading code). Fragment x = case index; inputs in u_Inputs, one
// RGBA32F texel per row. One of VECTORS_TEXELS, VECTORS_WARPS, VECTORS_BRDF, VECTORS_FRAMES,
// VECTORS_GGX, VECTORS_UV, VECTORS_SAMPLING, VECTORS_SCRATCH_LOOKUP, VECTORS_ANISOTROPY_LOOKUP,
// VECTORS_THRESHOLDS selects the section (format 2 of conformance/vectors/README.md).

#if defined(VECTORS_TEXELS) || defined(VECTORS_THRESHOLDS)
#include "texels.glsl"
#elif defined(VECTORS_FRAMES)
#include "frame.glsl"
#elif defined(VECTORS_GGX)
#include "anisotropy.glsl"
#elif defined(VECTORS_UV) || defined(VECTORS_SAMPLING)
#include "textures.glsl"
#elif defined(VECTORS_SCRATCH_LOOKUP)
#include "textures.glsl"
#include "texels.glsl"
#elif defined(VECTORS_ANISOTROPY_LOOKUP)
#include "textures.glsl"
#include "anisotropy.glsl"
#elif defined(VECTORS_WARPS) && !defined(DEFORMATION_NONE)
#include "deform.glsl"
#elif !defined(VECTORS_WARPS)
#include "lobe.glsl"
#endif

uniform sampler2D u_Inputs;
#if defined(VECTORS_TEXELS)
uniform sampler2D u_Texels8;    // RGB8 UNORM, the case's stored texel (8-bit cases)
uniform sampler2D u_Texels16;   // RGB16 UNORM (16-bit cases)
#endif
#if defined(VECTORS_SAMPLING) || defined(VECTORS_SCRATCH_LOOKUP) || defined(VECTORS_ANISOTROPY_LOOKUP)
uniform sampler2D u_Image;      // one image of the file, uploaded as the renderer uploads it
uniform vec2 u_Mirror;          // MIRRORED_REPEAT axes (the sampler clamps them)
#endif
#if defined(VECTORS_FRAMES)
uniform int u_Axis;             // which column of the frame this pass writes (0 T, 1 B, 2 N)
#endif

out vec4 o_result;

vec4 inputRow(int row)
{
    return texelFetch(u_Inputs, ivec2(int(gl_FragCoord.x), row), 0);
}

// Rows 2–4 of the lookup sections: the columns of the case's KHR_texture_transform matrix, as the
// renderer hands it to the shader (renderer._uv_transform).
mat3 caseTransform()
{
    return mat3(inputRow(2).xyz, inputRow(3).xyz, inputRow(4).xyz);
}

void main()
{
    ivec2 texel = ivec2(int(gl_FragCoord.x), 0);
#if defined(VECTORS_TEXELS)
    // row 0: (bits, scale, cos r, sin r), row 1: (sign x, sign y, -, -)
    vec4 a = inputRow(0);
    vec4 b = inputRow(1);
    vec3 unorm = a.x > 8.5 ? texelFetch(u_Texels16, texel, 0).rgb : texelFetch(u_Texels8, texel, 0).rgb;
    vec2 delta = clampDelta(rotateDelta(deltaFromNormal(decodeTexel(unorm), a.y), a.zw, b.xy));
    o_result = vec4(delta, 0.0, 0.0);
#elif defined(VECTORS_THRESHOLDS)
    // row 0: (n, scale)
    vec4 a = inputRow(0);
    o_result = vec4(clampDelta(deltaFromNormal(a.xyz, a.w)), 0.0, 0.0);
#elif defined(VECTORS_FRAMES)
    // rows: (normal, front), (tangent, w), (core normal-map value c/(2^b − 1), scale), (has map)
    vec4 r0 = inputRow(0), r1 = inputRow(1), r2 = inputRow(2), r3 = inputRow(3);
    mat3 frame = vertexFrame(r0.xyz, r1, r0.w > 0.5);
    if (r3.x > 0.5) frame = normalMappedFrame(frame, decodeCoreNormal(r2.xyz, r2.w));
    o_result = vec4(frame[u_Axis], 0.0);
#elif defined(VECTORS_GGX)
    // rows: (roughness, strength, rotation, has texel), (texel rgb)
    vec4 a = inputRow(0);
    vec3 ds = a.w > 0.5 ? anisotropyTexel(inputRow(1).rgb) : vec3(1.0, 0.0, 1.0);
    float r = clamp(a.x, 0.0, 1.0);
    o_result = anisotropyParameters(r * r, a.y, vec2(cos(a.z), sin(a.z)), ds);
#elif defined(VECTORS_UV)
    o_result = vec4(slotUV(inputRow(0).xy, vec2(0.0), 0, caseTransform()), 0.0, 0.0);
#elif defined(VECTORS_SAMPLING)
    o_result = sampleSlot(u_Image, inputRow(0).xy, u_Mirror);
#elif defined(VECTORS_SCRATCH_LOOKUP)
    // rows: (uv, scale, -), (cos r, sin r, sign x, sign y)
    vec4 a = inputRow(0), b = inputRow(1);
    vec3 n = decodeTexel(sampleSlot(u_Image, slotUV(a.xy, vec2(0.0), 0, caseTransform()), u_Mirror).rgb);
    o_result = vec4(clampDelta(rotateDelta(deltaFromNormal(n, a.z), b.xy, b.zw)), 0.0, 0.0);
#elif defined(VECTORS_ANISOTROPY_LOOKUP)
    // rows: (uv, roughness, strength), (rotation, -, -, -)
    vec4 a = inputRow(0), b = inputRow(1);
    vec3 ds = anisotropyTexel(sampleSlot(u_Image, slotUV(a.xy, vec2(0.0), 0, caseTransform()), u_Mirror).rgb);
    float r = clamp(a.z, 0.0, 1.0);
    o_result = anisotropyParameters(r * r, a.w, vec2(cos(b.x), sin(b.x)), ds);
#elif defined(VECTORS_WARPS)
    // row 0: h, row 1: Δ
    vec3 h = inputRow(0).xyz;
    vec2 delta = inputRow(1).xy;
#if defined(DEFORMATION_NONE)
    vec3 pz = vec3(h.xy, h.z * h.z);  // the identity: `none` compiles no deformation code
#else
    vec3 pz = unwarp(h, delta);
#endif
#if defined(ENERGY_CONSERVING)
    float factor = energyFactor(h, delta, pz.xy);
#else
    float factor = 1.0;
#endif
    o_result = vec4(pz.xy, factor, pz.z);
#else
    // rows: (l, metallic), (v, rotation), (Δ, params), (baseColor, -)
    vec4 r0 = inputRow(0), r1 = inputRow(1), r2 = inputRow(2), r3 = inputRow(3);
    SurfaceParams s;
    s.baseColor = r3.rgb;
    s.metallic = r0.w;
    s.alpha = r2.zw;
    s.anisotropy = vec2(cos(r1.w), sin(r1.w));
    s.delta = r2.xy;
#if defined(TECHNIQUE_NORMAL_MAP)
    s.tilt = tiltedFrame(s.delta);
#endif
    vec3 l = r0.xyz, v = r1.xyz;
    // The vectors' D is taken at h = normalize(l + v), or the pole where |l + v| ≤ 1e-6.
    vec3 sum = l + v;
    float len = length(sum);
    vec3 h = len > 1e-6 ? sum / len : vec3(0.0, 0.0, 1.0);
    o_result = vec4(D_Deformed(h, s), BRDF(l, v, s));
#endif
}
