// The BRDF of spec §3.3: Fresnel (9), the visibility terms (11)–(13), the diffuse term (14) and
// the whole BRDF with its guards (15); the GGX widths (8) and the fallback roughness (29).
#pragma once

#include "common.hpp"
#include "distributions.hpp"
#include "warp.hpp"

#include <algorithm>
#include <cmath>

namespace burnish {

// |l + v|² at or below this leaves h undefined (l = −v); spec eq. (15).
template <typename T> constexpr T kHalfVectorMin2 = T(1e-12);
// F0 of dielectrics in glTF 2.0 appendix B; spec eq. (9), (14).
template <typename T> constexpr T kDielectricF0 = T(0.04);

// α = r², α_t = α + (1 − α) s², α_b = α (KHR_materials_anisotropy); spec eq. (8).
// Returns (α_t, α_b); the floor of §3.2 is applied by D_GGX and V_GGX.
template <typename T>
inline Vec2<T> ggxAlphas(T roughness, T strength)
{
    T alpha = roughness * roughness;
    return {alpha + (T(1) - alpha) * strength * strength, alpha};
}

// Schlick 1994 (glTF 2.0 appendix B); spec eq. (9), per colour channel.
template <typename T>
inline Vec3<T> F_Schlick(Vec3<T> f0, T VoH)
{
    T w = T(1) - std::clamp(VoH, T(0), T(1));
    T w5 = w * w * w * w * w;
    return {f0.x + (T(1) - f0.x) * w5, f0.y + (T(1) - f0.y) * w5, f0.z + (T(1) - f0.z) * w5};
}

// Ashikhmin & Shirley 2000, eq. 4; spec eq. (11). Called with NoL, NoV > 0 and
// |l + v|² > 1e-12, so VoH = |l + v| / 2 > 5e-7.
template <typename T>
inline T V_AshikhminShirley(T NoL, T NoV, T VoH)
{
    return T(1) / (T(4) * VoH * std::max(NoL, NoV));
}

// Ward 1992, eq. 5b, written with D of eq. (6); spec eq. (12). √NoL · √NoV does not underflow
// where the product NoL · NoV would.
template <typename T>
inline T V_Ward(T NoL, T NoV, T NoH)
{
    T NoH2 = NoH * NoH;
    return NoH2 * NoH2 / (T(4) * std::sqrt(NoL) * std::sqrt(NoV));
}

// Height-correlated Smith visibility of anisotropic GGX (Heitz 2014); spec eq. (13).
// l, v in the anisotropy frame (x along x_a); at, ab raised to the floor of §3.2.
template <typename T>
inline T V_GGX(Vec3<T> l, Vec3<T> v, T at, T ab)
{
    at = std::max(at, kAlphaMin<T>);
    ab = std::max(ab, kAlphaMin<T>);
    T lambdaV = length(Vec3<T>{at * v.x, ab * v.y, v.z});
    T lambdaL = length(Vec3<T>{at * l.x, ab * l.y, l.z});
    return T(0.5) / (l.z * lambdaV + v.z * lambdaL);
}

// f_d = (1 − m)(1 − F_dielectric) c / π (glTF 2.0 appendix B); spec eq. (14).
template <typename T>
inline Vec3<T> F_Diffuse(Vec3<T> baseColor, T metallic, T VoH)
{
    T w = T(1) - std::clamp(VoH, T(0), T(1));
    T fDielectric = kDielectricF0<T> + (T(1) - kDielectricF0<T>) * (w * w * w * w * w);
    return ((T(1) - metallic) * (T(1) - fDielectric) / kPi<T>) * baseColor;
}

// Everything the BRDF needs at one shading point besides l and v.
template <typename T>
struct ShadingInputs {
    Lobe<T> lobe;                       // distribution and (e_x, e_y) | (α_x, α_y) | (α_t, α_b)
    T theta = T(0);                     // anisotropy rotation θ, eq. (2) / (37)
    Deformation deformation = Deformation::Smooth;
    bool energyConserving = false;
    Vec2<T> delta{};                    // clamped Δ, eq. (19)
    Vec3<T> baseColor{T(1), T(1), T(1)};
    T metallic = T(1);
};

// f = f_d + F D' V; spec eq. (10)–(15). l, v: unit vectors in the shading frame (T, B, N).
// Returns 0 when NoL ≤ 0, NoV ≤ 0 or |l + v|² ≤ 1e-12 (eq. (15)).
template <typename T>
inline Vec3<T> BRDF_Scratched(Vec3<T> l, Vec3<T> v, const ShadingInputs<T>& in)
{
    T NoL = l.z, NoV = v.z;
    Vec3<T> sum = l + v;
    T len2 = dot(sum, sum);
    if (!(NoL > T(0)) || !(NoV > T(0)) || !(len2 > kHalfVectorMin2<T>)) {
        return {};                      // eq. (15): diffuse included
    }
    Vec3<T> h = sum * (T(1) / std::sqrt(len2));
    T VoH = dot(v, h);
    T D = D_Deformed(h, in.delta, in.theta, in.lobe, in.deformation, in.energyConserving);
    T V;
    switch (in.lobe.distribution) {
    case Distribution::Ward: V = V_Ward(NoL, NoV, h.z); break;
    case Distribution::GGX: {
        T c = std::cos(in.theta), s = std::sin(in.theta);
        Vec2<T> la = rotate(l.xy(), c, -s), va = rotate(v.xy(), c, -s);   // R(−θ): anisotropy frame
        V = V_GGX(Vec3<T>{la.x, la.y, l.z}, Vec3<T>{va.x, va.y, v.z}, in.lobe.a, in.lobe.b);
        break;
    }
    case Distribution::AshikhminShirley:
    default: V = V_AshikhminShirley(NoL, NoV, VoH); break;
    }
    Vec3<T> f0{kDielectricF0<T> + (in.baseColor.x - kDielectricF0<T>) * in.metallic,
               kDielectricF0<T> + (in.baseColor.y - kDielectricF0<T>) * in.metallic,
               kDielectricF0<T> + (in.baseColor.z - kDielectricF0<T>) * in.metallic};
    Vec3<T> specular = F_Schlick(f0, VoH) * (D * V);
    return specular + F_Diffuse(in.baseColor, in.metallic, VoH);
}

// The core roughnessFactor that exporters give the fallback material; spec eq. (29).
// Ashikhmin–Shirley: α_i = √(2 / (e_i + 2)); Ward: α_i as given; roughness = (α_x α_y)^¼.
// (GGX uses the core roughness itself and needs no fallback.)
template <typename T>
inline T fallbackRoughness(Distribution distribution, T a, T b)
{
    T ax = a, ay = b;
    if (distribution == Distribution::AshikhminShirley) {
        ax = std::sqrt(T(2) / (a + T(2)));
        ay = std::sqrt(T(2) / (b + T(2)));
    }
    return std::sqrt(std::sqrt(ax * ay));
}

}  // namespace burnish
