// Texture lookups for conformance (spec §6.5): bilinear filtering of the base level, the wrap
// modes of the texture's sampler, texel (i, j) centred at ((i + ½)/W, (j + ½)/H) with j from the
// top row, no mipmaps. Stored values are decoded per slot before filtering, as a GPU does with
// sRGB and UNORM textures: sRGB → linear (IEC 61966-2-1) for base colour and emissive, c/(2^b − 1)
// for everything else (eq. (16) is affine, so the scratch and normal maps decode after filtering).
#pragma once

#include "scene.hpp"

#include <array>
#include <cmath>

namespace burnish::render {

enum class Decode { Linear, Srgb };

inline double srgbToLinear(double c)
{
    // IEC 61966-2-1: linear segment below 0.04045, then the 2.4 power.
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

inline int wrapIndex(int i, int size, int mode)
{
    if (mode == scene::kClampToEdge) return i < 0 ? 0 : i >= size ? size - 1 : i;
    if (mode == scene::kMirroredRepeat) {
        int period = 2 * size;
        int k = ((i % period) + period) % period;
        return k < size ? k : period - 1 - k;
    }
    return ((i % size) + size) % size;   // REPEAT (and unknown values)
}

// uv' = offset + R(−r) · diag(scale) · uv: KHR_texture_transform as its example and the
// implementations read it (spec §3.4).
inline std::array<double, 2> transformUv(const scene::TextureRef& ref, std::array<double, 2> uv)
{
    if (!ref.transform) return uv;
    const scene::TextureTransform& t = *ref.transform;
    double x = uv[0] * t.scaleU, y = uv[1] * t.scaleV;
    double c = std::cos(t.rotation), s = std::sin(t.rotation);
    return {t.offsetU + c * x + s * y, t.offsetV - s * x + c * y};
}

// RGBA at uv (already transformed), filtered, each channel decoded for the slot.
inline std::array<double, 4> sampleTexture(const scene::Scene& scene, int textureIndex, std::array<double, 2> uv, Decode decode)
{
    const scene::Texture& tex = scene.textures[size_t(textureIndex)];
    if (tex.image < 0) return {1, 1, 1, 1};
    const scene::Image& img = scene.images[size_t(tex.image)];
    if (img.width <= 0 || img.height <= 0) return {1, 1, 1, 1};
    double x = uv[0] * img.width - 0.5, y = uv[1] * img.height - 0.5;
    if (!std::isfinite(x) || !std::isfinite(y)) return {0, 0, 0, 0};
    double fx = std::floor(x), fy = std::floor(y);
    double ax = x - fx, ay = y - fy;
    // the floor of a huge coordinate would overflow int: fold it into one period first (REPEAT
    // and MIRRORED_REPEAT are periodic, CLAMP_TO_EDGE saturates)
    auto fold = [](double f, int size) { return std::fabs(f) > 1e9 ? std::fmod(f, 2.0 * size) : f; };
    int x0 = int(fold(fx, img.width)), y0 = int(fold(fy, img.height));
    std::array<double, 4> out{0, 0, 0, 0};
    for (int dy = 0; dy < 2; ++dy) {
        for (int dx = 0; dx < 2; ++dx) {
            double w = (dx ? ax : 1 - ax) * (dy ? ay : 1 - ay);
            int i = wrapIndex(x0 + dx, img.width, tex.wrapS), j = wrapIndex(y0 + dy, img.height, tex.wrapT);
            const float* p = &img.rgba[(size_t(j) * size_t(img.width) + size_t(i)) * 4];
            for (int c = 0; c < 4; ++c) {
                double v = p[c];
                if (decode == Decode::Srgb && c < 3) v = srgbToLinear(v);
                out[size_t(c)] += w * v;
            }
        }
    }
    return out;
}

}  // namespace burnish::render
