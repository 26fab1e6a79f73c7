// The three microfacet distributions of spec §3.2, as functions of a disk point p = (x, y) in
// the anisotropy frame (spec eq. (3)); every D is 0 on and outside the rim.
#pragma once

#include "common.hpp"

#include <algorithm>
#include <cmath>

namespace burnish {

// Smallest width of Ward and GGX; spec §3.2 "Smallest widths": below it α_x α_y drifts toward
// float32 underflow and D becomes ∞ · 0.
template <typename T> constexpr T kAlphaMin = T(1e-4);

// L(s) = log1p(−s) / s on [0, 1), L(0) = −1; spec eq. (5). std::log1p is accurate in float and
// double, so no series is needed here (GLSL has no log1p and needs one, spec §4.2).
template <typename T>
inline T log1pRatio(T s)
{
    return s > T(0) ? std::log1p(-s) / s : T(-1);   // the pole: the limit, with no 0/0
}

// Every D takes the disk point p and its z² = 1 − |p|². Callers that know z² more accurately
// than 1 − |p|² (from the 3D half vector, spec eq. (22), or through the unwarp, warp.hpp
// unwarpZ2) pass it; the two-argument forms compute it from p. Near the rim 1 − |p|² rounds to 0
// in float32 below h_z ≈ 2.4e-4, where GGX and an Ashikhmin–Shirley axis of exponent 0 do not
// vanish (spec §4.6 "next to the rim").

// Ashikhmin & Shirley 2000 (paper eq. 1); spec eq. (4) in the required form (5).
// p: disk point in the anisotropy frame; ex, ey in [0, 1e5].
template <typename T>
inline T D_AshikhminShirley(Vec2<T> p, T z2, T ex, T ey)
{
    if (!(z2 > T(0))) {
        return T(0);                    // on or past the rim (also NaN input), spec §3.2
    }
    T rho2 = dot(p, p);
    // L(ρ²) = log(z²)/ρ² where 1 − ρ² is better known as z² (ρ² > 0.5: no cancellation in log).
    T L = rho2 > T(0.5) ? std::log(z2) / rho2 : log1pRatio(rho2);
    T norm = std::sqrt((ex + T(1)) * (ey + T(1))) / kTwoPi<T>;
    return norm * std::exp(T(0.5) * (ex * p.x * p.x + ey * p.y * p.y) * L);
}

template <typename T>
inline T D_AshikhminShirley(Vec2<T> p, T ex, T ey)
{
    return D_AshikhminShirley(p, T(1) - dot(p, p), ex, ey);
}

// Ward 1992 in the Beckmann-normalized form of Walter 2005; spec eq. (6). Widths below
// kAlphaMin are raised to it (spec §3.2).
template <typename T>
inline T D_Ward(Vec2<T> p, T z2, T ax, T ay)
{
    ax = std::max(ax, kAlphaMin<T>);
    ay = std::max(ay, kAlphaMin<T>);
    if (!(z2 > T(0))) {
        return T(0);                    // on or past the rim, spec §3.2
    }
    T qx = p.x / ax, qy = p.y / ay;
    // Near the rim −|q|²/z² sends exp() to 0 before z2² can underflow (spec §4.2).
    return std::exp(-(qx * qx + qy * qy) / z2) / (kPi<T> * ax * ay * z2 * z2);
}

// Anisotropic GGX (Trowbridge–Reitz, Walter et al. 2007) as in KHR_materials_anisotropy;
// spec eq. (7). at, ab: α_t along x_a, α_b along y_a; raised to kAlphaMin (spec §3.2).
template <typename T>
inline T D_GGX(Vec2<T> p, T z2, T at, T ab)
{
    at = std::max(at, kAlphaMin<T>);
    ab = std::max(ab, kAlphaMin<T>);
    if (!(z2 > T(0))) {
        return T(0);                    // on or past the rim, spec §3.2
    }
    T qx = p.x / at, qy = p.y / ab;
    T k = qx * qx + qy * qy + z2;       // ≥ 1 for α ≤ 1: the rounding of z2 is harmless
    return T(1) / (kPi<T> * at * ab * k * k);
}

template <typename T>
inline T D_Ward(Vec2<T> p, T ax, T ay)
{
    return D_Ward(p, T(1) - dot(p, p), ax, ay);
}

template <typename T>
inline T D_GGX(Vec2<T> p, T at, T ab)
{
    return D_GGX(p, T(1) - dot(p, p), at, ab);
}

enum class Distribution { AshikhminShirley, Ward, GGX };

// The material's lobe: the distribution and its two parameters, (e_x, e_y), (α_x, α_y) or
// (α_t, α_b) (spec §3.2; the GGX widths from eq. (8), not a roughness).
template <typename T>
struct Lobe {
    Distribution distribution = Distribution::AshikhminShirley;
    T a = T(100), b = T(100);
};

// D of the material's distribution at a disk point p_a of the anisotropy frame (spec §3.2).
template <typename T>
inline T D_Material(Vec2<T> pA, T z2, const Lobe<T>& lobe)
{
    switch (lobe.distribution) {
    case Distribution::Ward: return D_Ward(pA, z2, lobe.a, lobe.b);
    case Distribution::GGX: return D_GGX(pA, z2, lobe.a, lobe.b);
    case Distribution::AshikhminShirley: break;
    }
    return D_AshikhminShirley(pA, z2, lobe.a, lobe.b);
}

template <typename T>
inline T D_Material(Vec2<T> pA, const Lobe<T>& lobe)
{
    return D_Material(pA, T(1) - dot(pA, pA), lobe);
}

}  // namespace burnish
