// The vector test's format-2 frame and texture-transform sections: frames and uvTransforms in
// double (uvTransforms in float is in vectors_lookups.cpp, with the transform it needs).

#include "vectors_common.hpp"

namespace vectors {

// ---------------------------------------------------------------- format 2: frames, uvTransforms, ggxParameters

void runFrames(const json& cases, double rtol)
{
    for (size_t i = 0; i < cases.size(); ++i) {
        const json& c = cases[i];
        std::string id = "frames/" + std::to_string(i);
        Vec3<double> n = v3(c.at("normal")), t = v3(c.at("tangent"));
        double w = c.at("tangentW").get<double>();
        bool front = c.at("frontFacing").get<bool>();
        Vec3<double> texel;
        bool hasTexel = !c.at("normalTexel").is_null();
        if (hasTexel) {
            int bits = c.value("normalBits", 8);
            double scale = c.value("normalScale", 1.0);
            const json& s = c["normalTexel"];
            texel = {scale * decodeChannel(s[0].get<double>(), bits), scale * decodeChannel(s[1].get<double>(), bits),
                     decodeChannel(s[2].get<double>(), bits)};
        }
        Frame<double> f = shadingFrame(n, t, w, front, hasTexel ? &texel : nullptr);
        double e = std::max({length(f.t - v3(c.at("T"))), length(f.b - v3(c.at("B"))), length(f.n - v3(c.at("N")))});
        g_table["frames double"].note(e, rtol + 1e-15, id);   // unit vectors: relative = absolute
        Vec3<float> tf(as<float>(t)), nf(as<float>(n)), texf(as<float>(texel));
        Frame<float> ff = shadingFrame(nf, tf, float(w), front, hasTexel ? &texf : nullptr);
        Frame<double> fr = shadingFrame(roundF(n), roundF(t), w, front, hasTexel ? &texel : nullptr);
        double ef = std::max({length(Vec3<double>(ff.t) - fr.t), length(Vec3<double>(ff.b) - fr.b), length(Vec3<double>(ff.n) - fr.n)});
        // a few float32 ulps of unit vectors (normalize, Gram–Schmidt, cross), magnified by 1 / |T0 − (T0·N)N|
        // relative to |T0| where the tangent is nearly parallel to N (the remainder's direction is ill-conditioned)
        Vec3<double> nn = normalize(n), rest = t - nn * dot(t, nn);
        double cond = std::max(1.0, length(t) / std::max(length(rest), 1e-300));
        g_table["frames float"].note(ef, 1e-6 * std::min(cond, 1e4), id);
    }
}

void runUvTransforms(const json& cases, double rtol)
{
    for (size_t i = 0; i < cases.size(); ++i) {
        const json& c = cases[i];
        const json& t = c.at("transform");
        Vec2<double> off = t.contains("offset") ? v2(t["offset"]) : Vec2<double>{0, 0};
        Vec2<double> sc = t.contains("scale") ? v2(t["scale"]) : Vec2<double>{1, 1};
        double r = t.value("rotation", 0.0);
        Vec2<double> got = transformTexCoord(v2(c.at("uv")), off, r, sc);
        Vec2<double> want = v2(c.at("uvTransformed"));
        g_table["uvTransforms double"].note(length(got - want), rtol * std::max(1.0, length(want)) + 1e-15, "uvTransforms/" + std::to_string(i));
    }
}

}  // namespace vectors
