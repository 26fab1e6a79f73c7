// Texture lookups for conformance (spec §6.5): bilinear filtering of the base level, the wrap
// modes of the texture's sampler, texel (i, j) centred at ((i + ½)/W, (j + ½)/H) with j from the
// top row, no mipmaps. Stored values are decoded per slot before filtering, as a GPU does with
// sRGB and UNORM textures: sRGB → linear (IEC 61966-2-1) for base colour and emissive, c/(2^b − 1)
// for everything else (eq. (18) is affine, so the scratch and normal maps decode after filtering).
#pragma once

#include "burnish/lookup.hpp"
#include "burnish/texels.hpp"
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

// uv' = offset + R(−r) · diag(scale) · uv: KHR_texture_transform, eq. (20) (burnish::transformTexCoord).
inline std::array<double, 2> transformUv(const scene::TextureRef& ref, std::array<double, 2> uv)
{
    if (!ref.transform) return uv;
    const scene::TextureTransform& t = *ref.transform;
    Vec2<double> out = transformTexCoord(Vec2<double>{uv[0], uv[1]}, Vec2<double>{t.offsetU, t.offsetV}, t.rotation,
                                         Vec2<double>{t.scaleU, t.scaleV});
    return {out.x, out.y};
}

// RGBA at uv (already transformed), filtered by burnish::bilinear (§6.5), each channel decoded
// for the slot before filtering.
inline std::array<double, 4> sampleTexture(const scene::Scene& scene, int textureIndex, std::array<double, 2> uv, Decode decode)
{
    const scene::Texture& tex = scene.textures[size_t(textureIndex)];
    if (tex.image < 0) return {1, 1, 1, 1};
    const scene::Image& img = scene.images[size_t(tex.image)];
    if (img.width <= 0 || img.height <= 0) return {1, 1, 1, 1};
    auto texel = [&](int i, int j) {
        const float* p = &img.rgba[(size_t(j) * size_t(img.width) + size_t(i)) * 4];
        std::array<double, 4> v{p[0], p[1], p[2], p[3]};
        if (decode == Decode::Srgb) {
            for (int c = 0; c < 3; ++c) v[size_t(c)] = srgbToLinear(v[size_t(c)]);
        }
        return v;
    };
    return bilinear<double, 4>(texel, img.width, img.height, Vec2<double>{uv[0], uv[1]}, tex.wrapS, tex.wrapT);
}

}  // namespace burnish::render
