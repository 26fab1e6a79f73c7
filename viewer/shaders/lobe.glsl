// The material's BRDF at one shading point, f = f_d + F·D'·V (spec eq. (12)–(17)), for the
// compiled distribution and technique. No uniforms: material.glsl (or a test pass) fills
// SurfaceParams. l, v, h are in the shading tangent frame (T, B, N).
//
// Techniques: `mdf` (default, the spec: Δ enters only through D', spec eq. (29)),
// TECHNIQUE_NORMAL_MAP (the paper's naive baseline, spec eq. (42): the normal tilts to
// ñ = (Δx, Δy, √(1 − |Δ|²)) and φ stays that of the untilted frame) and TECHNIQUE_NONE
// (Δ = 0; compiled as deformation `none`).

#include "math.glsl"
#include "brdf.glsl"
#if defined(MATERIAL_SCRATCHED_ANISOTROPY) && (defined(DEFORMATION_LINEAR) || defined(DEFORMATION_SMOOTH))
#include "deform.glsl"
#endif

#if !defined(DISTRIBUTION_ASHIKHMIN_SHIRLEY) && !defined(DISTRIBUTION_WARD) && !defined(DISTRIBUTION_GGX)
#error "one DISTRIBUTION_* define is required"
#endif
#if defined(MATERIAL_SCRATCHED_ANISOTROPY) && !defined(TECHNIQUE_NORMAL_MAP) && !defined(DEFORMATION_NONE) && !defined(DEFORMATION_LINEAR) && !defined(DEFORMATION_SMOOTH)
#error "a material with the extension needs one DEFORMATION_* define (or TECHNIQUE_NORMAL_MAP)"
#endif

struct SurfaceParams {
    vec3 baseColor;
    float metallic;
    vec2 alpha;          // (e_x, e_y) Ashikhmin–Shirley, (α_x, α_y) Ward, (α_t, α_b) GGX
    vec2 anisotropy;     // (cos θ, sin θ) of the anisotropy rotation (spec eq. (3))
    vec2 delta;          // clamped scratch perturbation Δ in (T, B) (spec eq. (18)–(22))
#if defined(TECHNIQUE_NORMAL_MAP)
    mat3 tilt;           // columns T̃, B̃, ñ of the naive baseline's tilted frame (tiltedFrame)
#endif
#if defined(USE_SCRATCH_FARFIELD)
    // The two-part far field (farfield.glsl, spec eq. (F12)–(F15)); per texel: share 0 and both
    // parts of the rest the material's own lobe, at scales 1 − w and w. alpha and anisotropy hold the whole rest as one
    // widened lobe (eq. (F9)): the environment sampler's proposal and GGX's V.
    float farFieldScale; // the mass scale g of that one widened lobe, eq. (F8)
    float coreShare;     // c, the share of the footprint's flat core
    vec2 coreAlpha;      // the material's own widths and rotation, which the core keeps
    vec2 coreAnisotropy;
    vec4 restAlpha;      // the rest's line and halo, eq. (F14): widths of Σ_line (xy) and Σ_halo (zw)
    vec4 restAnisotropy; // and their rotations (cos θ', sin θ')
    vec2 restScale;      // (1 − c) m × (1 − w, w) × each part's mass scale g (m: eq. (F15))
#endif
};

// D of the compiled distribution at a disk point pa of the anisotropy frame.
float D_Distribution(vec2 pa, float z2, vec2 alpha)
{
#if defined(DISTRIBUTION_ASHIKHMIN_SHIRLEY)
    return D_AshikhminShirley(pa, z2, alpha);
#elif defined(DISTRIBUTION_WARD)
    return D_Ward(pa, z2, alpha);
#else
    return D_GGX(pa, z2, alpha);
#endif
}

#if defined(TECHNIQUE_NORMAL_MAP)
// Orthonormal frame (T̃, B̃, ñ) of spec eq. (42): ñ = (Δx, Δy, √(1 − |Δ|²)), T̃ = Gram–Schmidt of
// the x axis against ñ (|Δ| ≤ 0.99 keeps it nonzero), B̃ = ñ × T̃. The model's _tilted_frame.
mat3 tiltedFrame(vec2 delta)
{
    vec3 n = vec3(delta, sqrt(max(1.0 - dot(delta, delta), 0.0)));
    vec3 t = normalize(vec3(1.0, 0.0, 0.0) - n.x * n);
    return mat3(t, cross(n, t), n);
}

// Naive normal mapping, paper eq. 2; spec eq. (42) (the model's d_tilted): D at
// p̃ = sin θ̃ · (h.xy/|h.xy|) in the anisotropy frame, with cos θ̃ = h·ñ. sin θ̃ = |h × ñ| keeps
// the digits that √(1 − cos²θ̃) loses in narrow lobes.
float D_NormalMapped(vec3 h, SurfaceParams s)
{
    vec3 n = s.tilt[2];
    float cosT = dot(h, n);
    if (!(cosT > 0.0)) return 0.0;
    vec3 c = cross(h, n);
    float sin2T = dot(c, c);
    vec2 ha = unrotate2(h.xy, s.anisotropy);
    float rho = length(ha);
    // At the untilted pole φ is undefined; any azimuth serves (the x axis, as the model).
    vec2 dir = rho > 0.0 ? ha / rho : vec2(1.0, 0.0);
    return D_Distribution(sqrt(sin2T) * dir, cosT * cosT, s.alpha);
}
#endif

#if defined(USE_SCRATCH_FARFIELD) && (defined(DEFORMATION_LINEAR) || defined(DEFORMATION_SMOOTH))
// The flat core of the two-part far field, spec eq. (F13): the material's own lobe at Δ = 0 (no
// warp; the energy factor is 1 there).
float D_FarFieldCore(vec3 h, SurfaceParams s)
{
    return D_Distribution(unrotate2(h.xy, s.coreAnisotropy), h.z * h.z, s.coreAlpha);
}
#endif

#if defined(USE_SCRATCH_FARFIELD) && (defined(DEFORMATION_LINEAR) || defined(DEFORMATION_SMOOTH))
// The rest's line and halo at one unwarped disk point (spec eq. (F14)):
// (1 − c) m ((1 − w) g_line D_line + w g_halo D_halo). The rotations keep |p|, so
// Ashikhmin–Shirley's log1pRatio(|p|², z²) is shared (one log, two exp).
float D_Rest(vec2 p, float z2, SurfaceParams s)
{
    vec2 a = unrotate2(p, s.restAnisotropy.xy);
    vec2 b = unrotate2(p, s.restAnisotropy.zw);
#if defined(DISTRIBUTION_ASHIKHMIN_SHIRLEY)
    if (!(z2 > 0.0)) return 0.0;
    float l = 0.5 * log1pRatio(dot(p, p), z2);
    vec2 ea = s.restAlpha.xy, eb = s.restAlpha.zw;
    return INV_TWO_PI * (s.restScale.x * sqrt((ea.x + 1.0) * (ea.y + 1.0)) * exp(dot(ea, a * a) * l)
                         + s.restScale.y * sqrt((eb.x + 1.0) * (eb.y + 1.0)) * exp(dot(eb, b * b) * l));
#else
    return s.restScale.x * D_Distribution(a, z2, s.restAlpha.xy)
           + s.restScale.y * D_Distribution(b, z2, s.restAlpha.zw);
#endif
}
#endif

// D'(h) of the compiled technique: D(R(−θ) U(p')) (× the energy factor); spec eq. (29)–(31).
// The far field is its flat core and the rest's line and halo, both shifted by the one μ:
// c D'_core + (1 − c) m ((1 − w) g_line D'_line + w g_halo D'_halo), spec eq. (F13)–(F15).
float D_Deformed(vec3 h, SurfaceParams s)
{
    if (!(h.z > 0.0)) return 0.0;
#if defined(TECHNIQUE_NORMAL_MAP)
    return D_NormalMapped(h, s);
#elif defined(MATERIAL_SCRATCHED_ANISOTROPY) && (defined(DEFORMATION_LINEAR) || defined(DEFORMATION_SMOOTH))
    vec3 pz = unwarp(h, s.delta);
#if defined(USE_SCRATCH_FARFIELD)
    float d = D_Rest(pz.xy, pz.z, s);
#else
    float d = D_Distribution(unrotate2(pz.xy, s.anisotropy), pz.z, s.alpha);
#endif
#if defined(ENERGY_CONSERVING)
    // Only where D > 0: the factor grows like 1/h.z at the rim and would turn 0 into NaN.
    d = d > 0.0 ? d * energyFactor(h, s.delta, pz.xy) : 0.0;
#endif
#if defined(USE_SCRATCH_FARFIELD)
    if (s.coreShare > 0.0) d += s.coreShare * D_FarFieldCore(h, s);
#endif
    return d;
#else
    return D_Distribution(unrotate2(h.xy, s.anisotropy), h.z * h.z, s.alpha);
#endif
}

// x·(the shading normal): z in the tangent frame; ñ·x for the naive baseline.
float shadingCosine(vec3 x, SurfaceParams s)
{
#if defined(TECHNIQUE_NORMAL_MAP)
    return dot(x, s.tilt[2]);
#else
    return x.z;
#endif
}

// The cosine that weights incident light: the shading cosine, 0 for light from below the
// geometric surface (x.z ≤ 0), which the surface itself occludes. Only the naive baseline can
// see such light (its tilted ñ leans past the horizon); under `mdf` this is shadingCosine.
float incidentCosine(vec3 l, SurfaceParams s)
{
#if defined(TECHNIQUE_NORMAL_MAP)
    return l.z > 0.0 ? max(dot(l, s.tilt[2]), 0.0) : 0.0;
#else
    return max(l.z, 0.0);
#endif
}

// V of the compiled distribution; spec eq. (13)–(15). For the naive baseline the cosines are
// those of the tilted frame.
float V_Distribution(vec3 l, vec3 v, vec3 h, SurfaceParams s)
{
#if defined(TECHNIQUE_NORMAL_MAP)
    l = l * s.tilt;  // into (T̃, B̃, ñ): the rows of tilt^T
    v = v * s.tilt;
    h = h * s.tilt;
#endif
#if defined(DISTRIBUTION_ASHIKHMIN_SHIRLEY)
    return V_AshikhminShirley(l.z, v.z, dot(v, h));
#elif defined(DISTRIBUTION_WARD)
    return V_Ward(l.z, v.z, h.z);
#else
    vec3 la = vec3(unrotate2(l.xy, s.anisotropy), l.z);
    vec3 va = vec3(unrotate2(v.xy, s.anisotropy), v.z);
    return V_GGX(la, va, s.alpha);
#endif
}

// F0 = mix(0.04, baseColor, metallic); spec eq. (11).
vec3 specularF0(SurfaceParams s)
{
    return mix(vec3(F0_DIELECTRIC), s.baseColor, s.metallic);
}

// F·D'·V for a unit half vector h of l and v (caller checked NoL > 0, NoV > 0); spec eq. (12).
vec3 BRDF_specular(vec3 l, vec3 v, vec3 h, SurfaceParams s)
{
    float VoH = dot(v, h);
    return F_Schlick(specularF0(s), VoH) * (D_Deformed(h, s) * V_Distribution(l, v, h, s));
}

// f(l, v) = f_d + f_s; spec eq. (17): 0 when NoL ≤ 0, NoV ≤ 0 or |l + v|² ≤ 1e-12.
vec3 BRDF(vec3 l, vec3 v, SurfaceParams s)
{
    vec3 sum = l + v;
    float len2 = dot(sum, sum);
    if (!(len2 > HALF_VECTOR_MIN2) || !(shadingCosine(l, s) > 0.0) || !(shadingCosine(v, s) > 0.0))
        return vec3(0.0);
    vec3 h = sum * inversesqrt(len2);
    return F_Diffuse(s.baseColor, s.metallic, dot(v, h)) + BRDF_specular(l, v, h, s);
}
