// Texture lookups for conformance and KHR_materials_anisotropy's texel: spec §6.5 (bilinear
// filtering of the base level, GL's wrap modes on the footprint's integer indices), eq. (20)
// (KHR_texture_transform) lives in texels.hpp as transformTexCoord, eq. (9), (10) here.
// The numpy model's counterpart is conformance/model/lookup.py (wrap_index, bilinear,
// khr_anisotropy).
#pragma once

#include "common.hpp"
#include "distributions.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace burnish {

// glTF sampler wrap modes (the GL enums).
constexpr int kRepeat = 10497;
constexpr int kClampToEdge = 33071;
constexpr int kMirroredRepeat = 33648;

// The texel index that wrap mode `mode` makes of the integer index i on an axis of `size`
// texels; GL 4.6 §8.14.2, spec §6.5: REPEAT i mod W, CLAMP_TO_EDGE clamp to [0, W − 1],
// MIRRORED_REPEAT reverses every second period of 2W. Unknown modes read as REPEAT (glTF's
// default).
inline int wrapIndex(long long i, int size, int mode)
{
    if (mode == kClampToEdge) {
        return int(std::clamp<long long>(i, 0, size - 1));
    }
    if (mode == kMirroredRepeat) {
        long long period = 2LL * size;
        long long k = ((i % period) + period) % period;
        return int(k < size ? k : period - 1 - k);
    }
    return int(((i % size) + size) % size);
}

// The 2 × 2 footprint of a bilinear lookup at uv: the four wrapped texel indices and the
// weights of the texel centres at ((i + ½)/W, (j + ½)/H), j counted from the top row (§6.5).
template <typename T>
struct Footprint {
    int i[2]{}, j[2]{};
    T wx = T(0), wy = T(0);             // weight of i[1] and of j[1]
    bool valid = false;                 // false: uv not finite
};

template <typename T>
inline Footprint<T> footprint(Vec2<T> uv, int width, int height, int wrapS, int wrapT)
{
    Footprint<T> f;
    T x = uv.x * T(width) - T(0.5), y = uv.y * T(height) - T(0.5);
    if (!std::isfinite(x) || !std::isfinite(y)) {
        return f;
    }
    T fx = std::floor(x), fy = std::floor(y);
    f.wx = x - fx;
    f.wy = y - fy;
    // Beyond ±1e15 texels a double has no fractional part left and the index would overflow:
    // fold the coordinate into one period of 2W (REPEAT and MIRRORED_REPEAT are periodic in it),
    // or saturate it (CLAMP_TO_EDGE).
    auto index = [](T v, int size, int mode) {
        constexpr T kFoldBeyond = T(1e15);
        if (std::fabs(v) > kFoldBeyond) {
            v = mode == kClampToEdge ? std::clamp(v, T(-1), T(size)) : std::fmod(v, T(2) * T(size));
        }
        return static_cast<long long>(v);
    };
    long long x0 = index(fx, width, wrapS), y0 = index(fy, height, wrapT);
    for (int d = 0; d < 2; ++d) {
        f.i[d] = wrapIndex(x0 + d, width, wrapS);
        f.j[d] = wrapIndex(y0 + d, height, wrapT);
    }
    f.valid = true;
    return f;
}

// The bilinear value at uv of an image whose texel (i, j) is texel(i, j) (an array of N
// channel values, already decoded for the slot: c / (2^b − 1), or sRGB → linear); spec §6.5.
// A uv that is not finite reads 0 in every channel.
template <typename T, size_t N, typename Texel>
inline std::array<T, N> bilinear(Texel&& texel, int width, int height, Vec2<T> uv, int wrapS, int wrapT)
{
    std::array<T, N> out{};
    Footprint<T> f = footprint(uv, width, height, wrapS, wrapT);
    if (!f.valid) {
        return out;
    }
    for (int dy = 0; dy < 2; ++dy) {
        for (int dx = 0; dx < 2; ++dx) {
            T w = (dx ? f.wx : T(1) - f.wx) * (dy ? f.wy : T(1) - f.wy);
            std::array<T, N> v = texel(f.i[dx], f.j[dy]);
            for (size_t c = 0; c < N; ++c) {
                out[c] += w * v[c];
            }
        }
    }
    return out;
}

// The GGX lobe of a shading point from the core roughness and KHR_materials_anisotropy;
// spec eq. (9), (10).
template <typename T>
struct GgxParameters {
    T alphaT = T(0), alphaB = T(0);     // eq. (9), before the width floor of §3.2
    Vec2<T> axis{T(1), T(0)};           // (cos θ, sin θ), θ of eq. (10)
    T theta() const { return std::atan2(axis.y, axis.x); }
    Vec2<T> floored() const { return {std::max(alphaT, kAlphaMin<T>), std::max(alphaB, kAlphaMin<T>)}; }
};

// roughness: the core roughness (factor × G channel), clamped to [0, 1]; strength, rotation:
// anisotropyStrength and anisotropyRotation (0, 0 without the extension); texel: the filtered
// anisotropyTexture value c / (2^b − 1) (RGB) or nullptr. Its RG is a direction in (T, B) as
// stored: a texture transform moves the lookup but does not turn it (spec §3.2). A zero
// direction (c_r = c_g = ½) counts as (1, 0).
template <typename T>
inline GgxParameters<T> khrAnisotropy(T roughness, T strength, T rotation, const std::array<T, 3>* texel)
{
    T r = std::clamp(roughness, T(0), T(1));
    T alpha = r * r;
    T s = strength;
    Vec2<T> direction{T(1), T(0)};
    if (texel) {
        Vec2<T> raw{T(2) * (*texel)[0] - T(1), T(2) * (*texel)[1] - T(1)};
        T len = length(raw);
        if (len > T(0)) {
            direction = raw * (T(1) / len);
        }
        s *= (*texel)[2];
    }
    GgxParameters<T> g;
    g.alphaT = alpha + (T(1) - alpha) * s * s;        // mix(α, 1, s²)
    g.alphaB = alpha;
    // θ = anisotropyRotation + atan2(d_y, d_x), as (cos θ, sin θ) = R(rotation) d
    g.axis = rotate(direction, std::cos(rotation), std::sin(rotation));
    return g;
}

}  // namespace burnish
