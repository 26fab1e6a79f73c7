// The shading frame and the anisotropy axes, spec §3.1 eq. (1), (3), (2).
#pragma once

#include "common.hpp"

#include <cmath>

namespace burnish {

template <typename T>
struct Frame {
    Vec3<T> t, b, n;                    // the shading frame (T, B, N), world space

    Vec3<T> toLocal(Vec3<T> d) const { return {dot(d, t), dot(d, b), dot(d, n)}; }
    Vec3<T> toWorld(Vec3<T> d) const { return t * d.x + b * d.y + n * d.z; }
};

// B = (N × T) w; spec eq. (1).
template <typename T>
inline Vec3<T> bitangent(Vec3<T> n, Vec3<T> t, T w)
{
    return cross(n, t) * w;
}

// Smallest |T − (T·N) N|² / |T|² of a usable tangent: below it T lies within 1e-4 rad of ±N (or is
// zero, as MikkTSpace emits for degenerate UVs) and the fixed world axis is used instead (§3.1,
// "Degenerate tangents"). Float32 leaves ~1e-7 |T| for a parallel T, far inside the bound.
template <typename T> constexpr T kDegenerateTangent2 = T(1e-8);

// normalize(t − (t·n) n) with the degenerate-tangent guard of §3.1: the world axis (1, 0, 0), or
// (0, 1, 0) where |n_x| ≥ 0.9, made orthogonal the same way.
template <typename T>
inline Vec3<T> orthogonalTangent(Vec3<T> t, Vec3<T> n)
{
    Vec3<T> r = t - n * dot(t, n);
    if (!(dot(r, r) > kDegenerateTangent2<T> * dot(t, t))) {
        Vec3<T> a = std::abs(n.x) < T(0.9) ? Vec3<T>{T(1), T(0), T(0)} : Vec3<T>{T(0), T(1), T(0)};
        r = a - n * dot(a, n);
    }
    return normalize(r);
}

// The shading frame of spec eq. (2). n0, t0: interpolated
// NORMAL and TANGENT.xyz; w: interpolated TANGENT.w, of which only the sign counts (w = −1 where
// negative, +1 otherwise); front: false on the back face of a double-sided material, where the
// front face's frame, guard included, is reflected through the origin as a whole (spec §3.1);
// normalTexel: the decoded, scaled core normalTexture texel, or nullptr without one (a zero texel
// leaves N = N0).
template <typename T>
inline Frame<T> shadingFrame(Vec3<T> n0, Vec3<T> t0, T w, bool front, const Vec3<T>* normalTexel)
{
    w = w < T(0) ? T(-1) : T(1);
    n0 = normalize(n0);
    t0 = orthogonalTangent(t0, n0);
    Vec3<T> n = n0;
    if (normalTexel != nullptr) {
        Vec3<T> b0 = bitangent(n0, t0, w);
        Vec3<T> tilted = t0 * normalTexel->x + b0 * normalTexel->y + n0 * normalTexel->z;
        if (dot(tilted, tilted) > T(0)) {
            n = normalize(tilted);
        }
    }
    Vec3<T> t = normalTexel != nullptr ? orthogonalTangent(t0, n) : t0;   // Gram–Schmidt against the perturbed N
    Frame<T> frame{t, bitangent(n, t, w), n};
    if (!front) {
        frame = {-frame.t, -frame.b, -frame.n};
    }
    return frame;
}

// x_a = cos θ T + sin θ B, y_a = −sin θ T + cos θ B; spec eq. (3).
template <typename T>
inline void anisotropyAxes(const Frame<T>& frame, T theta, Vec3<T>& xa, Vec3<T>& ya)
{
    T c = std::cos(theta), s = std::sin(theta);
    xa = frame.t * c + frame.b * s;
    ya = frame.t * (-s) + frame.b * c;
}

}  // namespace burnish
