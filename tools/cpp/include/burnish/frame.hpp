// The shading frame and the anisotropy axes, spec §3.1 eq. (1), (2), (36).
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

// The shading frame of spec eq. (36). n0, t0: interpolated NORMAL and TANGENT.xyz (normalized
// here); w: TANGENT.w (±1); front: false on the back face of a double-sided material, where the
// whole frame is reflected through the origin (N0, T0 and w reversed, spec §3.1); normalTexel:
// the decoded, scaled core normalTexture texel, or nullptr without one.
template <typename T>
inline Frame<T> shadingFrame(Vec3<T> n0, Vec3<T> t0, T w, bool front, const Vec3<T>* normalTexel)
{
    n0 = normalize(n0);
    t0 = normalize(t0);
    if (!front) {
        n0 = -n0;
        t0 = -t0;
        w = -w;
    }
    Vec3<T> n = n0;
    if (normalTexel != nullptr) {
        Vec3<T> b0 = bitangent(n0, t0, w);
        n = normalize(t0 * normalTexel->x + b0 * normalTexel->y + n0 * normalTexel->z);
    }
    Vec3<T> t = normalize(t0 - n * dot(t0, n));   // Gram–Schmidt against the (perturbed) N
    return {t, bitangent(n, t, w), n};
}

// x_a = cos θ T + sin θ B, y_a = −sin θ T + cos θ B; spec eq. (2).
template <typename T>
inline void anisotropyAxes(const Frame<T>& frame, T theta, Vec3<T>& xa, Vec3<T>& ya)
{
    T c = std::cos(theta), s = std::sin(theta);
    xa = frame.t * c + frame.b * s;
    ya = frame.t * (-s) + frame.b * c;
}

}  // namespace burnish
