// Samplers of the three distributions and of the deformed distribution, and their densities;
// spec §3.7 eq. (28), (31)–(33), (38), with the float32 care of spec §4.4.
// Each sampler maps u ∈ [0, 1)² to a unit half vector in the anisotropy frame.
#pragma once

#include "common.hpp"
#include "distributions.hpp"
#include "warp.hpp"

#include <algorithm>
#include <cmath>

namespace burnish {

template <typename T>
struct HalfVectorSample {
    Vec3<T> h{};                        // unit half vector
    T pdf = T(0);                       // density per solid angle of h
    bool valid = false;                 // false: the sample was lost (pushed past the rim)
};

namespace detail {
// (cos φ, sin φ) of atan2(sy · sin 2πu₁, sx · cos 2πu₁), without atan2.
template <typename T>
inline Vec2<T> azimuth(T u1, T sx, T sy)
{
    Vec2<T> d{sx * std::cos(kTwoPi<T> * u1), sy * std::sin(kTwoPi<T> * u1)};
    T len = length(d);
    return len > T(0) ? d * (T(1) / len) : Vec2<T>{T(1), T(0)};
}

// h from φ and tan²θ with no cancellation: cos θ = 1/√(1 + tan²θ), sin θ = tan θ cos θ (§4.4).
template <typename T>
inline Vec3<T> fromTan2(Vec2<T> phi, T tan2)
{
    if (!std::isfinite(tan2)) {
        return {phi.x, phi.y, T(0)};    // u₂ → 1: the horizon
    }
    T cosTheta = T(1) / std::sqrt(T(1) + tan2);
    T sinTheta = std::sqrt(tan2) * cosTheta;
    return {sinTheta * phi.x, sinTheta * phi.y, cosTheta};
}
}  // namespace detail

// Ashikhmin & Shirley 2000 §3; spec eq. (31). pdf_ω = D_AS (per solid angle, not D h_z).
template <typename T>
inline HalfVectorSample<T> sampleAshikhminShirley(T u1, T u2, T ex, T ey)
{
    Vec2<T> phi = detail::azimuth(u1, std::sqrt(ey + T(1)), std::sqrt(ex + T(1)));
    // cos φ pairs with √(e_y + 1) cos 2πu₁ and sin φ with √(e_x + 1) sin 2πu₁ (eq. (31)).
    T eps = ex * phi.x * phi.x + ey * phi.y * phi.y;
    // cos θ = (1 − u₂)^(1/(ε+1)) = e^g, g = u₂ L(u₂) / (ε + 1) ≤ 0; 1 − cos θ = −expm1(g) (§4.4).
    T g = u2 * log1pRatio(u2) / (eps + T(1));
    T cosTheta = std::exp(g);
    T oneMinusCos = -std::expm1(g);
    T sinTheta = std::sqrt(std::max(oneMinusCos * (T(1) + cosTheta), T(0)));
    HalfVectorSample<T> s;
    s.h = {sinTheta * phi.x, sinTheta * phi.y, cosTheta};
    s.pdf = D_AshikhminShirley(s.h.xy(), ex, ey);
    s.valid = s.pdf > T(0);
    return s;
}

// Walter 2005; spec eq. (32). pdf_ω = D_Ward h_z.
template <typename T>
inline HalfVectorSample<T> sampleWard(T u1, T u2, T ax, T ay)
{
    ax = std::max(ax, kAlphaMin<T>);
    ay = std::max(ay, kAlphaMin<T>);
    Vec2<T> phi = detail::azimuth(u1, ax, ay);
    T denom = phi.x * phi.x / (ax * ax) + phi.y * phi.y / (ay * ay);
    T tan2 = (-u2 * log1pRatio(u2)) / denom;        // −log(1 − u₂) as −u₂ L(u₂), §4.4
    HalfVectorSample<T> s;
    s.h = detail::fromTan2(phi, tan2);
    s.pdf = D_Ward(s.h.xy(), ax, ay) * s.h.z;
    s.valid = s.pdf > T(0);
    return s;
}

// Walter et al. 2007 eq. 35–36, anisotropic; spec eq. (33). pdf_ω = D_GGX h_z.
template <typename T>
inline HalfVectorSample<T> sampleGGX(T u1, T u2, T at, T ab)
{
    at = std::max(at, kAlphaMin<T>);
    ab = std::max(ab, kAlphaMin<T>);
    Vec2<T> phi = detail::azimuth(u1, at, ab);
    T denom = phi.x * phi.x / (at * at) + phi.y * phi.y / (ab * ab);
    T tan2 = u2 / ((T(1) - u2) * denom);
    HalfVectorSample<T> s;
    s.h = detail::fromTan2(phi, tan2);
    s.pdf = D_GGX(s.h.xy(), at, ab) * s.h.z;
    s.valid = s.pdf > T(0);
    return s;
}

// The undeformed sampler of the material's distribution (anisotropy frame).
template <typename T>
inline HalfVectorSample<T> sampleDistribution(T u1, T u2, const Lobe<T>& lobe)
{
    switch (lobe.distribution) {
    case Distribution::Ward: return sampleWard(u1, u2, lobe.a, lobe.b);
    case Distribution::GGX: return sampleGGX(u1, u2, lobe.a, lobe.b);
    case Distribution::AshikhminShirley: break;
    }
    return sampleAshikhminShirley(u1, u2, lobe.a, lobe.b);
}

// Density of the undeformed sampler at a unit half vector of the anisotropy frame.
template <typename T>
inline T pdfDistribution(Vec3<T> hA, const Lobe<T>& lobe)
{
    T d = D_Material(hA.xy(), lobe);
    return lobe.distribution == Distribution::AshikhminShirley ? d : d * hA.z;
}

// Sampling the deformed distribution (spec §3.7, §4.4 steps 1–3): draw h, turn it into the
// shading frame by R(θ), push p = h.xy through the forward warp of the mode, lift p' to h' and
// give pdf_ω(h') = pdf_ω(h) z(p') / (z(p) |J_T(p)|); spec eq. (28). The non-normative
// SmoothExact mode samples with the smooth forward warp, as the normative Smooth does.
template <typename T>
inline HalfVectorSample<T> sampleDeformed(T u1, T u2, const Lobe<T>& lobe, T theta, Vec2<T> delta,
                                          Deformation mode)
{
    HalfVectorSample<T> s = sampleDistribution(u1, u2, lobe);
    if (!s.valid) {
        return s;
    }
    Vec2<T> pxy = rotate(s.h.xy(), std::cos(theta), std::sin(theta));   // R(θ): shading frame
    Vec3<T> h{pxy.x, pxy.y, s.h.z};
    Vec2<T> pp = h.xy();
    T jacobian = T(1);
    switch (mode) {
    case Deformation::Linear:
        pp = warpLinear(h, delta);
        jacobian = jacobianLinear(h.xy(), delta);
        break;
    case Deformation::Smooth:
    case Deformation::SmoothExact:
        pp = warpSmooth(h, delta);
        jacobian = jacobianSmooth(h, delta);
        break;
    case Deformation::None: break;
    }
    T r2 = dot(pp, pp);
    HalfVectorSample<T> out;
    if (!(r2 < T(1)) || !(jacobian != T(0))) {
        return out;                     // pushed on or past the rim: contributes 0 (spec §3.7)
    }
    T zp = std::sqrt(T(1) - r2);
    out.h = {pp.x, pp.y, zp};
    out.pdf = mode == Deformation::None ? s.pdf : s.pdf * zp / (h.z * std::abs(jacobian));
    out.valid = out.pdf > T(0) && std::isfinite(out.pdf);
    return out;
}

// pdf_ω(h') of sampleDeformed at a given h' (for multiple importance sampling): the preimage p by
// eq. (23) (linear) or the exact inverse eq. (27) (smooth), then eq. (28).
template <typename T>
inline T pdfDeformed(Vec3<T> hp, const Lobe<T>& lobe, T theta, Vec2<T> delta, Deformation mode)
{
    if (!(hp.z > T(0))) {
        return T(0);
    }
    Vec2<T> p = hp.xy();
    if (mode == Deformation::Linear) {
        p = unwarpLinear(hp, delta);
    } else if (mode == Deformation::Smooth || mode == Deformation::SmoothExact) {
        p = unwarpSmoothExact(hp, delta);
    }
    T r2 = dot(p, p);
    if (!(r2 < T(1))) {
        return T(0);
    }
    T zp = std::sqrt(T(1) - r2);
    Vec3<T> h{p.x, p.y, zp};
    Vec2<T> pa = rotate(p, std::cos(theta), -std::sin(theta));         // R(−θ): anisotropy frame
    T pdf = pdfDistribution(Vec3<T>{pa.x, pa.y, zp}, lobe);
    if (mode == Deformation::None) {
        return pdf;
    }
    T jacobian = mode == Deformation::Linear ? jacobianLinear(p, delta) : jacobianSmooth(h, delta);
    return pdf * hp.z / (zp * std::abs(jacobian));
}

// pdf_ω(l) = pdf_ω(h') / (4 |v·h'|) for l = 2 (v·h') h' − v; spec eq. (38).
template <typename T>
inline T pdfLight(T pdfHalf, T VoH)
{
    return pdfHalf / (T(4) * std::abs(VoH));
}

}  // namespace burnish
