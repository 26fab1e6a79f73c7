// The vector test's format-2 lookup sections (spec §6.5): images, sampling, scratchLookups,
// ggxParameters, anisotropyLookups, thresholds and uvTransforms in float.

#include "vectors_common.hpp"

namespace vectors {

// ---------------------------------------------------------------- format 2: images and lookups, spec §6.5

namespace {

// Spec §6.5's filtering precision: a filtered value may differ from the exact bilinear average by
// 2^-8 of the footprint's range (8 bits of sub-texel weight) plus 2^-16 (a 16-bit code).
constexpr double kFilterWeight = 1.0 / 256.0;
constexpr double kFilterAtol = 1.0 / 65536.0;
// Unit-scale outputs (Δ, axes, uv) carry a few float32 ulps of their own arithmetic (normalize,
// rotate, clamp): 2e-6 is 30 ulps of 1, the bound the viewer's format-2 tests use.
constexpr double kUnitAtol = 2e-6;

// A stored image of the file: codes → c / (2^b − 1), row-major from the top row, interleaved.
struct VectorImage {
    int width = 0, height = 0, channels = 0, bits = 8;
    std::vector<double> values;
    template <typename T, size_t N>
    std::array<T, N> texel(int i, int j) const
    {
        std::array<T, N> out{};
        for (size_t c = 0; c < N && c < size_t(channels); ++c) {
            out[c] = T(values[(size_t(j) * size_t(width) + size_t(i)) * size_t(channels) + c]);
        }
        return out;
    }
    template <typename T, size_t N>
    std::array<T, N> lookup(Vec2<T> uv, int wrapS, int wrapT) const
    {
        auto fetch = [this](int i, int j) { return texel<T, N>(i, j); };
        return bilinear<T, N>(fetch, width, height, uv, wrapS, wrapT);
    }
    // max − min per channel over the 2 × 2 footprint at uv (what §6.5's latitude scales with)
    std::array<double, 3> footprintRange(Vec2<double> uv, int wrapS, int wrapT) const
    {
        Footprint<double> f = footprint(uv, width, height, wrapS, wrapT);
        std::array<double, 3> lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300}, out{};
        for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx) {
                std::array<double, 3> v = texel<double, 3>(f.i[dx], f.j[dy]);
                for (size_t c = 0; c < 3; ++c) {
                    lo[c] = std::min(lo[c], v[c]);
                    hi[c] = std::max(hi[c], v[c]);
                }
            }
        for (size_t c = 0; c < 3; ++c) out[c] = f.valid ? hi[c] - lo[c] : 0.0;
        return out;
    }
    double maxRange(Vec2<double> uv, int wrapS, int wrapT) const
    {
        std::array<double, 3> r = footprintRange(uv, wrapS, wrapT);
        return std::max({r[0], r[1], r[2]});
    }
};

std::map<std::string, VectorImage> g_images;

}  // namespace

// `images` is the input of three sections: each must hold height · width · channels codes within
// [0, 2^bits − 1], 1 to 4 channels of 8 or 16 bits; a malformed image fails here, not later.
void runImages(const json& images)
{
    for (auto it = images.begin(); it != images.end(); ++it) {
        const json& m = it.value();
        VectorImage img;
        img.width = m.at("width").get<int>();
        img.height = m.at("height").get<int>();
        img.channels = m.at("channels").get<int>();
        img.bits = m.at("bits").get<int>();
        const json& data = m.at("data");
        bool ok = img.width > 0 && img.height > 0 && img.channels >= 1 && img.channels <= 4 &&
                  (img.bits == 8 || img.bits == 16) &&
                  data.size() == size_t(img.width) * size_t(img.height) * size_t(img.channels);
        double maxCode = double((1u << img.bits) - 1u);
        for (const json& code : data) {
            double c = code.get<double>();
            ok = ok && c >= 0.0 && c <= maxCode && c == std::floor(c);
            img.values.push_back(c / maxCode);
        }
        g_table["images"].note(ok ? 0.0 : 1.0, 0.0, "images/" + it.key());
        g_images[it.key()] = img;
    }
}

namespace {

const VectorImage& imageOf(const json& c, const std::string& id)
{
    auto it = g_images.find(c.at("image").get<std::string>());
    if (it == g_images.end()) throw std::runtime_error(id + ": /image: not in the file's images");
    return it->second;
}

// |got − want| over the larger magnitude, less the file's atol: the relative error of a vector.
double relErrVec(double diff, double a, double b)
{
    if (diff == 0.0) {
        return 0.0;
    }
    double scale = std::max({a, b, 1e-300});
    g_raw = std::max(g_raw, diff / scale);
    return std::max(diff - g_atol, 0.0) / scale;
}

// A KHR_texture_transform object of the file (or null) as uv' = offset + R(−r) diag(scale) uv, eq. (20).
struct UvTransform {
    bool present = false;
    Vec2<double> offset{0, 0}, scale{1, 1};
    double rotation = 0.0;
    explicit UvTransform(const json& t)
    {
        if (t.is_null()) return;
        present = true;
        if (t.contains("offset")) offset = v2(t["offset"]);
        if (t.contains("scale")) scale = v2(t["scale"]);
        rotation = t.value("rotation", 0.0);
    }
    UvTransform rounded() const
    {
        UvTransform r = *this;
        r.offset = roundF(offset);
        r.scale = roundF(scale);
        r.rotation = double(float(rotation));
        return r;
    }
    template <typename T>
    Vec2<T> apply(Vec2<T> uv) const
    {
        if (!present) return uv;
        return transformTexCoord(uv, Vec2<T>(offset), T(rotation), Vec2<T>(scale));
    }
    template <typename T>
    DeltaTransform<T> delta() const   // eq. (21): the rotation and the signs of the scale
    {
        return {T(rotation), T(scale.x < 0 ? -1.0 : 1.0), T(scale.y < 0 ? -1.0 : 1.0)};
    }
};

}  // namespace

void runSampling(const json& cases, double rtol)
{
    for (size_t i = 0; i < cases.size(); ++i) {
        const json& c = cases[i];
        std::string id = "sampling/" + std::to_string(i) + " [" + c.at("image").get<std::string>() + "]";
        const VectorImage& img = imageOf(c, id);
        int ws = c.at("wrapS").get<int>(), wt = c.at("wrapT").get<int>();
        Vec2<double> uv = v2(c.at("uv"));
        Vec3<double> want = v3(c.at("value"));
        std::array<double, 3> got = img.lookup<double, 3>(uv, ws, wt);
        double e = 0.0;
        for (int k = 0; k < 3; ++k) e = std::max(e, relErr(got[size_t(k)], (&want.x)[k]));
        g_table["sampling double"].note(e, rtol, id);
        // float: the same lookup on float texels at the float-rounded uv, against the file's value,
        // within §6.5's filtering precision (the footprint taken at the rounded uv).
        Vec2<double> uvR = roundF(uv);
        std::array<float, 3> gotF = img.lookup<float, 3>(Vec2<float>(uvR), ws, wt);
        std::array<double, 3> range = img.footprintRange(uvR, ws, wt);
        double ratio = 0.0, rel = 0.0;
        for (size_t k = 0; k < 3; ++k) {
            double w = (&want.x)[k], diff = std::abs(double(gotF[k]) - w);
            double allowed = kFilterWeight * range[k] + kFilterAtol;
            ratio = std::max(ratio, diff / allowed);
            rel = std::max(rel, relErr(double(gotF[k]), w));
        }
        // judged by |error| / allowed ≤ 1; the table shows the relative error
        Worst& row = g_table["sampling float"];
        row.judge(rel, ratio, id);
    }
}

namespace {

// The scratch map's whole lookup (spec §3.4, §6.5): uv' by eq. (20), the bilinear value, n = 2v − 1
// (eq. (18)), then eq. (19)–(22) with the transform's rotation and scale signs.
template <typename T>
Vec2<T> scratchLookup(const VectorImage& img, int ws, int wt, Vec2<T> uv, const UvTransform& tr, T scale)
{
    std::array<T, 3> v = img.lookup<T, 3>(tr.apply(uv), ws, wt);
    Vec3<T> n{decodeNormalized(v[0]), decodeNormalized(v[1]), decodeNormalized(v[2])};
    return scratchDelta(n, scale, tr.delta<T>());
}

}  // namespace

void runScratchLookups(const json& cases, double rtol)
{
    for (size_t i = 0; i < cases.size(); ++i) {
        const json& c = cases[i];
        std::string id = "scratchLookups/" + std::to_string(i) + " [" + c.at("image").get<std::string>() + "]";
        const VectorImage& img = imageOf(c, id);
        int ws = c.at("wrapS").get<int>(), wt = c.at("wrapT").get<int>();
        UvTransform tr(c.at("transform"));
        double scale = c.at("scale").get<double>();
        Vec2<double> uv = v2(c.at("uv")), want = v2(c.at("delta"));
        Vec2<double> got = scratchLookup(img, ws, wt, uv, tr, scale);
        g_table["scratchLookups double"].note(relErrVec(length(got - want), length(want), length(got)), rtol, id);
        // float at the rounded inputs against the double lookup there; latitude: §6.5's filtering
        // precision on the decoded vector (2 × the value's), through the normalization of eq. (19)
        // (gain ≤ 1/|n_s| ≤ 2) and the scale, plus float ulps of the unit result.
        UvTransform trR = tr.rounded();
        Vec2<double> uvR = roundF(uv);
        double scaleR = double(float(scale));
        Vec2<double> ref = scratchLookup(img, ws, wt, uvR, trR, scaleR);
        Vec2<double> gotF(scratchLookup(img, ws, wt, Vec2<float>(uvR), trR, float(scaleR)));
        double spread = 2.0 * img.maxRange(trR.apply(uvR), ws, wt);
        double allowed = kUnitAtol + 2.0 * std::max(1.0, std::abs(scaleR)) * (kFilterWeight * spread + 2.0 * kFilterAtol);
        Worst& row = g_table["scratchLookups float"];
        double diff = length(gotF - ref);
        row.judge(relErrVec(diff, length(ref), length(gotF)), diff / allowed, id);
    }
}

namespace {

// One GGX parameter case against the file: α_t, α_b, the floored widths and the axis.
double ggxError(const GgxParameters<double>& g, const json& c)
{
    Vec2<double> fl = g.floored();
    return std::max({relErr(g.alphaT, c.at("alphaT").get<double>()), relErr(g.alphaB, c.at("alphaB").get<double>()),
                     relErr(fl.x, c.at("alphaFloored").at(0).get<double>()),
                     relErr(fl.y, c.at("alphaFloored").at(1).get<double>()),
                     relErrVec(length(g.axis - v2(c.at("axis"))), 1.0, 1.0)});
}

// The float result against the double one: |Δα| / allowed and |Δaxis| / allowed, the larger.
double ggxFloatRatio(const GgxParameters<float>& f, const GgxParameters<double>& d, double allowed)
{
    Vec2<double> ff(f.floored()), df = d.floored();
    return std::max({std::abs(double(f.alphaT) - d.alphaT), std::abs(double(f.alphaB) - d.alphaB),
                     std::abs(ff.x - df.x), std::abs(ff.y - df.y), length(Vec2<double>(f.axis) - d.axis)}) / allowed;
}

double ggxFloatRel(const GgxParameters<float>& f, const GgxParameters<double>& d)
{
    return std::max({relErr(double(f.alphaT), d.alphaT), relErr(double(f.alphaB), d.alphaB),
                     length(Vec2<double>(f.axis) - d.axis)});
}

}  // namespace

void runGgxParameters(const json& cases, double rtol)
{
    for (size_t i = 0; i < cases.size(); ++i) {
        const json& c = cases[i];
        std::string id = "ggxParameters/" + std::to_string(i);
        double strength = 0.0, rotation = 0.0;
        if (!c.at("anisotropy").is_null()) {
            strength = c["anisotropy"].value("anisotropyStrength", 0.0);
            rotation = c["anisotropy"].value("anisotropyRotation", 0.0);
        }
        bool hasTexel = !c.at("anisotropyTexel").is_null();
        std::array<double, 3> texel{};
        if (hasTexel) texel = {c["anisotropyTexel"][0].get<double>(), c["anisotropyTexel"][1].get<double>(), c["anisotropyTexel"][2].get<double>()};
        double roughness = c.at("roughness").get<double>();
        GgxParameters<double> g = khrAnisotropy(roughness, strength, rotation, hasTexel ? &texel : nullptr);
        g_table["ggxParameters double"].note(ggxError(g, c), rtol + 1e-15, id);
        // float at the rounded inputs: α = r² and mix(α, 1, s²) cost a few ulps; the direction's
        // normalization gains 1/|2c − 1| (a texel next to the zero direction), bounded at 1e3 here.
        std::array<double, 3> texR{double(float(texel[0])), double(float(texel[1])), double(float(texel[2]))};
        std::array<float, 3> texF{float(texel[0]), float(texel[1]), float(texel[2])};
        double rR = double(float(roughness)), sR = double(float(strength)), rotR = double(float(rotation));
        GgxParameters<double> ref = khrAnisotropy(rR, sR, rotR, hasTexel ? &texR : nullptr);
        GgxParameters<float> f = khrAnisotropy(float(rR), float(sR), float(rotR), hasTexel ? &texF : nullptr);
        double gain = hasTexel ? std::min(1e3, 1.0 / std::max(std::hypot(2 * texR[0] - 1, 2 * texR[1] - 1), 1e-3)) : 1.0;
        Worst& row = g_table["ggxParameters float"];
        row.note(ggxFloatRel(f, ref), 1e300, id);
        double ratio = ggxFloatRatio(f, ref, kUnitAtol * std::max(1.0, gain));
        if (ratio > 1.0) row.note(ratio, 1.0, id + " (beyond float ulps)");
    }
}

namespace {

// KHR_materials_anisotropy's texture through a texture transform (the lookup moves, the stored
// direction does not turn, spec §3.2), then eq. (9), (10).
template <typename T>
GgxParameters<T> anisotropyLookup(const VectorImage& img, int ws, int wt, Vec2<T> uv, const UvTransform& tr, T roughness,
                                  T strength, T rotation)
{
    std::array<T, 3> texel = img.lookup<T, 3>(tr.apply(uv), ws, wt);
    return khrAnisotropy(roughness, strength, rotation, &texel);
}

}  // namespace

void runAnisotropyLookups(const json& cases, double rtol)
{
    for (size_t i = 0; i < cases.size(); ++i) {
        const json& c = cases[i];
        std::string id = "anisotropyLookups/" + std::to_string(i);
        const VectorImage& img = imageOf(c, id);
        int ws = c.at("wrapS").get<int>(), wt = c.at("wrapT").get<int>();
        UvTransform tr(c.at("transform"));
        const json& a = c.at("anisotropy");
        double roughness = c.at("roughness").get<double>(), strength = a.at("anisotropyStrength").get<double>(),
               rotation = a.at("anisotropyRotation").get<double>();
        Vec2<double> uv = v2(c.at("uv"));
        GgxParameters<double> g = anisotropyLookup(img, ws, wt, uv, tr, roughness, strength, rotation);
        g_table["anisotropyLookups double"].note(ggxError(g, c), rtol, id);
        // float at the rounded inputs; latitude: §6.5's filtering precision on the texel, through
        // 2c − 1 (gain 2) and the direction's normalization (gain 1/|2c − 1|) or the strength.
        UvTransform trR = tr.rounded();
        Vec2<double> uvR = roundF(uv);
        double rR = double(float(roughness)), sR = double(float(strength)), rotR = double(float(rotation));
        GgxParameters<double> ref = anisotropyLookup(img, ws, wt, uvR, trR, rR, sR, rotR);
        GgxParameters<float> f = anisotropyLookup(img, ws, wt, Vec2<float>(uvR), trR, float(rR), float(sR), float(rotR));
        Vec2<double> at = trR.apply(uvR);
        std::array<double, 3> texel = img.lookup<double, 3>(at, ws, wt);
        double gain = 2.0 / std::max(std::hypot(2 * texel[0] - 1, 2 * texel[1] - 1), 1e-3);
        double allowed = kUnitAtol + std::max(gain, 2.0) * (kFilterWeight * img.maxRange(at, ws, wt) + kFilterAtol);
        Worst& row = g_table["anisotropyLookups float"];
        row.note(ggxFloatRel(f, ref), 1e300, id);
        double ratio = ggxFloatRatio(f, ref, allowed);
        if (ratio > 1.0) row.note(ratio, 1.0, id + " (beyond §6.5's latitude)");
    }
}

// Eq. (19) validity (|n_s|² ≥ 0.25, n_s.z > 0) and the eq. (22) clamp, probed 1e-3 either side.
void runThresholds(const json& cases, double rtol)
{
    for (size_t i = 0; i < cases.size(); ++i) {
        const json& c = cases[i];
        std::string id = "thresholds/" + std::to_string(i) + " (" + c.at("probe").get<std::string>() + ")";
        Vec3<double> n = v3(c.at("n"));
        double scale = c.at("scale").get<double>();
        Vec2<double> want = v2(c.at("delta"));
        Vec2<double> got = scratchDelta(n, scale);
        g_table["thresholds double"].note(relErrVec(length(got - want), length(want), length(got)), rtol, id);
        // float: the probes sit 1e-3 from each threshold, far outside float rounding, so the float
        // result must take the file's side: within float ulps of the stored Δ (0 where it is 0).
        Vec2<double> gotF(scratchDelta(as<float>(n), float(scale)));
        double diff = length(gotF - want);
        bool sameSide = (length(want) == 0.0) == (length(gotF) == 0.0);
        Worst& row = g_table["thresholds float"];
        row.judge(relErrVec(diff, length(want), length(gotF)), sameSide ? diff / kUnitAtol : 1e300, id);
    }
}

// uv' of eq. (20); float: within a few float32 ulps of the magnitudes that enter it.
void runUvTransformsFloat(const json& cases)
{
    for (size_t i = 0; i < cases.size(); ++i) {
        const json& c = cases[i];
        UvTransform tr(c.at("transform"));
        UvTransform trR = tr.rounded();
        Vec2<double> uvR = roundF(v2(c.at("uv")));
        Vec2<double> ref = trR.apply(uvR);
        Vec2<double> got(trR.apply(Vec2<float>(uvR)));
        double magnitude = length(trR.offset) + length(trR.scale) * length(uvR) + 1.0;
        double diff = length(got - ref);
        Worst& row = g_table["uvTransforms float"];
        std::string id = "uvTransforms/" + std::to_string(i);
        row.note(relErrVec(diff, length(ref), length(got)), 1e300, id);
        double allowed = 8.0 * kFloatEpsilon * magnitude;   // 8 roundings: scale, rotate (2 products, a sum), offset
        if (diff > allowed) row.note(diff / allowed, 1.0, id + " (beyond float ulps)");
    }
}

}  // namespace vectors
