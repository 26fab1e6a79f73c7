// The scratch map: texel decoding and the perturbation Δ, spec §3.4 eq. (16)–(19).
// The order is fixed (spec §3.4): filter, decode (16), scale and normalize (17), transform (18),
// clamp (19). Filtering acts on decoded vectors; since eq. (16) is affine, a renderer may
// filter stored values c / (2^b − 1) and decode afterwards.
#pragma once

#include "common.hpp"

#include <cmath>

namespace burnish {

// |Δ| limit of spec eq. (19): keeps k = 1 − |Δ|² ≥ 0.0199 in eq. (22).
template <typename T> constexpr T kDeltaMax = T(0.99);
// Texels shorter than this (squared length 0.25) carry no direction; spec eq. (17).
template <typename T> constexpr T kTexelMinLength2 = T(0.25);

// One channel: n = 2c / (2^b − 1) − 1 from a stored value c of b bits (8 or 16), linear,
// never sRGB; spec eq. (16).
template <typename T>
inline T decodeChannel(T stored, int bits)
{
    T maxCode = T((1u << bits) - 1u);
    return T(2) * stored / maxCode - T(1);
}

// The same from a normalized value c / (2^b − 1) in [0, 1] (what a filtered lookup returns);
// spec eq. (16).
template <typename T>
inline T decodeNormalized(T normalized)
{
    return T(2) * normalized - T(1);
}

// Δ_texel = n_s.xy / |n_s| where |n_s|² ≥ 0.25 and n_s.z > 0, else 0; spec eq. (17).
// n: the decoded (filtered) texel; scale: normalTextureInfo.scale, applied to x and y.
template <typename T>
inline Vec2<T> deltaFromNormal(Vec3<T> n, T scale)
{
    Vec3<T> ns{scale * n.x, scale * n.y, n.z};
    if (!isFinite(ns)) {
        return {};                      // a non-finite texel leaves the lobe undeformed (§4.6)
    }
    T len2 = dot(ns, ns);
    if (!(len2 >= kTexelMinLength2<T>) || !(ns.z > T(0))) {
        return {};                      // too short or pointing into the surface, eq. (17)
    }
    T inv = T(1) / std::sqrt(len2);
    return {ns.x * inv, ns.y * inv};
}

// Δ = diag(sgn s_x, sgn s_y) R(−r) Δ_texel for KHR_texture_transform rotation r and scale
// signs (sgn 0 = +1); spec eq. (18).
template <typename T>
inline Vec2<T> rotateDelta(Vec2<T> delta, T rotation, T signX, T signY)
{
    T c = std::cos(rotation), s = std::sin(rotation);
    Vec2<T> turned = rotate(delta, c, -s);          // R(−r)
    return {(signX < T(0) ? -turned.x : turned.x), (signY < T(0) ? -turned.y : turned.y)};
}

// Δ ← Δ · min(1, 0.99 / |Δ|); spec eq. (19).
template <typename T>
inline Vec2<T> clampDelta(Vec2<T> delta)
{
    T len = length(delta);
    return len > kDeltaMax<T> ? delta * (kDeltaMax<T> / len) : delta;
}

// The texture transform as eq. (18) reads it: rotation and the signs of its scale.
template <typename T>
struct DeltaTransform {
    T rotation = T(0);
    T signX = T(1), signY = T(1);
};

// Eq. (17)–(19) in their fixed order, from a decoded (filtered) texel.
template <typename T>
inline Vec2<T> scratchDelta(Vec3<T> n, T scale, const DeltaTransform<T>& transform = {})
{
    Vec2<T> delta = deltaFromNormal(n, scale);
    delta = rotateDelta(delta, transform.rotation, transform.signX, transform.signY);
    return clampDelta(delta);
}

}  // namespace burnish
