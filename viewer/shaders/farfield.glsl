// The far-field model of the scratch map (optional technique, spec §4.10): the footprint's Δ is
// split into its flat core (share c, |Δ| ≤ 0.01) and the rest (μ, Σ); the core keeps the
// material's lobe at Δ = 0, the rest is a line and a halo of the same mean (weights 1 − w, w),
// each folded into a widened lobe: E_Δ[D(T⁻¹(h; Δ))] ≈ c D(h) + (1 − c) m Σ w_i D_{widened i}(T⁻¹(h; μ)),
// m the smooth unwarp's mass ratio. The float64 twin is conformance/farfield (same names: covariance ↔
// scratchCovariance, footprint_statistics ↔ footprintStatistics, far_field_lobe ↔ farFieldLobe,
// halo_split ↔ haloSplit, warp_mass_ratio ↔ warpMassRatio, d_far_field ↔ D_FarField,
// d_far_field_mixture ↔ D_FarFieldMixture). No uniforms; compiled only with
// USE_SCRATCH_FARFIELD, after lobe.glsl (SurfaceParams, D_Deformed, whose far-field form adds the
// core, D_FarFieldCore).

#if !defined(USE_SCRATCH_FARFIELD)
#error "farfield.glsl needs USE_SCRATCH_FARFIELD"
#endif

#include "math.glsl"
#include "lobe.glsl"
#include "texels.glsl"

// k of spec eq. (F5): centre precision k/α² of Ward (exp(−x²/α²): variance α²/2) and GGX (the
// α² + 2σ² of specular antialiasing; the curvature match 4/α² measured twice the L1 error,
// spec §4.10); Ashikhmin–Shirley's precision is e itself.
#if defined(DISTRIBUTION_WARD) || defined(DISTRIBUTION_GGX)
const float LOBE_PRECISION_SCALE = 2.0;
#endif

// Σ = E[ΔΔᵀ] − μμᵀ as (Σxx, Σyy, Σxy), clamped to the PSD cone; spec eq. (F3). Filtering and
// float rounding can leave the difference slightly indefinite; non-finite statistics give Σ = 0.
vec3 scratchCovariance(vec2 first, vec3 second)
{
    float sxx = max(second.x - first.x * first.x, 0.0);
    float syy = max(second.y - first.y * first.y, 0.0);
    float limit = sqrt(sxx * syy);
    float sxy = clamp(second.z - first.x * first.y, -limit, limit);
    vec3 sigma = vec3(sxx, syy, sxy);
    bool finite = !any(isnan(sigma)) && !any(isinf(sigma)) && !any(isnan(first)) && !any(isinf(first));
    return finite ? sigma : vec3(0.0);
}

// Σ' = M Σ Mᵀ with M = diag(sgn s) R(−r), the map that eq. (21) applies to every Δ; spec eq. (F4).
vec3 rotateCovariance(vec3 sigma, vec2 rotation, vec2 scaleSign)
{
    vec2 row0 = vec2(rotation.x, rotation.y) * scaleSign.x;    // M = [[c, s], [−s, c]] · signs
    vec2 row1 = vec2(-rotation.y, rotation.x) * scaleSign.y;
    mat2 s = mat2(sigma.x, sigma.z, sigma.z, sigma.y);
    vec2 s0 = s * row0, s1 = s * row1;                          // Σ is symmetric: Σ rowᵢ
    return vec3(dot(row0, s0), dot(row1, s1), dot(row0, s1));
}

// Eigen-decomposition of [[a, b], [b, d]] by one Jacobi rotation, |φ| ≤ π/4 (axes never swap,
// so b = 0 gives φ = 0 exactly); spec eq. (F7). Returns (λx, λy, cos φ, sin φ).
vec4 symmetricEigen2(float a, float b, float d)
{
    float diff = a - d;
    float denominator = abs(diff) + sqrt(diff * diff + 4.0 * b * b);
    float t = denominator > 0.0 ? 2.0 * b * (diff < 0.0 ? -1.0 : 1.0) / denominator : 0.0;
    float c = inversesqrt(1.0 + t * t);
    return vec4(a + b * t, d - b * t, c, t * c);
}

#if defined(DISTRIBUTION_ASHIKHMIN_SHIRLEY)
// ∫ D_AS dA of spec §3.2 (Normalization).
float massAshikhminShirley(vec2 e)
{
    return sqrt((e.x + 1.0) * (e.y + 1.0) / ((e.x + 2.0) * (e.y + 2.0)));
}
#endif

// The widened lobe of spec eq. (F5)–(F8) for Σ in (T, B): new widths, new rotation and the mass
// scale, written into s (s.delta, the shift μ, is untouched). P' = P (I + Σ_a P)⁻¹ needs no P⁻¹,
// so e = 0 stays finite; det ≥ 1 for PSD Σ.
void farFieldLobe(inout SurfaceParams s, vec3 sigma)
{
#if defined(DISTRIBUTION_ASHIKHMIN_SHIRLEY)
    vec2 lobePrecision = max(s.alpha, vec2(0.0));
#else
    vec2 lobePrecision = LOBE_PRECISION_SCALE / (s.alpha * s.alpha);   // α ≥ α_min (composeMaterial)
#endif
    vec2 cs = s.anisotropy;
    float axx = cs.x * cs.x * sigma.x + 2.0 * cs.x * cs.y * sigma.z + cs.y * cs.y * sigma.y;
    float ayy = cs.y * cs.y * sigma.x - 2.0 * cs.x * cs.y * sigma.z + cs.x * cs.x * sigma.y;
    float axy = (cs.x * cs.x - cs.y * cs.y) * sigma.z + cs.x * cs.y * (sigma.y - sigma.x);
    float det = max((1.0 + axx * lobePrecision.x) * (1.0 + ayy * lobePrecision.y)
                    - axy * axy * lobePrecision.x * lobePrecision.y, 1.0);
    float qxx = lobePrecision.x * (1.0 + ayy * lobePrecision.y) / det;
    float qyy = lobePrecision.y * (1.0 + axx * lobePrecision.x) / det;
    float qxy = -lobePrecision.x * lobePrecision.y * axy / det;
    vec4 eigen = symmetricEigen2(qxx, qxy, qyy);
    s.anisotropy = rotate2(eigen.zw, cs);     // θ' = θ + φ
#if defined(DISTRIBUTION_ASHIKHMIN_SHIRLEY)
    vec2 e = max(eigen.xy, vec2(0.0));
    s.farFieldScale = massAshikhminShirley(max(s.alpha, vec2(0.0))) / massAshikhminShirley(e);
    s.alpha = e;
#else
    // α' = √(k/λ) ≤ 1 (spec §3.2's range); Ward and GGX keep ∫D dA = 1 by their normalization.
    vec2 lambda = max(eigen.xy, vec2(LOBE_PRECISION_SCALE));
    s.alpha = (sigma == vec3(0.0)) ? s.alpha : sqrt(LOBE_PRECISION_SCALE / lambda);
    s.farFieldScale = 1.0;
#endif
}

// w and β of spec eq. (F14) (the model's HALO_WEIGHT, LINE_NARROWING, where their choice is
// measured): the rest is mostly a line along Σ's major axis, (1 − β) λ_min wide, with a halo of
// weight w that carries the rest of λ_min. Across the major axis a footprint's Δ is peaked with
// heavy tails, not Gaussian (spec §4.10).
const float HALO_WEIGHT = 0.1;
const float LINE_NARROWING = 0.65;

// The rest's covariance as a line and a halo of the same mean, spec eq. (F14) (the model's
// halo_split): Σ_line = Σ − β λ_min u uᵀ, Σ_halo = Σ + β λ_min (1 − w)/w u uᵀ, u the minor axis (y where
// Σ is round), u uᵀ = ½ (1 − a, 1 + a, −b), a = (Σxx − Σyy)/(λ_max − λ_min), b = 2Σxy/(λ_max − λ_min):
// no angle is formed. (1 − w) Σ_line + w Σ_halo = Σ.
void haloSplit(vec3 sigma, out vec3 line, out vec3 halo)
{
    float spread = length(vec2(sigma.x - sigma.y, 2.0 * sigma.z));   // λ_max − λ_min
    float minor = max(0.5 * (sigma.x + sigma.y - spread), 0.0);      // λ_min
    bool isotropic = !(spread > 0.0);
    float a = isotropic ? 1.0 : (sigma.x - sigma.y) / spread;
    float b = isotropic ? 0.0 : 2.0 * sigma.z / spread;
    vec3 across = 0.5 * vec3(1.0 - a, 1.0 + a, -b);
    float k = LINE_NARROWING * minor;
    line = sigma - k * across;
    halo = sigma + (k * (1.0 - HALO_WEIGHT) / HALO_WEIGHT) * across;
}

// One lobe as both parts of the rest (the per-texel model, and eq. (F9) alone):
// (1 − w) g D + w g D = g D exactly.
void singleRestLobe(inout SurfaceParams s, float scale)
{
    s.restAlpha = s.alpha.xyxy;
    s.restAnisotropy = s.anisotropy.xyxy;
    s.restScale = scale * vec2(1.0 - HALO_WEIGHT, HALO_WEIGHT);
}

// Spec eq. (F12): a rest mass below this holds no point of the footprint (filtering masses of
// exactly 1 in float32 leaves 1 − w ≈ 1e-7); the rest's lobe is then the core's, unwidened.
const float REST_MASS_MIN = 1e-6;

// The two parts of the footprint (spec eq. (F12)), in (T, B).
struct FootprintStatistics {
    float coreShare;   // c = b·w, the flat core (rendered with Δ = 0)
    vec2 mu;           // the rest's mean (the texel merged in by the blend b)
    vec3 sigma;        // the rest's covariance (Σxx, Σyy, Σxy), PSD
};

// Spec eq. (F12) from the filtered moment textures a = (E[(1−f)Δ], E[(1−f)Δx²], E[(1−f)Δy²]),
// b = (E[(1−f)ΔxΔy], w) (before eq. (21): turned here), the per-texel Δ (after eq. (21)) and the
// blend. b = 0: exactly the per-texel point mass (c = 0, μ = Δ_texel, Σ = 0); non-finite moments
// give that too.
FootprintStatistics footprintStatistics(vec4 a, vec2 b, vec2 texelDelta, float blend, vec2 rotation, vec2 scaleSign)
{
    bool finite = !any(isnan(a)) && !any(isinf(a)) && !any(isnan(b)) && !any(isinf(b));
    blend = finite ? blend : 0.0;
    FootprintStatistics f;
    f.coreShare = finite ? blend * clamp(b.y, 0.0, 1.0) : 0.0;
    vec2 restFirst = finite ? rotateDelta(a.xy, rotation, scaleSign) : vec2(0.0);
    vec3 restSecond = finite ? rotateCovariance(vec3(a.zw, b.x), rotation, scaleSign) : vec3(0.0);
    float keep = 1.0 - blend;
    vec2 first = keep * texelDelta + blend * restFirst;
    vec3 second = keep * vec3(texelDelta * texelDelta, texelDelta.x * texelDelta.y) + blend * restSecond;
    float mass = 1.0 - f.coreShare;
    bool empty = mass <= REST_MASS_MIN;
    f.mu = empty ? vec2(0.0) : first / mass;
    f.sigma = empty ? vec3(0.0) : scratchCovariance(f.mu, second / mass);
    return f;
}

// Spec eq. (F15) (the model's warp_mass_ratio): the normative smooth unwarp keeps
// r(|Δ|²) = (1 + √(1 − |Δ|²))/2 of a narrow lobe's mass at Δ, so the footprint average loses
// E[r] ≈ r(tr Σ + |μ|²) over the rest, where its widened lobes, shifted by μ alone, lose r(|μ|²):
// the rest is scaled by their ratio. The linear warp and the energy factor keep every lobe's mass: 1.
float warpMassRatio(vec2 mu, vec3 sigma)
{
#if defined(DEFORMATION_SMOOTH) && !defined(ENERGY_CONSERVING)
    float centre = dot(mu, mu);
    float meanSquare = centre + sigma.x + sigma.y;
    return (1.0 + sqrt(1.0 - clamp(meanSquare, 0.0, 1.0))) / (1.0 + sqrt(1.0 - clamp(centre, 0.0, 1.0)));
#else
    return 1.0;
#endif
}

// The two-part far field written into s (spec eq. (F13)–(F15)): the core keeps the material's
// lobe, undeformed; the rest is a widened line and halo at μ, with (1 − w) and w of (1 − c) m of the
// mass, and the
// whole rest widened as one lobe stays in s.alpha, s.anisotropy for the sampler and GGX's V.
void farFieldMixture(inout SurfaceParams s, FootprintStatistics f)
{
    s.coreShare = f.coreShare;
    s.coreAlpha = s.alpha;
    s.coreAnisotropy = s.anisotropy;
    s.delta = clampDelta(f.mu);
    float rest = (1.0 - f.coreShare) * warpMassRatio(f.mu, f.sigma);   // m = 1 where Σ = 0
    // Σ = 0 leaves the lobe as it is (eq. (F7): φ = 0, P' = P, g = 1; Σ_line = Σ_halo = 0): skipped
    // where magnified.
    singleRestLobe(s, rest);
    if (f.sigma != vec3(0.0)) {
        vec3 line, halo;
        haloSplit(f.sigma, line, halo);
        SurfaceParams a = s, b = s;
        farFieldLobe(a, line);
        farFieldLobe(b, halo);
        s.restAlpha = vec4(a.alpha, b.alpha);
        s.restAnisotropy = vec4(a.anisotropy, b.anisotropy);
        s.restScale = rest * vec2((1.0 - HALO_WEIGHT) * a.farFieldScale, HALO_WEIGHT * b.farFieldScale);
        farFieldLobe(s, f.sigma);
    }
}

// The two-part far-field distribution, spec eq. (F13) (the model's d_far_field_mixture).
float D_FarFieldMixture(vec3 h, SurfaceParams s, FootprintStatistics f)
{
    farFieldMixture(s, f);
    return D_Deformed(h, s);
}

// The far-field deformed distribution, spec eq. (F9): D' of the widened lobe shifted by μ = s.delta
// through the compiled warp (× the energy factor when flagged). Σ = 0 is D_Deformed(h, s).
float D_FarField(vec3 h, SurfaceParams s, vec3 sigma)
{
    farFieldLobe(s, sigma);
    singleRestLobe(s, s.farFieldScale);
    s.coreShare = 0.0;
    return D_Deformed(h, s);
}
