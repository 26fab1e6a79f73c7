// Half-vector samplers with their pdfs per solid angle, undeformed and deformed; spec §3.7 and
// eq. (37). Each returns vec4(h, pdf); h is a unit half vector in the frame named below and
// pdf = 0 marks a lost sample. Only the sampler of the compiled distribution exists. No uniforms.

#include "math.glsl"
#include "lobe.glsl"

#if defined(DISTRIBUTION_ASHIKHMIN_SHIRLEY)
// Ashikhmin & Shirley 2000 §3; spec eq. (34). h in the anisotropy frame, density D_AS per solid
// angle (the published sampler draws D, not D·(h·n); DESIGN §4). (cos φ, sin φ) ∝
// (√(e_y+1) cos 2πu₁, √(e_x+1) sin 2πu₁) is their quadrant-wise tan φ without atan2;
// cos θ = (1 − u₂)^(1/(ε+1)) = exp(g), g = log1p(−u₂)/(ε+1), and sin²θ = −expm1(2g).
vec4 sampleAshikhminShirley(vec2 u, vec2 e)
{
    float angle = TWO_PI * u.x;
    vec2 cs = vec2(sqrt(e.y + 1.0) * cos(angle), sqrt(e.x + 1.0) * sin(angle));
    cs /= length(cs);  // never 0: both factors are ≥ 1 and cos, sin do not vanish together
    float exponent = e.x * cs.x * cs.x + e.y * cs.y * cs.y;
    float g = log1pAccurate(-u.y) / (exponent + 1.0);
    float cosTheta = exp(g);
    float sin2Theta = max(-expm1Accurate(2.0 * g), 0.0);
    vec2 p = sqrt(sin2Theta) * cs;
    return vec4(p, cosTheta, D_AshikhminShirley(p, cosTheta * cosTheta, e));
}
#endif

#if defined(DISTRIBUTION_WARD) || defined(DISTRIBUTION_GGX)
// The azimuth shared by the Ward and GGX samplers: (cos φ, sin φ) ∝ (α_x cos 2πu₁, α_y sin 2πu₁),
// i.e. φ = atan2(α_y sin 2πu₁, α_x cos 2πu₁) without atan2.
vec2 slopeAzimuth(float u1, vec2 alpha)
{
    float angle = TWO_PI * u1;
    vec2 cs = vec2(alpha.x * cos(angle), alpha.y * sin(angle));
    return cs / length(cs);
}

// cos²φ/α_x² + sin²φ/α_y² for (cos φ, sin φ) = cs.
float slopeScale(vec2 cs, vec2 alpha)
{
    return cs.x * cs.x / (alpha.x * alpha.x) + cs.y * cs.y / (alpha.y * alpha.y);
}

// The half vector at azimuth cs and tan²θ, as vec4(p, cos θ, cos²θ) (no 1 − cos² cancellation).
vec4 liftSlope(vec2 cs, float tan2Theta)
{
    float cos2Theta = 1.0 / (1.0 + tan2Theta);
    return vec4(sqrt(tan2Theta * cos2Theta) * cs, sqrt(cos2Theta), cos2Theta);
}
#endif

#if defined(DISTRIBUTION_WARD)
// Walter 2005 (Ward sampling); spec eq. (35): tan²θ = −log(1 − u₂)/(cos²φ/α_x² + sin²φ/α_y²).
// h in the anisotropy frame, density D_Ward·cos θ.
vec4 sampleWard(vec2 u, vec2 alpha)
{
    vec2 cs = slopeAzimuth(u.x, alpha);
    vec4 h = liftSlope(cs, -log1pAccurate(-u.y) / slopeScale(cs, alpha));
    return vec4(h.xyz, D_Ward(h.xy, h.w, alpha) * h.z);
}
#endif

#if defined(DISTRIBUTION_GGX)
// Walter et al. 2007 eq. 35–36; spec eq. (36): tan²θ = u₂/((1 − u₂)(cos²φ/α_t² + sin²φ/α_b²)).
// h in the anisotropy frame, density D_GGX·cos θ.
vec4 sampleGGX(vec2 u, vec2 alpha)
{
    vec2 cs = slopeAzimuth(u.x, alpha);
    vec4 h = liftSlope(cs, u.y / ((1.0 - u.y) * slopeScale(cs, alpha)));
    return vec4(h.xyz, D_GGX(h.xy, h.w, alpha) * h.z);
}
#endif

// The compiled distribution's sampler, turned by the anisotropy rotation into the frame whose
// normal is z (the tangent frame, or the tilted frame of the naive baseline).
vec4 sampleDistribution(vec2 u, SurfaceParams s)
{
#if defined(DISTRIBUTION_ASHIKHMIN_SHIRLEY)
    vec4 h = sampleAshikhminShirley(u, s.alpha);
#elif defined(DISTRIBUTION_WARD)
    vec4 h = sampleWard(u, s.alpha);
#else
    vec4 h = sampleGGX(u, s.alpha);
#endif
    return vec4(rotate2(h.xy, s.anisotropy), h.zw);
}

// A half vector of the compiled technique's lobe in the tangent frame, with its pdf.
// mdf with a deformation: draw p from D and move it to the h' whose D'(h') is D(p): linear, the
// forward warp (T⁻¹ is exact), with spec eq. (37), pdf(h') = pdf(h) z(p') / (z(p) |J_T(p)|);
// smooth, the preimage of p under the normative unwarp A (deform.glsl, preimageSmooth), with
// pdf(h') = pdf(h) z(p') |det DA(p')| / z(p) (the forward smooth warp T is not A⁻¹, and its
// samples made D'/pdf vary wildly on sharp lobes); the exact-inverse variant, whose D' is
// D(T⁻¹(h)), uses T itself. Samples that land past the rim are lost.
// Naive baseline: D's sampler in the tilted frame.
vec4 sampleLobe(vec2 u, SurfaceParams s)
{
    vec4 h = sampleDistribution(u, s);
#if defined(TECHNIQUE_NORMAL_MAP)
    return vec4(s.tilt * h.xyz, h.w);
#elif defined(MATERIAL_SCRATCHED_ANISOTROPY) && (defined(DEFORMATION_LINEAR) || defined(DEFORMATION_SMOOTH))
#if defined(DEFORMATION_LINEAR)
    vec2 pw = warpLinear(h.xy, s.delta);
    float jacobian = jacobianLinear(h.xy, s.delta);
#elif defined(UNWARP_SMOOTH_NEWTON_STEPS)
    vec2 pw = warpSmooth(h.xy, s.delta);
    float jacobian = jacobianSmooth(h.xy, s.delta);
#else
    vec2 pw = preimageSmooth(h.xy, s.delta);
#endif
    float r2 = dot(pw, pw);
    if (!(r2 < 1.0)) return vec4(0.0);
    float zw = sqrt(1.0 - r2);
#if defined(DEFORMATION_SMOOTH) && !defined(UNWARP_SMOOTH_NEWTON_STEPS)
    // p = A(p'): pdf per area of p' is pdf_A(p) |det DA(p')|, and pdf_ω = pdf_A z.
    float pdf = h.w * zw * abs(jacobianUnwarpSmooth(vec3(pw, zw), s.delta)) / h.z;
#else
    float pdf = h.w * zw / (h.z * abs(jacobian));
#endif
    // A fold (J = 0) gives an infinite density: the sample carries no weight.
    if (!(pdf > 0.0) || isinf(pdf)) return vec4(0.0);
    return vec4(pw, zw, pdf);
#else
    return h;
#endif
}

#if defined(USE_IBL_MIS)
// Density per solid angle with which sampleDistribution draws h (frame with normal z): AS D,
// Ward and GGX D·cos θ (the samplers above).
float pdfDistribution(vec2 p, float z2, SurfaceParams s)
{
    vec2 pa = unrotate2(p, s.anisotropy);
#if defined(DISTRIBUTION_ASHIKHMIN_SHIRLEY)
    return D_AshikhminShirley(pa, z2, s.alpha);
#elif defined(DISTRIBUTION_WARD)
    return D_Ward(pa, z2, s.alpha) * sqrt(z2);
#else
    return D_GGX(pa, z2, s.alpha) * sqrt(z2);
#endif
}

// The density per solid angle with which sampleLobe draws a given h (tangent frame): what the
// MIS weights need for the map's samples. The same Jacobians as sampleLobe, evaluated at
// the point p = U(h) the sample would have come from.
float pdfLobe(vec3 h, SurfaceParams s)
{
    if (!(h.z > 0.0)) return 0.0;
#if defined(TECHNIQUE_NORMAL_MAP)
    vec3 ht = h * s.tilt;  // into (T̃, B̃, ñ)
    return ht.z > 0.0 ? pdfDistribution(ht.xy, ht.z * ht.z, s) : 0.0;
#elif defined(MATERIAL_SCRATCHED_ANISOTROPY) && (defined(DEFORMATION_LINEAR) || defined(DEFORMATION_SMOOTH))
    vec3 pz = unwarp(h, s.delta);
    if (!(pz.z > 0.0)) return 0.0;
    float pdf = pdfDistribution(pz.xy, pz.z, s);
    float zp = sqrt(pz.z);
#if defined(DEFORMATION_LINEAR)
    return pdf * h.z / (zp * abs(jacobianLinear(pz.xy, s.delta)));
#elif defined(UNWARP_SMOOTH_NEWTON_STEPS)
    return pdf * h.z / (zp * abs(jacobianSmooth(pz.xy, s.delta)));
#else
    return pdf * h.z * abs(jacobianUnwarpSmooth(h, s.delta)) / zp;
#endif
#else
    return pdfDistribution(h.xy, h.z * h.z, s);
#endif
}
#endif

#if defined(MATERIAL_DIFFUSE)
// Cosine-weighted incident directions for the diffuse term (Malley's method: a uniform disk point
// lifted to the hemisphere), the CPU reference's cosine strategy: vec4(l, pdf = NoL/π) in the
// tangent frame, about the normal of NoL (N; ñ for the naive baseline, TECHNIQUE_NORMAL_MAP).
vec4 sampleCosine(vec2 u, SurfaceParams s)
{
    float r = sqrt(u.x);
    float phi = TWO_PI * u.y;
    float z = sqrt(max(1.0 - u.x, 0.0));
    vec3 l = vec3(r * cos(phi), r * sin(phi), z);
#if defined(TECHNIQUE_NORMAL_MAP)
    l = s.tilt * l;
#endif
    return vec4(l, z * INV_PI);
}

#if defined(USE_IBL_MIS)
// The density per solid angle with which sampleCosine draws l: max(shading cosine, 0)/π.
float pdfCosine(vec3 l, SurfaceParams s)
{
    return max(shadingCosine(l, s), 0.0) * INV_PI;
}
#endif
#endif
