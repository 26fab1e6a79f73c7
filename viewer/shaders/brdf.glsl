// Microfacet terms D, F, V and the diffuse term of spec §3.3. No uniforms.
// Vectors are in the shading tangent frame (T, B, N); disk points p are projected half vectors
// (spec eq. (4)) in the anisotropy frame. Every D takes z2 = 1 − |p|² next to p, computed by the
// caller without cancellation (h.z², or the unwarp's identity in deform.glsl), and returns 0 on
// or past the rim (z2 ≤ 0). Only the D of the compiled distribution exists in a program.

#include "math.glsl"

// Dielectric F0 of glTF core (IOR 1.5); spec eq. (11).
const float F0_DIELECTRIC = 0.04;

// Ward's exponent is ≤ −(1 − z2)/(α² z2) with α ≤ 1 (the extension's range): below this z2 the
// exp() factor is < e^-999999 while 1/z2² would overflow float32 at z2 < 1e-19 (0·inf = NaN).
const float WARD_Z2_MIN = 1e-6;

#if defined(DISTRIBUTION_ASHIKHMIN_SHIRLEY)
// Ashikhmin & Shirley 2000 (paper eq. 1); spec eq. (5) in the stable form (6). e = (e_x, e_y).
float D_AshikhminShirley(vec2 p, float z2, vec2 e)
{
    if (!(z2 > 0.0)) return 0.0;  // on or past the horizon: D' = 0 (spec eq. (29))
    float x2 = p.x * p.x;
    float y2 = p.y * p.y;
    float norm = sqrt((e.x + 1.0) * (e.y + 1.0)) * INV_TWO_PI;
    // z^((e_x x² + e_y y²)/ρ²) = exp(½ (e_x x² + e_y y²) L(ρ²)): no pow, no atan2, exact at the pole.
    return norm * exp(0.5 * (e.x * x2 + e.y * y2) * log1pRatio(x2 + y2, z2));
}
#endif

#if defined(DISTRIBUTION_WARD)
// Ward 1992, Beckmann-normalized (Walter 2005); spec eq. (7). alpha = (α_x, α_y).
float D_Ward(vec2 p, float z2, vec2 alpha)
{
    if (!(z2 > WARD_Z2_MIN)) return 0.0;  // exp() underflows long before; see WARD_Z2_MIN
    float e = (p.x * p.x) / (alpha.x * alpha.x) + (p.y * p.y) / (alpha.y * alpha.y);
    return exp(-e / z2) / (PI * alpha.x * alpha.y * z2 * z2);
}
#endif

#if defined(DISTRIBUTION_GGX)
// Trowbridge–Reitz (Walter et al. 2007; KHR_materials_anisotropy); spec eq. (8). alpha = (α_t, α_b).
float D_GGX(vec2 p, float z2, vec2 alpha)
{
    if (!(z2 > 0.0)) return 0.0;  // on or past the horizon
    float q = (p.x * p.x) / (alpha.x * alpha.x) + (p.y * p.y) / (alpha.y * alpha.y) + z2;
    return 1.0 / (PI * alpha.x * alpha.y * q * q);
}
#endif

// Schlick 1994; glTF core; spec eq. (11).
vec3 F_Schlick(vec3 f0, float VoH)
{
    float m = 1.0 - clamp(VoH, 0.0, 1.0);
    float m2 = m * m;
    return f0 + (1.0 - f0) * (m2 * m2 * m);
}

#if defined(DISTRIBUTION_ASHIKHMIN_SHIRLEY)
// Ashikhmin & Shirley 2000 eq. 4; spec eq. (13). VoH > 0 wherever the half-vector guard passed.
float V_AshikhminShirley(float NoL, float NoV, float VoH)
{
    return 1.0 / (4.0 * VoH * max(NoL, NoV));
}
#endif

#if defined(DISTRIBUTION_WARD)
// Ward 1992 eq. 5b rewritten with spec eq. (7); spec eq. (14).
float V_Ward(float NoL, float NoV, float NoH)
{
    float NoH2 = NoH * NoH;
    return NoH2 * NoH2 / (4.0 * sqrt(NoL * NoV));
}
#endif

#if defined(DISTRIBUTION_GGX)
// Height-correlated anisotropic Smith (Heitz 2014; KHR_materials_anisotropy); spec eq. (15).
// l and v in the anisotropy frame.
float V_GGX(vec3 l, vec3 v, vec2 alpha)
{
    float lambdaV = length(vec3(alpha.x * v.x, alpha.y * v.y, v.z));
    float lambdaL = length(vec3(alpha.x * l.x, alpha.y * l.y, l.z));
    return 0.5 / (l.z * lambdaV + v.z * lambdaL);
}
#endif

// The diffuse BRDF f_d of glTF 2.0 appendix B; spec eq. (16) (the model's f_diffuse).
vec3 F_Diffuse(vec3 baseColor, float metallic, float VoH)
{
    float m = 1.0 - clamp(VoH, 0.0, 1.0);
    float m2 = m * m;
    float fDielectric = F0_DIELECTRIC + (1.0 - F0_DIELECTRIC) * (m2 * m2 * m);
    return (1.0 - metallic) * (1.0 - fDielectric) * baseColor * INV_PI;
}
