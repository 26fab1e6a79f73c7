// Environment lighting (environment.glsl holds the map). Specular: importance sampling of the
// compiled lobe (sampling.glsl; the deformed MDF under `mdf`) with filtered importance sampling
// from the mip-mapped map (Křivánek & Colbert 2008). Diffuse: the SH9 irradiance
// (Ramamoorthi & Hanrahan 2001).

#include "math.glsl"
#include "lobe.glsl"
#include "sampling.glsl"
#include "environment.glsl"

uniform int u_Environment_sampleCount;    // specular samples per shading point

// Křivánek & Colbert 2008 eq. (13): one level of bias, so neighbouring samples' footprints
// overlap a little and few samples stay smooth.
const float FIS_LOD_BIAS = 1.0;
// The equirect texel shrinks like sin θ towards the poles; below this the pole row's texels are
// treated as this size (the row is one point anyway).
const float EQUIRECT_MIN_SIN = 1e-3;

// Mip level whose texel matches one sample's share of the lobe: ½ log2(Ω_s/Ω_p) + bias with
// Ω_s = 1/(N pdf) and Ω_p = 2π² sin θ/(W H), the solid angle of an equirect texel at d.
float filteredLod(float pdfL, vec3 d)
{
    float sinTheta = max(sqrt(max(1.0 - d.y * d.y, 0.0)), EQUIRECT_MIN_SIN);
    float omegaS = 1.0 / (float(u_Environment_sampleCount) * pdfL);
    float omegaP = 2.0 * PI * PI * sinTheta / (u_Environment_size.x * u_Environment_size.y);
    return clamp(0.5 * log2(omegaS / omegaP) + FIS_LOD_BIAS, 0.0, u_Environment_maxLod);
}

// The i-th point of the N-point Hammersley set, (radical inverse of i, (i + ½)/N): the same set
// at every pixel, so the image is smooth and deterministic (Křivánek & Colbert 2008).
vec2 hammersley(int i, int n)
{
    float radical = float(bitfieldReverse(uint(i))) * 2.3283064365386963e-10;  // / 2^32
    return vec2(radical, (float(i) + 0.5) / float(n));
}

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
        vec3 radiance = environmentRadiance(lWorld, filteredLod(pdfL, environmentDirection(lWorld)));
        sum += radiance * BRDF_specular(l, v, h, s) * (NoL / pdfL);
    }
    return sum / float(max(n, 1));
}

// Diffuse radiance toward v: f_d E(n) with the VoH of f_d replaced by NoV (the view-dependent
// Fresnel of glTF appendix B, averaged over the hemisphere as in most real-time IBL).
vec3 diffuseIBL(vec3 v, SurfaceParams s, vec3 nWorld)
{
    return F_Diffuse(s.baseColor, s.metallic, shadingCosine(v, s)) * irradianceSH(nWorld);
}
