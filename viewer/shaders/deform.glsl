// The MDF deformation of spec §3.5: forward warps, unwarps, Jacobians and the energy factor.
// Included only by programs of materials with EXT_materials_scratched_anisotropy under the `mdf`
// technique with a linear or smooth deformation (`none` needs none of it); each mode compiles
// only its own functions, the Jacobian of the unwarp only with ENERGY_CONSERVING. No uniforms.
// UNWARP_SMOOTH_NEWTON_STEPS=N (a value define) swaps the normative smooth unwarp for N steps of
// the exact inverse (non-normative, for the accuracy study only).

// Disk points live in the (T, B) tangent frame; Δ is clamped to |Δ| ≤ 0.99 (spec eq. (22)).

#if !defined(DEFORMATION_LINEAR) && !defined(DEFORMATION_SMOOTH)
#error "deform.glsl needs DEFORMATION_LINEAR or DEFORMATION_SMOOTH"
#endif

#include "math.glsl"

// Cone-point radius of the energy factor, spec §3.5: within it of C' (|p' − Δ| from this
// shader's own h and Δ) the factor is its direction average. Float32 puts p' = C' within ~1e-7.
const float CONE_RADIUS = 1e-5;

bool atConePoint(vec3 h, vec2 delta)
{
    vec2 w = h.xy - delta;
    return dot(w, w) <= CONE_RADIUS * CONE_RADIUS;
}

// The pieces of the ray ratio, spec eq. (26), with w = p' − Δ, c = h.z², k = 1 − |Δ|²,
// a = Δ·w and q = √(a² + k|w|²): returns (a − q, q). a − q is formed without cancellation:
// for a > 0 it is −k|w|²/(q + a) (q ≈ a there), otherwise both terms have the same sign.
vec2 rayRatioTerms(vec2 w, vec2 delta, float k)
{
    float a = dot(delta, w);
    float w2 = dot(w, w);
    float q = sqrt(a * a + k * w2);
    float aMinusQ = a > 0.0 ? -k * w2 / (q + a) : a - q;
    return vec2(aMinusQ, q);
}

// t(p') = |R'p'|/|R'C'| = c / (k − Δ·w + q); spec eq. (26). The denominator is ≥ k > 0, so t is
// finite everywhere: 1 at p' = C' (literal eq. 5 is 0/0 there), 0 on the rim.
float rayRatio(vec3 h, vec2 delta)
{
    float k = 1.0 - dot(delta, delta);
    float aMinusQ = rayRatioTerms(h.xy - delta, delta, k).x;
    return h.z * h.z / (k - aMinusQ);
}

// 1 − |p' − sΔ|² = c + s (2 Δ·p' − s |Δ|²), exact algebra that keeps the digits of c = h.z²
// near the rim where 1 − |p|² from p would cancel; the z2 that D needs.
float unwarpedZ2(vec3 h, vec2 delta, float s)
{
    return h.z * h.z + s * (2.0 * dot(delta, h.xy) - s * dot(delta, delta));
}

#if defined(DEFORMATION_LINEAR)
// Paper eq. 3; spec eq. (23). Forward warp, used by the environment sampler.
vec2 warpLinear(vec2 p, vec2 delta)
{
    return p + (1.0 - length(p)) * delta;
}

// Exact inverse of the linear warp, p' − tΔ; paper eq. 5, spec eq. (27).
vec2 unwarpLinear(vec3 h, vec2 delta)
{
    return h.xy - rayRatio(h, delta) * delta;
}

// det DT = 1 − Δ·p̂; spec eq. (31), (37). p = 0 is a cone point: 1 there, the direction average.
float jacobianLinear(vec2 p, vec2 delta)
{
    float r = length(p);
    return r > 0.0 ? 1.0 - dot(delta, p) / r : 1.0;
}
#endif

#if defined(DEFORMATION_SMOOTH)
// The normative smooth unwarp A(p') = p' − √t Δ; paper eq. 5, spec eq. (28).
vec2 unwarpSmooth(vec3 h, vec2 delta)
{
    return h.xy - sqrt(max(rayRatio(h, delta), 0.0)) * delta;
}
#endif

#if defined(DEFORMATION_SMOOTH) && defined(UNWARP_SMOOTH_NEWTON_STEPS)
// Paper eq. 4; spec eq. (24). Forward warp: the environment sampler of the exact-inverse variant
// (|p| ≤ 1), whose D' it samples exactly.
vec2 warpSmooth(vec2 p, vec2 delta)
{
    return p + sqrt(max(1.0 - length(p), 0.0)) * delta;
}

// det DT of the smooth warp, 1 − Δ·p̂ / (2√(1 − |p|)); spec eq. (37). Negative in the fold band.
float jacobianSmooth(vec2 p, vec2 delta)
{
    float r = length(p);
    if (!(r > 0.0)) return 1.0;  // cone point at p = 0: the direction average
    return 1.0 - dot(delta, p) / (r * 2.0 * sqrt(max(1.0 - r, 0.0)));
}
#endif

#if defined(DEFORMATION_SMOOTH) && defined(UNWARP_SMOOTH_NEWTON_STEPS)
// Non-normative comparison variant (the speed/error study, `burnish bench tradeoff`): the exact
// inverse of the smooth warp by safeguarded Newton, spec eq. (33), as the model's
// unwarp_smooth_exact. Solves f(s) = s² + |p' − sΔ| − 1 = 0 on [0, 1] (convex, f(0) ≤ 0 ≤ f(1))
// from s = √t of paper eq. 5, keeping a bracket and bisecting when a step leaves it. Returns s.
float unwarpSmoothNewton(vec3 h, vec2 delta)
{
    float lo = 0.0, hi = 1.0;
    float s = sqrt(clamp(rayRatio(h, delta), 0.0, 1.0));
    for (int i = 0; i < UNWARP_SMOOTH_NEWTON_STEPS; ++i) {
        vec2 q = h.xy - s * delta;
        float qlen = length(q);
        float f = s * s + qlen - 1.0;
        if (f < 0.0) lo = s;
        if (f > 0.0) hi = s;
        // f is not differentiable where q = 0 (p at the centre): the left slope, as the model.
        float df = 2.0 * s - (qlen > 0.0 ? dot(delta, q) / qlen : 0.0);
        float step = f == 0.0 ? s : s - f / df;
        s = (step >= lo && step <= hi) ? step : 0.5 * (lo + hi);
    }
    return s;
}
#endif

// U(p') of spec eq. (29) for the compiled mode, as (p, z2) with z2 = 1 − |p|².
vec3 unwarp(vec3 h, vec2 delta)
{
#if defined(DEFORMATION_LINEAR)
    float s = rayRatio(h, delta);
#elif defined(UNWARP_SMOOTH_NEWTON_STEPS)
    float s = unwarpSmoothNewton(h, delta);
#else
    float s = sqrt(max(rayRatio(h, delta), 0.0));
#endif
    return vec3(h.xy - s * delta, unwarpedZ2(h, delta, s));
}

#if defined(DEFORMATION_SMOOTH) && (defined(ENERGY_CONSERVING) || defined(USE_IBL))
// det DA(p') = 1 − Δ·∇√t of the normative unwarp; spec eq. (31). With m = k − (a − q):
// ∇m = ((a − q)Δ + k w)/q, ∇t = (−2p' m − c ∇m)/m², ∇√t = ∇t/(2√t). Within CONE_RADIUS of
// p' = C' (q = 0) the cone point takes ∇q = 0 (∇m = −Δ), spec §3.5. Grows like 1/√c at the rim.
float jacobianUnwarpSmooth(vec3 h, vec2 delta)
{
    vec2 w = h.xy - delta;
    float c = h.z * h.z;
    float k = 1.0 - dot(delta, delta);
    vec2 terms = rayRatioTerms(w, delta, k);
    float m = k - terms.x;
    bool regular = terms.y > 0.0 && !atConePoint(h, delta);
    vec2 gradM = regular ? (terms.x * delta + k * w) / terms.y : -delta;
    vec2 gradT = (-2.0 * m * h.xy - c * gradM) / (m * m);
    float t = c / m;
    return 1.0 - dot(delta, gradT) / (2.0 * sqrt(t));
}
#endif

#if defined(DEFORMATION_SMOOTH) && defined(USE_IBL) && !defined(UNWARP_SMOOTH_NEWTON_STEPS)
// Newton steps of preimageSmooth. Measured with a float64 transcription of the loop against the
// model's unwarp_smooth, 4·10⁵ uniform disk points p per |Δ| ∈ {0.1, 0.5, 0.99}: max |A(p') − p|
// is 7e-2 … 1e-1 after 3 steps, 7e-4 … 3e-3 after 6, and 4e-5 … 1e-7 after 8 (≤ 8e-9 away from
// the rim's last 1e-3); every p' stayed inside the disk.
const int PREIMAGE_SMOOTH_STEPS = 8;

// The point p' with A(p') = p for the normative smooth unwarp A (spec eq. (28)): the environment
// sampler draws p from D and needs the h' whose D'(h') = D(A(h')) is D(p), so that the estimator's
// D'/pdf ratio is exactly that of the undeformed sampler (a forward warp T with A ≠ T⁻¹ leaves
// D(A(T(p)))/D(p) far from 1 on sharp lobes: dark speckles and a bias at any sample count).
// Through the linear warp's exact inverse q = p' − tΔ with t = 1 − |q| = u²:
// A(p') = q + (u² − u)Δ, so q = p + (u − u²)Δ and u solves F(u) = u² + |q(u)| − 1 = 0 on
// [0, 1] (F(0) = |p| − 1 ≤ 0 ≤ F(1) = |p|): bracketed Newton from u = √(1 − |p|) (the Δ = 0
// root), bisecting when a step leaves the bracket. Returns p' = q + u²Δ.
vec2 preimageSmooth(vec2 p, vec2 delta)
{
    float lo = 0.0, hi = 1.0;
    float u = sqrt(max(1.0 - length(p), 0.0));
    for (int i = 0; i < PREIMAGE_SMOOTH_STEPS; ++i) {
        vec2 q = p + (u - u * u) * delta;
        float qlen = length(q);
        float f = u * u + qlen - 1.0;
        if (f < 0.0) lo = u;
        if (f > 0.0) hi = u;
        // |q| has a kink at q = 0: the slope of u² alone there.
        float df = 2.0 * u + (qlen > 0.0 ? (1.0 - 2.0 * u) * dot(q, delta) / qlen : 0.0);
        float step = f == 0.0 ? u : u - f / df;
        u = (step >= lo && step <= hi) ? step : 0.5 * (lo + hi);
    }
    return p + u * delta;   // q + u²Δ = p + (u − u²)Δ + u²Δ
}
#endif

#if defined(ENERGY_CONSERVING)

// The energy-conserving factor of spec eq. (31) at h, given p = U(p'):
// linear 1/J_lin(p), smooth |det DA(p')|.
float energyFactor(vec3 h, vec2 delta, vec2 p)
{
#if defined(DEFORMATION_LINEAR)
    if (atConePoint(h, delta)) return 1.0;   // spec §3.5: J_lin = 1 within CONE_RADIUS of C'
    return 1.0 / jacobianLinear(p, delta);
#elif defined(UNWARP_SMOOTH_NEWTON_STEPS)
    return 1.0 / abs(jacobianSmooth(p, delta));  // the exact inverse: 1/|det DT(p)|
#else
    return abs(jacobianUnwarpSmooth(h, delta));
#endif
}
#endif
