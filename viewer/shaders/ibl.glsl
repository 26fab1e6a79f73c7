// Environment lighting (environment.glsl holds the map). Specular: importance sampling of the
// compiled lobe (sampling.glsl; the deformed MDF under `mdf`) with filtered importance sampling
// from the mip-mapped map (Křivánek & Colbert 2008), or multiple importance sampling of the lobe
// and the map (USE_IBL_MIS, the default). Diffuse (MATERIAL_DIFFUSE, materials with metallic < 1
// somewhere): the same integral of f_d, spec eq. (16), over cosine-weighted directions (and, under
// MIS, the map's), with its Fresnel weight 1 − F(VoH) at each direction's own half vector as the
// model's brdf has it. A precomputed irradiance cannot carry that weight, which depends on l and
// v together; SH9 irradiance times 1 − F(NoV) was 11.7 % too bright on a dark dielectric under the
// outdoor sun (1 − F(NoV) alone: 21.6 % too dark; SH9's ringing: 42 % too bright).

#include "math.glsl"
#include "lobe.glsl"
#include "sampling.glsl"
#include "environment.glsl"

uniform int u_Environment_sampleCount;    // specular samples per shading point
#if !defined(USE_IBL_UNFILTERED) && !defined(USE_IBL_MIS)
// Křivánek & Colbert 2008 eq. (13) add a bias of about one level, so that neighbouring
// samples' footprints overlap and few samples stay smooth; renderer.py sets it
// (RenderSettings.lod_bias).
uniform float u_Environment_lodBias;
#endif
// The equirect texel shrinks like sin θ towards the poles; below this the pole row's texels are
// treated as this size (the row is one point anyway).
const float EQUIRECT_MIN_SIN = 1e-3;

// Mip level whose texel matches one of n samples' share of the lobe: ½ log2(Ω_s/Ω_p) + bias with
// Ω_s = 1/(n pdf) and Ω_p = 2π² sin θ/(W H), the solid angle of an equirect texel at d.
float filteredLod(float pdfL, vec3 d, int n)
{
#if defined(USE_IBL_UNFILTERED) || defined(USE_IBL_MIS)
    return 0.0;  // unfiltered importance sampling: bilinear lookups of level 0, as the reference
#else
    float sinTheta = max(sqrt(max(1.0 - d.y * d.y, 0.0)), EQUIRECT_MIN_SIN);
    float omegaS = 1.0 / (float(n) * pdfL);
    float omegaP = 2.0 * PI * PI * sinTheta / (u_Environment_size.x * u_Environment_size.y);
    return clamp(0.5 * log2(omegaS / omegaP) + u_Environment_lodBias, 0.0, u_Environment_maxLod);
#endif
}

// The i-th point of the N-point Hammersley set, (radical inverse of i, (i + ½)/N): the same set
// at every pixel, so the image is smooth and deterministic (Křivánek & Colbert 2008).
vec2 hammersley(int i, int n)
{
    float radical = float(bitfieldReverse(uint(i))) * 2.3283064365386963e-10;  // / 2^32
    return vec2(radical, (float(i) + 0.5) / float(n));
}

#if defined(USE_IBL_MIS)
// PCG2D (Jarzynski & Olano 2020, "Hash Functions for GPU Rendering", JCGT 9(3)): two 32-bit
// hashes of two 32-bit inputs, good enough to decorrelate neighbouring pixels.
uvec2 pcg2d(uvec2 v)
{
    v = v * 1664525u + 1013904223u;
    v.x += v.y * 1664525u;
    v.y += v.x * 1664525u;
    v = v ^ (v >> 16u);
    v.x += v.y * 1664525u;
    v.y += v.x * 1664525u;
    return v ^ (v >> 16u);
}

// The top 24 bits of a hash as a float in [0, 1).
vec2 unitFloats(uvec2 bits)
{
    return vec2(bits >> 8u) * (1.0 / 16777216.0);
}

// Cranley–Patterson rotation (Cranley & Patterson 1976) of the Hammersley set: the point set
// shifted by a per-pixel offset modulo 1. Every pixel keeps a low-discrepancy set, but the sets
// of neighbouring pixels differ, so the quadrature error of a sharp lobe or a small light no
// longer repeats across the image (bands, a bias that supersampling cannot average) and becomes
// noise of zero mean. The offset is a hash of the framebuffer pixel: the same inputs still give
// the same image.
vec2 rotatedHammersley(int i, int n, vec2 offset)
{
    return fract(hammersley(i, n) + offset);
}
#endif

#if defined(MATERIAL_DIFFUSE)
// Share of cosine-weighted samples for the diffuse term, beside the N specular ones: N_c = N/4.
// f_d L NoL is smooth but for the map's bright spots, which the map's own samples find under MIS.
// On dielectric-grazing-outdoor-env-only (a sun over a dark plate, 512 samples) the diffuse part
// then differs from the 1024-sample reference's by 2.3 % relative L1 (both estimates' noise; mean
// 0.04 %), no pixel failing, for +21 % frame time on that plate.
const float COSINE_SHARE = 0.25;

int cosineSampleCount(int n)
{
    return max(int(float(n) * COSINE_SHARE), 1);
}

// f_d(l, v) of spec eq. (16) at l's own half vector (the caller checked NoL > 0 and NoV > 0;
// eq. (17): 0 where |l + v|² ≤ 1e-12), as the model's brdf.
vec3 diffuseBRDF(vec3 l, vec3 v, SurfaceParams s)
{
    vec3 sumLV = l + v;
    float len2 = dot(sumLV, sumLV);
    if (!(len2 > HALF_VECTOR_MIN2)) return vec3(0.0);
    return F_Diffuse(s.baseColor, s.metallic, dot(v, sumLV) * inversesqrt(len2));
}
#endif

// Specular radiance toward v: (1/N) Σ L(l) f_s(l, v) NoL / pdf(l), pdf(l) = pdf(h)/(4 VoH),
// with l = reflect(−v, h) for h from sampleLobe. tbn takes tangent-frame vectors to world.
vec3 specularIBL(vec3 v, SurfaceParams s, mat3 tbn)
{
    int n = u_Environment_sampleCount;
    vec3 sum = vec3(0.0);
    for (int i = 0; i < n; ++i) {
        vec4 hp = sampleLobe(hammersley(i, n), s);
        if (!(hp.w > 0.0)) continue;  // lost sample: contributes 0
        vec3 h = hp.xyz;
        float VoH = dot(v, h);
        if (!(VoH > 0.0)) continue;
        vec3 l = 2.0 * VoH * h - v;
        float NoL = incidentCosine(l, s);
        if (!(NoL > 0.0) || !(shadingCosine(v, s) > 0.0)) continue;
        float pdfL = hp.w / (4.0 * VoH);
        vec3 lWorld = tbn * l;
        vec3 radiance = environmentRadiance(lWorld, filteredLod(pdfL, environmentDirection(lWorld), n));
        sum += radiance * BRDF_specular(l, v, h, s) * (NoL / pdfL);
    }
    return sum / float(max(n, 1));
}

#if defined(USE_IBL_MIS)
// Share of the MIS samples drawn from the lobe (the rest from the map). Measured with
// `bench tradeoff`'s scenes at half size (FLIP against the viewer's own 4096-sample image, CPU
// time per frame; kettle / fig15 / extreme-exponent studio scenes at 256 samples): 3/4 gave
// FLIP 0.0040 / 0.0119 / 0.0098 at 0.96 / 1.24 / 0.97 s, 1/2 gave 0.0053 / 0.0134 / 0.0110 at
// 1.27 / 1.68 / 1.42 s (power heuristic both), 1/4 was worse than both: a map sample costs about
// twice a lobe sample (two CDF inversions, the unwarp for its lobe density), and on these sharp
// lobes the lobe's samples carry most of the integrand.
const float MIS_LOBE_SHARE = 0.75;

// 1/(a + b²/a) = a/(a² + b²): the power heuristic's weight (β = 2) of a strategy with
// a = n_s pdf_s against the other's b, divided by a (Veach 1997 §9.2.4); written so that a tiny
// a with a large b gives 0, not ∞/∞.
float powerHeuristicOverPdf(float a, float b)
{
    return 1.0 / (a + b * (b / a));
}

// Environment radiance toward v by multiple importance sampling (Veach 1997, power heuristic).
// Specular: N_l = MIS_LOBE_SHARE·N samples of the lobe (sampleLobe) and N_e = N − N_l of the map
// (sampleEnvironment), each weighted f_s L NoL w_s/(N_s pdf_s), level-0 lookups: unbiased against
// the bilinear map wherever either density is positive (the lobe's covers the integrand), and the
// map's samples find the small bright lights that a sharp lobe's own samples miss. The power
// heuristic (the CPU reference renderer's too) gave 10–30 % lower relative L1 than the balance
// heuristic at the same samples on the trade-off scenes. Diffuse (MATERIAL_DIFFUSE): a second
// two-strategy estimator of ∫ f_d L NoL dω from N_c cosine-weighted samples and the same N_e map
// samples, weighted against each other (the lobe's density plays no part: it need not cover f_d).
// The reference renderer combines all three strategies for f_s + f_d; both estimate the same
// integral without bias.
vec3 environmentIBLMIS(vec3 v, SurfaceParams s, mat3 tbn)
{
    int n = u_Environment_sampleCount;
    int nl = max(int(float(n) * MIS_LOBE_SHARE), 1);
    int ne = max(n - nl, 1);
    vec3 sum = vec3(0.0);
    if (!(shadingCosine(v, s) > 0.0)) return sum;
    uvec2 pixelHash = pcg2d(uvec2(gl_FragCoord.xy));
    vec2 lobeOffset = unitFloats(pixelHash);
    vec2 mapOffset = unitFloats(pcg2d(pixelHash));
#if defined(MATERIAL_DIFFUSE)
    int nc = cosineSampleCount(n);
    vec2 cosineOffset = unitFloats(pcg2d(pcg2d(pixelHash)));
#endif
    for (int i = 0; i < nl; ++i) {
        vec4 hp = sampleLobe(rotatedHammersley(i, nl, lobeOffset), s);
        if (!(hp.w > 0.0)) continue;
        float VoH = dot(v, hp.xyz);
        if (!(VoH > 0.0)) continue;
        vec3 l = 2.0 * VoH * hp.xyz - v;
        float NoL = incidentCosine(l, s);
        if (!(NoL > 0.0)) continue;
        vec3 lWorld = tbn * l;
        float pdfL = hp.w / (4.0 * VoH);
        float weight = powerHeuristicOverPdf(float(nl) * pdfL, float(ne) * environmentDensity(lWorld));
        sum += environmentRadiance(lWorld, 0.0) * BRDF_specular(l, v, hp.xyz, s) * (NoL * weight);
    }
    for (int i = 0; i < ne; ++i) {
        vec4 dp = sampleEnvironment(rotatedHammersley(i, ne, mapOffset));
        if (!(dp.w > 0.0)) continue;
        vec3 l = dp.xyz * tbn;  // world → tangent frame
        float NoL = incidentCosine(l, s);
        if (!(NoL > 0.0)) continue;
        vec3 sumLV = l + v;
        float len2 = dot(sumLV, sumLV);
        if (!(len2 > HALF_VECTOR_MIN2)) continue;
        vec3 h = sumLV * inversesqrt(len2);
        float VoH = dot(v, h);
        if (!(VoH > 0.0)) continue;
        vec3 radiance = environmentRadiance(dp.xyz, 0.0);
        float weight = powerHeuristicOverPdf(float(ne) * dp.w, float(nl) * pdfLobe(h, s) / (4.0 * VoH));
        vec3 f = BRDF_specular(l, v, h, s) * weight;
#if defined(MATERIAL_DIFFUSE)
        f += F_Diffuse(s.baseColor, s.metallic, VoH) * powerHeuristicOverPdf(float(ne) * dp.w, float(nc) * pdfCosine(l, s));
#endif
        sum += radiance * f * NoL;
    }
#if defined(MATERIAL_DIFFUSE)
    for (int i = 0; i < nc; ++i) {
        vec4 lp = sampleCosine(rotatedHammersley(i, nc, cosineOffset), s);
        float NoL = incidentCosine(lp.xyz, s);
        if (!(NoL > 0.0)) continue;
        vec3 lWorld = tbn * lp.xyz;
        float weight = powerHeuristicOverPdf(float(nc) * lp.w, float(ne) * environmentDensity(lWorld));
        sum += environmentRadiance(lWorld, 0.0) * diffuseBRDF(lp.xyz, v, s) * (NoL * weight);
    }
#endif
    return sum;
}
#endif

#if defined(MATERIAL_DIFFUSE) && !defined(USE_IBL_MIS)
// Diffuse radiance toward v: (1/N_c) Σ L(l) f_d(l, v) NoL / pdf(l) over N_c cosine-weighted
// directions (pdf NoL/π), each looked up at its footprint's level like the specular samples.
vec3 diffuseIBL(vec3 v, SurfaceParams s, mat3 tbn)
{
    int n = cosineSampleCount(u_Environment_sampleCount);
    vec3 sum = vec3(0.0);
    if (!(shadingCosine(v, s) > 0.0)) return sum;
    for (int i = 0; i < n; ++i) {
        vec4 lp = sampleCosine(hammersley(i, n), s);
        float NoL = incidentCosine(lp.xyz, s);
        if (!(NoL > 0.0)) continue;
        vec3 lWorld = tbn * lp.xyz;
        vec3 radiance = environmentRadiance(lWorld, filteredLod(lp.w, environmentDirection(lWorld), n));
        sum += radiance * diffuseBRDF(lp.xyz, v, s) * (NoL / lp.w);
    }
    return sum / float(n);
}
#endif
