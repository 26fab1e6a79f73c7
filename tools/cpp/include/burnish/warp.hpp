// The deformation of the distribution, spec §3.5: forward warps (23)–(24), the ray ratio (26),
// the unwarps (27), (28), (33), the Jacobians (37) and the energy factor (31) with (32), and
// the deformed distribution D' of eq. (29).
//
// Disk points are in the (T, B) plane of the shading frame. Functions that need the cosine
// z = √(1 − |p|²) take the 3D unit vector h and use h.z: 1 − |p|² loses its digits at the rim.
#pragma once

#include "common.hpp"
#include "distributions.hpp"

#include <algorithm>
#include <cmath>

namespace burnish {

enum class Deformation { None, Linear, Smooth, SmoothExact };   // SmoothExact: non-normative, eq. (33)

// Smallest h.z at which the smooth energy factor is evaluated: it grows like 1 / h.z at the
// rim (spec eq. (32)); far below the smallest h.z of the test vectors (1e-7), spec §4.2.
template <typename T> constexpr T kHzMin = T(1e-12);
// Newton steps of the exact smooth inverse: twelve reach float64 rounding everywhere
// (≤ 3.2e-15), spec eq. (33).
constexpr int kExactInverseSteps = 12;

// 1 − |p| formed as z² / (1 + |p|) from the 3D vector: no cancellation at the rim.
template <typename T>
inline T oneMinusRadius(Vec3<T> h)
{
    return h.z * h.z / (T(1) + length(h.xy()));
}

// T_lin(p) = p + (1 − |p|) Δ; spec eq. (23) (paper eq. 3).
template <typename T>
inline Vec2<T> warpLinear(Vec3<T> h, Vec2<T> delta)
{
    return h.xy() + oneMinusRadius(h) * delta;
}

// T_smooth(p) = p + √(1 − |p|) Δ; spec eq. (24) (paper eq. 4).
template <typename T>
inline Vec2<T> warpSmooth(Vec3<T> h, Vec2<T> delta)
{
    return h.xy() + std::sqrt(oneMinusRadius(h)) * delta;
}

// The ray ratio t(p') = |R'p'| / |R'C'| without cancellation; spec eq. (26).
// h: unit half vector in (T, B, N); delta: Δ after the clamp of eq. (22).
template <typename T>
inline T rayRatio(Vec3<T> h, Vec2<T> delta)
{
    Vec2<T> w = h.xy() - delta;
    T c = h.z * h.z;                    // 1 − |p'|² from the 3D vector, eq. (26)
    T k = T(1) - dot(delta, delta);     // ≥ 0.0199 after the clamp
    T a = dot(delta, w);
    return c / (k - a + std::sqrt(a * a + k * dot(w, w)));   // denominator ≥ k > 0
}

// T_lin⁻¹(p') = p' − t Δ, exact; spec eq. (27).
template <typename T>
inline Vec2<T> unwarpLinear(Vec3<T> h, Vec2<T> delta)
{
    return h.xy() - rayRatio(h, delta) * delta;
}

// A(p') = p' − √t Δ, the normative smooth unwarp (paper eq. 5); spec eq. (28).
template <typename T>
inline Vec2<T> unwarpSmooth(Vec3<T> h, Vec2<T> delta)
{
    return h.xy() - std::sqrt(std::max(rayRatio(h, delta), T(0))) * delta;
}

// Exact inverse of eq. (24) (non-normative): p = p' − s Δ with s the root in [0, 1] of the
// convex f(s) = s² + |p' − s Δ| − 1; spec eq. (33). Safeguarded Newton from s₀ = √t: the
// bracket [lo, hi] follows the sign of f, and a step that leaves it or is not finite bisects.
template <typename T>
inline Vec2<T> unwarpSmoothExact(Vec3<T> h, Vec2<T> delta)
{
    Vec2<T> pp = h.xy();
    if (!(dot(pp, pp) < T(1))) {
        return pp;                      // the rim is fixed: s = 0
    }
    T lo = T(0), hi = T(1);
    T s = std::sqrt(std::max(rayRatio(h, delta), T(0)));
    for (int step = 0; step < kExactInverseSteps; ++step) {
        Vec2<T> r = pp - s * delta;
        T rLen = length(r);
        T f = s * s + rLen - T(1);
        if (f > T(0)) {
            hi = s;
        } else {
            lo = s;
        }
        // f'(s) = 2s − Δ·(p' − sΔ)/|p' − sΔ|; the left slope 2s where p' = sΔ (eq. (33)).
        T slope = rLen > T(0) ? T(2) * s - dot(delta, r) / rLen : T(2) * s;
        T next = s - f / slope;
        if (!std::isfinite(next) || !(next > lo) || !(next < hi)) {
            next = T(0.5) * (lo + hi);
        }
        s = next;
    }
    return pp - s * delta;
}

// J_lin(p) = 1 − Δ·p̂ of T_lin at p; spec eq. (37). At the cone point p = 0 the mean over
// directions, 1, is used (spec §3.5).
template <typename T>
inline T jacobianLinear(Vec2<T> p, Vec2<T> delta)
{
    T r = length(p);
    return r > T(0) ? T(1) - dot(delta, p) / r : T(1);
}

// J_smooth(p) = 1 − Δ·p̂ / (2√(1 − |p|)) of T_smooth at p = h.xy; spec eq. (37).
template <typename T>
inline T jacobianSmooth(Vec3<T> h, Vec2<T> delta)
{
    T r = length(h.xy());
    T g = std::sqrt(oneMinusRadius(h));   // √(1 − |p|)
    return r > T(0) ? T(1) - dot(delta, h.xy()) / (r * T(2) * g) : T(1);
}

// Radius about C' = Δ within which the energy factors take their mean over directions; spec §3.5
// (float32 puts a half vector aimed at C' within ~1e-7 of it, a hundred times inside).
template <typename T> constexpr T kConeRadius = T(1e-5);

// |w| ≤ r_cone with w = p' − Δ formed from this implementation's own h and Δ; spec §3.5.
template <typename T>
inline bool atConePoint(Vec3<T> h, Vec2<T> delta)
{
    Vec2<T> w = h.xy() - delta;
    return dot(w, w) <= kConeRadius<T> * kConeRadius<T>;
}

// Energy factor of the linear mode, 1 / J_lin(p) at p = T_lin⁻¹(p'); spec eq. (31).
// J_lin ≥ 1 − |Δ| ≥ 0.01 after the clamp. Within r_cone of C' it is 1, whatever the
// rounding-small p (spec §3.5).
template <typename T>
inline T energyFactorLinear(Vec3<T> h, Vec2<T> p, Vec2<T> delta)
{
    return atConePoint(h, delta) ? T(1) : T(1) / jacobianLinear(p, delta);
}

// Energy factor of the smooth mode, |det DA(p')| = |1 − Δ·∇√t|; spec eq. (31) with (35).
template <typename T>
inline T energyFactorSmooth(Vec3<T> h, Vec2<T> delta)
{
    Vec2<T> w = h.xy() - delta;
    T hz = std::max(h.z, kHzMin<T>);
    T k = T(1) - dot(delta, delta);
    T a = dot(delta, w);
    T q = std::sqrt(a * a + k * dot(w, w));
    T m = k - a + q;                    // ≥ k > 0
    // Within r_cone of p' = C' (q → 0) t has a cone point: ∇q is replaced by 0, its mean over
    // directions (spec §3.5, decided on this implementation's own w).
    Vec2<T> gradQ = !atConePoint(h, delta) && q > T(0) ? (a * delta + k * w) * (T(1) / q) : Vec2<T>{};
    T deltaGradM = dot(delta, gradQ - delta);
    T sm = std::sqrt(m);
    T deltaGradSqrtT = -dot(delta, h.xy()) / (sm * hz) - hz * deltaGradM / (T(2) * m * sm);
    return std::abs(T(1) - deltaGradSqrtT);
}

// The ratio τ of U(p') = p' − τ Δ for a mode: 0 (none), t (linear, eq. (27)), √t (smooth,
// eq. (28)) or the root s of eq. (33) (smooth-exact).
template <typename T>
inline T unwarpRatio(Vec3<T> h, Vec2<T> delta, Deformation mode)
{
    switch (mode) {
    case Deformation::Linear: return rayRatio(h, delta);
    case Deformation::Smooth: return std::sqrt(std::max(rayRatio(h, delta), T(0)));
    case Deformation::SmoothExact: {
        Vec2<T> p = unwarpSmoothExact(h, delta);
        T d2 = dot(delta, delta);
        return d2 > T(0) ? dot(h.xy() - p, delta) / d2 : T(0);
    }
    case Deformation::None: break;
    }
    return T(0);
}

// U(p') of spec eq. (29) for a deformation mode.
template <typename T>
inline Vec2<T> unwarp(Vec3<T> h, Vec2<T> delta, Deformation mode)
{
    if (mode == Deformation::SmoothExact) {
        return unwarpSmoothExact(h, delta);
    }
    return h.xy() - unwarpRatio(h, delta, mode) * delta;
}

// z² = 1 − |U(p')|² of the unwarped point p = p' − τΔ, as h_z² + τ (2 Δ·p' − τ |Δ|²): h_z² from
// the 3D vector (as eq. (26) requires for c) keeps the digits that 1 − |p|² loses at the rim.
template <typename T>
inline T unwarpZ2(Vec3<T> h, Vec2<T> delta, T tau)
{
    return h.z * h.z + tau * (T(2) * dot(delta, h.xy()) - tau * dot(delta, delta));
}

// The factor of eq. (31) (1 for `none`): p = U(p') already computed. For the non-normative
// exact inverse it is 1 / |J_smooth(p)| (spec §3.5, eq. (37)).
template <typename T>
inline T energyFactor(Vec3<T> h, Vec2<T> p, Vec2<T> delta, Deformation mode)
{
    switch (mode) {
    case Deformation::Linear: return energyFactorLinear(h, p, delta);
    case Deformation::Smooth: return energyFactorSmooth(h, delta);
    case Deformation::SmoothExact: {
        T pz = std::sqrt(std::max(unwarpZ2(h, delta, unwarpRatio(h, delta, mode)), T(0)));
        return T(1) / std::abs(jacobianSmooth(Vec3<T>{p.x, p.y, pz}, delta));
    }
    case Deformation::None: break;
    }
    return T(1);
}

// D'(h) = D(R(−θ) U(p')), times the factor of eq. (31) when energyConserving; spec eq. (29).
// h: unit half vector in (T, B, N); delta: clamped Δ; theta: anisotropy rotation (eq. (3)).
template <typename T>
inline T D_Deformed(Vec3<T> h, Vec2<T> delta, T theta, const Lobe<T>& lobe, Deformation mode,
                    bool energyConserving)
{
    if (!(h.z > T(0))) {
        return T(0);                    // below the horizon, eq. (29)
    }
    T tau = unwarpRatio(h, delta, mode);
    Vec2<T> p = mode == Deformation::SmoothExact ? unwarpSmoothExact(h, delta) : h.xy() - tau * delta;
    T z2 = unwarpZ2(h, delta, tau);
    if (!(z2 > T(0))) {
        return T(0);                    // U(p') on or outside the rim, eq. (29)
    }
    T d = D_Material(rotate(p, std::cos(theta), -std::sin(theta)), z2, lobe);   // R(−θ) p
    if (energyConserving) {
        d *= energyFactor(h, p, delta, mode);
    }
    return d;
}

}  // namespace burnish
